//! The image operations of the preprocessing wrappers, equal byte for byte to what Python
//! computes: OpenCV's `resize(..., INTER_AREA)`, OpenCV's `cvtColor(RGB2GRAY)`, Gymnasium's
//! `GrayscaleObservation` weights, and the element-wise maximum of two frames.
//!
//! Images are row-major `u8` with interleaved channels, as numpy lays them out.

use crate::EnvError;

/// OpenCV's `cvtColor(COLOR_RGB2GRAY)` for 8-bit images: BT.601 weights in 15-bit fixed point
/// with rounding (`color_rgb.simd.hpp`, `RGB2Gray<uchar>`; checked on all 2^24 colours).
#[inline(always)]
pub fn gray_opencv(r: u8, g: u8, b: u8) -> u8 {
    ((r as u32 * 9798 + g as u32 * 19235 + b as u32 * 3735 + (1 << 14)) >> 15) as u8
}

/// Gymnasium's `GrayscaleObservation`: `sum(obs * [0.2125, 0.7154, 0.0721])` in float64,
/// summed left to right, then truncated by `astype(np.uint8)`.
#[inline(always)]
pub fn gray_gymnasium(r: u8, g: u8, b: u8) -> u8 {
    (r as f64 * 0.2125 + g as f64 * 0.7154 + b as f64 * 0.0721) as u8
}

/// Converts interleaved RGB to one channel with `f`.
pub fn rgb_to_gray(rgb: &[u8], out: &mut [u8], f: impl Fn(u8, u8, u8) -> u8) {
    for (o, p) in out.iter_mut().zip(rgb.chunks_exact(3)) {
        *o = f(p[0], p[1], p[2]);
    }
}

/// `a = max(a, b)` element-wise (`np.maximum(a, b, out=a)`).
pub fn max_in_place(a: &mut [u8], b: &[u8]) {
    for (x, &y) in a.iter_mut().zip(b) {
        *x = (*x).max(y);
    }
}

/// `cvRound` of a float as OpenCV's `saturate_cast<uchar>` does it: to nearest, ties to even,
/// then clamped (NaN gives 0).
#[inline(always)]
fn saturate_u8(v: f32) -> u8 {
    // Clamping first gives the same result. Then adding 2^23 leaves no fraction bits, so the
    // addition itself rounds to the nearest integer, ties to even (IEEE's default mode): no
    // libm call per pixel on targets without a rounding instruction.
    const SHIFT: f32 = 8_388_608.0;
    ((v.clamp(0.0, 255.0) + SHIFT) - SHIFT) as u8
}

/// `out = palette(screen)` one row of `width` at a time, copying the previous output row when
/// a screen row repeats the one above (Atari frames are mostly such runs).
pub fn map_rows(screen: &[u8], out: &mut [u8], width: usize, map: impl Fn(u8) -> u8) {
    for r in 0..screen.len() / width {
        let row = r * width..(r + 1) * width;
        if r > 0 && screen[row.clone()] == screen[row.start - width..row.start] {
            out.copy_within(row.start - width..row.start, row.start);
        } else {
            for (o, &v) in out[row.clone()].iter_mut().zip(&screen[row]) {
                *o = map(v);
            }
        }
    }
}

/// `out = max(palette(screen), previous)`, with the same reuse of repeated rows.
pub fn map_rows_max(
    screen: &[u8],
    previous: &[u8],
    out: &mut [u8],
    width: usize,
    map: impl Fn(u8) -> u8,
) {
    for r in 0..screen.len() / width {
        let row = r * width..(r + 1) * width;
        let above = row.start.saturating_sub(width)..row.start;
        if r > 0
            && screen[row.clone()] == screen[above.clone()]
            && previous[row.clone()] == previous[above.clone()]
        {
            out.copy_within(above, row.start);
        } else {
            let pixels = out[row.clone()].iter_mut().zip(&screen[row.clone()]).zip(&previous[row]);
            for ((o, &v), &p) in pixels {
                *o = map(v).max(p);
            }
        }
    }
}

