use std::io;
use std::path::PathBuf;

use crate::chart::{MAX_SIZE, MIN_SIZE};

/// Why a chart could not be saved. Each variant names the file or directory involved.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error(
        "cannot create a file in {dir}: {source}; check that the directory exists and is \
         writable, or choose another output path"
    )]
    Create { dir: PathBuf, source: io::Error },

    #[error("writing {path} failed: {source}; check free disk space and permissions")]
    Io { path: PathBuf, source: io::Error },

    #[error(
        "{path}: the image has no pixels, and a PNG needs at least one; render a larger chart"
    )]
    Empty { path: PathBuf },

    #[error(
        "an RGB image of {width}x{height} pixels needs {} bytes, got {len}",
        u64::from(*width) * u64::from(*height) * 3
    )]
    RgbLength { width: u32, height: u32, len: usize },

    #[error(
        "not a PNG this crate reads back: {reason}; it reads the 8-bit RGB, non-interlaced \
         files `Image::save_png` writes, so check that the file is one of those, and whole"
    )]
    Png { reason: String },

    #[error(
        "a chart of {width}x{height} pixels cannot be drawn: width and height must each be \
         {MIN_SIZE} to {MAX_SIZE} pixels (e.g. 1000x600)"
    )]
    Size { width: u32, height: u32 },
}
