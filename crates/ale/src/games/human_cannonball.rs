//! Human Cannonball: BCD hits at $B6 and misses at $B7; seven of either ends the game. No lives.
//! Before a game the same two bytes show the game number and the player count.

use super::{Game, ModeControl, ModeUnreachable, Ram, Status, MAX_MODE_PRESSES};
use crate::action::Action;

#[derive(Debug, Clone, Default)]
pub struct HumanCannonball {
    status: Status,
    misses: i32,
}

impl Game for HumanCannonball {
    fn id(&self) -> &'static str {
        "human_cannonball"
    }
    fn step(&mut self, ram: &mut Ram) {
        let score = ram.bcd1(0xb6);
        self.status.set_score(score);
        self.misses = ram.bcd1(0xb7);
        self.status.terminal = score == 7 || self.misses == 7;
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn modes(&self) -> Vec<u32> {
        (0..8).collect()
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        // $B6 shows the game number from 1 and $B7 the player count: ALE wants one player.
        let read = |ctl: &mut dyn ModeControl| {
            let game = ((ctl.read_ram(0xb6) - 1) & 0xff) as u32;
            let players = ctl.read_ram(0xb7);
            (game, players)
        };
        let (mut game, mut players) = read(ctl);
        let mut presses = 0;
        while game != mode || players != 1 {
            if presses == MAX_MODE_PRESSES {
                return Err(ModeUnreachable);
            }
            ctl.press_select(2, self);
            (game, players) = read(ctl);
            presses += 1;
        }
        ctl.soft_reset(self);
        Ok(())
    }
}

super::game_state!(HumanCannonball { status, misses });
