//! Fills a replay memory with 84x84 sliding stacks and reports its resident memory (VmRSS) and
//! sampling speed: `cargo run --release -p dqn --example replay_memory -- [transitions]
//! [episode_length]` (defaults 1,000,000 and 40, a life of random Breakout play).

use std::time::Instant;

use dqn::{ObsLayout, ReplayMemory, Rng, SampleBuffers};

fn rss_bytes() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
        .map_or(0, |kb| kb * 1024)
}

fn main() -> Result<(), dqn::DqnError> {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(1_000_000);
    let episode: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(40);
    let layout = ObsLayout { stack: 4, height: 84, width: 84, planes_per_step: 1 };
    let before = rss_bytes();
    let mut mem = ReplayMemory::new(layout, n, 1, Rng::new(1, 2))?;
    let allocated = rss_bytes();
    let plane = layout.plane_len();
    let mut obs = vec![0u8; layout.obs_len()];
    mem.begin(0, &obs)?;
    let started = Instant::now();
    let mut rng = Rng::new(3, 3);
    for t in 0..n {
        // A new frame: distinct bytes so that every page is really written.
        obs.copy_within(plane.., 0);
        let v = (t as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
        for (i, b) in obs[3 * plane..].iter_mut().enumerate() {
            *b = (v >> (i % 8 * 8)) as u8 ^ i as u8;
        }
        let done = t % episode == episode - 1;
        mem.push(0, rng.below(4) as usize, 0.0, done, &obs)?;
        if done {
            let first = obs[3 * plane..].to_vec();
            for j in 0..4 {
                obs[j * plane..(j + 1) * plane].copy_from_slice(&first);
            }
            mem.begin(0, &obs)?;
        }
    }
    let fill = started.elapsed();
    let filled = rss_bytes();
    let mut out = SampleBuffers::new(layout, 32);
    let started = Instant::now();
    let rounds = 2_000;
    for _ in 0..rounds {
        mem.sample(32, &mut out)?;
    }
    let sample = started.elapsed() / rounds;
    println!(
        "{{\"transitions\": {n}, \"held\": {}, \"episode_length\": {episode}, \"rss_before\": {before}, \
         \"rss_after_new\": {allocated}, \"rss_filled\": {filled}, \"rss_filled_gb\": {:.3}, \
         \"frame_bytes\": {}, \"fill_s\": {:.1}, \"sample32_us\": {:.1}}}",
        mem.len(),
        filled as f64 / 1e9,
        n * plane,
        fill.as_secs_f64(),
        sample.as_secs_f64() * 1e6
    );
    Ok(())
}
