//! The base environment: ale-py's `AtariEnv` (`ale_py/env.py`) over [`ale::Ale`].

use std::fmt;
use std::str::FromStr;
use std::sync::Arc;

use ale::{Action, Ale, AleError, AleSettings, Palette};
use atari_roms::{Flavour, GameId};

use atari2600::state::{Persist, StateError};

use crate::seeding::{atari_seeds, np_random, Generator, SeedSequence};
use crate::state;
use crate::{Env, EnvError, Episode, Step};

/// A ROM as the environments need it: bytes and MD5, shared by every environment built from
/// it (each seeded reset reloads the ROM, as ale-py's does).
#[derive(Debug, Clone)]
pub struct RomImage {
    inner: Arc<(Vec<u8>, String)>,
}

impl RomImage {
    pub fn new(bytes: Vec<u8>, md5: String) -> RomImage {
        RomImage { inner: Arc::new((bytes, md5)) }
    }

    pub fn bytes(&self) -> &[u8] {
        &self.inner.0
    }

    pub fn md5(&self) -> &str {
        &self.inner.1
    }
}

impl From<&atari_roms::Rom> for RomImage {
    fn from(rom: &atari_roms::Rom) -> RomImage {
        RomImage::new(rom.bytes.clone(), rom.md5.clone())
    }
}

/// ale-py's `obs_type`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ObsType {
    /// `getScreenRGB`: height x 160 x 3.
    Rgb,
    /// `getScreenGrayscale` (ALE's luminance table): height x 160.
    Grayscale,
    /// `getRAM`: 128 bytes.
    Ram,
}

impl FromStr for ObsType {
    type Err = EnvError;
    fn from_str(s: &str) -> Result<ObsType, EnvError> {
        match s {
            "rgb" => Ok(ObsType::Rgb),
            "grayscale" => Ok(ObsType::Grayscale),
            "ram" => Ok(ObsType::Ram),
            _ => Err(EnvError::InvalidSetting {
                setting: "obs_type".into(),
                value: s.into(),
                reason: "expected rgb, grayscale or ram".into(),
            }),
        }
    }
}

impl fmt::Display for ObsType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            ObsType::Rgb => "rgb",
            ObsType::Grayscale => "grayscale",
            ObsType::Ram => "ram",
        })
    }
}

/// ale-py's `frameskip`: a fixed number of frames per step, or a tuple `(low, high)` from which
/// each step draws its count with `self.np_random.integers(low, high)` (`high` excluded), as
/// the `-v0`/`-v4` ids' `(2, 5)` does.
///
/// As text (`--set`, config files) a fixed count is an integer (`4`) and a range is
/// `"low..high"` with `high` excluded, as in Rust and numpy: `"2..5"` draws 2, 3 or 4.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub enum Frameskip {
    Fixed(u32),
    /// `low..high`: uniform over `low` to `high - 1`.
    Uniform {
        low: u32,
        high: u32,
    },
}

impl Frameskip {
    /// The count of a fixed frameskip; `None` for a drawn one.
    pub fn fixed(self) -> Option<u32> {
        match self {
            Frameskip::Fixed(n) => Some(n),
            Frameskip::Uniform { .. } => None,
        }
    }

    /// The largest number of frames one step can play.
    pub fn max(self) -> u32 {
        match self {
            Frameskip::Fixed(n) => n,
            Frameskip::Uniform { high, .. } => high.saturating_sub(1),
        }
    }

    /// The mean number of frames per step.
    pub fn mean(self) -> f64 {
        match self {
            Frameskip::Fixed(n) => f64::from(n),
            Frameskip::Uniform { low, high } => (f64::from(low) + f64::from(high) - 1.0) / 2.0,
        }
    }

    /// What ale-py checks in its constructor: a positive count, or `0 < low < high`.
    pub fn check(self) -> Result<(), &'static str> {
        match self {
            Frameskip::Fixed(0) => Err("frameskip must be positive"),
            Frameskip::Uniform { low: 0, .. } => {
                Err("the lower bound of a stochastic frameskip must be positive")
            }
            Frameskip::Uniform { low, high } if low >= high => Err(
                "the lower bound of a stochastic frameskip must be strictly less than the upper \
                 bound (low..high, high excluded)",
            ),
            _ => Ok(()),
        }
    }
}

impl From<u32> for Frameskip {
    fn from(n: u32) -> Frameskip {
        Frameskip::Fixed(n)
    }
}

