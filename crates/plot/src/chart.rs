use crate::font::{self, CAP_H, GLYPH_H};
use crate::image::{Image, Mask, Rgb};
use crate::stats::{Aggregate, Spread};
use crate::ticks::{self, Ticks};
use crate::PlotError;

/// Distinct, colour-blind-friendly line colours, used in order for series without one.
pub const PALETTE: [Rgb; 10] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [140, 86, 75],
    [227, 119, 194],
    [127, 127, 127],
    [188, 189, 34],
    [23, 190, 207],
];

const BACKGROUND: Rgb = [255, 255, 255];
const GRID: Rgb = [232, 232, 232];
const FRAME: Rgb = [150, 150, 150];
const INK: Rgb = [34, 34, 34];
const SOFT_INK: Rgb = [85, 85, 85];
const BAND_ALPHA: f32 = 0.2;

/// One curve: a line, optionally with a shaded band (e.g. mean and spread over seeds).
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    name: String,
    points: Vec<(f64, f64)>,
    /// Lower and upper band edges, one per point.
    band: Option<(Vec<f64>, Vec<f64>)>,
    colour: Option<Rgb>,
    width: Option<f64>,
}

impl Series {
    /// A line through `points` (x, y). Points with a non-finite coordinate are skipped.
    pub fn line(name: impl Into<String>, points: impl IntoIterator<Item = (f64, f64)>) -> Series {
        Series {
            name: name.into(),
            points: points.into_iter().collect(),
            band: None,
            colour: None,
            width: None,
        }
    }

    /// A line through `mean` with the area from `lo` to `hi` shaded; `lo[i]` and `hi[i]`
    /// belong to `mean[i]`. Extra values in any of the three are ignored.
    pub fn band(
        name: impl Into<String>,
        mean: impl IntoIterator<Item = (f64, f64)>,
        lo: impl IntoIterator<Item = f64>,
        hi: impl IntoIterator<Item = f64>,
    ) -> Series {
        let mut s = Series::line(name, mean);
        let (mut lo, mut hi): (Vec<f64>, Vec<f64>) =
            (lo.into_iter().collect(), hi.into_iter().collect());
        let n = s.points.len().min(lo.len()).min(hi.len());
        s.points.truncate(n);
        lo.truncate(n);
        hi.truncate(n);
        s.band = Some((lo, hi));
        s
    }

    /// The mean of several runs with the chosen spread shaded.
    pub fn from_aggregate(name: impl Into<String>, agg: &Aggregate, spread: Spread) -> Series {
        let (lo, hi) = agg.band(spread);
        Series::band(name, agg.mean_points(), lo, hi)
    }

    pub fn colour(mut self, c: Rgb) -> Series {
        self.colour = Some(c);
        self
    }

    /// Line width in pixels (default 2 on large charts, 1.5 on small ones).
    pub fn width(mut self, px: f64) -> Series {
        self.width = Some(px);
        self
    }
}

/// A line chart. Build it, then [`Chart::render`] it at any size.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Chart {
    title: String,
    x_label: String,
    y_label: String,
    series: Vec<Series>,
    log_y: bool,
    x_range: Option<(f64, f64)>,
    y_range: Option<(f64, f64)>,
}

/// The smallest chart side in pixels that [`Chart::render`] draws.
pub const MIN_SIZE: u32 = 16;

/// The largest chart side in pixels. Drawing holds the image (3 bytes a pixel), a coverage
/// mask of the plot area (4 bytes a pixel) and the PNG's rows at once: about 750 MB at
/// 8192x8192, four times that at twice the side.
pub const MAX_SIZE: u32 = 8192;

/// Refuses a chart size outside [`MIN_SIZE`]..=[`MAX_SIZE`], which [`Chart::render`] would
/// silently clamp.
pub fn check_size(width: u32, height: u32) -> Result<(), PlotError> {
    let ok = |v: u32| (MIN_SIZE..=MAX_SIZE).contains(&v);
    if ok(width) && ok(height) {
        Ok(())
    } else {
        Err(PlotError::Size { width, height })
    }
}

impl Chart {
    pub fn new(title: impl Into<String>) -> Chart {
        Chart { title: title.into(), ..Chart::default() }
    }

    pub fn x_label(mut self, label: impl Into<String>) -> Chart {
        self.x_label = label.into();
        self
    }

