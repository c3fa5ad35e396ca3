//! ALE's game layer over the emulator: what `ale_py.ALEInterface` does on top of Stella.
//!
//! [`Ale`] reproduces ALE 0.12.1's `ALEInterface` + `StellaEnvironment`: loading a ROM, the
//! reset procedure (console reset, 60 no-op frames, RESET held for 4 frames, the game's mode
//! and starting actions), `act` with sticky actions drawn from `std::mt19937` exactly as ALE
//! draws them, paddle control for paddle games, per-episode frame limits, rewards, lives and
//! game over read from RAM by the game's settings, and complete save states.

pub mod action;
pub mod bench;
pub mod games;
pub mod trace;

use atari2600::bus::SystemBus;
use atari2600::state::{Persist, StateError};
use atari2600::{CartError, Console, Mt19937};

pub use action::{Action, ALL_ACTIONS};
pub use atari2600::Palette;
pub use games::Game;

use games::{ModeControl, Ram};

/// ALE's paddle resistance range and step per frame (`ale_state.hpp`).
pub const PADDLE_MIN: i32 = 27_450;
pub const PADDLE_MAX: i32 = 790_196;
pub const PADDLE_DELTA: i32 = 23_000;

/// Frames of RESET held by ALE's soft reset.
const SOFT_RESET_FRAMES: usize = 4;
/// No-op frames ALE runs after the console reset.
const RESET_NOOP_FRAMES: usize = 60;
use games::MAX_MODE_PRESSES;

/// The ALE settings a user can choose (`ALEInterface::setInt`/`setFloat`).
#[derive(Debug, Clone, PartialEq)]
pub struct AleSettings {
    /// Seed of the sticky-action RNG (`random_seed`).
    pub random_seed: u32,
    /// Probability of repeating the previous action at each frame (`repeat_action_probability`).
    pub repeat_action_probability: f32,
    /// Episode length limit in frames; 0 for none (`max_num_frames_per_episode`).
    pub max_num_frames_per_episode: u32,
    /// Game mode; `None` for the game's default.
    pub mode: Option<u32>,
    /// Difficulty switches (bit 0 left, bit 1 right; 0 = both B).
    pub difficulty: u32,
}

impl Default for AleSettings {
    /// ALE's own defaults, except `random_seed`, which ALE takes from the clock when unset.
    fn default() -> Self {
        AleSettings {
            random_seed: 0,
            repeat_action_probability: 0.25,
            max_num_frames_per_episode: 0,
            mode: None,
            difficulty: 0,
        }
    }
}

