//! Tutankham: BCD score at $9C/$9A; the low two bits of $9E are the lives, and the game is over
//! when $9E reads 0 unless $81 reads $84 (still playing out the last life).

use super::{press_select_until, Game, ModeControl, ModeUnreachable, Ram};
use crate::action::Action;

#[derive(Debug, Clone)]
pub struct Tutankham {
    reward: i32,
    score: i32,
    terminal: bool,
    lives: i32,
}

impl Tutankham {
    pub fn new() -> Self {
        Tutankham { reward: 0, score: 0, terminal: false, lives: 3 }
    }
}

impl Game for Tutankham {
    fn id(&self) -> &'static str {
        "tutankham"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd2(0x9c, 0x9a);
        self.reward = score - self.score;
        self.score = score;
        let lives_byte = ram.read(0x9e);
        let some_byte = ram.read(0x81);
        self.terminal = lives_byte == 0 && some_byte != 0x84;
        self.lives = lives_byte & 0x3;
    }
    fn reward(&self) -> i32 {
        self.reward
    }
    fn is_terminal(&self) -> bool {
        self.terminal
    }
    fn lives(&self) -> i32 {
        if self.terminal {
            0
        } else {
            self.lives
        }
    }
    fn reset(&mut self) {
        *self = Tutankham::new();
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(
            a,
            Action::Noop
                | Action::Up
                | Action::Right
                | Action::Left
                | Action::Down
                | Action::UpFire
                | Action::RightFire
                | Action::LeftFire
        )
    }
    fn modes(&self) -> Vec<u32> {
        vec![0, 4, 8, 12]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        press_select_until(ctl, self, 0xab, mode as i32, 2)?;
        ctl.soft_reset(self);
        Ok(())
    }
    fn clone_box(&self) -> Box<dyn Game> {
        Box::new(self.clone())
    }
}

atari2600::persist_fields!(Tutankham { reward, score, terminal, lives });
