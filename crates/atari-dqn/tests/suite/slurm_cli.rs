//! `atari-dqn sweep --backend slurm` through a real Slurm (the one-node cluster .ci/slurm.sh
//! sets up): a tiny sweep (2 games x 2 seeds, 800 steps each) submitted with sbatch runs end to
//! end; one task, stopped with `scancel --signal=TERM` while it trains, checkpoints, requeues
//! itself and resumes, and its run equals the same run made without interruption bit for bit
//! (the spec saves the replay memory with each checkpoint). Skipped, with a message, where
//! Slurm is not running.

use crate::status_output;
use std::fs;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn sh(program: &str, args: &[&str]) -> Option<String> {
    let out = Command::new(program).args(args).output().ok()?;
    out.status.success().then(|| String::from_utf8_lossy(&out.stdout).into_owned())
}

/// Whether a Slurm controller answers and has a node that can run jobs.
fn slurm_is_up() -> bool {
    sh("sinfo", &["-h", "-o", "%T"]).is_some_and(|s| {
        s.lines().any(|l| ["idle", "mixed", "allocated"].contains(&l.trim().trim_end_matches('*')))
    })
}

fn wait_until(what: &str, limit: Duration, mut done: impl FnMut() -> bool) {
    let start = Instant::now();
    while !done() {
        assert!(start.elapsed() < limit, "timed out waiting for {what}");
        std::thread::sleep(Duration::from_millis(200));
    }
}

fn spec(dir: &Path, root: &str, games: &str, seeds: &str) -> String {
    let path = dir.join(format!("{root}.toml"));
    fs::write(
        &path,
        format!(
            "root = \"{root}\"\ngames = {games}\nseeds = {seeds}\npresets = [\"report-run1\"]\n\
             eval_episodes = 1\nsave_replay = true\n\n[set]\ntotal_steps = 800\n\
             learning_starts = 100\nbuffer_size = 1000\nthreads = 1\nlog_every_updates = 5\n"
        ),
    )
    .unwrap();
    path.to_str().unwrap().to_string()
}

/// metrics.csv without its timing columns (steps/s, wall time), which differ between runs.
fn metrics_without_timing(dir: &Path) -> String {
    let text = fs::read_to_string(dir.join("metrics.csv")).unwrap();
    text.lines().map(|l| l.split(',').take(7).collect::<Vec<_>>().join(",") + "\n").collect()
}

#[test]
fn a_sweep_runs_through_sbatch_and_a_preempted_task_resumes_exactly() {
    if !slurm_is_up() {
        eprintln!(
            "skipped: Slurm is not running here (as root, .ci/slurm.sh installs and starts a \
             one-node Slurm; .ci/run does)"
        );
        return;
    }
    let root = tempfile::tempdir().unwrap();
    let dir = root.path();
    let spec_path = spec(dir, "runs", "[\"breakout\", \"pong\"]", "[1, 2]");
    let (code, out, err) =
        status_output(&["sweep", &spec_path, "--backend", "slurm", "--cpus-per-task", "1"]);
    assert_eq!(code, Some(0), "{out}{err}");
    let job: String = out
        .strip_prefix("submitted job array ")
        .and_then(|t| t.split_whitespace().next())
        .unwrap_or_else(|| panic!("no job id in: {out}"))
        .to_string();
    let runs = dir.join("runs");
    let first = runs.join("breakout-report-run1-seed1");
    let task = format!("{job}_0");
    let batch_out = runs.join(format!(".sweep/slurm-{job}_0.out"));

    // Preempt task 0 while it trains: SIGTERM to its step, as Slurm's preemption sends it.
    // First its step must run (`sweep --task` says so in the batch output: a signal to a job
    // still being launched is refused with "try again later"), and the run have trained.
    wait_until("task 0's step to run", Duration::from_secs(300), || {
        fs::read_to_string(&batch_out).is_ok_and(|t| t.contains("task 0: "))
    });
    wait_until("task 0 to train", Duration::from_secs(120), || {
        fs::read_to_string(first.join("metrics.csv")).is_ok_and(|t| t.contains("\ntrain,"))
    });
    // scancel delivers the signal at once, but then retries for a minute and fails ("Job can
    // not be altered now") because the task requeues itself meanwhile: it runs beside the
    // test, which looks at what the task did instead, and is ended once the task has requeued.
    let mut cancel = Command::new("scancel")
        .args(["--signal=TERM", &task])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("scancel runs");
    wait_until("task 0 to requeue itself", Duration::from_secs(120), || {
        fs::read_to_string(&batch_out).is_ok_and(|t| t.contains("requeueing"))
    });
    let _ = cancel.kill();
    let _ = cancel.wait();
    let text = fs::read_to_string(&batch_out).unwrap();
    assert!(text.contains("atari-dqn sweep: task 0 stopped (status 143); requeueing"), "{text}");
    // Slurm holds a requeued job back for about two minutes; let it start now.
    wait_until("the requeued task to be released", Duration::from_secs(60), || {
        sh("scontrol", &["update", &format!("jobid={task}"), "StartTime=now"]).is_some()
    });
    wait_until("the job array to end", Duration::from_secs(600), || {
        sh("squeue", &["-h", "-j", &job]).is_some_and(|s| s.trim().is_empty())
    });

    let (_, status, _) = status_output(&["sweep", &spec_path, "--status"]);
    assert!(status.contains("4 runs: 4 finished, 0 running, 0 failed, 0 pending"), "{status}");
    let log = fs::read_to_string(runs.join(".sweep/breakout-report-run1-seed1.log")).unwrap();
    let resumed = log
        .split(&format!("resuming {} at step ", first.display()))
        .nth(1)
        .and_then(|t| t.split(|c: char| !c.is_ascii_digit()).next())
        .and_then(|n| n.parse::<u64>().ok())
        .unwrap_or_else(|| panic!("task 0 did not resume:\n{log}"));
    assert!(resumed > 0 && resumed < 800, "{log}");
    assert!(log.contains("finished at step 800"), "{log}");
    let restarts = sh("scontrol", &["show", "job", &task]).unwrap_or_default();
    assert!(restarts.is_empty() || restarts.contains("Restarts=1"), "{restarts}");

    // The same run without interruption, on the local backend: the same network and log.
    let local_spec = spec(dir, "local", "[\"breakout\"]", "[1]");
    let (code, out, err) = status_output(&["sweep", &local_spec]);
    assert_eq!(code, Some(0), "{out}{err}");
    let twin = dir.join("local/breakout-report-run1-seed1");
    assert_eq!(
        fs::read(first.join("model.safetensors")).unwrap(),
        fs::read(twin.join("model.safetensors")).unwrap(),
        "the resumed run's network differs from the uninterrupted run's"
    );
    assert_eq!(metrics_without_timing(&first), metrics_without_timing(&twin));
    assert_eq!(
        fs::read_to_string(first.join("eval.json")).unwrap(),
        fs::read_to_string(twin.join("eval.json")).unwrap()
    );

    let (code, out, _) =
        status_output(&["summarize", runs.to_str().unwrap(), "--json", "--reps", "200"]);
    assert_eq!(code, Some(0));
    assert!(out.lines().last().unwrap().starts_with("{\"games\": 2, \"runs\": 4,"), "{out}");
}
