use std::io;
use std::path::PathBuf;

/// Why a video file could not be written. Every variant names the file, so a caller that
/// records several episodes can tell the user which one failed and what to change.
#[derive(Debug, thiserror::Error)]
pub enum VideoError {
    #[error("cannot write a video to {path}: {reason}")]
    Config { path: PathBuf, reason: String },

    #[error(
        "cannot create a file in {dir}: {source}; check that the directory exists and is \
         writable, or choose another output directory"
    )]
    Create { dir: PathBuf, source: io::Error },

    #[error("writing {path} failed: {source}; check free disk space and permissions")]
    Io { path: PathBuf, source: io::Error },

    #[error(
        "{path}: frame {frame} has {got} bytes, but a {width}x{height} {kind} frame has \
         {expected}; pass frames of the size given in VideoConfig"
    )]
    FrameSize {
        path: PathBuf,
        frame: u64,
        kind: &'static str,
        width: u32,
        height: u32,
        got: usize,
        expected: usize,
    },

    #[error(
        "{path}: no frame was pushed, so no video was written; push at least one frame \
         before finish()"
    )]
    Empty { path: PathBuf },

    #[error(
        "{path}: an earlier error stopped this writer and nothing was written; create a new \
         writer to record again"
    )]
    Failed { path: PathBuf },
}

/// Why the live window could not be opened or updated.
#[derive(Debug, thiserror::Error)]
pub enum WindowError {
    #[error("no X display: set DISPLAY or use --video DIR")]
    NoDisplay,

    #[error(
        "no X display: cannot reach the X server at DISPLAY={display} ({reason}); set DISPLAY \
         to a running X server or use --video DIR"
    )]
    Unreachable { display: String, reason: String },

    #[error("the X server at DISPLAY={display} failed: {reason}; use --video DIR instead")]
    Protocol { display: String, reason: String },

    #[error("cannot open a window: {reason}")]
    Config { reason: String },

    #[error(
        "frame has {got} bytes, but a {width}x{height} {kind} frame has {expected}; pass frames \
         of the size given in WindowConfig"
    )]
    FrameSize { kind: &'static str, width: u32, height: u32, got: usize, expected: usize },
}
