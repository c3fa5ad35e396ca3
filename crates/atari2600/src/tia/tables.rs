//! The TIA's precomputed tables, built once: the columns each object covers per position,
//! and Stella's motion and RESPx timing tables.
//!
//! Stella's object masks are rows of 320 entries (a 160-pixel pattern stored twice) so that the
//! pixel at screen column `x` of an object at position `p` is `row[160 - p + x]`; Stella keeps
//! four shifted copies of each row for aligned 32-bit reads, with the same values. The TIA
//! stores an object's mask as that offset, `row start + 160 - p`. The renderer does not read
//! the masks pixel by pixel: it takes, for a mask offset, the set of columns 0..160 the object
//! covers as a 160-bit set (three `u64`, column `x` at bit `x % 64` of word `x / 64`), from
//! the rows' non-zero entries kept here as 320-bit sets.

use std::sync::OnceLock;

pub const P0_BIT: u8 = 0x01;
pub const M0_BIT: u8 = 0x02;
pub const P1_BIT: u8 = 0x04;
pub const M1_BIT: u8 = 0x08;
pub const BL_BIT: u8 = 0x10;
pub const PF_BIT: u8 = 0x20;
pub const SCORE_BIT: u8 = 0x40;
pub const PRIORITY_BIT: u8 = 0x80;

pub const ROW: usize = 320;

/// A 160-bit set of columns: column `x` is bit `x % 64` of word `x / 64`.
pub type Columns = [u64; 3];

/// A row's lit entries as a 320-bit set.
type RowBits = [u64; 5];

pub struct Tables {
    /// For every player row, `[nibble][value]`: the entries whose mask shares a bit with
    /// `value` in the low (0) or high (1) nibble of the graphics byte. A player's columns for
    /// graphics `g` are the union of the sets for its two nibbles.
    player_lit: Vec<[[RowBits; 16]; 2]>,
    /// For every missile row (including the disabled one), its non-zero entries.
    missile_lit: Vec<RowBits>,
    /// For every ball row, its non-zero entries.
    ball_lit: Vec<RowBits>,
    /// `[mode][old x][new x]`: -1, 0 or 1, Stella's `ourPlayerPositionResetWhenTable`.
    pub reset_when: Vec<i8>,
    pub reflect: [u8; 256],
}

impl Tables {
    pub fn player_row(enable: usize, mode: usize) -> usize {
        (enable * 8 + mode) * ROW
    }
    pub fn missile_row(number: usize, size: usize) -> usize {
        (number * 4 + size) * ROW
    }
    /// The all-zero row used while Cosmic Ark's missile trick hides missile 0.
    pub const DISABLED_MISSILE_ROW: usize = 8 * 4 * ROW;
    pub fn ball_row(size: usize) -> usize {
        size * ROW
    }

    /// The columns a player with mask offset `offset` and graphics `grp` shows.
    pub fn player_columns(&self, offset: usize, grp: u8) -> Columns {
        let [lo, hi] = &self.player_lit[offset / ROW];
        let (lo, hi) = (&lo[(grp & 0x0f) as usize], &hi[(grp >> 4) as usize]);
        let mut bits = [0u64; 5];
        for ((b, l), h) in bits.iter_mut().zip(lo).zip(hi) {
            *b = l | h;
        }
        columns(&bits, offset % ROW)
    }

    /// The columns a missile with mask offset `offset` shows.
    pub fn missile_columns(&self, offset: usize) -> Columns {
        columns(&self.missile_lit[offset / ROW], offset % ROW)
    }

    /// The columns the ball with mask offset `offset` shows.
    pub fn ball_columns(&self, offset: usize) -> Columns {
        columns(&self.ball_lit[offset / ROW], offset % ROW)
    }

    pub fn reset_when(&self, mode: usize, old_x: usize, new_x: usize) -> i8 {
        self.reset_when[(mode * 160 + old_x) * 160 + new_x]
    }
}

/// Bits `k..k + 160` of a row's 320-bit set (the columns 0..160 of a mask whose offset within
/// its row is `k`), as a 160-bit set.
fn columns(bits: &RowBits, k: usize) -> Columns {
    let word = |i: usize| {
        let bit = k + 64 * i;
        let (w, s) = (bit / 64, bit % 64);
        let next = bits.get(w + 1).copied().unwrap_or(0);
        (((next as u128) << 64 | bits[w] as u128) >> s) as u64
    };
    [word(0), word(1), word(2) & 0xffff_ffff]
}

