//! The training configuration: one struct, read from TOML, with presets shipped as data files
//! in `configs/` and `key=value` overrides.
//!
//! The key names are the report's (its Table 4.3 and appendix code) where it has one, so that
//! a config reads like the report's `Deep_Q_Learning(...)` call.

use std::collections::BTreeMap;
use std::fmt;

use atari_env::Frameskip;
use serde::{Deserialize, Serialize};

use crate::DqnError;

mod engine;
mod keys;
mod validate;

pub use engine::network_spec;
use keys::{key_default, key_fixed, key_presence, key_range, keys};
pub use keys::{Key, KeyValue, Presence, Range};

keys! {
    /// Every setting of a training run. A preset file sets all of them; the resolved config is
    /// written into the run directory as `config.toml`.
    struct Config;

    /// ALE ROM id of the game (`breakout`, `pong`, ...), or the ROM file's name for a ROM ALE
    /// does not know; ignored by the `catch` environment.
    game: String = required, fixed;
    /// The ROM file a run trains on when it was given as `--rom PATH`; omitted for games
    /// installed by id. A resume loads it again and checks it against `rom_md5`.
    rom: Option<String> = optional;
    /// MD5 of the ROM the run trains on (recorded with `rom`).
    rom_md5: Option<String> = optional;
    /// The environment: an `atari-env` preset (`report`, `cleanrl`, `sb3`, `gymnasium`), which
    /// fixes the wrappers (no-op and FIRE resets, frame skip, life-loss episodes, resizing), or
    /// `catch`, the small built-in pixel game used by the learning test.
    env_preset: EnvPreset = required, fixed;
    /// The base env's frames per step instead of the preset's: an integer, or `"low..high"`
    /// for ale-py's stochastic `(low, high)` (a count drawn from `low` to `high - 1` at each
    /// step; the `-v0`/`-v4` ids' `"2..5"`). Omitted: the preset's. A Gymnasium `--game` id
    /// sets it, with the next two keys.
    #[serde(with = "frameskip_toml")]
    frameskip: Option<Frameskip> = optional, fixed;
    /// The base env's sticky-action probability instead of the preset's (omitted: the
    /// preset's, 0.25 on v5, 0 on NoFrameskip-v4).
    repeat_action_probability: Option<f64> = optional in (Range::unit()), fixed;
    /// The base env's frame limit per episode instead of the preset's (omitted: the preset's,
    /// 108,000 in every one).
    max_num_frames_per_episode: Option<u32> = optional in (Range::at_least(1.0)), fixed;
    /// The game mode (ALE's `mode`, one of the game's modes); omitted: the game's default.
    mode: Option<u32> = optional, fixed;
    /// The difficulty switches (ALE's `difficulty`, one of the game's); omitted: 0.
    difficulty: Option<u32> = optional, fixed;
    /// After each new game, press FIRE a uniform random 1..=N times before the agent acts,
    /// without storing those steps (the report's loop: `for _ in range(random.randint(1, 30)):
    /// env.step(1)`). 0 turns it off. Only with `env_preset = "report"`. Games whose action 1
    /// is not FIRE (Ms. Pac-Man, Freeway, ...) start without them, as SB3's `FireResetEnv`
    /// decides, and the run says so when it starts.
    fire_starts: u32 = required in (Range::at_least(0.0).at_most(MAX_FIRE_STARTS as f64)), fixed;
    /// Environment steps to train for, counted over all environments (CleanRL's
    /// `total_timesteps`, the report's `nb_epochs`). Resuming with a larger value extends a run.
    total_steps: u64 = required in (Range::at_least(1.0));
    /// Transitions the replay memory holds (the report's `buffer_size`, Table 4.3 "Replay Buffer
    /// Size"); split evenly between the environments.
    buffer_size: usize = required in (Range::at_least(1.0).at_most(MAX_BUFFER_SIZE as f64)), fixed;
    /// Steps before the first update (the report's `replay_start_size`, CleanRL's
    /// `learning_starts`): updates happen at step `t` when `t > learning_starts`.
    learning_starts: u64 = required;
    /// One update every this many steps (the report's `train_frequency`).
    train_frequency: u64 = required in (Range::at_least(1.0));
    /// Transitions per update (`batch_size`).
    batch_size: usize = required in (Range::at_least(1.0).at_most(MAX_BATCH_SIZE as f64));
    /// Discount factor γ (`gamma`).
    gamma: f64 = required in (Range::unit());
    /// ε at step 0 (`epsilon_start`).
    epsilon_start: f64 = required in (Range::unit());
    /// ε after the decay (`epsilon_end`).
    epsilon_end: f64 = required in (Range::unit());
    /// Steps over which ε decays linearly from `epsilon_start` to `epsilon_end`
    /// (`exploration_steps`, the report's). Either this or `exploration_fraction` is set;
    /// setting one (`--set`, `--config`) removes the other.
    exploration_steps: Option<u64> = optional;
    /// The decay as a fraction of `total_steps` (CleanRL's and SB3's `exploration_fraction`:
    /// ε reaches `epsilon_end` after `exploration_fraction * total_timesteps` steps), so that
    /// a shorter run anneals proportionally sooner.
    exploration_fraction: Option<f64> = optional in (Range::at_least(0.0));
    /// C: the target network is set to the online network every this many steps, once learning
    /// has started (the report's `C`, CleanRL's `target_network_frequency`).
    target_update: u64 = required in (Range::at_least(1.0));
    /// The optimizer's learning rate (`learning_rate`).
    learning_rate: f64 = required in (Range::positive());
    /// `adam` (PyTorch's Adam), `rmsprop` (PyTorch's RMSprop) or `deepmind_rmsprop` (the
    /// Nature paper's RMSProp).
    optimizer: OptimizerKind = required, fixed;
    /// Adam's or RMSprop's eps, or DeepMind RMSProp's min squared gradient; omitted: PyTorch's
    /// default (1e-8), or 0.01 for DeepMind RMSProp.
    optimizer_eps: Option<f64> = optional in (Range::positive());
    /// RMSprop's alpha or DeepMind RMSProp's decay; omitted: 0.99 (PyTorch) or 0.95 (Nature).
    optimizer_decay: Option<f64> = optional in (Range::positive().below(1.0));
    /// `huber` (smooth L1, the report's and SB3's; equal to the Nature paper's clipped error
    /// term) or `mse` (CleanRL's `dqn_atari.py`).
    loss: LossKind = required;
    /// Double DQN targets (van Hasselt et al. 2016) instead of the max over the target network.
    double_dqn: bool = required;
    /// The dueling head (Wang et al. 2016) instead of the Nature head.
    dueling: bool = required, fixed;
    /// `nature` (the Nature CNN, 4x84x84 input) or `tiny` (a small network for small images).
    network: NetworkKind = required, fixed;
    /// Clip the gradient's global L2 norm to this (SB3's `max_grad_norm`); omitted: no clipping.
    max_grad_norm: Option<f64> = optional in (Range::positive());
    /// Multi-step returns (Sutton 1988; one of Rainbow's components, Hessel et al. 2018): a
    /// transition's target sums its next `n_step` rewards, discounted, and bootstraps from the
    /// state `n_step` steps later with `gamma^n_step`; the sum stops at the end of an episode
    /// (a terminal or a life-loss terminal: no bootstrap; a truncation: bootstrap from the last
    /// state with `gamma^m`, m the steps taken). Omitted: 1, the one-step target of DQN.
    n_step: usize = default(1) in (Range::at_least(1.0).at_most(MAX_N_STEP as f64)), fixed;
    /// Prioritized experience replay, proportional variant (Schaul et al. 2016): transitions are
    /// drawn with probability `p_i^α / Σ p^α`, `p_i = |TD error| + priority_eps` (for the
    /// distributional loss, its cross-entropy), new ones at the largest priority so far; the
    /// loss of each is weighted by `(N · P(i))^-β`, normalised by the minibatch's largest.
    /// Omitted: false (uniform sampling).
    prioritized: bool = default(false), fixed;
    /// α, how strongly priorities shape the sampling (0 is uniform). Omitted: 0.5 (Rainbow's ω).
    priority_alpha: f64 = default(0.5) in (Range::at_least(0.0));
    /// β at step 0 of the importance-sampling correction, annealed linearly to 1 at
    /// `total_steps`. Omitted: 0.4 (Rainbow's).
    priority_beta: f64 = default(0.4) in (Range::unit());
    /// β at the end of its schedule, reached at `priority_beta_steps`. Omitted: 1 (Schaul et al.
    /// and Rainbow anneal to 1); equal to `priority_beta`, β stays fixed (Dopamine's 0.5).
    priority_beta_end: f64 = default(1.0) in (Range::unit());
    /// Steps over which β moves linearly from `priority_beta` to `priority_beta_end`. Omitted: `total_steps`
    /// (the whole run, as Schaul et al. and Rainbow anneal it); extending a run with `--resume`
    /// writes the original span here, so that β keeps its schedule.
    priority_beta_steps: Option<u64> = optional in (Range::at_least(1.0));
    /// Added to |TD error| so that no transition's priority is zero. Omitted: 1e-6.
    priority_eps: f64 = default(1e-6) in (Range::positive());
    /// The distributional network C51 (Bellemare et al. 2017): each action's return is a
    /// categorical distribution over `atoms` values evenly spaced in `[v_min, v_max]`, learned
    /// with the categorical projection of the target distribution and a cross-entropy loss
    /// (`loss` then does not apply); actions are chosen by the mean. Works with `dueling` (as
    /// in Rainbow) and `double_dqn` (the online network picks the next action). Omitted: false.
    distributional: bool = default(false), fixed;
    /// Atoms of the distributional network's support. Omitted: 51.
    atoms: usize = default(51) in (Range::at_least(2.0).at_most(MAX_ATOMS as f64)), fixed;
    /// Smallest value of the support. Omitted: -10.
    v_min: f64 = default(-10.0), fixed;
    /// Largest value of the support. Omitted: 10.
    v_max: f64 = default(10.0), fixed;
    /// Noisy nets (Fortunato et al. 2018): every fully connected layer of the head has
    /// factorised Gaussian noise on its weights with learned scales, resampled before each
    /// action choice and each update (online and target networks alike); exploration then comes
    /// from the noise (see `exploration`). Evaluation uses the mean weights. Omitted: false.
    noisy: bool = default(false), fixed;
    /// σ0 of the noisy layers: their noise scales start at `σ0 / sqrt(inputs)`. Omitted: 0.5.
    noisy_sigma0: f64 = default(0.5) in (Range::positive());
    /// How actions are explored: `epsilon` (ε-greedy with the schedule above), `boltzmann`
    /// (actions drawn with probability softmax(Q / T), T following the `temperature_*`
    /// schedule) or `noisy` (always the noisy network's greedy action; needs `noisy = true`).
    /// Omitted: `noisy` when `noisy = true`, else `epsilon`.
    exploration: Option<Exploration> = optional;
    /// Boltzmann exploration's temperature at step 0. Omitted: 1.
    temperature_start: f64 = default(1.0) in (Range::positive());
    /// The temperature after its linear decay. Omitted: 0.01.
    temperature_end: f64 = default(0.01) in (Range::positive());
    /// Steps over which the temperature decays linearly. Omitted: the span of the ε schedule
    /// (`exploration_steps`, or `exploration_fraction` of `total_steps`).
    temperature_steps: Option<u64> = optional;
    /// How the replay memory stores its frames: `none`, or `lz4` (each 84x84 frame compressed,
    /// so that the report's 1M-transition presets, whose frames are not shared between steps,
    /// fit in memory; sampling decompresses them). Omitted: none.
    replay_compression: ReplayCompression = default(ReplayCompression::None), fixed;
    /// Store `sign(reward)` in the replay memory (the report's `np.sign(reward)`). The logged
    /// scores are always the raw game scores.
    clip_rewards: bool = required;
    /// A lost life ends bootstrapping (`done` in the replay memory) without resetting the game
    /// (the report's `done = info['lives'] < current_life`). The `cleanrl` and `sb3` presets
    /// already end their episodes on a lost life.
    life_loss_terminal: bool = required;
    /// Subtracted from the stored reward of a step that loses a life (after clipping): the
    /// report's `DQN_punish` variant, which makes the agent value survival. Omitted: 0.
    life_loss_penalty: f64 = default(0.0) in (Range::at_least(0.0));
    /// Environments stepped together; each step of the vector env counts `num_envs` steps.
    num_envs: usize = required in (Range::at_least(1.0).at_most(MAX_NUM_ENVS as f64)), fixed;
    /// Threads for updates and acting, and for stepping the environments.
    threads: usize = required in (Range::at_least(1.0).at_most(qnet::MAX_THREADS as f64));
    /// Seeds the network, the environments (environment i gets `seed + i`) and the trainer's
    /// random streams.
    seed: u64 = required, fixed;
    /// Write a checkpoint every this many steps (the report: 500,000).
    checkpoint_every: u64 = required in (Range::at_least(1.0));
    /// How many of the newest checkpoints stay resumable (older ones keep only their network
    /// and state): a resume falls back to an older one when the newest is damaged. Omitted: 2.
    keep_checkpoints: usize = written(2) in (Range::at_least(1.0));
    /// The best model is the one with the highest mean raw score over the last `best_window`
    /// games (fewer before that many have been played); 1 keeps the single best game, as the
    /// report does.
    best_window: usize = required in (Range::at_least(1.0));
    /// Write a row of mean loss, mean Q and steps/s every this many updates.
    log_every_updates: u64 = required in (Range::at_least(1.0));
    /// Save the replay memory in every checkpoint, so that a resumed run is exact (the files are
    /// as large as the memory).
    save_replay: bool = required;
    /// Record one evaluation game of the current online network as an MP4 every `video_every`
    /// steps, into the run directory's `videos/step-<t>.mp4` (CleanRL's `--capture-video`).
    /// The game is `eval`'s: whole (all lives), ε = 0.05, on its own environment and
    /// generators, so recording changes nothing in the run. Atari environments only. Omitted:
    /// false.
    capture_video: bool = written(false);
    /// Steps between two training videos: one each time the step count passes a multiple of
    /// it (none at step 0). The presets set a tenth of their `total_steps`, ten videos a run;
    /// omitted: 500,000, ten in the report's 5M steps. Set it lower for a shorter run, e.g.
    /// `total_steps / 10`.
    video_every: u64 = written(DEFAULT_VIDEO_EVERY) in (Range::at_least(1.0));
}

