//! Where a path the user gives for output (`--out FILE`) leads, and writing there without
//! destroying what it names.
//!
//! A regular file (or a new name) is replaced atomically, through [`AtomicFile`]. A symbolic
//! link is followed: its target is replaced atomically, beside the target, and the link stays.
//! A FIFO, a character device (`/dev/null`, a terminal) or a descriptor alias (`/dev/stdout`,
//! `/dev/fd/N`, a shell's `>(cmd)`) is written to in order and never renamed over; `-` is
//! standard output. Block devices, sockets and directories are refused.

use std::fs::{self, File, OpenOptions};
use std::io::{self, BufWriter, Stdout, Write};
use std::path::{Path, PathBuf};

use crate::AtomicFile;

/// What an output path names.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum OutputPath {
    /// `-`, `/dev/stdout`, `/dev/fd/1` or `/proc/self/fd/1`: this process's standard output.
    Stdout,
    /// A regular file or a name that does not exist yet: written atomically at this path
    /// (the target of the link when the given path was a symbolic link to a regular file).
    File(PathBuf),
    /// A FIFO, a character device or another descriptor alias: opened and written in order.
    Stream(PathBuf),
}

fn refused(path: &Path, why: &str) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidInput, format!("{} {why}", path.display()))
}

/// Whether `path` is one of the kernel's names for an open descriptor (`/dev/fd/N`,
/// `/proc/<pid>/fd/N`, `/dev/stdout`), which a rename must never replace.
fn is_descriptor_alias(path: &Path) -> bool {
    let text = path.to_string_lossy();
    ["/dev/stdout", "/dev/stderr", "/dev/stdin"].contains(&text.as_ref())
        || text.starts_with("/dev/fd/")
        || (text.starts_with("/proc/") && text.contains("/fd/"))
}

/// The links `path` goes through, itself first (at most 40, the kernel's own limit).
fn link_chain(path: &Path) -> Vec<PathBuf> {
    let mut chain = vec![path.to_path_buf()];
    let mut at = path.to_path_buf();
    while chain.len() < 40 {
        let Ok(next) = fs::read_link(&at) else { break };
        let next = match at.parent() {
            Some(dir) if next.is_relative() => dir.join(next),
            _ => next,
        };
        chain.push(next.clone());
        at = next;
    }
    chain
}

impl OutputPath {
    /// What `path` names (see the module's documentation); an error for what cannot be
    /// written safely.
    pub fn of(path: &Path) -> io::Result<OutputPath> {
        let text = path.to_string_lossy();
        if text == "-" || ["/dev/stdout", "/dev/fd/1", "/proc/self/fd/1"].contains(&text.as_ref()) {
            return Ok(OutputPath::Stdout);
        }
        let meta = match fs::symlink_metadata(path) {
            Ok(meta) => meta,
            Err(e) if e.kind() == io::ErrorKind::NotFound => {
                return Ok(OutputPath::File(path.to_path_buf()))
            }
            Err(e) => return Err(e),
        };
        let chain = link_chain(path);
        if chain.iter().any(|p| is_descriptor_alias(p)) {
            return Ok(OutputPath::Stream(path.to_path_buf()));
        }
        let is_link = meta.file_type().is_symlink();
        let target = if is_link {
            match fs::metadata(path) {
                Ok(meta) => meta,
                Err(e) if e.kind() == io::ErrorKind::NotFound => {
                    return Err(refused(
                        path,
                        "is a symbolic link to a file that does not exist; give the target's \
                         path, or remove the link",
                    ))
                }
                Err(e) => return Err(e),
            }
        } else {
            meta
        };
        let kind = target.file_type();
        if kind.is_file() {
            let real = if is_link { fs::canonicalize(path)? } else { path.to_path_buf() };
            return Ok(OutputPath::File(real));
        }
        if kind.is_dir() {
            return Err(refused(path, "is a directory; give a file name inside it"));
        }
        #[cfg(unix)]
        {
            use std::os::unix::fs::FileTypeExt;
            if kind.is_fifo() || kind.is_char_device() {
                return Ok(OutputPath::Stream(path.to_path_buf()));
            }
            if kind.is_block_device() {
                return Err(refused(
                    path,
                    "is a block device, which an output would overwrite; give a file name",
                ));
            }
        }
        Err(refused(path, "is not a regular file, a FIFO or a character device; give a file name"))
    }
}

enum Sink {
    Atomic(AtomicFile),
    Stream(BufWriter<File>),
    Stdout(BufWriter<Stdout>),
}

/// An output being written to what [`OutputPath::of`] found: call [`Output::commit`] at the
/// end. A file is then published (until then the old one, or none, stays); a stream has
/// received everything in order as it was written. Dropped uncommitted, a file leaves
/// nothing behind.
pub struct Output {
    sink: Sink,
    reader_closed: bool,
}

