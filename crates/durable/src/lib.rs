//! Files that survive crashes, full disks and concurrent processes.
//!
//! Every file that atari-dqn publishes goes through [`AtomicFile`]: it is written under a
//! hidden temporary name in the destination's own directory (a rename is atomic only within
//! one file system), synced, renamed over its final name, and the directory synced, so that a
//! reader, a crash or a full disk only ever sees the old file or the new one. The temporary
//! file is removed when the write fails or is abandoned, and [`remove_stale_temps`] removes
//! those of processes that died (a `kill -9` runs no destructor).
//!
//! A write also yields the file's [`Digest`] (length and CRC-32), which checkpoint manifests
//! record so that a flipped byte is found before it is trusted. [`DirLock`] keeps two
//! processes out of one directory.

mod lock;
mod output;
mod staged;

use std::fs::{self, File, OpenOptions};
use std::io::{self, BufWriter, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

pub use lock::{DirLock, LockError};
pub use output::{Output, OutputPath};
pub use staged::{StageError, StagedDir};

/// Suffix of every temporary file this crate creates.
const TEMP_SUFFIX: &str = ".tmp";

/// The length and CRC-32 (IEEE, as zlib computes it) of a file's content.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Digest {
    pub bytes: u64,
    pub crc32: u32,
}

impl Digest {
    pub fn of(bytes: &[u8]) -> Digest {
        Digest { bytes: bytes.len() as u64, crc32: crc32fast::hash(bytes) }
    }
}

/// The digest of the file at `path`, read in 1 MiB pieces.
pub fn digest_file(path: &Path) -> io::Result<Digest> {
    let mut file = File::open(path)?;
    let mut hasher = crc32fast::Hasher::new();
    let mut buf = vec![0u8; 1 << 20];
    let mut bytes = 0u64;
    loop {
        match file.read(&mut buf) {
            Ok(0) => break,
            Ok(n) => {
                hasher.update(&buf[..n]);
                bytes += n as u64;
            }
            Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(e),
        }
    }
    Ok(Digest { bytes, crc32: hasher.finalize() })
}

/// Opens a file that a program keeps inside its own directory (a run's `metrics.csv`, its
/// TensorBoard events) to read and write it in place: `create` makes it (or empties it), else
/// it must exist. It is never opened through a symbolic link, and only if it is a regular file
/// with no other hard link, so that a directory someone changed (copied, shared, downloaded)
/// cannot make the program write to a file elsewhere. The file is emptied only after those
/// checks.
pub fn open_own_file(path: &Path, create: bool) -> io::Result<File> {
    let mut options = OpenOptions::new();
    options.read(true).write(true).create(create);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        // Read and write: opening a FIFO put in the file's place so does not wait for a
        // reader on Linux, and the FIFO is then refused below.
        options.custom_flags(libc::O_NOFOLLOW);
    }
    let not_own = |why: &str| {
        io::Error::new(
            io::ErrorKind::InvalidInput,
            format!(
                "{} {why}; a run's own files are plain files inside its directory: remove it, \
                 or put a copy of the file there",
                path.display()
            ),
        )
    };
    #[cfg(not(unix))]
    if fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink()) {
        return Err(not_own("is a symbolic link"));
    }
    let file = match options.open(path) {
        Ok(file) => file,
        #[cfg(unix)]
        Err(e) if e.raw_os_error() == Some(libc::ELOOP) => {
            return Err(not_own("is a symbolic link"))
        }
        Err(e) => return Err(e),
    };
    let meta = file.metadata()?;
    if !meta.is_file() {
        return Err(not_own("is not a regular file"));
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if meta.nlink() > 1 {
            return Err(not_own("has other hard links (it is also a file elsewhere)"));
        }
    }
    if create {
        file.set_len(0)?;
    }
    Ok(file)
}

/// [`open_own_file`] to append to: made when missing, positioned at its end otherwise (a log).
pub fn append_own_file(path: &Path) -> io::Result<File> {
    let mut file = match open_own_file(path, false) {
        Err(e) if e.kind() == io::ErrorKind::NotFound => return open_own_file(path, true),
        other => other?,
    };
    file.seek(SeekFrom::End(0))?;
    Ok(file)
}