    pub fn y_label(mut self, label: impl Into<String>) -> Chart {
        self.y_label = label.into();
        self
    }

    pub fn series(mut self, s: Series) -> Chart {
        self.series.push(s);
        self
    }

    /// A logarithmic y axis; values that are not positive are skipped.
    pub fn log_y(mut self, on: bool) -> Chart {
        self.log_y = on;
        self
    }

    /// Fixes the x axis instead of fitting it to the data (ignored unless lo < hi).
    pub fn x_range(mut self, lo: f64, hi: f64) -> Chart {
        self.x_range = Some((lo, hi));
        self
    }

    /// Fixes the y axis instead of fitting it to the data (ignored unless lo < hi, and
    /// for a log axis unless lo > 0).
    pub fn y_range(mut self, lo: f64, hi: f64) -> Chart {
        self.y_range = Some((lo, hi));
        self
    }

    /// Draws the chart. Sizes are clamped to [`MIN_SIZE`]..=[`MAX_SIZE`] pixels (callers that
    /// take a size from a user refuse one outside with [`check_size`] first). Charts of at
    /// least 600x360 pixels use text twice as large, so labels stay readable in a report.
    /// Empty data gives axes with a "no data" note.
    pub fn render(&self, width: u32, height: u32) -> Image {
        let (w, h) =
            (width.clamp(MIN_SIZE, MAX_SIZE) as i64, height.clamp(MIN_SIZE, MAX_SIZE) as i64);
        let mut img = Image::new(w as u32, h as u32, BACKGROUND);
        let s: usize = if w >= 600 && h >= 360 { 2 } else { 1 };
        let si = s as i64;
        let line_width = if s == 2 { 2.0 } else { 1.5 };

        let data = self.prepared();
        let has_data = data.iter().any(|d| !d.points.is_empty());
        let (x_ticks, y_ticks, left, top, right, bottom);
        {
            // Vertical layout first: it fixes the plot height, which sets the y ticks,
            // whose label widths set the left margin, which sets the x ticks.
            let margin = 10 * si;
            let text_h = GLYPH_H as i64 * si;
            let title_h = if self.title.is_empty() { 0 } else { text_h + si * 2 + 8 * si };
            top = margin + title_h + 4 * si;
            let x_label_h = if self.x_label.is_empty() { 0 } else { text_h + 6 * si };
            bottom = h - margin - x_label_h - text_h - 8 * si;
            let plot_h = (bottom - top).max(1);
            y_ticks = self.y_ticks(&data, (plot_h / (45 * si)).clamp(2, 10) as usize);
            let y_labels = self.y_tick_labels(&y_ticks);
            let widest = y_labels.iter().map(|l| font::text_width(l, s)).max().unwrap_or(0) as i64;
            let y_label_w = if self.y_label.is_empty() { 0 } else { text_h + 8 * si };
            left = margin + y_label_w + widest + 8 * si;
            right = w - margin - 10 * si;
            let plot_w = (right - left).max(1);
            let mut target = (plot_w / (75 * si)).clamp(2, 10) as usize;
            loop {
                let t = self.x_ticks(&data, target);
                let labels = ticks::labels(&t.values);
                let widest = labels.iter().map(|l| font::text_width(l, s)).max().unwrap_or(0);
                let spacing = plot_w as f64 / (t.values.len().max(2) - 1) as f64;
                if spacing >= (widest + 12 * s) as f64 || target <= 2 {
                    x_ticks = t;
                    break;
                }
                target -= 1;
            }
        }
        // On tiny images the margins eat everything; keep a plot area of a few pixels so
        // the drawing code never sees an inverted rectangle.
        let (right, bottom) = (right.max(left + 2), bottom.max(top + 2));
        let plot = Plot {
            left,
            top,
            right,
            bottom,
            x: (x_ticks.lo, x_ticks.hi),
            y: (self.axis(y_ticks.lo), self.axis(y_ticks.hi)),
        };

        // Grid under everything.
        for &v in &x_ticks.values {
            let px = plot.px(v).round() as i64;
            if px > left && px < right {
                img.fill_rect(px, top, px + 1, bottom, GRID, 1.0);
            }
        }
        for &v in &y_ticks.values {
            let py = plot.py(self.axis(v)).round() as i64;
            if py > top && py < bottom {
                img.fill_rect(left, py, right, py + 1, GRID, 1.0);
            }
        }

        // Bands, then lines, each series in its own coverage mask.
        for d in &data {
            if d.band.is_empty() {
                continue;
            }
            let mut mask = Mask::new(left, top, right, bottom);
            fill_band(&mut mask, &plot, &d.band);
            mask.paint(&mut img, d.colour, BAND_ALPHA);
        }
        for d in &data {
            let mut mask = Mask::new(left, top, right, bottom);
            let width = d.width.unwrap_or(line_width);
            let pts: Vec<(f64, f64)> =
                d.points.iter().map(|&(x, y)| (plot.px(x), plot.py(y))).collect();
            if let [p] = pts.as_slice() {
                mask.segment(*p, *p, width * 2.0);
            }
            for pair in pts.windows(2) {
                mask.segment(pair[0], pair[1], width);
            }
            mask.paint(&mut img, d.colour, 1.0);
        }

        // Frame, ticks and their labels.
        img.fill_rect(left, top, right, top + 1, FRAME, 1.0);
        img.fill_rect(left, bottom - 1, right, bottom, FRAME, 1.0);
        img.fill_rect(left, top, left + 1, bottom, FRAME, 1.0);
        img.fill_rect(right - 1, top, right, bottom, FRAME, 1.0);
        let tick = 4 * si;
        let cap = (CAP_H * s) as i64;
        for (v, label) in x_ticks.values.iter().zip(ticks::labels(&x_ticks.values)) {
            let px = (plot.px(*v).round() as i64).clamp(left, right - 1);
            img.fill_rect(px, bottom, px + 1, bottom + tick, FRAME, 1.0);
            let tw = font::text_width(&label, s) as i64;
            img.text(px - tw / 2, bottom + tick + 3 * si, &label, s, SOFT_INK);
        }
        for (v, label) in y_ticks.values.iter().zip(self.y_tick_labels(&y_ticks)) {
            let py = (plot.py(self.axis(*v)).round() as i64).clamp(top, bottom - 1);
            img.fill_rect(left - tick, py, left, py + 1, FRAME, 1.0);
            let tw = font::text_width(&label, s) as i64;
            img.text(left - tick - 3 * si - tw, py - cap / 2, &label, s, SOFT_INK);
        }

        // Axis labels and title.
        let text_h = GLYPH_H as i64 * si;
        if !self.x_label.is_empty() {
            let tw = font::text_width(&self.x_label, s) as i64;
            let y = bottom + tick + 3 * si + text_h + 6 * si;
            img.text((left + right) / 2 - tw / 2, y, &self.x_label, s, INK);
        }
        if !self.y_label.is_empty() {
            let tw = font::text_width(&self.y_label, s) as i64;
            img.text_up(10 * si, (top + bottom) / 2 - tw / 2, &self.y_label, s, INK);
        }
        if !self.title.is_empty() {
            let ts = s + 1;
            let tw = font::text_width(&self.title, ts) as i64;
            let x = ((left + right) / 2 - tw / 2).max(2);
            img.text(x, 10 * si, &self.title, ts, INK);
        }

        if has_data {
            self.legend(&mut img, &plot, &data, s, line_width);
        } else {
            let note = "no data";
            let tw = font::text_width(note, s) as i64;
            let (cx, cy) = ((left + right) / 2, (top + bottom) / 2);
            img.text(cx - tw / 2, cy - cap / 2, note, s, FRAME);
        }
        img
    }

