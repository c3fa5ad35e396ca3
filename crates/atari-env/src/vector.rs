//! Several pipelines stepped together on a persistent pool of threads.
//!
//! **Autoreset is "same-step"** (SB3's convention, Gymnasium's `AutoresetMode.SAME_STEP`): when
//! an environment's episode ends at a step, it is reset within that step; the batch then holds
//! the first observation of the new episode, and [`BatchView::final_obs`] holds the last one
//! of the finished episode, which is the `next_obs` a replay memory needs for the terminal
//! transition. (Gymnasium's default "next-step" mode would instead spend the following call
//! on the reset and ignore its action, leaving a transition to filter out; it is
//! [`Autoreset::NextStep`], for the Python package's Gymnasium vector env.)
//!
//! **Seeding**: `reset(Some(seed))` seeds environment `i` with `seed + i`, as Gymnasium's
//! vector envs and ale-py's `AtariVectorEnv` do; autoresets are unseeded and continue each
//! environment's own random streams. An environment's results depend neither on the thread
//! that runs it nor on the other environments, so the outputs are the same for any thread
//! count.
//!
//! The threads (the calling thread is one of them) take the environments of a step one at a
//! time from a shared counter, so a thread slowed down by another process on a busy machine
//! takes fewer of them instead of holding the step up. The observations are written into one
//! contiguous buffer, and nothing is allocated per step.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::thread::JoinHandle;

use atari2600::state::{Persist, StateError};

use crate::{state, EnvError, Episode, Info, Pipeline};

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    // A lock is only poisoned by a panic while an environment runs, which is caught and
    // reported as `WorkerPanicked` (and ends the vector env); the data stays readable.
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// Opens a saved state; its version changes whenever the layout does, so that a state of
/// another version is refused as such (2: `obs_infos` added; 3: each game's shared status
/// saved before its own fields).
const STATE_TAG: &str = "VectorEnv/3";

/// When an environment whose episode ended starts its next one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Autoreset {
    /// Within the step that ended it (SB3's convention, and the trainer's): the batch shows
    /// the new episode's first observation, [`BatchView::final_obs`] the last one.
    #[default]
    SameStep,
    /// At the next step, whose action it ignores (Gymnasium 1.x's default,
    /// `AutoresetMode.NEXT_STEP`): the step that ends an episode shows its last observation;
    /// the next one resets and shows the new episode's first, with reward 0, neither
    /// terminated nor truncated, and the reset's info.
    NextStep,
}

/// The outputs of the last reset or step, for every environment.
#[derive(Debug)]
struct Batch {
    obs_len: usize,
    obs: Vec<u8>,
    final_obs: Vec<u8>,
    rewards: Vec<f64>,
    terminated: Vec<bool>,
    truncated: Vec<bool>,
    infos: Vec<Info>,
    obs_infos: Vec<Info>,
    episodes: Vec<Option<Episode>>,
    actions: Vec<usize>,
    /// Under [`Autoreset::NextStep`]: the environments whose episode ended at the last step,
    /// to reset at the next.
    pending_reset: Vec<bool>,
}

/// Read access to the batch of the last reset or step.
pub struct BatchView<'a> {
    batch: MutexGuard<'a, Batch>,
}

impl BatchView<'_> {
    /// All observations, environment after environment (`num_envs x obs_shape`).
    pub fn obs(&self) -> &[u8] {
        &self.batch.obs
    }

    /// Environment `i`'s observation (after its autoreset, if it had one).
    pub fn obs_of(&self, i: usize) -> &[u8] {
        let len = self.batch.obs_len;
        &self.batch.obs[i * len..(i + 1) * len]
    }

    /// The last observation of the episode environment `i` finished at this step, if it did.
    pub fn final_obs(&self, i: usize) -> Option<&[u8]> {
        let len = self.batch.obs_len;
        self.done(i).then(|| &self.batch.final_obs[i * len..(i + 1) * len])
    }

    pub fn rewards(&self) -> &[f64] {
        &self.batch.rewards
    }

    pub fn terminated(&self) -> &[bool] {
        &self.batch.terminated
    }

    pub fn truncated(&self) -> &[bool] {
        &self.batch.truncated
    }

    pub fn done(&self, i: usize) -> bool {
        self.batch.terminated[i] || self.batch.truncated[i]
    }

    /// ALE's counters at the end of the step (before any autoreset): the lives of an
    /// environment that finished are those of its last frame.
    pub fn infos(&self) -> &[Info] {
        &self.batch.infos
    }

    /// ALE's counters of the states `obs` shows: [`BatchView::infos`], except for an
    /// environment that finished, where they are its next episode's start (after its reset
    /// and the reset's no-ops or FIRE presses), so that a life lost at the next step is seen.
    pub fn obs_infos(&self) -> &[Info] {
        &self.batch.obs_infos
    }

    /// Games that ended at this step, as recorded by the pipelines.
    pub fn episodes(&self) -> &[Option<Episode>] {
        &self.batch.episodes
    }
}

