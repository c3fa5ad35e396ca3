//! Writing results to standard output.

use std::io::{self, Write};
use std::path::Path;

use anyhow::{bail, Context, Result};

/// Writes `text` to stdout. A closed pipe (`atari-dqn roms list | head`) is the reader saying it
/// has seen enough, so it ends the program quietly instead of being reported as an error.
pub fn emit(text: &str) -> Result<()> {
    let mut out = io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Err(e) if e.kind() == io::ErrorKind::BrokenPipe => std::process::exit(0),
        r => r.context("cannot write to standard output"),
    }
}

/// The largest `--actions` file: 64 MiB, some 20 million actions.
pub const MAX_ACTIONS_BYTES: u64 = 64 << 20;

/// Reads an input file whole (`--actions`, `--config`), refusing one larger than `limit`
/// bytes (a device like `/dev/zero` included) with what `what` can be at most.
pub fn read_input(path: &Path, limit: u64, what: &str) -> Result<String> {
    durable::read_bounded_to_string(path, limit)
        .with_context(|| format!("cannot read the {what} {}", path.display()))
}

/// Writes `out` with what `fill` writes ([`durable::Output`]): a regular file (or a new name,
/// or the target of a symbolic link) through a temporary file beside it that is renamed over
/// it only once complete, so that a full disk, an error or a kill leaves the old file (or
/// none), never a truncated one under the real name; a FIFO, a device, `/dev/stdout` or `-`
/// is written in order and never replaced. `input` (`--actions`) is the file the output is
/// made from; an `out` that is the same file would destroy it, so it is refused before
/// anything is written. A stream whose reader closed it (`| head`) ends the program quietly,
/// as [`emit`] does.
pub fn write_atomically(
    out: &Path,
    input: &Path,
    fill: impl FnOnce(&mut durable::Output) -> Result<()>,
) -> Result<()> {
    if durable::same_file(out, input) {
        bail!(
            "--out {} is the --actions file itself, which writing would destroy; choose another \
             --out",
            out.display()
        );
    }
    let mut file =
        durable::Output::create(out).with_context(|| format!("cannot create {}", out.display()))?;
    let filled = fill(&mut file);
    if file.reader_closed() {
        std::process::exit(0);
    }
    filled.with_context(|| format!("cannot write {}", out.display()))?;
    match file.commit() {
        Err(e) if e.kind() == io::ErrorKind::BrokenPipe => std::process::exit(0),
        r => r.with_context(|| format!("cannot write {}", out.display())),
    }
}
