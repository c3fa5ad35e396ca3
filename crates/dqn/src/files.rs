//! Durable writes with the trainer's errors: see the `durable` crate. A file is written under
//! a temporary name, synced, renamed over its final name, and its directory synced, so that a
//! crash or a full disk leaves either the old file or the new one, never a mix, and no
//! temporary file after an error.

use std::io::Write;
use std::path::Path;

pub use durable::Digest;

use crate::DqnError;

/// Syncs a directory, making the renames inside it durable.
pub fn sync_dir(dir: &Path) -> Result<(), DqnError> {
    durable::sync_dir(dir).map_err(DqnError::io(dir))
}

/// Writes `path` atomically with what `fill` writes; returns its digest.
pub fn write_atomic(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<Digest, DqnError> {
    durable::write_with(path, fill).map_err(DqnError::io(path))
}

/// [`write_atomic`] of a byte string.
pub fn write_bytes_atomic(path: &Path, bytes: &[u8]) -> Result<Digest, DqnError> {
    durable::write(path, bytes).map_err(DqnError::io(path))
}
