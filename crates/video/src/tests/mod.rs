//! Tests that read the written files back: our own strict decoders here, ffmpeg and Xvfb
//! where they are installed.

mod ffmpeg;
mod gifdec;
mod mp4dec;
mod scene;
mod writers;
mod xvfb;

use std::path::Path;
use std::process::Command;

use crate::yuv::Yuv420;

/// The Y'CbCr picture the encoder must reproduce for an RGB frame.
fn expected_yuv(rgb: &[u8], w: usize, h: usize, scale: usize) -> Yuv420 {
    let pw = (w * scale).div_ceil(16) * 16;
    let ph = (h * scale).div_ceil(16) * 16;
    let mut pic = Yuv420::black(pw, ph);
    pic.fill_from_rgb(rgb, w, h, scale);
    pic
}

/// Whether an external tool can be run; tests that need it print why they did not run.
fn have(tool: &str) -> bool {
    let found = Command::new(tool).arg("-version").output().is_ok()
        || Command::new(tool).arg("-help").output().is_ok();
    if !found {
        eprintln!(
            "NOTE: `{tool}` is not on PATH, so this check did not run (install it to run it)"
        );
    }
    found
}

fn read(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("reading {}: {e}", path.display()))
}