pub fn tables() -> &'static Tables {
    static TABLES: OnceLock<Tables> = OnceLock::new();
    TABLES.get_or_init(build)
}

/// Copies `[0, 160)` of a row onto `[160, 320)`.
fn mirror(row: &mut [u8]) {
    let (a, b) = row.split_at_mut(160);
    b.copy_from_slice(a);
}

/// Copies of a missile (or player) start this many pixels apart, per NUSIZ number.
const COPIES: [&[usize]; 8] =
    [&[0], &[0, 16], &[0, 32], &[0, 16, 32], &[0, 64], &[0], &[0, 32, 64], &[0]];

/// Stella's ball masks, `[size][320]`.
pub(crate) fn ball_masks() -> Vec<u8> {
    let mut ball = vec![0u8; 4 * ROW];
    for size in 0..4 {
        let row = &mut ball[size * ROW..(size + 1) * ROW];
        for x in 0..(160 + 8) {
            if x < (1 << size) {
                row[x % 160] = 1;
            }
        }
        mirror(row);
    }
    ball
}

/// Stella's missile masks, `[number][size][320]` followed by one all-zero row (Stella's
/// disabled mask).
pub(crate) fn missile_masks() -> Vec<u8> {
    let mut missile = vec![0u8; (8 * 4 + 1) * ROW];
    for (number, starts) in COPIES.iter().enumerate() {
        for size in 0..4 {
            let row = &mut missile[Tables::missile_row(number, size)..][..ROW];
            for x in 0..(160 + 72) {
                if starts.iter().any(|&s| x >= s && x - s < (1 << size)) {
                    row[x % 160] = 1;
                }
            }
            mirror(row);
        }
    }
    missile
}

/// Stella's player masks, `[enable][mode][320]`: the graphics bit each entry shows. Enable 1
/// is the "just reset" variant without the first copy.
pub(crate) fn player_masks() -> Vec<u8> {
    let mut player = vec![0u8; 2 * 8 * ROW];
    for enable in 0..2 {
        for mode in 0..8 {
            let row = &mut player[Tables::player_row(enable, mode)..][..ROW];
            for x in 0..(160 + 72) {
                // Double- and quad-width players (modes 5 and 7) start one pixel late.
                let v = match mode {
                    5 => {
                        if enable == 0 && x > 0 && x <= 16 {
                            0x80 >> ((x - 1) / 2)
                        } else {
                            0
                        }
                    }
                    7 => {
                        if enable == 0 && x > 0 && x <= 32 {
                            0x80 >> ((x - 1) / 4)
                        } else {
                            0
                        }
                    }
                    _ => {
                        let mut v = 0u8;
                        for (k, &s) in COPIES[mode].iter().enumerate() {
                            // The first copy is missing in the "just reset" variant.
                            if k == 0 && enable != 0 {
                                continue;
                            }
                            if x >= s && x - s < 8 {
                                v = 0x80 >> (x - s);
                                break;
                            }
                        }
                        v
                    }
                };
                if v != 0 {
                    row[x % 160] = v;
                }
            }
            mirror(row);
        }
    }
    player
}

/// The entries of each 320-entry row of `masks` for which `lit` holds, as 320-bit sets.
fn row_bits(masks: &[u8], lit: impl Fn(u8) -> bool) -> Vec<RowBits> {
    masks
        .chunks_exact(ROW)
        .map(|row| {
            let mut bits = [0u64; 5];
            for (i, &v) in row.iter().enumerate() {
                if lit(v) {
                    bits[i / 64] |= 1 << (i % 64);
                }
            }
            bits
        })
        .collect()
}

