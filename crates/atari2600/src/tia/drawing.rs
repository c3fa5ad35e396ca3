//! Drawing: bringing the frame buffer up to the beam (Stella's `updateFrame`), word-wide.
//!
//! The movable objects' columns are 160-bit sets recomputed only when their registers change,
//! the playfield is 40 four-pixel groups, and pixels are written eight at a time through the
//! pens of the priority encoder; the result is Stella's pixel for pixel.

use super::collisions::nonzero_bytes;
use super::*;

pub(super) fn player_mask(enable: usize, nusiz: u8, pos: i16) -> usize {
    Tables::player_row(enable, (nusiz & 0x07) as usize) + 160 - pos as usize
}
pub(super) fn missile_mask_sized(nusiz: u8, size: u8, pos: i16) -> usize {
    Tables::missile_row((nusiz & 0x07) as usize, size as usize) + 160 - pos as usize
}
pub(super) fn missile_mask(nusiz: u8, pos: i16) -> usize {
    missile_mask_sized(nusiz, (nusiz & 0x30) >> 4, pos)
}
pub(super) fn ball_mask(ctrlpf: u8, pos: i16) -> usize {
    Tables::ball_row(((ctrlpf & 0x30) >> 4) as usize) + 160 - pos as usize
}
/// The columns the movable objects cover, for the registers in `key` (see
/// `Tia::update_object_columns`). A pure function of its key, so not part of the saved state.
#[derive(Debug, Clone)]
pub(super) struct ObjectColumns {
    pub(super) key: [u64; 2],
    /// P0, M0, P1, M1 and BL (in the order of their bits), empty when disabled.
    pub(super) sets: [Columns; 5],
    /// Columns drawn in COLUP0 or COLUP1 unless something of higher priority shows: P0 or M0,
    /// and P1 or M1.
    pub(super) p0_color: Columns,
    pub(super) p1_color: Columns,
    /// Columns some movable object covers.
    pub(super) any: Columns,
    /// Bit `w` set when some movable object covers a column of the 8-column word `w`.
    pub(super) busy_words: u32,
}
impl ObjectColumns {
    /// Matches no registers.
    pub(super) fn empty() -> Self {
        ObjectColumns {
            key: [u64::MAX; 2],
            sets: [[0; 3]; 5],
            p0_color: [0; 3],
            p1_color: [0; 3],
            any: [0; 3],
            busy_words: 0,
        }
    }
}
/// The playfield as 40 four-pixel groups, bit `g` set when group `g` (columns 4g..4g+3) shows
/// playfield: PF0 D4-D7, PF1 D7-D0 and PF2 D0-D7 on the left half, the same again on the right
/// half, or mirrored there when `reflect` is set. (Stella's `ourPlayfieldTable`, per group.)
#[inline(always)]
pub(super) fn playfield_groups(pf: u32, reflect: bool) -> u64 {
    let pf1 = ((pf >> 4) & 0xff) as u8;
    let left = (pf & 0x0000f) as u64 | ((pf1.reverse_bits() as u64) << 4) | (pf & 0xff000) as u64;
    let right = if reflect { (left as u32).reverse_bits() as u64 >> 12 } else { left };
    left | (right << 20)
}
/// Each bit of the index as a byte: 0xff where set, 0 where clear.
pub(super) const BYTE_MASK: [u64; 256] = {
    let mut t = [0; 256];
    let mut i = 0;
    while i < 256 {
        let mut b = 0;
        while b < 8 {
            if i & (1 << b) != 0 {
                t[i] |= 0xff << (8 * b);
            }
            b += 1;
        }
        i += 1;
    }
    t
};
/// The colours of one half of the line, each replicated over the eight bytes of a word, as the
/// priority encoder gives them.
///
/// Where objects show, a word is drawn as three layers over the background, each covering the
/// columns of its objects with its colour: without playfield priority BL (in COLUPF), P1/M1,
/// then P0/M0 on top; with it P1/M1, P0/M0, then BL on top. The playfield joins BL's layer,
/// except in score mode (without priority), where it takes the colour of the player of its
/// half: it joins P0/M0 on the left, P1/M1 on the right.
#[derive(Debug, Clone)]
pub(super) struct Pens {
    bk: u64,
    /// A word where no object shows, by which of its two groups (bit 0: columns 0-3, bit 1:
    /// columns 4-7) show playfield.
    playfield_words: [u64; 4],
    layers: [u64; 3],
    /// 0xff for the layer the playfield joins, 0 for the others.
    pf_joins: [u8; 3],
}
impl Pens {
    pub(super) fn new(colors: [u8; 4], half: usize, priority: bool, score: bool) -> Pens {
        let rep = |slot: usize| colors[slot] as u64 * 0x0101_0101_0101_0101;
        let (layers, pf_joins) = if priority {
            ([rep(3), rep(2), rep(1)], [0, 0, 0xff])
        } else if score {
            ([rep(1), rep(3), rep(2)], if half == 0 { [0, 0, 0xff] } else { [0, 0xff, 0] })
        } else {
            ([rep(1), rep(3), rep(2)], [0xff, 0, 0])
        };
        let pf = if score { rep(2 + half) } else { rep(1) };
        let bk = rep(0);
        let low = 0x0000_0000_ffff_ffff;
        let playfield_words = [bk, bk & !low | pf & low, bk & low | pf & !low, pf];
        Pens { bk, playfield_words, layers, pf_joins }
    }

