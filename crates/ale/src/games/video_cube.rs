//! Video Cube: the reward is each face ($A0 on, nine colour bytes a face) made one colour; the
//! episode ends with all six, or when the timer $DB wraps from 255 to 0 (reward -1).

use super::{Game, ModeControl, ModeUnreachable, Ram, Status, MAX_MODE_PRESSES};
use crate::action::{Action, Input};

const FACE_START: u8 = 0xa0;
const BLOCKS_PER_FACE: u8 = 9;
const FACES: usize = 6;
/// The three game variants ALE offers, as the cartridge's game numbers (less one).
const GAME_NUMBERS: [i32; 3] = [1, 3, 9];
/// RIGHT frames tried before giving up on reaching a cube number.
const MAX_CUBE_FRAMES: usize = 64 * MAX_MODE_PRESSES;

#[derive(Debug, Clone)]
pub struct VideoCube {
    status: Status,
    cube_number: i32,
    face_count: i32,
    /// The timer this frame and the last. ALE never clears it on reset (nor saves it; a saved
    /// state here does, so that a restored game plays on exactly).
    timer: [i32; 2],
}

impl Default for VideoCube {
    fn default() -> Self {
        VideoCube { status: Status::default(), cube_number: 1, face_count: 0, timer: [0, 0] }
    }
}

impl Game for VideoCube {
    fn id(&self) -> &'static str {
        "video_cube"
    }
    fn step(&mut self, ram: &mut Ram) {
        let mut complete = 0;
        let mut address = FACE_START;
        for _ in 0..FACES {
            let first = ram.read(address);
            let mut all_match = true;
            for block in 1..BLOCKS_PER_FACE {
                all_match = ram.read(address.wrapping_add(block)) == first;
                if !all_match {
                    break;
                }
            }
            if all_match {
                complete += 1;
            }
            address = address.wrapping_add(BLOCKS_PER_FACE);
        }
        self.timer[1] = self.timer[0];
        self.timer[0] = ram.read(0xdb);
        let timed_out = self.timer[0] == 0 && self.timer[1] == 255;
        self.status.reward = if timed_out { -1 } else { complete - self.face_count };
        self.face_count = complete;
        self.status.terminal = timed_out || complete == 6;
    }
    fn reset(&mut self) {
        *self = VideoCube { timer: self.timer, ..VideoCube::default() };
    }
    fn is_minimal(&self, _: Action) -> bool {
        true
    }
    fn starting_actions(&self) -> Vec<Input> {
        let mut actions = vec![Input::Play(Action::Noop); 61];
        actions.extend([
            Input::Play(Action::Fire),
            Input::Play(Action::Noop),
            Input::Play(Action::Noop),
        ]);
        actions
    }
    fn modes(&self) -> Vec<u32> {
        // A mode is cube number * 100 + variant; below 100 it is cube 1.
        (0..=50).flat_map(|cube| (0..3).map(move |variant| cube * 100 + variant)).collect()
    }
    fn difficulties(&self) -> Vec<u32> {
        vec![0, 1]
    }
    fn set_mode(&mut self, mode: u32, ctl: &mut dyn ModeControl) -> Result<(), ModeUnreachable> {
        if mode >= 100 {
            self.cube_number = (mode / 100) as i32;
        }
        let required = GAME_NUMBERS[(mode % 100) as usize] - 1;
        let mut tries = 0;
        while ctl.read_ram(0xfb) & 0x1f != required {
            if tries == MAX_MODE_PRESSES {
                return Err(ModeUnreachable);
            }
            tries += 1;
            ctl.press_select(2, self);
        }
        ctl.soft_reset(self);
        let mut frames = 0;
        loop {
            let v = ctl.read_ram(0x9f);
            let cube = (10 * (v >> 4) + (v & 15)) as u8;
            if cube as i32 == self.cube_number {
                break;
            }
            if frames == MAX_CUBE_FRAMES {
                return Err(ModeUnreachable);
            }
            frames += 1;
            ctl.act(Action::Right, self);
        }
        Ok(())
    }
}

// The timer is left out, as ALE's saveState leaves it out.
super::game_state!(VideoCube { cube_number, face_count, status, timer });
