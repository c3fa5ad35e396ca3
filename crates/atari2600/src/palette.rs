//! Colour register values to RGB and to ALE's grayscale.
//!
//! The screen holds colour register values (even numbers, 0..254). ALE turns them into RGB with
//! Stella's NTSC palette, and into grayscale with a luminance it precomputes as
//! `round(0.2989 R + 0.5870 G + 0.1140 B)` (tools/gen_palette.py checks the two agree).

use crate::palette_table::{NTSC_RGB, PAL_RGB};

/// A 256-entry lookup from colour register value to RGB and to grayscale.
#[derive(Debug, Clone)]
pub struct Palette {
    rgb: [[u8; 3]; 256],
    /// `rgb` as the low three bytes of a word, little-endian (for `rgb_into`).
    rgb_word: [u64; 256],
    gray: [u8; 256],
}

fn luminance(rgb: u32) -> u8 {
    let (r, g, b) = ((rgb >> 16) & 0xff, (rgb >> 8) & 0xff, rgb & 0xff);
    (r as f64 * 0.2989 + g as f64 * 0.5870 + b as f64 * 0.1140).round() as u8
}

impl Palette {
    fn from_colors(colors: &[u32; 128]) -> Self {
        let mut rgb = [[0u8; 3]; 256];
        let mut gray = [0u8; 256];
        for v in 0..256usize {
            // ALE's table holds the colour at even indices and its grayscale at odd ones, and
            // looks RGB up at `v` and grayscale at `v + 1`: an odd value (PAL colour loss)
            // gets the next entry's grayscale slot, i.e. the next colour's blue byte.
            let c = colors[v / 2];
            rgb[v] = if v % 2 == 0 {
                [(c >> 16) as u8, (c >> 8) as u8, c as u8]
            } else {
                let l = luminance(c);
                [l, l, l]
            };
            gray[v] = if v % 2 == 0 {
                luminance(c)
            } else if v + 1 < 256 {
                colors[v.div_ceil(2)] as u8
            } else {
                0
            };
        }
        let rgb_word = rgb.map(|[r, g, b]| u64::from_le_bytes([r, g, b, 0, 0, 0, 0, 0]));
        Palette { rgb, rgb_word, gray }
    }

    pub fn ntsc() -> Self {
        Palette::from_colors(&NTSC_RGB)
    }

    pub fn pal() -> Self {
        Palette::from_colors(&PAL_RGB)
    }

    #[inline(always)]
    pub fn rgb(&self, value: u8) -> [u8; 3] {
        self.rgb[value as usize]
    }

    #[inline(always)]
    pub fn gray(&self, value: u8) -> u8 {
        self.gray[value as usize]
    }

    /// Grayscale of a whole screen.
    pub fn gray_into(&self, screen: &[u8], out: &mut [u8]) {
        for (o, &v) in out.iter_mut().zip(screen) {
            *o = self.gray[v as usize];
        }
    }

    /// RGB (interleaved, 3 bytes per pixel) of a whole screen: as many pixels as both hold.
    pub fn rgb_into(&self, screen: &[u8], out: &mut [u8]) {
        // Four pixels' 12 bytes are put together in two words and stored as two (8 and 4
        // bytes) instead of as four 3-byte copies: a 210x160 screen (every step of an RGB
        // env, and the frames SB3's max-and-skip takes) in 15.4 µs instead of 21.8 (AMD Zen 5).
        let (quads, rest) = screen.as_chunks::<4>();
        let (out_quads, out_rest) = out.as_chunks_mut::<12>();
        for (o, q) in out_quads.iter_mut().zip(quads) {
            let [a, b, c, d] = q.map(|v| self.rgb_word[v as usize]);
            let low = a | b << 24 | c << 48;
            let high = (c >> 16 | d << 8) as u32;
            o[..8].copy_from_slice(&low.to_le_bytes());
            o[8..].copy_from_slice(&high.to_le_bytes());
        }
        let done = quads.len().min(out_quads.len());
        let (screen, out) = if done == quads.len() {
            (rest, &mut out[12 * done..])
        } else {
            (&screen[4 * done..], out_rest)
        };
        for (o, &v) in out.chunks_exact_mut(3).zip(screen) {
            o.copy_from_slice(&self.rgb[v as usize]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rgb_into_is_the_palette_pixel_by_pixel_at_any_length() {
        let p = Palette::pal();
        let screen: Vec<u8> = (0..1031u32).map(|i| (i * 37 % 256) as u8).collect();
        for pixels in [0usize, 1, 3, 4, 5, 8, 255, 256, 1031] {
            for room in [pixels, pixels + 2, pixels.saturating_sub(1)] {
                let mut out = vec![0xa5; 3 * room + 2];
                p.rgb_into(&screen[..pixels], &mut out[..3 * room]);
                let n = pixels.min(room);
                for (i, &v) in screen[..n].iter().enumerate() {
                    assert_eq!(out[3 * i..3 * i + 3], p.rgb(v), "{pixels} pixels, room {room}");
                }
                assert!(out[3 * n..].iter().all(|&b| b == 0xa5), "{pixels} pixels, room {room}");
            }
        }
    }

    #[test]
    fn known_colours() {
        let p = Palette::ntsc();
        assert_eq!(p.rgb(0), [0, 0, 0]);
        assert_eq!(p.rgb(2), [0x4a, 0x4a, 0x4a]);
        assert_eq!(p.gray(2), 0x4a);
        assert_eq!(p.rgb(0x10), [0x48, 0x48, 0x00]);
        // round(0x48 * 0.2989 + 0x48 * 0.5870) = round(63.78) = 64
        assert_eq!(p.gray(0x10), 64);
    }
}