/// `4` or `2..5`: the text form, which is also what `{:?}` shows (so that the settings saved
/// in an environment state read as before for a fixed frameskip).
impl fmt::Display for Frameskip {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Frameskip::Fixed(n) => write!(f, "{n}"),
            Frameskip::Uniform { low, high } => write!(f, "{low}..{high}"),
        }
    }
}

impl fmt::Debug for Frameskip {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(self, f)
    }
}

impl FromStr for Frameskip {
    type Err = EnvError;
    fn from_str(s: &str) -> Result<Frameskip, EnvError> {
        let invalid = |reason: &str| EnvError::InvalidSetting {
            setting: "frameskip".into(),
            value: s.into(),
            reason: reason.into(),
        };
        let t = s.trim();
        let skip = match t.split_once("..") {
            None => Frameskip::Fixed(
                t.parse()
                    .map_err(|_| invalid("expected a positive integer or a range low..high"))?,
            ),
            Some((low, high)) => {
                let bound = |b: &str| {
                    b.trim().parse::<u32>().map_err(|_| {
                        invalid("expected a range low..high of positive integers, high excluded")
                    })
                };
                Frameskip::Uniform { low: bound(low)?, high: bound(high)? }
            }
        };
        skip.check().map_err(invalid)?;
        Ok(skip)
    }
}

/// The constructor arguments of ale-py's `AtariEnv` that this crate supports (no continuous
/// actions, sound or rendering).
#[derive(Debug, Clone, PartialEq)]
pub struct AtariConfig {
    /// Frames per step, fixed or drawn at each step; the rewards of the frames are summed, and
    /// all frames are played even when the game ends part-way (ALE then ignores the rest).
    pub frameskip: Frameskip,
    pub repeat_action_probability: f32,
    pub full_action_space: bool,
    /// `None` leaves ALE's default (no limit).
    pub max_num_frames_per_episode: Option<u32>,
    pub mode: Option<u32>,
    pub difficulty: Option<u32>,
    pub obs_type: ObsType,
}

/// The names [`AtariConfig::preset`] knows.
pub const BASE_ENVS: &[&str] = &["v5", "NoFrameskip-v4"];

/// The names [`AtariConfig::set`] knows (ale-py's keyword arguments).
pub const ENV_SETTINGS: &[&str] = &[
    "frameskip",
    "repeat_action_probability",
    "full_action_space",
    "max_num_frames_per_episode",
    "mode",
    "difficulty",
    "obs_type",
];

impl Default for AtariConfig {
    /// ale-py's `AtariEnv` defaults (Machado et al. 2018), without an episode limit.
    fn default() -> Self {
        AtariConfig {
            frameskip: Frameskip::Fixed(4),
            repeat_action_probability: 0.25,
            full_action_space: false,
            max_num_frames_per_episode: None,
            mode: None,
            difficulty: None,
            obs_type: ObsType::Rgb,
        }
    }
}

impl AtariConfig {
    /// `ALE/<Game>-v5` as ale-py registers it: frameskip 4, sticky actions 0.25, the minimal
    /// action set, 108,000 frames (30 minutes) per episode.
    pub fn v5() -> AtariConfig {
        AtariConfig { max_num_frames_per_episode: Some(108_000), ..AtariConfig::default() }
    }

    /// `<Game>NoFrameskip-v4`: one frame per step, no sticky actions, the minimal action set,
    /// and the same 108,000-frame limit.
    pub fn no_frameskip_v4() -> AtariConfig {
        AtariConfig {
            frameskip: Frameskip::Fixed(1),
            repeat_action_probability: 0.0,
            max_num_frames_per_episode: Some(108_000),
            ..AtariConfig::default()
        }
    }

