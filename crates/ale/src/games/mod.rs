//! Per-game settings, as ALE's `RomSettings` define them: how to read the score, the lives and
//! the end of the game from RAM, which actions make up the minimal set, and the game modes.
//!
//! Each game is one file, transcribed from the RAM addresses and rules of ALE 0.12.1's
//! `src/ale/games/supported/<Game>.cpp`; the behaviour, not the code, is what is shared. A
//! game file holds only what is its own: how its frame is read ([`Game::step`] into its
//! [`Status`] and its own fields), its action set and modes, and whatever it overrides of the
//! defaults here, which follow ALE's `RomSettings` (reward, terminal and lives read from the
//! status, reset to the power-on state, no modes). `template.rs` is the file to copy for a new
//! game.

/// Declares a game's saved fields, in order (the shared [`Status`] is the field `status`), and
/// what follows from them: saving and loading its state, reading its status, cloning it and
/// resetting it to its `Default` (the state at power-on).
macro_rules! game_state {
    ($t:ident { $($f:ident),* $(,)? }) => {
        atari2600::persist_fields!($t { $($f),* });
        impl $crate::games::GameBase for $t {
            fn status(&self) -> &$crate::games::Status {
                &self.status
            }
            fn clone_box(&self) -> Box<dyn $crate::games::Game> {
                Box::new(self.clone())
            }
            fn power_on(&mut self) {
                *self = Self::default();
            }
        }
    };
}
use game_state;

mod adventure;
mod air_raid;
mod alien;
mod amidar;
mod assault;
mod asterix;
mod asteroids;
mod atlantis;
mod atlantis2;
mod backgammon;
mod bank_heist;
mod basic_math;
mod battle_zone;
mod beam_rider;
mod berzerk;
mod blackjack;
mod bowling;
mod boxing;
mod breakout;
mod carnival;
mod casino;
mod centipede;
mod chopper_command;
mod crazy_climber;
mod crossbow;
mod darkchambers;
mod defender;
mod demon_attack;
mod donkey_kong;
mod double_dunk;
mod earthworld;
mod elevator_action;
mod enduro;
mod entombed;
mod et;
mod fishing_derby;
mod flag_capture;
mod freeway;
mod frogger;
mod frostbite;
mod galaxian;
mod gopher;
mod gravitar;
mod hangman;
mod haunted_house;
mod hero;
mod human_cannonball;
mod ice_hockey;
mod jamesbond;
mod journey_escape;
mod kaboom;
mod kangaroo;
mod keystone_kapers;
mod king_kong;
mod klax;
mod koolaid;
mod krull;
mod kung_fu_master;
mod laser_gates;
mod lost_luggage;
mod mario_bros;
mod miniature_golf;
mod montezuma_revenge;
mod mr_do;
mod ms_pacman;
mod name_this_game;
mod othello;
mod pacman;
mod phoenix;
mod pitfall;
mod pitfall2;
mod pong;
mod pooyan;
mod private_eye;
mod qbert;
mod riverraid;
mod road_runner;
mod robotank;
mod seaquest;
mod sir_lancelot;
mod skiing;
mod solaris;
mod space_invaders;
mod space_war;
mod star_gunner;
mod superman;
mod surround;
#[cfg(test)]
mod template;
mod tennis;
mod tetris;
mod tic_tac_toe_3d;
mod time_pilot;
mod trondead;
mod turmoil;
mod tutankham;
mod unknown;
mod up_n_down;
mod venture;
mod video_checkers;
mod video_chess;
mod video_cube;
mod video_pinball;
mod wizard_of_wor;
mod word_zapper;
mod yars_revenge;
mod zaxxon;

use atari2600::bus::SystemBus;

use crate::action::{Action, Input};

pub use unknown::Unknown;

/// RAM as ALE's `readRam` sees it: through the bus, so each read also sets the data bus.
pub struct Ram<'a>(pub(crate) &'a mut SystemBus);