#[derive(Debug, Clone, Copy)]
enum Command {
    Reset(Option<u64>),
    Step,
}

#[derive(Debug)]
enum Failure {
    Env(usize, EnvError),
    Panic(usize),
}

impl Failure {
    fn index(&self) -> usize {
        match self {
            Failure::Env(i, _) | Failure::Panic(i) => *i,
        }
    }

    fn into_error(self) -> EnvError {
        match self {
            Failure::Env(index, e) => EnvError::InVectorEnv { index, source: Box::new(e) },
            Failure::Panic(index) => EnvError::WorkerPanicked { index },
        }
    }
}

/// Keeps the failure of the lowest-numbered environment, so the report does not depend on
/// which thread got there first.
fn keep_first(slot: &mut Option<Failure>, new: Failure) {
    if slot.as_ref().is_none_or(|old| new.index() < old.index()) {
        *slot = Some(new);
    }
}

#[derive(Debug)]
struct Control {
    generation: u64,
    command: Command,
    shutdown: bool,
}

struct Shared {
    envs: Vec<Mutex<Pipeline>>,
    autoreset: Autoreset,
    control: Mutex<Control>,
    start: Condvar,
    /// The next environment to run: the low 32 bits count claims, the high 32 bits name the
    /// command's generation, so that a thread still holding an older command cannot claim
    /// work of a newer one.
    claim: AtomicU64,
    /// Environments done with the current command; the caller sleeps on `finished` under
    /// `failure`'s lock, which the last one takes to wake it.
    done: AtomicUsize,
    failure: Mutex<Option<Failure>>,
    finished: Condvar,
    batch: Mutex<Batch>,
}

impl Shared {
    /// Runs environments of generation `generation` until none is left unclaimed.
    fn work(&self, generation: u64, command: Command) {
        let tag = (generation as u32 as u64) << 32;
        let mut current = self.claim.load(Ordering::Acquire);
        loop {
            if current & !0xffff_ffff != tag || (current as u32 as usize) >= self.envs.len() {
                return;
            }
            match self.claim.compare_exchange_weak(
                current,
                current + 1,
                Ordering::AcqRel,
                Ordering::Acquire,
            ) {
                Ok(_) => {
                    let i = current as u32 as usize;
                    let result = catch_unwind(AssertUnwindSafe(|| self.run(i, command)));
                    let failure = match result {
                        Ok(Ok(())) => None,
                        Ok(Err(e)) => Some(Failure::Env(i, e)),
                        Err(_) => Some(Failure::Panic(i)),
                    };
                    if let Some(f) = failure {
                        keep_first(&mut lock(&self.failure), f);
                    }
                    if self.done.fetch_add(1, Ordering::AcqRel) + 1 == self.envs.len() {
                        let _guard = lock(&self.failure);
                        self.finished.notify_one();
                    }
                    current = self.claim.load(Ordering::Acquire);
                }
                Err(now) => current = now,
            }
        }
    }

    /// Resets environment `i` (its lock held as `env`) and writes the new episode's first
    /// observation and info into the batch, with reward 0 and neither flag.
    fn reset_one(&self, i: usize, env: &mut Pipeline, seed: Option<u64>) -> Result<(), EnvError> {
        env.reset(seed)?;
        let info = env.info();
        let obs = env.observation();
        let mut b = lock(&self.batch);
        let len = b.obs_len;
        b.obs[i * len..(i + 1) * len].copy_from_slice(obs);
        b.rewards[i] = 0.0;
        b.terminated[i] = false;
        b.truncated[i] = false;
        b.infos[i] = info;
        b.obs_infos[i] = info;
        b.episodes[i] = None;
        b.pending_reset[i] = false;
        Ok(())
    }