    /// The environment a Gymnasium id names, as ale-py 0.12.1 registers it (gym's for the
    /// `Deterministic` ids, which ale-py no longer registers): every form has the minimal
    /// action set and 108,000 frames per episode;
    ///
    /// | id | frameskip | repeat_action_probability |
    /// |---|---|---|
    /// | `ALE/<Name>-v5` | 4 | 0.25 |
    /// | `<Name>-v0` | drawn from 2..5 at each step | 0.25 |
    /// | `<Name>-v4` | drawn from 2..5 at each step | 0 |
    /// | `<Name>NoFrameskip-v0` | 1 | 0.25 |
    /// | `<Name>NoFrameskip-v4` | 1 | 0 |
    /// | `<Name>Deterministic-v0` | 4 (3 for SpaceInvaders) | 0.25 |
    /// | `<Name>Deterministic-v4` | 4 (3 for SpaceInvaders) | 0 |
    pub fn registered(id: &GameId) -> Option<AtariConfig> {
        let flavour = id.flavour?;
        let deterministic = if id.rom.id == "space_invaders" { 3 } else { 4 };
        let (frameskip, repeat_action_probability) = match flavour {
            Flavour::V5 => (Frameskip::Fixed(4), 0.25),
            Flavour::V0 => (Frameskip::Uniform { low: 2, high: 5 }, 0.25),
            Flavour::V4 => (Frameskip::Uniform { low: 2, high: 5 }, 0.0),
            Flavour::NoFrameskipV0 => (Frameskip::Fixed(1), 0.25),
            Flavour::NoFrameskipV4 => (Frameskip::Fixed(1), 0.0),
            Flavour::DeterministicV0 => (Frameskip::Fixed(deterministic), 0.25),
            Flavour::DeterministicV4 => (Frameskip::Fixed(deterministic), 0.0),
        };
        Some(AtariConfig {
            frameskip,
            repeat_action_probability,
            full_action_space: false,
            max_num_frames_per_episode: Some(108_000),
            ..AtariConfig::default()
        })
    }

    /// One line saying what a Gymnasium id means, e.g. "ALE/MsPacman-v5: ms_pacman, frameskip
    /// 4, sticky actions 0.25, minimal action set, 108,000 frames per episode, as ale-py 0.12.1
    /// registers it"; `None` for an ALE id.
    pub fn describe_id(id: &GameId) -> Option<String> {
        let c = AtariConfig::registered(id)?;
        let frameskip = match c.frameskip {
            Frameskip::Fixed(n) => format!("frameskip {n}"),
            Frameskip::Uniform { low, high } => {
                format!("frameskip drawn from {low} to {} at each step", high - 1)
            }
        };
        let sticky = match c.repeat_action_probability {
            0.0 => "no sticky actions".to_string(),
            p => format!("sticky actions {p}"),
        };
        let actions = if c.full_action_space { "full" } else { "minimal" };
        let limit = c.max_num_frames_per_episode.map_or("no frame limit".into(), |n| {
            format!("{} frames per episode", thousands(u64::from(n)))
        });
        let by = if id.flavour.is_some_and(|f| f.registered_by_ale_py()) {
            format!("as ale-py {} registers it", atari_roms::ALE_PY_VERSION)
        } else {
            "as gym registered it (ale-py no longer does)".to_string()
        };
        Some(format!(
            "{}: {}, {frameskip}, {sticky}, {actions} action set, {limit}, {by}",
            id.canonical(),
            id.rom.id
        ))
    }

    /// Checks `mode` and `difficulty` against the game's lists (the game of the ROM with this
    /// MD5), as ALE's `setMode`/`setDifficulty` would once the game is built, so that a
    /// command can refuse them before it writes anything. A ROM without game rules has only
    /// mode 0 and difficulty 0.
    pub fn check_game(&self, md5: &str) -> Result<(), EnvError> {
        let game = ale::games::for_md5(md5).unwrap_or_else(|| Box::new(ale::games::Unknown));
        let modes = game.modes();
        if let Some(mode) = self.mode.filter(|m| !modes.contains(m)) {
            return Err(AleError::UnknownMode { game: game.id(), mode, available: modes }.into());
        }
        let difficulties = game.difficulties();
        // ALE accepts difficulty 0 for every game (see `Ale::with_game`).
        if let Some(difficulty) = self.difficulty.filter(|d| *d != 0 && !difficulties.contains(d)) {
            let available = difficulties;
            return Err(
                AleError::UnknownDifficulty { game: game.id(), difficulty, available }.into()
            );
        }
        Ok(())
    }

    /// A registered configuration by its suffix: `v5` or `NoFrameskip-v4`.
    pub fn preset(name: &str) -> Result<AtariConfig, EnvError> {
        match name {
            "v5" => Ok(AtariConfig::v5()),
            "NoFrameskip-v4" => Ok(AtariConfig::no_frameskip_v4()),
            _ => Err(EnvError::UnknownPreset { name: name.into(), known: BASE_ENVS.join(", ") }),
        }
    }

