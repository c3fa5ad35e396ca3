//! The `atari-dqn bench learner` measurement: DQN updates and batch-1 greedy actions of the
//! Nature CNN on random data, the same work as `tools/qnet_bench_torch.py` does in PyTorch.

use std::time::{Duration, Instant};

use crate::{
    Batch, Head, Learner, LearnerConfig, Loss, NetSpec, OptimizerConfig, QNet, QnetError, Rng,
    TargetRule,
};

/// Throughput of the two hot paths of DQN training.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BenchResult {
    /// Updates per second: batch 32, target forward on the next observations, online forward,
    /// Huber loss, backward, Adam step.
    pub updates_per_s: f64,
    /// Batch-1 greedy actions per second (forward and argmax) by the learner's online network,
    /// on the learner's threads.
    pub act_per_s: f64,
}

/// Observations the benchmark cycles through, so that acting does not see one image only.
const DISTINCT_OBS: usize = 64;
const BATCH: usize = 32;
const ACTIONS: usize = 4;

/// Measures updates with `threads` threads and acting, spending about `seconds` in total
/// (half on each, after a short warm-up).
pub fn learner(threads: usize, seconds: f64) -> Result<BenchResult, QnetError> {
    let spec = NetSpec::nature(Head::Standard);
    let net = QNet::new(&spec, ACTIONS, 1)?;
    let len = net.obs_len();
    let config = LearnerConfig { threads, batch_size: BATCH, max_grad_norm: None };
    let mut learner = Learner::new(net, OptimizerConfig::adam(1e-4), config)?;
    let mut rng = Rng::new(2);
    let mut bytes = |n: usize| -> Vec<u8> { (0..n).map(|_| rng.next_u64() as u8).collect() };
    let obs = bytes(BATCH * len);
    let next_obs = bytes(BATCH * len);
    let pool = bytes(DISTINCT_OBS * len);
    let actions: Vec<u32> = (0..BATCH as u32).map(|i| i % ACTIONS as u32).collect();
    let rewards: Vec<f32> = (0..BATCH).map(|i| (i % 3) as f32 - 1.0).collect();
    let dones: Vec<f32> = (0..BATCH).map(|i| if i % 7 == 0 { 1.0 } else { 0.0 }).collect();
    let batch = Batch {
        obs: &obs,
        actions: &actions,
        rewards: &rewards,
        dones: &dones,
        next_obs: &next_obs,
    };
    let budget = Duration::from_secs_f64((seconds / 2.0).max(0.05));

    for _ in 0..3 {
        learner.update(&batch, 0.99, Loss::Huber, TargetRule::Max)?;
    }
    let started = Instant::now();
    let mut updates = 0u64;
    while started.elapsed() < budget {
        learner.update(&batch, 0.99, Loss::Huber, TargetRule::Max)?;
        updates += 1;
    }
    let updates_per_s = updates as f64 / started.elapsed().as_secs_f64();

    let net = learner.online_mut();
    let mut checksum = 0usize;
    for i in 0..20 {
        checksum += net.greedy_action(&pool[(i % DISTINCT_OBS) * len..][..len])?;
    }
    let started = Instant::now();
    let mut acts = 0usize;
    while started.elapsed() < budget {
        for _ in 0..16 {
            let i = acts % DISTINCT_OBS;
            checksum += net.greedy_action(&pool[i * len..(i + 1) * len])?;
            acts += 1;
        }
    }
    let act_per_s = acts as f64 / started.elapsed().as_secs_f64();
    std::hint::black_box(checksum);
    Ok(BenchResult { updates_per_s, act_per_s })
}
