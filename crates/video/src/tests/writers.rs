use super::mp4dec::{decode_all, parse_mp4, parse_sps};
use super::{expected_yuv, gifdec, read, scene};
use crate::gif::lzw_encode;
use crate::{GifWriter, Mp4Writer, VideoConfig, VideoError, VideoFormat, VideoWriter};

fn write_mp4(
    dir: &std::path::Path,
    name: &str,
    config: VideoConfig,
    frames: &[Vec<u8>],
) -> Vec<u8> {
    let path = dir.join(name);
    let mut w = Mp4Writer::create(&path, config).unwrap();
    for f in frames {
        w.push_rgb(f).unwrap();
    }
    let summary = w.finish().unwrap();
    assert_eq!(summary.frames, frames.len() as u64);
    let data = read(&path);
    assert_eq!(summary.bytes, data.len() as u64);
    data
}

#[test]
fn mp4_boxes_and_index_describe_the_stream() {
    let dir = tempfile::tempdir().unwrap();
    let frames: Vec<Vec<u8>> = (0..300).map(scene::rgb).collect();
    let config = VideoConfig::default().keyframe_interval(120);
    let data = write_mp4(dir.path(), "a.mp4", config, &frames);
    let mp4 = parse_mp4(&data).unwrap();
    assert_eq!(mp4.top, vec![*b"ftyp", *b"moov", *b"mdat"], "fast start: index before data");
    assert_eq!(mp4.samples.len(), 300);
    assert_eq!(mp4.sync, vec![1, 121, 241]);
    assert_eq!((mp4.movie_timescale, mp4.movie_duration), (1000, 5000));
    assert_eq!((mp4.media_timescale, mp4.media_duration), (60_000, 300_000));
    assert_eq!(mp4.stts, vec![vec![300, 1000]]);
    assert_eq!((mp4.track_width, mp4.track_height), (160, 210));
    assert_eq!((mp4.entry_width, mp4.entry_height), (160, 210));
    for (s, &size) in mp4.samples.iter().zip(&mp4.sizes) {
        assert_eq!(s.len(), size as usize);
    }
    let sps = parse_sps(&mp4.sps).unwrap();
    assert_eq!(mp4.avcc_profile, [66, 0xC0, 30], "Constrained Baseline, level 3.0");
    assert_eq!((sps.profile, sps.constraints, sps.level), (66, 0xC0, 30));
    assert_eq!((sps.mb_w, sps.mb_h, sps.width, sps.height), (10, 14, 160, 210));
    assert_eq!(sps.colour, Some((6, 6, 6, false)), "BT.601 limited range");
    assert_eq!(sps.fps, Some(60.0));
    assert_eq!(sps.max_num_reorder_frames, Some(0));
    // No file other than the result is left in the directory.
    let names: Vec<_> =
        std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(names, vec!["a.mp4"]);
}

#[test]
fn mp4_decodes_to_exactly_the_converted_frames() {
    let dir = tempfile::tempdir().unwrap();
    let frames: Vec<Vec<u8>> = (0..130).map(scene::rgb).collect();
    let data =
        write_mp4(dir.path(), "b.mp4", VideoConfig::default().keyframe_interval(50), &frames);
    let decoded = decode_all(&parse_mp4(&data).unwrap()).unwrap();
    assert_eq!(decoded.len(), frames.len());
    for (i, (got, f)) in decoded.iter().zip(&frames).enumerate() {
        assert!(*got == expected_yuv(f, 160, 210, 1), "frame {i} differs");
    }
    // P pictures carry only what moved: far less than an IDR's 140 raw macroblocks.
    let mp4 = parse_mp4(&data).unwrap();
    let idr = mp4.sizes[0];
    let p_mean = mp4.sizes[1..50].iter().sum::<u32>() / 49;
    assert!(idr > 140 * 384 && p_mean < idr / 8, "IDR {idr} B, mean P {p_mean} B");
}