    /// Sets one of ale-py's keyword arguments from text, as `gym.make(id, key=value)` would;
    /// `none` clears the optional ones.
    pub fn set(&mut self, key: &str, value: &str) -> Result<(), EnvError> {
        let invalid = |reason: &str| EnvError::InvalidSetting {
            setting: key.into(),
            value: value.into(),
            reason: reason.into(),
        };
        let optional = |v: &str| -> Result<Option<u32>, EnvError> {
            if v == "none" {
                Ok(None)
            } else {
                v.parse().map(Some).map_err(|_| invalid("expected a non-negative integer or none"))
            }
        };
        match key {
            "frameskip" => self.frameskip = value.parse()?,
            "repeat_action_probability" => {
                let p: f32 = value.parse().map_err(|_| invalid("expected a number"))?;
                if !(0.0..=1.0).contains(&p) {
                    return Err(invalid("a probability must be between 0 and 1"));
                }
                self.repeat_action_probability = p;
            }
            "full_action_space" => {
                self.full_action_space =
                    value.parse().map_err(|_| invalid("expected true or false"))?;
            }
            "max_num_frames_per_episode" => self.max_num_frames_per_episode = optional(value)?,
            "mode" => self.mode = optional(value)?,
            "difficulty" => self.difficulty = optional(value)?,
            "obs_type" => self.obs_type = value.parse()?,
            _ => {
                return Err(EnvError::UnknownSetting {
                    name: key.into(),
                    known: ENV_SETTINGS.join(", "),
                })
            }
        }
        Ok(())
    }

    /// Checks what ale-py checks in its constructor.
    fn validate(&self) -> Result<(), EnvError> {
        if let Err(reason) = self.frameskip.check() {
            return Err(EnvError::InvalidSetting {
                setting: "frameskip".into(),
                value: self.frameskip.to_string(),
                reason: reason.into(),
            });
        }
        let p = self.repeat_action_probability;
        if !(0.0..=1.0).contains(&p) {
            return Err(EnvError::InvalidSetting {
                setting: "repeat_action_probability".into(),
                value: p.to_string(),
                reason: "a probability must be between 0 and 1".into(),
            });
        }
        Ok(())
    }

    fn ale_settings(&self, random_seed: u32) -> AleSettings {
        AleSettings {
            random_seed,
            repeat_action_probability: self.repeat_action_probability,
            max_num_frames_per_episode: self.max_num_frames_per_episode.unwrap_or(0),
            mode: self.mode,
            difficulty: self.difficulty.unwrap_or(0),
        }
    }
}

/// What ale-py reports in `info` after every reset and step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Info {
    pub lives: i32,
    pub episode_frame_number: u64,
    pub frame_number: u64,
}

atari2600::persist_fields!(Info { lives, episode_frame_number, frame_number });

impl atari2600::state::Blank for Info {
    fn blank() -> Self {
        Info::default()
    }
}

/// Where the environment is in its episode, to refuse steps ale-py would silently ignore.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    BeforeReset = 0,
    Running = 1,
    Ended = 2,
}

/// ale-py's `AtariEnv`: one game with Gymnasium's `reset`/`step` semantics.
///
/// The observation is produced on demand ([`Env::observation`]), from the screen or RAM as
/// they are after the last reset or step, so wrappers that read the screen themselves (as
/// `AtariPreprocessing` does) or only some frames (as `MaxAndSkip` does) pay for no unused
/// conversion. Since the observation is a pure function of that state, this changes nothing
/// observable.
#[derive(Debug, Clone)]
pub struct AtariEnv {
    rom: RomImage,
    config: AtariConfig,
    ale: Ale,
    action_set: Vec<Action>,
    np_random: Generator,
    shape: Vec<usize>,
    obs: Vec<u8>,
    obs_fresh: bool,
    phase: Phase,
    /// Emulate the next step without drawing its last frame (see `skip_drawing_next_step`).
    skip_drawing: bool,
    /// Keep every emulated frame's screen in `frames` (see [`AtariEnv::record_frames`]).
    recording: bool,
    /// Screens recorded since the last [`AtariEnv::drain_frames`], one after another.
    frames: Vec<u8>,
}

