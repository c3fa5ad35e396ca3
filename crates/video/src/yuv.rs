//! RGB to Y'CbCr 4:2:0 conversion, the colour form H.264 carries.
//!
//! We use ITU-R BT.601 with limited ("studio") range, Y' in 16..=235 and Cb, Cr in 16..=240,
//! because that is what browsers and ffmpeg assume for standard-definition video and what the
//! SPS's VUI declares (matrix, primaries and transfer all "SMPTE 170M", full range off), so a
//! player converts back with the same matrix. The 8-bit integer form is the usual one:
//!
//! ```text
//! Y' = ((  66 R + 129 G +  25 B + 128) >> 8) +  16
//! Cb = (( -38 R -  74 G + 112 B + 128) >> 8) + 128
//! Cr = (( 112 R -  94 G -  18 B + 128) >> 8) + 128
//! ```
//!
//! Chroma has one sample per 2x2 pixels: the un-rounded Cb and Cr numerators of the four
//! pixels are summed and rounded once, which is the plain average of the four.

/// A 4:2:0 picture whose planes are padded to whole 16x16 macroblocks. The padding is black
/// and, thanks to the SPS's cropping window, never shown.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Yuv420 {
    /// Padded luma width and height (multiples of 16).
    pub width: usize,
    pub height: usize,
    pub y: Vec<u8>,
    pub cb: Vec<u8>,
    pub cr: Vec<u8>,
}

impl Yuv420 {
    pub(crate) fn black(width: usize, height: usize) -> Yuv420 {
        let c = (width / 2) * (height / 2);
        Yuv420 { width, height, y: vec![16; width * height], cb: vec![128; c], cr: vec![128; c] }
    }

    /// Converts an RGB frame of `src_w` x `src_h`, enlarged `scale` times by pixel
    /// repetition, into the top-left corner of this picture. The enlarged size must be even
    /// and fit inside the padded planes (the MP4 writer checks both up front).
    pub(crate) fn fill_from_rgb(&mut self, rgb: &[u8], src_w: usize, src_h: usize, scale: usize) {
        let (out_w, out_h) = (src_w * scale, src_h * scale);
        debug_assert!(out_w % 2 == 0 && out_h % 2 == 0);
        debug_assert!(out_w <= self.width && out_h <= self.height);
        let n = src_w * src_h;
        let mut luma = Vec::with_capacity(n);
        let mut cbn = Vec::with_capacity(n);
        let mut crn = Vec::with_capacity(n);
        for p in rgb[..n * 3].chunks_exact(3) {
            let (r, g, b) = (p[0] as i32, p[1] as i32, p[2] as i32);
            luma.push((((66 * r + 129 * g + 25 * b + 128) >> 8) + 16) as u8);
            cbn.push(-38 * r - 74 * g + 112 * b);
            crn.push(112 * r - 94 * g - 18 * b);
        }
        for oy in 0..out_h {
            let src_row = &luma[(oy / scale) * src_w..][..src_w];
            let dst_row = &mut self.y[oy * self.width..][..out_w];
            for (ox, d) in dst_row.iter_mut().enumerate() {
                *d = src_row[ox / scale];
            }
        }
        let cw = self.width / 2;
        for cy in 0..out_h / 2 {
            let r0 = (2 * cy / scale) * src_w;
            let r1 = ((2 * cy + 1) / scale) * src_w;
            for cx in 0..out_w / 2 {
                let c0 = 2 * cx / scale;
                let c1 = (2 * cx + 1) / scale;
                let idx = [r0 + c0, r0 + c1, r1 + c0, r1 + c1];
                let sum = |v: &[i32]| idx.iter().map(|&i| v[i]).sum::<i32>();
                self.cb[cy * cw + cx] = chroma(sum(&cbn));
                self.cr[cy * cw + cx] = chroma(sum(&crn));
            }
        }
    }
}

/// Rounds the sum of four 8.8 fixed-point chroma numerators to one limited-range sample.
fn chroma(sum4: i32) -> u8 {
    (((sum4 + 512) >> 10) + 128).clamp(16, 240) as u8
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn primaries_map_to_the_bt601_limited_range_values() {
        let mut pic = Yuv420::black(16, 16);
        let cases: [([u8; 3], [u8; 3]); 5] = [
            ([0, 0, 0], [16, 128, 128]),
            ([255, 255, 255], [235, 128, 128]),
            ([255, 0, 0], [82, 90, 240]),
            ([0, 255, 0], [144, 54, 34]),
            ([0, 0, 255], [41, 240, 110]),
        ];
        for (rgb, want) in cases {
            let frame: Vec<u8> = rgb.repeat(4);
            pic.fill_from_rgb(&frame, 2, 2, 1);
            assert_eq!([pic.y[0], pic.cb[0], pic.cr[0]], want, "rgb {rgb:?}");
            assert_eq!(pic.y[1], want[0]);
            assert_eq!(pic.y[16], want[0]);
        }
    }

    #[test]
    fn chroma_is_the_rounded_mean_of_a_2x2_block() {
        let mut pic = Yuv420::black(16, 16);
        // Two black and two white pixels: Cb numerators cancel, so Cb stays neutral.
        let frame = [0, 0, 0, 255, 255, 255, 255, 255, 255, 0, 0, 0];
        pic.fill_from_rgb(&frame, 2, 2, 1);
        assert_eq!((pic.cb[0], pic.cr[0]), (128, 128));
        // One red pixel among three black: a quarter of red's Cr excursion.
        let frame = [255, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0];
        pic.fill_from_rgb(&frame, 2, 2, 1);
        assert_eq!(pic.cr[0], 128 + 28);
    }

    #[test]
    fn scaling_repeats_pixels_and_leaves_the_padding_black() {
        let mut pic = Yuv420::black(16, 16);
        let frame = [255, 255, 255, 0, 0, 0]; // 2x1: white, black
        pic.fill_from_rgb(&frame, 2, 1, 2);
        assert_eq!(&pic.y[0..5], &[235, 235, 16, 16, 16]);
        assert_eq!(&pic.y[16..20], &[235, 235, 16, 16]);
        assert_eq!(pic.y[32], 16, "row 2 is padding");
    }
}
