//! The trainer end to end on the built-in Catch game (and briefly on Breakout): learning,
//! bit-exact resume, Ctrl-C, failed writes, and the run directory's files.

use crate::common;

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

use common::{catch_env, latest, learned_score, never, quiet, read};
use dqn::tensorboard::read_events;
use dqn::{Catch, CatchBatch, Config, DqnError, Finish, ObsLayout, Trainer, TrainingEnv};

fn catch_config(extra: &[&str]) -> Config {
    let mut c = Config::preset("report-run1").unwrap();
    c.apply_overrides(&[
        "env_preset=catch",
        "network=tiny",
        "fire_starts=0",
        "total_steps=6000",
        "buffer_size=5000",
        "learning_starts=500",
        "train_frequency=2",
        "target_update=200",
        "exploration_steps=3000",
        "epsilon_end=0.05",
        "learning_rate=1e-3",
        "checkpoint_every=2000",
        "best_window=20",
        "log_every_updates=250",
        "seed=3",
    ])
    .unwrap();
    c.apply_overrides(extra).unwrap();
    c
}

/// The CSV without its timing columns (steps_per_s, wall_time).
fn csv_without_timing(dir: &Path) -> Vec<String> {
    String::from_utf8(read(&dir.join("metrics.csv")))
        .unwrap()
        .lines()
        .map(|l| l.split(',').take(7).collect::<Vec<_>>().join(","))
        .collect()
}

/// Event steps and values without wall times and the steps/s chart.
fn events_without_timing(dir: &Path) -> Vec<(i64, Vec<(String, f32)>)> {
    let file = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.file_name().unwrap().to_str().unwrap().starts_with("events.out.tfevents."))
        .expect("an event file");
    read_events(&file)
        .unwrap()
        .into_iter()
        // The rows' events: not the version record, the HParams, the config text, nor the
        // HParams metrics of a finished run (see dqn::metrics).
        .filter(|e| e.scalars.iter().any(|(t, _)| !t.starts_with("hparams/")))
        .map(|e| (e.step, e.scalars.into_iter().filter(|(t, _)| t != "charts/SPS").collect()))
        .collect()
}

fn state_without_log_positions(ckpt: &Path) -> serde_json::Value {
    let mut v: serde_json::Value = serde_json::from_slice(&read(&ckpt.join("state.json"))).unwrap();
    for k in ["metrics_len", "events_len", "events_file"] {
        v.as_object_mut().unwrap().remove(k);
    }
    v
}

fn assert_same_run(a: &Path, b: &Path) {
    let (ca, cb) = (latest(a), latest(b));
    for f in [
        "online.safetensors",
        "target.safetensors",
        "optimizer.safetensors",
        "env.bin",
        "replay.bin",
    ] {
        assert!(read(&ca.join(f)) == read(&cb.join(f)), "{f} differs");
    }
    assert_eq!(state_without_log_positions(&ca), state_without_log_positions(&cb));
    assert_eq!(csv_without_timing(a), csv_without_timing(b));
    assert_eq!(events_without_timing(a), events_without_timing(b));
    assert_eq!(read(&a.join("best.safetensors")), read(&b.join("best.safetensors")));
    assert_eq!(read(&a.join("best.json")), read(&b.join("best.json")));
}

#[test]
fn catch_is_learned_by_the_same_loop_that_trains_on_atari() {
    let config = catch_config(&[
        "total_steps=20000",
        "buffer_size=10000",
        "train_frequency=1",
        "checkpoint_every=10000",
    ]);
    let score = learned_score("DQN", config);
    assert!(score >= 0.9, "mean greedy score {score}");
}

