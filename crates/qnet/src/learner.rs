//! One DQN update: targets from the target network, the TD loss on the online network, its
//! gradient, optional clipping, and an optimizer step — in parallel and without allocating.
//!
//! Parallel plan (`T` threads): the batch is cut into `T` contiguous slices; each thread runs
//! the target forward, the online forward and the backward pass of its slice into its own
//! gradient buffer (no synchronisation in between). A second phase sums the per-thread
//! gradients over disjoint parameter ranges and measures their norm, a third applies the
//! optimizer to the same ranges. The sums come out in a different order than PyTorch's, which
//! changes the result only at float rounding.

use std::path::Path;
use std::sync::Arc;

use crate::net::{QNet, Tape};
use crate::optim::{Optimizer, OptimizerConfig};
use crate::pool::Pool;
use crate::td::{self, Loss, TargetRule};
use crate::QnetError;

pub use crate::pool::MAX_THREADS;

/// A minibatch of transitions; observations are `[batch, C, H, W]` u8, contiguous.
#[derive(Clone, Copy, Debug)]
pub struct Batch<'a> {
    pub obs: &'a [u8],
    pub actions: &'a [u32],
    pub rewards: &'a [f32],
    /// 1.0 where the episode ended at this transition (no bootstrap), else 0.0.
    pub dones: &'a [f32],
    pub next_obs: &'a [u8],
}

/// What one update measured, before its optimizer step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UpdateStats {
    pub loss: f32,
    /// Mean of `Q(s, a)` over the batch (CleanRL's `q_values` curve).
    pub mean_q: f32,
    /// Global L2 norm of the gradient before clipping.
    pub grad_norm: f32,
}

/// Settings fixed for a learner's life.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LearnerConfig {
    /// Threads for updates (the calling thread is one of them).
    pub threads: usize,
    /// Largest batch expected; buffers are sized for it up front (a larger batch still works,
    /// after one reallocation).
    pub batch_size: usize,
    /// `torch.nn.utils.clip_grad_norm_(params, max_norm)` before each step, if set.
    pub max_grad_norm: Option<f32>,
}

impl Default for LearnerConfig {
    fn default() -> Self {
        LearnerConfig { threads: 2, batch_size: 32, max_grad_norm: None }
    }
}

/// What one thread owns during an update.
#[derive(Debug)]
struct Worker {
    tape: Tape,
    grad: Vec<f32>,
    q_next: Vec<f32>,
    y: Vec<f32>,
    dq: Vec<f32>,
    start: usize,
    count: usize,
    loss_sum: f64,
    q_sum: f64,
}

impl Worker {
    fn new(net: &QNet, cap: usize) -> Worker {
        let a = net.n_actions();
        Worker {
            tape: Tape::new(&net.plan, cap, true, 1),
            grad: vec![0.0; net.params.len()],
            q_next: vec![0.0; cap * a],
            y: vec![0.0; cap],
            dq: vec![0.0; cap * a],
            start: 0,
            count: 0,
            loss_sum: 0.0,
            q_sum: 0.0,
        }
    }

