//! Double Dunk: the two teams' BCD scores at $F6 (ours) and $F7; the game is over once a team
//! has 24 and $FE shows $E7 (the end screen). Modes are four yes/no options of a menu.

use super::{Game, ModeControl, ModeUnreachable, Ram, Status, MAX_MODE_PRESSES};
use crate::action::{Action, Input};

#[derive(Debug, Clone)]
pub struct DoubleDunk {
    status: Status,
}

impl Default for DoubleDunk {
    fn default() -> Self {
        DoubleDunk { status: Status::with_lives(0) }
    }
}

impl DoubleDunk {
    /// Moves the menu cursor ($B0) to the next option.
    fn go_down(&mut self, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        let previous = ctl.read_ram(0xb0);
        for _ in 0..MAX_MODE_PRESSES {
            if ctl.read_ram(0xb0) != previous {
                return Ok(());
            }
            ctl.act(Action::Down, self);
            ctl.act(Action::Noop, self);
        }
        if ctl.read_ram(0xb0) != previous {
            Ok(())
        } else {
            Err(ModeUnreachable)
        }
    }

    /// Turns the current option's bit of $80 on (RIGHT) or off (LEFT).
    fn set_option(
        &mut self,
        ctl: &mut dyn ModeControl,
        bit: i32,
        on: bool,
    ) -> Result<(), ModeUnreachable> {
        let action = if on { Action::Right } else { Action::Left };
        for _ in 0..MAX_MODE_PRESSES {
            if ((ctl.read_ram(0x80) & bit) == bit) == on {
                return Ok(());
            }
            ctl.act(action, self);
            ctl.act(Action::Noop, self);
        }
        if ((ctl.read_ram(0x80) & bit) == bit) == on {
            Ok(())
        } else {
            Err(ModeUnreachable)
        }
    }
}

impl Game for DoubleDunk {
    fn id(&self) -> &'static str {
        "double_dunk"
    }
    fn step(&mut self, ram: &mut Ram) {
        let mine = ram.bcd1(0xf6);
        let theirs = ram.bcd1(0xf7);
        let score = mine - theirs;
        self.status.set_score(score);
        let screen = ram.read(0xfe);
        self.status.terminal = (mine >= 24 || theirs >= 24) && screen == 0xe7;
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn starting_actions(&self) -> Vec<Input> {
        vec![Input::Play(Action::UpFire)]
    }
    fn modes(&self) -> Vec<u32> {
        (0..16).collect()
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        ctl.press_select(1, self);
        // The first two menu entries do not matter.
        self.go_down(ctl)?;
        self.go_down(ctl)?;
        // Three-point shots, the 10-second and 3-second rules, fouls.
        self.set_option(ctl, 0x08, mode & 1 != 0)?;
        self.go_down(ctl)?;
        self.set_option(ctl, 0x10, mode & 2 != 0)?;
        self.go_down(ctl)?;
        self.set_option(ctl, 0x04, mode & 4 != 0)?;
        self.go_down(ctl)?;
        self.set_option(ctl, 0x20, mode & 8 != 0)?;
        ctl.soft_reset(self);
        ctl.act(Action::UpFire, self);
        ctl.act(Action::Noop, self);
        Ok(())
    }
}

super::game_state!(DoubleDunk { status });
