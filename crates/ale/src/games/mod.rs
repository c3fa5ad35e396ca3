//! Per-game settings, as ALE's `RomSettings` define them: how to read the score, the lives and
//! the end of the game from RAM, which actions make up the minimal set, and the game modes.
//!
//! Each game is one file, transcribed from the RAM addresses and rules of ALE 0.12.1's
//! `src/ale/games/supported/<Game>.cpp`; the behaviour, not the code, is what is shared.

mod beam_rider;
mod breakout;
mod enduro;
mod pong;
mod qbert;
mod seaquest;
mod space_invaders;
mod unknown;

use atari2600::bus::SystemBus;

use crate::action::Action;

pub use unknown::Unknown;

/// RAM as ALE's `readRam` sees it: through the bus, so each read also sets the data bus.
pub struct Ram<'a>(pub(crate) &'a mut SystemBus);

impl Ram<'_> {
    /// Reads `0x80 + (offset & 0x7f)`.
    pub fn read(&mut self, offset: u8) -> i32 {
        self.0.read_ram(offset as usize) as i32
    }

    /// Two BCD digits at `offset`.
    pub fn bcd1(&mut self, offset: u8) -> i32 {
        let v = self.read(offset);
        10 * (v >> 4) + (v & 15)
    }

    /// `getDecimalScore(lower, higher)`: four BCD digits.
    pub fn bcd2(&mut self, lower: u8, higher: u8) -> i32 {
        let lo = self.bcd1(lower);
        let hi = self.read(higher);
        lo + 1000 * (hi >> 4) + 100 * (hi & 15)
    }

    /// `getDecimalScore(lower, middle, higher)`: six BCD digits.
    pub fn bcd3(&mut self, lower: u8, middle: u8, higher: u8) -> i32 {
        let low = self.bcd2(lower, middle);
        let hi = self.read(higher);
        low + 100_000 * (hi >> 4) + 10_000 * (hi & 15)
    }
}

/// How a game's mode is chosen: press SELECT until a RAM byte shows the wanted mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ModeSelect {
    pub ram: u8,
    /// Frames SELECT is held per press (ALE's `pressSelect(n)`).
    pub frames_per_press: usize,
}

/// The game-specific part of ALE.
/// `Persist` saves the game's own state (score, lives, ...) with the emulator's.
pub trait Game: atari2600::state::Persist + Send + Sync + std::fmt::Debug {
    /// ALE's ROM id, e.g. `breakout`.
    fn id(&self) -> &'static str;
    /// Reads the frame's outcome from RAM (ALE calls this after every emulated frame).
    fn step(&mut self, ram: &mut Ram);
    /// Reward of the last frame.
    fn reward(&self) -> i32;
    fn is_terminal(&self) -> bool;
    fn lives(&self) -> i32;
    /// Forgets the score and terminal state (start of an episode).
    fn reset(&mut self);
    fn is_minimal(&self, action: Action) -> bool;
    /// Actions ALE plays after each reset (e.g. FIRE to start Enduro).
    fn starting_actions(&self) -> &'static [Action] {
        &[]
    }
    /// Available modes; the first is the default.
    fn modes(&self) -> Vec<u32> {
        vec![0]
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0]
    }
    /// How to select a mode; `None` when the game has only its default mode.
    fn mode_select(&self) -> Option<ModeSelect> {
        None
    }
    fn clone_box(&self) -> Box<dyn Game>;
}

impl Clone for Box<dyn Game> {
    fn clone(&self) -> Self {
        self.clone_box()
    }
}

/// ROM ids and MD5s of the games whose settings are implemented.
pub const GAMES: &[(&str, &str)] = &[
    ("beam_rider", "79ab4123a83dc11d468fb2108ea09e2e"),
    ("breakout", "f34f08e5eb96e500e851a80be3277a56"),
    ("enduro", "94b92a882f6dbaa6993a46e2dcc58402"),
    ("pong", "60e0ea3cbe0913d39803477945e9e5ec"),
    ("qbert", "484b0076816a104875e00467d431c2d2"),
    ("seaquest", "240bfbac5163af4df5ae713985386f92"),
    ("space_invaders", "72ffbef6504b75e69ee1045af9075f66"),
];

/// The settings for a ROM, by MD5; `None` if the game is not supported here.
pub fn for_md5(md5: &str) -> Option<Box<dyn Game>> {
    let id = GAMES.iter().find(|(_, m)| *m == md5)?.0;
    Some(match id {
        "beam_rider" => Box::new(beam_rider::BeamRider::new()),
        "breakout" => Box::new(breakout::Breakout::new()),
        "enduro" => Box::new(enduro::Enduro::new()),
        "pong" => Box::new(pong::Pong::new()),
        "qbert" => Box::new(qbert::QBert::new()),
        "seaquest" => Box::new(seaquest::Seaquest::new()),
        _ => Box::new(space_invaders::SpaceInvaders::new()),
    })
}
