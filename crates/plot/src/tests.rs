//! Charts are checked by decoding the PNG files they produce (`Image::from_png`: inflate,
//! then undo each row's filter, code apart from the encoder's) and looking at pixels.

use crate::stats::{aggregate, bucket_mean, Spread};
use crate::{check_size, Chart, Image, Series, MAX_SIZE, MIN_SIZE, PALETTE};

/// Decodes a PNG this crate wrote into (width, height, pixels), through `Image::from_png`.
fn decode_png(data: &[u8]) -> (u32, u32, Vec<u8>) {
    let img = Image::from_png(data).expect("a PNG this crate reads back");
    (img.width(), img.height(), img.as_rgb().to_vec())
}

fn count_near(img: &[u8], c: [u8; 3], tolerance: u8) -> usize {
    img.chunks_exact(3).filter(|p| p.iter().zip(c).all(|(a, b)| a.abs_diff(b) <= tolerance)).count()
}

fn rising(n: usize) -> Vec<(f64, f64)> {
    (0..n).map(|i| (i as f64 * 10_000.0, (i as f64).sqrt())).collect()
}

#[test]
fn png_round_trips_every_filter_case() {
    // Noise, gradients and flat areas make the encoder pick different filters per row.
    let mut img = Image::new(37, 23, [250, 250, 250]);
    for y in 0..23 {
        for x in 0..37 {
            let v = match y % 4 {
                0 => (x * 7) as u8,
                1 => ((x * 31 + y * 17) % 251) as u8,
                2 => 200,
                _ => (x * y) as u8,
            };
            img.blend(x, y, [v, v.wrapping_mul(3), 255 - v], 1.0);
        }
    }
    let (w, h, px) = decode_png(&img.to_png());
    assert_eq!((w, h), (37, 23));
    assert_eq!(px, img.as_rgb());
}

#[test]
fn chart_png_has_background_frame_series_and_legend() {
    let chart = Chart::new("Breakout")
        .x_label("steps")
        .y_label("return")
        .series(Series::line("DQN", rising(200)))
        .series(Series::line("Double DQN", rising(200).into_iter().map(|(x, y)| (x, y * 1.3))));
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("c.png");
    chart.render(1000, 600).save_png(&path).unwrap();
    let (w, h, px) = decode_png(&std::fs::read(&path).unwrap());
    assert_eq!((w, h), (1000, 600));
    let at = |x: usize, y: usize| {
        [px[(y * 1000 + x) * 3], px[(y * 1000 + x) * 3 + 1], px[(y * 1000 + x) * 3 + 2]]
    };
    assert_eq!(at(2, 2), [255, 255, 255], "background");
    // The frame's left edge is a vertical grey line through the middle rows.
    let frame_x = (0..500).find(|&x| at(x, 300) == [150, 150, 150]).expect("a frame line");
    assert!((40..200).contains(&frame_x), "frame at x={frame_x}");
    assert!((200..400).all(|y| at(frame_x, y) == [150, 150, 150]));
    // Both series colours are drawn with solid 2-pixel lines (hundreds of exact pixels).
    assert!(count_near(&px, PALETTE[0], 0) > 500, "first series");
    assert!(count_near(&px, PALETTE[1], 0) > 500, "second series");
    // Text: dark ink for the title and labels.
    assert!(count_near(&px, [34, 34, 34], 0) > 300);
}

#[test]
fn bands_are_shaded_in_a_tint_of_the_series_colour() {
    let runs: Vec<Vec<(f64, f64)>> =
        (0..3).map(|s| rising(100).into_iter().map(|(x, y)| (x, y + s as f64)).collect()).collect();
    let grid: Vec<f64> = (0..100).map(|i| i as f64 * 10_000.0).collect();
    let agg = aggregate(&runs, &grid);
    let img = Chart::new("")
        .series(Series::from_aggregate("mean", &agg, Spread::MinMax).colour([200, 0, 0]))
        .render(640, 400);
    // 20% of (200, 0, 0) over white.
    let tint = [244, 204, 204];
    assert!(count_near(img.as_rgb(), tint, 2) > 2_000, "band area");
    assert!(count_near(img.as_rgb(), [200, 0, 0], 0) > 200, "mean line");
}