fn build() -> Tables {
    let player = player_masks();
    let mut player_lit = vec![[[[0u64; 5]; 16]; 2]; player.len() / ROW];
    for (nibble, shift) in [(0, 0), (1, 4)] {
        for value in 0..16u8 {
            let sets = row_bits(&player, |m| (m >> shift) & value != 0);
            for (lit, set) in player_lit.iter_mut().zip(sets) {
                lit[nibble][value as usize] = set;
            }
        }
    }
    let missile_lit = row_bits(&missile_masks(), |m| m != 0);
    let ball_lit = row_bits(&ball_masks(), |m| m != 0);

    let mut reset_when = vec![0i8; 8 * 160 * 160];
    for mode in 0..8 {
        let (starts, width): (&[usize], usize) = match mode {
            5 => (&[0], 16),
            7 => (&[0], 32),
            m => (COPIES[m], 8),
        };
        for old_x in 0..160 {
            let base = (mode * 160 + old_x) * 160;
            for new_x in 0..(160 + 72 + 5) {
                // Stella evaluates the "-1" and "+1" conditions separately; the second wins.
                if starts.iter().any(|&s| new_x >= old_x + s && new_x < old_x + s + 4) {
                    reset_when[base + new_x % 160] = -1;
                }
                if starts.iter().any(|&s| new_x >= old_x + s + 4 && new_x < old_x + s + 4 + width) {
                    reset_when[base + new_x % 160] = 1;
                }
            }
        }
    }

    let mut reflect = [0u8; 256];
    for (i, r) in reflect.iter_mut().enumerate() {
        *r = (i as u8).reverse_bits();
    }

    Tables { player_lit, missile_lit, ball_lit, reset_when, reflect }
}

/// Stella's `ourPlayfieldTable`, `[reflect][160]`: the PF bit (19-12 PF2, 11-4 PF1, 3-0 PF0)
/// shown at each column. The renderer uses the equivalent `playfield_groups`.
#[cfg(test)]
pub(crate) fn playfield_masks() -> [[u32; 160]; 2] {
    let mut playfield = [[0u32; 160]; 2];
    let [normal, reflected] = &mut playfield;
    for (x, (normal, reflected)) in normal.iter_mut().zip(reflected.iter_mut()).enumerate() {
        *normal = match x {
            0..=15 => 0x00001 << (x / 4),
            16..=47 => 0x00800 >> ((x - 16) / 4),
            48..=79 => 0x01000 << ((x - 48) / 4),
            80..=95 => 0x00001 << ((x - 80) / 4),
            96..=127 => 0x00800 >> ((x - 96) / 4),
            _ => 0x01000 << ((x - 128) / 4),
        };
        *reflected = match x {
            0..=15 => 0x00001 << (x / 4),
            16..=47 => 0x00800 >> ((x - 16) / 4),
            48..=79 => 0x01000 << ((x - 48) / 4),
            80..=111 => 0x80000 >> ((x - 80) / 4),
            112..=143 => 0x00010 << ((x - 112) / 4),
            _ => 0x00008 >> ((x - 144) / 4),
        };
    }
    playfield
}

/// Stella's priority encoder, `[left/right half][objects | score/priority]` -> colour
/// register 0 BK, 1 PF, 2 P0, 3 P1. The renderer computes the same word-wide.
#[cfg(test)]
pub(crate) fn priority_table() -> [[u8; 256]; 2] {
    let mut priority = [[0u8; 256]; 2];
    for (half, table) in priority.iter_mut().enumerate() {
        for (enabled, slot) in table.iter_mut().enumerate() {
            let e = enabled as u8;
            let mut color = 0u8;
            if e & PRIORITY_BIT != 0 {
                if e & (P1_BIT | M1_BIT) != 0 {
                    color = 3;
                }
                if e & (P0_BIT | M0_BIT) != 0 {
                    color = 2;
                }
                if e & BL_BIT != 0 {
                    color = 1;
                }
                if e & PF_BIT != 0 {
                    color = 1; // the playfield has priority, so score mode is ignored
                }
            } else {
                if e & BL_BIT != 0 {
                    color = 1;
                }
                if e & PF_BIT != 0 {
                    color = if e & SCORE_BIT != 0 { 2 + half as u8 } else { 1 };
                }
                if e & (P1_BIT | M1_BIT) != 0 {
                    color = if color != 2 { 3 } else { 2 };
                }
                if e & (P0_BIT | M0_BIT) != 0 {
                    color = 2;
                }
            }
            *slot = color;
        }
    }
    priority
}

