//! `atari-dqn sweep` with tiny real runs (a few hundred steps of Breakout and Pong): it runs
//! every run and evaluates it, skips finished runs when run again, resumes a run its SIGTERM
//! interrupted from that run's checkpoint, records a failed run without stopping the others,
//! reports each state with --status, feeds `summarize`, and writes the Slurm batch script.

use crate::status_output;
use std::fs;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// A spec of tiny runs: the report's pipeline, 300 steps, one evaluation game.
fn write_spec(dir: &Path, games: &str, seeds: &str, total_steps: u64) -> String {
    let spec = dir.join("spec.toml");
    let text = format!(
        "root = \"runs\"\ngames = {games}\nseeds = {seeds}\npresets = [\"report-run1\"]\n\
         eval_episodes = 1\n\n[set]\ntotal_steps = {total_steps}\nlearning_starts = 100\n\
         buffer_size = 2000\nthreads = 1\nlog_every_updates = 5\n"
    );
    fs::write(&spec, text).unwrap();
    spec.to_str().unwrap().to_string()
}

fn modified(p: &Path) -> std::time::SystemTime {
    fs::metadata(p).unwrap().modified().unwrap()
}

#[test]
fn a_sweep_runs_skips_what_is_done_and_is_summarised() {
    let root = tempfile::tempdir().unwrap();
    let spec = write_spec(root.path(), "[\"breakout\", \"pong\"]", "[1, 2]", 300);
    let runs = root.path().join("runs");
    // A directory in the way of one run: its `train` refuses it, the others go on.
    let blocked = runs.join("pong-report-run1-seed2");
    fs::create_dir_all(&blocked).unwrap();
    fs::write(blocked.join("notes.txt"), "mine").unwrap();

    let (code, out, err) = status_output(&["sweep", &spec, "--jobs", "2"]);
    assert_eq!(code, Some(1), "a failed run fails the sweep:\n{out}{err}");
    assert!(err.contains("sweep of 4 runs") && err.contains("2 at a time"), "{err}");
    for name in
        ["breakout-report-run1-seed1", "breakout-report-run1-seed2", "pong-report-run1-seed1"]
    {
        assert!(err.contains(&format!("starts {name}")), "{err}");
        assert!(err.contains(&format!("finished {name}: final evaluation mean score")), "{err}");
        let eval: serde_json::Value =
            serde_json::from_str(&fs::read_to_string(runs.join(name).join("eval.json")).unwrap())
                .unwrap();
        assert_eq!((eval["episodes"].as_u64(), eval["epsilon"].as_f64()), (Some(1), Some(0.05)));
        let config = fs::read_to_string(runs.join(name).join("config.toml")).unwrap();
        assert!(config.contains("total_steps = 300") && config.contains("threads = 1"), "{config}");
    }
    assert!(err.contains("FAILED pong-report-run1-seed2: train exited with status 1"), "{err}");
    assert!(out.contains("sweep: 3/4 finished (3 now, 0 before), 1 failed"), "{out}");
    let seed2 = fs::read_to_string(runs.join("breakout-report-run1-seed2/config.toml")).unwrap();
    assert!(seed2.contains("seed = 2"), "{seed2}");

    let (code, status, _) = status_output(&["sweep", &spec, "--status"]);
    assert_eq!(code, Some(0));
    assert!(
        status.contains("failed    pong-report-run1-seed2: train exited with status 1"),
        "{status}"
    );
    assert!(status.contains("4 runs: 3 finished, 0 running, 1 failed, 0 pending"), "{status}");

    // Again, with the obstacle gone: the finished runs are skipped untouched, the failed one
    // runs.
    fs::remove_dir_all(&blocked).unwrap();
    let eval = runs.join("breakout-report-run1-seed1/eval.json");
    let before = modified(&eval);
    let (code, out, err) = status_output(&["sweep", &spec]);
    assert_eq!(code, Some(0), "{out}{err}");
    assert!(err.contains("3 finished already, 1 to run"), "{err}");
    assert!(!err.contains("starts breakout"), "{err}");
    assert!(out.contains("sweep: 4/4 finished (1 now, 3 before), 0 failed"), "{out}");
    assert_eq!(modified(&eval), before);
    let (_, status, _) = status_output(&["sweep", &spec, "--status"]);
    assert!(status.contains("4 runs: 4 finished, 0 running, 0 failed, 0 pending"), "{status}");

    // summarize reads the sweep root.
    let (code, out, err) =
        status_output(&["summarize", runs.to_str().unwrap(), "--json", "--reps", "200"]);
    assert_eq!(code, Some(0), "{err}");
    let line: serde_json::Value = serde_json::from_str(out.lines().last().unwrap()).unwrap();
    assert_eq!((line["games"].as_u64(), line["runs"].as_u64()), (Some(2), Some(4)), "{out}");
    assert!(out.contains("| Breakout | 1, 2 |") && out.contains("| Pong | 1, 2 |"), "{out}");
    assert!(runs.join("summary/iqm.png").is_file());
}