    /// A y value in axis units (log10 of it on a log axis).
    fn axis(&self, y: f64) -> f64 {
        if self.log_y {
            y.log10()
        } else {
            y
        }
    }

    fn prepared(&self) -> Vec<Prepared> {
        let usable = |x: f64, y: f64| x.is_finite() && y.is_finite() && (!self.log_y || y > 0.0);
        self.series
            .iter()
            .enumerate()
            .map(|(i, s)| {
                let points = s
                    .points
                    .iter()
                    .filter(|p| usable(p.0, p.1))
                    .map(|&(x, y)| (x, self.axis(y)))
                    .collect();
                let mut band: Vec<(f64, f64, f64)> = match &s.band {
                    None => vec![],
                    Some((lo, hi)) => s
                        .points
                        .iter()
                        .zip(lo.iter().zip(hi))
                        .filter(|(p, (l, h))| usable(p.0, **l) && usable(p.0, **h))
                        .map(|(p, (l, h))| (p.0, self.axis(*l), self.axis(*h)))
                        .collect(),
                };
                band.sort_by(|a, b| a.0.total_cmp(&b.0));
                Prepared {
                    name: s.name.clone(),
                    points,
                    band,
                    colour: s.colour.unwrap_or(PALETTE[i % PALETTE.len()]),
                    width: s.width.filter(|w| w.is_finite() && *w > 0.0),
                }
            })
            .collect()
    }

