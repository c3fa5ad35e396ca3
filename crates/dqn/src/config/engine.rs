//! What a configuration means to the engine: the base environment, the network, the
//! optimizer, the replay memory, and the schedules of exploration and of prioritized replay's
//! β.

use atari_env::AtariConfig;
use qnet::{Head, NetSpec, Support};

use super::{Config, Exploration, NetworkKind, OptimizerKind, ReplayCompression};
use crate::replay::ObsLayout;
use crate::DqnError;

impl Config {
    /// How actions are explored: `exploration`, or when it is omitted `noisy` for a noisy
    /// network and `epsilon` otherwise.
    pub fn exploration(&self) -> Exploration {
        self.exploration.unwrap_or(if self.noisy {
            Exploration::Noisy
        } else {
            Exploration::Epsilon
        })
    }
    /// The probability of a random action at step `t`: ε of the schedule under ε-greedy
    /// exploration, 0 under noisy or Boltzmann exploration (which draw no uniform actions).
    /// This is what the logs' `epsilon` column shows.
    pub fn acting_epsilon(&self, t: u64) -> f64 {
        match self.exploration() {
            Exploration::Epsilon => self.epsilon(t),
            Exploration::Boltzmann | Exploration::Noisy => 0.0,
        }
    }
    /// Boltzmann exploration's temperature at step `t`: linear from `temperature_start` to
    /// `temperature_end` over `temperature_steps` (or the ε schedule's span).
    pub fn temperature(&self, t: u64) -> f64 {
        let span = self.temperature_steps.map_or_else(|| self.exploration_span(), |s| s as f64);
        linear_decay(self.temperature_start, self.temperature_end, span, t)
    }
    /// The replay memory's settings: `n_step` returns discounted by `gamma`, priorities with
    /// `priority_alpha` and `priority_eps` when `prioritized`, and `replay_compression`.
    pub fn replay_options(&self) -> crate::replay::ReplayOptions {
        use crate::replay::{Compression, PriorityOptions, ReplayOptions};
        ReplayOptions {
            n_step: self.n_step,
            gamma: self.gamma,
            priority: self
                .prioritized
                .then_some(PriorityOptions { alpha: self.priority_alpha, eps: self.priority_eps }),
            compression: match self.replay_compression {
                ReplayCompression::None => Compression::None,
                ReplayCompression::Lz4 => Compression::Lz4,
            },
        }
    }
    /// β of prioritized replay at step `t`: `priority_beta` at step 0, moving linearly to
    /// `priority_beta_end` (1 unless set) at `priority_beta_steps` (omitted: `total_steps`;
    /// Schaul et al. 2016, Rainbow).
    pub fn priority_beta_at(&self, t: u64) -> f64 {
        let span = self.priority_beta_steps.unwrap_or(self.total_steps).max(1);
        let progress = (t as f64 / span as f64).min(1.0);
        self.priority_beta + (self.priority_beta_end - self.priority_beta) * progress
    }
    /// The base env of the run: its preset's ([`atari_env::EnvPreset::base_config`]) with
    /// `frameskip`, `repeat_action_probability`, `max_num_frames_per_episode`, `mode` and
    /// `difficulty` where they are set; `None` for the catch environment.
    pub fn base_env(&self) -> Option<AtariConfig> {
        let mut base = self.env_preset.atari()?.base_config();
        if let Some(f) = self.frameskip {
            base.frameskip = f;
        }
        if let Some(p) = self.repeat_action_probability {
            base.repeat_action_probability = p as f32;
        }
        if let Some(n) = self.max_num_frames_per_episode {
            base.max_num_frames_per_episode = Some(n);
        }
        base.mode = self.mode;
        base.difficulty = self.difficulty;
        Some(base)
    }
    /// The optimizer with its hyperparameters.
    pub fn optimizer_config(&self) -> qnet::OptimizerConfig {
        let lr = self.learning_rate;
        match self.optimizer {
            OptimizerKind::Adam => qnet::OptimizerConfig::Adam {
                lr,
                beta1: 0.9,
                beta2: 0.999,
                eps: self.optimizer_eps.unwrap_or(1e-8),
            },
            OptimizerKind::RmsProp => qnet::OptimizerConfig::RmsProp {
                lr,
                alpha: self.optimizer_decay.unwrap_or(0.99),
                eps: self.optimizer_eps.unwrap_or(1e-8),
                momentum: 0.0,
                centered: false,
            },
            OptimizerKind::DeepMindRmsProp => qnet::OptimizerConfig::DeepMindRmsProp {
                lr,
                decay: self.optimizer_decay.unwrap_or(0.95),
                min_squared_gradient: self.optimizer_eps.unwrap_or(0.01),
            },
        }
    }
    /// The steps ε decays over: `exploration_steps`, or `exploration_fraction * total_steps`
    /// (a float, as CleanRL passes it to `linear_schedule`).
    pub fn exploration_span(&self) -> f64 {
        match (self.exploration_steps, self.exploration_fraction) {
            (_, Some(f)) => f * self.total_steps as f64,
            (Some(s), None) => s as f64,
            (None, None) => 0.0,
        }
    }
    /// ε at step `t`: CleanRL's `linear_schedule`, the report's formula.
    pub fn epsilon(&self, t: u64) -> f64 {
        linear_decay(self.epsilon_start, self.epsilon_end, self.exploration_span(), t)
    }
}

/// CleanRL's `linear_schedule`: from `start` at step 0 down to `end` after `span` steps, then
/// `end` (at once when `span` is 0).
fn linear_decay(start: f64, end: f64, span: f64, t: u64) -> f64 {
    if span <= 0.0 {
        return end;
    }
    let slope = (end - start) / span;
    (slope * t as f64 + start).max(end)
}

/// The network a config describes for observations of `layout`: its torso and head, with
/// noisy layers and a distributional output where the config asks for them.
pub fn network_spec(config: &Config, layout: ObsLayout) -> Result<NetSpec, DqnError> {
    let head = if config.dueling { Head::Dueling } else { Head::Standard };
    let input = [layout.stack, layout.height, layout.width];
    let mut spec = match config.network {
        NetworkKind::Nature if input != [4, 84, 84] => {
            return Err(DqnError::Config(format!(
                "the nature network takes 4x84x84 stacks, the environment gives {input:?}; set \
                 network = \"tiny\" or use an Atari preset"
            )))
        }
        NetworkKind::DataEfficient if input[1] < 25 || input[2] < 25 => {
            return Err(DqnError::Config(format!(
                "the data_efficient network's two 5x5 stride-5 convolutions need images of at \
                 least 25x25, the environment gives {input:?}; set network = \"tiny\""
            )))
        }
        NetworkKind::Nature => NetSpec::nature(head),
        NetworkKind::DataEfficient => {
            let mut spec = NetSpec::data_efficient(head);
            spec.input = input;
            spec
        }
        NetworkKind::Tiny => NetSpec::tiny(input, head),
    };
    spec.noisy = config.noisy.then_some(config.noisy_sigma0 as f32);
    spec.distribution = config.distributional.then_some(Support {
        atoms: config.atoms,
        v_min: config.v_min as f32,
        v_max: config.v_max as f32,
    });
    Ok(spec)
}
