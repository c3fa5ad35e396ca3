//! The Mersenne Twister (MT19937) that Stella's `Random` class wraps.
//!
//! ALE uses `std::mt19937` twice: seeded with `system_random_seed` (4753849) to fill RAM and the
//! RIOT timer at power-on, and seeded with `random_seed` for sticky actions. Matching ALE means
//! drawing exactly the same 32-bit words in the same order, so this is the reference algorithm
//! (Matsumoto and Nishimura, 1998) with `std::mt19937`'s seeding.

const N: usize = 624;
const M: usize = 397;

/// `std::mt19937`: same seeding, same output stream.
#[derive(Clone)]
pub struct Mt19937 {
    state: [u32; N],
    index: usize,
}

impl std::fmt::Debug for Mt19937 {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Mt19937").field("index", &self.index).finish_non_exhaustive()
    }
}

impl Mt19937 {
    pub fn new(seed: u32) -> Self {
        let mut state = [0u32; N];
        state[0] = seed;
        for i in 1..N {
            let prev = state[i - 1];
            state[i] = 1_812_433_253u32.wrapping_mul(prev ^ (prev >> 30)).wrapping_add(i as u32);
        }
        Mt19937 { state, index: N }
    }

    fn twist(&mut self) {
        for i in 0..N {
            let y = (self.state[i] & 0x8000_0000) | (self.state[(i + 1) % N] & 0x7fff_ffff);
            let mut next = self.state[(i + M) % N] ^ (y >> 1);
            if y & 1 != 0 {
                next ^= 0x9908_b0df;
            }
            self.state[i] = next;
        }
        self.index = 0;
    }

    /// The next 32-bit output (`Random::next`).
    pub fn next_u32(&mut self) -> u32 {
        if self.index >= N {
            self.twist();
        }
        let mut y = self.state[self.index];
        self.index += 1;
        y ^= y >> 11;
        y ^= (y << 7) & 0x9d2c_5680;
        y ^= (y << 15) & 0xefc6_0000;
        y ^ (y >> 18)
    }

    /// A double in [0, 1): `Random::nextDouble`, i.e. `mt() / (max + 1.0)`.
    pub fn next_f64(&mut self) -> f64 {
        self.next_u32() as f64 / 4_294_967_296.0
    }

    /// The raw generator state, for checkpoints.
    pub fn state(&self) -> (&[u32; N], usize) {
        (&self.state, self.index)
    }

    /// Rebuilds a generator from [`Mt19937::state`]; `None` if the index is out of range.
    pub fn from_state(state: [u32; N], index: usize) -> Option<Self> {
        (index <= N).then_some(Mt19937 { state, index })
    }
}

impl crate::state::Persist for Mt19937 {
    fn save(&self, out: &mut Vec<u8>) {
        self.state.save(out);
        self.index.save(out);
    }
    fn load(&mut self, input: &mut &[u8]) -> Result<(), crate::state::StateError> {
        self.state.load(input)?;
        self.index.load(input)?;
        if self.index > N {
            return Err(crate::state::StateError::Invalid("the RNG index is out of range"));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_std_mt19937() {
        // The C++ standard requires the 10000th output of a default-seeded (5489) mt19937 to be
        // 4123659995 ([rand.predef]).
        let mut mt = Mt19937::new(5489);
        let mut last = 0;
        for _ in 0..10_000 {
            last = mt.next_u32();
        }
        assert_eq!(last, 4_123_659_995);
        let mut mt = Mt19937::new(5489);
        assert_eq!(mt.next_u32(), 3_499_211_612);
    }

    #[test]
    fn doubles_are_in_unit_interval() {
        let mut mt = Mt19937::new(0);
        for _ in 0..1000 {
            let d = mt.next_f64();
            assert!((0.0..1.0).contains(&d));
        }
    }
}