    /// Runs one environment and writes its outputs into the batch.
    fn run(&self, i: usize, command: Command) -> Result<(), EnvError> {
        let mut env = lock(&self.envs[i]);
        match command {
            // Next-step autoreset: this step only starts the next episode.
            Command::Step if lock(&self.batch).pending_reset[i] => {
                self.reset_one(i, &mut env, None)?
            }
            // The caller checked that these sums fit.
            Command::Reset(seed) => self.reset_one(i, &mut env, seed.map(|s| s + i as u64))?,
            Command::Step => {
                let action = lock(&self.batch).actions[i];
                let step = env.step(action)?;
                let info = env.info();
                let episode = env.episode();
                if step.done() {
                    let obs = env.observation();
                    let mut b = lock(&self.batch);
                    let len = b.obs_len;
                    b.final_obs[i * len..(i + 1) * len].copy_from_slice(obs);
                    b.pending_reset[i] = self.autoreset == Autoreset::NextStep;
                    drop(b);
                    if self.autoreset == Autoreset::SameStep {
                        env.reset(None)?;
                    }
                }
                let obs_info = env.info();
                let obs = env.observation();
                let mut b = lock(&self.batch);
                let len = b.obs_len;
                b.obs[i * len..(i + 1) * len].copy_from_slice(obs);
                b.rewards[i] = step.reward;
                b.terminated[i] = step.terminated;
                b.truncated[i] = step.truncated;
                b.infos[i] = info;
                b.obs_infos[i] = obs_info;
                b.episodes[i] = episode;
            }
        }
        Ok(())
    }
}

fn worker(shared: Arc<Shared>) {
    let mut seen = 0;
    loop {
        let command = {
            let mut c = lock(&shared.control);
            while c.generation == seen && !c.shutdown {
                c = shared.start.wait(c).unwrap_or_else(|e| e.into_inner());
            }
            if c.shutdown {
                return;
            }
            seen = c.generation;
            c.command
        };
        shared.work(seen, command);
    }
}

/// Checks that `envs` can be stepped together on `threads` threads: at least one, all with
/// the same observation shape and action count, and 1 to `envs.len()` threads; returns that
/// shape and count.
pub(crate) fn check_batch(
    envs: &[Pipeline],
    threads: usize,
) -> Result<(Vec<usize>, usize), EnvError> {
    let Some(first) = envs.first() else {
        return Err(EnvError::NoEnvironments);
    };
    if threads == 0 || threads > envs.len() {
        return Err(EnvError::Threads { threads, envs: envs.len() });
    }
    let obs_shape = first.obs_shape().to_vec();
    let num_actions = first.num_actions();
    for (index, env) in envs.iter().enumerate() {
        if env.obs_shape() != obs_shape {
            let what = format!("observation shape {:?} vs {obs_shape:?}", env.obs_shape());
            return Err(EnvError::MixedEnvironments { index, what });
        }
        if env.num_actions() != num_actions {
            let what = format!("{} actions vs {num_actions}", env.num_actions());
            return Err(EnvError::MixedEnvironments { index, what });
        }
    }
    Ok((obs_shape, num_actions))
}

/// `num_envs` pipelines of the same game and composition, stepped in parallel.
pub struct VectorEnv {
    shared: Arc<Shared>,
    workers: Vec<JoinHandle<()>>,
    num_envs: usize,
    obs_shape: Vec<usize>,
    num_actions: usize,
    started: bool,
    broken: Option<String>,
}

impl VectorEnv {
    /// Takes the environments (all with the same observation shape and action count) and
    /// starts `threads - 1` worker threads; the caller's thread is the first of the threads.
    /// Autoreset is [`Autoreset::SameStep`].
    pub fn new(envs: Vec<Pipeline>, threads: usize) -> Result<VectorEnv, EnvError> {
        VectorEnv::with_autoreset(envs, threads, Autoreset::SameStep)
    }

