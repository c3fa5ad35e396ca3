//! Writes a 3,000-frame (50 s at 60 fps) Breakout-like recording as MP4 and GIF, at 1x and
//! 3x, and prints their sizes, so the cost of the lossless encoders can be judged on
//! Atari-like content without a ROM.
//!
//! `cargo run --release -p video --example atari_sample -- [OUT_DIR]`

#[path = "../src/tests/scene.rs"]
mod scene;

use std::time::Instant;

use video::{VideoConfig, VideoFormat, VideoWriter};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::args().nth(1).unwrap_or_else(|| ".".into());
    std::fs::create_dir_all(&dir)?;
    let palette = scene::palette();
    let frames = 3_000;
    for (format, scale) in
        [(VideoFormat::Mp4, 1), (VideoFormat::Mp4, 3), (VideoFormat::Gif, 1), (VideoFormat::Gif, 3)]
    {
        let path = format!("{dir}/sample-{scale}x.{}", format.extension());
        let start = Instant::now();
        let mut w = VideoWriter::create(&path, format, VideoConfig::default().scale(scale))?;
        for t in 0..frames {
            // Both input forms, as an evaluation might use either.
            if t % 2 == 0 {
                w.push_indexed(&scene::indices(t), &palette)?;
            } else {
                w.push_rgb(&scene::rgb(t))?;
            }
        }
        let s = w.finish()?;
        println!(
            "{}: {} frames, {} bytes ({:.0} bytes/frame), written in {:.2} s",
            s.path.display(),
            s.frames,
            s.bytes,
            s.bytes as f64 / s.frames as f64,
            start.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
