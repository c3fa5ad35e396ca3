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
//!    An update regresses `Q(s, a)` of the online network on the TD target
//!    `y = r + γ (1 - done) · max_a' Q_target(s', a')` (Double DQN: the online network picks
//!    `a'`) with the Huber or squared loss, then takes one optimizer step: the target and loss
//!    are [`qnet::td`], the passes and the step [`qnet::Learner::update`].
//! 5. **Checkpoint** every `checkpoint_every` steps, when stopped, and at the end.
//! 6. **Video**, with `capture_video`: every `video_every` steps, one evaluation game of the
//!    online network recorded as `videos/step-<t>.mp4`, on an environment and generators of
//!    its own, so that the run is the same with or without it (see [`crate::videos`]).
//!
//! The loop is this module; what persists between processes is apart: `checkpointing`
//! (`state.json`, the models and their records, resume) and `run_dir` (the run directory's
//! files and lock).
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

use qnet::{Learner, LearnerConfig, Loss, QNet, TargetRule};
use serde::{Deserialize, Serialize};

use durable::DirLock;
use rundir::RunDir;

use crate::checkpoint::{self, FileDigest, Manifest};
use crate::config::{self, network_spec, Config, Exploration, LossKind};
use crate::env::{Outcome, TrainingEnv};
use crate::files::{sync_dir, write_atomic, write_bytes_atomic};
use crate::metrics::Metrics;
use crate::progress::{ProgressBar, Status};
use crate::replay::{ObsLayout, ReplayMemory, SampleBuffers};
use crate::videos::{self, TrainingVideo, VideoCapture};
use crate::DqnError;
use rng::Rng;

mod checkpointing;
mod run_dir;

pub use run_dir::claim_run_dir;
use run_dir::{clear_run_files, lock_run_dir};

/// Window of the score shown by the progress display.
const RECENT: usize = 100;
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

/// Where a run's time went since it started (or was resumed), by the loop's parts: what
/// `bench train` breaks a step into. Reading the clock costs some 20 ns a part.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepTimes {
    /// Step 1: choosing the actions (forward passes, exploration).
    pub act: std::time::Duration,
    /// Step 2: stepping the environments and storing the transitions.
    pub env: std::time::Duration,
    /// Step 4: drawing minibatches (and fresh noise for noisy networks).
    pub sample: std::time::Duration,
    /// Step 4: the learner's updates (forward, backward, optimizer) and target syncs.
    pub update: std::time::Duration,
    /// Step 4: setting the sampled transitions' priorities (prioritized replay).
    pub priorities: std::time::Duration,
}

/// The best mean score over `best_window` games so far, and when it was reached.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
struct Best {
    score: f64,
    step: u64,
    games: u64,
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
    times: StepTimes,
}

impl Stats {
    fn mean_of_last(&self, n: usize) -> Option<f64> {
        let n = n.min(self.scores.len());
        (n > 0).then(|| self.scores.iter().rev().take(n).sum::<f64>() / n as f64)
    }
}

/// A DQN agent training on `E` (see the module docs).
pub struct Trainer<E: TrainingEnv> {
    config: Config,
    env: E,
    learner: Learner,
    replay: ReplayMemory,
    rng: Rng,
    /// Standard normals for the noise of noisy networks (their own stream, so that turning
    /// `noisy` on leaves the other streams' numbers where they were).
    noise_rng: Rng,
    layout: ObsLayout,
    num_envs: usize,
    num_actions: usize,
    obs: Vec<u8>,
    prev_lives: Vec<Option<i32>>,
    actions: Vec<usize>,
    greedy: Vec<usize>,
    explore: Vec<bool>,
    /// Q-values of every environment's observation (Boltzmann exploration).
    q_buf: Vec<f32>,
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

/// The standard normals of noisy networks, drawn from `rng` (the trainer's noise stream).
fn normals(rng: &mut Rng) -> impl FnMut() -> f32 + '_ {
    || rng.normal() as f32
}