macro_rules! named_enum {
    ($(#[$m:meta])* $name:ident { $($variant:ident => $text:literal),+ $(,)? }) => {
        $(#[$m])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
        pub enum $name {
            $(#[serde(rename = $text)] $variant),+
        }

        impl $name {
            pub const NAMES: &'static [&'static str] = &[$($text),+];

            pub fn name(self) -> &'static str {
                match self { $($name::$variant => $text),+ }
            }
        }

        impl fmt::Display for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(self.name())
            }
        }

        impl KeyValue for $name {
            const KIND: &'static str = "one of its names";
            const CHOICES: Option<&'static [&'static str]> = Some($name::NAMES);
            fn placeholder() -> Self {
                [$($name::$variant),+][0]
            }
        }
    };
}

named_enum!(
    /// Which environment a run trains on.
    EnvPreset {
        Report => "report",
        ReportNoFrameSelection => "report-no-frame-selection",
        CleanRl => "cleanrl",
        Sb3 => "sb3",
        Gymnasium => "gymnasium",
        Catch => "catch",
    }
);
named_enum!(
    /// Which optimizer.
    OptimizerKind { Adam => "adam", RmsProp => "rmsprop", DeepMindRmsProp => "deepmind_rmsprop" }
);
named_enum!(
    /// Which regression loss.
    LossKind { Huber => "huber", Mse => "mse" }
);
named_enum!(
    /// Which network.
    NetworkKind { Nature => "nature", Tiny => "tiny", DataEfficient => "data_efficient" }
);
named_enum!(
    /// How the agent explores.
    Exploration { Epsilon => "epsilon", Boltzmann => "boltzmann", Noisy => "noisy" }
);
named_enum!(
    /// How the replay memory stores frames.
    ReplayCompression { None => "none", Lz4 => "lz4" }
);

