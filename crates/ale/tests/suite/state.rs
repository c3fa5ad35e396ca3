//! Saved states: play, save, keep playing; a fresh ALE loaded from the saved bytes must then
//! produce exactly the same frames (RAM, screen, reward, lives, game over), for every game,
//! with sticky actions (their RNG is part of the state) and with undrawn frames pending.

use ale::trace::frame_line;
use ale::{Ale, AleSettings, ALL_ACTIONS};

use test_support::rom;

/// Plays `frames` frames of seeded random actions, returning the trace lines.
fn play(ale: &mut Ale, frames: usize, seed: u64, draw: impl Fn(usize) -> bool) -> Vec<String> {
    let mut rng = ale::bench::XorShift::new(seed);
    let mut lines = Vec::new();
    for f in 0..frames {
        let a = ALL_ACTIONS[rng.below(18) as usize];
        ale.set_drawing(draw(f));
        let r = ale.act(a, 1.0);
        lines.push(frame_line(ale, f, a.id(), r));
        if ale.is_terminal() {
            ale.reset_game().unwrap();
            lines.push("reset".into());
        }
    }
    lines
}

#[test]
fn a_restored_state_continues_exactly() {
    for id in ["breakout", "pong", "space_invaders", "enduro", "qbert", "seaquest", "beam_rider"] {
        let rom = rom(id);
        let settings =
            AleSettings { random_seed: 99, repeat_action_probability: 0.25, ..Default::default() };
        let mut ale = Ale::new(&rom.bytes, &rom.md5, settings.clone()).unwrap();
        play(&mut ale, 700, 1, |f| f % 4 == 3);
        let saved = ale.save_state();
        let expected = play(&mut ale, 600, 2, |f| f % 3 == 0);

        let mut fresh = Ale::new(&rom.bytes, &rom.md5, settings).unwrap();
        fresh.load_state(&saved).unwrap();
        let got = play(&mut fresh, 600, 2, |f| f % 3 == 0);
        assert_eq!(got, expected, "{id}: the restored state diverged");
        assert_eq!(fresh.save_state(), ale.save_state(), "{id}: the states differ afterwards");
    }
}

#[test]
fn states_are_checked_when_loaded() {
    let b = rom("breakout");
    let p = rom("pong");
    let settings = AleSettings::default();
    let breakout = Ale::new(&b.bytes, &b.md5, settings.clone()).unwrap();
    let mut pong = Ale::new(&p.bytes, &p.md5, settings).unwrap();
    let saved = breakout.save_state();
    let err = pong.load_state(&saved).unwrap_err();
    assert!(err.to_string().contains("another ROM"), "{err}");
    let mut b2 = breakout.clone();
    assert!(b2.load_state(&saved[..saved.len() / 2]).is_err());
    let mut longer = saved.clone();
    longer.extend_from_slice(&[1, 2, 3]);
    assert!(b2.load_state(&longer).is_err());
}