impl Ram<'_> {
    /// Reads `0x80 + (offset & 0x7f)`.
    pub fn read(&mut self, offset: u8) -> i32 {
        self.0.read_ram(offset as usize) as i32
    }

    /// ALE's `readMappedRam`: any address of the 6507's map (cartridge RAM, TIA, RIOT), read
    /// through the bus with a real read's side effects, as ALE does.
    pub fn read_mapped(&mut self, addr: u16) -> i32 {
        use atari2600::cpu::Bus;
        self.0.peek(addr) as i32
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

/// What a game's `set_mode` may do to the console, as ALE's `StellaEnvironmentWrapper` lets
/// `RomSettings::setMode` do it. The game passes itself to every call that emulates frames,
/// because ALE steps the game's settings during those frames too (a soft reset inside
/// `setMode` can change the score or lives the game has seen).
pub trait ModeControl {
    /// ALE's `readRam`.
    fn read_ram(&mut self, offset: u8) -> i32;
    /// ALE's `readMappedRam`: any address, read through the bus (cartridge RAM included).
    fn read_mapped(&mut self, addr: u16) -> i32;
    /// `pressSelect(frames)`: SELECT held for `frames` frames (the game is not stepped), then
    /// one no-op frame (it is).
    fn press_select(&mut self, frames: usize, game: &mut dyn Game);
    /// `softReset`: RESET held for four frames.
    fn soft_reset(&mut self, game: &mut dyn Game);
    /// `act(action, PLAYER_B_NOOP)`: one frame of player A's action, with ALE's sticky-action
    /// draw, counted as an episode frame.
    fn act(&mut self, action: Action, game: &mut dyn Game) -> i32;
    /// `getEnvironmentRNG().next()`: a draw from the sticky-action generator.
    fn rng_next(&mut self) -> u32;
}

/// Why a mode could not be set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("the game never reached the mode after {MAX_MODE_PRESSES} SELECT presses")]
pub struct ModeUnreachable;

/// SELECT presses tried before giving up on reaching a mode (ALE would loop forever).
pub const MAX_MODE_PRESSES: usize = 256;

/// The most common `setMode`: SELECT pressed until RAM at `offset` reads `value`, then a soft
/// reset ([`press_select_until`], then [`ModeControl::soft_reset`]).
pub fn select_mode(
    ctl: &mut dyn ModeControl,
    game: &mut dyn Game,
    offset: u8,
    value: i32,
    frames: usize,
) -> Result<(), ModeUnreachable> {
    press_select_until(ctl, game, offset, value, frames)?;
    ctl.soft_reset(game);
    Ok(())
}

/// Presses SELECT (`frames` frames a press) until RAM at `offset` reads `value`. Does not
/// soft-reset; the caller does, as ALE's games do.
pub fn press_select_until(
    ctl: &mut dyn ModeControl,
    game: &mut dyn Game,
    offset: u8,
    value: i32,
    frames: usize,
) -> Result<(), ModeUnreachable> {
    for _ in 0..MAX_MODE_PRESSES {
        if ctl.read_ram(offset) == value {
            return Ok(());
        }
        ctl.press_select(frames, game);
    }
    if ctl.read_ram(offset) == value {
        Ok(())
    } else {
        Err(ModeUnreachable)
    }
}

/// What ALE's `RomSettings` keep for every game: the reward of the last frame, the score it
/// was computed from, whether the game is over, and the lives it reports while it is not.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Status {
    pub reward: i32,
    pub score: i32,
    pub terminal: bool,
    pub lives: i32,
}

impl Default for Status {
    /// No reward, score 0, not over, and ALE's default of one life (`lives()` is
    /// `isTerminal() ? 0 : 1` for a game that does not count them).
    fn default() -> Self {
        Status::with_lives(1)
    }
}

impl Status {
    /// The status at power-on of a game that starts with `lives` lives.
    pub const fn with_lives(lives: i32) -> Self {
        Status { reward: 0, score: 0, terminal: false, lives }
    }

    /// The same, for a game whose score does not start at 0 (Pitfall's 2,000 points).
    pub const fn scoring_from(self, score: i32) -> Self {
        Status { score, ..self }
    }

    /// A frame's score: the reward is its change since the last frame's.
    pub fn set_score(&mut self, score: i32) {
        self.reward = score - self.score;
        self.score = score;
    }
}

atari2600::persist_fields!(Status { reward, score, terminal, lives });

