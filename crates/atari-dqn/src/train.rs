//! `atari-dqn train`: a DQN run from a preset, or the continuation of one.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use atari_env::{AtariConfig, RomImage};
use atari_roms::GameId;
use clap::Args;
use dqn::{AtariVector, Catch, Config, EnvPreset, Finish, ProgressBar, Trainer, TrainingEnv};

use crate::game::{require_rules, GameArgs};
use crate::signals::StopSignals;

#[derive(Args)]
pub struct TrainArgs {
    #[command(flatten)]
    game: GameArgs,
    /// Preset from configs/ (report-run1, report-run2, report-deepmind, report-experimental,
    /// report-more-replay, report-no-frame-selection, report-no-target, report-punish, nature,
    /// cleanrl, sb3-zoo, rainbow, c51, der, der-dopamine).
    #[arg(long, default_value = dqn::DEFAULT_PRESET, conflicts_with = "resume")]
    preset: String,
    /// A TOML file whose keys replace the preset's.
    #[arg(long, value_name = "FILE", conflicts_with = "resume")]
    config: Option<PathBuf>,
    /// Where the run writes its files [default: runs/<game>-<preset>-<unix time>, with -2,
    /// -3, ... when that exists].
    #[arg(long, value_name = "DIR", conflicts_with = "resume")]
    run_dir: Option<PathBuf>,
    /// With --run-dir: start afresh in a directory that holds a run, deleting that run's
    /// checkpoints, logs and models (nothing else: a directory with other files is refused).
    #[arg(long, requires = "run_dir")]
    restart: bool,
    /// Override a config key (repeatable), e.g. --set total_steps=20000.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Continue the run in RUN_DIR from its newest complete checkpoint (with --set
    /// total_steps=N to extend a finished run).
    #[arg(long, value_name = "RUN_DIR")]
    resume: Option<PathBuf>,
    /// Save the replay memory in checkpoints, for exact resumes (files as large as the memory).
    #[arg(long)]
    save_replay: bool,
    /// Print the resolved configuration and exit.
    #[arg(long)]
    print_config: bool,
}

