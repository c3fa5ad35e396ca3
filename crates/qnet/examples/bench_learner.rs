//! Prints the learner benchmark as one JSON line, the same figures `atari-dqn bench learner
//! --json` reports: `cargo run --release -p qnet --example bench_learner -- [threads] [seconds]`.

fn main() -> Result<(), qnet::QnetError> {
    let mut args = std::env::args().skip(1);
    let threads = args.next().and_then(|a| a.parse().ok()).unwrap_or(2);
    let seconds = args.next().and_then(|a| a.parse().ok()).unwrap_or(10.0);
    let r = qnet::bench::learner(threads, seconds)?;
    println!(
        "{{\"threads\": {threads}, \"updates_per_s\": {:.2}, \"act_per_s\": {:.1}}}",
        r.updates_per_s, r.act_per_s
    );
    Ok(())
}