impl EnvPreset {
    /// The `atari-env` preset, for the Atari environments.
    pub fn atari(self) -> Option<atari_env::EnvPreset> {
        match self {
            EnvPreset::Report => Some(atari_env::EnvPreset::Report),
            EnvPreset::ReportNoFrameSelection => Some(atari_env::EnvPreset::ReportNoFrameSelection),
            EnvPreset::CleanRl => Some(atari_env::EnvPreset::CleanRl),
            EnvPreset::Sb3 => Some(atari_env::EnvPreset::Sb3),
            EnvPreset::Gymnasium => Some(atari_env::EnvPreset::Gymnasium),
            EnvPreset::Catch => None,
        }
    }
}

/// The presets shipped in `configs/`, by name.
pub const PRESETS: &[(&str, &str)] = &[
    ("report-run1", include_str!("../../../../configs/report-run1.toml")),
    ("report-run2", include_str!("../../../../configs/report-run2.toml")),
    ("report-deepmind", include_str!("../../../../configs/report-deepmind.toml")),
    ("report-experimental", include_str!("../../../../configs/report-experimental.toml")),
    ("report-more-replay", include_str!("../../../../configs/report-more-replay.toml")),
    (
        "report-no-frame-selection",
        include_str!("../../../../configs/report-no-frame-selection.toml"),
    ),
    ("report-no-target", include_str!("../../../../configs/report-no-target.toml")),
    ("report-punish", include_str!("../../../../configs/report-punish.toml")),
    ("nature", include_str!("../../../../configs/nature.toml")),
    ("cleanrl", include_str!("../../../../configs/cleanrl.toml")),
    ("sb3-zoo", include_str!("../../../../configs/sb3-zoo.toml")),
    ("rainbow", include_str!("../../../../configs/rainbow.toml")),
    ("c51", include_str!("../../../../configs/c51.toml")),
    ("der", include_str!("../../../../configs/der.toml")),
    ("der-dopamine", include_str!("../../../../configs/der-dopamine.toml")),
];

/// The preset a plain `atari-dqn train` uses: the report's first full run.
pub const DEFAULT_PRESET: &str = "report-run1";

/// The key named `name`.
pub fn key(name: &str) -> Option<&'static Key> {
    KEYS.iter().find(|k| k.name == name)
}

/// Every key's name, in the order of [`Config`]'s fields.
pub fn keys() -> Vec<&'static str> {
    KEYS.iter().map(|k| k.name).collect()
}

/// The keys a resume cannot change, because the saved state depends on them.
pub fn fixed_on_resume() -> Vec<&'static str> {
    KEYS.iter().filter(|k| k.fixed_on_resume).map(|k| k.name).collect()
}

/// The key list `train --help` shows.
pub fn keys_help() -> String {
    keys::help(KEYS)
}

/// Keys of which a configuration holds exactly one: giving one replaces the other.
const ALTERNATIVES: &[(&str, &str)] = &[("exploration_steps", "exploration_fraction")];

/// Removes from `table` the alternative of `key` (see [`ALTERNATIVES`]).
fn drop_alternative(table: &mut toml::Table, key: &str) {
    for (a, b) in ALTERNATIVES {
        if key == *a {
            table.remove(*b);
        } else if key == *b {
            table.remove(*a);
        }
    }
}

/// The largest configuration file read (`--config`, a run's `config.toml`): 1 MiB, some
/// thousand times a full one.
pub const MAX_CONFIG_BYTES: u64 = 1 << 20;

/// The largest `n_step`: far past published settings (3 for Rainbow, 20 for DER).
pub const MAX_N_STEP: usize = 1_000;
/// The largest `atoms`.
pub const MAX_ATOMS: usize = 1_001;

/// `video_every` when omitted: ten videos in the 5M steps of the report's runs.
pub const DEFAULT_VIDEO_EVERY: u64 = 500_000;

/// The largest replay memory, minibatch and vector env accepted: far beyond any published
/// setting (1M transitions, 32 to 512 per batch, 256 environments), and small enough that the
/// sizes computed from them cannot overflow.
const MAX_BUFFER_SIZE: usize = 100_000_000;
const MAX_BATCH_SIZE: usize = 65_536;
const MAX_NUM_ENVS: usize = 4_096;
/// Every FIRE start is a whole agent step; the report draws 1 to 30.
pub const MAX_FIRE_STARTS: u32 = 1_000;

fn config_err(msg: impl Into<String>) -> DqnError {
    DqnError::Config(msg.into())
}

impl Config {
    /// A shipped preset by name.
    pub fn preset(name: &str) -> Result<Config, DqnError> {
        let (table, _) = preset_table(name, &mut Vec::new())?;
        Config::from_table(table).map_err(|e| config_err(format!("preset `{name}`: {e}")))
    }

    /// Where each key of a preset comes from: `preset NAME`, or `base NAME` for a key the
    /// preset inherits from its `base` (or that one's).
    pub fn preset_sources(name: &str) -> Result<BTreeMap<String, String>, DqnError> {
        preset_table(name, &mut Vec::new()).map(|(_, sources)| sources)
    }

    /// Parses a complete configuration (every key but the optional ones).
    pub fn from_toml(text: &str) -> Result<Config, DqnError> {
        let table: toml::Table =
            toml::from_str(text).map_err(|e| config_err(format!("not valid TOML: {e}")))?;
        Config::from_table(table)
    }

    fn from_table(table: toml::Table) -> Result<Config, DqnError> {
        if let Some(k) = table.keys().find(|k| key(k).is_none()) {
            return Err(unknown_key(k));
        }
        if let Some(k) = KEYS.iter().find(|k| !k.may_be_left_out() && !table.contains_key(k.name)) {
            return Err(config_err(format!("key `{}` is missing", k.name)));
        }
        for (name, value) in &table {
            let choices = key(name).and_then(|k| k.choices);
            if let (Some(valid), toml::Value::String(s)) = (choices, value) {
                if !valid.contains(&s.as_str()) {
                    return Err(config_err(format!(
                        "`{name}` cannot be `{s}`; valid values: {}",
                        valid.join(", ")
                    )));
                }
            }
        }
        // Through text, so that a type error names the key and shows its line.
        let text = toml::to_string(&table).expect("a table of plain values");
        let config: Config = toml::from_str(&text).map_err(|e: toml::de::Error| {
            let line = e
                .span()
                .and_then(|sp| text[..sp.start].rfind('\n').map(|b| b + 1).or(Some(0)))
                .and_then(|b| text[b..].lines().next())
                .unwrap_or("");
            config_err(format!("{} (at `{}`)", e.message(), line.trim()))
        })?;
        config.validate()?;
        Ok(config)
    }