    fn x_ticks(&self, data: &[Prepared], target: usize) -> Ticks {
        if let Some((lo, hi)) =
            self.x_range.filter(|(lo, hi)| lo < hi && lo.is_finite() && hi.is_finite())
        {
            let t = ticks::linear(lo, hi, target);
            let values = t
                .values
                .into_iter()
                .filter(|v| *v >= lo - 1e-9 * (hi - lo) && *v <= hi + 1e-9 * (hi - lo))
                .collect();
            return Ticks { lo, hi, values };
        }
        let xs = data
            .iter()
            .flat_map(|d| d.points.iter().map(|p| p.0).chain(d.band.iter().map(|b| b.0)));
        let (lo, hi) = min_max(xs).unwrap_or((0.0, 1.0));
        ticks::linear(lo, hi, target)
    }

    /// Ticks in data units (not log10).
    fn y_ticks(&self, data: &[Prepared], target: usize) -> Ticks {
        let fixed = self.y_range.filter(|(lo, hi)| {
            lo < hi && lo.is_finite() && hi.is_finite() && (!self.log_y || *lo > 0.0)
        });
        let ys = data.iter().flat_map(|d| {
            d.points.iter().map(|p| p.1).chain(d.band.iter().flat_map(|b| [b.1, b.2]))
        });
        if self.log_y {
            let (lo, hi) = match fixed {
                Some(r) => r,
                None => {
                    let r = min_max(ys).map(|(a, b)| (10f64.powf(a), 10f64.powf(b)));
                    r.unwrap_or((1.0, 10.0))
                }
            };
            let mut t = ticks::log10(lo, hi);
            if fixed.is_some() {
                t.values.retain(|v| *v >= lo * (1.0 - 1e-9) && *v <= hi * (1.0 + 1e-9));
                (t.lo, t.hi) = (lo, hi);
            }
            return t;
        }
        if let Some((lo, hi)) = fixed {
            let t = ticks::linear(lo, hi, target);
            let eps = 1e-9 * (hi - lo);
            let values =
                t.values.into_iter().filter(|v| *v >= lo - eps && *v <= hi + eps).collect();
            return Ticks { lo, hi, values };
        }
        let (lo, hi) = min_max(ys).unwrap_or((0.0, 1.0));
        ticks::linear(lo, hi, target)
    }

    fn y_tick_labels(&self, t: &Ticks) -> Vec<String> {
        if self.log_y {
            t.values.iter().map(|&v| ticks::label(v)).collect()
        } else {
            ticks::labels(&t.values)
        }
    }