    /// Loss terms and gradient of this worker's slice. `n` is the whole batch size (the mean's
    /// divisor).
    #[allow(clippy::too_many_arguments)]
    fn run(
        &mut self,
        online: &QNet,
        target: &QNet,
        batch: &Batch<'_>,
        n: usize,
        gamma: f32,
        loss: Loss,
        rule: TargetRule,
    ) {
        self.loss_sum = 0.0;
        self.q_sum = 0.0;
        let (start, count) = (self.start, self.count);
        if count == 0 {
            return;
        }
        let (a, len) = (online.n_actions(), online.obs_len());
        let next = &batch.next_obs[start * len..(start + count) * len];
        let obs = &batch.obs[start * len..(start + count) * len];

        self.tape.forward(&target.plan, &target.params, &target.views, next, count, false, None);
        self.q_next[..count * a].copy_from_slice(&self.tape.q[..count * a]);
        if rule == TargetRule::Double {
            self.tape.forward(
                &online.plan,
                &online.params,
                &online.views,
                next,
                count,
                false,
                None,
            );
        }
        for b in 0..count {
            let q_target_next = &self.q_next[b * a..(b + 1) * a];
            let q_online_next = &self.tape.q[b * a..(b + 1) * a];
            let i = start + b;
            let bootstrap = td::bootstrap(rule, q_target_next, q_online_next);
            self.y[b] = td::target(batch.rewards[i], batch.dones[i], gamma, bootstrap);
        }

        self.tape.forward(&online.plan, &online.params, &online.views, obs, count, true, None);
        let dq = &mut self.dq[..count * a];
        dq.fill(0.0);
        let norm = 1.0 / n as f32;
        for b in 0..count {
            let act = batch.actions[start + b] as usize;
            let q = self.tape.q[b * a + act];
            self.q_sum += f64::from(q);
            let (l, g) = td::loss_and_slope(loss, q, self.y[b], norm);
            self.loss_sum += f64::from(l);
            dq[b * a + act] = g;
        }
        self.tape.backward(
            &online.plan,
            &online.params,
            &online.views,
            obs,
            count,
            &self.dq,
            &mut self.grad,
        );
    }
}

/// Online network, target network, optimizer and every buffer an update needs.
#[derive(Debug)]
pub struct Learner {
    online: QNet,
    target: QNet,
    optimizer: Optimizer,
    pool: Arc<Pool>,
    workers: Vec<Worker>,
    grads: Vec<f32>,
    config: LearnerConfig,
}

