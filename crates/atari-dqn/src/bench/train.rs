//! `atari-dqn bench train`: full DQN training steps per second on Breakout after learning
//! starts, beside CleanRL's `dqn_atari.py` loop doing the same work (`tools/train_bench_cleanrl.py`).
//!
//! Both run CleanRL's pipeline and loop with one environment: the memory fills for
//! `--learning-starts` steps (untimed), then `--steps` steps are timed, each with a batch-1
//! greedy action (ε has decayed to 0.01 by then), an environment step, a store, and every
//! fourth step an update (batch 32, Nature CNN, MSE loss, Adam), on 2 threads.

use std::sync::atomic::AtomicBool;
use std::time::Instant;

use anyhow::{Context, Result};
use atari_env::{EnvPreset, RomImage};
use clap::Args;
use dqn::{AtariVector, Config, ProgressBar, Trainer};

use crate::output::emit;
use crate::reference;

const CLEANRL_BENCH: &str = include_str!("../../../../tools/train_bench_cleanrl.py");
/// The replay memory of the timed runs: large enough not to wrap, small enough to fill fast.
pub(super) const BUFFER: u64 = 20_000;

#[derive(Args)]
pub struct TrainBenchArgs {
    /// Steps timed after learning starts (1 to 10,000,000).
    #[arg(long, default_value_t = 2_000, value_parser = super::steps, allow_negative_numbers = true)]
    steps: u64,
    /// Steps before learning starts (not timed; 32 to 10,000,000).
    #[arg(
        long,
        default_value_t = 5_000,
        value_parser = super::learning_starts,
        allow_negative_numbers = true
    )]
    learning_starts: u64,
    /// Rounds (1 to 100); each runs ours and the reference back to back.
    #[arg(long, default_value_t = 1, value_parser = super::rounds, allow_negative_numbers = true)]
    rounds: usize,
    /// The game trained on (an ALE id); the CleanRL reference loop runs Breakout only.
    #[arg(long, default_value = "breakout", value_name = "ID")]
    game: String,
    /// The training preset timed (`cleanrl`, the one the reference loop matches, or any other:
    /// `rainbow`, `der`, ... are then timed alone, as the CleanRL loop has none of their
    /// components).
    #[arg(long, default_value = "cleanrl")]
    preset: String,
    /// Skip the PyTorch reference even when it is installed.
    #[arg(long)]
    no_reference: bool,
    /// One JSON line instead of a table.
    #[arg(long)]
    json: bool,
}

fn ours(
    rom: &RomImage,
    preset: &str,
    learning_starts: u64,
    steps: u64,
) -> Result<(f64, dqn::StepTimes)> {
    training_rate(rom, preset, &[], learning_starts, steps)
}

/// Milliseconds per step of each part of `times`, over `steps` steps, and what is left of
/// `1 / rate` (logs, checkpoints' bookkeeping, the loop).
fn breakdown(times: &dqn::StepTimes, steps: u64, rate: f64) -> Vec<(&'static str, f64)> {
    let ms = |d: std::time::Duration| d.as_secs_f64() * 1e3 / steps as f64;
    let parts = [
        ("act", ms(times.act)),
        ("env", ms(times.env)),
        ("sample", ms(times.sample)),
        ("update", ms(times.update)),
        ("priorities", ms(times.priorities)),
    ];
    let total = 1e3 / rate;
    let rest = total - parts.iter().map(|p| p.1).sum::<f64>();
    parts.into_iter().chain([("other", rest.max(0.0))]).collect()
}

