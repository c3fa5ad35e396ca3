//! What is plugged into the console and what the player is doing with it: joysticks or
//! paddles in the two ports, and the console switches.
//!
//! This mirrors Stella's `Event` table (the values ALE writes for each action) and the way
//! `Joystick`, `Paddles` and `Switches` turn events into pin levels. Keeping the event
//! representation, rather than a simplified one, is what makes paddle games exact: which
//! paddle drives which pin depends on the port and on the "swap paddles" property.

use crate::state::Persist;

/// A controller type, per port.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Controller {
    Joystick,
    /// A pair of paddles; `swap` exchanges paddle 0 and 1 (and 2 and 3), as Pong's
    /// properties ask.
    Paddles {
        swap: bool,
    },
}

/// Stella's resistance of an unconnected analog pin.
pub const MAX_RESISTANCE: i32 = 0x7fff_ffff;
/// Stella's resistance that reads as a fully charged capacitor.
pub const MIN_RESISTANCE: i32 = 0;

/// Joystick directions and button of one joystick.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stick {
    pub up: bool,
    pub down: bool,
    pub left: bool,
    pub right: bool,
    pub fire: bool,
}

/// All inputs, as Stella's event values.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Input {
    /// What is plugged into the left and right port.
    pub ports: [Controller; 2],
    /// Whose events each port reads: 0 for the "left" controller's (player A's), 1 for the
    /// "right" one's. Stella's swapped ports put the left controller in the right port.
    pub jacks: [usize; 2],
    /// JoystickZero (left) and JoystickOne (right) events.
    pub sticks: [Stick; 2],
    /// PaddleZero..PaddleThree resistance events.
    pub paddle_resistance: [i32; 4],
    /// PaddleZero..PaddleThree fire events.
    pub paddle_fire: [bool; 4],
    pub reset: bool,
    pub select: bool,
    pub color: bool,
    pub black_white: bool,
    pub left_difficulty_a: bool,
    pub left_difficulty_b: bool,
    pub right_difficulty_a: bool,
    pub right_difficulty_b: bool,
    /// Stella's `Switches::mySwitches`, which keeps the difficulty and colour positions.
    switches: u8,
}

impl Default for Input {
    fn default() -> Self {
        Input::new([Controller::Joystick, Controller::Joystick], false, false, true)
    }
}

/// Digital pins of a controller port, as Stella numbers them.
#[derive(Clone, Copy)]
enum Pin {
    One,
    Two,
    Three,
    Four,
    Six,
}

impl Input {
    /// Inputs at power-on: every event 0, switches from the cartridge properties.
    pub fn new(
        ports: [Controller; 2],
        left_difficulty_a: bool,
        right_difficulty_a: bool,
        color_tv: bool,
    ) -> Self {
        let mut switches = 0xffu8;
        if !right_difficulty_a {
            switches &= !0x80;
        }
        if !left_difficulty_a {
            switches &= !0x40;
        }
        if !color_tv {
            switches &= !0x08;
        }
        Input {
            ports,
            jacks: [0, 1],
            sticks: [Stick::default(); 2],
            paddle_resistance: [0; 4],
            paddle_fire: [false; 4],
            reset: false,
            select: false,
            color: false,
            black_white: false,
            left_difficulty_a: false,
            left_difficulty_b: false,
            right_difficulty_a: false,
            right_difficulty_b: false,
            switches,
        }
    }

    /// Paddle events wired to a port's pins: (pin Three fire, pin Four fire, pin Five
    /// resistance, pin Nine resistance), as indices into the paddle arrays.
    fn paddle_pins(jack: usize, swap: bool) -> (usize, usize, usize, usize) {
        match (jack, swap) {
            (0, false) => (1, 0, 1, 0),
            (1, false) => (3, 2, 3, 2),
            (0, true) => (0, 1, 0, 1),
            _ => (2, 3, 2, 3),
        }
    }

    fn digital(&self, port: usize, pin: Pin) -> bool {
        let jack = self.jacks[port];
        match self.ports[port] {
            Controller::Joystick => {
                let s = &self.sticks[jack];
                !match pin {
                    Pin::One => s.up,
                    Pin::Two => s.down,
                    Pin::Three => s.left,
                    Pin::Four => s.right,
                    Pin::Six => s.fire,
                }
            }
            Controller::Paddles { swap } => {
                let (three, four, _, _) = Self::paddle_pins(jack, swap);
                match pin {
                    Pin::Three => !self.paddle_fire[three],
                    Pin::Four => !self.paddle_fire[four],
                    _ => true, // not connected: floating high
                }
            }
        }
    }

