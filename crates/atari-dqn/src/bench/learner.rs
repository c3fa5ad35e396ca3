//! `atari-dqn bench learner`: DQN updates and batch-1 actions of the Nature CNN, beside
//! PyTorch when it is installed.

use anyhow::Result;
use clap::Args;

use crate::output::emit;
use crate::reference;

const TORCH_BENCH: &str = include_str!("../../../../tools/qnet_bench_torch.py");

#[derive(Args)]
pub struct LearnerArgs {
    /// Threads for both engines (PyTorch's `set_num_threads`).
    #[arg(long, default_value_t = 2, value_parser = super::threads, allow_negative_numbers = true)]
    threads: usize,
    /// Seconds per engine (half on updates, half on actions; above 0, at most a day).
    #[arg(long, default_value_t = 10.0, value_parser = super::seconds, allow_negative_numbers = true)]
    seconds: f64,
    /// Skip PyTorch even when it is installed.
    #[arg(long)]
    no_reference: bool,
    /// One JSON line: {"updates_per_s": .., "act_per_s": ..} (ours), plus the reference's.
    #[arg(long)]
    json: bool,
}

pub fn run(args: LearnerArgs) -> Result<()> {
    let ours = qnet::bench::learner(args.threads, args.seconds)?;
    let torch = if !args.no_reference && reference::has_module("torch") {
        let line = reference::run_script(
            "tools/qnet_bench_torch.py",
            TORCH_BENCH,
            &[
                "--threads".into(),
                args.threads.to_string(),
                "--seconds".into(),
                args.seconds.to_string(),
            ],
        )?;
        Some((
            reference::json_number(&line, "updates_per_s"),
            reference::json_number(&line, "act_per_s"),
        ))
    } else {
        if !args.no_reference && !args.json {
            say!(
                "note: torch is not importable by {}; measuring ours only (set ATARI_DQN_PYTHON)",
                reference::python().to_string_lossy()
            );
        }
        None
    };
    let (tu, ta) = torch.unwrap_or((None, None));
    if args.json {
        let num = |v: Option<f64>| v.map_or("null".into(), |v| format!("{v:.2}"));
        emit(&format!(
            "{{\"updates_per_s\": {:.2}, \"act_per_s\": {:.1}, \"torch_updates_per_s\": {}, \"torch_act_per_s\": {}}}\n",
            ours.updates_per_s,
            ours.act_per_s,
            num(tu),
            num(ta)
        ))
    } else {
        let ratio = |o: f64, t: Option<f64>| t.map_or("-".into(), |t| format!("{:.2}x", o / t));
        let num = |v: Option<f64>| v.map_or("-".into(), |v| format!("{v:.1}"));
        emit(&format!(
            "Nature CNN, 4 actions, {} threads\n{:<28} {:>10} {:>10} {:>8}\n{:<28} {:>10.1} {:>10} {:>8}\n{:<28} {:>10.1} {:>10} {:>8}\n",
            args.threads,
            "",
            "ours",
            "PyTorch",
            "ratio",
            "updates/s (batch 32, Adam)",
            ours.updates_per_s,
            num(tu),
            ratio(ours.updates_per_s, tu),
            "batch-1 actions/s",
            ours.act_per_s,
            num(ta),
            ratio(ours.act_per_s, ta),
        ))
    }
}
