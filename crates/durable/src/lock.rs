//! An exclusive lock on a directory: the lock is taken on the directory itself.
//!
//! The lock is the operating system's (`flock` on the directory's own descriptor, through
//! `File::try_lock`), so the kernel releases it when its process dies in any way, `kill -9`
//! included: there is never a stale lock to remove by hand. And since it is the directory that
//! is locked, not a file in it, no file can be deleted to defeat it: a second process is
//! refused for as long as the first runs. The file `lock` inside only names the holder's
//! process id, for the message that refuses a second process and for `sweep --status`; it is
//! removed when the lock is released, and one left by a killed process means nothing.

use std::fs::File;
use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};

/// Why a [`DirLock`] could not be taken.
#[derive(Debug, thiserror::Error)]
pub enum LockError {
    #[error("{} is in use by another process{}", dir.display(), pid_text(*pid))]
    Held { dir: PathBuf, pid: Option<u32> },
    #[error("cannot lock {}: {source}", path.display())]
    Io { path: PathBuf, source: io::Error },
}

fn pid_text(pid: Option<u32>) -> String {
    pid.map_or(String::new(), |p| format!(" (PID {p})"))
}

/// An exclusive lock on a directory, released when dropped or when the process ends.
#[derive(Debug)]
pub struct DirLock {
    path: PathBuf,
    /// Whether this lock wrote `path` (an anonymous one does not).
    named: bool,
    _dir: File,
}

impl DirLock {
    /// The name of the file inside a locked directory that names the holder's process id.
    pub const FILE_NAME: &'static str = "lock";

    /// Takes the lock of `dir` (which must exist) without waiting.
    pub fn acquire(dir: &Path) -> Result<DirLock, LockError> {
        Self::take(dir, true)
    }

    /// [`DirLock::acquire`] without the file naming the holder, for a folder whose content
    /// must stay exactly what its writer puts there (a staged folder, [`crate::StagedDir`]);
    /// a refused process then learns no PID.
    pub fn acquire_anonymous(dir: &Path) -> Result<DirLock, LockError> {
        Self::take(dir, false)
    }

    fn take(dir: &Path, named: bool) -> Result<DirLock, LockError> {
        let path = dir.join(DirLock::FILE_NAME);
        let io_of = |path: &Path| {
            let path = path.to_path_buf();
            move |source| LockError::Io { path, source }
        };
        let handle = File::open(dir).map_err(io_of(dir))?;
        if !handle.metadata().map_err(io_of(dir))?.is_dir() {
            return Err(io_of(dir)(io::Error::new(io::ErrorKind::InvalidInput, "not a directory")));
        }
        match handle.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => {
                let mut text = String::new();
                if let Ok(mut file) = crate::open_own_file(&path, false) {
                    let _ = file.read_to_string(&mut text);
                }
                return Err(LockError::Held {
                    dir: dir.to_path_buf(),
                    pid: text.trim().parse().ok(),
                });
            }
            Err(std::fs::TryLockError::Error(e)) => return Err(io_of(dir)(e)),
        }
        if named {
            let mut file = crate::open_own_file(&path, true).map_err(io_of(&path))?;
            writeln!(file, "{}", std::process::id()).map_err(io_of(&path))?;
        }
        Ok(DirLock { path, named, _dir: handle })
    }

    /// The file naming the holder.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for DirLock {
    fn drop(&mut self) {
        // Still holding the lock: no other process can have written its own id there yet.
        if self.named {
            let _ = std::fs::remove_file(&self.path);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// [`DirLock::acquire`] once a released lock is free: a test of this binary that starts a
    /// process at the moment of the release lends it the descriptor until its exec.
    fn acquire_soon(dir: &Path) -> DirLock {
        for _ in 0..200 {
            match DirLock::acquire(dir) {
                Err(LockError::Held { .. }) => {
                    std::thread::sleep(std::time::Duration::from_millis(10))
                }
                other => return other.unwrap(),
            }
        }
        panic!("{} stayed locked", dir.display())
    }

    #[test]
    fn a_second_lock_is_refused_with_the_holders_pid_until_the_first_is_released() {
        let dir = tempfile::tempdir().unwrap();
        let first = DirLock::acquire(dir.path()).unwrap();
        let e = DirLock::acquire(dir.path()).unwrap_err();
        match &e {
            LockError::Held { pid, .. } => assert_eq!(*pid, Some(std::process::id())),
            other => panic!("{other:?}"),
        }
        assert!(e.to_string().contains(&format!("(PID {})", std::process::id())), "{e}");
        drop(first);
        let again = acquire_soon(dir.path());
        assert_eq!(again.path(), dir.path().join("lock"));
    }

    #[test]
    fn deleting_the_lock_file_does_not_unlock_and_a_release_removes_it() {
        let dir = tempfile::tempdir().unwrap();
        let first = DirLock::acquire(dir.path()).unwrap();
        let file = dir.path().join(DirLock::FILE_NAME);
        assert_eq!(std::fs::read_to_string(&file).unwrap(), format!("{}\n", std::process::id()));
        // The file looks stale to a user, who deletes it: the directory stays locked.
        std::fs::remove_file(&file).unwrap();
        let e = DirLock::acquire(dir.path()).unwrap_err();
        assert!(matches!(e, LockError::Held { pid: None, .. }), "{e:?}");
        drop(first);
        let second = acquire_soon(dir.path());
        assert!(file.exists());
        drop(second);
        assert!(!file.exists(), "a released lock leaves no file behind");
        // A file left by a killed holder means nothing.
        std::fs::write(&file, "4194999999\n").unwrap();
        let third = acquire_soon(dir.path());
        assert_eq!(std::fs::read_to_string(&file).unwrap(), format!("{}\n", std::process::id()));
        drop(third);
    }

    #[test]
    fn a_missing_directory_is_an_io_error() {
        let dir = tempfile::tempdir().unwrap();
        let e = DirLock::acquire(&dir.path().join("no")).unwrap_err();
        assert!(matches!(e, LockError::Io { .. }), "{e:?}");
    }
}
