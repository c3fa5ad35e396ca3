//! `--game ID` / `--rom PATH`, shared by every command that runs a game.

use std::path::PathBuf;

use anyhow::{bail, Result};
use atari_roms::Rom;
use clap::Args;

use crate::roms::rom_dir;

#[derive(Args, Debug, Clone)]
pub struct GameArgs {
    /// Game by ALE's ROM id (`breakout`, `pong`, ...); installed on demand.
    #[arg(long, value_name = "ID", conflicts_with = "rom")]
    pub game: Option<String>,
    /// Game from a ROM file instead.
    #[arg(long, value_name = "PATH")]
    pub rom: Option<PathBuf>,
    /// Accept a --rom whose MD5 is not one ALE supports (it then has no reward or terminal).
    #[arg(long)]
    pub allow_unknown_rom: bool,
}

impl GameArgs {
    /// Loads the chosen ROM, installing ALE's ROMs first when the game is missing.
    pub fn load(&self) -> Result<Rom> {
        match (&self.game, &self.rom) {
            (Some(id), None) => {
                let store = rom_dir(None);
                Ok(store.load_or_install(id, |msg| eprintln!("note: {msg}"))?)
            }
            (None, Some(path)) => Ok(atari_roms::load_path(path, self.allow_unknown_rom)?),
            _ => bail!("choose a game with --game ID (see `atari-dqn roms list`) or --rom PATH"),
        }
    }
}