/// Reads a file given as input (a config, an actions list, a spec) whole, but never more than
/// `limit` bytes: a larger regular file is refused by its size before anything is read, and a
/// pipe or a device (`/dev/zero`) after `limit + 1` bytes, so that no input can fill the
/// memory. The error (`FileTooLarge`) says how large it may be. With `regular_only`, what is
/// not a regular file (a FIFO, which would wait for a writer forever; a device) is refused
/// before it is opened.
pub fn read_bounded(path: &Path, limit: u64, regular_only: bool) -> io::Result<Vec<u8>> {
    let meta = fs::metadata(path)?;
    if regular_only && !meta.is_file() {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            "is not a regular file (a FIFO or a device, which cannot be read as one); give the \
             path of a file",
        ));
    }
    let too_large = || {
        io::Error::new(
            io::ErrorKind::FileTooLarge,
            format!("is larger than the {limit} bytes such a file can be"),
        )
    };
    if meta.is_file() && meta.len() > limit {
        return Err(too_large());
    }
    let mut bytes = Vec::new();
    File::open(path)?.take(limit + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(too_large());
    }
    Ok(bytes)
}

/// [`read_bounded`] as UTF-8 text (any file, pipes included).
pub fn read_bounded_to_string(path: &Path, limit: u64) -> io::Result<String> {
    String::from_utf8(read_bounded(path, limit, false)?)
        .map_err(|_| io::Error::new(io::ErrorKind::InvalidData, "is not UTF-8 text"))
}

/// Syncs a directory, making the renames inside it durable.
pub fn sync_dir(dir: &Path) -> io::Result<()> {
    File::open(dir)?.sync_all()
}

