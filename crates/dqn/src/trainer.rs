//! The DQN loop, step by step in the order of CleanRL's `dqn_atari.py` and the report's
//! `Deep_Q_Learning`, with a run directory around it.
//!
//! One iteration of [`Trainer::run`], with `t` the number of environment steps so far:
//!
//! 1. **Act**: each environment `i` explores with probability ε(t + i) (linear decay from
//!    `epsilon_start` to `epsilon_end` over `exploration_steps`, or `exploration_fraction` of
//!    `total_steps`) with a uniform random action,
//!    else takes the online network's greedy action.
//! 2. **Step** every environment (same-step autoreset: a finished episode's last observation
//!    comes with the step, the next episode's first replaces it).
//! 3. **Store** each transition: the reward clipped to its sign when `clip_rewards`, `done` when
//!    the environment terminated (not when it was truncated: the next observation is then
//!    bootstrapped from, as CleanRL does) or, with `life_loss_terminal`, when a life was lost;
//!    a lost life also costs `life_loss_penalty` (the report's `DQN_punish`).
//!    Finished games are logged with their raw scores.
//! 4. **Learn**: for each of the `num_envs` environment steps `s` just taken, once
//!    `s > learning_starts`: an update on a uniform minibatch when `s % train_frequency == 0`,
//!    and a target-network copy when `s % target_update == 0`. With one environment this is
//!    exactly CleanRL's loop; with N, steps count environment steps (the vector env advances
//!    `t` by N), so the ratio of updates to experience and every schedule stay the same.
//! 5. **Checkpoint** every `checkpoint_every` steps, when stopped, and at the end.
//! 6. **Video**, with `capture_video`: every `video_every` steps, one evaluation game of the
//!    online network recorded as `videos/step-<t>.mp4`, on an environment and generators of
//!    its own, so that the run is the same with or without it (see [`crate::videos`]).
//!
//! Random numbers come from the trainer's generator (ε decisions and random actions) and the
//! replay memory's (minibatches), both saved in checkpoints; the network is initialised from
//! `seed`, environment `i` is seeded with `seed + i`.
//!
//! **Run directory**:
//!
//! - `lock`: held (an OS file lock, released by the kernel when the process ends in any way)
//!   by the one process that trains in the directory; a second is refused with its PID.
//! - `config.toml`: the resolved configuration (rewritten on resume with its overrides, once
//!   every check of the resume has passed).
//! - `metrics.csv`, `events.out.tfevents.<time>.<host>`: see [`crate::metrics`].
//! - `model.safetensors`: the online network at the last checkpoint, under the PyTorch names of
//!   the report's `DQN` module (`network.0.weight`, ...).
//!   `model.json` records its step, length and checksum.
//! - `best.safetensors`, `best.json`: the network with the highest mean raw score over the last
//!   `best_window` games, kept in memory when it improves and written at the next `train` row,
//!   checkpoint or stop; `best.json` holds its score, step, length and checksum. It is derived
//!   data: a missing or damaged one is rebuilt from the games after a resume.
//! - `checkpoints/step-<t>/`: `online.safetensors`, `target.safetensors`,
//!   `optimizer.safetensors`, `state.json` (step, generators, statistics, log positions),
//!   `env.bin` (the environments' state, when they can save it), `replay.bin` (with
//!   `save_replay`) and `manifest.json` (every file's length and checksum); see
//!   [`crate::checkpoint`]. The newest `keep_checkpoints` stay resumable, older ones keep only
//!   their network and `state.json`. `checkpoints/latest` names the newest.
//! - `videos/step-<t>.mp4`: with `capture_video`, see [`crate::videos`].
//!
//! **Resume** continues from the newest checkpoint that verifies, saying which it passed over
//! and why; a run stopped before its first checkpoint starts again from step 0 with its saved
//! config. Nothing in the directory changes before every check has passed. It is exact (the same numbers as an uninterrupted run)
//! when the checkpoint has the replay memory and the environments' state, and `threads` is
//! unchanged (the update sums its threads' gradients in a fixed order per thread count).
//! The Atari vector env and Catch save their state (emulators, wrapper buffers, random
//! streams), so the replay memory is what decides: with `save_replay` (`--save-replay`) the
//! continuation is the uninterrupted run bit for bit; without it the memory starts empty and
//! learning pauses for another `learning_starts` steps while it refills (ε, the networks, the
//! optimizer and the generators continue). An environment that cannot save its state starts
//! new games seeded with `seed + t`. [`Trainer::resume`] says which applies. The videos keep
//! their schedule: the next is at the next multiple of `video_every` after the resumed step,
//! and a video due at the resumed step itself that is missing (the run stopped while
//! recording it) is recorded first.

use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Instant, SystemTime, UNIX_EPOCH};

use qnet::{Head, Learner, LearnerConfig, Loss, NetSpec, QNet, TargetRule};
use serde::{Deserialize, Serialize};

use durable::DirLock;

use crate::checkpoint::{self, FileDigest, Manifest};
use crate::config::{Config, LossKind, NetworkKind, FIXED_ON_RESUME};
use crate::env::{Environment, Outcome};
use crate::files::{sync_dir, write_atomic, write_bytes_atomic};
use crate::metrics::Metrics;
use crate::progress::{ProgressBar, Status};
use crate::replay::{ObsLayout, ReplayMemory, SampleBuffers};
use crate::rng::Rng;
use crate::videos::{self, TrainingVideo, VideoCapture};
use crate::DqnError;

/// Window of the score shown by the progress display.
const RECENT: usize = 100;
const STATE_FORMAT: u32 = 1;

/// How a call to [`Trainer::run`] ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Finish {
    /// `total_steps` reached.
    Completed,
    /// Stopped by the caller's flag (Ctrl-C) after a whole step, with a checkpoint written.
    Interrupted,
}

