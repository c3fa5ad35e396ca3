//! Durable writes: a file is written under a temporary name, synced, renamed over its final
//! name, and its directory synced, so that a crash or a full disk leaves either the old file
//! or the new one, never a mix.

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

use crate::DqnError;

/// Syncs a directory, making the renames inside it durable.
pub fn sync_dir(dir: &Path) -> Result<(), DqnError> {
    File::open(dir).and_then(|d| d.sync_all()).map_err(DqnError::io(dir))
}

fn partial(path: &Path) -> PathBuf {
    let mut name = path.file_name().map(|n| n.to_os_string()).unwrap_or_default();
    name.push(".partial");
    path.with_file_name(name)
}

/// Writes `path` atomically with what `fill` writes.
pub fn write_atomic(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), DqnError> {
    let tmp = partial(path);
    let result = (|| {
        let file = File::create(&tmp)?;
        let mut w = std::io::BufWriter::with_capacity(8 << 20, file);
        fill(&mut w)?;
        let file = w.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        drop(file);
        std::fs::rename(&tmp, path)
    })();
    if let Err(source) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(DqnError::Io { path: path.to_path_buf(), source });
    }
    sync_dir(path.parent().unwrap_or(Path::new(".")))
}

/// [`write_atomic`] of a byte string.
pub fn write_bytes_atomic(path: &Path, bytes: &[u8]) -> Result<(), DqnError> {
    write_atomic(path, |w| w.write_all(bytes))
}