    /// Resistance on analog pin Nine (`nine`) or Five of a port.
    pub fn analog(&self, port: usize, nine: bool) -> i32 {
        let jack = self.jacks[port];
        match self.ports[port] {
            Controller::Joystick => MAX_RESISTANCE,
            Controller::Paddles { swap } => {
                let (_, _, five, nine_idx) = Self::paddle_pins(jack, swap);
                self.paddle_resistance[if nine { nine_idx } else { five }]
            }
        }
    }

    /// The fire button on pin Six (INPT4 for the left port, INPT5 for the right): true when
    /// not pressed, as the pin reads high.
    pub fn pin_six(&self, port: usize) -> bool {
        self.digital(port, Pin::Six)
    }

    /// RIOT port A: left port on the high nibble, right port on the low nibble.
    pub fn swcha(&self) -> u8 {
        let mut v = 0u8;
        for (port, shift) in [(0usize, 4u8), (1, 0)] {
            for (bit, pin) in [(0, Pin::One), (1, Pin::Two), (2, Pin::Three), (3, Pin::Four)] {
                if self.digital(port, pin) {
                    v |= 1 << (shift + bit);
                }
            }
        }
        v
    }

    /// RIOT port B, the console switches (Stella's `Switches::read`, including its memory of
    /// the difficulty and colour positions).
    pub fn swchb(&mut self) -> u8 {
        if self.color {
            self.switches |= 0x08;
        } else if self.black_white {
            self.switches &= !0x08;
        }
        if self.right_difficulty_a {
            self.switches |= 0x80;
        } else if self.right_difficulty_b {
            self.switches &= !0x80;
        }
        if self.left_difficulty_a {
            self.switches |= 0x40;
        } else if self.left_difficulty_b {
            self.switches &= !0x40;
        }
        if self.select {
            self.switches &= !0x02;
        } else {
            self.switches |= 0x02;
        }
        if self.reset {
            self.switches &= !0x01;
        } else {
            self.switches |= 0x01;
        }
        self.switches
    }
}

crate::persist_fields!(Stick { up, down, left, right, fire });

impl Persist for Controller {
    fn save(&self, out: &mut Vec<u8>) {
        let code: u8 = match self {
            Controller::Joystick => 0,
            Controller::Paddles { swap: false } => 1,
            Controller::Paddles { swap: true } => 2,
        };
        code.save(out);
    }
    fn load(&mut self, input: &mut &[u8]) -> Result<(), crate::state::StateError> {
        let mut code = 0u8;
        code.load(input)?;
        *self = match code {
            0 => Controller::Joystick,
            1 => Controller::Paddles { swap: false },
            2 => Controller::Paddles { swap: true },
            _ => return Err(crate::state::StateError::Invalid("unknown controller")),
        };
        Ok(())
    }
}

crate::persist_fields!(Input {
    ports,
    jacks,
    sticks,
    paddle_resistance,
    paddle_fire,
    reset,
    select,
    color,
    black_white,
    left_difficulty_a,
    left_difficulty_b,
    right_difficulty_a,
    right_difficulty_b,
    switches,
});

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn joystick_pins_read_low_when_pressed() {
        let mut i = Input::default();
        assert_eq!(i.swcha(), 0xff);
        i.sticks[0].right = true;
        i.sticks[0].up = true;
        assert_eq!(i.swcha(), !0x80 & !0x10);
        i.sticks[0].fire = true;
        assert!(!i.pin_six(0));
        assert!(i.pin_six(1));
    }

    #[test]
    fn paddles_wire_fire_and_resistance_per_swap() {
        let mut i = Input::new(
            [Controller::Paddles { swap: false }, Controller::Joystick],
            false,
            false,
            true,
        );
        i.paddle_fire[0] = true;
        assert_eq!(i.swcha() & 0xf0, 0x70); // paddle 0 fire is pin Four of the left port
        i.paddle_resistance[0] = 1234;
        assert_eq!(i.analog(0, true), 1234);
        let mut s = Input::new(
            [Controller::Paddles { swap: true }, Controller::Joystick],
            false,
            false,
            true,
        );
        s.paddle_fire[0] = true;
        assert_eq!(s.swcha() & 0xf0, 0xb0); // swapped: pin Three
        s.paddle_resistance[0] = 99;
        assert_eq!(s.analog(0, false), 99); // swapped: pin Five (INPT1)
        assert_eq!(i.analog(1, true), MAX_RESISTANCE);
    }

    #[test]
    fn switches_remember_difficulty() {
        let mut i = Input::default();
        assert_eq!(i.swchb(), 0x3f);
        i.left_difficulty_a = true;
        assert_eq!(i.swchb(), 0x7f);
        i.left_difficulty_a = false;
        assert_eq!(i.swchb(), 0x7f, "no event keeps the last position");
        i.left_difficulty_b = true;
        i.reset = true;
        assert_eq!(i.swchb(), 0x3e);
    }
}
