//! `atari-dqn plot` on real run directories: one run, several runs, and what is not a run.

use crate::output;
use std::fs;

/// A short Catch run (the built-in game: no ROM needed), so the logs are the trainer's own.
fn train_catch(dir: &str, seed: u32) {
    let seed = format!("seed={seed}");
    let (ok, out, err) = output(&[
        "train",
        "--run-dir",
        dir,
        "--set",
        "env_preset=catch",
        "--set",
        "network=tiny",
        "--set",
        "fire_starts=0",
        "--set",
        "total_steps=6000",
        "--set",
        "learning_starts=500",
        "--set",
        "exploration_steps=2000",
        "--set",
        "log_every_updates=100",
        "--set",
        &seed,
    ]);
    assert!(ok, "{out}{err}");
}

#[test]
fn plots_one_run_and_several_and_refuses_what_is_not_a_run() {
    let tmp = tempfile::tempdir().unwrap();
    let a = tmp.path().join("seed-1");
    let b = tmp.path().join("seed-2");
    train_catch(a.to_str().unwrap(), 1);
    train_catch(b.to_str().unwrap(), 2);

    let (ok, out, err) = output(&["plot", a.to_str().unwrap(), "--every", "1000"]);
    assert!(ok, "{out}{err}");
    for name in ["reward", "loss", "q_values", "epsilon", "steps_per_s"] {
        let png = a.join("plots").join(format!("{name}.png"));
        let bytes = fs::read(&png).unwrap_or_else(|e| panic!("{}: {e}\n{out}", png.display()));
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        // The PNG's own header: 1000 x 600 by default.
        assert_eq!(&bytes[16..24], &[0, 0, 3, 232, 0, 0, 2, 88]);
    }

    let both = tmp.path().join("both");
    let (ok, out, err) = output(&[
        "plot",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        "--out",
        both.to_str().unwrap(),
        "--width",
        "640",
        "--height",
        "400",
    ]);
    assert!(ok, "{out}{err}");
    assert_eq!(out.matches("wrote ").count(), 5, "{out}");
    let one = fs::read(a.join("plots/reward.png")).unwrap();
    let two = fs::read(both.join("reward.png")).unwrap();
    assert_ne!(one, two);

    let (ok, _, err) = output(&["plot", tmp.path().to_str().unwrap()]);
    assert!(!ok);
    assert!(err.contains("metrics.csv") && err.contains("atari-dqn train"), "{err}");
    fs::write(a.join("metrics.csv"), "not,a,log\n").unwrap();
    let (ok, _, err) = output(&["plot", a.to_str().unwrap()]);
    assert!(!ok);
    assert!(err.contains("line 1"), "{err}");
}

#[test]
fn sizes_outside_the_drawable_range_are_refused_with_the_range() {
    let tmp = tempfile::tempdir().unwrap();
    // A run that has logged nothing yet: plotting it succeeds, with every figure skipped.
    let header = "kind,step,return,length,epsilon,loss,mean_q,steps_per_s,wall_time\n";
    fs::write(tmp.path().join("metrics.csv"), header).unwrap();
    let run = tmp.path().to_str().unwrap();
    let (ok, out, err) = output(&["plot", run, "--width", "16", "--height", "8192"]);
    assert!(ok, "{out}{err}");
    for (flag, value) in
        [("--width", "0"), ("--width", "8193"), ("--height", "15"), ("--height", "-600")]
    {
        let (ok, out, err) = output(&["plot", run, flag, value]);
        assert!(!ok, "{flag} {value}: {out}");
        assert!(err.contains(&format!("invalid value '{value}' for '{flag}")), "{err}");
        assert!(err.contains("16..=8192"), "{err}");
    }
    let (ok, _, err) = output(&["plot", run, "--every", "0"]);
    assert!(!ok && err.contains("invalid value '0' for '--every"), "{err}");
}
