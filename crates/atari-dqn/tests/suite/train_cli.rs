//! `atari-dqn train` under what experiment scripts do to it: a second process on the same run
//! directory, a resume while the run goes on, SIGTERM, SIGHUP and Ctrl-C (twice), and runs on
//! a ROM file. Every case must leave a run directory that resumes.

use crate::{atari_dqn, ATARI_BUDGET};
use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, ChildStderr, Command, Stdio};
use std::sync::mpsc::{channel, Receiver};
use std::time::Duration;

/// Runs `c`: its exit code and stderr.
fn run(c: &mut Command) -> (Option<i32>, String) {
    let (code, _, stderr) = crate::run_status(c);
    (code, stderr)
}

/// Catch with the tiny network: thousands of steps a second, so a test can train for real.
const CATCH: &[&str] = &[
    "--set",
    "env_preset=catch",
    "--set",
    "network=tiny",
    "--set",
    "fire_starts=0",
    "--set",
    "learning_starts=200",
    "--set",
    "buffer_size=20000",
    "--set",
    "log_every_updates=50",
];

/// A running `train` whose standard error is read line by line.
struct Running {
    child: Child,
    lines: Receiver<String>,
    seen: Vec<String>,
}

impl Running {
    fn start(args: &[&str]) -> Running {
        let mut child = atari_dqn(args)
            .stderr(Stdio::piped())
            .stdout(Stdio::null())
            .spawn()
            .expect("the binary starts");
        let stderr: ChildStderr = child.stderr.take().unwrap();
        let (tx, lines) = channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stderr).lines() {
                let Ok(line) = line else { break };
                if tx.send(line).is_err() {
                    break;
                }
            }
        });
        Running { child, lines, seen: Vec::new() }
    }

    /// Waits (at most a minute) for a line containing `text`; returns it.
    fn wait_for(&mut self, text: &str) -> String {
        loop {
            match self.lines.recv_timeout(Duration::from_secs(60)) {
                Ok(line) => {
                    self.seen.push(line.clone());
                    if line.contains(text) {
                        return line;
                    }
                }
                Err(_) => panic!("no line with {text:?} came; the output was:\n{:#?}", self.seen),
            }
        }
    }

    fn signal(&self, name: &str) {
        let ok = Command::new("kill")
            .args([&format!("-{name}"), &self.child.id().to_string()])
            .status()
            .expect("kill runs")
            .success();
        assert!(ok, "kill -{name} failed");
    }

    /// Waits for the exit; its status code and the rest of its output.
    fn finish(mut self) -> (Option<i32>, String) {
        let status = self.child.wait().unwrap();
        self.seen.extend(self.lines.iter());
        let text = self.seen.join("\n");
        assert!(!text.contains("panicked"), "the command panicked:\n{text}");
        (status.code(), text)
    }
}

/// Every metrics.csv line has the header's nine columns: no interleaved or torn lines.
fn assert_metrics_intact(dir: &Path) {
    let csv = std::fs::read_to_string(dir.join("metrics.csv")).unwrap();
    assert!(csv.starts_with("kind,step,"), "{csv}");
    for (i, line) in csv.lines().enumerate() {
        assert_eq!(line.split(',').count(), 9, "line {} of metrics.csv: {line}", i + 1);
    }
}

fn step_of(line: &str) -> u64 {
    let tail = line.rsplit("at step ").next().unwrap();
    tail.split(|c: char| !c.is_ascii_digit()).next().unwrap().parse().unwrap()
}