/// What a run did.
#[derive(Clone, Debug)]
pub struct Summary {
    pub finish: Finish,
    pub step: u64,
    pub updates: u64,
    pub games: u64,
    pub best_score: Option<f64>,
    pub checkpoint: PathBuf,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
struct Best {
    score: f64,
    step: u64,
    games: u64,
}

/// `best.json` and `model.json`: what the model file beside them is, with its digest.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct ModelRecord {
    #[serde(skip_serializing_if = "Option::is_none")]
    score: Option<f64>,
    step: u64,
    #[serde(skip_serializing_if = "Option::is_none")]
    games: Option<u64>,
    file: FileDigest,
}

/// The files of a run directory, which `--restart` (and a resume with no checkpoint) removes;
/// anything else in the directory is not the trainer's, and is never deleted.
fn is_run_file(name: &str) -> bool {
    matches!(
        name,
        "config.toml"
            | "metrics.csv"
            | "model.safetensors"
            | "model.json"
            | "best.safetensors"
            | "best.json"
            | "checkpoints"
            | "videos"
    ) || name.starts_with("events.out.tfevents.")
        || (name.starts_with('.') && name.ends_with(".tmp"))
}

/// Removes a run's files from `dir` (whose lock the caller holds), or none when something
/// else is there.
fn clear_run_files(dir: &Path) -> Result<(), DqnError> {
    let run_err = |message: String| DqnError::RunDir { path: dir.to_path_buf(), message };
    let mut doomed = Vec::new();
    for e in std::fs::read_dir(dir).map_err(DqnError::io(dir))? {
        let e = e.map_err(DqnError::io(dir))?;
        let name = e.file_name().to_string_lossy().into_owned();
        if name == DirLock::FILE_NAME {
            continue;
        }
        if !is_run_file(&name) {
            return Err(run_err(format!(
                "holds `{name}`, which is not a file of a training run; nothing was deleted                  (a restart deletes only a run's own files): move it away or choose another                  directory"
            )));
        }
        doomed.push(e.path());
    }
    for path in doomed {
        let removed = if path.is_dir() {
            std::fs::remove_dir_all(&path)
        } else {
            std::fs::remove_file(&path)
        };
        removed.map_err(DqnError::io(&path))?;
    }
    Ok(())
}

/// Takes the run directory's lock, with the message a second process gets.
fn lock_run_dir(dir: &Path) -> Result<DirLock, DqnError> {
    DirLock::acquire(dir).map_err(|e| match e {
        durable::LockError::Held { pid, .. } => DqnError::RunDir {
            path: dir.to_path_buf(),
            message: format!(
                "is in use by another atari-dqn process{}; wait for it to finish (or stop it                  with Ctrl-C or `kill`, which writes a checkpoint), or choose another directory",
                pid.map_or(String::new(), |p| format!(" (PID {p})"))
            ),
        },
        durable::LockError::Io { path, source } => DqnError::Io { path, source },
    })
}

/// Claims a new, empty run directory `parent/base` (or `base-2`, `base-3`, ...): creating a
/// directory is atomic, so two runs started at the same moment never share one.
pub fn claim_run_dir(parent: &Path, base: &str) -> Result<PathBuf, DqnError> {
    std::fs::create_dir_all(parent).map_err(DqnError::io(parent))?;
    for k in 1..=10_000u32 {
        let name = if k == 1 { base.to_string() } else { format!("{base}-{k}") };
        let path = parent.join(name);
        match std::fs::create_dir(&path) {
            Ok(()) => return Ok(path),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(DqnError::Io { path, source: e }),
        }
    }
    Err(DqnError::RunDir {
        path: parent.join(base),
        message: "and 10,000 more of that name exist; give the run a name with --run-dir".into(),
    })
}

/// Everything in `state.json`.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct TrainerState {
    format: u32,
    step: u64,
    updates: u64,
    learn_base: u64,
    games: u64,
    rng: Rng,
    replay_rng: Rng,
    /// The current observations of all environments, hex.
    obs: String,
    prev_lives: Vec<Option<i32>>,
    scores: Vec<f64>,
    best: Option<Best>,
    loss_sum: f64,
    q_sum: f64,
    row_updates: u64,
    metrics_len: u64,
    events_file: String,
    events_len: u64,
    env_saved: bool,
    replay_saved: bool,
    threads: usize,
    /// The matrix-product path that trained (see `qnet::kernels`); empty in older checkpoints.
    #[serde(default)]
    kernels: String,
}

/// Running statistics of the logs.
#[derive(Debug)]
struct Stats {
    games: u64,
    /// Scores of the last `max(best_window, RECENT)` games.
    scores: VecDeque<f64>,
    best: Option<Best>,
    best_dirty: bool,
    loss_sum: f64,
    q_sum: f64,
    row_updates: u64,
    row_start: Instant,
    row_step: u64,
}

impl Stats {
    fn mean_of_last(&self, n: usize) -> Option<f64> {
        let n = n.min(self.scores.len());
        (n > 0).then(|| self.scores.iter().rev().take(n).sum::<f64>() / n as f64)
    }
}

/// A DQN agent training on `E` (see the module docs).
pub struct Trainer<E: Environment> {
    config: Config,
    env: E,
    learner: Learner,
    replay: ReplayMemory,
    rng: Rng,
    layout: ObsLayout,
    num_envs: usize,
    num_actions: usize,
    obs: Vec<u8>,
    prev_lives: Vec<Option<i32>>,
    actions: Vec<usize>,
    greedy: Vec<usize>,
    explore: Vec<bool>,
    sample: SampleBuffers,
    step: u64,
    learn_base: u64,
    stats: Stats,
    best_net: QNet,
    dir: PathBuf,
    metrics: Metrics,
    rule: TargetRule,
    loss: Loss,
    /// The step and directory of the last checkpoint this process wrote.
    last_checkpoint: Option<(u64, PathBuf)>,
    /// With `capture_video`: the game and folder of the training videos.
    video: Option<VideoCapture>,
    /// A video due at the resumed step that is missing, recorded before the first step.
    video_owed: bool,
    /// The videos this process recorded or failed to.
    videos: Vec<TrainingVideo>,
    /// Held for the trainer's life (declared last, so released after everything is written).
    _lock: DirLock,
}

