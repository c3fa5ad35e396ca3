//! LZ4 on real Breakout frames: a compressed memory fed what an uncompressed one is fed holds
//! the same transitions byte for byte and samples the same batches (both pipelines: sliding
//! stacks and the report's max-pooled whole stacks), with n-step returns and priorities too.

use atari_env::{EnvPreset, RomImage};
use dqn::replay::{Compression, PriorityOptions, ReplayOptions};
use dqn::{AtariVector, ReplayMemory, Rng, SampleBuffers, TrainingEnv};

fn rom() -> RomImage {
    RomImage::from(&test_support::rom("breakout"))
}

fn run(preset: EnvPreset, num_envs: usize, capacity: usize, steps: usize, options: ReplayOptions) {
    let fire_starts = if preset == EnvPreset::Report { 30 } else { 0 };
    let mut env = AtariVector::new(&rom(), preset, num_envs, num_envs, fire_starts).unwrap();
    let layout = env.layout();
    let len = layout.obs_len();
    let raw_options = ReplayOptions { compression: Compression::None, ..options };
    let lz4_options = ReplayOptions { compression: Compression::Lz4, ..options };
    let mut raw =
        ReplayMemory::with_options(layout, capacity, num_envs, Rng::new(5, 2), raw_options)
            .unwrap();
    let mut lz4 =
        ReplayMemory::with_options(layout, capacity, num_envs, Rng::new(5, 2), lz4_options)
            .unwrap();
    let first = env.reset(3).unwrap().obs().to_vec();
    for i in 0..num_envs {
        raw.begin(i, &first[i * len..(i + 1) * len]).unwrap();
        lz4.begin(i, &first[i * len..(i + 1) * len]).unwrap();
    }
    let mut rng = Rng::new(12, 0);
    let mut actions = vec![0; num_envs];
    let (mut a, mut b) = (SampleBuffers::new(layout, 32), SampleBuffers::new(layout, 32));
    for t in 0..steps {
        for x in actions.iter_mut() {
            *x = rng.below(env.num_actions() as u64) as usize;
        }
        let out = env.step(&actions).unwrap();
        for (i, &action) in actions.iter().enumerate() {
            let obs = &out.obs()[i * len..(i + 1) * len];
            let ended = out.terminated()[i] || out.truncated()[i];
            let next = if ended { out.final_obs(i).unwrap() } else { obs };
            for m in [&mut raw, &mut lz4] {
                m.push(i, action, out.rewards()[i] as f32, out.terminated()[i], next).unwrap();
                if ended {
                    m.begin(i, obs).unwrap();
                }
            }
        }
        if raw.sampleable_len() > 0 {
            raw.sample(32, &mut a).unwrap();
            lz4.sample(32, &mut b).unwrap();
            assert!(a.obs == b.obs && a.next_obs == b.next_obs, "step {t}: sampled stacks differ");
            assert_eq!(
                (&a.rewards, &a.discounts, &a.indices),
                (&b.rewards, &b.discounts, &b.indices)
            );
            assert_eq!(a.weights, b.weights);
            let e: Vec<f32> = (0..32).map(|r| a.rewards[r] - 0.01 * r as f32).collect();
            raw.update_priorities(&a, &e).unwrap();
            lz4.update_priorities(&b, &e).unwrap();
        }
        if t % 100 == 99 || t + 1 == steps {
            let mut x = SampleBuffers::new(layout, 1);
            let mut y = SampleBuffers::new(layout, 1);
            for i in 0..num_envs {
                assert_eq!(raw.len_of(i), lz4.len_of(i));
                for k in 0..raw.len_of(i).saturating_sub(options.n_step - 1) {
                    raw.read(i, k, 0, &mut x);
                    lz4.read(i, k, 0, &mut y);
                    assert!(x.obs == y.obs && x.next_obs == y.next_obs, "env {i} transition {k}");
                }
            }
        }
    }
    // Saved and loaded (its arena spans many blocks), the compressed memory samples on as the
    // uncompressed one.
    let mut bytes = Vec::new();
    lz4.save(&mut bytes).unwrap();
    let mut loaded =
        ReplayMemory::with_options(layout, capacity, num_envs, Rng::new(0, 0), lz4_options)
            .unwrap();
    loaded.load(&mut bytes.as_slice()).unwrap();
    for _ in 0..50 {
        raw.sample(32, &mut a).unwrap();
        loaded.sample(32, &mut b).unwrap();
        assert!(a.obs == b.obs && a.next_obs == b.next_obs, "loaded memory samples differently");
        assert_eq!((&a.rewards, &a.weights, &a.indices), (&b.rewards, &b.weights, &b.indices));
    }
    let planes: u64 = (0..num_envs).map(|i| raw.planes_pushed(i)).sum();
    eprintln!(
        "{preset:?}: {planes} planes, {} held transitions; raw {} bytes, lz4 {} bytes ({:.3})",
        raw.len(),
        raw.bytes(),
        lz4.bytes(),
        lz4.bytes() as f64 / raw.bytes() as f64
    );
}

#[test]
fn lz4_memories_hold_and_sample_the_same_sliding_stacks() {
    run(EnvPreset::CleanRl, 2, 400, 1_200, ReplayOptions::default());
}

#[test]
fn lz4_memories_hold_and_sample_the_same_report_stacks_with_n_step_and_priorities() {
    let options = ReplayOptions {
        n_step: 3,
        gamma: 0.99,
        priority: Some(PriorityOptions { alpha: 0.5, eps: 1e-6 }),
        compression: Compression::None,
    };
    run(EnvPreset::Report, 1, 300, 900, options);
}