#[test]
fn k_steps_then_resume_for_k_more_equals_2k_steps_bit_for_bit() {
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let mut whole =
        Trainer::new(catch_config(&["save_replay=true"]), Catch::new(1), a.path()).unwrap();
    whole.run(&never(), &mut quiet()).unwrap();

    let half = catch_config(&["save_replay=true", "total_steps=3000"]);
    let mut first = Trainer::new(half, Catch::new(1), b.path()).unwrap();
    assert_eq!(first.run(&never(), &mut quiet()).unwrap().finish, Finish::Completed);
    drop(first);
    let mut notes = Vec::new();
    let mut second =
        Trainer::resume(b.path(), &["total_steps=6000".to_string()], catch_env, &mut |n| {
            notes.push(n.to_string())
        })
        .unwrap();
    assert!(notes.is_empty(), "{notes:?}");
    assert_eq!(second.step(), 3000);
    second.run(&never(), &mut quiet()).unwrap();
    assert_same_run(a.path(), b.path());
    assert!(std::fs::read_to_string(b.path().join("config.toml"))
        .unwrap()
        .contains("total_steps = 6000"));
}

#[test]
fn an_interrupted_run_with_several_envs_resumes_exactly() {
    let extra = ["save_replay=true", "num_envs=3", "buffer_size=3000", "total_steps=9000"];
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    Trainer::new(catch_config(&extra), Catch::new(3), a.path())
        .unwrap()
        .run(&never(), &mut quiet())
        .unwrap();

    // Ctrl-C: a flag set from another thread stops the loop after a whole step.
    let stop = Arc::new(AtomicBool::new(false));
    let setter = {
        let stop = Arc::clone(&stop);
        std::thread::spawn(move || {
            std::thread::sleep(Duration::from_millis(150));
            stop.store(true, Ordering::Relaxed);
        })
    };
    let mut t = Trainer::new(catch_config(&extra), Catch::new(3), b.path()).unwrap();
    let s = t.run(&stop, &mut quiet()).unwrap();
    setter.join().unwrap();
    assert_eq!(s.finish, Finish::Interrupted, "stopped at {}", s.step);
    assert!(s.step < 9000 && s.step % 3 == 0);
    assert_eq!(latest(b.path()), s.checkpoint);
    drop(t);
    let mut t = Trainer::resume(b.path(), &[], catch_env, &mut |n| panic!("{n}")).unwrap();
    assert_eq!(t.step(), s.step);
    t.run(&never(), &mut quiet()).unwrap();
    assert_same_run(a.path(), b.path());
}

#[test]
fn resuming_without_the_replay_memory_says_so_and_refills_it() {
    let dir = tempfile::tempdir().unwrap();
    let mut t =
        Trainer::new(catch_config(&["total_steps=2000"]), Catch::new(1), dir.path()).unwrap();
    let first = t.run(&never(), &mut quiet()).unwrap();
    drop(t);
    let mut notes = Vec::new();
    let mut t = Trainer::resume(dir.path(), &["total_steps=2400".into()], catch_env, &mut |n| {
        notes.push(n.to_string())
    })
    .unwrap();
    assert!(
        notes.iter().any(|n| n.contains("no replay memory") && n.contains("500 steps")),
        "{notes:?}"
    );
    let second = t.run(&never(), &mut quiet()).unwrap();
    // 400 more steps, all within the new learning-starts phase: no update.
    assert_eq!(second.updates, first.updates);
    assert_eq!(t.replay().len(), 400);
}

#[test]
fn resume_refuses_to_change_what_the_state_depends_on() {
    let dir = tempfile::tempdir().unwrap();
    Trainer::new(catch_config(&["total_steps=600"]), Catch::new(1), dir.path())
        .unwrap()
        .run(&never(), &mut quiet())
        .unwrap();
    let e = Trainer::resume(dir.path(), &["buffer_size=100".into()], catch_env, &mut |_| {})
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("`buffer_size` cannot change"), "{e}");
    let e = Trainer::resume(dir.path(), &["bogus=1".into()], catch_env, &mut |_| {})
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("unknown key `bogus`"), "{e}");
    let e = Trainer::new(catch_config(&[]), Catch::new(1), dir.path()).err().unwrap().to_string();
    assert!(e.contains("--resume"), "{e}");
}

#[test]
fn an_unwritable_run_directory_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("a-file");
    std::fs::write(&file, b"x").unwrap();
    // A directory inside a regular file cannot be created, whoever runs the test (root too).
    let e = Trainer::new(catch_config(&[]), Catch::new(1), &file.join("run"))
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("a-file/run") && e.contains("cannot be created"), "{e}");
}

