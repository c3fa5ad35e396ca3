//! 3-D Tic-Tac-Toe: a win leaves return address $F310 on the stack ($FE-$FF) with the winner
//! at $E1 ($08 for X, ours); a draw just stops, so a full board ($9A-$D9) also ends the game.

use super::{select_mode, Game, ModeControl, ModeUnreachable, Ram, Status};
use crate::action::Action;

#[derive(Debug, Clone, Default)]
pub struct TicTacToe3d {
    status: Status,
}

impl Game for TicTacToe3d {
    fn id(&self) -> &'static str {
        "tic_tac_toe_3d"
    }
    fn step(&mut self, ram: &mut Ram) {
        self.status.reward = 0;
        let address_lo = ram.read(0xfe);
        let address_hi = ram.read(0xff);
        let winner = ram.read(0xe1);
        if address_hi == 0xf3 && address_lo == 0x10 {
            self.status.reward = if winner == 0x08 { 1 } else { -1 };
            self.status.terminal = true;
        }
        for cell in 0x9a..=0xd9 {
            if ram.read(cell) == 0 {
                return;
            }
        }
        self.status.terminal = true;
    }
    fn is_minimal(&self, a: Action) -> bool {
        matches!(
            a,
            Action::Noop
                | Action::Fire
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
        (0..9).collect()
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 2]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        select_mode(ctl, self, 0x88, mode as i32, 2)
    }
}

super::game_state!(TicTacToe3d { status });
