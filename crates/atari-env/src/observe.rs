//! The protocol of `atari-dqn observe`, shared with its Python reference
//! (`tools/env_observe.py`) so that the two outputs can be compared byte for byte.
//!
//! The environment is Gymnasium's
//! `AtariPreprocessing(gym.make("ALE/<Game>-v5", frameskip=1, repeat_action_probability=0.0),
//! noop_max=0, frame_skip=4, screen_size=84, terminal_on_life_loss=False, grayscale_obs=True)`,
//! first reset with `seed=0`. The output is one JSON line per reset,
//! `{"reset": true, "obs": "<md5>"}` (the first one included), and per step,
//! `{"s": 0, "a": 1, "r": 0.0, "t": false, "obs": "<md5>"}` (step index, action index, summed
//! raw reward, terminated, MD5 of the 84x84 observation), formatted as Python's `json.dumps`
//! formats them. A terminated or truncated step is followed by an unseeded reset.

use std::io::{self, Write};

use crate::wrappers::{AtariPreprocessing, AtariPreprocessingConfig};
use crate::{AtariConfig, AtariEnv, EnvError, Frameskip, Pipeline, RomImage};

#[derive(Debug, thiserror::Error)]
pub enum ObserveError {
    #[error("line {line}: '{text}' is not an action index (a non-negative integer)")]
    NotAnAction { line: usize, text: String },
    #[error("line {line}: action {action} is out of range: this game has {count} actions (0..={max})", max = .count - 1)]
    ActionOutOfRange { line: usize, action: usize, count: usize },
    #[error(transparent)]
    Env(#[from] EnvError),
    #[error("cannot write the output: {0}")]
    Io(#[from] io::Error),
}

/// The environment `observe` plays.
pub fn pipeline(rom: &RomImage) -> Result<Pipeline, EnvError> {
    pipeline_in_mode(rom, None, None)
}

/// [`pipeline`] in another game mode or difficulty (`gym.make(..., mode=m, difficulty=d)`);
/// `None` keeps the game's default.
pub fn pipeline_in_mode(
    rom: &RomImage,
    mode: Option<u32>,
    difficulty: Option<u32>,
) -> Result<Pipeline, EnvError> {
    let base = AtariConfig {
        frameskip: Frameskip::Fixed(1),
        repeat_action_probability: 0.0,
        mode,
        difficulty,
        ..AtariConfig::v5()
    };
    base.check_game(rom.md5())?;
    let config = AtariPreprocessingConfig { noop_max: 0, ..AtariPreprocessingConfig::default() };
    Ok(Pipeline::new(Box::new(AtariPreprocessing::new(AtariEnv::new(rom, base)?, config)?)))
}

/// Parses one action index per line (blank lines are skipped), each below `count`.
pub fn parse_actions(text: &str, count: usize) -> Result<Vec<usize>, ObserveError> {
    let mut actions = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        let action: usize = line
            .parse()
            .map_err(|_| ObserveError::NotAnAction { line: n + 1, text: line.into() })?;
        if action >= count {
            return Err(ObserveError::ActionOutOfRange { line: n + 1, action, count });
        }
        actions.push(action);
    }
    Ok(actions)
}

/// Plays `actions` (already checked against the action count) and writes the protocol.
pub fn run(
    env: &mut Pipeline,
    actions: &[usize],
    out: &mut impl Write,
) -> Result<(), ObserveError> {
    env.reset(Some(0))?;
    writeln!(out, "{{\"reset\": true, \"obs\": \"{:x}\"}}", md5::compute(env.observation()))?;
    for (s, &a) in actions.iter().enumerate() {
        let step = env.step(a)?;
        let obs = md5::compute(env.observation());
        writeln!(
            out,
            "{{\"s\": {s}, \"a\": {a}, \"r\": {}, \"t\": {}, \"obs\": \"{obs:x}\"}}",
            py_float(step.reward),
            step.terminated,
        )?;
        if step.done() {
            env.reset(None)?;
            let obs = md5::compute(env.observation());
            writeln!(out, "{{\"reset\": true, \"obs\": \"{obs:x}\"}}")?;
        }
    }
    Ok(())
}

/// Python's `repr(float)` (which `json.dumps` uses): the shortest digits that round-trip,
/// positional for exponents -4 to 15 (with a `.0` for integers), else scientific with a signed
/// two-digit exponent (`1e+16`, `1e-05`).
pub fn py_float(x: f64) -> String {
    if x.is_nan() {
        return "NaN".into();
    }
    if x.is_infinite() {
        return if x > 0.0 { "Infinity" } else { "-Infinity" }.into();
    }
    // Rust's `{:e}` also gives the shortest round-trip digits: "d.ddde±x".
    let sci = format!("{x:e}");
    let (mantissa, exp) = sci.split_once('e').expect("`{:e}` always has an exponent");
    let exp: i32 = exp.parse().expect("`{:e}` exponents are integers");
    let (sign, mantissa) = match mantissa.strip_prefix('-') {
        Some(m) => ("-", m),
        None => ("", mantissa),
    };
    let digits: String = mantissa.chars().filter(|c| *c != '.').collect();
    if (-4..16).contains(&exp) {
        let point = exp + 1;
        let body = if point <= 0 {
            format!("0.{}{digits}", "0".repeat((-point) as usize))
        } else if point as usize >= digits.len() {
            format!("{digits}{}.0", "0".repeat(point as usize - digits.len()))
        } else {
            let (int, frac) = digits.split_at(point as usize);
            format!("{int}.{frac}")
        };
        format!("{sign}{body}")
    } else {
        let (first, rest) = digits.split_at(1);
        let frac = if rest.is_empty() { String::new() } else { format!(".{rest}") };
        let esign = if exp < 0 { '-' } else { '+' };
        format!("{sign}{first}{frac}e{esign}{:02}", exp.abs())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floats_print_as_python_repr() {
        let cases = [
            (0.0, "0.0"),
            (-0.0, "-0.0"),
            (1.0, "1.0"),
            (-1.0, "-1.0"),
            (200.0, "200.0"),
            (0.1, "0.1"),
            (0.5, "0.5"),
            (123.456, "123.456"),
            (1e-4, "0.0001"),
            (1.5e-5, "1.5e-05"),
            (1e-5, "1e-05"),
            (1e15, "1000000000000000.0"),
            (1e16, "1e+16"),
            (1.25e17, "1.25e+17"),
            (f64::MAX, "1.7976931348623157e+308"),
            (5e-324, "5e-324"),
            (f64::INFINITY, "Infinity"),
            (f64::NAN, "NaN"),
        ];
        for (x, want) in cases {
            assert_eq!(py_float(x), want, "{x:e}");
        }
    }

    #[test]
    fn actions_are_checked_with_their_line_numbers() {
        assert_eq!(parse_actions("0\n\n 3 \n1\n", 4).unwrap(), vec![0, 3, 1]);
        let e = parse_actions("0\n4\n", 4).unwrap_err();
        assert!(matches!(e, ObserveError::ActionOutOfRange { line: 2, action: 4, count: 4 }));
        assert!(e.to_string().contains("0..=3"), "{e}");
        let e = parse_actions("1\n-1\n", 4).unwrap_err();
        assert!(matches!(e, ObserveError::NotAnAction { line: 2, .. }), "{e}");
        assert!(matches!(parse_actions("x", 4), Err(ObserveError::NotAnAction { line: 1, .. })));
    }
}