fn wall_time() -> f64 {
    SystemTime::now().duration_since(UNIX_EPOCH).map_or(0.0, |d| d.as_secs_f64())
}

fn hex(bytes: &[u8]) -> String {
    const DIGITS: &[u8; 16] = b"0123456789abcdef";
    let mut s = String::with_capacity(2 * bytes.len());
    for b in bytes {
        s.push(DIGITS[(b >> 4) as usize] as char);
        s.push(DIGITS[(b & 15) as usize] as char);
    }
    s
}

fn unhex(s: &str) -> Option<Vec<u8>> {
    let d = |c: u8| (c as char).to_digit(16).map(|v| v as u8);
    s.as_bytes().chunks(2).map(|p| Some(d(p[0])? << 4 | d(*p.get(1)?)?)).collect()
}

/// `np.sign`: zero stays zero.
fn sign(r: f64) -> f64 {
    if r > 0.0 {
        1.0
    } else if r < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// The network a config describes for observations of `layout`.
pub fn network_spec(config: &Config, layout: ObsLayout) -> Result<NetSpec, DqnError> {
    let head = if config.dueling { Head::Dueling } else { Head::Standard };
    let input = [layout.stack, layout.height, layout.width];
    match config.network {
        NetworkKind::Nature if input != [4, 84, 84] => Err(DqnError::Config(format!(
            "the nature network takes 4x84x84 stacks, the environment gives {input:?}; set \
             network = \"tiny\" or use an Atari preset"
        ))),
        NetworkKind::Nature => Ok(NetSpec::nature(head)),
        NetworkKind::Tiny => Ok(NetSpec::tiny(input, head)),
    }
}

/// The checkpoint `latest` names when it has no manifest at all and is the only reason no
/// checkpoint verifies: a run of an atari-dqn from before checkpoint manifests, whose `latest`
/// was always its one complete checkpoint (newer ones are published only with a manifest).
fn legacy_latest<'a>(
    damaged: &'a [(checkpoint::Entry, checkpoint::Damage)],
    latest: &Result<String, String>,
) -> Option<&'a checkpoint::Entry> {
    let name = latest.as_ref().ok()?;
    let (entry, damage) = damaged.first()?;
    let without_manifest = damage.file == checkpoint::MANIFEST
        && !entry.path.join(checkpoint::MANIFEST).exists()
        && entry.path.join("state.json").is_file();
    (entry.name == *name && without_manifest).then_some(entry)
}

/// What `checkpoints/latest` names, or why it names nothing usable.
fn read_latest(root: &Path) -> Result<String, String> {
    let path = root.join("latest");
    let text = match std::fs::read(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Err("is missing".into()),
        Err(e) => return Err(format!("cannot be read ({e})")),
    };
    let name = String::from_utf8_lossy(&text).trim().to_string();
    if checkpoint::step_of(&name).is_none() || !root.join(&name).is_dir() {
        let shown: String = name.chars().take(40).collect();
        return Err(format!("is damaged (it names `{shown}`, which is no checkpoint)"));
    }
    Ok(name)
}

/// The training videos of a run with `capture_video` on `env`, which must play an Atari game.
fn video_capture<E: Environment>(
    config: &Config,
    env: &E,
    dir: &Path,
) -> Result<VideoCapture, DqnError> {
    let rom = env.rom().ok_or_else(|| {
        DqnError::Config(
            "capture_video records games of an Atari environment, and this environment has no \
             game to record; set capture_video = false"
                .into(),
        )
    })?;
    VideoCapture::new(config, rom, dir)
}

fn state_err(path: &Path, message: impl Into<String>) -> DqnError {
    DqnError::Checkpoint { path: path.to_path_buf(), message: message.into() }
}

impl<E: Environment> Trainer<E> {
    /// Builds everything but the run directory's files.
    fn build(
        config: Config,
        env: E,
        dir: &Path,
        lock: DirLock,
        metrics: impl FnOnce() -> Result<Metrics, DqnError>,
    ) -> Result<Trainer<E>, DqnError> {
        config.validate()?;
        let layout = env.layout();
        let (num_envs, num_actions) = (env.num_envs(), env.num_actions());
        if num_envs != config.num_envs {
            return Err(DqnError::Config(format!(
                "the environment has {num_envs} copies, the config asks for num_envs = {}",
                config.num_envs
            )));
        }
        let spec = network_spec(&config, layout)?;
        let net = QNet::new(&spec, num_actions, config.seed)?;
        let best_net = net.clone();
        let learner_config = LearnerConfig {
            threads: config.threads,
            batch_size: config.batch_size,
            max_grad_norm: config.max_grad_norm.map(|m| m as f32),
        };
        let learner = Learner::new(net, config.optimizer_config(), learner_config)?;
        let replay =
            ReplayMemory::new(layout, config.buffer_size, num_envs, Rng::new(config.seed, 2))?;
        let rule = if config.double_dqn { TargetRule::Double } else { TargetRule::Max };
        let loss = match config.loss {
            LossKind::Huber => Loss::Huber,
            LossKind::Mse => Loss::Mse,
        };
        let window = config.best_window.max(RECENT);
        let video =
            if config.capture_video { Some(video_capture(&config, &env, dir)?) } else { None };
        // The run directory's files come after the large allocations, so that a memory that
        // does not fit leaves nothing behind.
        let metrics = metrics()?;
        Ok(Trainer {
            rng: Rng::new(config.seed, 1),
            sample: SampleBuffers::new(layout, config.batch_size),
            obs: vec![0; num_envs * layout.obs_len()],
            prev_lives: vec![None; num_envs],
            actions: vec![0; num_envs],
            greedy: vec![0; num_envs],
            explore: vec![false; num_envs],
            step: 0,
            learn_base: 0,
            stats: Stats {
                games: 0,
                scores: VecDeque::with_capacity(window),
                best: None,
                best_dirty: false,
                loss_sum: 0.0,
                q_sum: 0.0,
                row_updates: 0,
                row_start: Instant::now(),
                row_step: 0,
            },
            best_net,
            dir: dir.to_path_buf(),
            metrics,
            rule,
            loss,
            last_checkpoint: None,
            video,
            video_owed: false,
            videos: Vec::new(),
            _lock: lock,
            config,
            env,
            learner,
            replay,
            layout,
            num_envs,
            num_actions,
        })
    }

