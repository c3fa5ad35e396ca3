//! A 5x9 bitmap font for printable ASCII, drawn for this crate.
//!
//! Charts must render the same everywhere without system fonts, so the glyphs are data in
//! this file. Each glyph is 5 pixels wide; rows 0..=6 hold capitals and digits, rows 2..=6
//! the x-height, rows 7..=8 descenders. Glyphs are written as rows of `#` (ink) and `.`
//! (paper) separated by `/`; rows left out at the bottom are blank. They are parsed at
//! compile time, so a malformed glyph fails the build.

/// Horizontal advance and line height of one character at scale 1, in pixels.
pub const ADVANCE: usize = 6;
pub const GLYPH_W: usize = 5;
pub const GLYPH_H: usize = 9;
/// Height of capitals and digits: where a label's visual middle is.
pub const CAP_H: usize = 7;

const fn glyph(s: &str) -> [u8; GLYPH_H] {
    let b = s.as_bytes();
    let mut rows = [0u8; GLYPH_H];
    let (mut r, mut c, mut i) = (0, 0, 0);
    while i < b.len() {
        match b[i] {
            b'/' => {
                assert!(c == GLYPH_W, "a glyph row must be 5 pixels wide");
                r += 1;
                c = 0;
            }
            b'#' => {
                rows[r] |= 1 << (GLYPH_W - 1 - c);
                c += 1;
            }
            b'.' => c += 1,
            _ => panic!("glyphs are made of '#', '.' and '/'"),
        }
        assert!(r < GLYPH_H && c <= GLYPH_W, "glyph too large");
        i += 1;
    }
    assert!(c == GLYPH_W || b.is_empty(), "a glyph row must be 5 pixels wide");
    rows
}

