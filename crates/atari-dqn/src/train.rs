//! `atari-dqn train`: a DQN run from a preset, or the continuation of one.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use anyhow::{bail, Context, Result};
use atari_env::RomImage;
use clap::Args;
use dqn::{AtariVector, Catch, Config, EnvPreset, Environment, Finish, ProgressBar, Trainer};

use crate::game::GameArgs;

#[derive(Args)]
pub struct TrainArgs {
    #[command(flatten)]
    game: GameArgs,
    /// Preset from configs/ (report-run1, report-run2, report-deepmind, report-experimental,
    /// report-more-replay, report-no-frame-selection, report-no-target, report-punish, nature,
    /// cleanrl, sb3-zoo).
    #[arg(long, default_value = dqn::DEFAULT_PRESET, conflicts_with = "resume")]
    preset: String,
    /// A TOML file whose keys replace the preset's.
    #[arg(long, value_name = "FILE", conflicts_with = "resume")]
    config: Option<PathBuf>,
    /// Where the run writes its files [default: runs/<game>-<preset>-<unix time>].
    #[arg(long, value_name = "DIR", conflicts_with = "resume")]
    run_dir: Option<PathBuf>,
    /// Override a config key (repeatable), e.g. --set total_steps=20000.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Continue the run in RUN_DIR from its latest checkpoint (with --set total_steps=N to
    /// extend a finished run).
    #[arg(long, value_name = "RUN_DIR")]
    resume: Option<PathBuf>,
    /// Save the replay memory in checkpoints, for exact resumes (files as large as the memory).
    #[arg(long)]
    save_replay: bool,
    /// Print the resolved configuration and exit.
    #[arg(long)]
    print_config: bool,
}

/// Stops the loop after the current step on SIGINT or SIGTERM; a second signal exits at once.
fn stop_flag() -> Result<Arc<AtomicBool>> {
    let flag = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register_conditional_shutdown(sig, 130, Arc::clone(&flag))
            .context("cannot install the signal handler")?;
        signal_hook::flag::register(sig, Arc::clone(&flag))
            .context("cannot install the signal handler")?;
    }
    Ok(flag)
}

pub fn run(args: TrainArgs) -> Result<()> {
    let mut overrides = args.set.clone();
    if args.save_replay {
        overrides.push("save_replay=true".into());
    }
    if let Some(dir) = &args.resume {
        let saved =
            Config::from_toml(&std::fs::read_to_string(dir.join("config.toml")).with_context(
                || format!("{} is not a run directory (no config.toml)", dir.display()),
            )?)?;
        if let Some(id) = args.game.game.as_deref().filter(|id| *id != saved.game) {
            bail!(
                "{} trains `{}`, not `{id}`; leave out --game to resume it",
                dir.display(),
                saved.game
            );
        }
        return match saved.env_preset {
            EnvPreset::Catch => resume(dir, &overrides, |c| Ok(Catch::new(c.num_envs))),
            _ => {
                let rom = load_rom(&args.game, &saved.game)?;
                resume(dir, &overrides, |c| atari(&rom, c))
            }
        };
    }
    let mut config = Config::preset(&args.preset)?;
    if let Some(file) = &args.config {
        let text = std::fs::read_to_string(file)
            .with_context(|| format!("cannot read {}", file.display()))?;
        config.merge_toml(&text).with_context(|| format!("in {}", file.display()))?;
    }
    if let Some(id) = &args.game.game {
        config.apply_overrides(&[format!("game={id}")])?;
    }
    config.apply_overrides(&overrides)?;
    let rom = match config.env_preset {
        EnvPreset::Catch => None,
        _ => {
            let rom = load_rom(&args.game, &config.game)?;
            if let Some(info) = rom.info {
                config.game = info.id.to_string();
            }
            Some(rom)
        }
    };
    if args.print_config {
        print!("{}", config.to_toml());
        return Ok(());
    }
    let dir = args.run_dir.clone().unwrap_or_else(|| {
        let now = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs());
        let name = if config.env_preset == EnvPreset::Catch { "catch" } else { &config.game };
        PathBuf::from("runs").join(format!("{name}-{}-{now}", args.preset))
    });
    match rom {
        None => {
            let env = Catch::new(config.num_envs);
            check_memory(&config, env.layout());
            train(Trainer::new(config, env, &dir)?)
        }
        Some(rom) => {
            let env = atari(&rom, &config)?;
            check_memory(&config, env.layout());
            train(Trainer::new(config, env, &dir)?)
        }
    }
}