    /// Word `w` (columns 8w..8w+8) where only the playfield may show.
    #[inline(always)]
    fn playfield(&self, w: usize, groups: u64) -> u64 {
        self.playfield_words[((groups >> (2 * w)) & 3) as usize]
    }

    /// Word `w` where objects show; `layers` are the columns of each layer's objects.
    #[inline(always)]
    fn objects(&self, w: usize, groups: u64, layers: [&Columns; 3]) -> u64 {
        const GROUP_PAIR: [u8; 4] = [0, 0x0f, 0xf0, 0xff];
        let pf = GROUP_PAIR[((groups >> (2 * w)) & 3) as usize];
        let (i, shift) = (w / 8, 8 * (w % 8));
        let mut word = self.bk;
        for ((columns, &color), &joins) in layers.iter().zip(&self.layers).zip(&self.pf_joins) {
            let covered = (columns[i] >> shift) as u8 | (pf & joins);
            word ^= (word ^ color) & BYTE_MASK[covered as usize];
        }
        word
    }
}
/// Writes columns `lo..hi` of `line`, eight at a time: `word(w)` gives the pixels of the
/// 8-column word `w` (columns 8w..8w+8) as little-endian bytes. A word only partly in
/// `lo..hi` keeps its other bytes.
#[inline(always)]
pub(super) fn draw_span(
    line: &mut [u8; 160],
    lo: usize,
    hi: usize,
    mut word: impl FnMut(usize) -> u64,
) {
    let (words, _) = line.as_chunks_mut::<8>();
    let merge = |dst: &mut [u8; 8], value: u64, first: usize, last: usize| {
        let keep = (u64::MAX >> (64 - 8 * (last - first))) << (8 * first);
        *dst = (u64::from_le_bytes(*dst) & !keep | value & keep).to_le_bytes();
    };
    let (mut w, end) = (lo / 8, hi / 8);
    if !lo.is_multiple_of(8) {
        merge(&mut words[w], word(w), lo % 8, if w == end { hi % 8 } else { 8 });
        w += 1;
    }
    if w < end {
        for (dst, i) in words[w..end].iter_mut().zip(w..) {
            *dst = word(i).to_le_bytes();
        }
        w = end;
    }
    if w == end && !hi.is_multiple_of(8) {
        merge(&mut words[w], word(w), 0, hi % 8);
    }
}