/// Stella's collision table: the latch bits set by a pixel showing the given objects. The
/// renderer computes the same word-wide, and uses it to know which latches the enabled
/// objects can set at all.
pub(crate) const fn collision_table() -> [u16; 64] {
    let mut collision = [0u16; 64];
    let mut i = 0;
    while i < 64 {
        let mut p = 0;
        while p < COLLISION_PAIRS.len() {
            let (a, b, bit) = COLLISION_PAIRS[p];
            if i as u8 & a != 0 && i as u8 & b != 0 {
                collision[i] |= bit;
            }
            p += 1;
        }
        i += 1;
    }
    collision
}
/// [`collision_table`].
pub(crate) const COLLISION_TABLE: [u16; 64] = collision_table();

/// The collision latches: the objects of each pair and the latch bit they set (CXM0P bits
/// 7 and 6 are 0x0001 and 0x0002, and so on up to CXPPMM).
pub const COLLISION_PAIRS: [(u8, u8, u16); 15] = [
    (M0_BIT, P1_BIT, 0x0001),
    (M0_BIT, P0_BIT, 0x0002),
    (M1_BIT, P0_BIT, 0x0004),
    (M1_BIT, P1_BIT, 0x0008),
    (P0_BIT, PF_BIT, 0x0010),
    (P0_BIT, BL_BIT, 0x0020),
    (P1_BIT, PF_BIT, 0x0040),
    (P1_BIT, BL_BIT, 0x0080),
    (M0_BIT, PF_BIT, 0x0100),
    (M0_BIT, BL_BIT, 0x0200),
    (M1_BIT, PF_BIT, 0x0400),
    (M1_BIT, BL_BIT, 0x0800),
    (BL_BIT, PF_BIT, 0x1000),
    (P0_BIT, P1_BIT, 0x2000),
    (M0_BIT, M1_BIT, 0x4000),
];

