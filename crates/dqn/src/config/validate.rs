//! Checking a configuration: each key's declared range, then the combinations that cannot
//! work, with a message saying which key to change; and the settings that are valid but
//! probably not what was meant.

use atari_env::Frameskip;

use super::{config_err, Config, EnvPreset, Exploration, LossKind, NetworkKind, KEYS};
use crate::DqnError;

impl Config {
    /// Checks ranges and combinations, with a message saying which key to change.
    pub fn validate(&self) -> Result<(), DqnError> {
        self.check_ranges()?;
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
            _ => {}
        }
        if self.epsilon_end > self.epsilon_start {
            return Err(config_err("`epsilon_end` must not exceed `epsilon_start`"));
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
        if !(self.v_min.is_finite() && self.v_max.is_finite() && self.v_min < self.v_max) {
            return Err(config_err(format!(
                "the support [v_min, v_max] = [{}, {}] must be finite with v_min < v_max (C51: \
                 -10 and 10)",
                self.v_min, self.v_max
            )));
        }
        if self.exploration == Some(Exploration::Noisy) && !self.noisy {
            return Err(config_err(
                "exploration = \"noisy\" explores with the noise of a noisy network; set noisy = \
                 true, or choose exploration = \"epsilon\" or \"boltzmann\"",
            ));
        }
        if self.temperature_end > self.temperature_start {
            return Err(config_err("`temperature_end` must not exceed `temperature_start`"));
        }
        Ok(())
    }

    /// Every key with a declared [`Range`](super::Range) holds a value in it.
    fn check_ranges(&self) -> Result<(), DqnError> {
        let table = toml::Table::try_from(self).expect("a config is plain data");
        for key in KEYS {
            let (Some(range), Some(value)) = (key.range, table.get(key.name)) else { continue };
            let value = match value {
                toml::Value::Integer(i) => *i as f64,
                toml::Value::Float(f) => *f,
                _ => continue,
            };
            if let Some(why) = range.refuse(value, key.float) {
                return Err(config_err(format!("`{}` {why}", key.name)));
            }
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
