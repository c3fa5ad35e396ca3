//! `atari-dqn sweep`: the runs of a spec (games x seeds x presets x `[set]` grids) on this
//! machine or as a Slurm job array, each trained and then evaluated (see the `sweep` crate).

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use anyhow::{bail, Context, Result};
use clap::{Args, ValueEnum};
use sweep::local::{run_local, LocalOptions};
use sweep::slurm::{self, SlurmOptions};
use sweep::task::{run_task, Children, Outcome};
use sweep::Spec;

use crate::output::emit;
use crate::signals::StopSignals;

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Backend {
    Local,
    Slurm,
}

#[derive(Args)]
pub struct SweepArgs {
    /// The spec: root, games, seeds, presets, eval_episodes and an optional [set] grid.
    #[arg(value_name = "SPEC.toml")]
    spec: PathBuf,
    /// Where the runs go: this machine, or a Slurm job array (one task per run).
    #[arg(long, value_enum, default_value = "local")]
    backend: Backend,
    /// Runs at once [default: cores / threads per run] (Slurm: the array's task limit).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..), allow_negative_numbers = true)]
    jobs: Option<u64>,
    /// Slurm: print the batch script instead of submitting it.
    #[arg(long)]
    dry_run: bool,
    /// Show each run's state (finished, running, failed, pending) and exit.
    #[arg(long)]
    status: bool,
    /// Slurm partition (sbatch --partition).
    #[arg(long, value_name = "NAME")]
    partition: Option<String>,
    /// Slurm time limit per task (sbatch --time, e.g. 24:00:00).
    #[arg(long, value_name = "TIME")]
    time: Option<String>,
    /// Slurm CPUs per task (sbatch --cpus-per-task) [default: the runs' threads].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(0..), allow_negative_numbers = true)]
    cpus_per_task: Option<u32>,
    /// Slurm memory per node (sbatch --mem, e.g. 16G).
    #[arg(long, value_name = "SIZE")]
    mem: Option<String>,
    /// Run the spec's run number I only (what each Slurm array task does).
    #[arg(long, value_name = "I", hide = true, value_parser = crate::numbers::within(0, u32::MAX as u64), allow_negative_numbers = true)]
    task: Option<u64>,
}

pub fn run(args: SweepArgs) -> Result<ExitCode> {
    let spec = Spec::read(&args.spec)?;
    if args.status {
        emit(&sweep::status(&spec))?;
        return Ok(ExitCode::SUCCESS);
    }
    if args.dry_run && args.backend != Backend::Slurm {
        bail!("--dry-run prints the Slurm batch script: add --backend slurm");
    }
    let exe = std::env::current_exe().context("cannot find the atari-dqn binary itself")?;
    if let Some(i) = args.task {
        return task(&spec, i as usize, &exe);
    }
    match args.backend {
        Backend::Local => {
            let signals =
                StopSignals::install("stopping the runs; each writes a checkpoint first")?;
            let options = LocalOptions {
                jobs: args.jobs.map_or_else(|| LocalOptions::default_jobs(&spec), |j| j as usize),
                progress_every: Duration::from_secs(10),
            };
            let tally = run_local(&spec, &exe, &options, signals.flag(), &mut |l| say!("{l}"))?;
            emit(&format!("{}\n", tally.line()))?;
            if signals.stopped() {
                say!("continue with: atari-dqn sweep {}", args.spec.display());
                return Ok(ExitCode::from(signals.exit_status()));
            }
            // A sweep is done when every run is finished; one that is not (a failure, runs
            // held by another process) exits 1, so that scripts do not take it for done.
            let done = tally.skipped + tally.finished == tally.total;
            Ok(if done { ExitCode::SUCCESS } else { ExitCode::FAILURE })
        }
        Backend::Slurm => {
            let spec_path = std::fs::canonicalize(&args.spec)
                .with_context(|| format!("cannot resolve {}", args.spec.display()))?;
            let options = SlurmOptions {
                partition: args.partition,
                time: args.time,
                cpus_per_task: args.cpus_per_task,
                mem: args.mem,
                jobs: args.jobs.map(|j| j as usize),
            };
            let Some(script) = slurm::script(&spec, &spec_path, &exe, &options) else {
                emit("every run is finished; nothing to submit\n")?;
                return Ok(ExitCode::SUCCESS);
            };
            if args.dry_run {
                emit(&script)?;
            } else {
                let id = slurm::submit(&spec, &script)?;
                emit(&format!(
                    "submitted job array {id} ({}); follow it with `atari-dqn sweep {} --status` \
                     or squeue\n",
                    spec.records().join("sweep.sbatch").display(),
                    args.spec.display()
                ))?;
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}

/// One run (a Slurm array task): its exit status is 0 when finished, 128 + the signal when
/// stopped (the batch script requeues it), 1 when it failed.
fn task(spec: &Spec, index: usize, exe: &std::path::Path) -> Result<ExitCode> {
    let runs = spec.runs();
    let Some(run) = runs.get(index) else {
        bail!(
            "the spec has {} runs (0 to {}), not a run {index}",
            runs.len(),
            runs.len().saturating_sub(1)
        );
    };
    let signals = StopSignals::install("the run writes a checkpoint, then stops")?;
    say!("task {index}: {}", run.name);
    match run_task(spec, run, exe, signals.flag(), Children::Scheduler, &mut |_| {})? {
        Outcome::Finished(mean) => {
            say!("finished {}: final evaluation mean score {mean}", run.name);
            Ok(ExitCode::SUCCESS)
        }
        Outcome::Stopped(code) => {
            say!("stopped {} with a checkpoint; its next start resumes it", run.name);
            Ok(ExitCode::from(code))
        }
        Outcome::Failed(why) => bail!("{}: {why}", run.name),
    }
}