    /// A new run in `dir`, which must not exist yet or be empty.
    pub fn new(config: Config, env: E, dir: &Path) -> Result<Trainer<E>, DqnError> {
        Trainer::create(config, env, dir, false)
    }

    /// A new run in `dir` that replaces the run there (its checkpoints, logs and models are
    /// deleted); refused if the directory holds anything that is not a run's file.
    pub fn restart(config: Config, env: E, dir: &Path) -> Result<Trainer<E>, DqnError> {
        Trainer::create(config, env, dir, true)
    }

    fn create(config: Config, env: E, dir: &Path, restart: bool) -> Result<Trainer<E>, DqnError> {
        config.validate()?;
        let run_err = |message: String| DqnError::RunDir { path: dir.to_path_buf(), message };
        std::fs::create_dir_all(dir).map_err(|e| {
            let what = if dir.exists() { "cannot be written to" } else { "cannot be created" };
            run_err(format!("{what}: {e}"))
        })?;
        let lock = lock_run_dir(dir)?;
        let entries =
            std::fs::read_dir(dir).map_err(|e| run_err(format!("cannot be read: {e}")))?;
        let mut others = entries.flatten().filter(|e| e.file_name() != DirLock::FILE_NAME);
        if others.next().is_some() {
            if !restart {
                return Err(run_err(
                    "already holds files; continue that run with --resume, start it afresh \
                     with --restart (deletes its checkpoints and logs), or choose another \
                     directory"
                        .into(),
                ));
            }
            clear_run_files(dir)?;
        }
        Trainer::start(config, env, dir, lock)
    }

    /// Step 0 of a run in the locked, empty (but for the lock) directory `dir`.
    fn start(config: Config, env: E, dir: &Path, lock: DirLock) -> Result<Trainer<E>, DqnError> {
        let files = || {
            let ckpt = dir.join("checkpoints");
            std::fs::create_dir_all(&ckpt).map_err(DqnError::io(&ckpt))?;
            write_bytes_atomic(&dir.join("config.toml"), config.to_toml().as_bytes())?;
            let mut metrics = Metrics::create(dir, wall_time())?;
            metrics.run_start(wall_time(), &config)?;
            Ok(metrics)
        };
        let mut t = Trainer::build(config.clone(), env, dir, lock, files)?;
        let seed = t.config.seed;
        t.start_episodes(seed)?;
        Ok(t)
    }

    /// Resets every environment and starts its episode in the replay memory.
    fn start_episodes(&mut self, seed: u64) -> Result<(), DqnError> {
        let out = self.env.reset(seed)?;
        self.obs.copy_from_slice(out.obs());
        let len = self.layout.obs_len();
        for i in 0..self.num_envs {
            self.replay.begin(i, &self.obs[i * len..(i + 1) * len])?;
            self.prev_lives[i] = Some(out.obs_lives(i));
        }
        Ok(())
    }