pub fn run(args: TrainArgs) -> Result<ExitCode> {
    // First, so that a signal while the run is being set up is not the default kill.
    let signals = StopSignals::install("finishing the step and writing a checkpoint")?;
    let mut overrides = args.set.clone();
    if args.save_replay {
        overrides.push("save_replay=true".into());
    }
    if let Some(dir) = &args.resume {
        let path = dir.join("config.toml");
        let text = std::fs::read_to_string(&path).with_context(|| {
            format!("cannot read {}: is {} a run directory?", path.display(), dir.display())
        })?;
        let saved = Config::from_toml(&text).with_context(|| {
            format!(
                "{} is damaged; repair it, or start afresh with `atari-dqn train --run-dir {} \
                 --restart`",
                path.display(),
                dir.display()
            )
        })?;
        if let Some(id) = args.game.game_id()? {
            if id.rom.id != saved.game {
                bail!(
                    "{} trains `{}`, not `{}`; leave out --game to resume it",
                    dir.display(),
                    saved.game,
                    id.rom.id
                );
            }
            let mut with_id = saved.clone();
            apply_game_id(&mut with_id, &id, &mut Default::default())?;
            if with_id != saved {
                bail!(
                    "{} was not trained on {}'s settings ({}); leave out --game to resume it",
                    dir.display(),
                    id.canonical(),
                    with_id
                        .differences(&saved)
                        .into_iter()
                        .map(|(k, (id_value, run_value))| format!(
                            "{k} {id_value}, the run's {run_value}"
                        ))
                        .collect::<Vec<_>>()
                        .join("; ")
                );
            }
        }
        return match saved.env_preset {
            EnvPreset::Catch => {
                train(resume(dir, &overrides, |c| Ok(Catch::new(c.num_envs)))?, &signals)
            }
            _ => {
                let rom = args.game.load_for_run(&saved)?;
                require_rules(&rom, "train")?;
                train(resume(dir, &overrides, |c| atari(&rom, c))?, &signals)
            }
        };
    }
    let mut config = Config::preset(&args.preset)?;
    // Where each value comes from, for --print-config.
    let mut sources = Config::preset_sources(&args.preset)?;
    if let Some(file) = &args.config {
        let text = crate::output::read_input(file, dqn::config::MAX_CONFIG_BYTES, "config")?;
        config.merge_toml(&text).with_context(|| format!("in {}", file.display()))?;
        for k in dqn::config::keys_of(&text) {
            sources.insert(k, format!("--config {}", file.display()));
        }
    }
    let game_id = args.game.game_id()?;
    if let Some(id) = &game_id {
        apply_game_id(&mut config, id, &mut sources)?;
    }
    config.apply_overrides(&overrides)?;
    for o in &overrides {
        if let Some((k, _)) = o.split_once('=') {
            let how =
                if o == "save_replay=true" && args.save_replay { "--save-replay" } else { "--set" };
            sources.insert(k.trim().to_string(), how.into());
        }
    }
    let rom = match config.env_preset {
        EnvPreset::Catch => None,
        _ => {
            let rom = args.game.load_or_configured(&config.game)?;
            require_rules(&rom, "train")?;
            if let Some(base) = config.base_env() {
                base.check_game(&rom.md5)?;
            }
            record_rom(&mut config, &rom, args.game.rom.as_deref())?;
            if args.game.rom.is_some() {
                for k in ["game", "rom", "rom_md5"] {
                    sources.insert(k.into(), "--rom".into());
                }
            }
            Some(rom)
        }
    };
    if args.print_config {
        print!("{}", with_sources(&config.to_toml_complete(), &sources));
        return Ok(ExitCode::SUCCESS);
    }
    if let Some(line) = game_id.as_ref().and_then(AtariConfig::describe_id) {
        say!("{line}");
    }
    for w in config.warnings() {
        say!("warning: {w}");
    }
    let (dir, claimed) = match &args.run_dir {
        Some(dir) => (dir.clone(), false),
        None => {
            let now = std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_secs());
            let name = if config.env_preset == EnvPreset::Catch { "catch" } else { &config.game };
            let base = format!("{name}-{}-{now}", args.preset);
            (dqn::claim_run_dir(Path::new("runs"), &base)?, true)
        }
    };
    let result = match rom {
        None => {
            let env = Catch::new(config.num_envs);
            check_memory(&config, env.layout())
                .and_then(|()| begin(config, env, &dir, args.restart))
                .map_err(anyhow::Error::from)
                .and_then(|t| train(t, &signals))
        }
        Some(rom) => atari(&rom, &config)
            .and_then(|env| {
                check_memory(&config, env.layout())?;
                begin(config, env, &dir, args.restart)
            })
            .map_err(anyhow::Error::from)
            .and_then(|t| train(t, &signals)),
    };
    if result.is_err() && claimed {
        remove_if_unused(&dir);
    }
    result
}

/// Sets the game of `--game ID` and, for a Gymnasium id, the base-env keys it implies
/// (`frameskip`, `repeat_action_probability`, `max_num_frames_per_episode`: what ale-py
/// registers the id with), each with the source `--game ID` for `--print-config`. An ALE id
/// sets only the game: the preset's base env stays as it is.
fn apply_game_id(
    config: &mut Config,
    id: &GameId,
    sources: &mut std::collections::BTreeMap<String, String>,
) -> Result<()> {
    let mut overrides = vec![format!("game={}", id.rom.id)];
    if let Some(base) = AtariConfig::registered(id) {
        overrides.push(format!("frameskip={}", base.frameskip));
        overrides.push(format!("repeat_action_probability={}", base.repeat_action_probability));
        if let Some(n) = base.max_num_frames_per_episode {
            overrides.push(format!("max_num_frames_per_episode={n}"));
        }
    }
    config.apply_overrides(&overrides).with_context(|| format!("--game {}", id.canonical()))?;
    let source = match id.flavour {
        None => "--game".to_string(),
        Some(_) => format!("--game {}", id.canonical()),
    };
    for o in &overrides {
        let key = o.split_once('=').map_or(o.as_str(), |(k, _)| k);
        sources.insert(key.to_string(), source.clone());
    }
    Ok(())
}

