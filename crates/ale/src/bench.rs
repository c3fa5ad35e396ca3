//! Emulation throughput: frames per second on one core under random actions, the workload
//! `atari-dqn bench emulator` measures against ALE itself.

use std::time::{Duration, Instant};

use crate::{Ale, AleError, AleSettings, ALL_ACTIONS};

/// A small, fast PRNG for choosing actions (the choice is not part of what is compared).
#[derive(Debug, Clone)]
pub struct XorShift(u64);

impl XorShift {
    pub fn new(seed: u64) -> Self {
        XorShift(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1)
    }
    pub fn next_u64(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        self.0 = x;
        x
    }
    pub fn below(&mut self, n: u64) -> u64 {
        ((self.next_u64() >> 32) * n) >> 32
    }
}

/// Result of one throughput run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Throughput {
    pub frames: u64,
    pub seconds: f64,
}

impl Throughput {
    pub fn per_second(&self) -> f64 {
        self.frames as f64 / self.seconds
    }
}

/// Plays uniformly random actions from the full action set (sticky actions off, reset on game
/// over, like ALE's own benchmark loop) for about `duration`. With `draw` false no frame is
/// drawn, since none is looked at; emulation is otherwise unchanged.
pub fn random_play(
    rom: &[u8],
    md5: &str,
    duration: Duration,
    seed: u64,
    draw: bool,
) -> Result<Throughput, AleError> {
    let settings = AleSettings { repeat_action_probability: 0.0, ..Default::default() };
    let mut ale = Ale::new(rom, md5, settings)?;
    ale.set_drawing(draw);
    let mut rng = XorShift::new(seed);
    let start = Instant::now();
    let mut frames = 0u64;
    loop {
        for _ in 0..500 {
            let a = ALL_ACTIONS[rng.below(18) as usize];
            ale.act(a, 1.0);
            frames += 1;
            if ale.is_terminal() {
                ale.reset_game()?;
            }
        }
        let elapsed = start.elapsed();
        if elapsed >= duration {
            return Ok(Throughput { frames, seconds: elapsed.as_secs_f64() });
        }
    }
}
