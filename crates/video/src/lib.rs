//! Writes what an agent saw: MP4 (H.264) and GIF files, and a live window.
//!
//! Gymnasium users record evaluation episodes with `RecordVideo` (an MP4 at the game's 60
//! frames per second) and watch agents with `render_mode="human"`. This crate gives the
//! same two things without ffmpeg, a C codec or a GUI toolkit:
//!
//! - [`Mp4Writer`]: H.264 Constrained Baseline in MP4, playable by browsers and ffmpeg. The
//!   encoder is lossless on Y'CbCr: changed macroblocks are sent raw, unchanged ones skipped
//!   (see the `h264` module notes for why this is both exact and small for Atari screens).
//! - [`GifWriter`]: an animated, looping GIF, exact for Atari's colours.
//! - [`Window`]: an X11 window that shows frames at a steady rate, spoken to directly over
//!   the X protocol (no Xlib).
//!
//! Writers stream: memory does not grow with the number of frames beyond a few bytes each.
//! Files appear under their final name only when complete (temporary file, fsync, rename).
//! Frames come as interleaved RGB or as palette indices with their palette, at the game's
//! size; `scale` enlarges them by pixel repetition.

mod atomic;
mod error;
mod frame;
mod gif;
mod h264;
mod mp4;
mod window;
mod yuv;

#[cfg(test)]
mod tests;

use std::path::{Path, PathBuf};

pub use error::{VideoError, WindowError};
pub use gif::GifWriter;
pub use mp4::Mp4Writer;
pub use window::{Window, WindowConfig, WindowState};

/// The Atari 2600 screen as ALE reports it.
pub const ATARI_WIDTH: u32 = 160;
pub const ATARI_HEIGHT: u32 = 210;
/// Gymnasium's Atari environments declare `render_fps` 60, and `RecordVideo` uses it.
pub const DEFAULT_FPS: u32 = 60;

/// A colour for each of the 256 possible index values (ALE's screen uses the even ones).
pub type Palette = [[u8; 3]; 256];

/// What is being recorded. `width` and `height` are the size of the frames you push; the
/// written picture is `scale` times larger in each direction.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct VideoConfig {
    pub width: u32,
    pub height: u32,
    /// Frames per second of playback (1..=1000).
    pub fps: u32,
    /// Whole-number enlargement by pixel repetition (1..=16).
    pub scale: u32,
    /// Frames from one MP4 keyframe (IDR picture) to the next; players can only seek to
    /// keyframes. `None` means two seconds' worth. Ignored by GIF.
    pub keyframe_interval: Option<u32>,
}

impl VideoConfig {
    pub fn new(width: u32, height: u32) -> VideoConfig {
        VideoConfig { width, height, fps: DEFAULT_FPS, scale: 1, keyframe_interval: None }
    }

    pub fn fps(mut self, fps: u32) -> VideoConfig {
        self.fps = fps;
        self
    }

    pub fn scale(mut self, scale: u32) -> VideoConfig {
        self.scale = scale;
        self
    }

    pub fn keyframe_interval(mut self, frames: u32) -> VideoConfig {
        self.keyframe_interval = Some(frames);
        self
    }
}

impl Default for VideoConfig {
    /// Atari frames as ALE renders them, at Gymnasium's 60 fps.
    fn default() -> VideoConfig {
        VideoConfig::new(ATARI_WIDTH, ATARI_HEIGHT)
    }
}

/// A finished file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct VideoSummary {
    pub path: PathBuf,
    pub frames: u64,
    /// Size of the file on disk.
    pub bytes: u64,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VideoFormat {
    Mp4,
    Gif,
}

impl VideoFormat {
    pub fn extension(self) -> &'static str {
        match self {
            VideoFormat::Mp4 => "mp4",
            VideoFormat::Gif => "gif",
        }
    }

    /// The format a path's extension names (case-insensitive), if any.
    pub fn from_path(path: &Path) -> Option<VideoFormat> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "mp4" => Some(VideoFormat::Mp4),
            "gif" => Some(VideoFormat::Gif),
            _ => None,
        }
    }
}

/// Either writer behind one type, so a command can pick the format at run time
/// (`--gif`) and then treat both alike.
pub enum VideoWriter {
    Mp4(Mp4Writer),
    Gif(GifWriter),
}

impl VideoWriter {
    pub fn create(
        path: impl AsRef<Path>,
        format: VideoFormat,
        config: VideoConfig,
    ) -> Result<VideoWriter, VideoError> {
        Ok(match format {
            VideoFormat::Mp4 => VideoWriter::Mp4(Mp4Writer::create(path, config)?),
            VideoFormat::Gif => VideoWriter::Gif(GifWriter::create(path, config)?),
        })
    }

    pub fn push_rgb(&mut self, rgb: &[u8]) -> Result<(), VideoError> {
        match self {
            VideoWriter::Mp4(w) => w.push_rgb(rgb),
            VideoWriter::Gif(w) => w.push_rgb(rgb),
        }
    }

    pub fn push_indexed(&mut self, indices: &[u8], palette: &Palette) -> Result<(), VideoError> {
        match self {
            VideoWriter::Mp4(w) => w.push_indexed(indices, palette),
            VideoWriter::Gif(w) => w.push_indexed(indices, palette),
        }
    }

    pub fn frames(&self) -> u64 {
        match self {
            VideoWriter::Mp4(w) => w.frames(),
            VideoWriter::Gif(w) => w.frames(),
        }
    }

    pub fn path(&self) -> &Path {
        match self {
            VideoWriter::Mp4(w) => w.path(),
            VideoWriter::Gif(w) => w.path(),
        }
    }

    pub fn finish(self) -> Result<VideoSummary, VideoError> {
        match self {
            VideoWriter::Mp4(w) => w.finish(),
            VideoWriter::Gif(w) => w.finish(),
        }
    }
}