fn parent_dir(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

static COUNTER: AtomicU64 = AtomicU64::new(0);

/// A file being written under a temporary name beside its destination; it appears under the
/// destination's name only through [`AtomicFile::commit`], and is removed if dropped before.
pub struct AtomicFile {
    tmp: PathBuf,
    dest: PathBuf,
    out: Option<BufWriter<File>>,
    hasher: crc32fast::Hasher,
    bytes: u64,
}

impl AtomicFile {
    /// Starts writing `dest`. The temporary file is `.<name>.<pid>.<n>.tmp` in the same
    /// directory, so that [`remove_stale_temps`] can tell whose it is.
    pub fn create(dest: &Path) -> io::Result<AtomicFile> {
        Self::open(dest, None)
    }

    /// Like [`AtomicFile::create`], for a writer that keeps several temporaries for one
    /// destination (a video spools its frames to one and assembles the file in another):
    /// `tag` keeps them apart, as `.<name>.<tag>.<pid>.<n>.tmp` (still the pattern of
    /// [`remove_stale_temps`], with `<name>.<tag>` as the name). A temporary that is never
    /// committed is removed when dropped.
    pub fn create_tagged(dest: &Path, tag: &str) -> io::Result<AtomicFile> {
        Self::open(dest, Some(tag))
    }

    fn open(dest: &Path, tag: Option<&str>) -> io::Result<AtomicFile> {
        let name = dest.file_name().ok_or_else(|| {
            io::Error::new(io::ErrorKind::InvalidInput, "the path has no file name")
        })?;
        let name = match tag {
            Some(tag) => format!("{}.{tag}", name.to_string_lossy()),
            None => name.to_string_lossy().into_owned(),
        };
        let dir = parent_dir(dest);
        loop {
            let n = COUNTER.fetch_add(1, Ordering::Relaxed);
            let tmp = dir.join(format!(".{name}.{}.{n}{TEMP_SUFFIX}", std::process::id()));
            match OpenOptions::new().read(true).write(true).create_new(true).open(&tmp) {
                Ok(file) => {
                    return Ok(AtomicFile {
                        tmp,
                        dest: dest.to_path_buf(),
                        out: Some(BufWriter::with_capacity(1 << 20, file)),
                        hasher: crc32fast::Hasher::new(),
                        bytes: 0,
                    })
                }
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists => continue,
                Err(e) => return Err(e),
            }
        }
    }

    /// The path the file will have.
    pub fn dest(&self) -> &Path {
        &self.dest
    }

    /// The temporary file's path, where the content is until [`AtomicFile::commit`].
    pub fn temp_path(&self) -> &Path {
        &self.tmp
    }

    /// Appends everything written to `other` so far (read back from its temporary file).
    pub fn append_from(&mut self, other: &mut AtomicFile) -> io::Result<()> {
        let src = other.out.as_mut().expect("an AtomicFile is not read after commit");
        src.flush()?;
        let file = src.get_mut();
        file.seek(SeekFrom::Start(0))?;
        io::copy(file, self)?;
        file.seek(SeekFrom::End(0))?;
        Ok(())
    }

    /// Flushes, syncs and renames the file onto its destination, then syncs the directory so
    /// that the new name itself survives a crash. On failure the temporary file is removed.
    pub fn commit(mut self) -> io::Result<Digest> {
        let out = self.out.take().expect("an AtomicFile is committed once");
        let result = (|| {
            let file = out.into_inner().map_err(|e| e.into_error())?;
            file.sync_all()?;
            drop(file);
            fs::rename(&self.tmp, &self.dest)
        })();
        if let Err(e) = result {
            let _ = fs::remove_file(&self.tmp);
            return Err(e);
        }
        // Some file systems refuse to sync a directory; the file's content is durable already,
        // so that only weakens the durability of the new name and is not an error.
        let _ = sync_dir(&parent_dir(&self.dest));
        Ok(Digest { bytes: self.bytes, crc32: self.hasher.clone().finalize() })
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let n = self.out.as_mut().expect("an AtomicFile is not written after commit").write(buf)?;
        self.hasher.update(&buf[..n]);
        self.bytes += n as u64;
        Ok(n)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.out.as_mut().expect("an AtomicFile is not written after commit").flush()
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.out.take().is_some() {
            let _ = fs::remove_file(&self.tmp);
        }
    }
}

/// Writes `dest` atomically with what `fill` writes; returns its digest.
pub fn write_with(
    dest: &Path,
    fill: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> io::Result<Digest> {
    let mut file = AtomicFile::create(dest)?;
    fill(&mut file)?;
    file.commit()
}

/// Writes `bytes` to `dest` atomically; returns their digest.
pub fn write(dest: &Path, bytes: &[u8]) -> io::Result<Digest> {
    write_with(dest, |w| w.write_all(bytes))
}

/// The process id in a temporary file name of ours (`.<name>.<pid>.<n>.tmp`).
fn temp_owner(file_name: &str) -> Option<u32> {
    let rest = file_name.strip_prefix('.')?.strip_suffix(TEMP_SUFFIX)?;
    let mut parts = rest.rsplitn(3, '.');
    let _n: u64 = parts.next()?.parse().ok()?;
    let pid: u32 = parts.next()?.parse().ok()?;
    parts.next().filter(|name| !name.is_empty())?;
    Some(pid)
}

/// Whether process `pid` is running, where the system can tell (`/proc`); `None` elsewhere.
fn process_alive(pid: u32) -> Option<bool> {
    let proc = Path::new("/proc");
    proc.join("self").exists().then(|| proc.join(pid.to_string()).exists())
}

/// Which temporary files [`remove_stale_temps`] removes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stale {
    /// Those of processes that are no longer running (a shared folder, e.g. of videos).
    DeadOwners,
    /// All but this process's own: the caller holds the folder's [`DirLock`], so no other
    /// process can be writing there.
    AllButOurs,
}

/// Removes the temporary files that crashed writers left in `dir` (not in its subfolders);
/// returns what it removed. A folder that does not exist has none.
pub fn remove_stale_temps(dir: &Path, which: Stale) -> io::Result<Vec<PathBuf>> {
    let entries = match fs::read_dir(dir) {
        Ok(entries) => entries,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(e),
    };
    let me = std::process::id();
    let mut removed = Vec::new();
    for entry in entries {
        let entry = entry?;
        let name = entry.file_name();
        let Some(pid) = temp_owner(&name.to_string_lossy()) else { continue };
        let stale = pid != me
            && match which {
                Stale::AllButOurs => true,
                Stale::DeadOwners => process_alive(pid) == Some(false),
            };
        if stale && entry.file_type()?.is_file() {
            fs::remove_file(entry.path())?;
            removed.push(entry.path());
        }
    }
    Ok(removed)
}

/// Whether `a` and `b` name the same existing file (through links and `..` alike).
pub fn same_file(a: &Path, b: &Path) -> bool {
    match (fs::canonicalize(a), fs::canonicalize(b)) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_assembled_from_a_tagged_spool_holds_both_and_the_spool_vanishes() {
        let dir = tempfile::tempdir().unwrap();
        let dest = dir.path().join("v.mp4");
        let mut spool = AtomicFile::create_tagged(&dest, "mdat").unwrap();
        let name = spool.temp_path().file_name().unwrap().to_string_lossy().into_owned();
        assert!(name.starts_with(".v.mp4.mdat.") && name.ends_with(TEMP_SUFFIX), "{name}");
        spool.write_all(b"frames").unwrap();
        let mut out = AtomicFile::create_tagged(&dest, "mp4").unwrap();
        out.write_all(b"head:").unwrap();
        out.append_from(&mut spool).unwrap();
        spool.write_all(b"+more").unwrap();
        out.append_from(&mut spool).unwrap();
        let digest = out.commit().unwrap();
        drop(spool);
        let want = b"head:framesframes+more";
        assert_eq!(fs::read(&dest).unwrap(), want);
        assert_eq!(digest, Digest::of(want));
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1, "only the destination is left");
    }

    #[test]
    fn a_committed_file_has_its_content_and_digest_and_no_temporary_is_left() {
        let dir = tempfile::tempdir().unwrap();
        let dest = dir.path().join("a.bin");
        fs::write(&dest, b"old").unwrap();
        let mut f = AtomicFile::create(&dest).unwrap();
        f.write_all(b"new content").unwrap();
        assert_eq!(fs::read(&dest).unwrap(), b"old", "the old file stays until the commit");
        let d = f.commit().unwrap();
        assert_eq!(fs::read(&dest).unwrap(), b"new content");
        assert_eq!(d, Digest::of(b"new content"));
        assert_eq!(d, digest_file(&dest).unwrap());
        // zlib's crc32(b"123456789") check value.
        assert_eq!(Digest::of(b"123456789").crc32, 0xCBF4_3926);
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn an_abandoned_or_failed_write_leaves_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let dest = dir.path().join("b.bin");
        {
            let mut f = AtomicFile::create(&dest).unwrap();
            f.write_all(&[7; 100]).unwrap();
        }
        let failed = write_with(&dest, |w| {
            w.write_all(b"half")?;
            Err(io::Error::other("disk full"))
        });
        assert_eq!(failed.unwrap_err().to_string(), "disk full");
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 0);
        // A destination that is a folder: the rename fails, the temporary goes.
        fs::create_dir(dir.path().join("c")).unwrap();
        fs::write(dir.path().join("c").join("x"), b"").unwrap();
        assert!(write(&dir.path().join("c"), b"data").is_err());
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn stale_temporaries_of_dead_processes_are_removed_and_others_kept() {
        let dir = tempfile::tempdir().unwrap();
        // No process has a pid this large (Linux's limit is 2^22).
        let dead = dir.path().join(".model.safetensors.4194999999.0.tmp");
        let ours = dir.path().join(format!(".x.mp4.{}.3.tmp", std::process::id()));
        let other_live = dir.path().join(".y.mp4.1.0.tmp");
        let unrelated = dir.path().join(".hidden.tmp");
        for p in [&dead, &ours, &other_live, &unrelated] {
            fs::write(p, b"").unwrap();
        }
        assert_eq!(temp_owner(".model.safetensors.12.3.tmp"), Some(12));
        assert_eq!(temp_owner(".12.3.tmp"), None);
        assert_eq!(temp_owner("model.safetensors"), None);
        let removed = remove_stale_temps(dir.path(), Stale::DeadOwners).unwrap();
        if process_alive(1).is_some() {
            assert_eq!(removed, vec![dead.clone()]);
            assert!(ours.exists() && other_live.exists() && unrelated.exists());
        }
        let removed = remove_stale_temps(dir.path(), Stale::AllButOurs).unwrap();
        assert!(removed.contains(&other_live), "{removed:?}");
        assert!(ours.exists() && unrelated.exists());
        assert!(remove_stale_temps(&dir.path().join("none"), Stale::AllButOurs)
            .unwrap()
            .is_empty());
    }

    #[cfg(unix)]
    #[test]
    fn own_files_are_opened_only_as_plain_files_never_through_links() {
        let dir = tempfile::tempdir().unwrap();
        let victim = dir.path().join("victim.txt");
        fs::write(&victim, b"the user's file").unwrap();
        let own = dir.path().join("metrics.csv");
        fs::write(&own, b"rows").unwrap();
        let mut f = open_own_file(&own, false).unwrap();
        f.write_all(b"R").unwrap();
        drop(f);
        assert_eq!(fs::read(&own).unwrap(), b"Rows");
        assert_eq!(open_own_file(&own, true).unwrap().metadata().unwrap().len(), 0);
        // A symbolic link, a hard link, a FIFO and a folder in a run file's place are refused,
        // for reopening and for creating alike, and the file they lead to is untouched.
        let link = dir.path().join("link.csv");
        std::os::unix::fs::symlink(&victim, &link).unwrap();
        let hard = dir.path().join("hard.csv");
        fs::hard_link(&victim, &hard).unwrap();
        let fifo = dir.path().join("fifo.csv");
        assert!(std::process::Command::new("mkfifo").arg(&fifo).status().unwrap().success());
        let folder = dir.path().join("folder.csv");
        fs::create_dir(&folder).unwrap();
        for (path, why) in [
            (&link, "is a symbolic link"),
            (&hard, "has other hard links"),
            (&fifo, "is not a regular file"),
        ] {
            for create in [false, true] {
                let e = open_own_file(path, create).unwrap_err().to_string();
                assert!(e.contains(why), "{}: {e}", path.display());
                assert!(e.contains(&path.display().to_string()), "{e}");
            }
        }
        assert!(open_own_file(&folder, false).is_err());
        assert_eq!(fs::read(&victim).unwrap(), b"the user's file");
        assert!(open_own_file(&dir.path().join("missing"), false).is_err());
        assert!(open_own_file(&dir.path().join("new.csv"), true).is_ok());
        let log = dir.path().join("run.log");
        append_own_file(&log).unwrap().write_all(b"one\n").unwrap();
        append_own_file(&log).unwrap().write_all(b"two\n").unwrap();
        assert_eq!(fs::read(&log).unwrap(), b"one\ntwo\n");
        assert!(append_own_file(&link).unwrap_err().to_string().contains("is a symbolic link"));
        assert_eq!(fs::read(&victim).unwrap(), b"the user's file");
    }

    #[cfg(unix)]
    #[test]
    fn inputs_are_read_to_their_limit_and_no_further() {
        let dir = tempfile::tempdir().unwrap();
        let small = dir.path().join("small.toml");
        fs::write(&small, b"seed = 1\n").unwrap();
        assert_eq!(read_bounded(&small, 9, true).unwrap(), b"seed = 1\n");
        assert_eq!(read_bounded_to_string(&small, 100).unwrap(), "seed = 1\n");
        let e = read_bounded(&small, 8, false).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::FileTooLarge);
        assert!(e.to_string().contains("larger than the 8 bytes"), "{e}");
        // A device that never ends stops at the limit; one that is not a file is refused
        // unread where only files will do.
        let e = read_bounded(Path::new("/dev/zero"), 1 << 20, false).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::FileTooLarge);
        let e = read_bounded(Path::new("/dev/zero"), 1 << 20, true).unwrap_err();
        assert!(e.to_string().contains("not a regular file"), "{e}");
        let fifo = dir.path().join("fifo");
        assert!(std::process::Command::new("mkfifo").arg(&fifo).status().unwrap().success());
        assert!(read_bounded(&fifo, 100, true).unwrap_err().to_string().contains("FIFO"));
        fs::write(&small, [0xff, 0xfe]).unwrap();
        assert!(read_bounded_to_string(&small, 100).is_err());
    }

    #[test]
    fn same_file_sees_through_dots() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("a");
        fs::write(&a, b"").unwrap();
        fs::create_dir(dir.path().join("sub")).unwrap();
        assert!(same_file(&a, &dir.path().join("sub").join("..").join("a")));
        assert!(!same_file(&a, &dir.path().join("sub")));
        assert!(!same_file(&a, &dir.path().join("missing")));
    }
}
