//! Ms. Pac-Man: six-digit BCD score at $F8/$F9/$FA; spare lives in the low bits of $FB. The
//! game is over with no spare lives once the death animation timer at $A7 reads $53.

use super::{Game, ModeControl, ModeUnreachable, Ram, Status, MAX_MODE_PRESSES};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct MsPacman {
    status: Status,
}

impl Default for MsPacman {
    fn default() -> Self {
        MsPacman { status: Status::with_lives(3) }
    }
}

impl Game for MsPacman {
    fn id(&self) -> &'static str {
        "ms_pacman"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0xf8, 0xf9, 0xfa);
        self.status.set_score(score);
        let lives_byte = ram.read(0xfb) & 0xf;
        let death_timer = ram.read(0xa7);
        self.status.terminal = lives_byte == 0 && death_timer == 0x53;
        self.status.lives = (lives_byte & 0x7) + 1;
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(
            a,
            Action::Noop
                | Action::Up
                | Action::Right
                | Action::Left
                | Action::Down
                | Action::UpRight
                | Action::UpLeft
                | Action::DownRight
                | Action::DownLeft
        )
    }
    fn modes(&self) -> Vec<u32> {
        (0..4).collect()
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        // $99 is the game number and $A1 the variation; mode 0 is game 1 in variation 1, the
        // others are games 1-3 in variation 0.
        let (want_game, want_variation) = if mode == 0 { (1, 1) } else { (mode as i32, 0) };
        let read = |ctl: &mut dyn ModeControl| (ctl.read_ram(0x99), ctl.read_ram(0xa1));
        let (mut game, mut variation) = read(ctl);
        let mut presses = 0;
        while game != want_game || variation != want_variation {
            if presses == MAX_MODE_PRESSES {
                return Err(ModeUnreachable);
            }
            ctl.press_select(10, self);
            (game, variation) = read(ctl);
            presses += 1;
        }
        ctl.soft_reset(self);
        Ok(())
    }
}

super::game_state!(MsPacman { status });
