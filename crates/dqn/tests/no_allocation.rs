//! Once warm, the training loop allocates nothing per step: acting, stepping, storing, game
//! logs, sampling, updates and target copies. This binary counts every allocation of the
//! process through a wrapping global allocator (and holds one test, so that nothing else
//! allocates while it measures).

use std::sync::atomic::AtomicBool;

use alloc_count::allocations_during;
use dqn::{Catch, Config, ProgressBar, Trainer};

#[global_allocator]
static GLOBAL: alloc_count::Counting = alloc_count::Counting;

#[test]
fn the_warm_training_loop_does_not_allocate() {
    let counted = allocations_during(|| drop(std::hint::black_box(vec![1u8; 64])));
    assert!(counted > 0, "the counter counts");
    let mut c = Config::preset("report-run1").unwrap();
    // Rows of the logs (which write the best model when it improved) and checkpoints allocate;
    // they come every thousands of steps, so they are kept out of the measured window.
    c.apply_overrides(&[
        "env_preset=catch",
        "network=tiny",
        "fire_starts=0",
        "total_steps=6000",
        "buffer_size=1000",
        "learning_starts=300",
        "train_frequency=2",
        "target_update=100",
        "exploration_steps=4000",
        "num_envs=2",
        "checkpoint_every=100000",
        "log_every_updates=100000",
    ])
    .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let mut t = Trainer::new(c, Catch::new(2), dir.path()).unwrap();
    let stop = AtomicBool::new(false);
    let mut quiet = ProgressBar::with(false);
    // Warm up past learning starts and the first wrap of the replay rings.
    t.train_until(2_000, &stop, &mut quiet).unwrap();
    let n = allocations_during(|| {
        t.train_until(5_000, &stop, &mut quiet).unwrap();
    });
    assert!(t.learner().updates() > 2_000);
    assert_eq!(n, 0, "{n} allocations in 3,000 warm steps");
}