/// Catch whose state-saving also blocks the checkpoint's `env.bin` (a directory where the file
/// must go), so that writing the checkpoint fails halfway, after the networks are written.
struct FailingCatch {
    inner: Catch,
    dir: std::path::PathBuf,
    armed: bool,
}

impl TrainingEnv for FailingCatch {
    type Outcome<'a> = &'a CatchBatch;
    fn num_envs(&self) -> usize {
        self.inner.num_envs()
    }
    fn num_actions(&self) -> usize {
        self.inner.num_actions()
    }
    fn layout(&self) -> ObsLayout {
        self.inner.layout()
    }
    fn reset(&mut self, seed: u64) -> Result<&CatchBatch, DqnError> {
        self.inner.reset(seed)
    }
    fn step(&mut self, actions: &[usize]) -> Result<&CatchBatch, DqnError> {
        self.inner.step(actions)
    }
    fn save_state(&self) -> Option<Vec<u8>> {
        if self.armed {
            for entry in std::fs::read_dir(self.dir.join("checkpoints")).unwrap() {
                let p = entry.unwrap().path();
                if p.to_str().unwrap().ends_with(".partial") {
                    // A folder where the file should go: its write fails.
                    std::fs::create_dir_all(p.join("env.bin").join("x")).unwrap();
                }
            }
        }
        self.inner.save_state()
    }
    fn load_state(&mut self, state: &[u8]) -> Result<(), DqnError> {
        self.inner.load_state(state)
    }
}

#[test]
fn a_failed_checkpoint_leaves_the_previous_one_intact() {
    let dir = tempfile::tempdir().unwrap();
    let env = FailingCatch { inner: Catch::new(1), dir: dir.path().to_path_buf(), armed: false };
    let mut t = Trainer::new(
        catch_config(&["checkpoint_every=1000", "total_steps=3000", "save_replay=true"]),
        env,
        dir.path(),
    )
    .unwrap();
    t.train_until(1000, &never(), &mut quiet()).unwrap();
    let before = latest(dir.path());
    assert!(before.ends_with("step-0000001000"));
    let files: Vec<_> = [
        "online.safetensors",
        "target.safetensors",
        "optimizer.safetensors",
        "env.bin",
        "state.json",
    ]
    .iter()
    .map(|f| read(&before.join(f)))
    .collect();
    drop(t);
    let mut t = Trainer::resume(
        dir.path(),
        &[],
        |c| {
            Ok(FailingCatch {
                inner: Catch::new(c.num_envs),
                dir: dir.path().to_path_buf(),
                armed: true,
            })
        },
        &mut |n| panic!("{n}"),
    )
    .unwrap();
    let e = t.run(&never(), &mut quiet()).unwrap_err().to_string();
    assert!(e.contains("step-0000002000.partial/env.bin"), "{e}");
    assert_eq!(latest(dir.path()), before);
    assert!(!dir.path().join("checkpoints/step-0000002000").exists());
    for (f, bytes) in [
        "online.safetensors",
        "target.safetensors",
        "optimizer.safetensors",
        "env.bin",
        "state.json",
    ]
    .iter()
    .zip(&files)
    {
        assert!(read(&before.join(f)) == *bytes, "{f} changed");
    }
    drop(t);
    // And the run resumes from it.
    let t = Trainer::resume(dir.path(), &[], catch_env_failing(dir.path()), &mut |n| panic!("{n}"))
        .unwrap();
    assert_eq!(t.step(), 1000);
}

fn catch_env_failing(dir: &Path) -> impl FnOnce(&Config) -> Result<FailingCatch, DqnError> + '_ {
    move |c| {
        Ok(FailingCatch { inner: Catch::new(c.num_envs), dir: dir.to_path_buf(), armed: false })
    }
}