#[test]
fn mp4_scales_and_crops_odd_macroblock_sizes() {
    // 50x38 scaled 3x is 150x114: neither is a multiple of 16, so both are cropped.
    let (w, h) = (50usize, 38usize);
    let frames: Vec<Vec<u8>> =
        (0..20).map(|t| (0..w * h * 3).map(|i| ((i * 7 + t * 13) % 256) as u8).collect()).collect();
    let dir = tempfile::tempdir().unwrap();
    let config = VideoConfig::new(w as u32, h as u32).scale(3).fps(30);
    let data = write_mp4(dir.path(), "c.mp4", config, &frames);
    let mp4 = parse_mp4(&data).unwrap();
    let sps = parse_sps(&mp4.sps).unwrap();
    assert_eq!((sps.width, sps.height, sps.mb_w, sps.mb_h), (150, 114, 10, 8));
    assert_eq!(sps.fps, Some(30.0));
    assert_eq!((mp4.track_width, mp4.track_height), (150, 114));
    let decoded = decode_all(&mp4).unwrap();
    for (i, (got, f)) in decoded.iter().zip(&frames).enumerate() {
        assert!(*got == expected_yuv(f, w, h, 3), "frame {i} differs");
    }
}

#[test]
fn indexed_frames_equal_their_rgb_rendering() {
    let dir = tempfile::tempdir().unwrap();
    let palette = scene::palette();
    let mut w =
        VideoWriter::create(dir.path().join("i.mp4"), VideoFormat::Mp4, VideoConfig::default())
            .unwrap();
    for t in 0..10 {
        w.push_indexed(&scene::indices(t), &palette).unwrap();
    }
    assert_eq!(w.frames(), 10);
    w.finish().unwrap();
    let decoded = decode_all(&parse_mp4(&read(&dir.path().join("i.mp4"))).unwrap()).unwrap();
    for (t, got) in decoded.iter().enumerate() {
        assert!(*got == expected_yuv(&scene::rgb(t), 160, 210, 1), "frame {t}");
    }
}

#[test]
fn bad_input_is_refused_with_the_path_and_a_remedy() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("e.mp4");
    let mut w = Mp4Writer::create(&path, VideoConfig::default()).unwrap();
    let err = w.push_rgb(&[0; 100]).unwrap_err();
    assert!(matches!(err, VideoError::FrameSize { got: 100, expected: 100_800, .. }));
    let msg = err.to_string();
    assert!(msg.contains("e.mp4") && msg.contains("160x210 RGB"), "{msg}");
    // A wrong frame is refused without harming the writer.
    w.push_rgb(&scene::rgb(0)).unwrap();
    assert!(w.push_indexed(&[0; 5], &scene::palette()).is_err());
    w.finish().unwrap();

    let empty = Mp4Writer::create(dir.path().join("none.mp4"), VideoConfig::default()).unwrap();
    let msg = empty.finish().unwrap_err().to_string();
    assert!(msg.contains("none.mp4") && msg.contains("push at least one frame"), "{msg}");
    assert!(!dir.path().join("none.mp4").exists());

    let missing = dir.path().join("no/such/dir/x.mp4");
    let msg = Mp4Writer::create(&missing, VideoConfig::default()).err().unwrap().to_string();
    assert!(msg.contains("no/such/dir") && msg.contains("writable"), "{msg}");
    let msg = GifWriter::create(&missing, VideoConfig::default()).err().unwrap().to_string();
    assert!(msg.contains("no/such/dir"), "{msg}");

    // Dropping a writer without finish leaves nothing behind.
    let mut g = GifWriter::create(dir.path().join("dropped.gif"), VideoConfig::default()).unwrap();
    g.push_rgb(&scene::rgb(0)).unwrap();
    drop(g);
    let mut names: Vec<_> =
        std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    names.sort();
    assert_eq!(names, vec!["e.mp4"]);
}

#[test]
fn finishing_replaces_an_existing_file_whole() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("r.gif");
    std::fs::write(&path, b"old").unwrap();
    let mut g = GifWriter::create(&path, VideoConfig::default()).unwrap();
    g.push_rgb(&scene::rgb(0)).unwrap();
    assert_eq!(read(&path), b"old", "the old file stays until finish");
    g.finish().unwrap();
    assert_eq!(gifdec::decode(&read(&path)).unwrap().frames.len(), 1);
}

