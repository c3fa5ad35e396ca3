//! Checking a configuration: each key's range and the combinations that cannot work, with a
//! message saying which key to change; and the settings that are valid but probably not what
//! was meant.

use atari_env::Frameskip;

use super::{
    config_err, Config, EnvPreset, Exploration, LossKind, NetworkKind, MAX_ATOMS, MAX_BATCH_SIZE,
    MAX_BUFFER_SIZE, MAX_FIRE_STARTS, MAX_NUM_ENVS, MAX_N_STEP,
};
use crate::DqnError;

impl Config {
    /// Checks ranges and combinations, with a message saying which key to change.
    pub fn validate(&self) -> Result<(), DqnError> {
        let positive = [
            ("total_steps", self.total_steps),
            ("train_frequency", self.train_frequency),
            ("target_update", self.target_update),
            ("checkpoint_every", self.checkpoint_every),
            ("keep_checkpoints", self.keep_checkpoints as u64),
            ("log_every_updates", self.log_every_updates),
            ("buffer_size", self.buffer_size as u64),
            ("batch_size", self.batch_size as u64),
            ("num_envs", self.num_envs as u64),
            ("threads", self.threads as u64),
            ("best_window", self.best_window as u64),
            ("video_every", self.video_every),
        ];
        if let Some((k, _)) = positive.iter().find(|(_, v)| *v == 0) {
            return Err(config_err(format!("`{k}` must be at least 1")));
        }
        if !(0.0..=1.0).contains(&self.gamma) {
            return Err(config_err(format!("`gamma` must be in [0, 1], got {}", self.gamma)));
        }
        for (k, v) in [("epsilon_start", self.epsilon_start), ("epsilon_end", self.epsilon_end)] {
            if !(0.0..=1.0).contains(&v) {
                return Err(config_err(format!("`{k}` must be in [0, 1], got {v}")));
            }
        }
        match (self.exploration_steps, self.exploration_fraction) {
            (Some(_), Some(_)) => {
                return Err(config_err(
                    "`exploration_steps` and `exploration_fraction` are both set; keep one",
                ))
            }
            (None, None) => {
                return Err(config_err(
                    "set `exploration_steps` (steps) or `exploration_fraction` (of total_steps)",
                ))
            }
            (None, Some(f)) if !(f.is_finite() && f >= 0.0) => {
                return Err(config_err(format!(
                    "`exploration_fraction` must be 0 or more, got {f}"
                )))
            }
            _ => {}
        }
        if self.epsilon_end > self.epsilon_start {
            return Err(config_err("`epsilon_end` must not exceed `epsilon_start`"));
        }
        if !(self.learning_rate > 0.0 && self.learning_rate.is_finite()) {
            return Err(config_err(format!(
                "`learning_rate` must be positive, got {}",
                self.learning_rate
            )));
        }
        for (k, v) in [
            ("optimizer_eps", self.optimizer_eps),
            ("optimizer_decay", self.optimizer_decay),
            ("max_grad_norm", self.max_grad_norm),
        ] {
            if let Some(v) = v {
                if !(v > 0.0 && v.is_finite()) {
                    return Err(config_err(format!("`{k}` must be positive, got {v}")));
                }
            }
        }
        if !(self.life_loss_penalty >= 0.0 && self.life_loss_penalty.is_finite()) {
            return Err(config_err(format!(
                "`life_loss_penalty` is subtracted on a lost life and must be 0 or more, got {}",
                self.life_loss_penalty
            )));
        }
        if let Some(d) = self.optimizer_decay {
            if d >= 1.0 {
                return Err(config_err(format!("`optimizer_decay` must be below 1, got {d}")));
            }
        }
        if self.threads > qnet::MAX_THREADS {
            return Err(config_err(format!(
                "`threads` must be at most {}, got {}",
                qnet::MAX_THREADS,
                self.threads
            )));
        }
        for (k, v, max) in [
            ("buffer_size", self.buffer_size, MAX_BUFFER_SIZE),
            ("batch_size", self.batch_size, MAX_BATCH_SIZE),
            ("num_envs", self.num_envs, MAX_NUM_ENVS),
        ] {
            if v > max {
                return Err(config_err(format!("`{k}` must be at most {max}, got {v}")));
            }
        }
        if self.fire_starts > MAX_FIRE_STARTS {
            return Err(config_err(format!(
                "`fire_starts` must be at most {MAX_FIRE_STARTS} (the report uses 30), got {}",
                self.fire_starts
            )));
        }
        if self.batch_size > self.buffer_size {
            return Err(config_err(format!(
                "`batch_size` ({}) cannot exceed `buffer_size` ({}): a minibatch is drawn from \
                 the replay memory",
                self.batch_size, self.buffer_size
            )));
        }
        // The first update is at the first multiple of train_frequency past learning_starts.
        let first_update = (self.learning_starts / self.train_frequency)
            .checked_add(1)
            .and_then(|k| k.checked_mul(self.train_frequency));
        if first_update.is_none_or(|s| s >= self.total_steps) {
            return Err(config_err(format!(
                "with learning_starts = {}, train_frequency = {} and total_steps = {} the run \
                 makes no update at all (yet would save a \"best\" model); lower \
                 learning_starts or raise total_steps",
                self.learning_starts, self.train_frequency, self.total_steps
            )));
        }
        if self.rom.is_some() != self.rom_md5.is_some() {
            return Err(config_err("`rom` and `rom_md5` are set together or not at all"));
        }
        if self.buffer_size < self.num_envs {
            return Err(config_err(format!(
                "`buffer_size` ({}) must be at least `num_envs` ({}): each environment gets \
                 buffer_size / num_envs transitions",
                self.buffer_size, self.num_envs
            )));
        }
        if self.fire_starts > 0 && !self.env_preset.atari().is_some_and(|p| p.is_report()) {
            return Err(config_err(format!(
                "`fire_starts` is the report's loop and needs env_preset = \"report\" or \
                 \"report-no-frame-selection\" (got \"{}\"); set fire_starts = 0",
                self.env_preset
            )));
        }
        if let Some(Err(reason)) = self.frameskip.map(Frameskip::check) {
            return Err(config_err(format!("`frameskip`: {reason}")));
        }
        if let Some(p) = self.repeat_action_probability.filter(|p| !(0.0..=1.0).contains(p)) {
            return Err(config_err(format!(
                "`repeat_action_probability` is a probability, in [0, 1]; got {p}"
            )));
        }
        if self.max_num_frames_per_episode == Some(0) {
            return Err(config_err(
                "`max_num_frames_per_episode` must be at least 1 (ale-py's ids use 108000)",
            ));
        }
        let frameskip = self.frameskip.filter(|f| *f != Frameskip::Fixed(1));
        if let (EnvPreset::Gymnasium, Some(f)) = (self.env_preset, frameskip) {
            return Err(config_err(format!(
                "env_preset = \"gymnasium\" skips frames in AtariPreprocessing (4 per step) and \
                 needs a base env with frameskip 1, as Gymnasium does (a NoFrameskip id); got \
                 frameskip = {f}"
            )));
        }
        let base_keys = [
            ("frameskip", self.frameskip.is_some()),
            ("repeat_action_probability", self.repeat_action_probability.is_some()),
            ("max_num_frames_per_episode", self.max_num_frames_per_episode.is_some()),
            ("mode", self.mode.is_some()),
            ("difficulty", self.difficulty.is_some()),
        ];
        if let (EnvPreset::Catch, Some((k, _))) =
            (self.env_preset, base_keys.iter().find(|(_, set)| *set))
        {
            return Err(config_err(format!(
                "`{k}` is a setting of the Atari base env; the catch environment has none"
            )));
        }
        if self.env_preset == EnvPreset::Catch && self.capture_video {
            return Err(config_err(
                "`capture_video` records games of an Atari environment, and the catch \
                 environment has no screen to record; set capture_video = false",
            ));
        }
        self.validate_rainbow()?;
        if self.env_preset == EnvPreset::Catch && self.network == NetworkKind::Nature {
            return Err(config_err(
                "the catch environment's 2x20x10 images are too small for the nature network; \
                 set network = \"tiny\"",
            ));
        }
        Ok(())
    }
    /// Checks the keys of Rainbow's components.
    fn validate_rainbow(&self) -> Result<(), DqnError> {
        if !(1..=MAX_N_STEP).contains(&self.n_step) {
            return Err(config_err(format!(
                "`n_step` must be in 1..={MAX_N_STEP} (1 is DQN's one-step target, Rainbow uses 3), \
                 got {}",
                self.n_step
            )));
        }
        if !(self.priority_alpha >= 0.0 && self.priority_alpha.is_finite()) {
            return Err(config_err(format!(
                "`priority_alpha` must be 0 or more (0 samples uniformly), got {}",
                self.priority_alpha
            )));
        }
        if !(0.0..=1.0).contains(&self.priority_beta) {
            return Err(config_err(format!(
                "`priority_beta` is the importance-sampling exponent at step 0, in [0, 1]; got {}",
                self.priority_beta
            )));
        }
        if !(0.0..=1.0).contains(&self.priority_beta_end) {
            return Err(config_err(format!(
                "`priority_beta_end` is the importance-sampling exponent at the end of its \
                 schedule, in [0, 1]; got {}",
                self.priority_beta_end
            )));
        }
        if self.priority_beta_steps == Some(0) {
            return Err(config_err("`priority_beta_steps` must be at least 1"));
        }
        if !(self.priority_eps > 0.0 && self.priority_eps.is_finite()) {
            return Err(config_err(format!(
                "`priority_eps` must be positive (it keeps every priority above zero), got {}",
                self.priority_eps
            )));
        }
        if !(2..=MAX_ATOMS).contains(&self.atoms) {
            return Err(config_err(format!(
                "`atoms` must be in 2..={MAX_ATOMS} (C51 uses 51), got {}",
                self.atoms
            )));
        }
        if !(self.v_min.is_finite() && self.v_max.is_finite() && self.v_min < self.v_max) {
            return Err(config_err(format!(
                "the support [v_min, v_max] = [{}, {}] must be finite with v_min < v_max (C51: \
                 -10 and 10)",
                self.v_min, self.v_max
            )));
        }
        if !(self.noisy_sigma0 > 0.0 && self.noisy_sigma0.is_finite()) {
            return Err(config_err(format!(
                "`noisy_sigma0` must be positive (Fortunato et al. use 0.5), got {}",
                self.noisy_sigma0
            )));
        }
        if self.exploration == Some(Exploration::Noisy) && !self.noisy {
            return Err(config_err(
                "exploration = \"noisy\" explores with the noise of a noisy network; set noisy = \
                 true, or choose exploration = \"epsilon\" or \"boltzmann\"",
            ));
        }
        for (k, v) in [
            ("temperature_start", self.temperature_start),
            ("temperature_end", self.temperature_end),
        ] {
            if !(v > 0.0 && v.is_finite()) {
                return Err(config_err(format!("`{k}` must be positive, got {v}")));
            }
        }
        if self.temperature_end > self.temperature_start {
            return Err(config_err("`temperature_end` must not exceed `temperature_start`"));
        }
        Ok(())
    }
    /// Settings that are valid but probably not what was meant, each with its consequence.
    pub fn warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        if self.exploration_span() > self.total_steps as f64 {
            out.push(format!(
                "the exploration ({} steps) is longer than total_steps ({}): epsilon ends the run \
                 at {:.3}, not at epsilon_end = {}",
                self.exploration_span(),
                self.total_steps,
                self.epsilon(self.total_steps),
                self.epsilon_end
            ));
        }
        if self.distributional && self.loss != LossKind::Huber {
            out.push(format!(
                "loss = \"{}\" does not apply: the distributional network learns with its \
                 cross-entropy",
                self.loss
            ));
        }
        if self.noisy && self.exploration() == Exploration::Epsilon && self.epsilon_start > 0.1 {
            out.push(format!(
                "noisy = true explores with its noise, yet exploration = \"epsilon\" also starts \
                 at epsilon_start = {}; Rainbow uses exploration = \"noisy\" (or a tiny epsilon)",
                self.epsilon_start
            ));
        }
        if self.capture_video && self.video_every > self.total_steps {
            out.push(format!(
                "capture_video is on, but video_every ({}) is more than total_steps ({}): the \
                 run records no video; set video_every lower, e.g. {}",
                self.video_every,
                self.total_steps,
                (self.total_steps / 10).max(1)
            ));
        }
        out
    }
}