    /// The configuration as TOML, one key per line in the struct's order; unset optional keys
    /// are left out, and so are the keys that are written only when they differ from their
    /// default ([`Presence::Default`]) and do not.
    pub fn to_toml(&self) -> String {
        let sparse = self.table();
        self.to_toml_complete()
            .lines()
            .filter(|line| line.split_once(" = ").is_some_and(|(k, _)| sparse.contains_key(k)))
            .map(|line| format!("{line}\n"))
            .collect()
    }

    /// [`Config::to_toml`] with every key that has a value, those at their default included
    /// (which `to_toml` leaves out, so that a config at the defaults writes as it did before
    /// those keys existed): what `--print-config` shows. Only unset optional keys stay out,
    /// TOML having no value for "unset". It reads back as the same configuration.
    pub fn to_toml_complete(&self) -> String {
        toml::to_string(self).expect("a config is plain data")
    }

    /// Overlays the keys of a (possibly partial) TOML document.
    pub fn merge_toml(&mut self, text: &str) -> Result<(), DqnError> {
        let overlay: toml::Table =
            toml::from_str(text).map_err(|e| config_err(format!("not valid TOML: {e}")))?;
        let mut table = self.table();
        for (k, v) in overlay {
            drop_alternative(&mut table, &k);
            table.insert(k, v);
        }
        *self = Config::from_table(table)?;
        Ok(())
    }

    /// Applies `key=value` overrides in order. A value is read as TOML (`1e-4`, `true`,
    /// `"text"`), else as a bare string (`optimizer=adam`); `none` removes an optional key.
    pub fn apply_overrides<S: AsRef<str>>(&mut self, overrides: &[S]) -> Result<(), DqnError> {
        let mut table = self.table();
        for item in overrides {
            let item = item.as_ref();
            let (key, value) = item.split_once('=').ok_or_else(|| {
                config_err(format!("override `{item}` is not of the form key=value"))
            })?;
            let (key, value) = (key.trim(), value.trim());
            let Some(spec) = self::key(key) else {
                return Err(unknown_key(key));
            };
            if value == "none" && spec.may_be_left_out() {
                table.remove(key);
                continue;
            }
            drop_alternative(&mut table, key);
            let parsed = parse_value(value);
            let parsed = match (&table.get(key), parsed) {
                // `seed=1` into a float key and the like: TOML integers are also floats here.
                (Some(toml::Value::Float(_)), toml::Value::Integer(i)) => {
                    toml::Value::Float(i as f64)
                }
                (None, toml::Value::Integer(i)) if spec.float => toml::Value::Float(i as f64),
                (_, v) => v,
            };
            table.insert(key.to_string(), parsed);
        }
        *self = Config::from_table(table)?;
        Ok(())
    }

    /// The keys [`Config::to_toml`] writes, with their values.
    fn table(&self) -> toml::Table {
        let mut table = toml::Table::try_from(self).expect("a config is plain data");
        let omitted = toml::Table::try_from(Config::omitted()).expect("plain data");
        for k in KEYS.iter().filter(|k| k.presence == (Presence::Default { written: false })) {
            if table.get(k.name) == omitted.get(k.name) {
                table.remove(k.name);
            }
        }
        table
    }

    /// The keys fixed for a run ([`fixed_on_resume`]) with their values, as TOML: what a
    /// checkpoint keeps, under its checksum, so that a changed `config.toml` (which is outside
    /// the checksums, since `--set total_steps` rewrites it) is found at the resume.
    pub fn fixed_keys_toml(&self) -> String {
        let mut table = self.table();
        table.retain(|k, _| key(k).is_some_and(|k| k.fixed_on_resume));
        toml::to_string(&table).expect("plain values")
    }

    /// The keys of [`fixed_on_resume`] whose values differ between this config and a
    /// [`Config::fixed_keys_toml`] text, with (this, that) value; every key when the text is
    /// not such TOML.
    pub fn fixed_key_differences(&self, recorded: &str) -> BTreeMap<String, (String, String)> {
        let ours: toml::Table = toml::from_str(&self.fixed_keys_toml()).expect("our own TOML");
        let theirs: toml::Table = toml::from_str(recorded).unwrap_or_default();
        let show = |v: Option<&toml::Value>| v.map_or("(default)".into(), |v| v.to_string());
        fixed_on_resume()
            .iter()
            .filter(|k| ours.get(**k) != theirs.get(**k))
            .map(|k| (k.to_string(), (show(ours.get(*k)), show(theirs.get(*k)))))
            .collect()
    }

    /// The keys whose values differ between `self` and `other`, with both values.
    pub fn differences(&self, other: &Config) -> BTreeMap<String, (String, String)> {
        let (a, b) = (self.table(), other.table());
        KEYS.iter()
            .map(|k| k.name)
            .filter_map(|k| {
                let (x, y) = (a.get(k), b.get(k));
                (x != y).then(|| {
                    let show =
                        |v: Option<&toml::Value>| v.map_or("(default)".into(), |v| v.to_string());
                    (k.to_string(), (show(x), show(y)))
                })
            })
            .collect()
    }
}