/// What every game has from its fields, written for it by `game_state!`.
pub trait GameBase {
    /// The shared part of its state.
    fn status(&self) -> &Status;
    fn clone_box(&self) -> Box<dyn Game>;
    /// Back to the state at power-on (the game's `Default`).
    fn power_on(&mut self);
}

/// The game-specific part of ALE (`RomSettings`); the defaults are ALE's.
/// `Persist` saves the game's own state (score, lives, ...) with the emulator's.
pub trait Game: GameBase + atari2600::state::Persist + Send + Sync + std::fmt::Debug {
    /// ALE's ROM id, e.g. `breakout`.
    fn id(&self) -> &'static str;
    /// Reads the frame's outcome from RAM (ALE calls this after every emulated frame).
    fn step(&mut self, ram: &mut Ram);
    /// Reward of the last frame.
    fn reward(&self) -> i32 {
        self.status().reward
    }
    fn is_terminal(&self) -> bool {
        self.status().terminal
    }
    /// ALE's `lives()`: none once the game is over, else the status's (for a game that does not
    /// count lives, ALE's default of 1, or the 0 its `RomSettings` report).
    fn lives(&self) -> i32 {
        let status = self.status();
        if status.terminal {
            0
        } else {
            status.lives
        }
    }
    /// Forgets the score and terminal state (start of an episode): by default, everything.
    fn reset(&mut self) {
        self.power_on();
    }
    fn is_minimal(&self, action: Action) -> bool;
    /// `isLegal`: actions a game forbids are played as NOOP (ALE's default allows all).
    fn is_legal(&self, _action: Action) -> bool {
        true
    }
    /// What ALE plays after each reset, one frame each: joystick actions (FIRE to start
    /// Enduro) or the RESET switch (Sir Lancelot, Keystone Kapers).
    fn starting_actions(&self) -> Vec<Input> {
        Vec::new()
    }
    /// Available modes; the first is the default.
    fn modes(&self) -> Vec<u32> {
        vec![0]
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0]
    }
    /// ALE's `setMode`, called at every reset with a mode from [`Game::modes`] (the default
    /// one included), between the two soft resets. The default does nothing, as ALE's; most
    /// games call [`select_mode`].
    fn set_mode(&mut self, _mode: u32, _ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        Ok(())
    }
    /// The paddles' upper resistance, for the games whose `modifyEnvironmentSettings` widens
    /// ALE's range (Backgammon, Blackjack): ALE applies it when the ROM is loaded, moving the
    /// paddles' starting point too.
    fn paddle_max(&self) -> Option<i32> {
        None
    }
}

impl Clone for Box<dyn Game> {
    fn clone(&self) -> Self {
        self.clone_box()
    }
}

/// A game whose rules are implemented: its ALE id, the MD5 of the ROM ALE registers it for,
/// and how to make its settings.
pub struct GameEntry {
    pub id: &'static str,
    pub md5: &'static str,
    pub new: fn() -> Box<dyn Game>,
}

macro_rules! entry {
    ($id:literal, $md5:literal, $ty:ty) => {
        GameEntry { id: $id, md5: $md5, new: || Box::new(<$ty>::default()) }
    };
}

