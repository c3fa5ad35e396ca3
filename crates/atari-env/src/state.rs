//! Environment states as bytes, so that a stopped training run resumes exactly.
//!
//! Every layer of a composition writes what decides its future (frame buffers, lives,
//! counters, random generators, where it is in its episode) and then its inner layer's, each
//! behind its name, so that a state read into a different composition fails with a clear
//! error instead of restoring nonsense. Caches that are pure functions of that state (the
//! converted observations) are not written: they are recomputed after a load. Like the
//! emulator's states, the format is private to this version of the code.

use atari2600::state::{Persist, StateError};

use crate::EnvError;

/// Writes the name of the layer whose state follows.
pub(crate) fn save_tag(out: &mut Vec<u8>, tag: &str) {
    tag.to_string().save(out);
}

/// Reads a layer name written by [`save_tag`], failing if it names another layer.
pub(crate) fn load_tag(input: &mut &[u8], tag: &'static str) -> Result<(), EnvError> {
    let mut found = String::new();
    found.load(input)?;
    if found != tag {
        return Err(EnvError::StateMismatch { expected: tag.to_string(), found });
    }
    Ok(())
}

/// Writes a byte buffer (a frame, a stack of frames).
pub(crate) fn save_bytes(out: &mut Vec<u8>, bytes: &[u8]) {
    bytes.len().save(out);
    out.extend_from_slice(bytes);
}

/// Reads a buffer written by [`save_bytes`] into `buf`, which must have the saved length
/// (the layer was built with the same shapes).
pub(crate) fn load_bytes(input: &mut &[u8], buf: &mut [u8]) -> Result<(), EnvError> {
    let mut len = 0usize;
    len.load(input)?;
    if len != buf.len() {
        return Err(EnvError::StateMismatch {
            expected: format!("a buffer of {} bytes", buf.len()),
            found: format!("{len} bytes"),
        });
    }
    if input.len() < len {
        return Err(StateError::Truncated.into());
    }
    let (head, rest) = input.split_at(len);
    buf.copy_from_slice(head);
    *input = rest;
    Ok(())
}
