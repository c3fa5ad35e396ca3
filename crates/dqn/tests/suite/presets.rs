//! Every shipped preset trains on a real game, and the report's variant experiments do what
//! their names say: a punishment on each lost life, and targets from the online network.

use std::sync::atomic::AtomicBool;

use atari_env::RomImage;
use dqn::{AtariVector, Config, ProgressBar, SampleBuffers, Trainer, PRESETS};

fn rom() -> RomImage {
    RomImage::from(&test_support::rom("breakout"))
}

/// A preset on a budget a test can afford, trained in `dir`.
fn trained(preset: &str, extra: &[&str], dir: &std::path::Path) -> Trainer<AtariVector> {
    let mut c = Config::preset(preset).unwrap();
    let mut settings = vec![
        "total_steps=96",
        "learning_starts=48",
        "buffer_size=400",
        "checkpoint_every=1000000",
        "log_every_updates=4",
    ];
    settings.extend_from_slice(extra);
    c.apply_overrides(&settings).unwrap();
    let preset_env = c.env_preset.atari().expect("an Atari preset");
    let env = AtariVector::new(&rom(), preset_env, c.num_envs, c.threads, c.fire_starts).unwrap();
    let mut t = Trainer::new(c, env, dir).unwrap();
    let until = t.config().total_steps;
    t.train_until(until, &AtomicBool::new(false), &mut ProgressBar::with(false)).unwrap();
    t
}

#[test]
fn every_preset_trains_on_breakout() {
    for (name, _) in PRESETS {
        let dir = tempfile::tempdir().unwrap();
        let t = trained(name, &[], dir.path());
        assert_eq!(t.step(), 96, "{name}");
        assert!(t.learner().updates() >= 10, "{name}: {} updates", t.learner().updates());
        assert!(!t.replay().is_empty(), "{name}");
    }
}

/// (reward, done) of every stored transition of environment 0, oldest first.
fn transitions(t: &Trainer<AtariVector>) -> Vec<(f32, f32)> {
    let mem = t.replay();
    let mut out = SampleBuffers::new(mem.layout(), 1);
    (0..mem.len_of(0))
        .map(|k| {
            mem.read(0, k, 0, &mut out);
            (out.rewards[0], out.dones[0])
        })
        .collect()
}

#[test]
fn dqn_punish_costs_exactly_one_per_lost_life_and_changes_nothing_else() {
    // Long enough to lose lives, acting at random whatever is learnt (the two runs then act
    // alike).
    let budget = [
        "total_steps=400",
        "learning_starts=300",
        "buffer_size=400",
        "epsilon_start=1",
        "epsilon_end=1",
    ];
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let plain = transitions(&trained("report-run1", &budget, a.path()));
    let punished = transitions(&trained("report-punish", &budget, b.path()));
    assert_eq!(plain.len(), punished.len());
    let lost = plain.iter().filter(|(_, done)| *done == 1.0).count();
    assert!(lost >= 3, "the run should lose lives: {lost}");
    for (k, (&(r, done), &(p, done_p))) in plain.iter().zip(&punished).enumerate() {
        assert_eq!(done, done_p, "transition {k}");
        // With life_loss_terminal, a transition is done exactly when a life was lost.
        assert_eq!(p, r - done, "transition {k}");
    }
}

#[test]
fn without_a_target_network_the_targets_come_from_the_online_network() {
    let dir = tempfile::tempdir().unwrap();
    let t = trained("report-no-target", &["fire_starts=0"], dir.path());
    assert!(t.learner().updates() > 0);
    let (online, target) = (t.learner().online().params(), t.learner().target().params());
    assert!(online == target, "the target is the online network after every step");
    let dir = tempfile::tempdir().unwrap();
    let t = trained("report-run1", &["fire_starts=0"], dir.path());
    assert!(t.learner().online().params() != t.learner().target().params());
}

/// The games whose minimal action set has no NOOP, which no-op resets refuse (as SB3's
/// `NoopResetEnv` and Gymnasium's `AtariPreprocessing` assert).
const NO_NOOP: &[&str] = &["backgammon", "video_checkers"];

/// A few steps and at least one update of `preset` on `game`, or the reason it cannot start:
/// five steps past the learning start, one update where the preset updates every four steps
/// and four where it updates every step (the 1,560 cases are most of this suite's time).
fn starts_training(game: &str, preset: &str) -> Result<(), String> {
    let rom = test_support::rom(game);
    let mut c = Config::preset(preset).unwrap();
    let settings = [
        "total_steps=29",
        "learning_starts=24",
        "buffer_size=64",
        "batch_size=4",
        "threads=1",
        "checkpoint_every=1000000",
        "log_every_updates=1",
    ];
    c.apply_overrides(&settings).unwrap();
    c.game = game.to_string();
    let env_preset = c.env_preset.atari().expect("an Atari preset");
    let env = AtariVector::new(&RomImage::from(&rom), env_preset, c.num_envs, 1, c.fire_starts)
        .map_err(|e| e.to_string())?;
    let dir = tempfile::tempdir().unwrap();
    let mut t = Trainer::new(c, env, dir.path()).map_err(|e| e.to_string())?;
    let until = t.config().total_steps;
    t.train_until(until, &AtomicBool::new(false), &mut ProgressBar::with(false))
        .map_err(|e| e.to_string())?;
    if t.step() != until || t.learner().updates() == 0 {
        return Err(format!("{} steps, {} updates", t.step(), t.learner().updates()));
    }
    Ok(())
}

#[test]
fn every_game_starts_training_on_every_preset_that_supports_it() {
    let games = atari_roms::sets::named("all").expect("every game");
    assert_eq!(games.len(), 104);
    let failures: Vec<String> = std::thread::scope(|scope| {
        let workers: Vec<_> = games
            .chunks(games.len().div_ceil(2))
            .map(|part| {
                scope.spawn(move || {
                    let mut failures = Vec::new();
                    for game in part {
                        for (preset, _) in PRESETS {
                            let result = starts_training(game, preset);
                            let no_noop = NO_NOOP.contains(game)
                                && Config::preset(preset)
                                    .unwrap()
                                    .env_preset
                                    .atari()
                                    .is_some_and(|p| !p.is_report());
                            match (result, no_noop) {
                                (Ok(()), false) => {}
                                (Err(e), true) if e.contains("must be NOOP") => {}
                                (Ok(()), true) => failures
                                    .push(format!("{game} under {preset}: started without NOOP")),
                                (Err(e), _) => failures.push(format!("{game} under {preset}: {e}")),
                            }
                        }
                    }
                    failures
                })
            })
            .collect();
        workers.into_iter().flat_map(|w| w.join().expect("a worker")).collect()
    });
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