/// The action a Boltzmann policy at `temperature` takes for Q-values `q` given a uniform draw
/// `u` in [0, 1): the first whose cumulative probability exceeds `u`. The exponentials are of
/// `(q - max q) / T`, so that no temperature overflows them; `q` is overwritten with them.
fn boltzmann_choice(q: &mut [f32], temperature: f64, u: f64) -> usize {
    let max = q.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    let mut total = 0.0f64;
    for v in q.iter_mut() {
        let e = ((f64::from(*v) - f64::from(max)) / temperature).exp();
        *v = e as f32;
        total += e;
    }
    let mut threshold = u * total;
    for (i, &e) in q.iter().enumerate() {
        threshold -= f64::from(e);
        if threshold < 0.0 {
            return i;
        }
    }
    // Rounding left a sliver past the last action: it is the last with non-zero probability.
    q.iter().rposition(|&e| e > 0.0).unwrap_or(0)
}

/// The training videos of a run with `capture_video` on `env`, which must play an Atari game.
fn video_capture<E: TrainingEnv>(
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

impl<E: TrainingEnv> Trainer<E> {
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
        let replay = ReplayMemory::with_options(
            layout,
            config.buffer_size,
            num_envs,
            Rng::new(config.seed, rng::stream::REPLAY),
            config.replay_options(),
        )?;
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
            rng: Rng::new(config.seed, rng::stream::EXPLORATION),
            noise_rng: Rng::new(config.seed, rng::stream::NOISE),
            sample: SampleBuffers::new(layout, config.batch_size),
            obs: vec![0; num_envs * layout.obs_len()],
            prev_lives: vec![None; num_envs],
            actions: vec![0; num_envs],
            greedy: vec![0; num_envs],
            explore: vec![false; num_envs],
            q_buf: vec![0.0; num_envs * num_actions],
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
                times: StepTimes::default(),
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
            let ckpt = RunDir::new(dir).checkpoints();
            std::fs::create_dir_all(&ckpt).map_err(DqnError::io(&ckpt))?;
            write_bytes_atomic(&RunDir::new(dir).config(), config.to_toml().as_bytes())?;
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
    /// Where the time of this trainer's steps went ([`StepTimes`]).
    pub fn step_times(&self) -> StepTimes {
        self.stats.times
    }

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
            let t0 = Instant::now();
            self.act()?;
            let t1 = Instant::now();
            self.env_step()?;
            let t2 = Instant::now();
            self.stats.times.act += t1 - t0;
            self.stats.times.env += t2 - t1;
            for s in self.step..self.step + n {
                if s > self.learn_base + self.config.learning_starts {
                    if s.is_multiple_of(self.config.train_frequency) {
                        self.update(s)?;
                    }
                    if s.is_multiple_of(self.config.target_update) {
                        let t = Instant::now();
                        self.learner.sync_target();
                        self.stats.times.update += t.elapsed();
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
                epsilon: self.config.acting_epsilon(self.step),
                games: self.stats.games,
                recent_score: self.stats.mean_of_last(RECENT),
            });
        }
    }

    /// Step 1: an action for every environment, explored as `exploration` says: ε-greedy (or,
    /// on a noisy network, greedy under freshly drawn noise), or drawn from softmax(Q / T).
    fn act(&mut self) -> Result<(), DqnError> {
        if self.config.exploration() == Exploration::Boltzmann {
            return self.act_boltzmann();
        }
        let mut any_greedy = false;
        for i in 0..self.num_envs {
            let eps = self.config.acting_epsilon(self.step + i as u64);
            match self.rng.explore(eps, self.num_actions as u64) {
                Some(random) => {
                    self.explore[i] = true;
                    self.actions[i] = random;
                }
                None => {
                    self.explore[i] = false;
                    any_greedy = true;
                }
            }
        }
        if any_greedy {
            let net = self.learner.online_mut();
            if self.config.noisy {
                net.resample_noise(&mut normals(&mut self.noise_rng));
            }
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

    /// Boltzmann exploration: environment `i` takes action `a` with probability
    /// `exp(Q(s, a) / T) / Σ_b exp(Q(s, b) / T)`, T = `temperature(t + i)`, drawn with one
    /// uniform number of the trainer's generator (the first action whose cumulative
    /// probability exceeds it).
    fn act_boltzmann(&mut self) -> Result<(), DqnError> {
        let (n, a) = (self.num_envs, self.num_actions);
        let net = self.learner.online_mut();
        if self.config.noisy {
            net.resample_noise(&mut normals(&mut self.noise_rng));
        }
        net.q_values(&self.obs, n, &mut self.q_buf)?;
        for i in 0..n {
            let temperature = self.config.temperature(self.step + i as u64);
            let q = &mut self.q_buf[i * a..(i + 1) * a];
            self.actions[i] = boltzmann_choice(q, temperature, self.rng.unit());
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
                let eps = self.config.acting_epsilon(s);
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

    /// Step 4: one update on a minibatch (drawn by priority with the importance weights of
    /// β(s) when `prioritized`, its priorities then set from the update's TD errors; on
    /// networks with noise, fresh noise for the online and target networks first); a `train`
    /// row every `log_every_updates`.
    fn update(&mut self, s: u64) -> Result<(), DqnError> {
        let t0 = Instant::now();
        if self.config.prioritized {
            self.replay.set_priority_beta(self.config.priority_beta_at(s));
        }
        self.replay.sample(self.config.batch_size, &mut self.sample)?;
        if self.config.noisy {
            self.learner.resample_noise(&mut normals(&mut self.noise_rng));
        }
        let t1 = Instant::now();
        let st = self.learner.update(
            &self.sample.batch(),
            self.config.gamma as f32,
            self.loss,
            self.rule,
        )?;
        let t2 = Instant::now();
        if self.config.prioritized {
            self.replay.update_priorities(&self.sample, self.learner.priorities())?;
        }
        let t3 = Instant::now();
        self.stats.times.sample += t1 - t0;
        self.stats.times.update += t2 - t1;
        self.stats.times.priorities += t3 - t2;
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
                self.config.acting_epsilon(s),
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
        // The video plays as `eval` does: a noisy network with its mean weights (the noise is
        // drawn afresh before the next action and update, so the run does not see this).
        let net = self.learner.online_mut();
        net.clear_noise();
        let outcome = capture.record(net, self.step, seed, stop);
        progress.note(&outcome.to_string());
        progress.start(self.step);
        self.stats.row_start += started.elapsed();
        self.videos.push(outcome);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn boltzmann_choices_follow_the_softmax() {
        // Q = [0, ln 3] at T = 1: probabilities 1/4 and 3/4.
        let q = [0.0f32, 3f32.ln()];
        let choose = |u: f64| boltzmann_choice(&mut q.clone(), 1.0, u);
        assert_eq!((choose(0.0), choose(0.2499), choose(0.2501), choose(0.9999)), (0, 0, 1, 1));
        // A tiny temperature is greedy and a huge one uniform; nothing overflows.
        let q = [1000.0f32, 1001.0, -5.0];
        assert_eq!(boltzmann_choice(&mut q.clone(), 1e-6, 0.0), 1);
        assert_eq!(boltzmann_choice(&mut q.clone(), 1e9, 0.0), 0);
        assert_eq!(boltzmann_choice(&mut q.clone(), 1e9, 0.9), 2);
        let mut counts = [0u32; 3];
        let mut rng = Rng::new(4, 0);
        for _ in 0..30_000 {
            counts[boltzmann_choice(&mut [0.0, 1.0, 2.0], 1.0, rng.unit())] += 1;
        }
        // softmax([0, 1, 2]) = [0.090, 0.245, 0.665].
        let expected = [0.0900, 0.2447, 0.6652];
        for (c, p) in counts.iter().zip(expected) {
            assert!((f64::from(*c) / 30_000.0 - p).abs() < 0.01, "{counts:?}");
        }
    }

    #[test]
    fn rewards_clip_like_np_sign() {
        assert_eq!([sign(7.0), sign(-0.5), sign(0.0), sign(-0.0)], [1.0, -1.0, 0.0, 0.0]);
    }
}