/// `ourCompleteMotionTable`: how far HMOVE moves an object, by the CPU cycle within the line at
/// which HMOVE is written and the object's motion register.
#[rustfmt::skip]
pub const COMPLETE_MOTION: [[i8; 16]; 76] = [
    [ 0, -1, -2, -3, -4, -5, -6, -7,  8,  7,  6,  5,  4,  3,  2,  1],
    [ 0, -1, -2, -3, -4, -5, -6, -7,  8,  7,  6,  5,  4,  3,  2,  1],
    [ 0, -1, -2, -3, -4, -5, -6, -7,  8,  7,  6,  5,  4,  3,  2,  1],
    [ 0, -1, -2, -3, -4, -5, -6, -7,  8,  7,  6,  5,  4,  3,  2,  1],
    [ 0, -1, -2, -3, -4, -5, -6, -6,  8,  7,  6,  5,  4,  3,  2,  1],
    [ 0, -1, -2, -3, -4, -5, -5, -5,  8,  7,  6,  5,  4,  3,  2,  1],
    [ 0, -1, -2, -3, -4, -5, -5, -5,  8,  7,  6,  5,  4,  3,  2,  1],
    [ 0, -1, -2, -3, -4, -4, -4, -4,  8,  7,  6,  5,  4,  3,  2,  1],
    [ 0, -1, -2, -3, -3, -3, -3, -3,  8,  7,  6,  5,  4,  3,  2,  1],
    [ 0, -1, -2, -2, -2, -2, -2, -2,  8,  7,  6,  5,  4,  3,  2,  1],
    [ 0, -1, -2, -2, -2, -2, -2, -2,  8,  7,  6,  5,  4,  3,  2,  1],
    [ 0, -1, -1, -1, -1, -1, -1, -1,  8,  7,  6,  5,  4,  3,  2,  1],
    [ 0,  0,  0,  0,  0,  0,  0,  0,  8,  7,  6,  5,  4,  3,  2,  1],
    [ 1,  1,  1,  1,  1,  1,  1,  1,  8,  7,  6,  5,  4,  3,  2,  1],
    [ 1,  1,  1,  1,  1,  1,  1,  1,  8,  7,  6,  5,  4,  3,  2,  1],
    [ 2,  2,  2,  2,  2,  2,  2,  2,  8,  7,  6,  5,  4,  3,  2,  2],
    [ 3,  3,  3,  3,  3,  3,  3,  3,  8,  7,  6,  5,  4,  3,  3,  3],
    [ 4,  4,  4,  4,  4,  4,  4,  4,  8,  7,  6,  5,  4,  4,  4,  4],
    [ 4,  4,  4,  4,  4,  4,  4,  4,  8,  7,  6,  5,  4,  4,  4,  4],
    [ 5,  5,  5,  5,  5,  5,  5,  5,  8,  7,  6,  5,  5,  5,  5,  5],
    [ 6,  6,  6,  6,  6,  6,  6,  6,  8,  7,  6,  6,  6,  6,  6,  6],
    [ 0; 16], [ 0; 16], [ 0; 16], [ 0; 16], [ 0; 16], [ 0; 16], [ 0; 16], [ 0; 16], [ 0; 16],
    [ 0; 16], [ 0; 16], [ 0; 16], [ 0; 16], [ 0; 16], [ 0; 16], [ 0; 16], [ 0; 16], [ 0; 16],
    [ 0; 16], [ 0; 16], [ 0; 16], [ 0; 16], [ 0; 16], [ 0; 16], [ 0; 16], [ 0; 16], [ 0; 16],
    [ 0; 16], [ 0; 16], [ 0; 16], [ 0; 16], [ 0; 16], [ 0; 16], [ 0; 16],
    [ 0,  0,  0,  0,  0,  0,  0, -1,  0,  0,  0,  0,  0,  0,  0,  0],
    [ 0,  0,  0,  0,  0,  0, -1, -2,  0,  0,  0,  0,  0,  0,  0,  0],
    [ 0,  0,  0,  0,  0, -1, -2, -3,  0,  0,  0,  0,  0,  0,  0,  0],
    [ 0,  0,  0,  0,  0, -1, -2, -3,  0,  0,  0,  0,  0,  0,  0,  0],
    [ 0,  0,  0,  0, -1, -2, -3, -4,  0,  0,  0,  0,  0,  0,  0,  0],
    [ 0,  0,  0, -1, -2, -3, -4, -5,  0,  0,  0,  0,  0,  0,  0,  0],
    [ 0,  0, -1, -2, -3, -4, -5, -6,  0,  0,  0,  0,  0,  0,  0,  0],
    [ 0,  0, -1, -2, -3, -4, -5, -6,  0,  0,  0,  0,  0,  0,  0,  0],
    [ 0, -1, -2, -3, -4, -5, -6, -7,  0,  0,  0,  0,  0,  0,  0,  0],
    [-1, -2, -3, -4, -5, -6, -7, -8,  0,  0,  0,  0,  0,  0,  0,  0],
    [-2, -3, -4, -5, -6, -7, -8, -9,  0,  0,  0,  0,  0,  0,  0, -1],
    [-2, -3, -4, -5, -6, -7, -8, -9,  0,  0,  0,  0,  0,  0,  0, -1],
    [-3, -4, -5, -6, -7, -8, -9,-10,  0,  0,  0,  0,  0,  0, -1, -2],
    [-4, -5, -6, -7, -8, -9,-10,-11,  0,  0,  0,  0,  0, -1, -2, -3],
    [-5, -6, -7, -8, -9,-10,-11,-12,  0,  0,  0,  0, -1, -2, -3, -4],
    [-5, -6, -7, -8, -9,-10,-11,-12,  0,  0,  0,  0, -1, -2, -3, -4],
    [-6, -7, -8, -9,-10,-11,-12,-13,  0,  0,  0, -1, -2, -3, -4, -5],
    [-7, -8, -9,-10,-11,-12,-13,-14,  0,  0, -1, -2, -3, -4, -5, -6],
    [-8, -9,-10,-11,-12,-13,-14,-15,  0, -1, -2, -3, -4, -5, -6, -7],
    [-8, -9,-10,-11,-12,-13,-14,-15,  0, -1, -2, -3, -4, -5, -6, -7],
    [ 0, -1, -2, -3, -4, -5, -6, -7,  8,  7,  6,  5,  4,  3,  2,  1],
];

/// `ourHMOVEBlankEnableCycles`: HMOVE written at these CPU cycles blanks the line's first 8
/// pixels.
pub fn hmove_blank_enabled(cycle: usize) -> bool {
    cycle <= 20 || cycle == 75
}