#[test]
fn the_run_directory_holds_every_artifact_and_the_logs_agree() {
    let dir = tempfile::tempdir().unwrap();
    let mut t =
        Trainer::new(catch_config(&["total_steps=4500"]), Catch::new(1), dir.path()).unwrap();
    t.run(&never(), &mut quiet()).unwrap();
    let d = dir.path();
    for f in [
        "config.toml",
        "metrics.csv",
        "model.safetensors",
        "best.safetensors",
        "best.json",
        "checkpoints/latest",
    ] {
        assert!(d.join(f).is_file(), "{f} missing");
    }
    let ckpts: Vec<String> = std::fs::read_dir(d.join("checkpoints"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n != "latest")
        .collect();
    let mut ckpts = ckpts;
    ckpts.sort();
    assert_eq!(ckpts, ["step-0000002000", "step-0000004000", "step-0000004500"]);
    // Older checkpoints keep only their network and state.
    assert!(d.join("checkpoints/step-0000002000/online.safetensors").is_file());
    assert!(!d.join("checkpoints/step-0000002000/optimizer.safetensors").exists());
    // The config round-trips.
    let c = Config::from_toml(&std::fs::read_to_string(d.join("config.toml")).unwrap()).unwrap();
    assert_eq!(&c, t.config());
    // Every CSV row is an event with the same step and values, and the other way round.
    let csv = String::from_utf8(read(&d.join("metrics.csv"))).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("kind,step,return,length,epsilon,loss,mean_q,steps_per_s,wall_time")
    );
    let events = events_without_timing(d);
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), events.len());
    let (mut games, mut trains) = (0, 0);
    for (row, (step, scalars)) in rows.iter().zip(&events) {
        let f: Vec<&str> = row.split(',').collect();
        assert_eq!(f[1].parse::<i64>().unwrap(), *step);
        let get = |tag: &str| scalars.iter().find(|(t, _)| t == tag).map(|(_, v)| *v).unwrap();
        match f[0] {
            "game" => {
                games += 1;
                assert_eq!(get("charts/episodic_return"), f[2].parse::<f32>().unwrap());
                assert_eq!(get("charts/episodic_length"), f[3].parse::<f32>().unwrap());
                assert_eq!(get("charts/epsilon"), f[4].parse::<f32>().unwrap());
            }
            "train" => {
                trains += 1;
                assert_eq!(get("losses/td_loss"), f[5].parse::<f64>().unwrap() as f32);
                assert_eq!(get("losses/q_values"), f[6].parse::<f64>().unwrap() as f32);
                assert!(f[7].parse::<f64>().unwrap() > 0.0);
            }
            k => panic!("unknown row kind {k}"),
        }
    }
    // 9-step games; an update at every even step after 500, a row per 250.
    assert_eq!(games, 4500 / 9);
    assert_eq!(trains, (501..4500).filter(|s| s % 2 == 0).count() / 250);
    let best: serde_json::Value = serde_json::from_slice(&read(&d.join("best.json"))).unwrap();
    assert!(best["score"].as_f64().unwrap() > -1.0);
}

fn breakout() -> atari_env::RomImage {
    atari_env::RomImage::from(&test_support::rom("breakout"))
}

#[test]
fn a_breakout_run_stopped_and_resumed_equals_the_uninterrupted_run_bit_for_bit() {
    let rom = breakout();
    let make = |c: &Config| {
        dqn::AtariVector::new(
            &rom,
            c.env_preset.atari().unwrap(),
            c.num_envs,
            c.threads,
            c.fire_starts,
        )
    };
    // The report's first run (its pipeline and FIRE starts), shortened: updates before and
    // after the stop.
    let mut c = Config::preset("report-run1").unwrap();
    c.apply_overrides(&[
        "total_steps=640",
        "learning_starts=200",
        "exploration_steps=400",
        "target_update=100",
        "buffer_size=1000",
        "checkpoint_every=100000",
        "log_every_updates=20",
        "save_replay=true",
    ])
    .unwrap();
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let s = Trainer::new(c.clone(), make(&c).unwrap(), a.path())
        .unwrap()
        .run(&never(), &mut quiet())
        .unwrap();
    assert_eq!(s.updates, (201..640).filter(|s| s % 4 == 0).count() as u64);

    let mut t = Trainer::new(c.clone(), make(&c).unwrap(), b.path()).unwrap();
    assert_eq!(t.train_until(320, &never(), &mut quiet()).unwrap(), Finish::Completed);
    t.checkpoint().unwrap();
    drop(t);
    let mut t = Trainer::resume(b.path(), &[], make, &mut |n| panic!("{n}")).unwrap();
    assert_eq!(t.step(), 320);
    t.run(&never(), &mut quiet()).unwrap();
    assert_same_run(a.path(), b.path());
    // The model is saved under the report's PyTorch names.
    let names: Vec<String> = qnet::inspect(&b.path().join("model.safetensors"))
        .unwrap()
        .into_iter()
        .map(|(n, _, _)| n)
        .collect();
    for n in ["network.0.weight", "network.0.bias", "network.7.weight", "network.9.bias"] {
        assert!(names.iter().any(|x| x == n), "{n} not in {names:?}");
    }
}