/// Every game whose rules are implemented, sorted by id. Each entry makes its own game's
/// settings; a test checks that the settings it makes name the entry's id.
pub const GAMES: &[GameEntry] = &[
    entry!("adventure", "4b27f5397c442d25f0c418ccdacf1926", adventure::Adventure),
    entry!("air_raid", "35be55426c1fec32dfb503b4f0651572", air_raid::AirRaid),
    entry!("alien", "f1a0a23e6464d954e3a9579c4ccd01c8", alien::Alien),
    entry!("amidar", "acb7750b4d0c4bd34969802a7deb2990", amidar::Amidar),
    entry!("assault", "de78b3a064d374390ac0710f95edde92", assault::Assault),
    entry!("asterix", "89a68746eff7f266bbf08de2483abe55", asterix::Asterix),
    entry!("asteroids", "ccbd36746ed4525821a8083b0d6d2c2c", asteroids::Asteroids),
    entry!("atlantis", "9ad36e699ef6f45d9eb6c4cf90475c9f", atlantis::Atlantis),
    entry!("atlantis2", "826481f6fc53ea47c9f272f7050eedf7", atlantis2::Atlantis2),
    entry!("backgammon", "8556b42aa05f94bc29ff39c39b11bff4", backgammon::Backgammon),
    entry!("bank_heist", "00ce0bdd43aed84a983bef38fe7f5ee3", bank_heist::BankHeist),
    entry!("basic_math", "819aeeb9a2e11deb54e6de334f843894", basic_math::BasicMath),
    entry!("battle_zone", "41f252a66c6301f1e8ab3612c19bc5d4", battle_zone::BattleZone),
    entry!("beam_rider", "79ab4123a83dc11d468fb2108ea09e2e", beam_rider::BeamRider),
    entry!("berzerk", "136f75c4dd02c29283752b7e5799f978", berzerk::Berzerk),
    entry!("blackjack", "0a981c03204ac2b278ba392674682560", blackjack::Blackjack),
    entry!("bowling", "c9b7afad3bfd922e006a6bfc1d4f3fe7", bowling::Bowling),
    entry!("boxing", "c3ef5c4653212088eda54dc91d787870", boxing::Boxing),
    entry!("breakout", "f34f08e5eb96e500e851a80be3277a56", breakout::Breakout),
    entry!("carnival", "028024fb8e5e5f18ea586652f9799c96", carnival::Carnival),
    entry!("casino", "b816296311019ab69a21cb9e9e235d12", casino::Casino),
    entry!("centipede", "91c2098e88a6b13f977af8c003e0bca5", centipede::Centipede),
    entry!("chopper_command", "c1cb228470a87beb5f36e90ac745da26", chopper_command::ChopperCommand),
    entry!("crazy_climber", "55ef7b65066428367844342ed59f956c", crazy_climber::CrazyClimber),
    entry!("crossbow", "8cd26dcf249456fe4aeb8db42d49df74", crossbow::Crossbow),
    entry!("darkchambers", "106855474c69d08c8ffa308d47337269", darkchambers::DarkChambers),
    entry!("defender", "0f643c34e40e3f1daafd9c524d3ffe64", defender::Defender),
    entry!("demon_attack", "f0e0addc07971561ab80d9abe1b8d333", demon_attack::DemonAttack),
    entry!("donkey_kong", "36b20c427975760cb9cf4a47e41369e4", donkey_kong::DonkeyKong),
    entry!("double_dunk", "368d88a6c071caba60b4f778615aae94", double_dunk::DoubleDunk),
    entry!("earthworld", "5aea9974b975a6a844e6df10d2b861c4", earthworld::Earthworld),
    entry!("elevator_action", "71f8bacfbdca019113f3f0801849057e", elevator_action::ElevatorAction),
    entry!("enduro", "94b92a882f6dbaa6993a46e2dcc58402", enduro::Enduro),
    entry!("entombed", "6b683be69f92958abe0e2a9945157ad5", entombed::Entombed),
    entry!("et", "615a3bf251a38eb6638cdc7ffbde5480", et::Et),
    entry!("fishing_derby", "b8865f05676e64f3bec72b9defdacfa7", fishing_derby::FishingDerby),
    entry!("flag_capture", "30512e0e83903fc05541d2f6a6a62654", flag_capture::FlagCapture),
    entry!("freeway", "8e0ab801b1705a740b476b7f588c6d16", freeway::Freeway),
    entry!("frogger", "081e2c114c9c20b61acf25fc95c71bf4", frogger::Frogger),
    entry!("frostbite", "4ca73eb959299471788f0b685c3ba0b5", frostbite::Frostbite),
    entry!("galaxian", "211774f4c5739042618be8ff67351177", galaxian::Galaxian),
    entry!("gopher", "c16c79aad6272baffb8aae9a7fff0864", gopher::Gopher),
    entry!("gravitar", "8ac18076d01a6b63acf6e2cab4968940", gravitar::Gravitar),
    entry!("hangman", "f16c709df0a6c52f47ff52b9d95b7d8d", hangman::Hangman),
    entry!("haunted_house", "f0a6e99f5875891246c3dbecbf2d2cea", haunted_house::HauntedHouse),
    entry!("hero", "fca4a5be1251927027f2c24774a02160", hero::Hero),
    entry!(
        "human_cannonball",
        "7972e5101fa548b952d852db24ad6060",
        human_cannonball::HumanCannonball
    ),
    entry!("ice_hockey", "a4c08c4994eb9d24fb78be1793e82e26", ice_hockey::IceHockey),
    entry!("jamesbond", "e51030251e440cffaab1ac63438b44ae", jamesbond::JamesBond),
    entry!("journey_escape", "718ae62c70af4e5fd8e932fee216948a", journey_escape::JourneyEscape),
    entry!("kaboom", "5428cdfada281c569c74c7308c7f2c26", kaboom::Kaboom),
    entry!("kangaroo", "4326edb70ff20d0ee5ba58fa5cb09d60", kangaroo::Kangaroo),
    entry!("keystone_kapers", "6c1f3f2e359dbf55df462ccbcdd2f6bf", keystone_kapers::KeystoneKapers),
    entry!("king_kong", "0dd4c69b5f9a7ae96a7a08329496779a", king_kong::KingKong),
    entry!("klax", "eed9eaf1a0b6a2b9bc4c8032cb43e3fb", klax::Klax),
    entry!("koolaid", "534e23210dd1993c828d944c6ac4d9fb", koolaid::Koolaid),
    entry!("krull", "4baada22435320d185c95b7dd2bcdb24", krull::Krull),
    entry!("kung_fu_master", "5b92a93b23523ff16e2789b820e2a4c5", kung_fu_master::KungFuMaster),
    entry!("laser_gates", "8e4cd60d93fcde8065c1a2b972a26377", laser_gates::LaserGates),
    entry!("lost_luggage", "2d76c5d1aad506442b9e9fb67765e051", lost_luggage::LostLuggage),
    entry!("mario_bros", "e908611d99890733be31733a979c62d8", mario_bros::MarioBros),
    entry!("miniature_golf", "df62a658496ac98a3aa4a6ee5719c251", miniature_golf::MiniatureGolf),
    entry!(
        "montezuma_revenge",
        "3347a6dd59049b15a38394aa2dafa585",
        montezuma_revenge::MontezumaRevenge
    ),
    entry!("mr_do", "aa7bb54d2c189a31bb1fa20099e42859", mr_do::MrDo),
    entry!("ms_pacman", "87e79cd41ce136fd4f72cc6e2c161bee", ms_pacman::MsPacman),
    entry!("name_this_game", "36306070f0c90a72461551a7a4f3a209", name_this_game::NameThisGame),
    entry!("othello", "113cd09c9771ac278544b7e90efe7df2", othello::Othello),
    entry!("pacman", "fc2233fc116faef0d3c31541717ca2db", pacman::Pacman),
    entry!("phoenix", "7e52a95074a66640fcfde124fffd491a", phoenix::Phoenix),
    entry!("pitfall", "3e90cf23106f2e08b2781e41299de556", pitfall::Pitfall),
    entry!("pitfall2", "6d842c96d5a01967be9680080dd5be54", pitfall2::Pitfall2),
    entry!("pong", "60e0ea3cbe0913d39803477945e9e5ec", pong::Pong),
    entry!("pooyan", "4799a40b6e889370b7ee55c17ba65141", pooyan::Pooyan),
    entry!("private_eye", "ef3a4f64b6494ba770862768caf04b86", private_eye::PrivateEye),
    entry!("qbert", "484b0076816a104875e00467d431c2d2", qbert::QBert),
    entry!("riverraid", "393948436d1f4cc3192410bb918f9724", riverraid::RiverRaid),
    entry!("road_runner", "ce5cc62608be2cd3ed8abd844efb8919", road_runner::RoadRunner),
    entry!("robotank", "4f618c2429138e0280969193ed6c107e", robotank::RoboTank),
    entry!("seaquest", "240bfbac5163af4df5ae713985386f92", seaquest::Seaquest),
    entry!("sir_lancelot", "dd0cbe5351551a538414fb9e37fc56e8", sir_lancelot::SirLancelot),
    entry!("skiing", "b76fbadc8ffb1f83e2ca08b6fb4d6c9f", skiing::Skiing),
    entry!("solaris", "e72eb8d4410152bdcb69e7fba327b420", solaris::Solaris),
    entry!("space_invaders", "72ffbef6504b75e69ee1045af9075f66", space_invaders::SpaceInvaders),
    entry!("space_war", "b702641d698c60bcdc922dbd8c9dd49c", space_war::SpaceWar),
    entry!("star_gunner", "a3c1c70024d7aabb41381adbfb6d3b25", star_gunner::StarGunner),
    entry!("superman", "a9531c763077464307086ec9a1fd057d", superman::Superman),
    entry!("surround", "4d7517ae69f95cfbc053be01312b7dba", surround::Surround),
    entry!("tennis", "42cdd6a9e42a3639e190722b8ea3fc51", tennis::Tennis),
    entry!("tetris", "b0e1ee07fbc73493eac5651a52f90f00", tetris::Tetris),
    entry!("tic_tac_toe_3d", "0db4f4150fecf77e4ce72ca4d04c052f", tic_tac_toe_3d::TicTacToe3d),
    entry!("time_pilot", "fc2104dd2dadf9a6176c1c1c8f87ced9", time_pilot::TimePilot),
    entry!("trondead", "fb27afe896e7c928089307b32e5642ee", trondead::Trondead),
    entry!("turmoil", "7a5463545dfb2dcfdafa6074b2f2c15e", turmoil::Turmoil),
    entry!("tutankham", "085322bae40d904f53bdcc56df0593fc", tutankham::Tutankham),
    entry!("up_n_down", "a499d720e7ee35c62424de882a3351b6", up_n_down::UpNDown),
    entry!("venture", "3e899eba0ca8cd2972da1ae5479b4f0d", venture::Venture),
    entry!("video_checkers", "539d26b6e9df0da8e7465f0f5ad863b7", video_checkers::VideoCheckers),
    entry!("video_chess", "f0b7db930ca0e548c41a97160b9f6275", video_chess::VideoChess),
    entry!("video_cube", "3f540a30fdee0b20aed7288e4a5ea528", video_cube::VideoCube),
    entry!("video_pinball", "107cc025334211e6d29da0b6be46aec7", video_pinball::VideoPinball),
    entry!("wizard_of_wor", "7e8aa18bc9502eb57daaf5e7c1e94da7", wizard_of_wor::WizardOfWor),
    entry!("word_zapper", "ec3beb6d8b5689e867bafb5d5f507491", word_zapper::WordZapper),
    entry!("yars_revenge", "c5930d0e8cdae3e037349bfa08e871be", yars_revenge::YarsRevenge),
    entry!("zaxxon", "eea0da9b987d661264cce69a7c13c3bd", zaxxon::Zaxxon),
];

