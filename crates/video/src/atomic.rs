//! Files that appear under their final name only once complete.
//!
//! An evaluation can be killed at any time; a viewer or a later run must never find a
//! truncated video under the real name. Everything is written to a hidden temporary file in
//! the destination's own directory (a rename is only atomic within one file system), synced,
//! and then renamed over the destination.

use std::io::Write;
use std::path::Path;

use crate::VideoError;

/// A temporary file beside `dest` (a [`durable::AtomicFile`], the workspace's one way of
/// writing files safely) with this crate's errors; removed on drop unless
/// [`TempFile::commit`] renamed it onto `dest`.
pub(crate) struct TempFile {
    file: durable::AtomicFile,
}

impl TempFile {
    /// `tag` keeps the names of several temporary files of one writer apart (see
    /// [`durable::AtomicFile::create_tagged`]).
    pub(crate) fn create_beside(dest: &Path, tag: &str) -> Result<TempFile, VideoError> {
        if dest.file_name().is_none() {
            return Err(VideoError::Config {
                path: dest.to_path_buf(),
                reason: "the path has no file name; give a path such as videos/episode-1.mp4"
                    .into(),
            });
        }
        let file = durable::AtomicFile::create_tagged(dest, tag).map_err(|source| {
            let dir = match dest.parent() {
                Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
                _ => Path::new(".").to_path_buf(),
            };
            VideoError::Create { dir, source }
        })?;
        Ok(TempFile { file })
    }

    fn io_error(&self, source: std::io::Error) -> VideoError {
        VideoError::Io { path: self.file.dest().to_path_buf(), source }
    }

    pub(crate) fn write_all(&mut self, bytes: &[u8]) -> Result<(), VideoError> {
        self.file.write_all(bytes).map_err(|e| self.io_error(e))
    }

    /// Copies the whole content of `other` to the end of this file.
    pub(crate) fn append_from(&mut self, other: &mut TempFile) -> Result<(), VideoError> {
        self.file.append_from(&mut other.file).map_err(|e| self.io_error(e))
    }

    /// Flushes, syncs and renames onto the destination (then syncs the directory); returns
    /// the file's length.
    pub(crate) fn commit(self) -> Result<u64, VideoError> {
        let dest = self.file.dest().to_path_buf();
        self.file
            .commit()
            .map(|digest| digest.bytes)
            .map_err(|source| VideoError::Io { path: dest, source })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::fs;

    #[test]
    fn temporaries_of_a_dead_writer_are_found_by_the_stale_temporary_cleanup() {
        let dir = tempfile::tempdir().unwrap();
        let dest = dir.path().join("breakout-episode-001.mp4");
        let ours = TempFile::create_beside(&dest, "mdat").unwrap();
        let name = ours.file.temp_path().file_name().unwrap().to_str().unwrap().to_string();
        let pid = format!(".{}.", std::process::id());
        assert!(name.starts_with(".breakout-episode-001.mp4.mdat.") && name.contains(&pid));
        // The same name from a process that died (no pid is this large; Linux's limit is 2^22).
        let dead = dir.path().join(name.replace(&pid, ".4194999999."));
        fs::write(&dead, b"").unwrap();
        let removed = durable::remove_stale_temps(dir.path(), durable::Stale::DeadOwners).unwrap();
        if Path::new("/proc/self").exists() {
            assert_eq!(removed, vec![dead], "{name}");
        }
        assert!(ours.file.temp_path().exists(), "a live writer's temporary stays");
        drop(ours);
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 0, "removed on drop");
    }
}
