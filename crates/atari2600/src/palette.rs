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
        Palette { rgb, gray }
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

    /// RGB (interleaved, 3 bytes per pixel) of a whole screen.
    pub fn rgb_into(&self, screen: &[u8], out: &mut [u8]) {
        for (o, &v) in out.chunks_exact_mut(3).zip(screen) {
            o.copy_from_slice(&self.rgb[v as usize]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