/// A default run directory that the run could not start in holds at most its lock: it goes,
/// so that failed starts leave no empty runs behind.
fn remove_if_unused(dir: &Path) {
    let unused = std::fs::read_dir(dir)
        .map(|entries| entries.flatten().all(|e| e.file_name() == "lock"))
        .unwrap_or(false);
    if unused {
        let _ = std::fs::remove_dir_all(dir);
    }
}

/// The configuration's TOML with each line's source as a comment (`# preset report-punish`,
/// `# base report-run1`, `# --config FILE`, `# --set`, or `# default` for a key no preset
/// or option set).
fn with_sources(toml: &str, sources: &std::collections::BTreeMap<String, String>) -> String {
    let width = toml.lines().map(str::len).max().unwrap_or(0);
    let mut out = String::new();
    for line in toml.lines() {
        let key = line.split_once(" = ").map(|(k, _)| k.trim());
        match key.and_then(|k| sources.get(k)) {
            Some(source) => out.push_str(&format!("{line:<width$}  # {source}\n")),
            None if key.is_some() => out.push_str(&format!("{line:<width$}  # default\n")),
            None => out.push_str(&format!("{line}\n")),
        }
    }
    out
}

fn begin<E: TrainingEnv>(
    config: Config,
    env: E,
    dir: &Path,
    restart: bool,
) -> Result<Trainer<E>, dqn::DqnError> {
    if restart {
        Trainer::restart(config, env, dir)
    } else {
        Trainer::new(config, env, dir)
    }
}

/// Records in the config which ROM a run trains on: its ALE id, and for a ROM given as a file
/// its path and MD5, so that a resume and `eval` load that same file.
fn record_rom(config: &mut Config, rom: &atari_roms::Rom, given: Option<&Path>) -> Result<()> {
    match rom.info {
        Some(info) => config.game = info.id.to_string(),
        None => {
            config.game =
                rom.path.file_stem().map_or("rom".into(), |s| s.to_string_lossy().into_owned())
        }
    }
    if let Some(path) = given {
        let path = std::fs::canonicalize(path)
            .with_context(|| format!("cannot resolve the ROM path {}", path.display()))?;
        // config.toml is text: a path it cannot hold exactly would not be found again.
        let Some(text) = path.to_str() else {
            bail!(
                "the ROM path {} is not UTF-8 text, which config.toml cannot record exactly (a \
                 resume and `eval` would not find it); rename the file, or link to it under a \
                 UTF-8 name",
                path.display()
            );
        };
        config.rom = Some(text.to_string());
        config.rom_md5 = Some(rom.md5.clone());
    }
    Ok(())
}

fn atari(rom: &atari_roms::Rom, c: &Config) -> Result<AtariVector, dqn::DqnError> {
    let Some(preset) = c.env_preset.atari() else {
        return Err(dqn::DqnError::Config(format!("{} is not an Atari preset", c.env_preset)));
    };
    let base = c.base_env().unwrap_or_else(|| preset.base_config());
    let env = AtariVector::with_base(
        &RomImage::from(rom),
        preset,
        &base,
        c.num_envs,
        c.threads,
        c.fire_starts,
    )?;
    if let Some(note) = env.fire_starts_note() {
        say!("note: {note}");
    }
    Ok(env)
}

fn resume<E: TrainingEnv>(
    dir: &Path,
    overrides: &[String],
    make_env: impl FnOnce(&Config) -> Result<E, dqn::DqnError>,
) -> Result<Trainer<E>> {
    let make_env = |c: &Config| {
        let env = make_env(c)?;
        check_memory(c, env.layout())?;
        Ok(env)
    };
    let trainer = Trainer::resume(dir, overrides, make_env, &mut |note| say!("note: {note}"))?;
    for w in trainer.config().warnings() {
        say!("warning: {w}");
    }
    say!("resuming {} at step {}", dir.display(), trainer.step());
    Ok(trainer)
}