/// One source cell's share of a destination cell (OpenCV's `DecimateAlpha`).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Tap {
    dst: usize,
    src: usize,
    weight: f32,
}

/// OpenCV's `computeResizeAreaTab`: for each destination cell, the source cells it covers in
/// order, with a partial first and last cell. The geometry is computed in double precision
/// and only the weights are rounded to float, exactly as OpenCV does.
fn area_taps(src_len: usize, dst_len: usize, scale: f64) -> Vec<Tap> {
    let mut taps = Vec::with_capacity(src_len * 2);
    for dx in 0..dst_len {
        let fsx1 = dx as f64 * scale;
        let fsx2 = fsx1 + scale;
        let cell_width = scale.min(src_len as f64 - fsx1);
        let mut sx2 = fsx2.floor() as i64;
        let mut sx1 = fsx1.ceil() as i64;
        sx2 = sx2.min(src_len as i64 - 1);
        sx1 = sx1.min(sx2);
        if sx1 as f64 - fsx1 > 1e-3 {
            let weight = ((sx1 as f64 - fsx1) / cell_width) as f32;
            taps.push(Tap { dst: dx, src: (sx1 - 1) as usize, weight });
        }
        for sx in sx1..sx2 {
            taps.push(Tap { dst: dx, src: sx as usize, weight: (1.0 / cell_width) as f32 });
        }
        if fsx2 - sx2 as f64 > 1e-3 {
            let weight = ((fsx2 - sx2 as f64).min(1.0).min(cell_width) / cell_width) as f32;
            taps.push(Tap { dst: dx, src: sx2 as usize, weight });
        }
    }
    taps
}

/// Which of OpenCV's three code paths a size pair takes.
#[derive(Debug, Clone)]
enum Method {
    /// Same size: `cv::resize` copies.
    Copy,
    /// Both scale factors are integers (within `DBL_EPSILON`): `resizeAreaFast`, the plain
    /// average of each `kx` by `ky` block.
    Blocks { kx: usize, ky: usize },
    /// Anything else that shrinks: `ResizeArea_Invoker`, separable weighted sums in float.
    General(General),
}

#[derive(Debug, Clone)]
struct General {
    /// Horizontal taps, `width` per destination pixel in OpenCV's order.
    xtaps: FixedTaps,
    /// Vertical taps in OpenCV's order; `dst` and `src` are row indices.
    ytaps: Vec<Tap>,
    /// The horizontal sums of one source row (`dst_width * channels` floats).
    row: Vec<f32>,
    /// The source row `row` holds, to reuse it for the next tap on the same row or for an
    /// identical row (Atari frames repeat rows a lot).
    row_src: Option<usize>,
    /// The destination row being accumulated.
    acc: Vec<f32>,
}

/// `cv2.resize(src, (dst_width, dst_height), interpolation=cv2.INTER_AREA)` for `u8` images
/// of 1 to 4 channels, with its tables computed once.
///
/// Only shrinking (or keeping) each axis is supported: for enlarging, OpenCV's INTER_AREA
/// switches to a bilinear variant, which nothing here needs.
#[derive(Debug, Clone)]
pub struct AreaResize {
    src: (usize, usize),
    dst: (usize, usize),
    channels: usize,
    method: Method,
}

