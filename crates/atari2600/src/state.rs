//! Saving and restoring the complete machine state as bytes (ALE's `cloneState` on disk).
//!
//! A training run that is stopped and resumed must continue exactly, so every bit of state
//! that influences the future (registers, RAM, timer, TIA latches and frame buffers, bank,
//! RNGs) is written, field by field, in a fixed order. The format is private to this version
//! of the code: a state is only ever read back by the same build that wrote it, which the
//! leading tag and the length checks guard.
//!
//! Types implement [`Persist`] by listing their fields with [`persist_fields!`]; the ROM
//! itself is not saved (it is immutable and reloaded from the ROM file).

use thiserror::Error;

/// Why bytes could not be read back as a state.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum StateError {
    #[error("the saved state ends early (truncated or from another version)")]
    Truncated,
    #[error("the saved state is invalid: {0}")]
    Invalid(&'static str),
    #[error("{0} bytes are left over after the saved state (from another version?)")]
    TrailingBytes(usize),
    #[error("the saved state is for another ROM (MD5 {found}, expected {expected})")]
    WrongRom { found: String, expected: String },
}

/// A value that can be written to and read back from bytes.
pub trait Persist {
    fn save(&self, out: &mut Vec<u8>);
    /// Reads the value over `self`, consuming bytes from the front of `input`.
    fn load(&mut self, input: &mut &[u8]) -> Result<(), StateError>;
}

fn take<'a>(input: &mut &'a [u8], n: usize) -> Result<&'a [u8], StateError> {
    if input.len() < n {
        return Err(StateError::Truncated);
    }
    let (head, rest) = input.split_at(n);
    *input = rest;
    Ok(head)
}

macro_rules! persist_le {
    ($($t:ty),*) => {$(
        impl Persist for $t {
            fn save(&self, out: &mut Vec<u8>) {
                out.extend_from_slice(&self.to_le_bytes());
            }
            fn load(&mut self, input: &mut &[u8]) -> Result<(), StateError> {
                let bytes = take(input, std::mem::size_of::<$t>())?;
                *self = <$t>::from_le_bytes(bytes.try_into().map_err(|_| StateError::Truncated)?);
                Ok(())
            }
        }
    )*};
}
persist_le!(u8, u16, u32, u64, i8, i16, i32, i64, f32, f64);

impl Persist for bool {
    fn save(&self, out: &mut Vec<u8>) {
        out.push(*self as u8);
    }
    fn load(&mut self, input: &mut &[u8]) -> Result<(), StateError> {
        *self = match take(input, 1)?[0] {
            0 => false,
            1 => true,
            _ => return Err(StateError::Invalid("a boolean is neither 0 nor 1")),
        };
        Ok(())
    }
}

impl Persist for usize {
    fn save(&self, out: &mut Vec<u8>) {
        (*self as u64).save(out);
    }
    fn load(&mut self, input: &mut &[u8]) -> Result<(), StateError> {
        let mut v = 0u64;
        v.load(input)?;
        *self = usize::try_from(v).map_err(|_| StateError::Invalid("a size does not fit"))?;
        Ok(())
    }
}

impl<T: Persist, const N: usize> Persist for [T; N] {
    fn save(&self, out: &mut Vec<u8>) {
        for v in self {
            v.save(out);
        }
    }
    fn load(&mut self, input: &mut &[u8]) -> Result<(), StateError> {
        for v in self.iter_mut() {
            v.load(input)?;
        }
        Ok(())
    }
}

impl<T: Persist + ?Sized> Persist for Box<T> {
    fn save(&self, out: &mut Vec<u8>) {
        (**self).save(out);
    }
    fn load(&mut self, input: &mut &[u8]) -> Result<(), StateError> {
        (**self).load(input)
    }
}

impl<A: Persist, B: Persist> Persist for (A, B) {
    fn save(&self, out: &mut Vec<u8>) {
        self.0.save(out);
        self.1.save(out);
    }
    fn load(&mut self, input: &mut &[u8]) -> Result<(), StateError> {
        self.0.load(input)?;
        self.1.load(input)
    }
}

/// Values that can be created blank, to be overwritten by [`Persist::load`] (for the
/// elements of vectors and options).
pub trait Blank {
    fn blank() -> Self;
}

macro_rules! blank_default {
    ($($t:ty),*) => {$( impl Blank for $t { fn blank() -> Self { Default::default() } } )*};
}
blank_default!(u8, u16, u32, u64, i8, i16, i32, i64, f32, f64, bool, usize);

impl<T> Blank for Option<T> {
    fn blank() -> Self {
        None
    }
}

impl<T: Blank> Blank for Box<T> {
    fn blank() -> Self {
        Box::new(T::blank())
    }
}