#[test]
fn a_second_process_and_a_resume_during_a_run_are_refused_and_signals_checkpoint() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("run");
    let d = dir.to_str().unwrap();
    let mut args = vec!["train", "--run-dir", d, "--set", "total_steps=50000000"];
    args.extend_from_slice(CATCH);
    let mut first = Running::start(&args);
    first.wait_for("training");
    let pid = first.child.id();
    let (code, err) = run(&mut atari_dqn(&args));
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains(&format!("in use by another atari-dqn process (PID {pid})")), "{err}");
    let (code, err) = run(&mut atari_dqn(&["train", "--resume", d]));
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains(&format!("(PID {pid})")), "{err}");
    let (code, err) = run(atari_dqn(&["train", "--restart"]).args(&args[1..]));
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("in use"), "{err}");
    // The `lock` file only names the holder: deleting it, as one would a stale lock, leaves
    // the directory locked.
    std::fs::remove_file(dir.join("lock")).unwrap();
    let (code, err) = run(&mut atari_dqn(&["train", "--resume", d]));
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("in use by another atari-dqn process"), "{err}");

    // SIGTERM (a cluster's preemption): a checkpoint and 143.
    std::thread::sleep(Duration::from_millis(300));
    first.signal("TERM");
    first.wait_for("SIGTERM: finishing the step and writing a checkpoint");
    let (code, out) = first.finish();
    assert_eq!(code, Some(143), "{out}");
    assert!(out.contains("continue with: atari-dqn train --resume"), "{out}");
    assert_metrics_intact(&dir);

    // SIGHUP (the terminal closed) during the resumed run: another checkpoint and 129.
    let mut second = Running::start(&["train", "--resume", d]);
    let resumed_at = step_of(&second.wait_for("resuming"));
    assert!(resumed_at > 0);
    second.wait_for("training");
    std::thread::sleep(Duration::from_millis(300));
    second.signal("HUP");
    let (code, out) = second.finish();
    assert_eq!(code, Some(129), "{out}");
    let stopped_at = step_of(out.lines().find(|l| l.starts_with("stopped at step")).unwrap());
    assert!(stopped_at >= resumed_at, "{out}");
    assert_metrics_intact(&dir);

    // And the run goes on from there.
    let mut third = Running::start(&["train", "--resume", d]);
    assert_eq!(step_of(&third.wait_for("resuming")), stopped_at);
    third.signal("INT");
    let (code, out) = third.finish();
    assert_eq!(code, Some(130), "{out}");
}

#[test]
fn a_second_ctrl_c_during_the_checkpoint_leaves_a_run_that_resumes() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("run");
    let d = dir.to_str().unwrap();
    let mut args = vec![
        "train",
        "--run-dir",
        d,
        "--save-replay",
        "--set",
        "total_steps=50000000",
        "--set",
        "checkpoint_every=3000",
    ];
    args.extend_from_slice(CATCH);
    let mut run1 = Running::start(&args);
    run1.wait_for("training");
    std::thread::sleep(Duration::from_millis(1500));
    run1.signal("INT");
    run1.wait_for("Ctrl-C: finishing the step and writing a checkpoint (Ctrl-C again to abort)");
    run1.signal("INT");
    let (code, out) = run1.finish();
    assert_eq!(code, Some(130), "{out}");
    // Whatever the abort cut short, the run resumes: from the newest complete checkpoint.
    let mut run2 = Running::start(&["train", "--resume", d]);
    run2.wait_for("resuming");
    run2.signal("INT");
    let (code, out) = run2.finish();
    assert_eq!(code, Some(130), "{out}");
    assert_metrics_intact(&dir);
    let leftovers: Vec<String> = std::fs::read_dir(dir.join("checkpoints"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".partial") || n.ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

#[test]
fn a_run_on_a_rom_file_records_it_and_resumes_only_on_that_rom() {
    let root = tempfile::tempdir().unwrap();
    let breakout = test_support::rom("breakout");
    // A copy of Breakout's ROM under another name. (A ROM ALE does not know has no game
    // rules, and train refuses it: see games_cli.rs.)
    let mut bytes = breakout.bytes.clone();
    let last = bytes.len() - 100;
    let rom = root.path().join("my-breakout.bin");
    std::fs::write(&rom, &bytes).unwrap();
    let dir = root.path().join("run");
    let d = dir.to_str().unwrap();
    let r = rom.to_str().unwrap();
    let (code, err) = run(atari_dqn(&["train", "--rom", r, "--run-dir", d]).args(ATARI_BUDGET));
    assert_eq!(code, Some(0), "{err}");
    let config = std::fs::read_to_string(dir.join("config.toml")).unwrap();
    let md5 = format!("{:x}", md5::compute(&bytes));
    assert!(config.contains("game = \"breakout\""), "{config}");
    assert!(config.contains(&format!("rom_md5 = \"{md5}\"")), "{config}");
    let canonical = std::fs::canonicalize(&rom).unwrap();
    assert!(config.contains(&format!("rom = \"{}\"", canonical.display())), "{config}");
    // The resume loads that file again, by itself.
    let (code, err) = run(&mut atari_dqn(&["train", "--resume", d, "--set", "total_steps=200"]));
    assert_eq!(code, Some(0), "{err}");
    assert!(err.contains("resuming") && err.contains("at step 150"), "{err}");
    // eval plays the run's model on that same ROM file.
    let (code, err) =
        run(&mut atari_dqn(&["eval", d, "--episodes", "1", "--max-episode-frames", "300"]));
    assert_eq!(code, Some(0), "{err}");
    assert!(err.contains("episode 1/1"), "{err}");
    // A different ROM under that name is refused, naming both MD5s.
    bytes[last] ^= 0xff;
    std::fs::write(&rom, &bytes).unwrap();
    let (code, err) = run(&mut atari_dqn(&["train", "--resume", d, "--set", "total_steps=250"]));
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains(&md5) && err.contains("pass --rom PATH"), "{err}");
    let (code, err) = run(&mut atari_dqn(&["eval", d, "--episodes", "1"]));
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains(&md5), "{err}");

    // A ROM path config.toml cannot record exactly (not UTF-8) is refused at the start.
    use std::os::unix::ffi::OsStrExt;
    let odd = root.path().join(std::ffi::OsStr::from_bytes(b"br\xffkout.bin"));
    std::fs::write(&odd, &breakout.bytes).unwrap();
    let other = root.path().join("other");
    let (code, err) = run(atari_dqn(&["train", "--run-dir", other.to_str().unwrap()])
        .arg("--rom")
        .arg(&odd)
        .args(ATARI_BUDGET));
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("is not UTF-8 text, which config.toml cannot record exactly"), "{err}");
    assert!(!other.join("config.toml").exists());
}