impl Output {
    pub fn create(path: &Path) -> io::Result<Output> {
        let sink = match OutputPath::of(path)? {
            OutputPath::Stdout => Sink::Stdout(BufWriter::with_capacity(1 << 16, io::stdout())),
            OutputPath::File(real) => Sink::Atomic(AtomicFile::create(&real)?),
            // Appending, so that a descriptor alias of a file (`>> log`) is not overwritten
            // from its start; a FIFO or a device is the same either way.
            OutputPath::Stream(path) => Sink::Stream(BufWriter::with_capacity(
                1 << 16,
                OpenOptions::new().append(true).open(path)?,
            )),
        };
        Ok(Output { sink, reader_closed: false })
    }

    /// Whether the output goes to a stream (standard output, a FIFO, a device) rather than
    /// a file that is replaced as a whole.
    pub fn is_stream(&self) -> bool {
        !matches!(self.sink, Sink::Atomic(_))
    }

    /// Whether a write failed because the stream's reader closed it (`| head`): the reader
    /// has seen enough, which is not a failure of the program's.
    pub fn reader_closed(&self) -> bool {
        self.reader_closed
    }

    pub fn commit(self) -> io::Result<()> {
        match self.sink {
            Sink::Atomic(file) => file.commit().map(|_| ()),
            Sink::Stream(mut out) => out.flush(),
            Sink::Stdout(mut out) => out.flush(),
        }
    }
}

impl Output {
    fn noting_closed<T>(&mut self, result: io::Result<T>) -> io::Result<T> {
        if result.as_ref().is_err_and(|e| e.kind() == io::ErrorKind::BrokenPipe) {
            self.reader_closed = true;
        }
        result
    }
}

impl Write for Output {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let result = match &mut self.sink {
            Sink::Atomic(f) => f.write(buf),
            Sink::Stream(f) => f.write(buf),
            Sink::Stdout(f) => f.write(buf),
        };
        self.noting_closed(result)
    }

    fn flush(&mut self) -> io::Result<()> {
        let result = match &mut self.sink {
            Sink::Atomic(f) => f.flush(),
            Sink::Stream(f) => f.flush(),
            Sink::Stdout(f) => f.flush(),
        };
        self.noting_closed(result)
    }
}

#[cfg(all(test, unix))]
mod tests {
    use super::*;

    #[test]
    fn files_links_fifos_and_devices_are_told_apart() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("a.bin");
        fs::write(&file, b"old").unwrap();
        assert_eq!(OutputPath::of(&file).unwrap(), OutputPath::File(file.clone()));
        let new = dir.path().join("new.bin");
        assert_eq!(OutputPath::of(&new).unwrap(), OutputPath::File(new));
        let link = dir.path().join("link");
        std::os::unix::fs::symlink("a.bin", &link).unwrap();
        let real = fs::canonicalize(&file).unwrap();
        assert_eq!(OutputPath::of(&link).unwrap(), OutputPath::File(real));
        let dangling = dir.path().join("dangling");
        std::os::unix::fs::symlink("missing", &dangling).unwrap();
        let e = OutputPath::of(&dangling).unwrap_err().to_string();
        assert!(e.contains("symbolic link to a file that does not exist"), "{e}");
        for stdout in ["-", "/dev/stdout", "/dev/fd/1", "/proc/self/fd/1"] {
            assert_eq!(OutputPath::of(Path::new(stdout)).unwrap(), OutputPath::Stdout, "{stdout}");
        }
        let null = Path::new("/dev/null");
        assert_eq!(OutputPath::of(null).unwrap(), OutputPath::Stream(null.to_path_buf()));
        let e = OutputPath::of(dir.path()).unwrap_err().to_string();
        assert!(e.contains("is a directory"), "{e}");
    }

    #[test]
    fn a_link_gets_its_target_replaced_and_stays_a_link() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("target.txt");
        fs::write(&target, b"old").unwrap();
        let link = dir.path().join("link.txt");
        std::os::unix::fs::symlink(&target, &link).unwrap();
        let mut out = Output::create(&link).unwrap();
        assert!(!out.is_stream());
        out.write_all(b"new").unwrap();
        out.commit().unwrap();
        assert!(fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
        assert_eq!(fs::read(&target).unwrap(), b"new");
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 2, "no temporary is left");
    }

    #[test]
    fn a_fifo_is_streamed_to_and_stays_a_fifo() {
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("fifo");
        let status = std::process::Command::new("mkfifo").arg(&fifo).status().unwrap();
        assert!(status.success());
        let reader = {
            let fifo = fifo.clone();
            std::thread::spawn(move || fs::read(&fifo).unwrap())
        };
        let mut out = Output::create(&fifo).unwrap();
        assert!(out.is_stream());
        out.write_all(&[7; 200_000]).unwrap();
        out.commit().unwrap();
        assert_eq!(reader.join().unwrap(), vec![7; 200_000]);
        use std::os::unix::fs::FileTypeExt;
        assert!(fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo());
    }
}
