//! atari-dqn's integration tests, one binary: each module is one file of tests (the tests that
//! count allocations keep binaries of their own, so that nothing else allocates beside them).

use std::process::Command;

use test_support::Ran;

mod bench_cli;
mod eval_cli;
mod export_cli;
mod games_cli;
mod plot_cli;
mod roms_cli;
mod saliency_cli;
mod slurm_cli;
mod summarize_cli;
mod sweep_cli;
mod trace_cli;
mod train_cli;

/// The binary under test with `args`.
fn atari_dqn(args: &[&str]) -> Command {
    test_support::command(env!("CARGO_BIN_EXE_atari-dqn"), args)
}

/// Runs `c`: whether it succeeded, its stdout and its stderr (a panic in it fails the test).
fn run(c: &mut Command) -> (bool, String, String) {
    let Ran { code, stdout, stderr } = test_support::run(c);
    (code == Some(0), stdout, stderr)
}

/// [`run`] with the exit code.
fn run_status(c: &mut Command) -> (Option<i32>, String, String) {
    let Ran { code, stdout, stderr } = test_support::run(c);
    (code, stdout, stderr)
}

/// [`run`] of the binary with `args`.
fn output(args: &[&str]) -> (bool, String, String) {
    run(&mut atari_dqn(args))
}

/// [`run_status`] of the binary with `args`.
fn status_output(args: &[&str]) -> (Option<i32>, String, String) {
    run_status(&mut atari_dqn(args))
}

/// The smallest real Atari run: the default preset's Nature CNN for 150 steps, a few updates
/// and a checkpoint.
const ATARI_BUDGET: &[&str] = &[
    "--set",
    "fire_starts=0",
    "--set",
    "buffer_size=1000",
    "--set",
    "learning_starts=100",
    "--set",
    "total_steps=150",
    "--set",
    "checkpoint_every=100",
];
