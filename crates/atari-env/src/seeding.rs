//! numpy's seeding, reproduced: `SeedSequence`, the `PCG64` bit generator and
//! `Generator.integers`.
//!
//! ale-py derives everything random from one integer: `reset(seed=s)` hashes `s` with
//! `np.random.SeedSequence(s).generate_state(2)` into the seed of the env's own generator
//! (`np_random`, a `Generator(PCG64(SeedSequence(np_seed)))`, which the no-op resets of
//! Gymnasium and SB3 draw from) and the seed of ALE's sticky-action RNG. Matching ale-py for
//! every seed therefore means matching numpy bit for bit, so this module follows numpy 2.x
//! (`bit_generator.pyx`, `pcg64.h`, `distributions.c`) exactly; the fixtures in
//! `tests/fixtures/seeding.json` were recorded with numpy itself.

use std::hash::{BuildHasher, Hasher};

use atari2600::state::Persist;

const POOL_SIZE: usize = 4;
const INIT_A: u32 = 0x43b0_d7e5;
const MULT_A: u32 = 0x931e_8875;
const INIT_B: u32 = 0x8b51_f9dd;
const MULT_B: u32 = 0x58f3_8ded;
const MIX_MULT_L: u32 = 0xca01_f9dd;
const MIX_MULT_R: u32 = 0x4973_f715;
const XSHIFT: u32 = 16;

/// numpy's `SeedSequence` (no spawn key): a 128-bit pool mixed from the entropy words.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SeedSequence {
    pool: [u32; POOL_SIZE],
}

fn hashmix(value: u32, hash_const: &mut u32) -> u32 {
    let mut v = value ^ *hash_const;
    *hash_const = hash_const.wrapping_mul(MULT_A);
    v = v.wrapping_mul(*hash_const);
    v ^ (v >> XSHIFT)
}

fn mix(x: u32, y: u32) -> u32 {
    let r = MIX_MULT_L.wrapping_mul(x).wrapping_sub(MIX_MULT_R.wrapping_mul(y));
    r ^ (r >> XSHIFT)
}

impl SeedSequence {
    /// `SeedSequence(entropy)` for a non-negative integer entropy. numpy splits the integer
    /// into little-endian 32-bit words (at least one), which is what makes e.g. `2**32` and
    /// `1` different seeds.
    pub fn new(entropy: u128) -> SeedSequence {
        let mut words = [0u32; 4];
        let mut len = 0;
        let mut n = entropy;
        loop {
            words[len] = n as u32;
            len += 1;
            n >>= 32;
            if n == 0 {
                break;
            }
        }
        SeedSequence::from_words(&words[..len])
    }

    /// `SeedSequence(None)`: fresh entropy, as numpy draws 128 bits from the OS. Each call
    /// uses a new randomly keyed hasher of the standard library, the only OS-seeded source
    /// `std` offers.
    pub fn from_entropy() -> SeedSequence {
        let state = std::collections::hash_map::RandomState::new();
        let mut a = state.build_hasher();
        a.write_u8(0);
        let mut b = state.build_hasher();
        b.write_u8(1);
        SeedSequence::new(((a.finish() as u128) << 64) | b.finish() as u128)
    }

    fn from_words(entropy: &[u32]) -> SeedSequence {
        let mut pool = [0u32; POOL_SIZE];
        let mut hash_const = INIT_A;
        for (i, slot) in pool.iter_mut().enumerate() {
            *slot = hashmix(entropy.get(i).copied().unwrap_or(0), &mut hash_const);
        }
        for src in 0..POOL_SIZE {
            for dst in 0..POOL_SIZE {
                if src != dst {
                    let h = hashmix(pool[src], &mut hash_const);
                    pool[dst] = mix(pool[dst], h);
                }
            }
        }
        for &word in entropy.iter().skip(POOL_SIZE) {
            for slot in pool.iter_mut() {
                *slot = mix(*slot, hashmix(word, &mut hash_const));
            }
        }
        SeedSequence { pool }
    }

    /// `generate_state(N)` with `dtype=np.uint32`.
    pub fn generate_state<const N: usize>(&self) -> [u32; N] {
        let mut out = [0u32; N];
        let mut hash_const = INIT_B;
        for (i, o) in out.iter_mut().enumerate() {
            let mut v = self.pool[i % POOL_SIZE] ^ hash_const;
            hash_const = hash_const.wrapping_mul(MULT_B);
            v = v.wrapping_mul(hash_const);
            *o = v ^ (v >> XSHIFT);
        }
        out
    }

    /// `generate_state(4, np.uint64)`: pairs of words, low word first.
    fn generate_state_u64x4(&self) -> [u64; 4] {
        let w: [u32; 8] = self.generate_state();
        std::array::from_fn(|i| w[2 * i] as u64 | ((w[2 * i + 1] as u64) << 32))
    }
}

const PCG_MULTIPLIER: u128 = (2_549_297_995_355_413_924u128 << 64) | 4_865_540_595_714_422_341;

/// numpy's `PCG64` (PCG XSL-RR 128/64), with numpy's buffered 32-bit draws.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Pcg64 {
    state: u128,
    inc: u128,
    /// The upper half of the last 64-bit draw, kept for the next 32-bit draw.
    spare_u32: Option<u32>,
}

impl Pcg64 {
    /// `PCG64(seed_sequence)`.
    pub fn new(seq: &SeedSequence) -> Pcg64 {
        let v = seq.generate_state_u64x4();
        let init_state = ((v[0] as u128) << 64) | v[1] as u128;
        let init_seq = ((v[2] as u128) << 64) | v[3] as u128;
        let mut rng = Pcg64 { state: 0, inc: (init_seq << 1) | 1, spare_u32: None };
        rng.advance();
        rng.state = rng.state.wrapping_add(init_state);
        rng.advance();
        rng
    }