/// Catch that cannot save its state.
struct Stateless(Catch);

impl TrainingEnv for Stateless {
    type Outcome<'a> = &'a CatchBatch;
    fn num_envs(&self) -> usize {
        self.0.num_envs()
    }
    fn num_actions(&self) -> usize {
        self.0.num_actions()
    }
    fn layout(&self) -> ObsLayout {
        self.0.layout()
    }
    fn reset(&mut self, seed: u64) -> Result<&CatchBatch, DqnError> {
        self.0.reset(seed)
    }
    fn step(&mut self, actions: &[usize]) -> Result<&CatchBatch, DqnError> {
        self.0.step(actions)
    }
    fn save_state(&self) -> Option<Vec<u8>> {
        None
    }
    fn load_state(&mut self, _: &[u8]) -> Result<(), DqnError> {
        Err(DqnError::Config("stateless".into()))
    }
}

#[test]
fn an_environment_that_cannot_save_its_state_starts_new_games_on_resume() {
    let dir = tempfile::tempdir().unwrap();
    let c = catch_config(&["total_steps=1000", "save_replay=true"]);
    Trainer::new(c, Stateless(Catch::new(1)), dir.path())
        .unwrap()
        .run(&never(), &mut quiet())
        .unwrap();
    let mut notes = Vec::new();
    let mut t = Trainer::resume(
        dir.path(),
        &["total_steps=1100".into()],
        |c| Ok(Stateless(Catch::new(c.num_envs))),
        &mut |n| notes.push(n.to_string()),
    )
    .unwrap();
    assert!(
        notes.iter().any(|n| n.contains("no environment state") && n.contains("seeded with 1003")),
        "{notes:?}"
    );
    // The saved memory continues transitions of the old games, so it is not used either.
    assert!(notes.iter().any(|n| n.contains("no replay memory usable without")), "{notes:?}");
    t.run(&never(), &mut quiet()).unwrap();
    assert_eq!(t.replay().len(), 100);
}

#[test]
fn every_switch_changes_training() {
    let variants: &[&[&str]] = &[
        &[],
        &["double_dqn=true"],
        &["dueling=true"],
        &["loss=mse"],
        &["optimizer=rmsprop"],
        &["optimizer=deepmind_rmsprop", "learning_rate=2.5e-4"],
        &["max_grad_norm=0.01"],
        &["optimizer_eps=1e-3"],
        &["gamma=0.5"],
    ];
    let mut seen: Vec<(Vec<u8>, String)> = Vec::new();
    for v in variants {
        let mut extra = vec!["total_steps=1200", "learning_starts=200", "checkpoint_every=100000"];
        extra.extend_from_slice(v);
        let dir = tempfile::tempdir().unwrap();
        let mut t = Trainer::new(catch_config(&extra), Catch::new(1), dir.path()).unwrap();
        t.run(&never(), &mut quiet()).unwrap();
        let weights = read(&dir.path().join("model.safetensors"));
        let name = format!("{v:?}");
        if let Some((_, other)) = seen.iter().find(|(w, _)| *w == weights) {
            panic!("{name} trains exactly as {other}");
        }
        seen.push((weights, name));
    }
}

/// Catch with lives: 3 at each episode's start, one lost at its first step, so the loss must be
/// seen across the same-step autoreset. Logs `(raw reward, terminated, lost)` per step.
struct LivesCatch {
    inner: Catch,
    first_step: bool,
    lives: i32,
    obs_lives: i32,
    log: Vec<(f64, bool, bool)>,
}

struct LivesOutcome<'a> {
    inner: &'a CatchBatch,
    lives: i32,
    obs_lives: i32,
}

