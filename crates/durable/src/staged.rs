//! A folder written under a temporary name and renamed into place once complete.

use std::fs;
use std::io;
use std::path::{Path, PathBuf};

use crate::{sync_dir, DirLock, LockError};

/// A folder being written under a staging name (`D.partial`), published under its real name
/// by [`StagedDir::publish`], and removed, with all it holds, when dropped before: a failed
/// write (a full disk), an error or an interruption leaves nothing behind. It is locked while
/// it is written, so that a second writer of the same staging name is refused rather than
/// removing the first one's files; a folder left by a writer that was killed is emptied.
pub struct StagedDir {
    path: PathBuf,
    leftovers: bool,
    published: bool,
    _lock: DirLock,
}

/// Why a [`StagedDir`] could not be made.
#[derive(Debug, thiserror::Error)]
pub enum StageError {
    #[error("{} is being written by another process", path.display())]
    InUse { path: PathBuf },
    #[error("{}: {source}", path.display())]
    Io { path: PathBuf, source: io::Error },
}

impl StagedDir {
    /// Makes (or takes over and empties) the staging folder `path`.
    pub fn create(path: &Path) -> Result<StagedDir, StageError> {
        let io = |source| StageError::Io { path: path.to_path_buf(), source };
        fs::create_dir_all(path).map_err(io)?;
        let lock = DirLock::acquire_anonymous(path).map_err(|e| match e {
            LockError::Held { .. } => StageError::InUse { path: path.to_path_buf() },
            LockError::Io { path, source } => StageError::Io { path, source },
        })?;
        let mut leftovers = false;
        for entry in fs::read_dir(path).map_err(io)? {
            let entry = entry.map_err(io)?;
            leftovers = true;
            let p = entry.path();
            let removed = if entry.file_type().map_err(io)?.is_dir() {
                fs::remove_dir_all(&p)
            } else {
                fs::remove_file(&p)
            };
            removed.map_err(|source| StageError::Io { path: p, source })?;
        }
        Ok(StagedDir { path: path.to_path_buf(), leftovers, published: false, _lock: lock })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Whether the folder held files of an earlier writer (killed before it published), now
    /// removed.
    pub fn had_leftovers(&self) -> bool {
        self.leftovers
    }

    /// Syncs the folder, renames it to `to` (which must not exist, or be an empty folder) and
    /// syncs the parent, so that the new name survives a crash.
    pub fn publish(mut self, to: &Path) -> io::Result<()> {
        sync_dir(&self.path)?;
        fs::rename(&self.path, to)?;
        self.published = true;
        let parent = match to.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        sync_dir(parent)
    }
}

impl Drop for StagedDir {
    fn drop(&mut self) {
        if !self.published {
            let _ = fs::remove_dir_all(&self.path);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_staged_folder_appears_whole_or_not_at_all_and_has_one_writer() {
        let root = tempfile::tempdir().unwrap();
        let staging = root.path().join("out.partial");
        let done = root.path().join("out");
        {
            let dir = StagedDir::create(&staging).unwrap();
            assert!(!dir.had_leftovers());
            fs::write(dir.path().join("a"), b"a").unwrap();
            // A second writer is refused and removes nothing.
            let e = StagedDir::create(&staging).err().unwrap();
            assert!(matches!(e, StageError::InUse { .. }), "{e:?}");
            assert!(staging.join("a").exists());
        }
        assert!(!staging.exists(), "dropped before publishing: nothing stays");
        // A killed writer's folder is emptied by the next one. (A test of this binary that
        // starts a process as the first writer lets go lends it the lock until its exec.)
        fs::create_dir_all(staging.join("sub")).unwrap();
        fs::write(staging.join("old"), b"x").unwrap();
        let dir = (0..200)
            .find_map(|_| match StagedDir::create(&staging) {
                Err(StageError::InUse { .. }) => {
                    std::thread::sleep(std::time::Duration::from_millis(10));
                    None
                }
                other => Some(other.unwrap()),
            })
            .expect("the folder stayed locked");
        assert!(dir.had_leftovers());
        assert_eq!(fs::read_dir(&staging).unwrap().count(), 0);
        fs::write(dir.path().join("b"), b"b").unwrap();
        dir.publish(&done).unwrap();
        assert!(!staging.exists());
        let names: Vec<_> = fs::read_dir(&done).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names, ["b"], "only what the writer put there");
    }
}