impl AreaResize {
    /// A resize from `src = (height, width)` to `dst = (height, width)`.
    pub fn new(
        src: (usize, usize),
        dst: (usize, usize),
        channels: usize,
    ) -> Result<Self, EnvError> {
        let unsupported = |reason: &str| EnvError::UnsupportedResize {
            from: src,
            to: dst,
            channels,
            reason: reason.to_string(),
        };
        if !(1..=4).contains(&channels) {
            return Err(unsupported("OpenCV's area resize takes 1 to 4 channels"));
        }
        if src.0 == 0 || src.1 == 0 || dst.0 == 0 || dst.1 == 0 {
            return Err(unsupported("sizes must be positive"));
        }
        if dst.0 > src.0 || dst.1 > src.1 {
            return Err(unsupported(
                "only shrinking is supported (OpenCV enlarges with a bilinear variant here)",
            ));
        }
        if src == dst {
            return Ok(AreaResize { src, dst, channels, method: Method::Copy });
        }
        // As cv::resize: inverse scales from the sizes, scales as their reciprocals.
        let scale_x = 1.0 / (dst.1 as f64 / src.1 as f64);
        let scale_y = 1.0 / (dst.0 as f64 / src.0 as f64);
        let (ix, iy) = (scale_x.round(), scale_y.round());
        let method = if (scale_x - ix).abs() < f64::EPSILON && (scale_y - iy).abs() < f64::EPSILON {
            Method::Blocks { kx: ix as usize, ky: iy as usize }
        } else {
            Method::General(General {
                xtaps: FixedTaps::new(&area_taps(src.1, dst.1, scale_x), dst.1),
                ytaps: area_taps(src.0, dst.0, scale_y),
                row: vec![0.0; dst.1 * channels],
                row_src: None,
                acc: vec![0.0; dst.1 * channels],
            })
        };
        Ok(AreaResize { src, dst, channels, method })
    }

    pub fn src_len(&self) -> usize {
        self.src.0 * self.src.1 * self.channels
    }

    pub fn dst_len(&self) -> usize {
        self.dst.0 * self.dst.1 * self.channels
    }

    /// Resizes `src` into `dst`.
    ///
    /// # Panics
    /// If the slices do not have [`Self::src_len`] and [`Self::dst_len`] bytes (a caller bug:
    /// the wrappers size their buffers from the same shapes).
    pub fn run(&mut self, src: &[u8], dst: &mut [u8]) {
        assert_eq!(src.len(), self.src_len(), "AreaResize: source length");
        assert_eq!(dst.len(), self.dst_len(), "AreaResize: destination length");
        let cn = self.channels;
        let src_stride = self.src.1 * cn;
        let dst_stride = self.dst.1 * cn;
        match &mut self.method {
            Method::Copy => dst.copy_from_slice(src),
            Method::Blocks { kx, ky } => {
                let (kx, ky) = (*kx, *ky);
                // OpenCV's 2x2 kernel rounds half up in integers (except for 2 channels,
                // which take the generic loop); every other block size multiplies the sum
                // by a float reciprocal and rounds half to even.
                let halves_up = kx == 2 && ky == 2 && cn != 2;
                let scale = 1.0f32 / (kx * ky) as f32;
                for (dy, out_row) in dst.chunks_exact_mut(dst_stride).enumerate() {
                    let rows = &src[dy * ky * src_stride..(dy + 1) * ky * src_stride];
                    for (i, out) in out_row.iter_mut().enumerate() {
                        let (dx, c) = (i / cn, i % cn);
                        let mut sum = 0u32;
                        for row in rows.chunks_exact(src_stride) {
                            for sx in dx * kx..(dx + 1) * kx {
                                sum += row[sx * cn + c] as u32;
                            }
                        }
                        *out = if halves_up {
                            ((sum + 2) >> 2) as u8
                        } else {
                            saturate_u8(sum as f32 * scale)
                        };
                    }
                }
            }
            Method::General(g) => g.run(src, dst, src_stride, dst_stride, cn),
        }
    }
}

/// The taps of each destination pixel side by side, padded to the same count with zero
/// weights, so that each pixel's sum is an independent chain (OpenCV adds one tap after the
/// other into a row buffer; the sums are the same: a sum starts at the first product exactly
/// as `0 + p` does, and a padding tap adds `+0.0`, which changes no non-negative float).
#[derive(Debug, Clone)]
struct FixedTaps {
    width: usize,
    src: Vec<usize>,
    weight: Vec<f32>,
}

impl FixedTaps {
    fn new(taps: &[Tap], dst_len: usize) -> FixedTaps {
        let count = |d| taps.iter().filter(|t| t.dst == d).count();
        let width = (0..dst_len).map(count).max().unwrap_or(1);
        let (mut src, mut weight) = (Vec::new(), Vec::new());
        for d in 0..dst_len {
            let mine: Vec<&Tap> = taps.iter().filter(|t| t.dst == d).collect();
            for j in 0..width {
                let t = mine.get(j).copied().unwrap_or(mine[0]);
                src.push(t.src);
                weight.push(if j < mine.len() { t.weight } else { 0.0 });
            }
        }
        FixedTaps { width, src, weight }
    }

