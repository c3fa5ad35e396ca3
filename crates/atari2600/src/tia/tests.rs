//! The TIA against Stella's own tables and its pixel-by-pixel renderer.

use super::drawing::{ball_mask, missile_mask, player_mask, playfield_groups};
use super::registers::write;
use super::*;

#[test]
fn playfield_groups_match_stellas_table() {
    let playfield = tables::playfield_masks();
    for reflect in [false, true] {
        for pf in [0x00001u32, 0x00010, 0x00800, 0x01000, 0x80000, 0xabcde, 0xfffff, 0x5a5a5] {
            let groups = playfield_groups(pf, reflect);
            for (x, &bit) in playfield[reflect as usize].iter().enumerate() {
                let want = pf & bit != 0;
                assert_eq!(
                    (groups >> (x / 4)) & 1 != 0,
                    want,
                    "pf {pf:05x} reflect {reflect} x {x}"
                );
            }
        }
    }
}

/// Stella's renderer, pixel by pixel from its tables.
struct StellaRenderer {
    player: Vec<u8>,
    missile: Vec<u8>,
    ball: Vec<u8>,
    playfield: [[u32; 160]; 2],
    priority: [[u8; 256]; 2],
    collision: [u16; 64],
}

impl StellaRenderer {
    fn new() -> Self {
        StellaRenderer {
            player: tables::player_masks(),
            missile: tables::missile_masks(),
            ball: tables::ball_masks(),
            playfield: tables::playfield_masks(),
            priority: tables::priority_table(),
            collision: tables::collision_table(),
        }
    }

    /// The pixels of columns `from..to` of a line and the collisions they latch, for the
    /// registers of `tia`.
    fn render(&self, tia: &Tia, line: &mut [u8], from: usize, to: usize) -> u16 {
        let objects = tia.enabled_objects;
        let mut ps = tia.playfield_priority_and_score;
        if objects == PF_BIT && ps & tables::SCORE_BIT != 0 {
            ps = tables::SCORE_BIT;
        }
        let mut latched = 0;
        for (x, px) in line.iter_mut().enumerate().take(to).skip(from) {
            let lit = |bit: u8, on: bool| if objects & bit != 0 && on { bit } else { 0 };
            let e = lit(PF_BIT, tia.pf & self.playfield[tia.pf_reflect][x] != 0)
                | lit(P0_BIT, self.player[tia.p0_mask + x] & tia.current_grp0 != 0)
                | lit(P1_BIT, self.player[tia.p1_mask + x] & tia.current_grp1 != 0)
                | lit(M0_BIT, self.missile[tia.m0_mask + x] != 0)
                | lit(M1_BIT, self.missile[tia.m1_mask + x] != 0)
                | lit(BL_BIT, self.ball[tia.bl_mask + x] != 0);
            latched |= self.collision[e as usize];
            *px = if objects == 0 {
                tia.colors[0]
            } else {
                tia.colors[self.priority[(x >= 80) as usize][(e | ps) as usize] as usize]
            };
        }
        latched
    }
}

