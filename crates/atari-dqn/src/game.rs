//! `--game ID` / `--rom PATH`, shared by every command that runs a game.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use atari_roms::{GameId, Rom, RomDir};
use clap::Args;

use crate::roms::rom_dir;

#[derive(Args, Debug, Clone)]
pub struct GameArgs {
    /// Game by ALE's ROM id (`breakout`, `ms_pacman`, any case) or by a Gymnasium id as ale-py
    /// 0.12.1 registers it (`ALE/MsPacman-v5`, `MsPacman-v4`, `MsPacmanNoFrameskip-v4`, ...;
    /// `train` and `eval` then use that id's frameskip and sticky actions); installed on demand.
    #[arg(long, value_name = "ID", conflicts_with = "rom")]
    pub game: Option<String>,
    /// Game from a ROM file instead.
    #[arg(long, value_name = "PATH")]
    pub rom: Option<PathBuf>,
    /// Accept a --rom whose MD5 is not one ALE supports (it then has no reward or terminal).
    #[arg(long)]
    pub allow_unknown_rom: bool,
}

/// `--mode N --difficulty N`: one of the game's modes and difficulties (Machado et al.
/// 2018's flavours, ALE's `setMode`/`setDifficulty`).
#[derive(Args, Debug, Clone, Default)]
pub struct ModeArgs {
    /// Game mode (one of the game's; a wrong one is refused with the list) [default: the
    /// game's default mode].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(0..), allow_negative_numbers = true)]
    pub mode: Option<u32>,
    /// Difficulty switches (one of the game's) [default: 0].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(0..), allow_negative_numbers = true)]
    pub difficulty: Option<u32>,
}

/// Whether ALE's game layer has the game's rules (reward, lives, game over) for this ROM.
pub fn has_rules(rom: &Rom) -> bool {
    ale::games::for_md5(&rom.md5).is_some()
}

/// How a message names a ROM: its ALE id, else its file.
pub fn rom_name(rom: &Rom) -> String {
    rom.info.map_or_else(|| rom.path.display().to_string(), |i| i.id.to_string())
}

/// The note `emulate` and `observe` print once for a ROM without rules, which they play all
/// the same.
pub fn note_if_without_rules(rom: &Rom) {
    if !has_rules(rom) {
        say!(
            "note: {} has no game rules here: reward is always 0 and the game never ends",
            rom_name(rom)
        );
    }
}

/// Refuses, for `command` (train, eval), a ROM without rules: its reward would always be 0
/// and its games would never end.
pub fn require_rules(rom: &Rom, command: &str) -> Result<()> {
    if !has_rules(rom) {
        bail!(
            "{} has no game rules here (no reward, lives or game over), so {command} cannot use \
             it: its reward would always be 0 and its games would never end; pick a game marked \
             trainable in `atari-dqn roms list` (emulate and observe play any ROM)",
            rom_name(rom)
        );
    }
    Ok(())
}

impl GameArgs {
    /// The `--game` id read as [`atari_roms::parse_game_id`] reads it (`None` without --game).
    pub fn game_id(&self) -> Result<Option<GameId>> {
        Ok(self.game.as_deref().map(atari_roms::parse_game_id).transpose()?)
    }

    /// Loads the chosen ROM, installing ALE's ROMs first when the game is missing.
    pub fn load(&self) -> Result<Rom> {
        self.load_from(&rom_dir(None))
    }

    /// [`GameArgs::load`] with a --game installed into (and found in) `store`.
    pub fn load_from(&self, store: &RomDir) -> Result<Rom> {
        match (&self.game, &self.rom) {
            (Some(id), None) => Ok(store.load_or_install(id, |msg| say!("note: {msg}"))?),
            (None, Some(path)) => Ok(atari_roms::load_path(path, self.allow_unknown_rom)?),
            _ => bail!("choose a game with --game ID (see `atari-dqn roms list`) or --rom PATH"),
        }
    }

    /// The ROM of --game/--rom, else the installed ROM of the configured game id.
    pub fn load_or_configured(&self, configured: &str) -> Result<Rom> {
        if self.game.is_none() && self.rom.is_none() {
            let with_id = GameArgs { game: Some(configured.to_string()), ..self.clone() };
            return with_id.load();
        }
        self.load()
    }

    /// The ROM a run trained on: its recorded file (or the `--rom` given instead, which must be
    /// the same ROM), else the installed ROM of its game id.
    pub fn load_for_run(&self, run: &dqn::Config) -> Result<Rom> {
        let Some(md5) = &run.rom_md5 else {
            let rom = self.load_or_configured(&run.game)?;
            if let Some(id) = rom.info.map(|i| i.id).filter(|id| *id != run.game) {
                bail!(
                    "{} is the ROM of `{id}`, but the run trains on `{}`",
                    rom.path.display(),
                    run.game
                );
            }
            return Ok(rom);
        };
        let path = match (&self.rom, &run.rom) {
            (Some(given), _) => given.clone(),
            (None, Some(recorded)) => PathBuf::from(recorded),
            (None, None) => bail!("the run's config.toml has rom_md5 but no rom; pass --rom PATH"),
        };
        let rom = atari_roms::load_path(&path, true).with_context(|| {
            format!(
                "the run trains on the ROM file {} (MD5 {md5}); pass --rom PATH with a copy of it",
                path.display()
            )
        })?;
        if rom.md5 != *md5 {
            bail!(
                "{} has MD5 {}, but the run trained on the ROM with MD5 {md5}; pass --rom PATH \
                 with that ROM",
                path.display(),
                rom.md5
            );
        }
        Ok(rom)
    }
}
