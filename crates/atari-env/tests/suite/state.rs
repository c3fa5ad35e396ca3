//! A saved state restores an environment exactly: the copy continues with the same
//! observations, rewards, episode ends and statistics as the original, whatever it was built
//! with before the load; a state for another composition, game or size is refused.

use crate::common;

use atari_env::{EnvError, EnvPreset, Pipeline, VectorEnv};

/// What one step shows: everything a training loop reads.
fn record(env: &mut Pipeline, action: usize) -> String {
    let step = env.step(action).unwrap();
    let line = format!(
        "{step:?} {:?} {:?} {:x}",
        env.info(),
        env.episode(),
        md5::compute(env.observation())
    );
    if step.done() {
        env.reset(None).unwrap();
    }
    line
}

fn action(t: usize, n: usize) -> usize {
    (t * 7 + t / 3) % n
}

#[test]
fn a_restored_pipeline_continues_exactly() {
    let rom = common::rom("breakout");
    for preset in [EnvPreset::Sb3, EnvPreset::CleanRl, EnvPreset::Gymnasium, EnvPreset::Report] {
        let mut original = preset.pipeline(&rom).unwrap();
        original.reset(Some(3)).unwrap();
        let n = original.num_actions();
        for t in 0..700 {
            record(&mut original, action(t, n));
        }
        let mut saved = Vec::new();
        original.save_state(&mut saved);
        // A copy built from fresh entropy, reset with another seed, and played elsewhere.
        let mut copy = preset.pipeline(&rom).unwrap();
        copy.reset(Some(99)).unwrap();
        for t in 0..37 {
            record(&mut copy, action(t + 5, n));
        }
        let mut input = &saved[..];
        copy.load_state(&mut input).unwrap();
        assert!(input.is_empty(), "{preset}: {} bytes not read", input.len());
        assert_eq!(
            md5::compute(copy.observation()),
            md5::compute(original.observation()),
            "{preset}: observation right after the load"
        );
        let mut ends = 0;
        for t in 700..2200 {
            let a = action(t, n);
            let (o, c) = (record(&mut original, a), record(&mut copy, a));
            assert_eq!(c, o, "{preset}: step {t} after the load");
            ends += o.contains("Some(Episode") as usize;
        }
        assert!(ends > 0, "{preset}: the comparison should cross a game's end");
    }
}

#[test]
fn a_restored_vector_env_continues_exactly_on_any_thread_count() {
    let rom = common::rom("pong");
    let build = |threads| {
        let envs = (0..3).map(|_| EnvPreset::Sb3.pipeline(&rom).unwrap()).collect();
        VectorEnv::new(envs, threads).unwrap()
    };
    let mut original = build(2);
    original.reset(Some(11)).unwrap();
    let actions = |t: usize| [t % 6, (t / 2) % 6, (t * 5 + 1) % 6];
    for t in 0..300 {
        original.step(&actions(t)).unwrap();
    }
    let saved = original.save_state().unwrap();
    let mut copy = build(1);
    copy.load_state(&saved).unwrap();
    assert_eq!(copy.batch().obs(), original.batch().obs());
    for t in 300..900 {
        let o = original.step(&actions(t)).unwrap();
        let o =
            (o.obs().to_vec(), o.rewards().to_vec(), o.terminated().to_vec(), o.infos().to_vec());
        let c = copy.step(&actions(t)).unwrap();
        let c =
            (c.obs().to_vec(), c.rewards().to_vec(), c.terminated().to_vec(), c.infos().to_vec());
        assert!(c == o, "step {t} after the load differs");
    }
}

#[test]
fn a_state_of_another_environment_is_refused() {
    let breakout = common::rom("breakout");
    let mut sb3 = EnvPreset::Sb3.pipeline(&breakout).unwrap();
    sb3.reset(Some(0)).unwrap();
    let mut saved = Vec::new();
    sb3.save_state(&mut saved);

    let mut gym = EnvPreset::Gymnasium.pipeline(&breakout).unwrap();
    let err = gym.load_state(&mut &saved[..]).unwrap_err();
    assert!(matches!(err, EnvError::StateMismatch { .. }), "{err}");
    assert!(err.to_string().contains("resume with the game, preset and settings"), "{err}");

    let pong = common::rom("pong");
    let mut other_game = EnvPreset::Sb3.pipeline(&pong).unwrap();
    let err = other_game.load_state(&mut &saved[..]).unwrap_err();
    assert!(err.to_string().contains("MD5"), "{err}");

    let mut same = EnvPreset::Sb3.pipeline(&breakout).unwrap();
    let err = same.load_state(&mut &saved[..saved.len() / 2]).unwrap_err();
    assert!(matches!(err, EnvError::State(_)), "{err}");

    let envs = |n| (0..n).map(|_| EnvPreset::Sb3.pipeline(&breakout).unwrap()).collect();
    let two = VectorEnv::new(envs(2), 1).unwrap();
    let state = two.save_state().unwrap();
    let mut three = VectorEnv::new(envs(3), 1).unwrap();
    let err = three.load_state(&state).unwrap_err();
    assert!(err.to_string().contains("2 environments"), "{err}");
    let err = three.reset(Some(0)).err().expect("refused");
    assert!(matches!(err, EnvError::Broken(_)), "a failed load leaves it unusable: {err}");

    // A state of the layout before version 2 (its tag without a version) is refused as such.
    let tag = b"VectorEnv/3";
    let at = state.windows(tag.len()).position(|w| w == tag).expect("the versioned tag");
    assert_eq!(state[..at], (tag.len() as u64).to_le_bytes(), "a length-prefixed tag first");
    let mut older = 9u64.to_le_bytes().to_vec();
    older.extend_from_slice(b"VectorEnv");
    older.extend_from_slice(&state[at + tag.len()..]);
    let mut two = VectorEnv::new(envs(2), 1).unwrap();
    let err = two.load_state(&older).unwrap_err();
    assert!(matches!(err, EnvError::State(_)), "{err}");
    assert!(
        err.to_string().contains("older layout") && err.to_string().contains("afresh"),
        "{err}"
    );
}
