//! The file to copy for a new game (this one is compiled only with the tests, so that it keeps
//! compiling): rename `Template`, then write what ALE's `src/ale/games/supported/<Game>.cpp`
//! does, and nothing else. Everything not written here follows ALE's `RomSettings` defaults
//! (see `Game`): reward, terminal and lives read from the status (one life while the game
//! goes on, unless `Status::with_lives` says otherwise), a reset back to `Default`, all 18
//! actions legal, one mode and one difficulty. Then add the file to `mod.rs` (its `mod` line
//! and its `GAMES` entry with the ROM's MD5), record its trace with `tools/ale_traces.py --games
//! crates/ale/tests/games <id>`: the build makes each trace there a test named after it.
//!
//! The first line of the file says where the game keeps its score, lives and end in RAM.

use super::{select_mode, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Template {
    /// Reward, score, game over and lives: the fields every game has.
    status: Status,
    /// A field of the game's own, when ALE's class keeps one (most keep none).
    started: bool,
}

impl Default for Template {
    /// The state at power-on: ALE's constructor and `reset()`.
    fn default() -> Self {
        Template { status: Status::with_lives(3), started: false }
    }
}

impl Game for Template {
    fn id(&self) -> &'static str {
        "template"
    }
    /// ALE's `step`: read the frame's score, lives and end from RAM.
    fn step(&mut self, ram: &mut Ram) {
        self.status.set_score(ram.bcd2(0x81, 0x80));
        let lives = ram.read(0x82);
        self.started |= lives == 3;
        self.status.lives = lives;
        self.status.terminal = self.started && lives == 0;
    }
    /// ALE's `getMinimalActionSet`.
    fn is_minimal(&self, a: Action) -> bool {
        matches!(a, Action::Noop | Action::Fire | Action::Right | Action::Left)
    }
    /// ALE's `getAvailableModes` and `getAvailableDifficulties`, when the game has more than one.
    fn modes(&self) -> Vec<u32> {
        vec![0, 1]
    }
    /// ALE's `setMode`: most games press SELECT until a RAM byte holds the mode.
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        select_mode(ctl, self, 0x83, mode as i32, 1)
    }
}

// Every field, in order: what a saved state holds.
super::game_state!(Template { status, started });

#[cfg(test)]
mod tests {
    use super::super::GameBase;
    use super::*;

    #[test]
    fn the_template_follows_ales_defaults() {
        let mut game = Template::default();
        assert_eq!((game.reward(), game.is_terminal(), game.lives()), (0, false, 3));
        assert!(game.is_legal(Action::DownLeftFire) && game.starting_actions().is_empty());
        assert_eq!(game.difficulties(), vec![0]);
        game.status = Status { reward: 5, score: 50, terminal: true, lives: 0 };
        game.started = true;
        let copy = game.clone_box();
        assert_eq!((copy.reward(), copy.is_terminal(), copy.lives()), (5, true, 0));
        game.reset();
        assert_eq!((game.status, game.started), (Status::with_lives(3), false));
        let mut saved = Vec::new();
        atari2600::state::Persist::save(copy.as_ref(), &mut saved);
        atari2600::state::Persist::load(&mut game, &mut saved.as_slice()).unwrap();
        assert_eq!((game.status.score, game.started), (50, true));
    }
}