/// Refuses a replay memory larger than the machine's memory, and warns when it will not fit in
/// the memory free now: it fills gradually, so the run would only fail hours later.
fn check_memory(c: &Config, layout: dqn::ObsLayout) -> Result<(), dqn::DqnError> {
    let options = c.replay_options();
    let need = dqn::ReplayMemory::bytes_when_full_with(layout, c.buffer_size, c.num_envs, &options);
    let meminfo = std::fs::read_to_string("/proc/meminfo").unwrap_or_default();
    let field = |name: &str| {
        let line = meminfo.lines().find(|l| l.starts_with(name))?;
        line.split_whitespace().nth(1)?.parse::<u64>().ok().map(|kb| kb * 1024)
    };
    let compressed = options.compression == dqn::Compression::Lz4;
    let what = format!(
        "the replay memory will take {}{:.1} GB when full ({} transitions of {} planes of {}x{} \
         each{})",
        if compressed { "about " } else { "" },
        need as f64 / 1e9,
        c.buffer_size,
        layout.planes_per_step,
        layout.height,
        layout.width,
        if compressed {
            format!(
                ", LZ4-compressed to an assumed {:.0}% of their size; Atari frames usually \
                 compress further",
                100.0 * dqn::replay::LZ4_ASSUMED_RATIO
            )
        } else {
            String::new()
        }
    );
    let remedy = if compressed {
        "lower buffer_size"
    } else {
        "lower buffer_size, or set replay_compression = \"lz4\" (the same stacks in a fraction \
         of the memory)"
    };
    if let Some(total) = field("MemTotal:").filter(|&t| need > t) {
        return Err(dqn::DqnError::Config(format!(
            "{what}, more than this machine's {:.1} GB of memory; {remedy}",
            total as f64 / 1e9
        )));
    }
    if let Some(available) = field("MemAvailable:").filter(|&a| need > a) {
        say!("warning: {what}, more than the {:.1} GB available; {remedy}", available as f64 / 1e9);
    }
    Ok(())
}

/// Runs the loop until the end or a stop signal; a run stopped by a signal exits with 128 + the
/// signal's number (130 for Ctrl-C, 143 for SIGTERM, 129 for SIGHUP), as a shell reports a
/// process the signal killed, so that scripts do not read it as finished.
fn train<E: TrainingEnv>(mut trainer: Trainer<E>, signals: &StopSignals) -> Result<ExitCode> {
    let c = trainer.config();
    say!(
        "training {} ({} env) for {} steps in {} ({} matrix products, {} threads)",
        if c.env_preset == EnvPreset::Catch { "catch".to_string() } else { c.game.clone() },
        c.env_preset,
        c.total_steps,
        trainer.dir().display(),
        qnet::kernels::active(),
        c.threads
    );
    if c.capture_video {
        say!(
            "videos: one evaluation game every {} steps, into {}",
            c.video_every,
            trainer.dir().join(dqn::videos::VIDEO_DIR).display()
        );
    }
    let summary = trainer
        .run_noting_stop(signals.flag(), &mut ProgressBar::new(), &mut || signals.announce())?;
    let best = summary.best_score.map_or("-".into(), |b| format!("{b}"));
    let how = match summary.finish {
        Finish::Completed => "finished",
        Finish::Interrupted => "stopped",
    };
    say!(
        "{how} at step {} ({} updates, {} games, best score {best}); checkpoint {}",
        summary.step,
        summary.updates,
        summary.games,
        summary.checkpoint.display()
    );
    if summary.finish == Finish::Interrupted {
        say!("continue with: atari-dqn train --resume {}", trainer.dir().display());
        return Ok(ExitCode::from(signals.exit_status()));
    }
    Ok(ExitCode::SUCCESS)
}