impl Tia {
    /// Brings the frame buffer up to colour clock `clock` (Stella's `updateFrame`).
    pub(super) fn update_frame(&mut self, mut clock: i32) {
        if clock < self.clock_start_display
            || self.clock_at_last_update >= self.clock_stop_display
            || self.clock_at_last_update >= clock
        {
            return;
        }
        if clock > self.clock_stop_display {
            clock = self.clock_stop_display;
        }
        // Within one update the registers do not change, so once a whole line has been drawn
        // after a line start (which settles the per-line state), every further whole line is the
        // same line again: its pixels are copied and its collisions are already latched.
        let mut settled = false;
        let mut last_whole_line: Option<usize> = None;
        loop {
            let mut clocks_to_update;
            let mut clocks_from_start = CLOCKS_PER_LINE - self.clocks_to_end_of_scanline;
            if clock > self.clock_at_last_update.wrapping_add(self.clocks_to_end_of_scanline) {
                clocks_to_update = self.clocks_to_end_of_scanline;
                self.clocks_to_end_of_scanline = CLOCKS_PER_LINE;
                self.clock_at_last_update =
                    self.clock_at_last_update.wrapping_add(clocks_to_update);
            } else {
                clocks_to_update = clock.wrapping_sub(self.clock_at_last_update);
                self.clocks_to_end_of_scanline -= clocks_to_update;
                self.clock_at_last_update = clock;
            }
            let whole_line = clocks_from_start == 0 && clocks_to_update == CLOCKS_PER_LINE;
            // Skip the part of the update that falls in horizontal blank.
            if clocks_from_start < HBLANK {
                let tmp = (HBLANK - clocks_from_start).min(clocks_to_update);
                clocks_from_start += tmp;
                clocks_to_update -= tmp;
            }
            let old_pos = self.frame_pos;
            let repeat = whole_line && !self.hmove_blank_enabled && !self.m0_cosmic_ark_motion;
            match last_whole_line {
                Some(prev) if repeat => {
                    if self.drawing {
                        self.current.copy_within(prev..prev + 160, old_pos);
                    }
                    self.frame_pos = old_pos + 160;
                    self.written_end = self.written_end.max(self.frame_pos);
                }
                _ => {
                    if clocks_to_update != 0 {
                        self.render(
                            clocks_to_update as usize,
                            (clocks_from_start - HBLANK) as usize,
                        );
                    }
                }
            }
            last_whole_line = (repeat && settled).then_some(old_pos);
            // HMOVE blanks: Stella writes colour 0 from where this update started up to
            // column 8, whatever the length of the update.
            if self.hmove_blank_enabled && clocks_from_start < HBLANK + 8 {
                let blanks = (HBLANK + 8 - clocks_from_start) as usize;
                let end = (old_pos + blanks).min(BUFFER_LEN);
                if self.drawing {
                    self.current[old_pos..end].fill(0);
                }
                self.written_end = self.written_end.max(end);
                if clocks_to_update + clocks_from_start >= HBLANK + 8 {
                    self.hmove_blank_enabled = false;
                }
            }
            if self.clocks_to_end_of_scanline == CLOCKS_PER_LINE {
                self.start_scanline();
                settled = true;
            }
            if self.clock_at_last_update >= clock {
                break;
            }
        }
    }

    /// Stella brings the picture up to date on every TIA access. Drawing from the last update
    /// to `clock` with unchanged registers gives the same pixels and collisions whether done
    /// now or as part of a later update, so accesses that change nothing visible only record
    /// how far Stella would have drawn; the next visible change (or a partial frame's grey-out)
    /// draws up to there with the same registers.
    pub(super) fn defer(&mut self, clock: i32) {
        self.pending_clock = self.pending_clock.max(clock);
    }