/// A matrix-product path the CPU lacks is a one-line error before any work, not undefined
/// behaviour; a bad name lists the valid ones.
#[cfg(target_arch = "x86_64")]
#[test]
fn a_kernel_path_the_cpu_lacks_is_refused() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("run");
    let mut args = vec!["train", "--run-dir", dir.to_str().unwrap(), "--set", "total_steps=1000"];
    args.extend_from_slice(CATCH);
    let (code, err) = run(atari_dqn(&args).env("ATARI_DQN_KERNELS", "neon"));
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("ATARI_DQN_KERNELS=neon: this CPU cannot run the neon path"), "{err}");
    let (code, err) = run(atari_dqn(&args).env("ATARI_DQN_KERNELS", "fast"));
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("avx512, avx2, neon, portable"), "{err}");
    let (code, err) =
        run(&mut atari_dqn(&["bench", "learner", "--kernels", "neon", "--no-reference"]));
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("cannot run the neon path"), "{err}");
    // The portable path runs everywhere, and the run says which path it used.
    let (code, err) = run(atari_dqn(&args).env("ATARI_DQN_KERNELS", "portable"));
    assert_eq!(code, Some(0), "{err}");
    assert!(err.contains("portable matrix products"), "{err}");
}

/// `--print-config` says where every value comes from, and what it prints reads back as a
/// `--config` file to the same configuration.
#[test]
fn print_config_names_each_source_and_reads_back() {
    let root = tempfile::tempdir().unwrap();
    let file = root.path().join("mine.toml");
    std::fs::write(&file, "gamma = 0.95\nbatch_size = 64\n").unwrap();
    let f = file.to_str().unwrap();
    let out = atari_dqn(&[
        "train",
        "--preset",
        "report-punish",
        "--config",
        f,
        "--set",
        "seed=3",
        "--print-config",
    ])
    .output()
    .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    let source = |key: &str| {
        let line = text.lines().find(|l| l.starts_with(&format!("{key} = "))).unwrap();
        line.split_once("# ").map(|(_, s)| s.to_string()).unwrap_or_default()
    };
    assert_eq!(source("life_loss_penalty"), "preset report-punish");
    assert_eq!(source("target_update"), "base report-run1");
    assert_eq!(source("gamma"), format!("--config {f}"));
    assert_eq!(source("seed"), "--set");
    assert_eq!(source("capture_video"), "base report-run1");
    assert!(text.contains("capture_video = false") && text.contains("video_every = 500000"));
    let printed = root.path().join("printed.toml");
    std::fs::write(&printed, &text).unwrap();
    let again = atari_dqn(&["train", "--config", printed.to_str().unwrap(), "--print-config"])
        .output()
        .unwrap();
    let strip = |t: &str| {
        t.lines().map(|l| l.split(" #").next().unwrap().trim_end().to_string()).collect::<Vec<_>>()
    };
    assert_eq!(strip(&String::from_utf8(again.stdout).unwrap()), strip(&text));
}