    /// Continues the run in `dir` from its newest checkpoint that verifies, with `overrides`
    /// applied to its config (e.g. `total_steps=N` to extend it). `make_env` builds the
    /// environments from the resolved config; `note` hears what will not be exact and which
    /// checkpoints were passed over. Nothing in `dir` changes unless the resume goes ahead.
    pub fn resume(
        dir: &Path,
        overrides: &[String],
        make_env: impl FnOnce(&Config) -> Result<E, DqnError>,
        note: &mut dyn FnMut(&str),
    ) -> Result<Trainer<E>, DqnError> {
        let config_path = dir.join("config.toml");
        if !config_path.exists() {
            return Err(DqnError::RunDir {
                path: dir.to_path_buf(),
                message: "has no config.toml: it is not a run directory (a run is started with \
                          `train --run-dir DIR`)"
                    .into(),
            });
        }
        let lock = lock_run_dir(dir)?;
        let text = std::fs::read_to_string(&config_path).map_err(DqnError::io(&config_path))?;
        let saved = Config::from_toml(&text).map_err(|e| {
            state_err(
                &config_path,
                format!(
                    "is damaged ({e}); repair it, or start afresh with `train --run-dir {} \
                     --restart`",
                    dir.display()
                ),
            )
        })?;
        let mut config = saved.clone();
        config.apply_overrides(overrides)?;
        let diff = config.differences(&saved);
        if let Some(k) = diff.keys().find(|k| FIXED_ON_RESUME.contains(&k.as_str())) {
            return Err(DqnError::Config(format!(
                "`{k}` cannot change when resuming (the saved state depends on it); keys fixed for \
                 a run: {}",
                FIXED_ON_RESUME.join(", ")
            )));
        }
        // A schedule given as a fraction of the run keeps the span it had: extending a run
        // must not send ε back up.
        if let Some(f) = saved.exploration_fraction.filter(|_| {
            config.total_steps != saved.total_steps
                && config.exploration_fraction == saved.exploration_fraction
        }) {
            let steps = (f * saved.total_steps as f64).round() as u64;
            config.exploration_fraction = None;
            config.exploration_steps = Some(steps);
            config.validate()?;
            note(&format!(
                "total_steps changed from {}: epsilon keeps its schedule, exploration_fraction \
                 {f} of those steps, now written as exploration_steps = {steps}",
                saved.total_steps
            ));
        }
        let root = dir.join("checkpoints");
        let latest = read_latest(&root);
        let (chosen, skipped) = match checkpoint::choose(&root) {
            Ok(Some(choice)) => (choice.entry, choice.skipped),
            Ok(None) => {
                note(&format!(
                    "{} has no checkpoint (the run was stopped before its first one, at \
                     checkpoint_every = {} steps): it starts again from step 0 with its saved \
                     configuration",
                    dir.display(),
                    saved.checkpoint_every
                ));
                let env = make_env(&config)?;
                clear_run_files(dir)?;
                return Trainer::start(config, env, dir, lock);
            }
            Err(damaged) if legacy_latest(&damaged, &latest).is_some() => {
                let entry = legacy_latest(&damaged, &latest).expect("just matched").clone();
                note(&format!(
                    "checkpoint {} was written by an atari-dqn without checksums: resuming from \
                     it unverified (the checkpoints from now on have manifests)",
                    entry.name
                ));
                (entry, Vec::new())
            }
            Err(damaged) => {
                let list: Vec<String> =
                    damaged.iter().map(|(e, d)| format!("{}: {d}", e.name)).collect();
                return Err(state_err(
                    &root,
                    format!(
                        "holds no checkpoint that can be resumed ({}); start the run afresh \
                         with `train --run-dir {} --restart`",
                        list.join("; "),
                        dir.display()
                    ),
                ));
            }
        };
        for (entry, damage) in &skipped {
            note(&format!(
                "checkpoint {} cannot be used ({damage}); resuming from the older {} instead",
                entry.name, chosen.name
            ));
        }
        match &latest {
            Err(why) => {
                note(&format!("{}: {why}; using {}", root.join("latest").display(), chosen.name))
            }
            Ok(name) if *name != chosen.name && skipped.is_empty() => note(&format!(
                "{} names {name}, but {} is newer and complete (the run stopped before naming \
                 it); resuming from it",
                root.join("latest").display(),
                chosen.name
            )),
            Ok(_) => {}
        }
        let ckpt = chosen.path.clone();
        let state_path = ckpt.join("state.json");
        let bytes = std::fs::read(&state_path).map_err(DqnError::io(&state_path))?;
        let state: TrainerState = serde_json::from_slice(&bytes)
            .map_err(|e| state_err(&state_path, format!("is not a trainer state: {e}")))?;
        if state.format != STATE_FORMAT {
            return Err(state_err(
                &state_path,
                format!("has format {}, this build reads {STATE_FORMAT}", state.format),
            ));
        }
        if state.step >= config.total_steps {
            return Err(DqnError::RunDir {
                path: dir.to_path_buf(),
                message: format!(
                    "is already at step {} of total_steps = {}; resume with --set \
                     total_steps=N (N larger) to extend it",
                    state.step, config.total_steps
                ),
            });
        }
        if state.prev_lives.len() != config.num_envs {
            return Err(state_err(
                &state_path,
                format!(
                    "holds the lives of {} environments, the run has num_envs = {}",
                    state.prev_lives.len(),
                    config.num_envs
                ),
            ));
        }
        let env = make_env(&config)?;
        let metrics =
            || Metrics::resume(dir, state.metrics_len, &state.events_file, state.events_len);
        let mut t = Trainer::build(config, env, dir, lock, metrics)?;
        t.learner.load(&ckpt)?;
        if t.learner.updates() != state.updates {
            return Err(state_err(&ckpt, "the optimizer's step count does not match state.json"));
        }
        if state.scores.len() > t.stats.scores.capacity() {
            return Err(state_err(&state_path, "holds more recent scores than the run keeps"));
        }
        t.step = state.step;
        t.learn_base = state.learn_base;
        t.rng = state.rng;
        t.stats.games = state.games;
        t.stats.scores.extend(state.scores.iter().copied());
        t.stats.best = state.best.clone();
        t.stats.loss_sum = state.loss_sum;
        t.stats.q_sum = state.q_sum;
        t.stats.row_updates = state.row_updates;
        t.stats.row_step = state.step;
        if let Some(best) = &t.stats.best {
            let path = dir.join("best.safetensors");
            let loaded = checkpoint::verify_model_file(&path)
                .and_then(|verified| {
                    if verified {
                        Ok(())
                    } else {
                        Err("has no record in best.json to check it against".into())
                    }
                })
                .and_then(|()| t.best_net.load(&path).map_err(|e| e.to_string()));
            if let Err(why) = loaded {
                note(&format!(
                    "{} {why}: it is a copy kept for evaluation, so the run goes on and writes \
                     a new one at the next finished game (the record of {} at step {} is \
                     dropped)",
                    path.display(),
                    best.score,
                    best.step
                ));
                t.stats.best = None;
            }
        }
        let kernels = qnet::kernels::active().name();
        if !state.kernels.is_empty() && state.kernels != kernels {
            note(&format!(
                "the matrix products ran on the {} path and now run on {kernels}: they round \
                 differently, so the continuation differs from the original run at float \
                 rounding (ATARI_DQN_KERNELS={} resumes it exactly)",
                state.kernels, state.kernels
            ));
        }
        if state.threads != t.config.threads {
            note(&format!(
                "threads changed from {} to {}: updates sum gradients in another order, so the \
                 continuation differs from the original run at float rounding",
                state.threads, t.config.threads
            ));
        }
        let mut exact_env = false;
        if state.env_saved {
            let path = ckpt.join("env.bin");
            let bytes = std::fs::read(&path).map_err(DqnError::io(&path))?;
            t.env.load_state(&bytes)?;
            let obs = unhex(&state.obs).filter(|o| o.len() == t.obs.len()).ok_or_else(|| {
                state_err(&state_path, "the saved observations do not fit this environment")
            })?;
            t.obs.copy_from_slice(&obs);
            t.prev_lives.clone_from(&state.prev_lives);
            exact_env = true;
        }
        let replay_path = ckpt.join("replay.bin");
        if state.replay_saved && exact_env {
            let file = std::fs::File::open(&replay_path).map_err(DqnError::io(&replay_path))?;
            t.replay
                .load(&mut std::io::BufReader::with_capacity(8 << 20, file))
                .map_err(|m| state_err(&replay_path, m))?;
        } else {
            // A fresh memory: same sampling stream, new episodes or the current observations.
            let mut replay = ReplayMemory::new(
                t.layout,
                t.config.buffer_size,
                t.num_envs,
                state.replay_rng.clone(),
            )?;
            std::mem::swap(&mut t.replay, &mut replay);
            t.learn_base = t.step;
            if exact_env {
                let len = t.layout.obs_len();
                for i in 0..t.num_envs {
                    t.replay.begin(i, &t.obs[i * len..(i + 1) * len])?;
                }
            }
            note(&format!(
                "the checkpoint has no replay memory{}: it starts empty and updates pause for {} \
                 steps while it refills, so this continuation is not the uninterrupted run \
                 (start runs with --save-replay for exact resumes)",
                if state.replay_saved { " usable without the environments' state" } else { "" },
                t.config.learning_starts
            ));
        }
        if !exact_env {
            let seed = t.config.seed.wrapping_add(t.step);
            t.start_episodes(seed)?;
            note(&format!(
                "the checkpoint has no environment state (this environment cannot save it): the \
                 environments start new games seeded with {seed}, and the games in progress are \
                 not logged"
            ));
        }
        // Every check has passed: from here on the directory changes. The logs lose what was
        // written after the checkpoint; what a crash left half-written goes.
        t.metrics.cut()?;
        if t.config != saved {
            // TensorBoard keeps a run's first HParams; the new keys are shown as text.
            t.metrics.config_text(wall_time(), t.step, &t.config)?;
        }
        checkpoint::remove_leftovers(&root)?;
        durable::remove_stale_temps(dir, durable::Stale::AllButOurs).map_err(DqnError::io(dir))?;
        if let Some(video) = &t.video {
            video.remove_leftovers()?;
            // The checkpoint is written before the video of its step: if that video is
            // missing, the run stopped (or failed) while recording it.
            let before = t.step.saturating_sub(t.num_envs as u64);
            let due = t.step / t.config.video_every > before / t.config.video_every;
            t.video_owed = due && !video.exists(t.step);
        }
        t.last_checkpoint = Some((t.step, ckpt));
        write_bytes_atomic(&config_path, t.config.to_toml().as_bytes())?;
        Ok(t)
    }