/// `ourPokeDelayTable`: colour clocks after the write at which a register change becomes
/// visible; -1 marks the playfield registers, whose delay depends on the pixel position.
#[rustfmt::skip]
pub const POKE_DELAY: [i8; 64] = [
    0,  1,  0,  0,  8,  8,  0,  0,  0,  0,  0,  1,  1, -1, -1, -1,
    0,  0,  8,  8,  0,  0,  0,  0,  0,  0,  0,  1,  1,  0,  0,  0,
    0,  0,  0,  0,  0,  0,  0,  0,  0,  0,  0,  0,  0,  0,  0,  0,
    0,  0,  0,  0,  0,  0,  0,  0,  0,  0,  0,  0,  0,  0,  0,  0,
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn motion_table_has_76_cycles() {
        assert_eq!(COMPLETE_MOTION.len(), 76);
        assert_eq!(COMPLETE_MOTION[21], [0; 16]);
        assert_eq!(COMPLETE_MOTION[54], [0; 16]);
        assert_eq!(COMPLETE_MOTION[55][7], -1);
    }

    #[test]
    fn reset_when_counts_are_whole_copies() {
        // Stella asserts that -1 cells come in 4s and +1 cells in 8s.
        let t = tables();
        for mode in 0..8 {
            for old in 0..160 {
                let row = &t.reset_when[(mode * 160 + old) * 160..][..160];
                let minus = row.iter().filter(|&&v| v == -1).count();
                let plus = row.iter().filter(|&&v| v == 1).count();
                assert_eq!(minus % 4, 0);
                assert_eq!(plus % 8, 0);
            }
        }
    }

    #[test]
    fn player_masks_have_the_right_copies() {
        let player = player_masks();
        let row = &player[Tables::player_row(0, 1)..][..ROW];
        let lit: Vec<usize> = (0..160).filter(|&x| row[x] != 0).collect();
        assert_eq!(lit, (0..8).chain(16..24).collect::<Vec<_>>());
        let row = &player[Tables::player_row(1, 1)..][..ROW];
        let lit: Vec<usize> = (0..160).filter(|&x| row[x] != 0).collect();
        assert_eq!(lit, (16..24).collect::<Vec<_>>());
        let row = &player[Tables::player_row(0, 5)..][..ROW];
        assert_eq!(row[0], 0);
        assert_eq!(row[1], 0x80);
        assert_eq!(row[16], 0x01);
    }

    fn has(set: &Columns, x: usize) -> bool {
        (set[x / 64] >> (x % 64)) & 1 == 1
    }

    #[test]
    fn columns_match_the_masks() {
        let t = tables();
        let (player, missile, ball) = (player_masks(), missile_masks(), ball_masks());
        for pos in 0..160 {
            for row in 0..16 {
                let offset = row * ROW + 160 - pos;
                for grp in [0x00u8, 0x01, 0x80, 0x0f, 0xf0, 0x5a, 0xff] {
                    let set = t.player_columns(offset, grp);
                    for x in 0..160 {
                        let lit = player[offset + x] & grp != 0;
                        assert_eq!(has(&set, x), lit, "pos {pos} row {row} grp {grp:02x} x {x}");
                    }
                }
            }
            for row in 0..Tables::DISABLED_MISSILE_ROW / ROW + 1 {
                let offset = row * ROW + 160 - pos;
                let set = t.missile_columns(offset);
                for x in 0..160 {
                    assert_eq!(has(&set, x), missile[offset + x] != 0, "pos {pos} row {row} x {x}");
                }
            }
            for size in 0..4 {
                let offset = Tables::ball_row(size) + 160 - pos;
                let set = t.ball_columns(offset);
                for x in 0..160 {
                    assert_eq!(has(&set, x), ball[offset + x] != 0, "pos {pos} size {size} x {x}");
                }
            }
        }
    }

    #[test]
    fn priority_encoder_examples() {
        let priority = priority_table();
        assert_eq!(priority[0][(PF_BIT | P0_BIT) as usize], 2);
        assert_eq!(priority[0][(PF_BIT | P0_BIT | PRIORITY_BIT) as usize], 1);
        assert_eq!(priority[1][(PF_BIT | SCORE_BIT) as usize], 3);
        assert_eq!(collision_table()[(P0_BIT | P1_BIT) as usize], 0x2000);
    }
}
