//! The `emulate` trace protocol, shared by `atari-dqn emulate`, tools/ale_emulate.py (the same
//! protocol run by ale-py) and the replay tests.
//!
//! One JSON line per frame, formatted exactly as Python's `json.dumps` formats the same dict,
//! so the two outputs can be compared byte for byte:
//! `{"f": 0, "a": 3, "r": 0, "l": 5, "t": false, "ram": "<256 hex>", "scr": "<md5>"}`,
//! and `{"reset": true}` after each frame that ends the game.

use std::fmt::Write as _;
use std::io::{self, Write};

use crate::{Action, Ale, AleError};

/// The line ALE's reset is reported with.
pub const RESET_LINE: &str = "{\"reset\": true}";

/// Formats one frame's line (without the newline).
pub fn frame_line(ale: &mut Ale, index: usize, action: u8, reward: i32) -> String {
    let screen = md5::compute(ale.screen_exact());
    format!("{}, \"scr\": \"{screen:x}\"}}", frame_line_without_screen(ale, index, action, reward))
}

/// The start of a frame's line, up to the screen's digest (for comparing frames whose screen
/// nobody looks at: asking for it would draw it).
pub fn frame_line_without_screen(ale: &Ale, index: usize, action: u8, reward: i32) -> String {
    let mut ram = String::with_capacity(256);
    for b in ale.ram() {
        let _ = write!(ram, "{b:02x}");
    }
    format!(
        "{{\"f\": {index}, \"a\": {action}, \"r\": {reward}, \"l\": {}, \"t\": {}, \"ram\": \"{ram}\"",
        ale.lives(),
        ale.is_terminal(),
    )
}

/// Plays `actions` (ALE ids) one frame each, writing the protocol to `out`.
pub fn run(ale: &mut Ale, actions: &[Action], out: &mut impl Write) -> Result<(), TraceError> {
    for (i, &a) in actions.iter().enumerate() {
        let r = ale.act(a, 1.0);
        writeln!(out, "{}", frame_line(ale, i, a.id(), r))?;
        if ale.is_terminal() {
            ale.reset_game()?;
            writeln!(out, "{RESET_LINE}")?;
        }
    }
    Ok(())
}

#[derive(Debug, thiserror::Error)]
pub enum TraceError {
    #[error(transparent)]
    Io(#[from] io::Error),
    #[error(transparent)]
    Ale(#[from] AleError),
}

/// Parses an actions file: one ALE action id (0-17) per line; blank lines are ignored.
pub fn parse_actions(text: &str) -> Result<Vec<Action>, String> {
    let mut actions = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        let id: u8 = line
            .parse()
            .map_err(|_| format!("line {}: '{line}' is not an action id (0-17)", n + 1))?;
        let a = Action::from_id(id)
            .ok_or_else(|| format!("line {}: action id {id} is out of range (0-17)", n + 1))?;
        actions.push(a);
    }
    Ok(actions)
}