/// `frameskip` in TOML: an integer for a fixed count, `"low..high"` for a drawn one.
mod frameskip_toml {
    use atari_env::Frameskip;
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(value: &Option<Frameskip>, s: S) -> Result<S::Ok, S::Error> {
        match value {
            None => s.serialize_none(),
            Some(Frameskip::Fixed(n)) => s.serialize_some(n),
            Some(range) => s.serialize_some(&range.to_string()),
        }
    }

    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Raw {
        Count(i64),
        Text(String),
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Frameskip>, D::Error> {
        let expected = "a positive integer (4) or a range \"low..high\" (\"2..5\": 2, 3 or 4 \
                        frames, drawn at each step)";
        let bad = |what: String| serde::de::Error::custom(format!("frameskip {what}: {expected}"));
        match Option::<Raw>::deserialize(d).map_err(|_| bad("has the wrong type".into()))? {
            None => Ok(None),
            Some(Raw::Count(n)) => u32::try_from(n)
                .ok()
                .filter(|n| *n > 0)
                .map(|n| Some(Frameskip::Fixed(n)))
                .ok_or_else(|| bad(format!("= {n}"))),
            Some(Raw::Text(t)) => t.parse().map(Some).map_err(|_| bad(format!("= \"{t}\""))),
        }
    }
}

/// A preset's keys with their sources: its own, over those of its `base` preset (a preset may
/// name one and list only the keys it changes).
fn preset_table(
    name: &str,
    seen: &mut Vec<String>,
) -> Result<(toml::Table, BTreeMap<String, String>), DqnError> {
    let text = PRESETS.iter().find(|(n, _)| *n == name).map(|(_, t)| *t).ok_or_else(|| {
        let known: Vec<&str> = PRESETS.iter().map(|(n, _)| *n).collect();
        config_err(format!("unknown preset `{name}`; the presets are: {}", known.join(", ")))
    })?;
    if seen.iter().any(|s| s == name) {
        return Err(config_err(format!(
            "presets {} and {name} name each other as `base`",
            seen.join(", ")
        )));
    }
    seen.push(name.to_string());
    let mut own: toml::Table = toml::from_str(text)
        .map_err(|e| config_err(format!("preset `{name}` is not valid TOML: {e}")))?;
    let (mut table, mut sources) = match own.remove("base") {
        None => (toml::Table::new(), BTreeMap::new()),
        Some(toml::Value::String(base)) => {
            let (t, s) = preset_table(&base, seen)?;
            let s = s.into_iter().map(|(k, v)| (k, v.replace("preset ", "base "))).collect();
            (t, s)
        }
        Some(other) => {
            return Err(config_err(format!("preset `{name}`: `base` names a preset, got {other}")))
        }
    };
    for (k, v) in own {
        drop_alternative(&mut table, &k);
        sources.insert(k.clone(), format!("preset {name}"));
        table.insert(k, v);
    }
    sources.retain(|k, _| table.contains_key(k));
    Ok((table, sources))
}

/// The top-level keys a TOML document sets (for `--print-config`'s sources).
pub fn keys_of(text: &str) -> Vec<String> {
    toml::from_str::<toml::Table>(text).map(|t| t.keys().cloned().collect()).unwrap_or_default()
}

fn unknown_key(key: &str) -> DqnError {
    config_err(format!("unknown key `{key}`; valid keys: {}", keys().join(", ")))
}

fn parse_value(value: &str) -> toml::Value {
    let doc = format!("v = {value}");
    match toml::from_str::<toml::Table>(&doc) {
        Ok(mut t) => t.remove("v").expect("the key just parsed"),
        Err(_) => toml::Value::String(value.to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_preset_parses_and_round_trips() {
        for (name, _) in PRESETS {
            let c = Config::preset(name).unwrap();
            assert_eq!(Config::from_toml(&c.to_toml()).unwrap(), c, "{name}");
        }
    }

    /// The report's variants name `report-run1` as their base and list only what they change;
    /// each key's source is known.
    #[test]
    fn presets_inherit_from_their_base() {
        let run1 = Config::preset("report-run1").unwrap();
        let punish = Config::preset("report-punish").unwrap();
        assert_eq!(punish.life_loss_penalty, 1.0);
        let mut expected = run1.clone();
        expected.life_loss_penalty = 1.0;
        assert_eq!(punish, expected);
        let sources = Config::preset_sources("report-punish").unwrap();
        assert_eq!(sources["life_loss_penalty"], "preset report-punish");
        assert_eq!(sources["gamma"], "base report-run1");
        assert_eq!(sources.len(), punish.table().len());
        let run2 = Config::preset("report-run2").unwrap();
        let diff: Vec<String> = run2.differences(&run1).into_keys().collect();
        assert_eq!(diff, ["exploration_steps", "learning_starts", "target_update"]);
        // Every preset file that has a base is short: the changed keys and their comments.
        for (name, text) in PRESETS {
            if text.contains("\nbase = ") {
                let keys = keys_of(text).len();
                assert!(keys <= 6, "{name} repeats keys of its base: {keys} keys");
            }
        }
    }

    #[test]
    fn overrides_parse_numbers_strings_and_none() {
        let mut c = Config::preset("report-run1").unwrap();
        c.apply_overrides(&[
            "total_steps=20000",
            "learning_rate=3e-4",
            "optimizer=rmsprop",
            "double_dqn=true",
            "max_grad_norm=10",
            "gamma=1",
        ])
        .unwrap();
        assert_eq!(c.total_steps, 20_000);
        assert_eq!(c.learning_rate, 3e-4);
        assert_eq!(c.optimizer, OptimizerKind::RmsProp);
        assert!(c.double_dqn);
        assert_eq!(c.max_grad_norm, Some(10.0));
        assert_eq!(c.gamma, 1.0);
        c.apply_overrides(&["max_grad_norm=none"]).unwrap();
        assert_eq!(c.max_grad_norm, None);
    }

    #[test]
    fn bad_keys_and_values_list_what_is_valid() {
        let mut c = Config::preset("cleanrl").unwrap();
        let e = c.apply_overrides(&["learning_starst=5"]).unwrap_err().to_string();
        assert!(
            e.contains("unknown key `learning_starst`") && e.contains("learning_starts"),
            "{e}"
        );
        let e = c.apply_overrides(&["optimizer=sgd"]).unwrap_err().to_string();
        assert!(e.contains("adam, rmsprop, deepmind_rmsprop"), "{e}");
        let e = c.apply_overrides(&["batch_size=0"]).unwrap_err().to_string();
        assert!(e.contains("`batch_size` must be at least 1"), "{e}");
        let e = c.apply_overrides(&["total_steps=many"]).unwrap_err().to_string();
        assert!(e.contains("total_steps = \"many\"") && e.contains("expected u64"), "{e}");
        let e = c.apply_overrides(&["noequals"]).unwrap_err().to_string();
        assert!(e.contains("key=value"), "{e}");
        let e = Config::preset("nope").unwrap_err().to_string();
        assert!(e.contains("report-run1"), "{e}");
        let e = Config::from_toml("gamma = 0.9").unwrap_err().to_string();
        assert!(e.contains("is missing"), "{e}");
    }

    #[test]
    fn sizes_are_checked_before_anything_is_allocated() {
        let c = Config::preset("report-run1").unwrap();
        let e = |o: &[&str]| c.clone().apply_overrides(o).unwrap_err().to_string();
        let msg = e(&["batch_size=100000000"]);
        assert!(msg.contains("`batch_size` must be at most 65536"), "{msg}");
        let msg = e(&["batch_size=200000"]);
        assert!(msg.contains("at most"), "{msg}");
        let msg = e(&["batch_size=5000", "buffer_size=1000"]);
        assert!(msg.contains("cannot exceed `buffer_size` (1000)"), "{msg}");
        let msg = e(&["buffer_size=1000000000000"]);
        assert!(msg.contains("`buffer_size` must be at most"), "{msg}");
        let msg = e(&["fire_starts=4294967295"]);
        assert!(msg.contains("`fire_starts` must be at most 1000"), "{msg}");
        let msg = e(&["num_envs=100000"]);
        assert!(msg.contains("`num_envs` must be at most"), "{msg}");
        let msg = e(&["rom_md5=abc"]);
        assert!(msg.contains("`rom` and `rom_md5`"), "{msg}");
    }

    #[test]
    fn a_run_that_would_make_no_update_is_refused() {
        let c = Config::preset("report-run1").unwrap();
        let e = c.clone().apply_overrides(&["total_steps=3000"]).unwrap_err().to_string();
        assert!(e.contains("makes no update at all"), "{e}");
        // The first update is at the first multiple of train_frequency past learning_starts.
        let ok = ["total_steps=5005", "learning_starts=5000", "train_frequency=4"];
        assert!(c.clone().apply_overrides(&ok).is_ok());
        let none = ["total_steps=5004", "learning_starts=5000", "train_frequency=4"];
        assert!(c.clone().apply_overrides(&none).is_err());
        let big = ["learning_starts=18446744073709551615", "train_frequency=7"];
        assert!(c.clone().apply_overrides(&big).is_err());
    }

    #[test]
    fn an_exploration_longer_than_the_run_is_warned_about() {
        let mut c = Config::preset("report-run1").unwrap();
        assert!(c.warnings().is_empty());
        c.apply_overrides(&["total_steps=50000", "learning_starts=1000"]).unwrap();
        let w = c.warnings();
        assert_eq!(w.len(), 1);
        assert!(w[0].contains("epsilon ends the run at 0.550"), "{w:?}");
        assert!(w[0].contains("(100000 steps)"), "{w:?}");
    }

    /// CleanRL's and SB3's schedules are fractions of the run: a shorter run anneals sooner,
    /// exactly as `linear_schedule(start, end, exploration_fraction * total_timesteps, t)`.
    #[test]
    fn an_exploration_fraction_scales_with_the_run() {
        let mut c = Config::preset("cleanrl").unwrap();
        assert_eq!((c.exploration_fraction, c.exploration_steps), (Some(0.1), None));
        // (At the end of the decay the line lands within rounding of epsilon_end, as CleanRL's.)
        assert!((c.epsilon(1_000_000) - c.epsilon_end).abs() < 1e-12);
        c.apply_overrides(&["total_steps=200000"]).unwrap();
        assert!((c.epsilon(20_000) - c.epsilon_end).abs() < 1e-12);
        assert_eq!(c.epsilon(20_001), c.epsilon_end);
        let cleanrl = |t: f64| {
            let duration = 0.1 * 200_000.0;
            let slope = (0.01 - 1.0) / duration;
            (slope * t + 1.0).max(0.01)
        };
        for t in [0u64, 1, 777, 10_000, 19_999] {
            assert_eq!(c.epsilon(t), cleanrl(t as f64), "t = {t}");
        }
        assert!(c.warnings().is_empty());
        // Giving one form replaces the other, in either direction; both at once is refused.
        c.apply_overrides(&["exploration_steps=5000"]).unwrap();
        assert_eq!((c.exploration_steps, c.exploration_fraction), (Some(5000), None));
        c.merge_toml("exploration_fraction = 0.5").unwrap();
        assert_eq!((c.exploration_steps, c.exploration_fraction), (None, Some(0.5)));
        let mut both = c.clone();
        both.exploration_steps = Some(10);
        assert!(both.validate().unwrap_err().to_string().contains("both set"));
        let e = c.apply_overrides(&["exploration_fraction=-1"]).unwrap_err().to_string();
        assert!(e.contains("0 or more"), "{e}");
        let e = c.apply_overrides(&["exploration_fraction=none"]).unwrap_err().to_string();
        assert!(e.contains("set `exploration_steps`"), "{e}");
        c.apply_overrides(&["exploration_fraction=2"]).unwrap();
        assert!(c.warnings()[0].contains("longer than total_steps"), "{:?}", c.warnings());
    }

    #[test]
    fn configs_without_the_newer_keys_still_read() {
        let mut text = Config::preset("report-run1").unwrap().to_toml();
        text = text
            .lines()
            .filter(|l| !l.starts_with("keep_checkpoints"))
            .collect::<Vec<_>>()
            .join("\n");
        let c = Config::from_toml(&text).unwrap();
        assert_eq!(c.keep_checkpoints, 2);
        assert_eq!(c.rom, None);
    }

    /// The training-video keys: off by default, ten videos in a 5M-step run, read as their
    /// defaults from a config.toml written before them, and refused or warned about where
    /// they cannot work.
    #[test]
    fn video_keys_default_to_off_and_are_checked() {
        let run1 = Config::preset("report-run1").unwrap();
        assert!(!run1.capture_video);
        assert_eq!(run1.video_every, DEFAULT_VIDEO_EVERY);
        for (name, _) in PRESETS {
            let c = Config::preset(name).unwrap();
            assert!(!c.capture_video, "{name}");
            assert_eq!((c.total_steps / c.video_every, c.total_steps % c.video_every), (10, 0));
        }
        let text = run1.to_toml();
        assert!(
            text.contains("capture_video = false\n") && text.contains("video_every = 500000\n")
        );
        let old: String = text
            .lines()
            .filter(|l| !l.starts_with("capture_video") && !l.starts_with("video_every"))
            .map(|l| format!("{l}\n"))
            .collect();
        assert_eq!(Config::from_toml(&old).unwrap(), run1);
        let mut c = run1.clone();
        c.apply_overrides(&["capture_video=true", "video_every=50000"]).unwrap();
        assert!(c.capture_video && c.video_every == 50_000);
        assert_eq!(Config::from_toml(&c.to_toml()).unwrap(), c);
        let e = c.clone().apply_overrides(&["video_every=0"]).unwrap_err().to_string();
        assert!(e.contains("`video_every` must be at least 1"), "{e}");
        let catch = ["env_preset=catch", "network=tiny", "fire_starts=0"];
        let e = c.clone().apply_overrides(&catch).unwrap_err().to_string();
        assert!(
            e.contains("catch environment has no screen") && e.contains("capture_video = false"),
            "{e}"
        );
        let mut off = run1.clone();
        off.apply_overrides(&catch).unwrap();
        assert!(!off.capture_video, "the catch environment trains without videos");
        assert!(c.warnings().is_empty(), "{:?}", c.warnings());
        c.apply_overrides(&["total_steps=40000", "exploration_steps=10000"]).unwrap();
        let w = c.warnings();
        assert!(
            w.len() == 1 && w[0].contains("records no video") && w[0].contains("e.g. 4000"),
            "{w:?}"
        );
    }

    /// The base-env keys are omitted until set (so that older config.toml files read and
    /// write unchanged), override the preset's base env when set, and read back.
    #[test]
    fn base_env_keys_override_the_preset_and_are_omitted_when_unset() {
        let run1 = Config::preset("report-run1").unwrap();
        let text = run1.to_toml();
        for key in ["frameskip", "repeat_action_probability", "max_num_frames_per_episode"] {
            assert!(!text.contains(key), "{key} in\n{text}");
        }
        assert!(!text.contains("mode") && !text.contains("difficulty"), "{text}");
        assert_eq!(run1.base_env().unwrap(), atari_env::EnvPreset::Report.base_config());
        let mut c = run1.clone();
        c.apply_overrides(&[
            "frameskip=2..5",
            "repeat_action_probability=0",
            "max_num_frames_per_episode=5000",
            "mode=4",
            "difficulty=1",
        ])
        .unwrap();
        let base = c.base_env().unwrap();
        assert_eq!(base.frameskip, Frameskip::Uniform { low: 2, high: 5 });
        assert_eq!(base.repeat_action_probability, 0.0);
        assert_eq!(base.max_num_frames_per_episode, Some(5000));
        assert_eq!((base.mode, base.difficulty), (Some(4), Some(1)));
        let text = c.to_toml();
        assert!(text.contains("frameskip = \"2..5\"\n"), "{text}");
        assert_eq!(Config::from_toml(&text).unwrap(), c);
        c.apply_overrides(&["frameskip=3"]).unwrap();
        assert!(c.to_toml().contains("frameskip = 3\n"));
        assert_eq!(Config::from_toml(&c.to_toml()).unwrap(), c);
        c.apply_overrides(&["frameskip=none", "mode=none"]).unwrap();
        assert_eq!((c.frameskip, c.mode), (None, None));
        for (bad, says) in [
            ("frameskip=0", "frameskip = 0"),
            ("frameskip=5..2", "frameskip = \"5..2\""),
            ("frameskip=fast", "frameskip = \"fast\""),
            ("repeat_action_probability=2", "in [0, 1]"),
            ("max_num_frames_per_episode=0", "at least 1"),
            ("mode=-1", "mode"),
        ] {
            let e = c.clone().apply_overrides(&[bad]).unwrap_err().to_string();
            assert!(e.contains(says), "{bad}: {e}");
        }
        let e = Config::preset("report-run1")
            .unwrap()
            .apply_overrides(&["env_preset=gymnasium", "fire_starts=0", "frameskip=4"])
            .unwrap_err()
            .to_string();
        assert!(e.contains("needs a base env with frameskip 1"), "{e}");
    }

    /// The keys of Rainbow's components: left out of a config at their defaults (so that DQN
    /// configs read and write as before), read back when set, refused when out of range, and
    /// their schedules.
    /// The declaration is the one list: the struct's fields, the table and the help agree,
    /// and the keys a resume cannot change are these (the saved state depends on them).
    #[test]
    fn every_key_is_declared_once_and_the_lists_follow() {
        // A full configuration writes every key, in the declaration's order.
        let mut full = Config::preset("rainbow").unwrap();
        full.apply_overrides(&["rom=x.bin", "rom_md5=00", "frameskip=4", "mode=0"]).unwrap();
        full.apply_overrides(&["difficulty=0", "repeat_action_probability=0"]).unwrap();
        full.apply_overrides(&["max_num_frames_per_episode=9", "optimizer_decay=0.9"]).unwrap();
        full.apply_overrides(&["max_grad_norm=1", "priority_beta_steps=9"]).unwrap();
        full.apply_overrides(&["temperature_steps=9", "exploration_fraction=0.1"]).unwrap();
        let written: Vec<&str> = full
            .to_toml_complete()
            .lines()
            .map(|l| l.split_once(" = ").expect("key = value").0.to_string())
            .map(|k| key(&k).expect("a declared key").name)
            .collect();
        let mut all = keys();
        all.retain(|k| *k != "exploration_steps");
        assert_eq!(written, all);
        assert_eq!(
            fixed_on_resume(),
            [
                "game",
                "env_preset",
                "frameskip",
                "repeat_action_probability",
                "max_num_frames_per_episode",
                "mode",
                "difficulty",
                "fire_starts",
                "buffer_size",
                "optimizer",
                "dueling",
                "network",
                "n_step",
                "prioritized",
                "distributional",
                "atoms",
                "v_min",
                "v_max",
                "noisy",
                "replay_compression",
                "num_envs",
                "seed",
            ]
        );
        let help = keys_help();
        for k in KEYS {
            assert!(help.contains(&format!("\n  {} (", k.name)), "{} not in the help", k.name);
            assert!(!k.summary().is_empty() && !k.summary().contains('\n'), "{}", k.name);
        }
        assert!(help.contains("  optimizer (adam | rmsprop | deepmind_rmsprop; fixed on resume)"));
        assert!(help
            .contains("  learning_rate (a number, positive)\n      The optimizer's learning rate"));
        assert!(help.contains("  max_grad_norm (a number, positive; optional)"), "{help}");
        assert!(help.contains("  n_step (an integer, 1 to 1000; has a default; fixed on resume)"));
        let floats: Vec<&str> = KEYS.iter().filter(|k| k.float).map(|k| k.name).collect();
        assert!(floats.contains(&"v_min") && floats.contains(&"exploration_fraction"));
        assert!(!floats.contains(&"atoms") && !floats.contains(&"seed"));
    }

    /// Each numeric key's declared range is checked with one rule: the bound it crosses, and a
    /// float must be finite; `train --help` shows the ranges.
    #[test]
    fn declared_ranges_are_checked_and_shown() {
        let c = Config::preset("rainbow").unwrap();
        for (bad, says) in [
            ("gamma=1.5", "`gamma` must be in [0, 1], got 1.5"),
            ("learning_rate=0", "`learning_rate` must be positive, got 0"),
            ("learning_rate=inf", "`learning_rate` must be a finite number, got inf"),
            ("priority_alpha=nan", "`priority_alpha` must be a finite number, got NaN"),
            ("optimizer_decay=1", "`optimizer_decay` must be below 1, got 1"),
            ("life_loss_penalty=-1", "`life_loss_penalty` must be 0 or more, got -1"),
            ("threads=65", "`threads` must be at most 64, got 65"),
            ("max_num_frames_per_episode=0", "`max_num_frames_per_episode` must be at least 1"),
            ("priority_beta_steps=0", "`priority_beta_steps` must be at least 1, got 0"),
            ("temperature_end=0", "`temperature_end` must be positive"),
        ] {
            let e = c.clone().apply_overrides(&[bad]).unwrap_err().to_string();
            assert!(e.contains(says), "{bad}: {e}");
        }
        for good in ["gamma=0", "gamma=1", "optimizer_decay=0.999", "threads=64", "n_step=1000"] {
            c.clone().apply_overrides(&[good]).unwrap_or_else(|e| panic!("{good}: {e}"));
        }
        let help = keys_help();
        assert!(help.contains("  batch_size (an integer, 1 to 65536)"), "{help}");
        assert!(help.contains("  gamma (a number, 0 to 1)"), "{help}");
        assert!(help.contains("  optimizer_decay (a number, positive, below 1; optional)"));
        assert!(help.contains("  total_steps (an integer, at least 1)"), "{help}");
        let unranged: Vec<&str> =
            KEYS.iter().filter(|k| k.range.is_none()).map(|k| k.name).collect();
        for k in ["learning_starts", "v_min", "v_max", "seed", "mode", "difficulty"] {
            assert!(unranged.contains(&k), "{k} has a range of its own");
        }
    }

    /// `none` unsets an optional key and puts a defaulted key back at its default; an integer
    /// is read as a float for every float key, set or not.
    #[test]
    fn none_unsets_and_integers_fill_float_keys() {
        let mut c = Config::preset("der").unwrap();
        assert_eq!((c.n_step, c.noisy_sigma0), (20, 0.1));
        c.apply_overrides(&["n_step=none", "noisy_sigma0=none", "max_grad_norm=3"]).unwrap();
        assert_eq!((c.n_step, c.noisy_sigma0, c.max_grad_norm), (1, 0.5, Some(3.0)));
        c.apply_overrides(&["life_loss_penalty=2", "v_max=20", "optimizer_decay=none"]).unwrap();
        assert_eq!((c.life_loss_penalty, c.v_max, c.optimizer_decay), (2.0, 20.0, None));
        let e = c.apply_overrides(&["seed=none"]).unwrap_err().to_string();
        assert!(e.contains("seed"), "a required key has no `none`: {e}");
    }

    /// The `config.toml` of runs made by earlier versions reads back and writes out the same
    /// text: the declaration changed nothing in what a run records.
    #[test]
    fn recorded_configs_write_out_unchanged() {
        let results = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../results");
        let mut seen = 0;
        let mut dirs = vec![results];
        while let Some(dir) = dirs.pop() {
            for entry in std::fs::read_dir(&dir).unwrap() {
                let path = entry.unwrap().path();
                if path.is_dir() {
                    dirs.push(path);
                } else if path.file_name().is_some_and(|n| n == "config.toml") {
                    let text = std::fs::read_to_string(&path).unwrap();
                    let c = Config::from_toml(&text).unwrap();
                    assert_eq!(c.to_toml(), text, "{}", path.display());
                    seen += 1;
                }
            }
        }
        assert!(seen >= 3, "only {seen} recorded configs");
    }

    #[test]
    fn rainbow_keys_default_to_dqn_and_are_checked() {
        let run1 = Config::preset("report-run1").unwrap();
        let text = run1.to_toml();
        for key in
            ["n_step", "prioritized", "priority_alpha", "atoms", "v_min", "noisy", "exploration"]
        {
            assert!(!text.contains(&format!("\n{key} ")), "{key} in\n{text}");
        }
        assert_eq!((run1.n_step, run1.atoms, run1.priority_alpha), (1, 51, 0.5));
        assert_eq!(run1.exploration(), Exploration::Epsilon);
        let mut c = run1.clone();
        c.apply_overrides(&[
            "n_step=3",
            "prioritized=true",
            "priority_alpha=1",
            "priority_beta=0.5",
            "distributional=true",
            "atoms=11",
            "v_min=-1",
            "v_max=2",
            "noisy=true",
            "noisy_sigma0=0.1",
            "replay_compression=lz4",
        ])
        .unwrap();
        assert_eq!(
            (c.priority_alpha, c.v_min, c.replay_compression),
            (1.0, -1.0, ReplayCompression::Lz4)
        );
        assert_eq!(c.exploration(), Exploration::Noisy);
        assert_eq!(c.acting_epsilon(0), 0.0);
        assert_eq!(Config::from_toml(&c.to_toml()).unwrap(), c);
        // β rises from priority_beta at step 0 to 1 at total_steps.
        assert_eq!(c.priority_beta_at(0), 0.5);
        assert_eq!(c.priority_beta_at(c.total_steps / 2), 0.75);
        assert_eq!(c.priority_beta_at(c.total_steps * 2), 1.0);
        c.apply_overrides(&["priority_beta_steps=1000"]).unwrap();
        assert_eq!((c.priority_beta_at(500), c.priority_beta_at(1001)), (0.75, 1.0));
        assert_eq!(Config::from_toml(&c.to_toml()).unwrap(), c);
        // A fixed β (Dopamine's 0.5): its end equal to its start.
        let mut fixed = c.clone();
        fixed.apply_overrides(&["priority_beta_end=0.5"]).unwrap();
        assert_eq!((fixed.priority_beta_at(0), fixed.priority_beta_at(10_000_000)), (0.5, 0.5));
        assert_eq!(Config::from_toml(&fixed.to_toml()).unwrap(), fixed);
        assert!(!c.to_toml().contains("priority_beta_end"), "the default is left out");
        c.apply_overrides(&["priority_beta_steps=none"]).unwrap();
        let w = c.warnings();
        assert!(w.is_empty(), "{w:?}");
        for (bad, says) in [
            ("n_step=0", "`n_step` must be at least 1, got 0"),
            ("n_step=1001", "`n_step` must be at most 1000, got 1001"),
            ("priority_beta=2", "`priority_beta`"),
            ("priority_beta_end=-0.5", "`priority_beta_end`"),
            ("priority_eps=0", "`priority_eps` must be positive"),
            ("atoms=1", "`atoms` must be at least 2, got 1"),
            ("v_max=-5", "v_min < v_max"),
            ("noisy_sigma0=-1", "`noisy_sigma0` must be positive"),
            ("exploration=greedy", "epsilon, boltzmann, noisy"),
            ("replay_compression=zstd", "none, lz4"),
        ] {
            let e = c.clone().apply_overrides(&[bad]).unwrap_err().to_string();
            assert!(e.contains(says), "{bad}: {e}");
        }
        let e = run1.clone().apply_overrides(&["exploration=noisy"]).unwrap_err().to_string();
        assert!(e.contains("set noisy = true"), "{e}");
        let mut mse = c.clone();
        mse.apply_overrides(&["loss=mse", "exploration=epsilon"]).unwrap();
        let w = mse.warnings();
        assert!(w.len() == 2 && w[0].contains("cross-entropy") && w[1].contains("noise"), "{w:?}");
        // Boltzmann: the temperature decays over temperature_steps, or the ε span without it.
        let mut b = run1.clone();
        b.apply_overrides(&["exploration=boltzmann", "temperature_start=2", "temperature_end=0.5"])
            .unwrap();
        assert_eq!(b.acting_epsilon(0), 0.0);
        assert_eq!(
            (b.temperature(0), b.temperature(50_000), b.temperature(100_000)),
            (2.0, 1.25, 0.5)
        );
        b.apply_overrides(&["temperature_steps=10"]).unwrap();
        assert_eq!((b.temperature(5), b.temperature(11)), (1.25, 0.5));
        let e = b.clone().apply_overrides(&["temperature_end=3"]).unwrap_err().to_string();
        assert!(e.contains("must not exceed"), "{e}");
    }

    /// The values the issue and the papers name, as the preset files set them (each file
    /// gives its sources in comments).
    #[test]
    fn rainbow_c51_and_der_presets_have_their_published_values() {
        let r = Config::preset("rainbow").unwrap();
        assert_eq!(
            (r.learning_rate, r.optimizer, r.optimizer_eps),
            (6.25e-5, OptimizerKind::Adam, Some(1.5e-4))
        );
        assert_eq!((r.n_step, r.priority_alpha, r.priority_beta), (3, 0.5, 0.4));
        // 32K and 80K frames at 4 frames per step.
        assert_eq!((r.target_update, r.learning_starts), (8_000, 20_000));
        assert_eq!((r.atoms, r.v_min, r.v_max, r.noisy_sigma0), (51, -10.0, 10.0, 0.5));
        assert!(r.prioritized && r.distributional && r.noisy && r.dueling && r.double_dqn);
        assert_eq!(r.exploration(), Exploration::Noisy);
        let c = Config::preset("c51").unwrap();
        assert!(c.distributional && !c.prioritized && !c.noisy && !c.dueling && c.n_step == 1);
        assert_eq!((c.learning_rate, c.optimizer_eps), (2.5e-4, Some(3.125e-4)));
        let d = Config::preset("der").unwrap();
        assert_eq!(
            (d.total_steps, d.train_frequency, d.n_step, d.target_update),
            (100_000, 1, 20, 2_000)
        );
        assert_eq!(
            (d.learning_rate, d.network, d.learning_starts),
            (1e-4, NetworkKind::DataEfficient, 1_600)
        );
        assert!(d.prioritized && d.distributional && d.noisy && d.dueling && d.double_dqn);
        // The Atari 100k benchmark's environment: no sticky actions, 108K frames per episode.
        let base = d.base_env().unwrap();
        assert_eq!(
            (base.repeat_action_probability, base.max_num_frames_per_episode),
            (0.0, Some(108_000))
        );
        // Dopamine's DER: n = 10, the Nature torso with 512 hidden units, beta fixed at 0.5,
        // and everything else `der`'s.
        let dd = Config::preset("der-dopamine").unwrap();
        assert_eq!((dd.n_step, dd.network), (10, NetworkKind::Nature));
        assert_eq!((dd.priority_beta_at(0), dd.priority_beta_at(dd.total_steps)), (0.5, 0.5));
        let mut same = dd.clone();
        same.apply_overrides(&["n_step=20", "network=data_efficient", "priority_beta=0.4"])
            .unwrap();
        same.priority_beta_end = 1.0;
        assert_eq!(same, d);
        for name in ["rainbow", "c51", "der", "der-dopamine"] {
            assert!(Config::preset(name).unwrap().warnings().is_empty(), "{name}");
        }
    }

    #[test]
    fn epsilon_follows_the_linear_schedule() {
        let c = Config::preset("report-run1").unwrap();
        assert_eq!(c.epsilon(0), 1.0);
        assert!((c.epsilon(50_000) - 0.55).abs() < 1e-12);
        assert_eq!(c.epsilon(100_000), 0.1);
        assert_eq!(c.epsilon(10_000_000), 0.1);
    }
}