/// `--print-config` shows every key that has a value, those equal to their defaults too, and
/// that complete configuration reads back as itself.
#[test]
fn print_config_shows_keys_at_their_defaults() {
    let print = |args: &[&str]| {
        let out = atari_dqn(&[&["train", "--print-config"], args].concat()).output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        String::from_utf8(out.stdout).unwrap()
    };
    let line = |text: &str, key: &str| {
        let l = text.lines().find(|l| l.starts_with(&format!("{key} = ")));
        l.unwrap_or_else(|| panic!("no {key} in\n{text}")).to_string()
    };
    let rainbow = print(&["--preset", "rainbow"]);
    for key in ["atoms", "v_min", "v_max", "priority_alpha", "priority_beta", "noisy_sigma0"] {
        assert!(line(&rainbow, key).ends_with("# preset rainbow"), "{}", line(&rainbow, key));
    }
    let plain = print(&[]);
    for (key, value) in [("n_step", "1"), ("prioritized", "false"), ("atoms", "51")] {
        let l = line(&plain, key);
        assert!(l.starts_with(&format!("{key} = {value} ")) && l.ends_with("# default"), "{l}");
    }
    let root = tempfile::tempdir().unwrap();
    for text in [&rainbow, &plain] {
        let printed = root.path().join("printed.toml");
        std::fs::write(&printed, text).unwrap();
        let again = print(&["--config", printed.to_str().unwrap()]);
        let values = |t: &str| {
            t.lines()
                .map(|l| l.split(" #").next().unwrap().trim_end().to_string())
                .collect::<Vec<_>>()
        };
        assert_eq!(values(&again), values(text));
    }
}

/// A run under a default name that cannot start (here: a replay memory larger than the
/// machine) leaves no empty run directory behind.
#[cfg(target_os = "linux")]
#[test]
fn a_default_run_that_cannot_start_leaves_no_directory() {
    let cwd = tempfile::tempdir().unwrap();
    let (code, err) =
        run(atari_dqn(&["train", "--game", "breakout", "--set", "buffer_size=100000000"])
            .current_dir(cwd.path()));
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("more than this machine's") && err.contains("lower buffer_size"), "{err}");
    let left: Vec<_> = std::fs::read_dir(cwd.path().join("runs")).unwrap().collect();
    assert!(left.is_empty(), "{left:?}");
}

/// The catch environment has no screen: `capture_video` on it is refused before anything is
/// written, saying what to change.
#[test]
fn capture_video_on_the_catch_environment_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let run_dir = dir.path().join("run");
    let mut args = vec!["train", "--run-dir", run_dir.to_str().unwrap()];
    args.extend_from_slice(CATCH);
    args.extend_from_slice(&["--set", "capture_video=true"]);
    let (code, err) = run(&mut atari_dqn(&args));
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("no screen to record") && err.contains("capture_video = false"), "{err}");
    assert!(!run_dir.exists(), "nothing written");
}

/// The report's 1M-transition presets store its max-pooled stacks (4 new frames a step, 28 GB
/// uncompressed) LZ4-compressed: they start and train on a machine of 24 GB instead of being
/// refused.
#[cfg(target_os = "linux")]
#[test]
fn the_reports_million_transition_presets_fit_with_compressed_frames() {
    for preset in ["report-deepmind", "report-more-replay"] {
        let dir = tempfile::tempdir().unwrap();
        let run_dir = dir.path().join("run");
        let (code, err) = run(&mut atari_dqn(&[
            "train",
            "--game",
            "breakout",
            "--preset",
            preset,
            "--run-dir",
            run_dir.to_str().unwrap(),
            "--set",
            "total_steps=300",
            "--set",
            "learning_starts=100",
            "--set",
            "exploration_steps=100",
        ]));
        assert_eq!(code, Some(0), "{preset}: {err}");
        assert!(!err.contains("more than"), "{preset}: {err}");
        let config = std::fs::read_to_string(run_dir.join("config.toml")).unwrap();
        assert!(
            config.contains("buffer_size = 1000000")
                && config.contains("replay_compression = \"lz4\"")
        );
    }
}