#[test]
fn gif_shows_every_frame_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("g.gif");
    let palette = scene::palette();
    let mut g = GifWriter::create(&path, VideoConfig::default()).unwrap();
    let mut expected = Vec::new();
    for t in 0..200 {
        if t % 2 == 0 {
            g.push_indexed(&scene::indices(t), &palette).unwrap();
        } else {
            g.push_rgb(&scene::rgb(t)).unwrap();
        }
        expected.push(scene::rgb(t));
    }
    // An unchanged frame still counts as a frame.
    g.push_rgb(&scene::rgb(199)).unwrap();
    expected.push(scene::rgb(199));
    let summary = g.finish().unwrap();
    let gif = gifdec::decode(&read(&path)).unwrap();
    assert_eq!((gif.width, gif.height), (160, 210));
    assert!(gif.loops_forever);
    assert_eq!(gif.frames.len(), 201);
    assert_eq!(gif.local_tables, 0, "Atari colours fit the global table");
    assert!(gif.delays.iter().all(|&d| d == 2), "60 fps is written as 2/100 s frames");
    for (t, (got, want)) in gif.frames.iter().zip(&expected).enumerate() {
        assert!(got == want, "frame {t} differs");
    }
    assert!(summary.bytes < 200 * 2_000, "{} bytes for 201 frames", summary.bytes);
}

#[test]
fn gif_scales_and_handles_many_colours() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.gif");
    let (w, h) = (40usize, 30usize);
    let colour = |k: usize| [(k * 37 % 256) as u8, (k * 11 % 256) as u8, (k / 256 * 50) as u8];
    // Frame 0: 200 colours (global table). Frame 1: 100 more (a local table, exact).
    // Frame 2: 1200 colours (reduced to the colour cube). Frame 3: back to frame 0.
    let f0: Vec<u8> = (0..w * h).flat_map(|i| colour(i % 200)).collect();
    let f1: Vec<u8> = (0..w * h).flat_map(|i| colour(200 + i % 100)).collect();
    let f2: Vec<u8> = (0..w * h)
        .flat_map(|i| [(i % 256) as u8, (i / 5 % 256) as u8, (i * 3 % 256) as u8])
        .collect();
    let config = VideoConfig::new(w as u32, h as u32).scale(2).fps(25);
    let mut g = GifWriter::create(&path, config).unwrap();
    for f in [&f0, &f1, &f2, &f0] {
        g.push_rgb(f).unwrap();
    }
    g.finish().unwrap();
    let gif = gifdec::decode(&read(&path)).unwrap();
    assert_eq!((gif.width, gif.height, gif.frames.len()), (80, 60, 4));
    assert_eq!(gif.delays, vec![4, 4, 4, 4]);
    assert_eq!(gif.local_tables, 2, "frames 1 and 2 bring colours the global table lacks");
    let unscale = |f: &[u8]| -> Vec<u8> {
        (0..h * w)
            .flat_map(|i| {
                let (x, y) = (i % w, i / w);
                let p = (y * 2 * 80 + x * 2) * 3;
                [f[p], f[p + 1], f[p + 2]]
            })
            .collect()
    };
    assert_eq!(unscale(&gif.frames[0]), f0);
    assert_eq!(unscale(&gif.frames[1]), f1);
    let worst = unscale(&gif.frames[2]).iter().zip(&f2).map(|(a, b)| a.abs_diff(*b)).max();
    assert!(worst.unwrap() <= 26, "cube error {worst:?}");
    assert_eq!(unscale(&gif.frames[3]), f0);
    // Every enlarged pixel is a 2x2 block of one colour.
    let f = &gif.frames[1];
    for y in 0..60 {
        for x in 0..80 {
            let p = (y * 80 + x) * 3;
            let q = ((y / 2 * 2) * 80 + x / 2 * 2) * 3;
            assert_eq!(f[p..p + 3], f[q..q + 3]);
        }
    }
}

#[test]
fn lzw_round_trips_through_table_resets() {
    let mut seed = 12345u64;
    let mut noise = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 33) as u8
    };
    let random: Vec<u8> = (0..200_000).map(|_| noise()).collect();
    let runs: Vec<u8> = (0..300_000).map(|i| ((i / 97) % 5) as u8).collect();
    let few: Vec<u8> = (0..100_000).map(|_| noise() % 3).collect();
    for data in [random, runs, few, vec![7], vec![]] {
        let coded = lzw_encode(&data);
        assert_eq!(gifdec::lzw_decode(&coded, 8).unwrap(), data);
    }
}