    /// `row[d * cn + c] = sum_j pixels[src[d][j] * cn + c] * weight[d][j]`.
    fn apply<const W: usize>(&self, pixels: &[u8], row: &mut [f32], cn: usize) {
        let taps = self.src.chunks_exact(W).zip(self.weight.chunks_exact(W));
        if cn == 1 {
            // The common case (grayscale), with no channel loop between the pixels' chains.
            for (out, (src, weight)) in row.iter_mut().zip(taps) {
                let mut acc = pixels[src[0]] as f32 * weight[0];
                for j in 1..W {
                    acc += pixels[src[j]] as f32 * weight[j];
                }
                *out = acc;
            }
            return;
        }
        for (d, (src, weight)) in taps.enumerate() {
            for c in 0..cn {
                let mut acc = pixels[src[0] * cn + c] as f32 * weight[0];
                for j in 1..W {
                    acc += pixels[src[j] * cn + c] as f32 * weight[j];
                }
                row[d * cn + c] = acc;
            }
        }
    }

    fn run(&self, pixels: &[u8], row: &mut [f32], cn: usize) {
        match self.width {
            1 => self.apply::<1>(pixels, row, cn),
            2 => self.apply::<2>(pixels, row, cn),
            3 => self.apply::<3>(pixels, row, cn),
            4 => self.apply::<4>(pixels, row, cn),
            w => {
                for (d, out) in row.chunks_exact_mut(cn).enumerate() {
                    let (src, weight) = (&self.src[d * w..][..w], &self.weight[d * w..][..w]);
                    for (c, o) in out.iter_mut().enumerate() {
                        let mut acc = pixels[src[0] * cn + c] as f32 * weight[0];
                        for j in 1..w {
                            acc += pixels[src[j] * cn + c] as f32 * weight[j];
                        }
                        *o = acc;
                    }
                }
            }
        }
    }
}

impl General {
    fn run(&mut self, src: &[u8], dst: &mut [u8], src_stride: usize, dst_stride: usize, cn: usize) {
        self.row_src = None;
        let mut current_dst = self.ytaps[0].dst;
        self.acc.fill(0.0);
        for k in 0..self.ytaps.len() {
            let Tap { dst: dy, src: sy, weight: beta } = self.ytaps[k];
            self.horizontal(src, sy, src_stride, cn);
            if dy != current_dst {
                let out = &mut dst[current_dst * dst_stride..(current_dst + 1) * dst_stride];
                for ((o, a), &h) in out.iter_mut().zip(self.acc.iter_mut()).zip(&self.row) {
                    *o = saturate_u8(*a);
                    *a = beta * h;
                }
                current_dst = dy;
            } else {
                for (a, &h) in self.acc.iter_mut().zip(&self.row) {
                    *a += beta * h;
                }
            }
        }
        let out = &mut dst[current_dst * dst_stride..(current_dst + 1) * dst_stride];
        for (o, &a) in out.iter_mut().zip(&self.acc) {
            *o = saturate_u8(a);
        }
    }