/// `train --help` lists the presets by hand (clap's help is a fixed string): every file of
/// configs/ must be named there, so that a new preset is not hidden from `--help`.
#[test]
fn train_help_names_every_preset_file() {
    let out = atari_dqn(&["train", "--help"]).output().expect("the binary runs");
    assert!(out.status.success());
    let help =
        String::from_utf8_lossy(&out.stdout).split_whitespace().collect::<Vec<_>>().join(" ");
    let configs = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs");
    let mut presets = 0;
    for entry in std::fs::read_dir(&configs).unwrap() {
        let name = entry.unwrap().file_name().into_string().unwrap();
        let Some(preset) = name.strip_suffix(".toml") else { continue };
        presets += 1;
        let listed = [format!(" {preset},"), format!(" {preset})"), format!("({preset},")];
        assert!(listed.iter().any(|l| help.contains(l.as_str())), "--help omits {preset}: {help}");
    }
    assert!(presets >= 14, "{presets} presets in {}", configs.display());
}

/// `train --help` lists every configuration key (from the keys' declaration), with what it
/// holds and whether a resume may change it; `-h` stays short.
#[test]
fn train_help_lists_every_config_key() {
    let out = atari_dqn(&["train", "--help"]).output().expect("the binary runs");
    assert!(out.status.success());
    let help = String::from_utf8_lossy(&out.stdout);
    for key in dqn::config::keys() {
        assert!(help.contains(&format!("\n  {key} (")), "--help omits the key {key}");
    }
    assert!(
        help.contains("  seed (an integer; fixed on resume)\n      Seeds the network"),
        "{help}"
    );
    let short = atari_dqn(&["train", "-h"]).output().expect("the binary runs");
    assert!(!String::from_utf8_lossy(&short.stdout).contains("Configuration keys"));
}

#[test]
fn a_game_without_fire_trains_on_the_default_preset_and_says_once_that_its_fire_starts_are_left_out(
) {
    let dir = tempfile::tempdir().unwrap();
    let run_dir = dir.path().join("run");
    for (game, left_out) in [("ms_pacman", true), ("breakout", false)] {
        let (code, stderr) = run(&mut atari_dqn(&[
            "train",
            "--game",
            game,
            "--run-dir",
            run_dir.to_str().unwrap(),
            "--restart",
            "--set",
            "total_steps=64",
            "--set",
            "learning_starts=32",
            "--set",
            "buffer_size=64",
        ]));
        assert_eq!(code, Some(0), "{game}: {stderr}");
        let notes = stderr.matches("so its games start without the report's FIRE presses").count();
        assert_eq!(notes, usize::from(left_out), "{game}: {stderr}");
        if left_out {
            assert!(stderr.contains("(fire_starts = 30)"), "{stderr}");
            assert!(stderr.contains("its actions are NOOP, UP, RIGHT, LEFT, DOWN"), "{stderr}");
            // Its evaluation plays (and reports) games without them too.
            let out = atari_dqn(&[
                "eval",
                run_dir.join("model.safetensors").to_str().unwrap(),
                "--episodes",
                "1",
                "--max-episode-frames",
                "2000",
            ])
            .output()
            .unwrap();
            let (stdout, stderr) =
                (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
            assert!(out.status.success(), "{stderr}");
            assert_eq!(
                stderr.matches("start without the report's FIRE presses").count(),
                1,
                "{stderr}"
            );
            assert!(stdout.contains("fire starts 0,"), "{stdout}");
        }
    }
}

#[test]
fn a_checkpoint_that_fills_the_disk_leaves_no_partial_folder() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("run");
    // A file size limit of 400 KiB, a full disk for the replay memory's file only (its
    // signal ignored, so that the write fails with an error instead).
    let mut args = vec![
        "train".to_string(),
        "--run-dir".into(),
        dir.display().to_string(),
        "--save-replay".into(),
        "--set".into(),
        "total_steps=2000".into(),
        "--set".into(),
        "checkpoint_every=1000".into(),
    ];
    args.extend(CATCH.iter().map(|s| s.to_string()));
    let script = "trap '' XFSZ; ulimit -f 400; exec \"$0\" \"$@\"";
    let (code, err) =
        run(Command::new("bash").args(["-c", script, env!("CARGO_BIN_EXE_atari-dqn")]).args(&args));
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("replay.bin") && err.contains("File too large"), "{err}");
    let left: Vec<_> = std::fs::read_dir(dir.join("checkpoints"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(left.is_empty(), "the failed checkpoint left {left:?}");
}