impl dqn::Outcome for LivesOutcome<'_> {
    fn obs(&self) -> &[u8] {
        self.inner.obs()
    }
    fn final_obs(&self, env: usize) -> Option<&[u8]> {
        self.inner.final_obs(env)
    }
    fn reward(&self, env: usize) -> f64 {
        self.inner.reward(env)
    }
    fn terminated(&self, env: usize) -> bool {
        self.inner.terminated(env)
    }
    fn truncated(&self, env: usize) -> bool {
        self.inner.truncated(env)
    }
    fn lives(&self, _env: usize) -> i32 {
        self.lives
    }
    fn obs_lives(&self, _env: usize) -> i32 {
        self.obs_lives
    }
    fn game_end(&self, env: usize) -> Option<dqn::GameEnd> {
        self.inner.game_end(env)
    }
}

impl TrainingEnv for LivesCatch {
    type Outcome<'a> = LivesOutcome<'a>;
    fn num_envs(&self) -> usize {
        1
    }
    fn num_actions(&self) -> usize {
        self.inner.num_actions()
    }
    fn layout(&self) -> ObsLayout {
        self.inner.layout()
    }
    fn reset(&mut self, seed: u64) -> Result<LivesOutcome<'_>, DqnError> {
        (self.first_step, self.lives, self.obs_lives) = (true, 3, 3);
        let inner = self.inner.reset(seed)?;
        Ok(LivesOutcome { inner, lives: 3, obs_lives: 3 })
    }
    fn step(&mut self, actions: &[usize]) -> Result<LivesOutcome<'_>, DqnError> {
        let lost = std::mem::replace(&mut self.first_step, false);
        self.lives -= i32::from(lost);
        let inner = self.inner.step(actions)?;
        use dqn::Outcome;
        let terminated = inner.terminated(0);
        self.log.push((inner.reward(0), terminated, lost));
        let lives = self.lives;
        if terminated {
            (self.first_step, self.lives) = (true, 3);
        }
        self.obs_lives = self.lives;
        Ok(LivesOutcome { inner, lives, obs_lives: self.obs_lives })
    }
    fn save_state(&self) -> Option<Vec<u8>> {
        None
    }
    fn load_state(&mut self, _state: &[u8]) -> Result<(), DqnError> {
        Ok(())
    }
}

#[test]
fn a_life_lost_at_the_first_step_after_an_autoreset_is_terminal_and_punished() {
    let dir = tempfile::tempdir().unwrap();
    // 300 steps of a run that would start learning at 1,000.
    let config = catch_config(&[
        "total_steps=2000",
        "learning_starts=1000",
        "life_loss_terminal=true",
        "life_loss_penalty=0.5",
    ]);
    let env =
        LivesCatch { inner: Catch::new(1), first_step: true, lives: 3, obs_lives: 3, log: vec![] };
    let mut t = Trainer::new(config, env, dir.path()).unwrap();
    t.train_until(300, &never(), &mut quiet()).unwrap();
    let log = &t.env().log;
    assert_eq!(log.len(), 300);
    assert!(log.iter().filter(|s| s.1).count() >= 5, "the run should cross episode ends");
    let mem = t.replay();
    assert_eq!(mem.len_of(0), 300);
    let mut out = dqn::SampleBuffers::new(mem.layout(), 1);
    for (k, &(raw, terminated, lost)) in log.iter().enumerate() {
        mem.read(0, k, 0, &mut out);
        let done = terminated || lost;
        assert_eq!(out.dones[0], if done { 1.0 } else { 0.0 }, "step {k}");
        let clipped = if raw > 0.0 {
            1.0
        } else if raw < 0.0 {
            -1.0
        } else {
            0.0
        };
        let expected = clipped - if lost { 0.5 } else { 0.0 };
        assert_eq!(out.rewards[0], expected, "step {k}");
    }
}

/// The report's first run on Breakout, shortened as in the resume test above (updates from
/// step 200 on), with `extra` keys.
fn short_breakout(extra: &[&str]) -> Config {
    let mut c = Config::preset("report-run1").unwrap();
    c.apply_overrides(&[
        "total_steps=640",
        "learning_starts=200",
        "exploration_steps=400",
        "target_update=100",
        "buffer_size=1000",
        "checkpoint_every=100000",
        "log_every_updates=20",
        "save_replay=true",
    ])
    .unwrap();
    c.apply_overrides(extra).unwrap();
    c
}