#[test]
fn render_matches_stellas_pixel_by_pixel_renderer() {
    let stella = StellaRenderer::new();
    let mut rng = crate::Mt19937::new(7);
    let mut next = |n: u32| (rng.next_u32() % n) as usize;
    let mut tia = Tia::bare(Geometry::default(), true);
    for round in 0..20_000 {
        tia.pf = next(1 << 20) as u32 & [0xfffff, 0x0f0f0, 0x00000][next(3)];
        tia.pf_reflect = next(2);
        tia.colors = [0x10, 0x22, 0x34, 0x46];
        tia.playfield_priority_and_score = (next(4) as u8) << 6;
        let nusiz = [next(256) as u8, next(256) as u8];
        tia.p0_mask = player_mask(next(2), nusiz[0], next(160) as i16);
        tia.p1_mask = player_mask(next(2), nusiz[1], next(160) as i16);
        tia.m0_mask = if next(8) == 0 {
            Tables::DISABLED_MISSILE_ROW + 160 - next(160)
        } else {
            missile_mask(nusiz[0], next(160) as i16)
        };
        tia.m1_mask = missile_mask(nusiz[1], next(160) as i16);
        tia.bl_mask = ball_mask(next(256) as u8, next(160) as i16);
        let grp = |v: usize| [0, 0xff, v as u8, 0x81][v % 4];
        tia.current_grp0 = grp(next(256));
        tia.current_grp1 = grp(next(256));
        // Mostly one or two movable objects, as in games, sometimes all of them. Players
        // are enabled when they have graphics, the playfield when it has bits.
        let mut objects = next(32) as u8 & [0x1f, 0x01, 0x03, 0x11, 0x15][next(5)];
        objects &= !(P0_BIT * (tia.current_grp0 == 0) as u8);
        objects &= !(P1_BIT * (tia.current_grp1 == 0) as u8);
        objects |= PF_BIT * (tia.pf != 0) as u8;
        tia.enabled_objects = objects;
        tia.drawing = round % 4 != 0;

        // A line drawn in up to four spans, each with its own registers only for the
        // colours, the way a game's mid-line writes split it.
        let line = 160 * next(200);
        let mut want = [0xeeu8; 160];
        tia.current[line..line + 160].fill(0xee);
        tia.collision = 0;
        let mut x = 0;
        let mut latched = 0;
        while x < 160 {
            let longest = if next(2) == 0 { 12 } else { 160 };
            let count = (1 + next(longest)).min(160 - x);
            latched |= stella.render(&tia, &mut want, x, x + count);
            tia.frame_pos = line + x;
            tia.render(count, x);
            x += count;
            tia.colors[next(4)] ^= 0x02;
        }
        assert_eq!(tia.collision, latched, "round {round}: collisions");
        if tia.drawing {
            assert_eq!(&tia.current[line..line + 160], &want[..], "round {round}: pixels");
        }
    }
}

/// Everything drawing reads (`update_frame`, `start_scanline`, `render`).
fn picture_state(tia: &Tia) -> String {
    format!(
        "{:?}",
        (
            (tia.pf, tia.pf_reflect, tia.colors, tia.playfield_priority_and_score),
            (tia.enabled_objects, tia.current_grp0, tia.current_grp1, tia.vblank),
            (tia.p0_mask, tia.p1_mask, tia.m0_mask, tia.m1_mask, tia.bl_mask),
            (tia.ctrlpf, tia.nusiz0, tia.nusiz1, tia.posp0, tia.posp1, tia.posm0),
            (tia.hmove_blank_enabled, tia.m0_cosmic_ark_motion, tia.m0_cosmic_ark_counter),
        )
    )
}

#[test]
fn writes_that_change_nothing_drawn_leave_the_picture_state_alone() {
    let mut rng = crate::Mt19937::new(11);
    // Without the records of undrawn frames, which cloning would copy.
    let mut tia = Tia::bare(Geometry::default(), true);
    let (mut quiet, mut quiet_colors) = (0, 0);
    for step in 0..200_000u32 {
        if step % 4000 == 0 {
            tia.reset(0, false);
        }
        let r = rng.next_u32();
        // VBLANK to CXCLR: everything but VSYNC, which ends the frame.
        let addr = 0x01 + (r % 0x2c) as usize;
        let value = [0x00, 0x01, 0x02, 0x08, 0xf0, 0xff, r as u8][(r >> 8) as usize % 7];
        let cycles = 76 * 40 + (step % 4000) * 5;
        if tia.changes_picture(addr, value) {
            tia.poke(addr as u16, value, cycles, true);
            continue;
        }
        quiet += 1;
        // What is still to be drawn from before the write comes out the same with the
        // registers after it as with those before it: pixels and collisions.
        let mut before = tia.clone();
        tia.poke(addr as u16, value, cycles, true);
        let mut after = tia.clone();
        let target = before.write_target(addr, cycles.wrapping_mul(3) as i32);
        before.update_frame(target);
        after.update_frame(target);
        assert_eq!(after.collision, before.collision, "write {value:02x} to {addr:02x}");
        assert!(after.current == before.current, "write {value:02x} to {addr:02x}: pixels");
        if (write::COLUP0..=write::COLUBK).contains(&addr) {
            quiet_colors += 1;
        } else {
            // The other quiet writes leave everything drawing reads as it was.
            assert_eq!(picture_state(&after), picture_state(&before), "{addr:02x}");
        }
    }
    assert!(quiet > 20_000, "only {quiet} writes changed nothing");
    assert!(quiet_colors > 2_000, "only {quiet_colors} colour writes changed nothing");
}
