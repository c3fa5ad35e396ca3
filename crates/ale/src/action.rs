//! ALE's action ids: the 18 joystick actions of player A, and RESET.

/// One of ALE's 18 player-A actions (`PLAYER_A_NOOP` .. `PLAYER_A_DOWNLEFTFIRE`), by id.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
#[repr(u8)]
pub enum Action {
    #[default]
    Noop = 0,
    Fire = 1,
    Up = 2,
    Right = 3,
    Left = 4,
    Down = 5,
    UpRight = 6,
    UpLeft = 7,
    DownRight = 8,
    DownLeft = 9,
    UpFire = 10,
    RightFire = 11,
    LeftFire = 12,
    DownFire = 13,
    UpRightFire = 14,
    UpLeftFire = 15,
    DownRightFire = 16,
    DownLeftFire = 17,
}

/// Every action in id order: ALE's full (legal) action set.
pub const ALL_ACTIONS: [Action; 18] = [
    Action::Noop,
    Action::Fire,
    Action::Up,
    Action::Right,
    Action::Left,
    Action::Down,
    Action::UpRight,
    Action::UpLeft,
    Action::DownRight,
    Action::DownLeft,
    Action::UpFire,
    Action::RightFire,
    Action::LeftFire,
    Action::DownFire,
    Action::UpRightFire,
    Action::UpLeftFire,
    Action::DownRightFire,
    Action::DownLeftFire,
];

impl Action {
    /// The action with ALE id `id` (0..=17).
    pub fn from_id(id: u8) -> Option<Action> {
        ALL_ACTIONS.get(id as usize).copied()
    }

    pub fn id(self) -> u8 {
        self as u8
    }

    /// ALE's upper-case name, e.g. `UPRIGHTFIRE`.
    pub fn name(self) -> &'static str {
        [
            "NOOP",
            "FIRE",
            "UP",
            "RIGHT",
            "LEFT",
            "DOWN",
            "UPRIGHT",
            "UPLEFT",
            "DOWNRIGHT",
            "DOWNLEFT",
            "UPFIRE",
            "RIGHTFIRE",
            "LEFTFIRE",
            "DOWNFIRE",
            "UPRIGHTFIRE",
            "UPLEFTFIRE",
            "DOWNRIGHTFIRE",
            "DOWNLEFTFIRE",
        ][self as usize]
    }

    pub fn up(self) -> bool {
        matches!(
            self,
            Action::Up
                | Action::UpRight
                | Action::UpLeft
                | Action::UpFire
                | Action::UpRightFire
                | Action::UpLeftFire
        )
    }
    pub fn down(self) -> bool {
        matches!(
            self,
            Action::Down
                | Action::DownRight
                | Action::DownLeft
                | Action::DownFire
                | Action::DownRightFire
                | Action::DownLeftFire
        )
    }
    pub fn right(self) -> bool {
        matches!(
            self,
            Action::Right
                | Action::UpRight
                | Action::DownRight
                | Action::RightFire
                | Action::UpRightFire
                | Action::DownRightFire
        )
    }
    pub fn left(self) -> bool {
        matches!(
            self,
            Action::Left
                | Action::UpLeft
                | Action::DownLeft
                | Action::LeftFire
                | Action::UpLeftFire
                | Action::DownLeftFire
        )
    }
    pub fn fire(self) -> bool {
        matches!(
            self,
            Action::Fire
                | Action::UpFire
                | Action::RightFire
                | Action::LeftFire
                | Action::DownFire
                | Action::UpRightFire
                | Action::UpLeftFire
                | Action::DownRightFire
                | Action::DownLeftFire
        )
    }
}

/// What ALE applies to the console for one frame: a player-A action, or the RESET switch.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Input {
    Play(Action),
    Reset,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_round_trip_and_components() {
        for a in ALL_ACTIONS {
            assert_eq!(Action::from_id(a.id()), Some(a));
        }
        assert_eq!(Action::from_id(18), None);
        let a = Action::DownLeftFire;
        assert!(a.down() && a.left() && a.fire() && !a.up() && !a.right());
        assert_eq!(Action::UpRight.name(), "UPRIGHT");
    }
}