    /// Fills `row` with the horizontal sums of source row `sy`, unless it already holds them
    /// (same row, or a row with identical pixels: the sums are a function of the pixels).
    fn horizontal(&mut self, src: &[u8], sy: usize, stride: usize, cn: usize) {
        let pixels = &src[sy * stride..(sy + 1) * stride];
        if let Some(prev) = self.row_src {
            if prev == sy || src[prev * stride..(prev + 1) * stride] == *pixels {
                self.row_src = Some(sy);
                return;
            }
        }
        self.row_src = Some(sy);
        self.xtaps.run(pixels, &mut self.row, cn);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atari_frame_taps_cover_each_destination_cell_with_unit_weight() {
        for (src, dst) in [(160, 84), (210, 84), (250, 84), (77, 20)] {
            let scale = 1.0 / (dst as f64 / src as f64);
            let taps = area_taps(src, dst, scale);
            for d in 0..dst {
                let total: f32 = taps.iter().filter(|t| t.dst == d).map(|t| t.weight).sum();
                assert!((total - 1.0).abs() < 1e-5, "{src}->{dst} cell {d}: {total}");
            }
        }
    }

    #[test]
    fn method_follows_opencv_choice_of_path() {
        let m = |s, d| AreaResize::new(s, d, 1).unwrap().method;
        assert!(matches!(m((210, 160), (210, 160)), Method::Copy));
        assert!(matches!(m((210, 160), (105, 80)), Method::Blocks { kx: 2, ky: 2 }));
        assert!(matches!(m((210, 160), (70, 80)), Method::Blocks { kx: 2, ky: 3 }));
        assert!(matches!(m((210, 160), (84, 84)), Method::General(_)));
        assert!(AreaResize::new((84, 84), (168, 84), 1).is_err());
        assert!(AreaResize::new((84, 84), (42, 42), 5).is_err());
    }

    #[test]
    fn two_by_two_blocks_round_half_up_but_other_blocks_half_to_even() {
        // Block sums 6 (mean 1.5) and 10 (mean 2.5).
        let src = [1, 2, 2, 3, 1, 2, 2, 3];
        let mut r = AreaResize::new((2, 4), (1, 2), 1).unwrap();
        let mut out = [0u8; 2];
        r.run(&src, &mut out);
        assert_eq!(out, [2, 3]);
        // A 1x2 block (two channels take the same generic loop): 2.5 rounds to 2.
        let mut r = AreaResize::new((1, 2), (1, 1), 1).unwrap();
        let mut one = [0u8; 1];
        r.run(&[2, 3], &mut one);
        assert_eq!(one, [2]);
    }

    #[test]
    fn rounding_is_half_to_even_and_saturating() {
        let cases = [(0.0, 0), (0.5, 0), (1.5, 2), (2.5, 2), (2.5001, 3), (254.5, 254)];
        for (v, want) in cases {
            assert_eq!(saturate_u8(v), want, "{v}");
        }
        assert_eq!(saturate_u8(255.49), 255);
        assert_eq!(saturate_u8(300.0), 255);
        assert_eq!(saturate_u8(-3.0), 0);
        assert_eq!(saturate_u8(5e6), 255);
        assert_eq!(saturate_u8(f32::NAN), 0);
    }

    #[test]
    fn mapped_rows_equal_mapping_each_pixel() {
        let width = 4;
        let screen = [1, 2, 3, 4, 1, 2, 3, 4, 5, 6, 7, 8, 5, 6, 7, 8, 5, 6, 7, 9];
        let previous = [9, 0, 0, 0, 9, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 9, 0, 0, 0, 0];
        let map = |v: u8| v * 10;
        let mut out = [0u8; 20];
        map_rows(&screen, &mut out, width, map);
        assert!(out.iter().zip(&screen).all(|(&o, &v)| o == map(v)));
        map_rows_max(&screen, &previous, &mut out, width, map);
        let want: Vec<u8> = screen.iter().zip(&previous).map(|(&v, &p)| map(v).max(p)).collect();
        assert_eq!(out.to_vec(), want);
    }

    #[test]
    fn fixed_taps_pad_with_zero_weights() {
        let taps = area_taps(160, 84, 1.0 / (84.0 / 160.0));
        let fixed = FixedTaps::new(&taps, 84);
        assert_eq!(fixed.width, 3);
        let real = fixed.weight.iter().filter(|&&w| w != 0.0).count();
        assert_eq!(real, taps.len());
    }

    #[test]
    fn grayscale_formulas_at_the_corners() {
        assert_eq!(gray_opencv(255, 255, 255), 255);
        assert_eq!(gray_gymnasium(255, 255, 255), 255);
        assert_eq!(gray_opencv(255, 0, 0), 76);
        assert_eq!(gray_gymnasium(255, 0, 0), 54);
        assert_eq!(gray_opencv(0, 0, 0), 0);
    }
}
