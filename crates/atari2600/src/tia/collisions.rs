//! Collisions: the latches the objects set where two of them cover one column, computed on
//! the same column sets drawing uses.

use super::*;

/// The collision latches set by the objects of `cols` and the playfield (`groups`, see
/// `playfield_groups`) over columns `from..to`: a pair collides if both cover one column.
/// Only the latches of `wanted` need be right (the others may or may not be returned): the
/// search ends once they are all found.
pub(super) fn collisions(
    cols: &ObjectColumns,
    groups: u64,
    from: usize,
    to: usize,
    wanted: u16,
) -> u16 {
    let mut latched = 0;
    for i in from / 64..=(to - 1) / 64 {
        let (lo, hi) = (from.max(64 * i) - 64 * i, to.min(64 * i + 64) - 64 * i);
        let range = (u64::MAX >> (64 - (hi - lo))) << lo;
        if cols.any[i] & range == 0 {
            continue;
        }
        // Indexed by bit number: P0, M0, P1, M1, BL, PF.
        let s = &cols.sets;
        let sets = [s[0][i], s[1][i], s[2][i], s[3][i], s[4][i], playfield_columns(groups, i)]
            .map(|c| c & range);
        // With one latch left to find, its pair is tested directly.
        if wanted.is_power_of_two() {
            let (a, b, bit) = COLLISION_PAIRS[wanted.trailing_zeros() as usize];
            if sets[a.trailing_zeros() as usize] & sets[b.trailing_zeros() as usize] != 0 {
                return bit;
            }
            continue;
        }
        // Nothing collides where no column is covered twice, the usual case.
        let (mut once, mut twice) = (0, 0);
        for c in sets {
            twice |= once & c;
            once |= c;
        }
        if twice == 0 {
            continue;
        }
        // The objects covering a column covered twice: every colliding pair is among them, and
        // when they are only two (the usual case, a player over the playfield say) that pair
        // is the one collision, found without testing the other fourteen.
        let mut involved = 0u8;
        for (bit, c) in sets.iter().enumerate() {
            involved |= ((c & twice != 0) as u8) << bit;
        }
        if involved.count_ones() == 2 {
            latched |= PAIR_LATCH[involved as usize];
        } else {
            for (a, b, bit) in COLLISION_PAIRS {
                if sets[a.trailing_zeros() as usize] & sets[b.trailing_zeros() as usize] != 0 {
                    latched |= bit;
                }
            }
        }
        if latched & wanted == wanted {
            break;
        }
    }
    latched
}
// `COLLISION_PAIRS[k]` sets latch bit `k`, which `collisions` relies on.
const _: () = {
    let mut k = 0;
    while k < COLLISION_PAIRS.len() {
        assert!(COLLISION_PAIRS[k].2 == 1 << k);
        k += 1;
    }
};
/// The latch a pair of objects sets, by the pair's object bits (0 for any other set of bits).
const PAIR_LATCH: [u16; 64] = {
    let mut t = [0; 64];
    let mut i = 0;
    while i < COLLISION_PAIRS.len() {
        let (a, b, bit) = COLLISION_PAIRS[i];
        t[(a | b) as usize] = bit;
        i += 1;
    }
    t
};
/// Bit `i` set when byte `i` of `x` is not zero.
pub(super) fn nonzero_bytes(x: u64) -> u32 {
    const LOW7: u64 = 0x7f7f_7f7f_7f7f_7f7f;
    // The top bit of each byte: set when its low seven bits or its top bit are.
    let tops = (((x & LOW7) + LOW7) | x) & !LOW7;
    // The multiplication moves the top bit of byte i to bit 56 + i, without carries.
    ((tops >> 7).wrapping_mul(0x0102_0408_1020_4080) >> 56) as u32
}
/// The playfield columns `64 i..64 i + 64` of `groups`, as word `i` of a 160-bit set.
pub(super) fn playfield_columns(groups: u64, i: usize) -> u64 {
    /// Each bit of the index repeated four times.
    const QUADRUPLE: [u32; 256] = {
        let mut t = [0; 256];
        let mut i = 0;
        while i < 256 {
            let mut b = 0;
            while b < 8 {
                if i & (1 << b) != 0 {
                    t[i] |= 0xf << (4 * b);
                }
                b += 1;
            }
            i += 1;
        }
        t
    };
    let g = (groups >> (16 * i)) as usize;
    QUADRUPLE[g & 0xff] as u64 | (QUADRUPLE[(g >> 8) & 0xff] as u64) << 32
}