    fn legend(&self, img: &mut Image, plot: &Plot, data: &[Prepared], s: usize, line_width: f64) {
        let entries: Vec<&Prepared> = data.iter().filter(|d| !d.name.is_empty()).collect();
        if entries.is_empty() {
            return;
        }
        let si = s as i64;
        let pad = 7 * si;
        let row_h = (GLYPH_H as i64 + 5) * si;
        let swatch = 18 * si;
        let widest = entries.iter().map(|d| font::text_width(&d.name, s)).max().unwrap_or(0) as i64;
        let bw = pad + swatch + 6 * si + widest + pad;
        let bh = pad * 2 + row_h * entries.len() as i64 - 5 * si;
        let inset = 8 * si;
        let corners = [
            (plot.right - inset - bw, plot.top + inset),
            (plot.left + inset, plot.top + inset),
            (plot.left + inset, plot.bottom - inset - bh),
            (plot.right - inset - bw, plot.bottom - inset - bh),
        ];
        // The corner that hides the fewest curve samples.
        let samples: Vec<(f64, f64)> = data
            .iter()
            .flat_map(|d| {
                let pts: Vec<(f64, f64)> =
                    d.points.iter().map(|&(x, y)| (plot.px(x), plot.py(y))).collect();
                let mut out = pts.clone();
                for p in pts.windows(2) {
                    let n =
                        ((p[1].0 - p[0].0).hypot(p[1].1 - p[0].1) / 3.0).ceil().min(1e4) as usize;
                    for k in 1..n {
                        let t = k as f64 / n as f64;
                        out.push((p[0].0 + (p[1].0 - p[0].0) * t, p[0].1 + (p[1].1 - p[0].1) * t));
                    }
                }
                out
            })
            .collect();
        let hidden = |(x, y): (i64, i64)| {
            samples
                .iter()
                .filter(|p| {
                    p.0 >= x as f64
                        && p.0 < (x + bw) as f64
                        && p.1 >= y as f64
                        && p.1 < (y + bh) as f64
                })
                .count()
        };
        let (x, y) = corners.iter().copied().min_by_key(|&c| hidden(c)).unwrap_or(corners[0]);
        // A legend wider or taller than the plot starts at its top-left corner.
        let (x, y) = (x.max(plot.left + 1), y.max(plot.top + 1));
        img.fill_rect(x, y, x + bw, y + bh, BACKGROUND, 0.9);
        img.fill_rect(x, y, x + bw, y + 1, GRID, 1.0);
        img.fill_rect(x, y + bh - 1, x + bw, y + bh, GRID, 1.0);
        img.fill_rect(x, y, x + 1, y + bh, GRID, 1.0);
        img.fill_rect(x + bw - 1, y, x + bw, y + bh, GRID, 1.0);
        for (k, d) in entries.iter().enumerate() {
            let ty = y + pad + row_h * k as i64;
            let mid = ty as f64 + (CAP_H * s) as f64 / 2.0;
            let (sx0, sx1) = ((x + pad) as f64, (x + pad + swatch) as f64);
            if !d.band.is_empty() {
                img.fill_rect(
                    x + pad,
                    ty - si,
                    x + pad + swatch,
                    ty + (CAP_H as i64 + 1) * si,
                    d.colour,
                    BAND_ALPHA,
                );
            }
            let mut mask = Mask::new(x, y, x + bw, y + bh);
            mask.segment((sx0 + 1.0, mid), (sx1 - 1.0, mid), d.width.unwrap_or(line_width));
            mask.paint(img, d.colour, 1.0);
            img.text(x + pad + swatch + 6 * si, ty, &d.name, s, INK);
        }
    }
}

struct Prepared {
    name: String,
    /// (x, y in axis units), finite.
    points: Vec<(f64, f64)>,
    /// (x, lo, hi) in axis units, sorted by x.
    band: Vec<(f64, f64, f64)>,
    colour: Rgb,
    width: Option<f64>,
}

/// The plot rectangle [left, right) x [top, bottom) and the axis ranges it shows.
struct Plot {
    left: i64,
    top: i64,
    right: i64,
    bottom: i64,
    x: (f64, f64),
    y: (f64, f64),
}

impl Plot {
    fn px(&self, x: f64) -> f64 {
        let (lo, hi) = self.x;
        self.left as f64 + 0.5 + (x - lo) / (hi - lo) * (self.right - self.left - 1) as f64
    }

    fn py(&self, y: f64) -> f64 {
        let (lo, hi) = self.y;
        self.bottom as f64 - 0.5 - (y - lo) / (hi - lo) * (self.bottom - self.top - 1) as f64
    }
}

fn min_max(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values.fold(None, |acc, v| match acc {
        None => Some((v, v)),
        Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
    })
}

/// Shades, column by column, between the band's lower and upper edges, each linearly
/// interpolated between neighbouring points.
fn fill_band(mask: &mut Mask, plot: &Plot, band: &[(f64, f64, f64)]) {
    if let [(x, lo, hi)] = band {
        let px = plot.px(*x).floor() as i64;
        mask.span(px, plot.py(*hi), plot.py(*lo));
        return;
    }
    for pair in band.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        let (xa, xb) = (plot.px(a.0), plot.px(b.0));
        let c0 = xa.floor().max(plot.left as f64) as i64;
        let c1 = xb.ceil().min(plot.right as f64) as i64;
        for col in c0..c1 {
            let cx = col as f64 + 0.5;
            if cx < xa || cx > xb {
                continue;
            }
            let t = if xb > xa { (cx - xa) / (xb - xa) } else { 0.0 };
            let lo = a.1 + (b.1 - a.1) * t;
            let hi = a.2 + (b.2 - a.2) * t;
            mask.span(col, plot.py(hi), plot.py(lo));
        }
    }
}