    fn advance(&mut self) {
        self.state = self.state.wrapping_mul(PCG_MULTIPLIER).wrapping_add(self.inc);
    }

    /// `random_raw()`: one 64-bit output.
    pub fn next_u64(&mut self) -> u64 {
        self.advance();
        let xored = ((self.state >> 64) as u64) ^ (self.state as u64);
        xored.rotate_right((self.state >> 122) as u32)
    }

    /// numpy's `next_uint32`: the low half of a 64-bit draw, then its high half.
    pub fn next_u32(&mut self) -> u32 {
        if let Some(v) = self.spare_u32.take() {
            return v;
        }
        let v = self.next_u64();
        self.spare_u32 = Some((v >> 32) as u32);
        v as u32
    }
}

/// `Generator.integers` was given an empty range.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("integers({low}, {high}): low must be less than high")]
pub struct EmptyRange {
    pub low: i64,
    pub high: i64,
}

/// numpy's `Generator` over `PCG64`: the part of its API the environments use.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Generator {
    bits: Pcg64,
}

impl Generator {
    pub fn new(bits: Pcg64) -> Generator {
        Generator { bits }
    }

    /// `integers(low, high)` (int64, `high` excluded), one scalar draw: numpy's Lemire
    /// rejection sampling, on 32-bit draws when the range fits in 32 bits.
    pub fn integers(&mut self, low: i64, high: i64) -> Result<i64, EmptyRange> {
        if low >= high {
            return Err(EmptyRange { low, high });
        }
        let range = (high as u64).wrapping_sub(1).wrapping_sub(low as u64);
        let offset = low as u64;
        let draw = if range == 0 {
            0
        } else if range < u32::MAX as u64 {
            self.lemire_u32(range as u32) as u64
        } else if range == u32::MAX as u64 {
            self.bits.next_u32() as u64
        } else if range == u64::MAX {
            self.bits.next_u64()
        } else {
            self.lemire_u64(range)
        };
        Ok(offset.wrapping_add(draw) as i64)
    }

    fn lemire_u32(&mut self, range: u32) -> u32 {
        let excl = range + 1;
        let mut m = self.bits.next_u32() as u64 * excl as u64;
        let mut leftover = m as u32;
        if leftover < excl {
            let threshold = (u32::MAX - range) % excl;
            while leftover < threshold {
                m = self.bits.next_u32() as u64 * excl as u64;
                leftover = m as u32;
            }
        }
        (m >> 32) as u32
    }

    fn lemire_u64(&mut self, range: u64) -> u64 {
        let excl = range + 1;
        let mut m = self.bits.next_u64() as u128 * excl as u128;
        let mut leftover = m as u64;
        if leftover < excl {
            let threshold = (u64::MAX - range) % excl;
            while leftover < threshold {
                m = self.bits.next_u64() as u128 * excl as u128;
                leftover = m as u64;
            }
        }
        (m >> 64) as u64
    }

    pub fn bit_generator(&mut self) -> &mut Pcg64 {
        &mut self.bits
    }
}

/// Gymnasium's `seeding.np_random(seed)`: `Generator(PCG64(SeedSequence(seed)))`.
pub fn np_random(seed: u128) -> Generator {
    Generator::new(Pcg64::new(&SeedSequence::new(seed)))
}

/// The two seeds ale-py's `AtariEnv.seed_game(seed)` derives: the seed of `np_random` and
/// ALE's `random_seed` (numpy's `int32` cast of the second word keeps its bits, and ALE
/// seeds its `mt19937` with them as unsigned).
pub fn atari_seeds(seq: &SeedSequence) -> (u32, u32) {
    let [np_seed, ale_seed] = seq.generate_state::<2>();
    (np_seed, ale_seed)
}

impl Persist for Generator {
    fn save(&self, out: &mut Vec<u8>) {
        let b = &self.bits;
        for v in [b.state, b.inc] {
            ((v >> 64) as u64).save(out);
            (v as u64).save(out);
        }
        b.spare_u32.save(out);
    }

    fn load(&mut self, input: &mut &[u8]) -> Result<(), atari2600::state::StateError> {
        let mut words = [0u64; 4];
        words.load(input)?;
        let mut spare = None;
        spare.load(input)?;
        self.bits = Pcg64 {
            state: ((words[0] as u128) << 64) | words[1] as u128,
            inc: ((words[2] as u128) << 64) | words[3] as u128,
            spare_u32: spare,
        };
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn entropy_words_follow_the_integer_not_its_width() {
        // numpy treats 0 as one zero word and 2**32 as the words [0, 1].
        assert_ne!(SeedSequence::new(0), SeedSequence::new(1 << 32));
        assert_ne!(SeedSequence::new(1), SeedSequence::new(1 << 32));
        assert_eq!(SeedSequence::new(7), SeedSequence::from_words(&[7]));
        assert_eq!(SeedSequence::new(5 << 64 | 3), SeedSequence::from_words(&[3, 0, 5]));
    }

    #[test]
    fn integers_stays_in_range_and_rejects_empty_ranges() {
        let mut g = np_random(3);
        for _ in 0..1000 {
            let v = g.integers(1, 31).unwrap();
            assert!((1..31).contains(&v));
        }
        assert_eq!(g.integers(5, 6), Ok(5));
        assert_eq!(g.integers(4, 4), Err(EmptyRange { low: 4, high: 4 }));
        let v = g.integers(i64::MIN, i64::MAX).unwrap();
        assert!(v < i64::MAX);
    }

    #[test]
    fn fresh_entropy_differs_between_calls() {
        assert_ne!(SeedSequence::from_entropy(), SeedSequence::from_entropy());
    }
}