fn breakout_env(rom: &atari_env::RomImage, c: &Config) -> Result<dqn::AtariVector, DqnError> {
    dqn::AtariVector::new(rom, c.env_preset.atari().unwrap(), c.num_envs, c.threads, c.fire_starts)
}

/// Every name in a run's `videos/` folder, sorted (hidden ones and temporaries included).
fn video_listing(run: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(run.join("videos"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    names
}

/// Checks that `file` is an MP4 of `frames` H.264 frames of the Atari screen: by ffprobe when
/// it is installed, else by its first box (`ftyp`, the MP4 signature).
fn assert_mp4(file: &Path, frames: u64) {
    let bytes = read(file);
    assert_eq!(&bytes[4..8], b"ftyp", "{} is not an MP4", file.display());
    let out = match std::process::Command::new("ffprobe")
        .args(["-v", "error", "-count_frames", "-select_streams", "v:0", "-show_entries"])
        .args(["stream=codec_name,width,height,nb_read_frames", "-of", "csv=p=0"])
        .arg(file)
        .output()
    {
        Ok(out) => out,
        Err(_) => {
            eprintln!("NOTE: ffprobe is not on PATH, so the videos were not decoded");
            return;
        }
    };
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success() && stderr.trim().is_empty(), "{}: {stderr}", file.display());
    assert_eq!(
        String::from_utf8(out.stdout).unwrap().trim(),
        format!("h264,160,210,{frames}"),
        "{}",
        file.display()
    );
}

/// The videos a trainer wrote: (step, path, frames); panics on a failed or abandoned one.
fn written(t: &Trainer<dqn::AtariVector>) -> Vec<(u64, std::path::PathBuf, u64)> {
    t.videos()
        .iter()
        .map(|v| match v {
            dqn::videos::TrainingVideo::Written { step, path, frames, .. } => {
                (*step, path.clone(), *frames)
            }
            other => panic!("{other}"),
        })
        .collect()
}

/// `capture_video` records a whole evaluation game every `video_every` steps, named by step,
/// and the run is bit for bit the run without it: networks, optimizer, replay memory,
/// generators, logs and best model. Stopped after the checkpoint of a video's step and before
/// its video was complete (its file missing, a half-written one in `.recording/`), the resumed
/// run records that video first (the same bytes as the uninterrupted run's), keeps the others
/// and goes on with the schedule: no video lost, none repeated.
#[test]
fn videos_while_training_change_nothing_and_keep_their_schedule_across_a_resume() {
    let rom = breakout();
    let make = |c: &Config| breakout_env(&rom, c);
    let (plain, filmed, resumed) =
        (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let c = short_breakout(&[]);
    Trainer::new(c.clone(), make(&c).unwrap(), plain.path())
        .unwrap()
        .run(&never(), &mut quiet())
        .unwrap();
    assert!(!plain.path().join("videos").exists(), "no videos unless asked for");

    let c = short_breakout(&["capture_video=true", "video_every=200"]);
    let mut t = Trainer::new(c.clone(), make(&c).unwrap(), filmed.path()).unwrap();
    t.run(&never(), &mut quiet()).unwrap();
    assert_same_run(plain.path(), filmed.path());
    let names = ["step-0000000200.mp4", "step-0000000400.mp4", "step-0000000600.mp4"];
    assert_eq!(video_listing(filmed.path()), names);
    let videos = written(&t);
    assert_eq!(videos.iter().map(|v| v.0).collect::<Vec<_>>(), [200, 400, 600]);
    for ((_, path, frames), name) in videos.iter().zip(names) {
        assert_eq!(*path, filmed.path().join("videos").join(name));
        // A whole game with the report's FIRE starts: more than the 16 frames of a step.
        assert!(*frames > 300, "{frames} frames");
        assert_mp4(path, *frames);
    }
    drop(t);

    let mut t = Trainer::new(c.clone(), make(&c).unwrap(), resumed.path()).unwrap();
    t.train_until(400, &never(), &mut quiet()).unwrap();
    t.checkpoint().unwrap();
    drop(t);
    let videos = resumed.path().join("videos");
    std::fs::remove_file(videos.join(names[1])).unwrap();
    std::fs::create_dir(videos.join(".recording")).unwrap();
    std::fs::write(videos.join(".recording/breakout-episode-001.mp4"), b"half").unwrap();
    let first = std::fs::metadata(videos.join(names[0])).unwrap().modified().unwrap();
    let mut t = Trainer::resume(resumed.path(), &[], make, &mut |n| panic!("{n}")).unwrap();
    assert_eq!(t.step(), 400);
    t.run(&never(), &mut quiet()).unwrap();
    assert_eq!(written(&t).iter().map(|v| v.0).collect::<Vec<_>>(), [400, 600]);
    assert_eq!(video_listing(resumed.path()), names, "no leftover, no repeat");
    assert_eq!(std::fs::metadata(videos.join(names[0])).unwrap().modified().unwrap(), first);
    for name in names {
        let (a, b) = (filmed.path().join("videos").join(name), videos.join(name));
        assert!(read(&a) == read(&b), "{name} differs from the uninterrupted run's");
    }
    assert_same_run(plain.path(), resumed.path());

    // Stopped between two videos, the continuation records the next one only.
    let between = tempfile::tempdir().unwrap();
    let mut t = Trainer::new(c.clone(), make(&c).unwrap(), between.path()).unwrap();
    t.train_until(320, &never(), &mut quiet()).unwrap();
    t.checkpoint().unwrap();
    drop(t);
    let mut t = Trainer::resume(between.path(), &[], make, &mut |n| panic!("{n}")).unwrap();
    t.run(&never(), &mut quiet()).unwrap();
    assert_eq!(written(&t).iter().map(|v| v.0).collect::<Vec<_>>(), [400, 600]);
    assert_eq!(video_listing(between.path()), names);
}

/// A video that cannot be written (here its folder cannot be made: a file holds its name)
/// is a warning, and the run trains on to its end as it would have without videos.
#[test]
fn a_video_that_cannot_be_written_does_not_stop_training() {
    let rom = breakout();
    let c = short_breakout(&[
        "total_steps=260",
        "capture_video=true",
        "video_every=100",
        "save_replay=false",
    ]);
    let dir = tempfile::tempdir().unwrap();
    let mut t = Trainer::new(c.clone(), breakout_env(&rom, &c).unwrap(), dir.path()).unwrap();
    std::fs::write(dir.path().join("videos"), b"not a folder").unwrap();
    let s = t.run(&never(), &mut quiet()).unwrap();
    assert_eq!((s.finish, s.step), (Finish::Completed, 260));
    let failed: Vec<(u64, String)> = t
        .videos()
        .iter()
        .map(|v| match v {
            dqn::videos::TrainingVideo::Failed { step, reason } => (*step, reason.clone()),
            other => panic!("{other:?}"),
        })
        .collect();
    assert_eq!(failed.iter().map(|f| f.0).collect::<Vec<_>>(), [100, 200]);
    assert!(failed[0].1.contains("videos"), "{failed:?}");
    assert!(t.videos()[0].to_string().contains("training goes on"));
    assert_eq!(read(&dir.path().join("videos")), b"not a folder");
    assert!(latest(dir.path()).ends_with("step-0000000260"));
}

/// Videos need a game with a screen: the catch environment refuses `capture_video` by its
/// config, and an environment without a ROM behind an Atari config is refused by the trainer.
#[test]
fn capture_video_is_refused_where_there_is_no_game_to_record() {
    let mut c = catch_config(&[]);
    let e = c.apply_overrides(&["capture_video=true"]).unwrap_err().to_string();
    assert!(e.contains("no screen to record") && e.contains("capture_video = false"), "{e}");
    let c = catch_config(&["env_preset=cleanrl", "capture_video=true"]);
    let dir = tempfile::tempdir().unwrap();
    let e = Trainer::new(c, Catch::new(1), dir.path()).err().unwrap().to_string();
    assert!(e.contains("has no game to record"), "{e}");
}