/// The most elements a saved vector may claim, against corrupted lengths.
const MAX_LEN: u64 = 1 << 28;

impl<T: Persist + Blank> Persist for Vec<T> {
    fn save(&self, out: &mut Vec<u8>) {
        (self.len() as u64).save(out);
        for v in self {
            v.save(out);
        }
    }
    fn load(&mut self, input: &mut &[u8]) -> Result<(), StateError> {
        let mut len = 0u64;
        len.load(input)?;
        if len > MAX_LEN || len as usize > input.len() {
            return Err(StateError::Truncated);
        }
        self.clear();
        for _ in 0..len {
            let mut v = T::blank();
            v.load(input)?;
            self.push(v);
        }
        Ok(())
    }
}

impl<T: Persist + Blank> Persist for Option<T> {
    fn save(&self, out: &mut Vec<u8>) {
        match self {
            None => false.save(out),
            Some(v) => {
                true.save(out);
                v.save(out);
            }
        }
    }
    fn load(&mut self, input: &mut &[u8]) -> Result<(), StateError> {
        let mut some = false;
        some.load(input)?;
        *self = if some {
            let mut v = T::blank();
            v.load(input)?;
            Some(v)
        } else {
            None
        };
        Ok(())
    }
}

impl Persist for String {
    fn save(&self, out: &mut Vec<u8>) {
        self.as_bytes().to_vec().save(out);
    }
    fn load(&mut self, input: &mut &[u8]) -> Result<(), StateError> {
        let mut bytes = Vec::<u8>::new();
        bytes.load(input)?;
        *self = String::from_utf8(bytes).map_err(|_| StateError::Invalid("text is not UTF-8"))?;
        Ok(())
    }
}

impl Blank for String {
    fn blank() -> Self {
        String::new()
    }
}

/// Implements [`Persist`] for a struct by saving and loading the listed fields in order.
#[macro_export]
macro_rules! persist_fields {
    ($t:ty { $($f:ident),* $(,)? }) => {
        impl $crate::state::Persist for $t {
            fn save(&self, out: &mut Vec<u8>) {
                $( $crate::state::Persist::save(&self.$f, out); )*
            }
            fn load(&mut self, input: &mut &[u8]) -> Result<(), $crate::state::StateError> {
                $( $crate::state::Persist::load(&mut self.$f, input)?; )*
                Ok(())
            }
        }
    };
}

/// Writes a value as a tagged state (the tag names what it is).
pub fn to_bytes<T: Persist + ?Sized>(tag: &str, value: &T) -> Vec<u8> {
    let mut out = Vec::new();
    tag.to_string().save(&mut out);
    value.save(&mut out);
    out
}

/// Reads a tagged state written by [`to_bytes`] over `value`, checking the tag and that
/// nothing is left over.
pub fn from_bytes<T: Persist + ?Sized>(
    tag: &str,
    value: &mut T,
    mut input: &[u8],
) -> Result<(), StateError> {
    let mut found = String::new();
    found.load(&mut input)?;
    if found != tag {
        return Err(StateError::Invalid("the state is not of the expected kind"));
    }
    value.load(&mut input)?;
    if !input.is_empty() {
        return Err(StateError::TrailingBytes(input.len()));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, Clone, PartialEq, Default)]
    struct Sample {
        a: u8,
        b: i32,
        c: [u16; 3],
        d: Vec<u64>,
        e: Option<bool>,
        f: String,
    }
    persist_fields!(Sample { a, b, c, d, e, f });

    #[test]
    fn round_trip_and_errors() {
        let s =
            Sample { a: 7, b: -5, c: [1, 2, 3], d: vec![9, 10], e: Some(true), f: "pong".into() };
        let bytes = to_bytes("sample", &s);
        let mut back = Sample::default();
        from_bytes("sample", &mut back, &bytes).unwrap();
        assert_eq!(back, s);
        assert_eq!(
            from_bytes("other", &mut back, &bytes),
            Err(StateError::Invalid("the state is not of the expected kind"))
        );
        assert_eq!(
            from_bytes("sample", &mut back, &bytes[..bytes.len() - 1]),
            Err(StateError::Truncated)
        );
        let mut longer = bytes.clone();
        longer.push(0);
        assert_eq!(from_bytes("sample", &mut back, &longer), Err(StateError::TrailingBytes(1)));
    }

    #[test]
    fn huge_claimed_lengths_are_rejected() {
        let mut bytes = Vec::new();
        u64::MAX.save(&mut bytes);
        let mut v: Vec<u8> = Vec::new();
        assert_eq!(v.load(&mut bytes.as_slice()), Err(StateError::Truncated));
    }
}