#[test]
fn an_interrupted_run_is_resumed_from_its_checkpoint() {
    let root = tempfile::tempdir().unwrap();
    let spec = write_spec(root.path(), "[\"breakout\"]", "[7]", 1500);
    let run = root.path().join("runs/breakout-report-run1-seed7");
    let mut sweep = Command::new(env!("CARGO_BIN_EXE_atari-dqn"))
        .args(["sweep", &spec])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Once the run has logged training rows, SIGTERM the sweep: it passes it on once, the run
    // checkpoints, and the sweep exits as the signal asks.
    let start = Instant::now();
    while !fs::read_to_string(run.join("metrics.csv")).is_ok_and(|t| t.contains("\ntrain,")) {
        assert!(start.elapsed() < Duration::from_secs(120), "the run logged nothing");
        std::thread::sleep(Duration::from_millis(50));
    }
    let (_, out, _) = status_output(&["sweep", &spec, "--status"]);
    assert!(out.contains("running   breakout-report-run1-seed7"), "{out}");
    assert!(out.contains("1 runs: 0 finished, 1 running, 0 failed, 0 pending"), "{out}");
    let (code, _, err) = status_output(&["sweep", &spec]);
    assert!(code == Some(1) && err.contains("is being swept by another process (PID"), "{err}");
    let ok = Command::new("kill").args(["-TERM", &sweep.id().to_string()]).status().unwrap();
    assert!(ok.success());
    let status = sweep.wait().unwrap();
    let mut err = String::new();
    std::io::Read::read_to_string(sweep.stderr.as_mut().unwrap(), &mut err).unwrap();
    assert_eq!(status.code(), Some(143), "{err}");
    assert!(err.contains("stopped breakout-report-run1-seed7 (checkpointed"), "{err}");
    assert!(!run.join("eval.json").exists());
    let (_, out, _) = status_output(&["sweep", &spec, "--status"]);
    let step: u64 = out
        .split("checkpoint at step ")
        .nth(1)
        .and_then(|t| t.split(|c: char| !c.is_ascii_digit()).next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no checkpoint step in the status:\n{out}"));
    assert!(
        out.contains("pending   breakout-report-run1-seed7") && step > 0 && step < 1500,
        "{out}"
    );

    let (code, out, err) = status_output(&["sweep", &spec]);
    assert_eq!(code, Some(0), "{out}{err}");
    assert!(
        err.contains(&format!("to resume at step {step}: breakout-report-run1-seed7")),
        "{err}"
    );
    assert!(err.contains("resumes breakout-report-run1-seed7"), "{err}");
    let log =
        fs::read_to_string(root.path().join("runs/.sweep/breakout-report-run1-seed7.log")).unwrap();
    assert!(log.contains(&format!("resuming {} at step {step}", run.display())), "{log}");
    assert!(log.contains("finished at step 1500"), "{log}");
    assert!(run.join("eval.json").is_file());
}

#[test]
fn the_slurm_script_has_one_task_per_unfinished_run() {
    let root = tempfile::tempdir().unwrap();
    let spec = write_spec(root.path(), "[\"breakout\", \"pong\"]", "[1, 2, 3]", 300);
    let (code, script, err) = status_output(&[
        "sweep",
        &spec,
        "--backend",
        "slurm",
        "--dry-run",
        "--partition",
        "gpu",
        "--time",
        "02:00:00",
        "--mem",
        "8G",
        "--jobs",
        "4",
    ]);
    assert_eq!(code, Some(0), "{err}");
    let spec_abs = fs::canonicalize(&spec).unwrap();
    let records = root.path().join("runs/.sweep");
    for line in [
        "#!/bin/bash".to_string(),
        "#SBATCH --array=0-5%4".into(),
        "#SBATCH --cpus-per-task=1".into(),
        "#SBATCH --partition=gpu".into(),
        "#SBATCH --time=02:00:00".into(),
        "#SBATCH --mem=8G".into(),
        "#SBATCH --requeue".into(),
        "#SBATCH --signal=TERM@120".into(),
        format!("#SBATCH --output={}/slurm-%A_%a.out", records.display()),
        format!(
            "srun --ntasks=1 {} sweep {} --task \"$SLURM_ARRAY_TASK_ID\"",
            env!("CARGO_BIN_EXE_atari-dqn"),
            spec_abs.display()
        ),
        "  129|130|143)".into(),
        "    scontrol requeue \"${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID}\"".into(),
    ] {
        assert!(script.lines().any(|l| l == line), "no line `{line}` in:\n{script}");
    }
    // The batch script is valid bash.
    let checked = Command::new("bash").args(["-n", "-c", &script]).status().unwrap();
    assert!(checked.success(), "{script}");
    // Without --backend slurm, --dry-run is refused; a task number past the runs too.
    let (code, _, err) = status_output(&["sweep", &spec, "--dry-run"]);
    assert!(code == Some(1) && err.contains("add --backend slurm"), "{err}");
    let (code, _, err) = status_output(&["sweep", &spec, "--task", "6"]);
    assert!(code == Some(1) && err.contains("the spec has 6 runs (0 to 5), not a run 6"), "{err}");
}

#[test]
fn the_runs_of_a_killed_sweep_stop_with_it_and_an_unfinished_sweep_fails() {
    let root = tempfile::tempdir().unwrap();
    let spec = write_spec(root.path(), "[\"breakout\"]", "[8]", 50_000);
    let run = root.path().join("runs/breakout-report-run1-seed8");
    let mut sweep = Command::new(env!("CARGO_BIN_EXE_atari-dqn"))
        .args(["sweep", &spec])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    let train: u32 = loop {
        if let Some(pid) =
            fs::read_to_string(run.join("lock")).ok().and_then(|t| t.trim().parse().ok())
        {
            break pid;
        }
        assert!(start.elapsed() < Duration::from_secs(120), "the run never started");
        std::thread::sleep(Duration::from_millis(50));
    };
    // kill -9: the sweep runs no code of its own, yet its run gets SIGTERM from the kernel and
    // ends with a checkpoint instead of running on as an orphan.
    sweep.kill().unwrap();
    sweep.wait().unwrap();
    let start = Instant::now();
    while Path::new(&format!("/proc/{train}")).exists()
        && !fs::read_to_string(format!("/proc/{train}/stat")).is_ok_and(|s| s.contains(") Z "))
    {
        assert!(start.elapsed() < Duration::from_secs(60), "train {train} outlived its sweep");
        std::thread::sleep(Duration::from_millis(50));
    }
    // A sweep whose run another process trains has not finished: it says so and fails.
    let mut other = Command::new(env!("CARGO_BIN_EXE_atari-dqn"))
        .args(["train", "--resume", run.to_str().unwrap()])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while fs::read_to_string(run.join("lock")).ok().map(|t| t.trim().to_string())
        != Some(other.id().to_string())
    {
        assert!(start.elapsed() < Duration::from_secs(60), "the resume never started");
        std::thread::sleep(Duration::from_millis(50));
    }
    let (code, out, err) = status_output(&["sweep", &spec]);
    other.kill().unwrap();
    other.wait().unwrap();
    assert_eq!(code, Some(1), "{out}{err}");
    assert!(out.contains("0/1 finished") && out.contains("1 running elsewhere"), "{out}{err}");
}