    /// [`VectorEnv::new`] with the given autoreset mode.
    pub fn with_autoreset(
        envs: Vec<Pipeline>,
        threads: usize,
        autoreset: Autoreset,
    ) -> Result<VectorEnv, EnvError> {
        let num_envs = envs.len();
        let (obs_shape, num_actions) = check_batch(&envs, threads)?;
        let obs_len: usize = obs_shape.iter().product();
        let batch = Batch {
            obs_len,
            obs: vec![0; num_envs * obs_len],
            final_obs: vec![0; num_envs * obs_len],
            rewards: vec![0.0; num_envs],
            terminated: vec![false; num_envs],
            truncated: vec![false; num_envs],
            infos: vec![Info::default(); num_envs],
            obs_infos: vec![Info::default(); num_envs],
            episodes: vec![None; num_envs],
            actions: vec![0; num_envs],
            pending_reset: vec![false; num_envs],
        };
        let shared = Arc::new(Shared {
            envs: envs.into_iter().map(Mutex::new).collect(),
            autoreset,
            control: Mutex::new(Control { generation: 0, command: Command::Step, shutdown: false }),
            start: Condvar::new(),
            claim: AtomicU64::new(0),
            done: AtomicUsize::new(0),
            failure: Mutex::new(None),
            finished: Condvar::new(),
            batch: Mutex::new(batch),
        });
        let workers = (1..threads)
            .map(|k| {
                let shared = Arc::clone(&shared);
                std::thread::Builder::new()
                    .name(format!("atari-env-{k}"))
                    .spawn(move || worker(shared))
                    .expect("cannot start a vector env worker thread")
            })
            .collect();
        Ok(VectorEnv {
            shared,
            workers,
            num_envs,
            obs_shape,
            num_actions,
            started: false,
            broken: None,
        })
    }

    pub fn num_envs(&self) -> usize {
        self.num_envs
    }

    /// Threads stepping the environments, the caller's included.
    pub fn threads(&self) -> usize {
        self.workers.len() + 1
    }

    /// One environment's observation shape.
    pub fn obs_shape(&self) -> &[usize] {
        &self.obs_shape
    }

    pub fn obs_len(&self) -> usize {
        self.obs_shape.iter().product()
    }

    pub fn num_actions(&self) -> usize {
        self.num_actions
    }