#[test]
fn empty_and_non_finite_data_render_a_no_data_chart() {
    let empty = Chart::new("nothing yet").x_label("steps").y_label("return").render(640, 400);
    let nan = Chart::new("nothing yet")
        .x_label("steps")
        .y_label("return")
        .series(Series::line("DQN", [(f64::NAN, 1.0), (1.0, f64::INFINITY)]))
        .render(640, 400);
    assert_eq!(empty.as_rgb(), nan.as_rgb(), "non-finite points are skipped");
    // The note sits in the middle of the plot in the frame's grey.
    let grey = (0..640 * 400).filter(|&i| {
        let (x, y) = (i % 640, i / 640);
        (250..400).contains(&x)
            && (150..250).contains(&y)
            && empty.pixel(x as u32, y as u32) == Some([150, 150, 150])
    });
    assert!(grey.count() > 20, "\"no data\" is written");
    // Some finite points among NaNs still draw.
    let some = Chart::new("")
        .series(Series::line("x", [(0.0, 1.0), (f64::NAN, 2.0), (2.0, 3.0)]))
        .render(640, 400);
    assert!(count_near(some.as_rgb(), PALETTE[0], 0) > 50);
}

#[test]
fn degenerate_sizes_and_values_do_not_panic() {
    for (w, h) in [(0, 0), (1, 1), (16, 16), (50, 30), (3000, 200)] {
        let img = Chart::new("a very long title that does not fit anywhere at all")
            .x_label("x")
            .y_label("y")
            .series(Series::line("one point", [(5.0, 5.0)]))
            .series(Series::band("flat", [(0.0, 1.0), (1.0, 1.0)], [1.0, 1.0], [1.0, 1.0]))
            .render(w, h);
        assert!(img.width() >= 16 && img.height() >= 16);
    }
    let huge = Chart::new("")
        .series(Series::line("big", [(0.0, -1e300), (1.0, 1e300), (1e-300, 0.0)]))
        .render(320, 200);
    assert_eq!(huge.width(), 320);
    let fixed = Chart::new("")
        .x_range(0.0, 1.0)
        .y_range(0.0, 1.0)
        .series(Series::line("outside", [(-5.0, -5.0), (5.0, 5.0)]))
        .render(320, 200);
    assert!(count_near(fixed.as_rgb(), PALETTE[0], 0) > 50, "clipped to the plot");
}

#[test]
fn log_axis_skips_non_positive_values() {
    let pts: Vec<(f64, f64)> =
        (0..50).map(|i| (i as f64, 10f64.powf(i as f64 / 10.0) - 1.0)).collect();
    let img = Chart::new("loss").log_y(true).series(Series::line("loss", pts)).render(640, 400);
    assert!(count_near(img.as_rgb(), PALETTE[0], 0) > 100);
}

#[test]
fn save_reports_unwritable_places() {
    let img = Chart::new("").render(100, 100);
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("no/such/dir/c.png");
    let msg = img.save_png(&missing).unwrap_err().to_string();
    assert!(msg.contains("no/such/dir") && msg.contains("writable"), "{msg}");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0, "nothing left behind");
}

#[test]
fn bucketed_curves_share_x_values_for_aggregation() {
    let a = bucket_mean(&[(500.0, 1.0), (1500.0, 3.0)], 1000.0);
    let b = bucket_mean(&[(700.0, 3.0), (1200.0, 5.0)], 1000.0);
    let agg = aggregate(&[a, b], &[1000.0, 2000.0]);
    assert_eq!(agg.mean, vec![2.0, 4.0]);
}

#[test]
fn sizes_outside_the_drawable_range_are_refused_by_check_size() {
    for (w, h) in [(16, 16), (1000, 600), (MAX_SIZE, MAX_SIZE)] {
        check_size(w, h).unwrap();
    }
    for (w, h) in [(0, 600), (15, 600), (1000, 0), (MAX_SIZE + 1, 600), (u32::MAX, u32::MAX)] {
        let msg = check_size(w, h).unwrap_err().to_string();
        assert!(msg.contains(&format!("{w}x{h} pixels")), "{msg}");
        assert!(msg.contains(&format!("{MIN_SIZE} to {MAX_SIZE} pixels")), "{msg}");
    }
    // What render clamps to is what check_size allows.
    let img = Chart::new("").render(u32::MAX, 0);
    assert_eq!((img.width(), img.height()), (MAX_SIZE, MIN_SIZE));
}

#[test]
fn an_rgb_frame_saves_as_itself_and_a_wrong_length_is_refused() {
    let rgb: Vec<u8> = (0..160 * 210 * 3).map(|i| (i * 7 % 256) as u8).collect();
    let img = Image::from_rgb(160, 210, rgb.clone()).unwrap();
    let (w, h, px) = decode_png(&img.to_png());
    assert_eq!((w, h), (160, 210));
    assert_eq!(px, rgb);
    let e = Image::from_rgb(160, 210, vec![0; 10]).unwrap_err().to_string();
    assert_eq!(e, "an RGB image of 160x210 pixels needs 100800 bytes, got 10");
}