impl AtariEnv {
    /// `AtariEnv(game, **config)`: loads the ROM with fresh entropy, as ale-py does; call
    /// `reset(Some(seed))` for a reproducible episode.
    pub fn new(rom: &RomImage, config: AtariConfig) -> Result<AtariEnv, EnvError> {
        config.validate()?;
        let (np_seed, ale_seed) = atari_seeds(&SeedSequence::from_entropy());
        let ale = Ale::new(rom.bytes(), rom.md5(), config.ale_settings(ale_seed))?;
        let action_set = if config.full_action_space {
            ale.legal_action_set()
        } else {
            ale.minimal_action_set()
        };
        let height = ale.screen_height();
        let width = ale.screen().len() / height;
        let shape = match config.obs_type {
            ObsType::Rgb => vec![height, width, 3],
            ObsType::Grayscale => vec![height, width],
            ObsType::Ram => vec![ale.ram().len()],
        };
        let len = shape.iter().product();
        Ok(AtariEnv {
            rom: rom.clone(),
            config,
            ale,
            action_set,
            np_random: np_random(np_seed as u128),
            shape,
            obs: vec![0; len],
            obs_fresh: false,
            phase: Phase::BeforeReset,
            skip_drawing: false,
            recording: false,
            frames: Vec::new(),
        })
    }

    pub fn config(&self) -> &AtariConfig {
        &self.config
    }

    pub fn ale(&self) -> &Ale {
        &self.ale
    }

    /// The action set the action indices point into (minimal or full).
    pub fn action_set(&self) -> &[Action] {
        &self.action_set
    }

    /// `get_action_meanings()`.
    pub fn action_meanings(&self) -> Vec<&'static str> {
        self.action_set.iter().map(|a| a.name()).collect()
    }

    /// The env's own generator (`env.unwrapped.np_random`), which no-op resets draw from.
    pub fn np_random(&mut self) -> &mut Generator {
        &mut self.np_random
    }

    /// The screen of the last frame (colour register values), exact even when that frame was
    /// emulated without drawing (it is drawn now, which only a wrong drawing hint causes).
    pub fn screen(&mut self) -> &[u8] {
        self.ale.screen_exact()
    }

    /// [`AtariEnv::screen`] with the palette that turns it into colours.
    pub fn screen_and_palette(&mut self) -> (&[u8], &Palette) {
        self.ale.screen_exact_and_palette()
    }

    /// Starts or stops recording the screen of every emulated frame: the one a reset ends
    /// on and each frame of each step, skipped or not, as a video of the real game at 60 fps
    /// needs (Gymnasium's `RecordVideo` renders once per step; the frames in between are what
    /// makes the game's own motion visible). While recording, every frame is drawn, whatever
    /// the drawing hints say; results are the same either way. The screens wait in a buffer
    /// until [`AtariEnv::drain_frames`], which reuses its memory, so a long recording
    /// allocates only while the buffer grows to the most frames between two drains.
    pub fn record_frames(&mut self, on: bool) {
        self.recording = on;
        if !on {
            self.frames.clear();
        }
    }

    pub fn is_recording(&self) -> bool {
        self.recording
    }

    /// Frames recorded since the last drain.
    pub fn recorded_frames(&self) -> usize {
        self.frames.len() / self.ale.screen().len()
    }

    /// Hands each recorded screen (colour register values, `160 x height`) in order to `f`
    /// with the palette that turns it into colours, then empties the buffer; the first error
    /// stops and is returned (the buffer is emptied all the same).
    pub fn drain_frames<E>(
        &mut self,
        mut f: impl FnMut(&[u8], &Palette) -> Result<(), E>,
    ) -> Result<(), E> {
        let len = self.ale.screen().len();
        let palette = self.ale.palette();
        let result = self.frames.chunks_exact(len).try_for_each(|screen| f(screen, palette));
        self.frames.clear();
        result
    }

    pub fn info(&self) -> Info {
        Info {
            lives: self.ale.lives(),
            episode_frame_number: self.ale.episode_frame_number(),
            frame_number: self.ale.frame_number(),
        }
    }

    /// `seed_game(seed)` + `load_game()`: new seeds for `np_random` and ALE, and a fresh
    /// `loadROM` (which itself resets the game once).
    fn seed_and_load(&mut self, seed: u64) -> Result<(), EnvError> {
        let (np_seed, ale_seed) = atari_seeds(&SeedSequence::new(seed as u128));
        self.np_random = np_random(np_seed as u128);
        self.ale = Ale::new(self.rom.bytes(), self.rom.md5(), self.config.ale_settings(ale_seed))?;
        Ok(())
    }
}

