//! ffmpeg is the reference decoder browsers share code with; when it is installed it must
//! agree with us. These tests pass without it (printing a note), but fail on any
//! disagreement when it is there.

use std::collections::HashMap;
use std::path::Path;
use std::process::Command;

use super::{expected_yuv, have, scene};
use crate::{GifWriter, Mp4Writer, VideoConfig};

fn run(tool: &str, args: &[&str], file: &Path) -> Vec<u8> {
    let out = Command::new(tool)
        .args(["-v", "error"])
        .args(args.iter().take_while(|a| **a != "FILE"))
        .arg(file)
        .args(args.iter().skip_while(|a| **a != "FILE").skip(1))
        .output()
        .unwrap_or_else(|e| panic!("running {tool}: {e}"));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{tool} failed on {}: {stderr}", file.display());
    assert!(stderr.trim().is_empty(), "{tool} reported problems with {}: {stderr}", file.display());
    out.stdout
}

fn probe(file: &Path) -> HashMap<String, String> {
    let args = [
        "-count_frames",
        "-select_streams",
        "v:0",
        "-show_entries",
        "stream=codec_name,profile,level,width,height,pix_fmt,nb_read_frames,r_frame_rate",
        "-of",
        "default=noprint_wrappers=1",
        "FILE",
    ];
    let text = String::from_utf8(run("ffprobe", &args, file)).unwrap();
    text.lines()
        .filter_map(|l| l.split_once('='))
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect()
}

fn decode(file: &Path, pix_fmt: &str) -> Vec<u8> {
    let args =
        ["-i", "FILE", "-f", "rawvideo", "-pix_fmt", pix_fmt, "-fps_mode", "passthrough", "-"];
    run("ffmpeg", &args, file)
}

#[test]
fn ffprobe_reads_frame_count_size_and_profile() {
    if !have("ffprobe") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    for (name, config, frames, level) in [
        ("atari.mp4", VideoConfig::default().keyframe_interval(60), 150usize, "30"),
        ("scaled.mp4", VideoConfig::default().scale(3), 30, "31"),
    ] {
        let path = dir.path().join(name);
        let mut w = Mp4Writer::create(&path, config.clone()).unwrap();
        for t in 0..frames {
            w.push_rgb(&scene::rgb(t)).unwrap();
        }
        w.finish().unwrap();
        let p = probe(&path);
        let want = |k: &str| p.get(k).map(String::as_str).unwrap_or("<missing>");
        assert_eq!(want("codec_name"), "h264", "{p:?}");
        assert_eq!(want("profile"), "Constrained Baseline", "{p:?}");
        assert_eq!(want("level"), level, "{p:?}");
        assert_eq!(want("pix_fmt"), "yuv420p", "{p:?}");
        assert_eq!(want("width"), (160 * config.scale).to_string(), "{p:?}");
        assert_eq!(want("height"), (210 * config.scale).to_string(), "{p:?}");
        assert_eq!(want("nb_read_frames"), frames.to_string(), "{p:?}");
        assert_eq!(want("r_frame_rate"), "60/1", "{p:?}");
    }
}

#[test]
fn ffmpeg_decodes_our_yuv_exactly_and_rgb_closely() {
    if !have("ffmpeg") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let (w, h) = (160usize, 210usize);
    let path = dir.path().join("x.mp4");
    let mut writer =
        Mp4Writer::create(&path, VideoConfig::default().keyframe_interval(40)).unwrap();
    let frames: Vec<Vec<u8>> = (0..100).map(scene::rgb).collect();
    for f in &frames {
        writer.push_rgb(f).unwrap();
    }
    writer.finish().unwrap();

    let yuv = decode(&path, "yuv420p");
    let size = w * h * 3 / 2;
    assert_eq!(yuv.len(), size * frames.len(), "ffmpeg returned a different number of frames");
    for (t, (got, f)) in yuv.chunks_exact(size).zip(&frames).enumerate() {
        let pic = expected_yuv(f, w, h, 1);
        let mut want = Vec::with_capacity(size);
        for y in 0..h {
            want.extend_from_slice(&pic.y[y * pic.width..][..w]);
        }
        for plane in [&pic.cb, &pic.cr] {
            for y in 0..h / 2 {
                want.extend_from_slice(&plane[y * pic.width / 2..][..w / 2]);
            }
        }
        assert!(got == want.as_slice(), "frame {t}: ffmpeg's Y'CbCr differs from ours");
    }

    // Back to RGB: exact up to the 8-bit conversion and 4:2:0 chroma, which only blurs
    // colour across the odd pixel edges of the scene. Compare where 2x2 blocks are flat.
    let rgb = decode(&path, "rgb24");
    assert_eq!(rgb.len(), w * h * 3 * frames.len());
    let mut worst = 0u8;
    for (got, f) in rgb.chunks_exact(w * h * 3).zip(&frames) {
        for by in 0..h / 2 {
            for bx in 0..w / 2 {
                let px = |x, y| ((2 * by + y) * w + 2 * bx + x) * 3;
                let flat = (0..4).all(|k| f[px(k % 2, k / 2)..][..3] == f[px(0, 0)..][..3]);
                // Decoders interpolate chroma from neighbouring blocks too: skip blocks
                // next to a colour edge.
                let near_edge = (bx == 0 || by == 0 || bx + 1 == w / 2 || by + 1 == h / 2)
                    || [(-1i32, 0i32), (1, 0), (0, -1), (0, 1)].iter().any(|&(dx, dy)| {
                        let q = (((2 * by) as i32 + 2 * dy) as usize * w
                            + ((2 * bx) as i32 + 2 * dx) as usize)
                            * 3;
                        f[q..q + 3] != f[px(0, 0)..][..3]
                    });
                if flat && !near_edge {
                    for k in 0..4 {
                        let p = px(k % 2, k / 2);
                        for c in 0..3 {
                            worst = worst.max(got[p + c].abs_diff(f[p + c]));
                        }
                    }
                }
            }
        }
    }
    assert!(worst <= 4, "RGB after ffmpeg differs by up to {worst} on flat areas");
}

#[test]
fn ffmpeg_reads_the_gif_frame_for_frame() {
    if !have("ffmpeg") || !have("ffprobe") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("x.gif");
    let palette = scene::palette();
    let mut g = GifWriter::create(&path, VideoConfig::default().scale(2)).unwrap();
    for t in 0..120 {
        g.push_indexed(&scene::indices(t), &palette).unwrap();
    }
    g.push_indexed(&scene::indices(119), &palette).unwrap(); // an unchanged frame
    g.finish().unwrap();
    let p = probe(&path);
    assert_eq!(p.get("codec_name").map(String::as_str), Some("gif"), "{p:?}");
    assert_eq!(p.get("nb_read_frames").map(String::as_str), Some("121"), "{p:?}");
    assert_eq!(p.get("width").map(String::as_str), Some("320"), "{p:?}");
    let rgb = decode(&path, "rgb24");
    let size = 320 * 420 * 3;
    assert_eq!(rgb.len(), size * 121);
    for (t, got) in rgb.chunks_exact(size).enumerate() {
        let f = scene::rgb(t.min(119));
        let want: Vec<u8> = crate::frame::upscale(&f, 160, 210, 3, 2);
        assert!(got == want.as_slice(), "frame {t}: ffmpeg shows other pixels");
    }
}