/// The settings for a ROM, by MD5; `None` if the game is not supported here.
pub fn for_md5(md5: &str) -> Option<Box<dyn Game>> {
    GAMES.iter().find(|g| g.md5 == md5).map(|g| (g.new)())
}

/// The settings for an ALE id; `None` if the game is not supported here.
pub fn for_id(id: &str) -> Option<Box<dyn Game>> {
    GAMES.iter().find(|g| g.id == id).map(|g| (g.new)())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_entry_makes_its_own_game() {
        for pair in GAMES.windows(2) {
            assert!(
                pair[0].id < pair[1].id,
                "GAMES must be sorted: {} then {}",
                pair[0].id,
                pair[1].id
            );
        }
        for g in GAMES {
            let game = (g.new)();
            assert_eq!(game.id(), g.id, "the entry for {} makes {}'s settings", g.id, game.id());
            assert!(!game.modes().is_empty() && !game.difficulties().is_empty(), "{}", g.id);
            assert_eq!(for_md5(g.md5).map(|x| x.id()), Some(g.id));
            assert_eq!(g.md5.len(), 32, "{}", g.id);
        }
    }

    #[test]
    fn every_entry_is_an_ale_rom() {
        for g in GAMES {
            let rom = atari_roms::SUPPORTED.iter().find(|r| r.id == g.id);
            assert_eq!(
                rom.map(|r| r.md5),
                Some(g.md5),
                "{} is not in ALE 0.12.1's ROM table with this MD5",
                g.id
            );
        }
    }
}
