//! Files that appear under their final name only once complete.
//!
//! An evaluation can be killed at any time; a viewer or a later run must never find a
//! truncated video under the real name. Everything is written to a hidden temporary file in
//! the destination's own directory (a rename is only atomic within one file system), synced,
//! and then renamed over the destination.

use std::fs::{self, File, OpenOptions};
use std::io::{self, BufWriter, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use crate::VideoError;

static COUNTER: AtomicU64 = AtomicU64::new(0);

/// A temporary file beside `dest`, removed on drop unless [`TempFile::commit`] renamed it.
pub(crate) struct TempFile {
    path: PathBuf,
    dest: PathBuf,
    out: Option<BufWriter<File>>,
}

impl TempFile {
    /// `tag` keeps the names of several temporary files of one writer apart. The name is
    /// `.<name>.<tag>.<pid>.<n>.tmp`: the workspace's pattern for temporaries
    /// (`.<name>.<pid>.<n>.tmp`, with `<name>.<tag>` as the name), so that the cleanup of a
    /// later run (`durable::remove_stale_temps`) recognises those a killed process left.
    pub(crate) fn create_beside(dest: &Path, tag: &str) -> Result<TempFile, VideoError> {
        let dir = parent_dir(dest);
        let name = dest.file_name().map(|n| n.to_string_lossy().into_owned()).ok_or_else(|| {
            VideoError::Config {
                path: dest.to_path_buf(),
                reason: "the path has no file name; give a path such as videos/episode-1.mp4"
                    .into(),
            }
        })?;
        loop {
            let n = COUNTER.fetch_add(1, Ordering::Relaxed);
            let path = dir.join(format!(".{name}.{tag}.{}.{n}.tmp", std::process::id()));
            match OpenOptions::new().read(true).write(true).create_new(true).open(&path) {
                Ok(file) => {
                    return Ok(TempFile {
                        path,
                        dest: dest.to_path_buf(),
                        out: Some(BufWriter::with_capacity(1 << 16, file)),
                    })
                }
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists => continue,
                Err(source) => return Err(VideoError::Create { dir, source }),
            }
        }
    }

    pub(crate) fn write_all(&mut self, bytes: &[u8]) -> Result<(), VideoError> {
        let out = self.out.as_mut().expect("TempFile used after commit");
        out.write_all(bytes).map_err(|e| VideoError::Io { path: self.dest.clone(), source: e })
    }

    /// Copies the whole content of `other` (flushed first) to the end of this file.
    pub(crate) fn append_from(&mut self, other: &mut TempFile) -> Result<(), VideoError> {
        let src = other.out.as_mut().expect("TempFile used after commit");
        let copy = (|| {
            src.flush()?;
            let file = src.get_mut();
            file.seek(SeekFrom::Start(0))?;
            let dst = self.out.as_mut().expect("TempFile used after commit");
            io::copy(file, dst)?;
            Ok(())
        })();
        copy.map_err(|e| VideoError::Io { path: self.dest.clone(), source: e })
    }

    /// Flushes, syncs and renames onto the destination, then syncs the directory so the new
    /// name itself survives a crash.
    pub(crate) fn commit(mut self) -> Result<u64, VideoError> {
        let out = self.out.take().expect("TempFile committed twice");
        let result = (|| {
            let file = out.into_inner().map_err(|e| e.into_error())?;
            file.sync_all()?;
            let len = file.metadata()?.len();
            drop(file);
            fs::rename(&self.path, &self.dest)?;
            Ok(len)
        })();
        match result {
            Ok(len) => {
                // Some file systems refuse to fsync a directory; the file itself is already
                // durable, so a failure here only weakens crash safety of the new name.
                if let Ok(dir) = File::open(parent_dir(&self.dest)) {
                    let _ = dir.sync_all();
                }
                Ok(len)
            }
            Err(source) => {
                let _ = fs::remove_file(&self.path);
                Err(VideoError::Io { path: self.dest.clone(), source })
            }
        }
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        if self.out.take().is_some() {
            let _ = fs::remove_file(&self.path);
        }
    }
}

fn parent_dir(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn temporaries_of_a_dead_writer_are_found_by_the_stale_temporary_cleanup() {
        let dir = tempfile::tempdir().unwrap();
        let dest = dir.path().join("breakout-episode-001.mp4");
        let ours = TempFile::create_beside(&dest, "mdat").unwrap();
        let name = ours.path.file_name().unwrap().to_str().unwrap().to_string();
        let pid = format!(".{}.", std::process::id());
        assert!(name.starts_with(".breakout-episode-001.mp4.mdat.") && name.contains(&pid));
        // The same name from a process that died (no pid is this large; Linux's limit is 2^22).
        let dead = dir.path().join(name.replace(&pid, ".4194999999."));
        fs::write(&dead, b"").unwrap();
        let removed = durable::remove_stale_temps(dir.path(), durable::Stale::DeadOwners).unwrap();
        if Path::new("/proc/self").exists() {
            assert_eq!(removed, vec![dead], "{name}");
        }
        assert!(ours.path.exists(), "a live writer's temporary stays");
        drop(ours);
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 0, "removed on drop");
    }
}