const FONT: [(char, [u8; GLYPH_H]); 95] = [
    (' ', glyph("")),
    ('!', glyph("..#../..#../..#../..#../..#../...../..#..")),
    ('"', glyph(".#.#./.#.#./.#.#.")),
    ('#', glyph(".#.#./.#.#./#####/.#.#./#####/.#.#./.#.#.")),
    ('$', glyph("..#../.####/#.#../.###./..#.#/####./..#..")),
    ('%', glyph("##.../##..#/...#./..#../.#.../#..##/...##")),
    ('&', glyph(".##../#..#./#.#../.#.../#.#.#/#..#./.##.#")),
    ('\'', glyph("..#../..#../.#...")),
    ('(', glyph("...#./..#../.#.../.#.../.#.../..#../...#.")),
    (')', glyph(".#.../..#../...#./...#./...#./..#../.#...")),
    ('*', glyph("...../..#../#.#.#/.###./#.#.#/..#../.....")),
    ('+', glyph("...../..#../..#../#####/..#../..#../.....")),
    (',', glyph("...../...../...../...../...../.##../..#../.#...")),
    ('-', glyph("...../...../...../.###./...../...../.....")),
    ('.', glyph("...../...../...../...../...../.##../.##..")),
    ('/', glyph("....#/...#./...#./..#../.#.../.#.../#....")),
    ('0', glyph(".###./#...#/#..##/#.#.#/##..#/#...#/.###.")),
    ('1', glyph("..#../.##../..#../..#../..#../..#../.###.")),
    ('2', glyph(".###./#...#/....#/...#./..#../.#.../#####")),
    ('3', glyph("#####/...#./..#../...#./....#/#...#/.###.")),
    ('4', glyph("...#./..##./.#.#./#..#./#####/...#./...#.")),
    ('5', glyph("#####/#..../####./....#/....#/#...#/.###.")),
    ('6', glyph("..##./.#.../#..../####./#...#/#...#/.###.")),
    ('7', glyph("#####/....#/...#./..#../.#.../.#.../.#...")),
    ('8', glyph(".###./#...#/#...#/.###./#...#/#...#/.###.")),
    ('9', glyph(".###./#...#/#...#/.####/....#/...#./.##..")),
    (':', glyph("...../.##../.##../...../.##../.##../.....")),
    (';', glyph("...../.##../.##../...../.##../..#../.#...")),
    ('<', glyph("...#./..#../.#.../#..../.#.../..#../...#.")),
    ('=', glyph("...../...../#####/...../#####/...../.....")),
    ('>', glyph(".#.../..#../...#./....#/...#./..#../.#...")),
    ('?', glyph(".###./#...#/....#/...#./..#../...../..#..")),
    ('@', glyph(".###./#...#/....#/.##.#/#.#.#/#.#.#/.###.")),
    ('A', glyph(".###./#...#/#...#/#####/#...#/#...#/#...#")),
    ('B', glyph("####./#...#/#...#/####./#...#/#...#/####.")),
    ('C', glyph(".###./#...#/#..../#..../#..../#...#/.###.")),
    ('D', glyph("###../#..#./#...#/#...#/#...#/#..#./###..")),
    ('E', glyph("#####/#..../#..../####./#..../#..../#####")),
    ('F', glyph("#####/#..../#..../####./#..../#..../#....")),
    ('G', glyph(".###./#...#/#..../#.###/#...#/#...#/.####")),
    ('H', glyph("#...#/#...#/#...#/#####/#...#/#...#/#...#")),
    ('I', glyph(".###./..#../..#../..#../..#../..#../.###.")),
    ('J', glyph("..###/...#./...#./...#./...#./#..#./.##..")),
    ('K', glyph("#...#/#..#./#.#../##.../#.#../#..#./#...#")),
    ('L', glyph("#..../#..../#..../#..../#..../#..../#####")),
    ('M', glyph("#...#/##.##/#.#.#/#.#.#/#...#/#...#/#...#")),
    ('N', glyph("#...#/#...#/##..#/#.#.#/#..##/#...#/#...#")),
    ('O', glyph(".###./#...#/#...#/#...#/#...#/#...#/.###.")),
    ('P', glyph("####./#...#/#...#/####./#..../#..../#....")),
    ('Q', glyph(".###./#...#/#...#/#...#/#.#.#/#..#./.##.#")),
    ('R', glyph("####./#...#/#...#/####./#.#../#..#./#...#")),
    ('S', glyph(".####/#..../#..../.###./....#/....#/####.")),
    ('T', glyph("#####/..#../..#../..#../..#../..#../..#..")),
    ('U', glyph("#...#/#...#/#...#/#...#/#...#/#...#/.###.")),
    ('V', glyph("#...#/#...#/#...#/#...#/#...#/.#.#./..#..")),
    ('W', glyph("#...#/#...#/#...#/#.#.#/#.#.#/#.#.#/.#.#.")),
    ('X', glyph("#...#/#...#/.#.#./..#../.#.#./#...#/#...#")),
    ('Y', glyph("#...#/#...#/.#.#./..#../..#../..#../..#..")),
    ('Z', glyph("#####/....#/...#./..#../.#.../#..../#####")),
    ('[', glyph(".###./.#.../.#.../.#.../.#.../.#.../.###.")),
    ('\\', glyph("#..../.#.../.#.../..#../...#./...#./....#")),
    (']', glyph(".###./...#./...#./...#./...#./...#./.###.")),
    ('^', glyph("..#../.#.#./#...#")),
    ('_', glyph("...../...../...../...../...../...../...../#####")),
    ('`', glyph(".#.../..#..")),
    ('a', glyph("...../...../.###./....#/.####/#...#/.####")),
    ('b', glyph("#..../#..../#.##./##..#/#...#/#...#/####.")),
    ('c', glyph("...../...../.###./#..../#..../#...#/.###.")),
    ('d', glyph("....#/....#/.##.#/#..##/#...#/#...#/.####")),
    ('e', glyph("...../...../.###./#...#/#####/#..../.###.")),
    ('f', glyph("..##./.#..#/.#.../###../.#.../.#.../.#...")),
    ('g', glyph("...../...../.####/#...#/#...#/#...#/.####/....#/.###.")),
    ('h', glyph("#..../#..../#.##./##..#/#...#/#...#/#...#")),
    ('i', glyph("..#../...../.##../..#../..#../..#../.###.")),
    ('j', glyph("...#./...../..##./...#./...#./...#./...#./#..#./.##..")),
    ('k', glyph("#..../#..../#..#./#.#../##.../#.#../#..#.")),
    ('l', glyph(".##../..#../..#../..#../..#../..#../.###.")),
    ('m', glyph("...../...../##.#./#.#.#/#.#.#/#.#.#/#.#.#")),
    ('n', glyph("...../...../#.##./##..#/#...#/#...#/#...#")),
    ('o', glyph("...../...../.###./#...#/#...#/#...#/.###.")),
    ('p', glyph("...../...../####./#...#/#...#/#...#/####./#..../#....")),
    ('q', glyph("...../...../.####/#...#/#...#/#...#/.####/....#/....#")),
    ('r', glyph("...../...../#.##./##..#/#..../#..../#....")),
    ('s', glyph("...../...../.###./#..../.###./....#/####.")),
    ('t', glyph(".#.../.#.../###../.#.../.#.../.#..#/..##.")),
    ('u', glyph("...../...../#...#/#...#/#...#/#..##/.##.#")),
    ('v', glyph("...../...../#...#/#...#/#...#/.#.#./..#..")),
    ('w', glyph("...../...../#...#/#...#/#.#.#/#.#.#/.#.#.")),
    ('x', glyph("...../...../#...#/.#.#./..#../.#.#./#...#")),
    ('y', glyph("...../...../#...#/#...#/#...#/#...#/.####/....#/.###.")),
    ('z', glyph("...../...../#####/...#./..#../.#.../#####")),
    ('{', glyph("...#./..#../..#../.#.../..#../..#../...#.")),
    ('|', glyph("..#../..#../..#../..#../..#../..#../..#../..#..")),
    ('}', glyph(".#.../..#../..#../...#./..#../..#../.#...")),
    ('~', glyph("...../...../.#.../#.#.#/...#./...../.....")),
];

