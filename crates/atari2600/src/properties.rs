//! Stella's cartridge properties: which controllers a game uses, where its picture starts,
//! whether HMOVE blanks are shown. ALE looks them up by ROM MD5 in Stella's database.

use crate::input::Controller;
use crate::properties_table::OVERRIDES;

/// TV standard, from the properties or detected by counting scanlines.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    AutoDetect,
    Ntsc,
    Pal,
}

/// The properties that affect emulation.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Properties {
    pub left_difficulty_a: bool,
    pub right_difficulty_a: bool,
    pub color_tv: bool,
    pub swap_ports: bool,
    pub left: Controller,
    pub right: Controller,
    pub format: Format,
    pub ystart: u32,
    pub height: u32,
    pub hmove_blanks: bool,
}

impl Default for Properties {
    /// Stella's defaults (`Properties::ourDefaultProperties`).
    fn default() -> Self {
        Properties {
            left_difficulty_a: false,
            right_difficulty_a: false,
            color_tv: true,
            swap_ports: false,
            left: Controller::Joystick,
            right: Controller::Joystick,
            format: Format::AutoDetect,
            ystart: 34,
            height: 210,
            hmove_blanks: true,
        }
    }
}

/// One row of Stella's database: `Some` where the ROM differs from the defaults.
#[derive(Debug, Clone, Copy)]
pub struct PropertyOverrides {
    pub left_difficulty_a: Option<bool>,
    pub right_difficulty_a: Option<bool>,
    pub color_tv: Option<bool>,
    pub swap_ports: Option<bool>,
    pub left_paddles: Option<bool>,
    pub right_paddles: Option<bool>,
    pub swap_paddles: Option<bool>,
    pub format: Option<&'static str>,
    pub ystart: Option<u32>,
    pub height: Option<u32>,
    pub hmove_blanks: Option<bool>,
}

impl Properties {
    /// The properties Stella uses for a ROM with this MD5 (defaults when it is unknown).
    pub fn for_md5(md5: &str) -> Properties {
        let mut p = Properties::default();
        let Some((_, o)) = OVERRIDES.iter().find(|(m, _)| *m == md5) else {
            return p;
        };
        let swap = o.swap_paddles.unwrap_or(false);
        let controller = |paddles: bool| {
            if paddles {
                Controller::Paddles { swap }
            } else {
                Controller::Joystick
            }
        };
        p.left_difficulty_a = o.left_difficulty_a.unwrap_or(p.left_difficulty_a);
        p.right_difficulty_a = o.right_difficulty_a.unwrap_or(p.right_difficulty_a);
        p.color_tv = o.color_tv.unwrap_or(p.color_tv);
        p.swap_ports = o.swap_ports.unwrap_or(p.swap_ports);
        p.left = controller(o.left_paddles.unwrap_or(false));
        p.right = controller(o.right_paddles.unwrap_or(false));
        p.format = match o.format {
            Some("PAL") | Some("PAL60") | Some("SECAM") => Format::Pal,
            Some("NTSC") => Format::Ntsc,
            _ => Format::AutoDetect,
        };
        p.ystart = o.ystart.unwrap_or(p.ystart);
        p.height = o.height.unwrap_or(p.height);
        p.hmove_blanks = o.hmove_blanks.unwrap_or(p.hmove_blanks);
        p
    }

    /// Whether either port holds paddles (ALE then drives paddles instead of joysticks).
    pub fn uses_paddles(&self) -> bool {
        matches!(self.left, Controller::Paddles { .. })
            || matches!(self.right, Controller::Paddles { .. })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paddle_games_and_geometry() {
        let breakout = Properties::for_md5("f34f08e5eb96e500e851a80be3277a56");
        assert_eq!(breakout.left, Controller::Paddles { swap: false });
        assert_eq!(breakout.right, Controller::Joystick);
        let pong = Properties::for_md5("60e0ea3cbe0913d39803477945e9e5ec");
        assert_eq!(pong.left, Controller::Paddles { swap: true });
        assert_eq!(pong.right, Controller::Paddles { swap: true });
        let qbert = Properties::for_md5("484b0076816a104875e00467d431c2d2");
        assert_eq!(qbert.ystart, 40);
        assert_eq!(Properties::for_md5("unknown"), Properties::default());
    }
}
