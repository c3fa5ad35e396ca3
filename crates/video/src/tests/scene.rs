//! A Breakout-like synthetic screen, so tests and size measurements see what real Atari
//! frames look like (large flat areas, a few small moving objects, occasional score
//! changes) without needing a ROM.

pub const W: usize = 160;
pub const H: usize = 210;

/// A palette in the shape of ALE's NTSC one: 128 colours on the even indices, each odd
/// index repeating its even neighbour.
pub fn palette() -> [[u8; 3]; 256] {
    let mut p = [[0u8; 3]; 256];
    for (i, c) in p.iter_mut().enumerate() {
        let hue = (i >> 4) as u32;
        let lum = ((i >> 1) & 7) as u32;
        let base = 24 + lum * 30;
        *c = [
            (base + hue * 7 % 60).min(255) as u8,
            (base + (hue * 13) % 50).min(255) as u8,
            (base + (hue * 29) % 70).min(255) as u8,
        ];
    }
    p
}

/// Palette indices of frame `t`.
pub fn indices(t: usize) -> Vec<u8> {
    let mut f = vec![0u8; W * H];
    let mut rect = |x0: usize, y0: usize, w: usize, h: usize, c: u8| {
        for y in y0..(y0 + h).min(H) {
            for x in x0..(x0 + w).min(W) {
                f[y * W + x] = c;
            }
        }
    };
    // Walls.
    rect(0, 17, 160, 8, 0x0A);
    rect(0, 17, 8, 180, 0x0A);
    rect(152, 17, 8, 180, 0x0A);
    // Six rows of bricks; a brick disappears every 40 frames.
    let colours = [0x44, 0x36, 0x26, 0x18, 0xC6, 0x86];
    for (row, &c) in colours.iter().enumerate() {
        for col in 0..18 {
            let gone = (row * 18 + col) * 40 < t && (row + col) % 3 == 0;
            if !gone {
                rect(8 + col * 8, 57 + row * 6, 8, 6, c);
            }
        }
    }
    // Score: a digit-like block that changes every 100 frames.
    let score = t / 100;
    for d in 0..3 {
        let v = (score / 10usize.pow(d as u32)) % 10;
        for seg in 0..7 {
            if !(v * 37 + seg * 11).is_multiple_of(3) {
                rect(100 - d * 16 + (seg % 2) * 4, 5 + (seg / 2) * 3, 6, 2, 0x0E);
            }
        }
    }
    // Paddle and ball, bouncing between the walls.
    rect(bounce(t * 2, 8, 136), 189, 16, 4, 0x44);
    rect(bounce(t * 2, 8, 150), bounce(t * 3, 100, 184), 2, 4, 0x44);
    f
}

/// The same frame as RGB.
pub fn rgb(t: usize) -> Vec<u8> {
    let p = palette();
    indices(t).iter().flat_map(|&i| p[i as usize]).collect()
}

/// `lo + v` reflected back and forth within `lo..=hi`.
fn bounce(v: usize, lo: usize, hi: usize) -> usize {
    let span = hi - lo;
    let p = v % (2 * span);
    lo + if p <= span { p } else { 2 * span - p }
}