fn load_rom(game: &GameArgs, configured: &str) -> Result<atari_roms::Rom> {
    if game.game.is_none() && game.rom.is_none() {
        let with_id = GameArgs { game: Some(configured.to_string()), ..game.clone() };
        return with_id.load();
    }
    game.load()
}

fn atari(rom: &atari_roms::Rom, c: &Config) -> Result<AtariVector, dqn::DqnError> {
    let preset = c.env_preset.atari().expect("an Atari preset");
    AtariVector::new(&RomImage::from(rom), preset, c.num_envs, c.threads, c.fire_starts)
}

fn resume<E: Environment>(
    dir: &Path,
    overrides: &[String],
    make_env: impl FnOnce(&Config) -> Result<E, dqn::DqnError>,
) -> Result<()> {
    let make_env = |c: &Config| {
        let env = make_env(c)?;
        check_memory(c, env.layout());
        Ok(env)
    };
    let trainer = Trainer::resume(dir, overrides, make_env, &mut |note| eprintln!("note: {note}"))?;
    eprintln!("resuming {} at step {}", dir.display(), trainer.step());
    train(trainer)
}

/// Warns when the replay memory will not fit in the memory the machine has free: it fills
/// gradually, so the run would only fail hours later.
fn check_memory(c: &Config, layout: dqn::ObsLayout) {
    let need = dqn::ReplayMemory::bytes_when_full(layout, c.buffer_size, c.num_envs);
    let available = std::fs::read_to_string("/proc/meminfo").ok().and_then(|m| {
        let line = m.lines().find(|l| l.starts_with("MemAvailable:"))?;
        line.split_whitespace().nth(1)?.parse::<u64>().ok().map(|kb| kb * 1024)
    });
    if let Some(available) = available.filter(|&a| need > a) {
        eprintln!(
            "warning: the replay memory will take {:.1} GB when full ({} transitions of {} planes \
             of {}x{} each), more than the {:.1} GB available; lower buffer_size",
            need as f64 / 1e9,
            c.buffer_size,
            layout.planes_per_step,
            layout.height,
            layout.width,
            available as f64 / 1e9
        );
    }
}

fn train<E: Environment>(mut trainer: Trainer<E>) -> Result<()> {
    let stop = stop_flag()?;
    let c = trainer.config();
    if trainer.step() >= c.total_steps {
        bail!(
            "the run is already at step {} of total_steps = {}; resume with --set total_steps=N \
             (N larger) to extend it",
            trainer.step(),
            c.total_steps
        );
    }
    eprintln!(
        "training {} ({} env) for {} steps in {}",
        if c.env_preset == EnvPreset::Catch { "catch".to_string() } else { c.game.clone() },
        c.env_preset,
        c.total_steps,
        trainer.dir().display()
    );
    let summary = trainer.run(&stop, &mut ProgressBar::new())?;
    let best = summary.best_score.map_or("-".into(), |b| format!("{b}"));
    let how = match summary.finish {
        Finish::Completed => "finished",
        Finish::Interrupted => "stopped",
    };
    eprintln!(
        "{how} at step {} ({} updates, {} games, best score {best}); checkpoint {}",
        summary.step,
        summary.updates,
        summary.games,
        summary.checkpoint.display()
    );
    if summary.finish == Finish::Interrupted {
        eprintln!("continue with: atari-dqn train --resume {}", trainer.dir().display());
    }
    Ok(())
}