    pub fn config(&self) -> &Config {
        &self.config
    }

    pub fn learner(&self) -> &Learner {
        &self.learner
    }

    pub fn replay(&self) -> &ReplayMemory {
        &self.replay
    }

    pub fn env(&self) -> &E {
        &self.env
    }

    /// Environment steps taken.
    pub fn step(&self) -> u64 {
        self.step
    }

    /// The training videos this trainer recorded (or failed to, or abandoned), oldest first.
    pub fn videos(&self) -> &[TrainingVideo] {
        &self.videos
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Trains until `total_steps`, or until `stop` is set (checked between steps), then writes
    /// a checkpoint.
    pub fn run(
        &mut self,
        stop: &AtomicBool,
        progress: &mut ProgressBar,
    ) -> Result<Summary, DqnError> {
        self.run_noting_stop(stop, progress, &mut || {})
    }

    /// [`Trainer::run`], calling `on_stop` when `stop` ended the loop, before the checkpoint
    /// (so that "writing a checkpoint" is said before it is written).
    pub fn run_noting_stop(
        &mut self,
        stop: &AtomicBool,
        progress: &mut ProgressBar,
        on_stop: &mut dyn FnMut(),
    ) -> Result<Summary, DqnError> {
        let finish = self.train_until(self.config.total_steps, stop, progress)?;
        progress.finish();
        if finish == Finish::Interrupted {
            on_stop();
        }
        let checkpoint = match &self.last_checkpoint {
            Some((step, dir)) if *step == self.step => dir.clone(),
            _ => self.checkpoint()?,
        };
        if finish == Finish::Completed {
            // After the checkpoint, so that extending the run cuts them (see crate::metrics).
            let best = self.stats.best.as_ref().map(|b| b.score);
            let mean = self.stats.mean_of_last(RECENT);
            self.metrics.run_end(wall_time(), self.step, mean, best)?;
        }
        Ok(Summary {
            finish,
            step: self.step,
            updates: self.learner.updates(),
            games: self.stats.games,
            best_score: self.stats.best.as_ref().map(|b| b.score),
            checkpoint,
        })
    }

    /// The loop up to `until` steps (checkpointing every `checkpoint_every` on the way), without
    /// the final checkpoint; [`Finish::Completed`] when `until` is reached.
    pub fn train_until(
        &mut self,
        until: u64,
        stop: &AtomicBool,
        progress: &mut ProgressBar,
    ) -> Result<Finish, DqnError> {
        progress.start(self.step);
        self.stats.row_start = Instant::now();
        self.stats.row_step = self.step;
        if std::mem::take(&mut self.video_owed) {
            self.record_video(stop, progress);
        }
        let n = self.num_envs as u64;
        loop {
            if self.step >= until {
                return Ok(Finish::Completed);
            }
            if stop.load(Ordering::Relaxed) {
                return Ok(Finish::Interrupted);
            }
            self.act()?;
            self.env_step()?;
            for s in self.step..self.step + n {
                if s > self.learn_base + self.config.learning_starts {
                    if s.is_multiple_of(self.config.train_frequency) {
                        self.update(s)?;
                    }
                    if s.is_multiple_of(self.config.target_update) {
                        self.learner.sync_target();
                    }
                }
            }
            let before = self.step;
            self.step += n;
            if self.step / self.config.checkpoint_every > before / self.config.checkpoint_every {
                self.checkpoint()?;
            }
            if self.config.capture_video
                && self.step / self.config.video_every > before / self.config.video_every
            {
                self.record_video(stop, progress);
            }
            progress.update(&Status {
                step: self.step,
                total: self.config.total_steps,
                epsilon: self.config.epsilon(self.step),
                games: self.stats.games,
                recent_score: self.stats.mean_of_last(RECENT),
            });
        }
    }

    /// Step 1: ε-greedy actions for every environment.
    fn act(&mut self) -> Result<(), DqnError> {
        let mut any_greedy = false;
        for i in 0..self.num_envs {
            let eps = self.config.epsilon(self.step + i as u64);
            self.explore[i] = self.rng.unit() < eps;
            if self.explore[i] {
                self.actions[i] = self.rng.below(self.num_actions as u64) as usize;
            } else {
                any_greedy = true;
            }
        }
        if any_greedy {
            let net = self.learner.online_mut();
            if self.num_envs == 1 {
                self.actions[0] = net.greedy_action(&self.obs)?;
            } else {
                net.greedy_actions(&self.obs, self.num_envs, &mut self.greedy)?;
                for i in 0..self.num_envs {
                    if !self.explore[i] {
                        self.actions[i] = self.greedy[i];
                    }
                }
            }
        }
        Ok(())
    }

    /// Steps 2 and 3: step the environments, store the transitions, log finished games.
    fn env_step(&mut self) -> Result<(), DqnError> {
        let len = self.layout.obs_len();
        let out = self.env.step(&self.actions)?;
        for i in 0..self.num_envs {
            let obs = &out.obs()[i * len..(i + 1) * len];
            let ended = out.terminated(i) || out.truncated(i);
            let next = match (ended, out.final_obs(i)) {
                (false, _) => obs,
                (true, Some(last)) => last,
                (true, None) => {
                    return Err(DqnError::Replay(format!(
                        "environment {i} ended an episode without its final observation"
                    )))
                }
            };
            let lives = out.lives(i);
            let lost = self.prev_lives[i].is_some_and(|p| lives < p);
            let raw = out.reward(i);
            let mut reward = if self.config.clip_rewards { sign(raw) } else { raw };
            if lost {
                reward -= self.config.life_loss_penalty;
            }
            let done = out.terminated(i) || (self.config.life_loss_terminal && lost);
            self.replay.push(i, self.actions[i], reward as f32, done, next)?;
            if ended {
                self.replay.begin(i, obs)?;
            }
            // After an autoreset, the new episode's lives at its start (the report compares
            // with the `info` of its last FIRE press).
            self.prev_lives[i] = Some(out.obs_lives(i));
            self.obs[i * len..(i + 1) * len].copy_from_slice(obs);
            if let Some(game) = out.game_end(i) {
                let s = self.step + i as u64;
                let eps = self.config.epsilon(s);
                let stats = &mut self.stats;
                stats.games += 1;
                if stats.scores.len() == stats.scores.capacity() {
                    stats.scores.pop_front();
                }
                stats.scores.push_back(game.score);
                self.metrics.game(wall_time(), s + 1, game.score, game.length, eps)?;
                let mean =
                    stats.mean_of_last(self.config.best_window).expect("a score was just added");
                if stats.best.as_ref().is_none_or(|b| mean > b.score) {
                    stats.best = Some(Best { score: mean, step: s + 1, games: stats.games });
                    stats.best_dirty = true;
                    self.best_net.set_params(self.learner.online().params())?;
                }
            }
        }
        Ok(())
    }

    /// Step 4: one update on a minibatch; a `train` row every `log_every_updates`.
    fn update(&mut self, s: u64) -> Result<(), DqnError> {
        self.replay.sample(self.config.batch_size, &mut self.sample)?;
        let st = self.learner.update(
            &self.sample.batch(),
            self.config.gamma as f32,
            self.loss,
            self.rule,
        )?;
        self.stats.loss_sum += f64::from(st.loss);
        self.stats.q_sum += f64::from(st.mean_q);
        self.stats.row_updates += 1;
        if self.learner.updates().is_multiple_of(self.config.log_every_updates) {
            let n = self.stats.row_updates as f64;
            let secs = self.stats.row_start.elapsed().as_secs_f64().max(1e-9);
            let rate = (s + 1).saturating_sub(self.stats.row_step) as f64 / secs;
            self.metrics.train(
                wall_time(),
                s + 1,
                self.config.epsilon(s),
                self.stats.loss_sum / n,
                self.stats.q_sum / n,
                rate,
            )?;
            self.stats.loss_sum = 0.0;
            self.stats.q_sum = 0.0;
            self.stats.row_updates = 0;
            self.stats.row_start = Instant::now();
            self.stats.row_step = s + 1;
            self.flush_best()?;
        }
        Ok(())
    }

    /// Step 6: one evaluation game of the online network as the video of this step. Its
    /// outcome is said and kept ([`Trainer::videos`]); a failed video does not stop training
    /// (see [`crate::videos`]). The time it takes is left out of the steps/s of the logs.
    fn record_video(&mut self, stop: &AtomicBool, progress: &mut ProgressBar) {
        let Some(capture) = &self.video else { return };
        let started = Instant::now();
        let seed = videos::video_seed(self.config.seed, self.step);
        let outcome = capture.record(self.learner.online_mut(), self.step, seed, stop);
        progress.note(&outcome.to_string());
        progress.start(self.step);
        self.stats.row_start += started.elapsed();
        self.videos.push(outcome);
    }

    fn flush_best(&mut self) -> Result<(), DqnError> {
        if let (true, Some(best)) = (self.stats.best_dirty, &self.stats.best) {
            let digest = self.best_net.save(&self.dir.join("best.safetensors"))?;
            let record = ModelRecord {
                score: Some(best.score),
                step: best.step,
                games: Some(best.games),
                file: digest.into(),
            };
            let json = serde_json::to_string_pretty(&record).expect("plain data");
            write_bytes_atomic(&self.dir.join("best.json"), json.as_bytes())?;
            self.stats.best_dirty = false;
        }
        Ok(())
    }

    /// Step 5: writes a complete checkpoint, publishes it and names it in
    /// `checkpoints/latest`, then strips the checkpoints past `keep_checkpoints`; returns its
    /// directory.
    pub fn checkpoint(&mut self) -> Result<PathBuf, DqnError> {
        self.flush_best()?;
        let (metrics_len, events_len) = self.metrics.sync()?;
        let root = self.dir.join("checkpoints");
        std::fs::create_dir_all(&root).map_err(DqnError::io(&root))?;
        let name = checkpoint::dir_name(self.step);
        let done = root.join(&name);
        let tmp = root.join(format!("{name}.partial"));
        if tmp.exists() {
            std::fs::remove_dir_all(&tmp).map_err(DqnError::io(&tmp))?;
        }
        std::fs::create_dir(&tmp).map_err(DqnError::io(&tmp))?;
        let mut manifest = Manifest::new(self.step);
        let digests = self.learner.save(&tmp)?;
        for (file, digest) in Learner::FILES.iter().zip(digests) {
            manifest.add(file, digest);
        }
        let env_state = self.env.save_state();
        if let Some(bytes) = &env_state {
            manifest.add("env.bin", write_bytes_atomic(&tmp.join("env.bin"), bytes)?);
        }
        if self.config.save_replay {
            let digest = write_atomic(&tmp.join("replay.bin"), |w| self.replay.save(w))?;
            manifest.add("replay.bin", digest);
        }
        let state = TrainerState {
            format: STATE_FORMAT,
            step: self.step,
            updates: self.learner.updates(),
            learn_base: self.learn_base,
            games: self.stats.games,
            rng: self.rng.clone(),
            replay_rng: self.replay.rng().clone(),
            obs: hex(&self.obs),
            prev_lives: self.prev_lives.clone(),
            scores: self.stats.scores.iter().copied().collect(),
            best: self.stats.best.clone(),
            loss_sum: self.stats.loss_sum,
            q_sum: self.stats.q_sum,
            row_updates: self.stats.row_updates,
            metrics_len,
            events_file: self.metrics.events_file(),
            events_len,
            env_saved: env_state.is_some(),
            replay_saved: self.config.save_replay,
            threads: self.config.threads,
            kernels: qnet::kernels::active().name().to_string(),
        };
        let json = serde_json::to_vec_pretty(&state).expect("plain data");
        manifest.add("state.json", write_bytes_atomic(&tmp.join("state.json"), &json)?);
        // Last: the manifest is what makes the directory a checkpoint.
        manifest.write(&tmp)?;
        sync_dir(&tmp)?;
        if done.exists() {
            // A checkpoint of this step from before a resume that passed over it as damaged.
            std::fs::remove_dir_all(&done).map_err(DqnError::io(&done))?;
        }
        std::fs::rename(&tmp, &done).map_err(DqnError::io(&done))?;
        sync_dir(&root)?;
        write_bytes_atomic(&root.join("latest"), name.as_bytes())?;
        let digest = self.learner.online().save(&self.dir.join("model.safetensors"))?;
        let record = ModelRecord { score: None, step: self.step, games: None, file: digest.into() };
        let json = serde_json::to_string_pretty(&record).expect("plain data");
        write_bytes_atomic(&self.dir.join("model.json"), json.as_bytes())?;
        sync_dir(&self.dir)?;
        checkpoint::prune(&root, self.config.keep_checkpoints)?;
        self.last_checkpoint = Some((self.step, done.clone()));
        Ok(done)
    }
}

/// Mean raw score of `games` greedy games (ε = `epsilon`) of `net` on `env`, for evaluation.
pub fn evaluate<E: Environment>(
    net: &mut QNet,
    env: &mut E,
    games: usize,
    seed: u64,
    epsilon: f64,
) -> Result<f64, DqnError> {
    let n = env.num_envs();
    let len = env.layout().obs_len();
    let mut rng = Rng::new(seed, 3);
    let mut obs = env.reset(seed)?.obs().to_vec();
    let mut actions = vec![0; n];
    let (mut sum, mut count) = (0.0, 0usize);
    while count < games {
        net.greedy_actions(&obs, n, &mut actions)?;
        for a in actions.iter_mut() {
            if rng.unit() < epsilon {
                *a = rng.below(env.num_actions() as u64) as usize;
            }
        }
        let out = env.step(&actions)?;
        for i in 0..n {
            if let Some(g) = out.game_end(i) {
                if count < games {
                    sum += g.score;
                    count += 1;
                }
            }
        }
        obs.copy_from_slice(&out.obs()[..n * len]);
    }
    Ok(sum / games as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rewards_clip_like_np_sign_and_hex_round_trips() {
        assert_eq!([sign(7.0), sign(-0.5), sign(0.0), sign(-0.0)], [1.0, -1.0, 0.0, 0.0]);
        let bytes = [0u8, 1, 127, 128, 255];
        assert_eq!(unhex(&hex(&bytes)).unwrap(), bytes);
        assert_eq!(unhex("0g"), None);
    }

    /// The checkpoint's `state.json` holds running sums (loss, Q) and other floats that a resume
    /// must get back to the bit, or its logs differ from the uninterrupted run's in the last
    /// digit (serde_json parses floats exactly only with its `float_roundtrip` feature).
    #[test]
    fn floats_of_the_saved_state_read_back_to_the_bit() {
        let mut rng = Rng::new(11, 5);
        for _ in 0..100_000 {
            let x = rng.unit() * 10f64.powi(rng.below(12) as i32 - 4);
            let back: f64 = serde_json::from_str(&serde_json::to_string(&x).unwrap()).unwrap();
            assert_eq!(back.to_bits(), x.to_bits(), "{x:?}");
        }
    }
}
