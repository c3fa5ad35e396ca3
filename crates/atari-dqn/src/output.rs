//! Writing results to standard output.

use std::io::{self, Write};

use anyhow::{Context, Result};

/// Writes `text` to stdout. A closed pipe (`atari-dqn roms list | head`) is the reader saying it
/// has seen enough, so it ends the program quietly instead of being reported as an error.
pub fn emit(text: &str) -> Result<()> {
    let mut out = io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Err(e) if e.kind() == io::ErrorKind::BrokenPipe => std::process::exit(0),
        r => r.context("cannot write to standard output"),
    }
}