/// Steps per second of our trainer with preset `preset` (and `overrides`) on one environment,
/// timed over `steps` steps after `learning_starts` steps of filling a `BUFFER`-sized memory,
/// with ε already at its final value, and no checkpoint on the way; and where the timed
/// steps' time went.
pub(super) fn training_rate(
    rom: &RomImage,
    preset: &str,
    overrides: &[&str],
    learning_starts: u64,
    steps: u64,
) -> Result<(f64, dqn::StepTimes)> {
    let mut config = Config::preset(preset)?;
    let mut settings = vec![
        format!("learning_starts={learning_starts}"),
        format!("exploration_steps={learning_starts}"),
        format!("total_steps={}", learning_starts + steps),
        format!("buffer_size={BUFFER}"),
        format!("checkpoint_every={}", 10 * (learning_starts + steps)),
        "num_envs=1".to_string(),
    ];
    settings.extend(overrides.iter().map(|s| s.to_string()));
    config.apply_overrides(&settings)?;
    let env_preset: EnvPreset = config
        .env_preset
        .atari()
        .with_context(|| format!("preset {preset} does not train on an Atari game"))?;
    let dir = std::env::temp_dir().join(format!("atari-dqn-bench-train-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let env = AtariVector::new(rom, env_preset, 1, config.threads, config.fire_starts)?;
    let result = (|| {
        let mut trainer = Trainer::new(config, env, &dir)?;
        let stop = AtomicBool::new(false);
        let mut quiet = ProgressBar::with(false);
        trainer.train_until(learning_starts, &stop, &mut quiet)?;
        let before = trainer.step_times();
        let started = Instant::now();
        trainer.train_until(learning_starts + steps, &stop, &mut quiet)?;
        let rate = steps as f64 / started.elapsed().as_secs_f64();
        let after = trainer.step_times();
        let times = dqn::StepTimes {
            act: after.act - before.act,
            env: after.env - before.env,
            sample: after.sample - before.sample,
            update: after.update - before.update,
            priorities: after.priorities - before.priorities,
        };
        Ok::<_, dqn::DqnError>((rate, times))
    })();
    let _ = std::fs::remove_dir_all(&dir);
    Ok(result?)
}

pub fn run(args: TrainBenchArgs) -> Result<()> {
    // A bad ATARI_DQN_KERNELS is refused before anything is measured.
    qnet::kernels::select()?;
    let id = atari_roms::parse_game_id(&args.game)?;
    let game = id.rom.id;
    let rom =
        atari_roms::RomDir::default_location().load_or_install(game, |m| say!("note: {m}"))?;
    let rom = RomImage::from(&rom);
    // An unknown preset is refused before anything is measured.
    Config::preset(&args.preset)?;
    let modules = "torch, stable_baselines3, gymnasium, ale_py";
    let comparable = args.preset == "cleanrl" && game == "breakout";
    if !comparable && !args.no_reference {
        say!(
            "note: the CleanRL reference loop is DQN's on Breakout; preset {} on {game} is timed \
             alone",
            args.preset
        );
    }
    let with_reference = comparable && !args.no_reference && reference::has_module(modules);
    if !with_reference && comparable && !args.no_reference {
        say!(
            "note: {} cannot import {modules}; measuring ours only (set ATARI_DQN_PYTHON, e.g. to the .venv/bin/python that tools/make_venv.sh builds)",
            reference::python().to_string_lossy()
        );
    }
    let (mut mine, mut theirs, mut parts) = (Vec::new(), Vec::new(), Vec::new());
    for round in 1..=args.rounds {
        let (rate, times) = ours(&rom, &args.preset, args.learning_starts, args.steps)?;
        say!("round {round}: ours {rate:.1} steps/s");
        mine.push(rate);
        parts.push(breakdown(&times, args.steps, rate));
        if with_reference {
            let argv = vec![
                "--learning-starts".to_string(),
                args.learning_starts.to_string(),
                "--steps".into(),
                args.steps.to_string(),
                "--buffer-size".into(),
                BUFFER.to_string(),
                "--exploration-steps".into(),
                args.learning_starts.to_string(),
            ];
            let line = reference::run_script("tools/train_bench_cleanrl.py", CLEANRL_BENCH, &argv)?;
            let rate = reference::json_number(&line, "steps_per_s").with_context(|| {
                format!("unexpected output from tools/train_bench_cleanrl.py: {line}")
            })?;
            say!("round {round}: CleanRL loop {rate:.1} steps/s");
            theirs.push(rate);
        }
    }
    let ours_rate = super::median(mine.clone());
    // Each part's median over the rounds, in ms per step.
    let parts: Vec<(&str, f64)> = (0..parts[0].len())
        .map(|k| (parts[0][k].0, super::median(parts.iter().map(|p| p[k].1).collect())))
        .collect();
    let reference_rate = (!theirs.is_empty()).then(|| super::median(theirs.clone()));
    let ratio = reference_rate.map(|r| ours_rate / r);
    let text = if args.json {
        let list = |v: &[f64]| v.iter().map(|x| format!("{x:.2}")).collect::<Vec<_>>().join(", ");
        let mut line = format!(
            "{{\"game\": \"{game}\", \"preset\": \"{}\", \"kernels\": \"{}\", \"learning_starts\": {}, \"steps\": {}, \"rounds\": {}, \"steps_per_s\": {ours_rate:.2}, \"steps_per_s_rounds\": [{}], \"ms_per_step\": {{{}}}",
            args.preset,
            qnet::kernels::active(),
            args.learning_starts,
            args.steps,
            args.rounds,
            list(&mine),
            parts.iter().map(|(k, v)| format!("\"{k}\": {v:.4}")).collect::<Vec<_>>().join(", ")
        );
        if let (Some(r), Some(x)) = (reference_rate, ratio) {
            line += &format!(
                ", \"cleanrl_steps_per_s\": {r:.2}, \"cleanrl_steps_per_s_rounds\": [{}], \"ratio\": {x:.3}",
                list(&theirs)
            );
        }
        line + "}\n"
    } else {
        let mut t = format!(
            "Training (preset {}) on {game}, 1 env, after {} steps of filling, {} steps timed, median of {} round(s), {} matrix products\n",
            args.preset, args.learning_starts, args.steps, args.rounds, qnet::kernels::active()
        );
        t += &format!("  ours:          {ours_rate:8.1} steps/s\n");
        t += "  where a step's time goes (ms per step, medians):";
        for (k, v) in &parts {
            t += &format!(" {k} {v:.3},");
        }
        t.pop();
        t.push('\n');
        if let (Some(r), Some(x)) = (reference_rate, ratio) {
            t += &format!("  CleanRL loop:  {r:8.1} steps/s\n  ratio:         {x:8.2}x\n");
        }
        t
    };
    emit(&text)
}
