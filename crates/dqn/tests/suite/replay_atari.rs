//! Real Breakout observations through the replay memory: every stored transition, rebuilt from
//! single frames, equals byte for byte the observation and next observation the environment
//! returned, across game starts, life losses (EpisodicLife's pseudo-resets), FIRE resets,
//! same-step autoresets and wrap-around of the rings.

use std::collections::VecDeque;

use atari_env::{EnvPreset, RomImage};
use dqn::{AtariVector, ObsLayout, ReplayMemory, Rng, SampleBuffers, TrainingEnv};

fn rom() -> RomImage {
    RomImage::from(&test_support::rom("breakout"))
}

struct Seen {
    transitions: u64,
    episode_ends: u64,
    game_ends: u64,
    planes: u64,
}

/// What the environment returned for one transition: observation, next observation, done.
type Returned = (Vec<u8>, Vec<u8>, bool);

fn check_all(mem: &ReplayMemory, shadows: &[VecDeque<Returned>], layout: ObsLayout) {
    let mut out = SampleBuffers::new(layout, 1);
    for (env, shadow) in shadows.iter().enumerate() {
        let len = mem.len_of(env);
        for k in 0..len {
            mem.read(env, k, 0, &mut out);
            let (obs, next, done) = &shadow[shadow.len() - len + k];
            assert!(out.obs == *obs, "env {env}: observation of transition {k}/{len} differs");
            assert!(
                out.next_obs == *next,
                "env {env}: next observation of transition {k}/{len} differs"
            );
            assert_eq!(out.dones[0], f32::from(u8::from(*done)));
        }
    }
}

fn run(
    preset: EnvPreset,
    num_envs: usize,
    fire_starts: u32,
    capacity: usize,
    steps: usize,
) -> Seen {
    let mut env = AtariVector::new(&rom(), preset, num_envs, num_envs, fire_starts).unwrap();
    let layout = env.layout();
    let len = layout.obs_len();
    let mut mem = ReplayMemory::new(layout, capacity, num_envs, Rng::new(0, 2)).unwrap();
    let mut shadows = vec![VecDeque::new(); num_envs];
    let mut current: Vec<Vec<u8>> = {
        let out = env.reset(7).unwrap();
        (0..num_envs).map(|i| out.obs()[i * len..(i + 1) * len].to_vec()).collect()
    };
    for (i, o) in current.iter().enumerate() {
        mem.begin(i, o).unwrap();
    }
    let mut rng = Rng::new(11, 0);
    let mut actions = vec![0; num_envs];
    let mut seen = Seen { transitions: 0, episode_ends: 0, game_ends: 0, planes: 0 };
    for t in 0..steps {
        for a in actions.iter_mut() {
            *a = rng.below(env.num_actions() as u64) as usize;
        }
        let out = env.step(&actions).unwrap();
        for i in 0..num_envs {
            let obs = &out.obs()[i * len..(i + 1) * len];
            let ended = out.terminated()[i] || out.truncated()[i];
            let next = if ended { out.final_obs(i).unwrap() } else { obs };
            mem.push(i, actions[i], out.rewards()[i] as f32, out.terminated()[i], next).unwrap();
            shadows[i].push_back((current[i].clone(), next.to_vec(), out.terminated()[i]));
            seen.transitions += 1;
            if ended {
                seen.episode_ends += 1;
                mem.begin(i, obs).unwrap();
            }
            seen.game_ends += u64::from(out.episodes()[i].is_some());
            current[i] = obs.to_vec();
            // The newest transition, at once.
            let mut o = SampleBuffers::new(layout, 1);
            mem.read(i, mem.len_of(i) - 1, 0, &mut o);
            assert!(
                o.obs == shadows[i].back().unwrap().0 && o.next_obs == next,
                "step {t}, env {i}"
            );
        }
        if t % 50 == 49 {
            check_all(&mem, &shadows, layout);
        }
    }
    check_all(&mem, &shadows, layout);
    seen.planes = (0..num_envs).map(|i| mem.planes_pushed(i)).sum();
    seen
}

#[test]
fn cleanrl_pipeline_stacks_are_rebuilt_exactly_from_single_frames() {
    let seen = run(EnvPreset::CleanRl, 2, 0, 300, 1_500);
    // Random play loses a life every ~40 steps: many pseudo-resets and a few whole games, and
    // the 150-transition rings wrap many times.
    assert!(
        seen.episode_ends >= 20 && seen.game_ends >= 2,
        "{} ends, {} games",
        seen.episode_ends,
        seen.game_ends
    );
    assert!(seen.transitions >= 10 * 300);
    // One frame per step, one per episode start: each frame stored once.
    assert_eq!(seen.planes, seen.transitions + seen.episode_ends + 2);
}

#[test]
fn report_pipeline_stacks_are_stored_whole_and_rebuilt_exactly() {
    let seen = run(EnvPreset::Report, 1, 30, 100, 500);
    assert!(seen.game_ends >= 1, "{} games", seen.game_ends);
    // Max-pooled stacks share no frames: about four planes per step.
    assert!(
        seen.planes >= 3 * seen.transitions,
        "{} planes for {} steps",
        seen.planes,
        seen.transitions
    );
}
