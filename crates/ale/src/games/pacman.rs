//! Pac-Man: six BCD score digits at $CC, $CE, $D0 and the spare lives at $98; the last life
//! is only over once the death animation counter at $E4 reaches $3F.

use super::{Game, ModeControl, ModeUnreachable, Ram, Status, MAX_MODE_PRESSES};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Pacman {
    status: Status,
}

impl Default for Pacman {
    fn default() -> Self {
        Pacman { status: Status::with_lives(4) }
    }
}

impl Game for Pacman {
    fn id(&self) -> &'static str {
        "pacman"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd3(0xcc, 0xce, 0xd0);
        self.status.set_score(score);
        self.status.lives = ram.read(0x98) + 1;
        let animation_counter = ram.read(0xe4);
        self.status.terminal = self.status.lives == 1 && animation_counter == 0x3f;
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(a, Action::Noop | Action::Up | Action::Right | Action::Left | Action::Down)
    }
    fn modes(&self) -> Vec<u32> {
        (0..8).collect()
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        // On the title screen $CC shows the variation plus one, and $E6 the number of players
        // (the variations cycle through one and two players).
        let mut presses = 0;
        loop {
            let current = (ctl.read_ram(0xcc) - 1) as u8 as u32;
            let one_player = ctl.read_ram(0xe6) == 0;
            if current == mode && one_player {
                break;
            }
            if presses == MAX_MODE_PRESSES {
                return Err(ModeUnreachable);
            }
            ctl.press_select(2, self);
            presses += 1;
        }
        ctl.soft_reset(self);
        Ok(())
    }
}

super::game_state!(Pacman { status });