    /// What Stella recomputes when the beam wraps to a new line.
    pub(super) fn start_scanline(&mut self) {
        self.pf_reflect = (self.ctrlpf & 0x01) as usize;
        self.p0_mask = player_mask(0, self.nusiz0, self.posp0);
        self.p1_mask = player_mask(0, self.nusiz1, self.posp1);
        if self.m0_cosmic_ark_motion {
            const STEPS: [i16; 4] = [18, 33, 0, 17];
            self.m0_cosmic_ark_counter = (self.m0_cosmic_ark_counter + 1) & 3;
            self.posm0 -= STEPS[self.m0_cosmic_ark_counter as usize];
            if self.posm0 >= 160 {
                self.posm0 -= 160;
            } else if self.posm0 < 0 {
                self.posm0 += 160;
            }
            self.m0_mask = match self.m0_cosmic_ark_counter {
                1 => {
                    missile_mask_sized(self.nusiz0, ((self.nusiz0 & 0x30) >> 4) | 0x01, self.posm0)
                }
                2 => Tables::DISABLED_MISSILE_ROW,
                _ => missile_mask(self.nusiz0, self.posm0),
            };
        }
    }

    /// Draws `count` pixels from column `hpos` with the current registers, accumulating
    /// collisions (Stella's `updateFrameScanline`).
    ///
    /// The result is Stella's, pixel for pixel: each pixel's colour is what the priority
    /// encoder gives for the objects covering it, except in Stella's playfield-only special
    /// case, which uses the score colours whenever score mode is on, even with playfield
    /// priority. It is computed word-wide instead of pixel by pixel: the columns each movable
    /// object covers are 160-bit sets (recomputed only when the objects change), collisions
    /// are intersections of those sets over the columns drawn, and pixels are written eight at
    /// a time. An undrawn frame only latches the collisions.
    pub(super) fn render(&mut self, count: usize, hpos: usize) {
        let start = self.frame_pos;
        self.frame_pos = start + count;
        self.written_end = self.written_end.max(self.frame_pos);
        if self.vblank & 0x02 != 0 {
            if self.drawing {
                self.current[start..start + count].fill(0);
            }
            return;
        }
        let objects = self.enabled_objects;
        let (from, to) = (hpos, hpos + count);
        let movable = objects & !PF_BIT != 0;
        if movable {
            // Latches stay set until CXCLR, so only the pairs of enabled objects whose latch is
            // still clear need looking for; often none is.
            let wanted = tables::COLLISION_TABLE[(objects & 0x3f) as usize] & !self.collision;
            if wanted != 0 || self.drawing {
                self.update_object_columns(objects);
            }
            if wanted != 0 {
                let groups = self.playfield_groups();
                self.collision |= collisions(&self.object_columns, groups, from, to, wanted);
            }
        }
        if !self.drawing {
            return;
        }
        if objects == 0 {
            self.current[start..start + count].fill(self.colors[0]);
            return;
        }
        let groups = self.playfield_groups();
        let ps = self.playfield_priority_and_score;
        // Stella's playfield-only special case uses the score colours even with priority.
        let priority = movable && ps & tables::PRIORITY_BIT != 0;
        let score = !priority && ps & tables::SCORE_BIT != 0;
        self.update_pens(priority, score);
        let line = start - hpos;
        let line: &mut [u8; 160] =
            (&mut self.current[line..line + 160]).try_into().expect("160 columns");
        let cols = &self.object_columns;
        // The closures below give one 8-pixel word each: they must be inlined into the loops of
        // `draw_span`, or every word costs a call.
        // The two halves' pens differ only in score mode; otherwise the span is drawn in one
        // go with the left half's. (80 columns are ten whole words.)
        let halves = if score { 2 } else { 1 };
        for (half, pens) in self.pens.1[..halves].iter().enumerate() {
            let (lo, hi) =
                if score { (from.max(80 * half), to.min(80 * half + 80)) } else { (from, to) };
            if lo >= hi {
                continue;
            }
            if movable {
                let layers = if priority {
                    [&cols.p1_color, &cols.p0_color, &cols.sets[4]]
                } else {
                    [&cols.sets[4], &cols.p1_color, &cols.p0_color]
                };
                draw_span(
                    line,
                    lo,
                    hi,
                    #[inline(always)]
                    |w| {
                        if cols.busy_words & (1 << w) != 0 {
                            pens.objects(w, groups, layers)
                        } else {
                            pens.playfield(w, groups)
                        }
                    },
                );
            } else {
                draw_span(
                    line,
                    lo,
                    hi,
                    #[inline(always)]
                    |w| pens.playfield(w, groups),
                );
            }
        }
    }