// The table is indexed by code point: check at compile time that it is in ASCII order.
const _: () = {
    let mut i = 0;
    while i < FONT.len() {
        assert!(FONT[i].0 as usize == 0x20 + i, "FONT must list ' '..='~' in order");
        i += 1;
    }
};

/// Rows of the glyph for `c`; characters outside printable ASCII draw as '?'.
pub fn glyph_rows(c: char) -> &'static [u8; GLYPH_H] {
    let i = c as usize;
    if (0x20..0x7F).contains(&i) {
        &FONT[i - 0x20].1
    } else {
        &FONT[b'?' as usize - 0x20].1
    }
}

/// Width in pixels of `text` drawn at `scale` (no spacing after the last character).
pub fn text_width(text: &str, scale: usize) -> usize {
    let n = text.chars().count();
    if n == 0 {
        0
    } else {
        (n * ADVANCE - (ADVANCE - GLYPH_W)) * scale
    }
}

/// Calls `ink(x, y)` for every inked pixel of `text` with its top-left corner at (0, 0),
/// each font pixel becoming a `scale` x `scale` square.
pub fn for_each_pixel(text: &str, scale: usize, mut ink: impl FnMut(usize, usize)) {
    for (k, c) in text.chars().enumerate() {
        let rows = glyph_rows(c);
        for (r, bits) in rows.iter().enumerate() {
            for col in 0..GLYPH_W {
                if bits & (1 << (GLYPH_W - 1 - col)) != 0 {
                    for dy in 0..scale {
                        for dx in 0..scale {
                            ink((k * ADVANCE + col) * scale + dx, r * scale + dy);
                        }
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn glyphs_are_parsed_from_their_pictures() {
        assert_eq!(glyph_rows('T')[0], 0b11111);
        assert_eq!(glyph_rows('T')[6], 0b00100);
        assert_eq!(glyph_rows(' '), &[0; GLYPH_H]);
        assert_eq!(glyph_rows('g')[8], 0b01110, "descender");
        assert_eq!(glyph_rows('é'), glyph_rows('?'));
        // Every visible character has ink; only the space has none.
        for c in '!'..='~' {
            assert!(glyph_rows(c).iter().any(|&r| r != 0), "{c:?} is blank");
        }
    }

    #[test]
    fn text_width_counts_the_gaps_between_characters_only() {
        assert_eq!(text_width("", 2), 0);
        assert_eq!(text_width("A", 1), 5);
        assert_eq!(text_width("AB", 2), 22);
        let mut max_x = 0;
        for_each_pixel("AB", 2, |x, _| max_x = max_x.max(x));
        assert_eq!(max_x + 1, text_width("AB", 2));
    }
}