    /// Resets every environment; with a seed, environment `i` gets `seed + i`.
    pub fn reset(&mut self, seed: Option<u64>) -> Result<BatchView<'_>, EnvError> {
        self.check_usable()?;
        if let Some(seed) = seed {
            let last = self.num_envs - 1;
            seed.checked_add(last as u64).ok_or(EnvError::SeedOverflow { seed, index: last })?;
        }
        self.dispatch(Command::Reset(seed))?;
        self.started = true;
        Ok(self.batch())
    }

    /// Steps every environment with its action (an index into the action set), resetting
    /// those whose episode ends. Bad input is refused before anything is played.
    pub fn step(&mut self, actions: &[usize]) -> Result<BatchView<'_>, EnvError> {
        self.check_usable()?;
        if !self.started {
            return Err(EnvError::StepBeforeReset);
        }
        if actions.len() != self.num_envs {
            return Err(EnvError::ActionCount { expected: self.num_envs, got: actions.len() });
        }
        if let Some(&action) = actions.iter().find(|&&a| a >= self.num_actions) {
            return Err(EnvError::ActionOutOfRange { action, count: self.num_actions });
        }
        lock(&self.shared.batch).actions.copy_from_slice(actions);
        self.dispatch(Command::Step)?;
        Ok(self.batch())
    }

    /// The complete state: every environment's (see [`Pipeline::save_state`]) and the
    /// outputs of the last reset or step, so that a run stopped here and resumed with
    /// [`VectorEnv::load_state`] continues exactly. Takes the caller's thread only.
    pub fn save_state(&self) -> Result<Vec<u8>, EnvError> {
        self.check_usable()?;
        let mut out = Vec::new();
        state::save_tag(&mut out, STATE_TAG);
        self.num_envs.save(&mut out);
        self.started.save(&mut out);
        for env in &self.shared.envs {
            lock(env).save_state(&mut out);
        }
        let b = lock(&self.shared.batch);
        state::save_bytes(&mut out, &b.obs);
        state::save_bytes(&mut out, &b.final_obs);
        b.rewards.save(&mut out);
        b.terminated.save(&mut out);
        b.truncated.save(&mut out);
        b.infos.save(&mut out);
        b.obs_infos.save(&mut out);
        b.episodes.save(&mut out);
        // Only this mode has them: the same-step state keeps its layout.
        if self.shared.autoreset == Autoreset::NextStep {
            b.pending_reset.save(&mut out);
        }
        Ok(out)
    }

    /// Restores a state written by [`VectorEnv::save_state`] of a vector env built the same
    /// way (game, composition, settings, number of environments; the thread count may
    /// differ). On error the vector env is left unusable, since some environments may already
    /// have been overwritten.
    pub fn load_state(&mut self, mut input: &[u8]) -> Result<(), EnvError> {
        self.check_usable()?;
        let result = self.load_from(&mut input).and_then(|()| match input.len() {
            0 => Ok(()),
            n => Err(StateError::TrailingBytes(n).into()),
        });
        if let Err(e) = &result {
            self.broken = Some(format!("loading a saved state failed: {e}"));
        }
        result
    }

    fn load_from(&mut self, input: &mut &[u8]) -> Result<(), EnvError> {
        match state::load_tag(input, STATE_TAG) {
            Err(EnvError::StateMismatch { found, .. }) if found.starts_with("VectorEnv") => {
                return Err(StateError::Invalid("the vector env's state in an older layout").into())
            }
            result => result?,
        }
        let mut num_envs = 0usize;
        num_envs.load(input)?;
        if num_envs != self.num_envs {
            return Err(EnvError::StateMismatch {
                expected: format!("{} environments", self.num_envs),
                found: format!("{num_envs} environments"),
            });
        }
        self.started.load(input)?;
        for (index, env) in self.shared.envs.iter().enumerate() {
            lock(env)
                .load_state(input)
                .map_err(|e| EnvError::InVectorEnv { index, source: Box::new(e) })?;
        }
        let mut b = lock(&self.shared.batch);
        let b = &mut *b;
        state::load_bytes(input, &mut b.obs)?;
        state::load_bytes(input, &mut b.final_obs)?;
        b.rewards.load(input)?;
        b.terminated.load(input)?;
        b.truncated.load(input)?;
        b.infos.load(input)?;
        b.obs_infos.load(input)?;
        b.episodes.load(input)?;
        if self.shared.autoreset == Autoreset::NextStep {
            b.pending_reset.load(input)?;
        }
        let n = self.num_envs;
        if [b.rewards.len(), b.terminated.len(), b.truncated.len(), b.infos.len()] != [n; 4]
            || [b.obs_infos.len(), b.episodes.len(), b.pending_reset.len()] != [n; 3]
        {
            return Err(StateError::Invalid("per-environment outputs of the wrong length").into());
        }
        Ok(())
    }

    /// `f` of environment `i`'s pipeline as it is now (between steps), e.g. its RAM through
    /// [`Pipeline::atari`]; `None` for an `i` out of range.
    pub fn inspect<R>(&self, i: usize, f: impl FnOnce(&Pipeline) -> R) -> Option<R> {
        self.shared.envs.get(i).map(|env| f(&lock(env)))
    }

    /// The outputs of the last reset or step.
    pub fn batch(&self) -> BatchView<'_> {
        BatchView { batch: lock(&self.shared.batch) }
    }

    fn check_usable(&self) -> Result<(), EnvError> {
        match &self.broken {
            Some(reason) => Err(EnvError::Broken(reason.clone())),
            None => Ok(()),
        }
    }

    fn dispatch(&mut self, command: Command) -> Result<(), EnvError> {
        let generation = {
            let mut c = lock(&self.shared.control);
            *lock(&self.shared.failure) = None;
            self.shared.done.store(0, Ordering::Release);
            c.generation += 1;
            c.command = command;
            self.shared.claim.store((c.generation as u32 as u64) << 32, Ordering::Release);
            c.generation
        };
        if !self.workers.is_empty() {
            self.shared.start.notify_all();
        }
        self.shared.work(generation, command);
        let all_done = || self.shared.done.load(Ordering::Acquire) == self.num_envs;
        let failure = {
            let mut f = lock(&self.shared.failure);
            while !all_done() {
                f = self.shared.finished.wait(f).unwrap_or_else(|e| e.into_inner());
            }
            f.take()
        };
        match failure {
            None => Ok(()),
            Some(f) => {
                let error = f.into_error();
                self.broken = Some(error.to_string());
                Err(error)
            }
        }
    }
}

impl Drop for VectorEnv {
    fn drop(&mut self) {
        lock(&self.shared.control).shutdown = true;
        self.shared.start.notify_all();
        for w in self.workers.drain(..) {
            // A worker that panicked has already been reported by `step`.
            let _ = w.join();
        }
    }
}