impl Env for AtariEnv {
    fn obs_shape(&self) -> &[usize] {
        &self.shape
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<(), EnvError> {
        if let Some(seed) = seed {
            self.seed_and_load(seed)?;
        }
        // The first observation comes from the reset's last frame.
        self.skip_drawing = false;
        self.ale.set_drawing(true);
        self.ale.reset_game()?;
        if self.recording {
            self.frames.extend_from_slice(self.ale.screen_exact());
        }
        self.obs_fresh = false;
        self.phase = Phase::Running;
        Ok(())
    }

    fn step(&mut self, action: usize) -> Result<Step, EnvError> {
        match self.phase {
            Phase::BeforeReset => return Err(EnvError::StepBeforeReset),
            Phase::Ended => return Err(EnvError::StepAfterEnd),
            Phase::Running => {}
        }
        let count = self.action_set.len();
        let &a = self.action_set.get(action).ok_or(EnvError::ActionOutOfRange { action, count })?;
        // ale-py's step: `frameskip = self.np_random.integers(*self._frameskip)` for a tuple,
        // drawn from the env's own generator (the one no-op resets draw from) at every step.
        let frameskip = match self.config.frameskip {
            Frameskip::Fixed(n) => n,
            Frameskip::Uniform { low, high } => {
                self.np_random.integers(i64::from(low), i64::from(high))? as u32
            }
        };
        // Only the last frame of a step can be observed: the others are not drawn (unless
        // they are recorded).
        let draw_last = !std::mem::take(&mut self.skip_drawing);
        let mut reward = 0.0;
        for k in 1..=frameskip {
            self.ale.set_drawing(self.recording || (draw_last && k == frameskip));
            let before = self.ale.frame_number();
            reward += self.ale.act(a, 1.0) as f64;
            // Once the game is over, ALE ignores the step's remaining frames.
            if self.recording && self.ale.frame_number() != before {
                self.frames.extend_from_slice(self.ale.screen());
            }
        }
        let terminated = self.ale.is_game_terminal();
        let truncated = self.ale.is_truncated();
        if terminated || truncated {
            self.phase = Phase::Ended;
        }
        self.obs_fresh = false;
        Ok(Step { reward, terminated, truncated })
    }

    fn observation(&mut self) -> &[u8] {
        if !self.obs_fresh {
            match self.config.obs_type {
                ObsType::Rgb => {
                    let (screen, palette) = self.ale.screen_exact_and_palette();
                    palette.rgb_into(screen, &mut self.obs)
                }
                ObsType::Grayscale => {
                    let (screen, palette) = self.ale.screen_exact_and_palette();
                    palette.gray_into(screen, &mut self.obs)
                }
                ObsType::Ram => self.obs.copy_from_slice(self.ale.ram()),
            }
            self.obs_fresh = true;
        }
        &self.obs
    }

    fn atari(&self) -> &AtariEnv {
        self
    }

    fn atari_mut(&mut self) -> &mut AtariEnv {
        self
    }

    fn episode(&self) -> Option<Episode> {
        None
    }

    fn save_state(&self, out: &mut Vec<u8>) {
        state::save_tag(out, "AtariEnv");
        // The settings are checked on load: the emulator's state is only meaningful under
        // the settings (frame skip, sticky actions, mode) it was saved with.
        format!("{:?}", self.config).save(out);
        self.ale.save_state().save(out);
        self.np_random.save(out);
        (self.phase as u8).save(out);
        self.skip_drawing.save(out);
    }

    fn load_state(&mut self, input: &mut &[u8]) -> Result<(), EnvError> {
        state::load_tag(input, "AtariEnv")?;
        let mut config = String::new();
        config.load(input)?;
        let ours = format!("{:?}", self.config);
        if config != ours {
            return Err(EnvError::StateMismatch { expected: ours, found: config });
        }
        let mut ale = Vec::<u8>::new();
        ale.load(input)?;
        self.ale.load_state(&ale).map_err(|e| match e {
            StateError::WrongRom { found, expected } => EnvError::StateMismatch {
                expected: format!("the ROM with MD5 {expected}"),
                found: format!("a state of the ROM with MD5 {found}"),
            },
            e => e.into(),
        })?;
        self.np_random.load(input)?;
        let mut phase = 0u8;
        phase.load(input)?;
        self.phase = match phase {
            0 => Phase::BeforeReset,
            1 => Phase::Running,
            2 => Phase::Ended,
            _ => return Err(StateError::Invalid("unknown episode phase").into()),
        };
        self.skip_drawing.load(input)?;
        self.obs_fresh = false;
        Ok(())
    }

    fn skip_drawing_next_step(&mut self) {
        self.skip_drawing = true;
    }
}

/// `1234567` as `1,234,567`.
fn thousands(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}