/// Why a game cannot be started.
#[derive(Debug, thiserror::Error)]
pub enum AleError {
    #[error(transparent)]
    Cartridge(#[from] CartError),
    #[error("{game} has no mode {mode}; its modes are {}", .available.iter().map(u32::to_string).collect::<Vec<_>>().join(", "))]
    UnknownMode { game: &'static str, mode: u32, available: Vec<u32> },
    #[error("{game} has no difficulty {difficulty}; its difficulties are {}", .available.iter().map(u32::to_string).collect::<Vec<_>>().join(", "))]
    UnknownDifficulty { game: &'static str, difficulty: u32, available: Vec<u32> },
    #[error("{game} never reached mode {mode} after {MAX_MODE_PRESSES} SELECT presses")]
    ModeUnreachable { game: &'static str, mode: u32 },
}

/// A complete snapshot: emulator, game settings, sticky-action state and counters.
#[derive(Debug, Clone)]
pub struct AleState {
    console: Console,
    game: Box<dyn Game>,
    rng: Mt19937,
    dynamic: Dynamic,
}

/// The parts of the environment that change while playing.
#[derive(Debug, Clone, PartialEq, Default)]
struct Dynamic {
    player_a: Action,
    player_b: Action,
    paddle_a_strength: f32,
    paddle_b_strength: f32,
    left_paddle: i32,
    right_paddle: i32,
    frame_number: u64,
    episode_frame_number: u64,
}

atari2600::persist_fields!(Dynamic {
    player_a,
    player_b,
    paddle_a_strength,
    paddle_b_strength,
    left_paddle,
    right_paddle,
    frame_number,
    episode_frame_number,
});

impl atari2600::state::Persist for Action {
    fn save(&self, out: &mut Vec<u8>) {
        self.id().save(out);
    }
    fn load(&mut self, input: &mut &[u8]) -> Result<(), StateError> {
        let mut id = 0u8;
        id.load(input)?;
        *self = Action::from_id(id).ok_or(StateError::Invalid("unknown action"))?;
        Ok(())
    }
}

/// What ALE sets on the console for one frame, player A's and player B's part.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Command {
    Play(Action, f32),
    Reset,
}

/// One loaded game, with ALE's semantics.
#[derive(Debug, Clone)]
pub struct Ale {
    console: Console,
    game: Box<dyn Game>,
    rng: Mt19937,
    settings: AleSettings,
    mode: u32,
    uses_paddles: bool,
    /// The paddles' upper resistance: ALE's `PADDLE_MAX`, unless the game widens it.
    paddle_max: i32,
    d: Dynamic,
    palette: Palette,
}

impl Ale {
    /// `loadROM`: builds the console and runs ALE's reset. `md5` must be the ROM's MD5; a ROM
    /// without settings here runs with [`games::Unknown`] (no reward, never over).
    ///
    /// As in ale-py, `settings.mode` and `settings.difficulty` are set after the ROM is
    /// loaded: the difficulty applies from the next frame, the mode from the next
    /// [`Ale::reset_game`].
    pub fn new(rom: &[u8], md5: &str, settings: AleSettings) -> Result<Ale, AleError> {
        let game = games::for_md5(md5).unwrap_or_else(|| Box::new(games::Unknown));
        Ale::with_game(rom, md5, game, settings)
    }

    pub fn with_game(
        rom: &[u8],
        md5: &str,
        game: Box<dyn Game>,
        settings: AleSettings,
    ) -> Result<Ale, AleError> {
        let modes = game.modes();
        let default_mode = modes[0];
        let mode = settings.mode.unwrap_or(default_mode);
        if !modes.contains(&mode) {
            return Err(AleError::UnknownMode { game: game.id(), mode, available: modes });
        }
        let difficulties = game.difficulties();
        // ALE starts every game at difficulty 0 (both switches B) without checking it against
        // the game's list (Backgammon lists only 3); only a difficulty set later is checked.
        if settings.difficulty != 0 && !difficulties.contains(&settings.difficulty) {
            return Err(AleError::UnknownDifficulty {
                game: game.id(),
                difficulty: settings.difficulty,
                available: difficulties,
            });
        }
        let console = Console::new(rom, md5)?;
        let uses_paddles = console.properties().uses_paddles();
        let palette = if console.is_pal() { Palette::pal() } else { Palette::ntsc() };
        let paddle_max = game.paddle_max().unwrap_or(PADDLE_MAX);
        let default_paddle = (PADDLE_MIN + paddle_max) / 2;
        // ALE's loadROM resets in the default mode with both difficulty switches on B; ale-py
        // then sets the mode and difficulty, which apply from the next reset_game.
        let requested_difficulty = settings.difficulty;
        let mut ale = Ale {
            console,
            game,
            rng: Mt19937::new(settings.random_seed),
            mode: default_mode,
            uses_paddles,
            paddle_max,
            d: Dynamic {
                player_a: Action::Noop,
                player_b: Action::Noop,
                paddle_a_strength: 0.0,
                paddle_b_strength: 0.0,
                left_paddle: default_paddle,
                right_paddle: default_paddle,
                frame_number: 0,
                episode_frame_number: 0,
            },
            settings: AleSettings { difficulty: 0, ..settings },
            palette,
        };
        if ale.uses_paddles {
            ale.reset_paddles();
        }
        ale.reset_game()?;
        ale.mode = mode;
        ale.settings.mode = Some(mode);
        ale.settings.difficulty = requested_difficulty;
        Ok(ale)
    }

    pub fn settings(&self) -> &AleSettings {
        &self.settings
    }

    pub fn game(&self) -> &dyn Game {
        self.game.as_ref()
    }

    pub fn console(&self) -> &Console {
        &self.console
    }

    pub fn palette(&self) -> &Palette {
        &self.palette
    }

    /// `reset_game`: ALE's reset procedure.
    pub fn reset_game(&mut self) -> Result<(), AleError> {
        self.d.episode_frame_number = 0;
        if self.uses_paddles {
            self.reset_paddles();
        }
        self.console.system_reset();
        self.emulate(
            Command::Play(Action::Noop, 1.0),
            Command::Play(Action::Noop, 1.0),
            RESET_NOOP_FRAMES,
        );
        self.soft_reset();
        self.game.reset();
        self.select_mode()?;
        self.soft_reset();
        for input in self.game.starting_actions() {
            let a = match input {
                action::Input::Play(a) => Command::Play(a, 1.0),
                action::Input::Reset => Command::Reset,
            };
            self.emulate(a, Command::Play(Action::Noop, 1.0), 1);
        }
        Ok(())
    }

    /// One `act`: applies `action` to player A for one frame (with the sticky-action draw) and
    /// returns the frame's reward. Does nothing once the game is over or truncated.
    pub fn act(&mut self, action: Action, paddle_strength: f32) -> i32 {
        self.act_stepping(action, paddle_strength, None)
    }

    /// [`Ale::act`], stepping `game` instead of `self.game` when given (a game's `set_mode`
    /// acts through [`ModeControl::act`] while it is out of `self`).
    fn act_stepping(
        &mut self,
        action: Action,
        paddle_strength: f32,
        mut game: Option<&mut dyn Game>,
    ) -> i32 {
        let p = self.settings.repeat_action_probability as f64;
        if self.rng.next_f64() >= p {
            self.d.player_a = action;
            self.d.paddle_a_strength = paddle_strength;
        }
        if self.rng.next_f64() >= p {
            self.d.player_b = Action::Noop;
            self.d.paddle_b_strength = 0.0;
        }
        let truncated = self.is_truncated();
        let rules: &dyn Game = game.as_deref().unwrap_or(self.game.as_ref());
        if rules.is_terminal() || truncated {
            return 0;
        }
        // ALE's noopIllegalActions: a forbidden action is played as NOOP.
        let legal = |a: Action| if rules.is_legal(a) { a } else { Action::Noop };
        let (a, b) = (legal(self.d.player_a), legal(self.d.player_b));
        let (sa, sb) = (self.d.paddle_a_strength, self.d.paddle_b_strength);
        let stepped = game.as_mut().map(|g| &mut **g as &mut dyn Game);
        self.emulate_stepping(Command::Play(a, sa), Command::Play(b, sb), 1, stepped);
        self.d.frame_number += 1;
        self.d.episode_frame_number += 1;
        game.map_or_else(|| self.game.reward(), |g| g.reward())
    }

    /// Game over or truncated (`game_over(with_truncation=True)`).
    pub fn is_terminal(&self) -> bool {
        self.is_game_terminal() || self.is_truncated()
    }

    /// The game itself says it is over (`game_over(with_truncation=False)`).
    pub fn is_game_terminal(&self) -> bool {
        self.game.is_terminal()
    }

    /// The episode reached `max_num_frames_per_episode`.
    pub fn is_truncated(&self) -> bool {
        let max = self.settings.max_num_frames_per_episode as u64;
        max > 0 && self.d.episode_frame_number >= max
    }

    pub fn lives(&self) -> i32 {
        self.game.lives()
    }

    /// The action player A is really applying: the last requested one, unless sticky actions
    /// kept the one before.
    pub fn applied_action(&self) -> Action {
        self.d.player_a
    }

    pub fn episode_frame_number(&self) -> u64 {
        self.d.episode_frame_number
    }

    pub fn frame_number(&self) -> u64 {
        self.d.frame_number
    }

    pub fn ram(&self) -> &[u8; 128] {
        self.console.ram()
    }

    /// The screen as colour register values, 160 wide. Exact when the last frame was drawn
    /// (always, unless [`Ale::set_drawing`] turned drawing off); see [`Ale::screen_exact`].
    pub fn screen(&self) -> &[u8] {
        self.console.screen()
    }

    /// The screen of the last frame, drawn now if it was emulated without drawing (after
    /// which [`Ale::screen`] is exact too, until the next frame).
    pub fn screen_exact(&mut self) -> &[u8] {
        self.console.screen_exact()
    }

    /// [`Ale::screen_exact`] with the palette to read it with.
    pub fn screen_exact_and_palette(&mut self) -> (&[u8], &Palette) {
        (self.console.screen_exact(), &self.palette)
    }

    /// Whether the frames emulated from now on are drawn. Frame-skipping callers that only
    /// look at some frames turn drawing off for the others: emulation (RAM, collisions,
    /// rewards) is unchanged, and the screens they do look at stay exact.
    pub fn set_drawing(&mut self, draw: bool) {
        self.console.set_drawing(draw);
    }

    /// Whether the last frame was drawn, so that [`Ale::screen`] shows it.
    pub fn frame_drawn(&self) -> bool {
        self.console.frame_drawn()
    }

    pub fn screen_height(&self) -> usize {
        self.console.screen().len() / atari2600::SCREEN_WIDTH
    }

    /// The minimal action set, in ALE's id order.
    pub fn minimal_action_set(&self) -> Vec<Action> {
        let game = &self.game;
        ALL_ACTIONS.iter().copied().filter(|&a| game.is_minimal(a) && game.is_legal(a)).collect()
    }

    /// The legal action set, in ALE's id order (all 18 actions, except in the games that
    /// forbid some, as Skiing forbids FIRE).
    pub fn legal_action_set(&self) -> Vec<Action> {
        ALL_ACTIONS.iter().copied().filter(|&a| self.game.is_legal(a)).collect()
    }

    pub fn mode(&self) -> u32 {
        self.mode
    }

    /// `cloneState(include_rng=true)`.
    pub fn clone_state(&self) -> AleState {
        AleState {
            console: self.console.clone(),
            game: self.game.clone(),
            rng: self.rng.clone(),
            dynamic: self.d.clone(),
        }
    }

    /// The complete state (emulator, game settings, sticky-action RNG, counters, mode and
    /// difficulty) as bytes, for resuming exactly later. The ROM is not included.
    pub fn save_state(&self) -> Vec<u8> {
        let mut out = Vec::new();
        self.console.save_state().save(&mut out);
        self.game.save(&mut out);
        self.rng.save(&mut out);
        self.d.save(&mut out);
        self.mode.save(&mut out);
        self.settings.difficulty.save(&mut out);
        out
    }

    /// Restores a state written by [`Ale::save_state`] for the same ROM and settings.
    pub fn load_state(&mut self, mut bytes: &[u8]) -> Result<(), StateError> {
        let mut console = Vec::<u8>::new();
        console.load(&mut bytes)?;
        self.console.load_state(&console)?;
        self.game.load(&mut bytes)?;
        self.rng.load(&mut bytes)?;
        self.d.load(&mut bytes)?;
        self.mode.load(&mut bytes)?;
        self.settings.difficulty.load(&mut bytes)?;
        if !bytes.is_empty() {
            return Err(StateError::TrailingBytes(bytes.len()));
        }
        Ok(())
    }

    /// `restoreState`.
    pub fn restore_state(&mut self, state: &AleState) {
        self.console = state.console.clone();
        self.game = state.game.clone();
        self.rng = state.rng.clone();
        self.d = state.dynamic.clone();
    }

    // ------------------------------------------------------------ ALE internals

    fn reset_paddles(&mut self) {
        let default = (PADDLE_MIN + self.paddle_max) / 2;
        self.set_paddles(default, default);
    }

    fn set_paddles(&mut self, left: i32, right: i32) {
        self.d.left_paddle = left;
        self.d.right_paddle = right;
        let input = self.console.input_mut();
        input.paddle_resistance[0] = left;
        input.paddle_resistance[1] = right;
    }

    /// ALE's `resetKeys`: every button released, difficulty switches set from the setting.
    fn reset_keys(&mut self) {
        let difficulty = self.settings.difficulty;
        let input = self.console.input_mut();
        input.reset = false;
        input.select = false;
        for s in input.sticks.iter_mut() {
            *s = Default::default();
        }
        input.paddle_fire[0] = false;
        input.paddle_fire[1] = false;
        input.left_difficulty_a = difficulty & 1 != 0;
        input.left_difficulty_b = difficulty & 1 == 0;
        input.right_difficulty_a = difficulty & 2 != 0;
        input.right_difficulty_b = difficulty & 2 == 0;
    }

    /// `applyActionPaddles`: player A's horizontal direction turns paddle 0, player B's paddle 1.
    fn apply_paddles(&mut self, a: Command, b: Command) {
        self.reset_keys();
        let delta = |c: Command| match c {
            // ALE computes these in single precision (`fabs` of a float).
            Command::Play(act, strength) if act.right() => {
                (-(PADDLE_DELTA as f32) * strength.abs()) as i32
            }
            Command::Play(act, strength) if act.left() => {
                (PADDLE_DELTA as f32 * strength.abs()) as i32
            }
            _ => 0,
        };
        let max = self.paddle_max;
        let clamp = |v: i32| v.clamp(PADDLE_MIN, max);
        let left = clamp(self.d.left_paddle + delta(a));
        let right = clamp(self.d.right_paddle + delta(b));
        self.set_paddles(left, right);
        let input = self.console.input_mut();
        if a == Command::Reset || b == Command::Reset {
            input.reset = true;
        }
        if let Command::Play(act, _) = a {
            input.paddle_fire[0] |= act.fire();
        }
        if let Command::Play(act, _) = b {
            input.paddle_fire[1] |= act.fire();
        }
    }

    /// `applyActionJoysticks`.
    fn apply_joysticks(&mut self, a: Command, b: Command) {
        self.reset_keys();
        let input = self.console.input_mut();
        for (i, c) in [a, b].into_iter().enumerate() {
            match c {
                Command::Reset => input.reset = true,
                Command::Play(act, _) => {
                    let s = &mut input.sticks[i];
                    s.up = act.up();
                    s.down = act.down();
                    s.left = act.left();
                    s.right = act.right();
                    s.fire = act.fire();
                }
            }
        }
    }

    /// `emulate`: `frames` frames with these inputs, the game's settings stepped after each,
    /// then ALE's screen and RAM copies (which leave RAM[$FF] on the data bus).
    fn emulate(&mut self, a: Command, b: Command, frames: usize) {
        self.emulate_stepping(a, b, frames, None);
    }

    /// [`Ale::emulate`], stepping `game` instead of `self.game` when given (while a game's
    /// `set_mode` runs, it is out of `self`).
    fn emulate_stepping(
        &mut self,
        a: Command,
        b: Command,
        frames: usize,
        mut game: Option<&mut dyn Game>,
    ) {
        if !self.uses_paddles {
            self.apply_joysticks(a, b);
        }
        for _ in 0..frames {
            if self.uses_paddles {
                self.apply_paddles(a, b);
            }
            self.console.run_frame();
            let ram = &mut Ram(&mut self.console.bus);
            match game.as_deref_mut() {
                Some(g) => g.step(ram),
                None => self.game.step(ram),
            }
        }
        self.process_ram();
    }

    fn process_ram(&mut self) {
        let bus: &mut SystemBus = &mut self.console.bus;
        bus.read_ram(0x7f);
    }

    /// `softReset`: RESET held for four frames.
    fn soft_reset(&mut self) {
        self.soft_reset_stepping(None);
    }

    fn soft_reset_stepping(&mut self, game: Option<&mut dyn Game>) {
        self.emulate_stepping(
            Command::Reset,
            Command::Play(Action::Noop, 1.0),
            SOFT_RESET_FRAMES,
            game,
        );
        self.d.player_a = Action::Noop;
        self.d.player_b = Action::Noop;
    }

    /// The game's `setMode`, run with the game taken out of `self` so that it can drive the
    /// console while the frames it causes step it.
    fn select_mode(&mut self) -> Result<(), AleError> {
        let mut game = std::mem::replace(&mut self.game, Box::new(games::Unknown));
        let result = game.set_mode(self.mode, self);
        self.game = game;
        result.map_err(|_| AleError::ModeUnreachable { game: self.game.id(), mode: self.mode })
    }
}

impl ModeControl for Ale {
    fn read_ram(&mut self, offset: u8) -> i32 {
        Ram(&mut self.console.bus).read(offset)
    }

    fn read_mapped(&mut self, addr: u16) -> i32 {
        Ram(&mut self.console.bus).read_mapped(addr)
    }

    fn press_select(&mut self, frames: usize, game: &mut dyn Game) {
        self.reset_keys();
        self.console.input_mut().select = true;
        for _ in 0..frames {
            self.console.run_frame();
        }
        self.process_ram();
        let noop = Command::Play(Action::Noop, 1.0);
        self.emulate_stepping(noop, noop, 1, Some(game));
        self.d.frame_number += 1;
        self.d.episode_frame_number += 1;
    }

    fn soft_reset(&mut self, game: &mut dyn Game) {
        self.soft_reset_stepping(Some(game));
    }

    fn act(&mut self, action: Action, game: &mut dyn Game) -> i32 {
        self.act_stepping(action, 1.0, Some(game))
    }

    fn rng_next(&mut self) -> u32 {
        self.rng.next_u32()
    }
}
