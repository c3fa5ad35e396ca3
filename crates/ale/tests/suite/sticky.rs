//! Sticky actions, statistically: at every frame ALE keeps the previous action with
//! probability p. Requesting two actions in alternation, the applied action differs from the
//! requested one exactly when the previous frame's was kept and the one before was taken, so
//! in the long run a fraction p / (1 + p) of frames show a stale action.

use ale::{Action, Ale, AleSettings};

fn fraction_stale(p: f32, seed: u32, frames: usize) -> f64 {
    let rom = test_support::rom("pong");
    let settings =
        AleSettings { random_seed: seed, repeat_action_probability: p, ..Default::default() };
    let mut ale = Ale::new(&rom.bytes, &rom.md5, settings).expect("pong starts");
    let mut stale = 0;
    for i in 0..frames {
        let wanted = if i % 2 == 0 { Action::Up } else { Action::Down };
        ale.act(wanted, 1.0);
        if ale.applied_action() != wanted {
            stale += 1;
        }
        if ale.is_terminal() {
            ale.reset_game().expect("reset");
        }
    }
    stale as f64 / frames as f64
}

#[test]
fn repeat_probability_is_honoured() {
    let frames = 20_000;
    for (p, seed) in [(0.25f32, 1u32), (0.5, 2), (0.75, 3)] {
        let expected = p as f64 / (1.0 + p as f64);
        // Five standard deviations of a binomial proportion (the frames are weakly dependent,
        // which the margin absorbs).
        let margin = 5.0 * (expected * (1.0 - expected) / frames as f64).sqrt() * 1.5;
        let got = fraction_stale(p, seed, frames);
        assert!(
            (got - expected).abs() < margin,
            "p = {p}: {got:.4} stale, expected {expected:.4} ± {margin:.4}"
        );
    }
}

#[test]
fn no_sticky_actions_means_never_stale() {
    assert_eq!(fraction_stale(0.0, 0, 2000), 0.0);
}

#[test]
fn different_seeds_give_different_streams() {
    assert_ne!(fraction_stale(0.25, 10, 3000), fraction_stale(0.25, 11, 3000));
}