/// One thread's share of an optimizer step: where its range starts, its parameters and its
/// slices of (up to three) state buffers.
type StepJob<'a> = (usize, &'a mut [f32], [&'a mut [f32]; 3]);

/// Splits `len` items into `parts` contiguous ranges whose starts are multiples of 16 (whole
/// cache lines, so that threads do not write the same line).
fn split(len: usize, parts: usize, i: usize) -> std::ops::Range<usize> {
    let chunk = len.div_ceil(parts).div_ceil(16) * 16;
    (i * chunk).min(len)..((i + 1) * chunk).min(len)
}

impl Learner {
    /// A learner training `online`; the target network starts as a copy of it.
    pub fn new(
        online: QNet,
        optimizer: OptimizerConfig,
        config: LearnerConfig,
    ) -> Result<Learner, QnetError> {
        if config.threads == 0 || config.threads > MAX_THREADS {
            return Err(QnetError::Argument(format!(
                "threads must be 1..={MAX_THREADS}, got {}",
                config.threads
            )));
        }
        if let Some(m) = config.max_grad_norm {
            if !(m > 0.0 && m.is_finite()) {
                return Err(QnetError::Argument(format!(
                    "max_grad_norm must be positive, got {m}"
                )));
            }
        }
        let cap = config.batch_size.max(1).div_ceil(config.threads);
        let workers = (0..config.threads).map(|_| Worker::new(&online, cap)).collect();
        let pool = Arc::new(Pool::new(config.threads));
        let mut online = online;
        online.use_pool((config.threads > 1).then(|| Arc::clone(&pool)));
        Ok(Learner {
            target: online.clone(),
            optimizer: Optimizer::new(optimizer, online.params.len()),
            grads: vec![0.0; online.params.len()],
            pool,
            workers,
            online,
            config,
        })
    }

    pub fn online(&self) -> &QNet {
        &self.online
    }

    /// The online network, e.g. to act with it.
    pub fn online_mut(&mut self) -> &mut QNet {
        &mut self.online
    }

    pub fn target(&self) -> &QNet {
        &self.target
    }

    pub fn optimizer(&self) -> &Optimizer {
        &self.optimizer
    }

    pub fn config(&self) -> LearnerConfig {
        self.config
    }

    /// Updates done so far.
    pub fn updates(&self) -> u64 {
        self.optimizer.step_count()
    }

    /// The gradient of the last update, before clipping, in [`QNet::params`] order.
    pub fn grads(&self) -> &[f32] {
        &self.grads
    }

    /// Copies the online parameters into the target network.
    pub fn sync_target(&mut self) {
        self.target.copy_from(&self.online).expect("online and target share their description");
    }

    fn check(&self, batch: &Batch<'_>) -> Result<usize, QnetError> {
        let n = batch.actions.len();
        let len = self.online.obs_len();
        let bad = |what: &str, got: usize, want: usize| {
            Err(QnetError::Argument(format!(
                "batch of {n} actions has {got} {what}, expected {want}"
            )))
        };
        if n == 0 {
            return Err(QnetError::Argument("empty batch".into()));
        }
        if batch.rewards.len() != n {
            return bad("rewards", batch.rewards.len(), n);
        }
        if batch.dones.len() != n {
            return bad("dones", batch.dones.len(), n);
        }
        if batch.obs.len() != n * len {
            return bad("observation bytes", batch.obs.len(), n * len);
        }
        if batch.next_obs.len() != n * len {
            return bad("next-observation bytes", batch.next_obs.len(), n * len);
        }
        if let Some((i, a)) =
            batch.actions.iter().enumerate().find(|(_, &a)| a as usize >= self.online.n_actions())
        {
            return Err(QnetError::Argument(format!(
                "action {a} at batch index {i} is out of range for {} actions",
                self.online.n_actions()
            )));
        }
        Ok(n)
    }

    /// One gradient step on the TD loss of `batch`. On error (bad input, or a non-finite loss or
    /// gradient) the networks and optimizer are left exactly as they were.
    pub fn update(
        &mut self,
        batch: &Batch<'_>,
        gamma: f32,
        loss: Loss,
        rule: TargetRule,
    ) -> Result<UpdateStats, QnetError> {
        let n = self.check(batch)?;
        let step = self.optimizer.step_count() + 1;
        let threads = self.pool.threads();
        let per = n.div_ceil(threads);
        if per > self.workers[0].tape.cap() {
            self.workers = (0..threads).map(|_| Worker::new(&self.online, per)).collect();
        }
        for (i, w) in self.workers.iter_mut().enumerate() {
            w.start = (i * per).min(n);
            w.count = per.min(n - w.start);
        }

        // Phase 1: per-thread forward and backward passes.
        let (online, target) = (&self.online, &self.target);
        self.pool.for_each_mut(&mut self.workers, |_, w| {
            w.run(online, target, batch, n, gamma, loss, rule)
        });
        let loss_sum: f64 = self.workers.iter().map(|w| w.loss_sum).sum();
        let q_sum: f64 = self.workers.iter().map(|w| w.q_sum).sum();
        let loss_value = (loss_sum / n as f64) as f32;
        if !loss_value.is_finite() {
            return Err(QnetError::NonFinite { step, what: "loss".into(), value: loss_value });
        }

        // Phase 2: sum the per-thread gradients and their squares.
        let len = self.grads.len();
        let active = self.workers.iter().filter(|w| w.count > 0).count();
        let workers = &self.workers[..active];
        let mut chunks = self.grads.chunks_mut(split(len, threads, 0).len().max(1));
        let mut parts: [(usize, &mut [f32], f64); MAX_THREADS] = std::array::from_fn(|i| {
            (split(len, threads, i).start, chunks.next().unwrap_or_default(), 0.0)
        });
        self.pool.for_each_mut(&mut parts[..threads], |_, (start, g, sumsq)| {
            let range = *start..*start + g.len();
            g.copy_from_slice(&workers[0].grad[range.clone()]);
            for w in &workers[1..] {
                g.iter_mut().zip(&w.grad[range.clone()]).for_each(|(x, y)| *x += y);
            }
            *sumsq = g.iter().map(|&x| f64::from(x) * f64::from(x)).sum();
        });
        let sumsq: f64 = parts[..threads].iter().map(|p| p.2).sum();
        let norm = sumsq.sqrt() as f32;
        if !norm.is_finite() {
            let t = self
                .online
                .tensors()
                .iter()
                .find(|t| self.grads[t.range()].iter().any(|g| !g.is_finite()))
                .map(|t| t.name.clone())
                .unwrap_or_else(|| "network".into());
            let value = self.grads.iter().copied().find(|g| !g.is_finite()).unwrap_or(norm);
            return Err(QnetError::NonFinite { step, what: format!("gradient of {t}"), value });
        }
        // `clip_grad_norm_`: scale by min(max_norm / (norm + 1e-6), 1), computed in f32.
        let scale = match self.config.max_grad_norm {
            Some(max_norm) => (max_norm / (norm + 1e-6)).min(1.0),
            None => 1.0,
        };

        // Phase 3: the optimizer step on the same ranges.
        let consts = self.optimizer.begin_step();
        let grads = &self.grads;
        let chunk = split(len, threads, 0).len().max(1);
        let mut params = self.online.params.chunks_mut(chunk);
        let nbuf = self.optimizer.state.len().min(3);
        let mut state_iters: [Option<std::slice::ChunksMut<'_, f32>>; 3] = [None, None, None];
        for (slot, buf) in state_iters.iter_mut().zip(self.optimizer.state.iter_mut()) {
            *slot = Some(buf.chunks_mut(chunk));
        }
        let mut jobs: [StepJob<'_>; MAX_THREADS] = std::array::from_fn(|i| {
            let p = params.next().unwrap_or_default();
            let s = std::array::from_fn(|b| {
                state_iters[b].as_mut().and_then(|it| it.next()).unwrap_or_default()
            });
            ((i * chunk).min(len), p, s)
        });
        self.pool.for_each_mut(&mut jobs[..threads], |_, (start, p, s)| {
            let g = &grads[*start..*start + p.len()];
            Optimizer::apply(consts, p, g, scale, &mut s[..nbuf]);
        });
        self.online.params_changed();
        Ok(UpdateStats { loss: loss_value, mean_q: (q_sum / n as f64) as f32, grad_norm: norm })
    }

    /// The files [`Learner::save`] writes.
    pub const FILES: [&'static str; 3] =
        ["online.safetensors", "target.safetensors", "optimizer.safetensors"];

    /// Writes `online.safetensors`, `target.safetensors` and `optimizer.safetensors` into `dir`
    /// (created if needed): everything needed to resume training exactly. Returns each file's
    /// digest, in the order of [`Learner::FILES`].
    pub fn save(&self, dir: &Path) -> Result<[durable::Digest; 3], QnetError> {
        std::fs::create_dir_all(dir)
            .map_err(|source| QnetError::Io { path: dir.to_path_buf(), source })?;
        let [online, target, optimizer] = Learner::FILES;
        Ok([
            self.online.save(&dir.join(online))?,
            self.target.save(&dir.join(target))?,
            self.optimizer.save(&dir.join(optimizer), self.online.tensors())?,
        ])
    }

    /// Restores what [`Learner::save`] wrote. Nothing changes unless all three files load.
    pub fn load(&mut self, dir: &Path) -> Result<(), QnetError> {
        let mut online = self.online.clone();
        let mut target = self.target.clone();
        let mut optimizer = self.optimizer.clone();
        online.load(&dir.join("online.safetensors"))?;
        target.load(&dir.join("target.safetensors"))?;
        optimizer.load(&dir.join("optimizer.safetensors"), self.online.tensors())?;
        self.online = online;
        self.target = target;
        self.optimizer = optimizer;
        Ok(())
    }
}
