//! Replays ale-py 0.12.1's own traces (tools/ale_traces.py) and requires every frame to match:
//! RAM, screen, reward, lives and game over, for the seven games of the DQN paper, across
//! several episodes with ALE's reset after each game over.

use std::path::Path;

use ale::trace::{frame_line, frame_line_without_screen, RESET_LINE};
use ale::{Action, Ale, AleSettings};

use test_support::rom;

fn trace(id: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("tests/traces/{id}.jsonl.z"));
    test_support::read_fixture_text(&path)
}

/// The value of `"key": value` in one of our trace lines.
fn field<'a>(line: &'a str, key: &str) -> &'a str {
    let tag = format!("\"{key}\": ");
    let start = line.find(&tag).map(|i| i + tag.len()).unwrap_or(line.len());
    let rest = &line[start..];
    let end = rest.find([',', '}']).unwrap_or(rest.len());
    rest[..end].trim_matches('"')
}

/// Names the first field that differs between two frame lines, with detail for RAM.
fn first_difference(ours: &str, theirs: &str) -> String {
    for key in ["f", "a", "r", "l", "t", "ram", "scr"] {
        let (a, b) = (field(ours, key), field(theirs, key));
        if a != b {
            if key == "ram" {
                let byte =
                    a.as_bytes().chunks(2).zip(b.as_bytes().chunks(2)).position(|(x, y)| x != y);
                if let Some(i) = byte {
                    return format!(
                        "RAM[0x{:02x}] (address 0x{:02x}): ours {} vs ALE {}",
                        i,
                        0x80 + i,
                        &a[2 * i..2 * i + 2],
                        &b[2 * i..2 * i + 2]
                    );
                }
            }
            return format!("field '{key}': ours {a} vs ALE {b}");
        }
    }
    format!("lines differ: ours {ours} vs ALE {theirs}")
}

fn replay(id: &str) {
    replay_with(id, id, settings_no_sticky(), |_| true);
    // Frame skipping: only every fourth frame drawn, the others emulated without drawing and
    // drawn after the fact from their recorded TIA accesses when their screen is asked for.
    replay_with(id, id, settings_no_sticky(), |f| f % 4 == 3);
    // An irregular pattern, so that undrawn frames fall on resets and short frames too.
    replay_with(id, id, settings_no_sticky(), |f| (f * 7 + f / 5) % 3 == 0);
    // Undrawn frames nobody looks at: their pixels reach the screen only through the drawn
    // frames that still show some of them.
    replay_looking(id, id, settings_no_sticky(), |f| f % 4 == 3, false);
}

fn settings_no_sticky() -> AleSettings {
    AleSettings { random_seed: 0, repeat_action_probability: 0.0, ..Default::default() }
}

/// Replays the trace `trace_name` on game `id` with these ALE settings, drawing frame `f`
/// only when `draw(f)` (the screens of the others are asked for with `screen_exact`).
fn replay_with(id: &str, trace_name: &str, settings: AleSettings, draw: impl Fn(usize) -> bool) {
    replay_looking(id, trace_name, settings, draw, true);
}

/// [`replay_with`], comparing the screens of undrawn frames only if `look_undrawn`.
fn replay_looking(
    id: &str,
    trace_name: &str,
    settings: AleSettings,
    draw: impl Fn(usize) -> bool,
    look_undrawn: bool,
) {
    let rom = rom(id);
    let expected = trace(trace_name);
    let mut ale = Ale::new(&rom.bytes, &rom.md5, settings).expect("the game starts");
    let mut frames = 0;
    let mut resets = 0;
    for line in expected.lines() {
        if line == RESET_LINE {
            assert!(
                ale.is_terminal(),
                "{id}: ALE reset after frame {frames} but the game is not over here"
            );
            ale.reset_game().expect("reset");
            resets += 1;
            continue;
        }
        let a: u8 = field(line, "a").parse().expect("an action id");
        ale.set_drawing(draw(frames));
        let reward = ale.act(Action::from_id(a).expect("a valid id"), 1.0);
        let (ours, line) = if ale.frame_drawn() || look_undrawn {
            (frame_line(&mut ale, frames, a, reward), line)
        } else {
            let theirs = &line[..line.find(", \"scr\"").expect("a screen digest")];
            (frame_line_without_screen(&ale, frames, a, reward), theirs)
        };
        assert!(
            ours == line,
            "{id}: frame {frames} differs from ALE: {}",
            first_difference(&ours, line)
        );
        frames += 1;
    }
    assert!(frames >= 5000, "{id}: only {frames} frames in the trace");
    assert!(resets >= 1, "{id}: the trace never reaches game over");
    eprintln!("{id}: {frames} frames and {resets} game overs identical to ALE");
}

#[test]
fn breakout() {
    replay("breakout");
}

#[test]
fn pong() {
    replay("pong");
}

#[test]
fn space_invaders() {
    replay("space_invaders");
}

#[test]
fn enduro() {
    replay("enduro");
}

#[test]
fn qbert() {
    replay("qbert");
}

#[test]
fn seaquest() {
    replay("seaquest");
}

#[test]
fn beam_rider() {
    replay("beam_rider");
}

/// Sticky actions must draw ALE's `std::mt19937` exactly as ALE does: the same frames repeat.
#[test]
fn breakout_with_sticky_actions() {
    let settings =
        AleSettings { random_seed: 7, repeat_action_probability: 0.25, ..Default::default() };
    replay_with("breakout", "breakout_sticky", settings, |_| true);
}

#[test]
fn a_corrupted_trace_is_reported_with_frame_and_field() {
    let ours =
        "{\"f\": 3, \"a\": 1, \"r\": 0, \"l\": 5, \"t\": false, \"ram\": \"00ff\", \"scr\": \"x\"}";
    let theirs =
        "{\"f\": 3, \"a\": 1, \"r\": 0, \"l\": 5, \"t\": false, \"ram\": \"00fe\", \"scr\": \"x\"}";
    let d = first_difference(ours, theirs);
    assert!(d.contains("RAM[0x01] (address 0x81)"), "{d}");
    let theirs = theirs.replace("\"l\": 5", "\"l\": 4");
    assert!(first_difference(ours, &theirs).contains("field 'l'"));
}
