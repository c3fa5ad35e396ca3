//! Renders a sample training-curve figure: two agents over three seeds each, averaged per
//! 100,000 steps, mean with min-max band, plus a flat baseline.
//!
//! `cargo run --release -p plot --example training_curves -- [OUT.png] [WIDTH] [HEIGHT]`

use plot::stats::{aggregate, bucket_mean, Spread};
use plot::{Chart, Series};

/// Noisy episode returns of a learner that improves like `ceiling / (1 + e^-(t - mid))`.
fn run(seed: u64, ceiling: f64, mid: f64) -> Vec<(f64, f64)> {
    let mut state = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut noise = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut t = 0.0;
    let mut out = Vec::new();
    while t < 10e6 {
        t += 2_000.0 + 6_000.0 * noise();
        let progress = 1.0 / (1.0 + (-(t - mid) / 1.2e6).exp());
        let ret = 1.5 + ceiling * progress * (0.6 + 0.8 * noise());
        out.push((t, ret));
    }
    out
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let path = args.next().unwrap_or_else(|| "training_curves.png".into());
    let width = args.next().map(|s| s.parse()).transpose()?.unwrap_or(1000);
    let height = args.next().map(|s| s.parse()).transpose()?.unwrap_or(600);

    let grid: Vec<f64> = (1..=100).map(|k| k as f64 * 100_000.0).collect();
    let agent = |name: &str, ceiling: f64, mid: f64, seed0: u64| {
        let runs: Vec<Vec<(f64, f64)>> =
            (0..3).map(|s| bucket_mean(&run(seed0 + s, ceiling, mid), 100_000.0)).collect();
        Series::from_aggregate(name, &aggregate(&runs, &grid), Spread::MinMax)
    };
    Chart::new("Breakout: DQN vs Double DQN")
        .x_label("environment steps")
        .y_label("mean episode return per 100k steps")
        .series(agent("DQN (3 seeds)", 250.0, 4.5e6, 1))
        .series(agent("Double DQN (3 seeds)", 330.0, 4.0e6, 11))
        .series(Series::line("random agent", [(0.0, 1.7), (10e6, 1.7)]))
        .render(width, height)
        .save_png(&path)?;
    println!("wrote {path}");
    Ok(())
}