    /// The playfield as groups (see `playfield_groups`), computed when PFx or the reflection
    /// changed.
    pub(super) fn playfield_groups(&mut self) -> u64 {
        let key = self.pf | (self.pf_reflect as u32) << 20;
        if self.groups.0 != key {
            self.groups = (key, playfield_groups(self.pf, self.pf_reflect != 0));
        }
        self.groups.1
    }

    /// Brings `pens` up to date with the colours and the encoder's mode.
    pub(super) fn update_pens(&mut self, priority: bool, score: bool) {
        let key =
            u32::from_le_bytes(self.colors) as u64 | (priority as u64) << 32 | (score as u64) << 33;
        if self.pens.0 != key {
            // The right half's pens are used only in score mode (see `render`).
            self.pens.0 = key;
            self.pens.1[0] = Pens::new(self.colors, 0, priority, score);
            if score {
                self.pens.1[1] = Pens::new(self.colors, 1, priority, score);
            }
        }
    }

    /// Brings `object_columns` up to date with the movable objects' registers.
    pub(super) fn update_object_columns(&mut self, objects: u8) {
        // Mask offsets are below 0x10000.
        let key = [
            self.p0_mask as u64
                | (self.p1_mask as u64) << 16
                | (self.m0_mask as u64) << 32
                | (self.m1_mask as u64) << 48,
            self.bl_mask as u64
                | (self.current_grp0 as u64) << 16
                | (self.current_grp1 as u64) << 24
                | (objects as u64) << 32,
        ];
        if self.object_columns.key == key {
            return;
        }
        let t = tables();
        let on = |bit: u8| objects & bit != 0;
        let empty = [0; 3];
        let sets = [
            if on(P0_BIT) { t.player_columns(self.p0_mask, self.current_grp0) } else { empty },
            if on(M0_BIT) { t.missile_columns(self.m0_mask) } else { empty },
            if on(P1_BIT) { t.player_columns(self.p1_mask, self.current_grp1) } else { empty },
            if on(M1_BIT) { t.missile_columns(self.m1_mask) } else { empty },
            if on(BL_BIT) { t.ball_columns(self.bl_mask) } else { empty },
        ];
        let union = |a: &Columns, b: &Columns| [a[0] | b[0], a[1] | b[1], a[2] | b[2]];
        let p0_color = union(&sets[0], &sets[1]);
        let p1_color = union(&sets[2], &sets[3]);
        let any = union(&union(&p0_color, &p1_color), &sets[4]);
        let busy_words =
            nonzero_bytes(any[0]) | nonzero_bytes(any[1]) << 8 | nonzero_bytes(any[2]) << 16;
        self.object_columns = ObjectColumns { key, sets, p0_color, p1_color, any, busy_words };
    }

    pub(super) fn grey_out_frame(&mut self, cycles: u32) {
        let ystart = self.geometry.ystart;
        let c = self.scanlines(cycles).max(ystart);
        for s in c..(self.geometry.height + ystart) {
            let row = ((s - ystart) * 160) as usize;
            if let Some(px) = self.current.get_mut(row..row + 160) {
                for p in px {
                    *p = (*p & 0x0f) >> 1;
                }
            }
        }
    }
}
