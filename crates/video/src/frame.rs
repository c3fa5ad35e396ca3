//! Checks shared by the writers: settings up front, frame sizes on every push, so a mistake
//! is reported where it was made instead of as a broken file.

use std::path::Path;

use crate::h264::{MAX_FRAME_MBS, MAX_SIDE_MBS};
use crate::{Palette, VideoConfig, VideoError};

pub(crate) const MAX_SCALE: u32 = 16;
pub(crate) const MAX_FPS: u32 = 1000;

#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum Target {
    Mp4,
    Gif,
}

/// Returns the size of the written picture (the frame size times the scale).
pub(crate) fn check_config(
    path: &Path,
    c: &VideoConfig,
    target: Target,
) -> Result<(u32, u32), VideoError> {
    let fail = |reason: String| Err(VideoError::Config { path: path.to_path_buf(), reason });
    if c.width == 0 || c.height == 0 {
        return fail(format!("the frame size {}x{} is empty", c.width, c.height));
    }
    if !(1..=MAX_SCALE).contains(&c.scale) {
        return fail(format!("scale {} is outside 1..={MAX_SCALE}", c.scale));
    }
    if !(1..=MAX_FPS).contains(&c.fps) {
        return fail(format!("{} frames per second is outside 1..={MAX_FPS}", c.fps));
    }
    if c.keyframe_interval == Some(0) {
        return fail("the keyframe interval must be at least 1 frame".into());
    }
    let (w, h) = (c.width as u64 * c.scale as u64, c.height as u64 * c.scale as u64);
    match target {
        Target::Mp4 => {
            if w % 2 == 1 || h % 2 == 1 {
                return fail(format!(
                    "H.264 4:2:0 video needs an even width and height, but the picture is \
                     {w}x{h}; use an even scale such as 2, or write a GIF"
                ));
            }
            let (mb_w, mb_h) = (w.div_ceil(16), h.div_ceil(16));
            if mb_w * mb_h > MAX_FRAME_MBS || mb_w.max(mb_h) > MAX_SIDE_MBS {
                return fail(format!(
                    "{w}x{h} is larger than any H.264 level allows; use a smaller scale"
                ));
            }
        }
        Target::Gif => {
            if w > u16::MAX as u64 || h > u16::MAX as u64 {
                return fail(format!("{w}x{h} is larger than GIF's 65535x65535 limit"));
            }
        }
    }
    Ok((w as u32, h as u32))
}

pub(crate) fn check_len(
    path: &Path,
    frame: u64,
    kind: &'static str,
    width: u32,
    height: u32,
    channels: usize,
    got: usize,
) -> Result<(), VideoError> {
    let expected = width as usize * height as usize * channels;
    if got == expected {
        return Ok(());
    }
    Err(VideoError::FrameSize {
        path: path.to_path_buf(),
        frame,
        kind,
        width,
        height,
        got,
        expected,
    })
}

pub(crate) fn indexed_to_rgb(indices: &[u8], palette: &Palette, rgb: &mut Vec<u8>) {
    rgb.clear();
    rgb.extend(indices.iter().flat_map(|&i| palette[i as usize]));
}

/// Nearest-neighbour enlargement of an interleaved frame with `channels` bytes per pixel,
/// the reference the tests compare decoded pictures with.
#[cfg(test)]
pub(crate) fn upscale(src: &[u8], w: usize, h: usize, channels: usize, s: usize) -> Vec<u8> {
    if s == 1 {
        return src.to_vec();
    }
    let mut out = Vec::with_capacity(src.len() * s * s);
    for row in src.chunks_exact(w * channels).take(h) {
        let start = out.len();
        for px in row.chunks_exact(channels) {
            for _ in 0..s {
                out.extend_from_slice(px);
            }
        }
        let len = out.len() - start;
        for _ in 1..s {
            out.extend_from_within(start..start + len);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn upscale_repeats_pixels_and_rows() {
        let src = [1, 2, 3, 4]; // 2x2, one channel
        assert_eq!(upscale(&src, 2, 2, 1, 2), vec![1, 1, 2, 2, 1, 1, 2, 2, 3, 3, 4, 4, 3, 3, 4, 4]);
        let rgb = [9, 8, 7];
        assert_eq!(upscale(&rgb, 1, 1, 3, 2), [9, 8, 7].repeat(4));
    }

    #[test]
    fn settings_are_checked_with_reasons() {
        let p = Path::new("v/x.mp4");
        let ok = VideoConfig::new(160, 210);
        assert_eq!(check_config(p, &ok, Target::Mp4).unwrap(), (160, 210));
        let scaled = VideoConfig { scale: 3, ..ok.clone() };
        assert_eq!(check_config(p, &scaled, Target::Mp4).unwrap(), (480, 630));
        let odd = VideoConfig { width: 161, ..ok.clone() };
        let msg = check_config(p, &odd, Target::Mp4).unwrap_err().to_string();
        assert!(msg.contains("even width") && msg.contains("v/x.mp4"), "{msg}");
        assert!(check_config(p, &odd, Target::Gif).is_ok(), "GIF takes any size");
        for bad in [
            VideoConfig { width: 0, ..ok.clone() },
            VideoConfig { scale: 0, ..ok.clone() },
            VideoConfig { scale: 17, ..ok.clone() },
            VideoConfig { fps: 0, ..ok.clone() },
            VideoConfig { keyframe_interval: Some(0), ..ok.clone() },
            VideoConfig { width: 9000, height: 9000, ..ok.clone() },
        ] {
            assert!(check_config(p, &bad, Target::Mp4).is_err(), "{bad:?}");
        }
    }
}
