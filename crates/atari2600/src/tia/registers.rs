//! The TIA's registers as the CPU sees them: reads (collision latches, paddles, fire
//! buttons) and writes, with Stella's per-register write delays and position quirks.

use super::drawing::{ball_mask, missile_mask, player_mask};
use super::*;

/// Write registers, by the low six bits of their address (the names of the Stella
/// Programmer's Guide). The whole map, with the audio registers this emulation ignores.
#[allow(dead_code)]
pub(super) mod write {
    pub const VSYNC: usize = 0x00;
    pub const VBLANK: usize = 0x01;
    pub const WSYNC: usize = 0x02;
    pub const RSYNC: usize = 0x03;
    pub const NUSIZ0: usize = 0x04;
    pub const NUSIZ1: usize = 0x05;
    pub const COLUP0: usize = 0x06;
    pub const COLUP1: usize = 0x07;
    pub const COLUPF: usize = 0x08;
    pub const COLUBK: usize = 0x09;
    pub const CTRLPF: usize = 0x0a;
    pub const REFP0: usize = 0x0b;
    pub const REFP1: usize = 0x0c;
    pub const PF0: usize = 0x0d;
    pub const PF1: usize = 0x0e;
    pub const PF2: usize = 0x0f;
    pub const RESP0: usize = 0x10;
    pub const RESP1: usize = 0x11;
    pub const RESM0: usize = 0x12;
    pub const RESM1: usize = 0x13;
    pub const RESBL: usize = 0x14;
    pub const AUDC0: usize = 0x15;
    pub const AUDC1: usize = 0x16;
    pub const AUDF0: usize = 0x17;
    pub const AUDF1: usize = 0x18;
    pub const AUDV0: usize = 0x19;
    pub const AUDV1: usize = 0x1a;
    pub const GRP0: usize = 0x1b;
    pub const GRP1: usize = 0x1c;
    pub const ENAM0: usize = 0x1d;
    pub const ENAM1: usize = 0x1e;
    pub const ENABL: usize = 0x1f;
    pub const HMP0: usize = 0x20;
    pub const HMP1: usize = 0x21;
    pub const HMM0: usize = 0x22;
    pub const HMM1: usize = 0x23;
    pub const HMBL: usize = 0x24;
    pub const VDELP0: usize = 0x25;
    pub const VDELP1: usize = 0x26;
    pub const VDELBL: usize = 0x27;
    pub const RESMP0: usize = 0x28;
    pub const RESMP1: usize = 0x29;
    pub const HMOVE: usize = 0x2a;
    pub const HMCLR: usize = 0x2b;
    pub const CXCLR: usize = 0x2c;
}

/// Read registers, by the low four bits of their address.
mod read {
    pub const CXM0P: u16 = 0x00;
    pub const CXM1P: u16 = 0x01;
    pub const CXP0FB: u16 = 0x02;
    pub const CXP1FB: u16 = 0x03;
    pub const CXM0FB: u16 = 0x04;
    pub const CXM1FB: u16 = 0x05;
    pub const CXBLPF: u16 = 0x06;
    pub const CXPPMM: u16 = 0x07;
    pub const INPT0: u16 = 0x08;
    pub const INPT1: u16 = 0x09;
    pub const INPT2: u16 = 0x0a;
    pub const INPT3: u16 = 0x0b;
    pub const INPT4: u16 = 0x0c;
    pub const INPT5: u16 = 0x0d;
}

/// The encoder slot of colour register `addr`: COLUP0, COLUP1, COLUPF, COLUBK are slots 2, 3,
/// 1, 0.
pub(super) fn color_slot(addr: usize) -> usize {
    [2, 3, 1, 0][addr - write::COLUP0]
}
/// The delay of a playfield write `x` colour clocks into the frame: Stella's
/// `D[((x % 228) / 3) & 3]`. A line is 76 cycles, a multiple of 4, so for `x >= 0` that is
/// `D[(x / 3) & 3]`, without the division by 228 (the playfield registers, which take this
/// path, are among the most written).
fn playfield_delay(x: i32) -> i32 {
    const D: [i32; 4] = [4, 5, 2, 3];
    let cycle = if x >= 0 { x as u32 / 3 } else { (x.rem_euclid(228) / 3) as u32 };
    D[(cycle & 3) as usize]
}

/// Whether writing TIA register `addr` can change pixels or collisions from now on. WSYNC,
/// RSYNC, the audio registers, the motion registers (which act only through HMOVE) and HMCLR do
/// not.
pub(super) fn affects_picture(addr: usize) -> bool {
    !matches!(
        addr,
        write::WSYNC
            | write::RSYNC
            | write::AUDC0..=write::AUDV1
            | write::HMP0..=write::HMBL
            | write::HMCLR
            | 0x2d..=0x3f
    )
}
/// `Tia::poke_register` for one register.
type RegisterWrite = fn(&mut Tia, u8, u32, bool) -> PokeEffect;

/// `[Tia::poke_register::<16 * HI + 0>, ..., Tia::poke_register::<16 * HI + 15>]`.
macro_rules! register_row {
    ($hi:literal) => {
        register_row!(@ $hi; 0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15)
    };
    (@ $hi:literal; $($lo:literal)*) => {
        [$(Tia::poke_register::<{ $hi * 16 + $lo }> as RegisterWrite),*]
    };
}

/// The writes by register (the low six bits of the address).
const REGISTER_WRITES: [RegisterWrite; 64] = {
    let rows = [register_row!(0), register_row!(1), register_row!(2), register_row!(3)];
    let mut flat = [rows[0][0]; 64];
    let mut addr = 0;
    while addr < 64 {
        flat[addr] = rows[addr / 16][addr % 16];
        addr += 1;
    }
    flat
};

pub(super) fn wrap160(p: i16) -> i16 {
    if p >= 160 {
        p - 160
    } else if p < 0 {
        p + 160
    } else {
        p
    }
}
/// Where RESMPx leaves a missile: the middle of its player.
pub(super) fn missile_middle(nusiz: u8) -> i16 {
    match nusiz & 0x07 {
        0x05 => 8,
        0x07 => 16,
        _ => 4,
    }
}

impl Tia {
    /// A read of a TIA register. `noise` is the data bus left by the previous access: the
    /// bits the TIA does not drive.
    pub fn peek(&mut self, addr: u16, cycles: u32, noise: u8, input: &Input) -> u8 {
        if !self.drawing {
            self.record(Event::Peek { addr, cycles });
        }
        let clock = cycles.wrapping_mul(3) as i32;
        if addr & 0x0f < read::INPT0 {
            // Collision latches must include every pixel up to now.
            self.update_frame(clock);
        } else {
            // The input ports do not depend on the picture: drawing can wait for the next
            // access that does (see `defer`).
            self.defer(clock);
        }
        let noise = noise & 0x3f;
        let c = self.collision;
        let bits = |hi: u16, lo: u16| {
            (if c & hi != 0 { 0x80 } else { 0 }) | (if c & lo != 0 { 0x40 } else { 0 })
        };
        match addr & 0x0f {
            read::CXM0P => bits(0x0001, 0x0002) | noise,
            read::CXM1P => bits(0x0004, 0x0008) | noise,
            read::CXP0FB => bits(0x0010, 0x0020) | noise,
            read::CXP1FB => bits(0x0040, 0x0080) | noise,
            read::CXM0FB => bits(0x0100, 0x0200) | noise,
            read::CXM1FB => bits(0x0400, 0x0800) | noise,
            read::CXBLPF => bits(0x1000, 0) | noise,
            read::CXPPMM => bits(0x2000, 0x4000) | noise,
            read::INPT0 => self.paddle(input.analog(0, true), cycles) | noise,
            read::INPT1 => self.paddle(input.analog(0, false), cycles) | noise,
            read::INPT2 => self.paddle(input.analog(1, true), cycles) | noise,
            read::INPT3 => self.paddle(input.analog(1, false), cycles) | noise,
            read::INPT4 => (if input.pin_six(0) { 0x80 } else { 0 }) | noise,
            read::INPT5 => (if input.pin_six(1) { 0x80 } else { 0 }) | noise,
            _ => noise,
        }
    }

    /// A paddle's capacitor: it reads high once enough time passed since the dump (VBLANK bit
    /// 7) was released, proportionally to the resistance.
    pub(super) fn paddle(&self, resistance: i32, cycles: u32) -> u8 {
        if resistance == MIN_RESISTANCE {
            return 0x80;
        }
        if resistance == MAX_RESISTANCE || self.dump_enabled {
            return 0;
        }
        let t = 1.6 * resistance as f64 * 0.01e-6;
        let needed = (t * 1.19e6) as u32;
        if cycles > (self.dump_disabled_cycle as u32).wrapping_add(needed) {
            0x80
        } else {
            0
        }
    }

    /// A write to a TIA register. `last_access_was_read` is the CPU's access before this one.
    #[inline(always)]
    pub fn poke(
        &mut self,
        addr: u16,
        value: u8,
        cycles: u32,
        last_access_was_read: bool,
    ) -> PokeEffect {
        REGISTER_WRITES[(addr & 0x3f) as usize](self, value, cycles, last_access_was_read)
    }

    /// A write to register `ADDR`: the whole of `poke` with the register fixed, which the
    /// compiler folds to that register's own code, each in its own small function (as the
    /// CPU's opcode handlers). One dispatch instead of three (the delay, whether the picture
    /// changes, the effect), and a write that draws nothing (WSYNC, the motion registers, a
    /// colour rewritten with its value) saves no host registers. While the frame is not drawn
    /// the write is recorded first, out of line, so that a drawn write keeps nothing for after
    /// a recording.
    #[inline(never)]
    fn poke_register<const ADDR: usize>(
        &mut self,
        value: u8,
        cycles: u32,
        last_access_was_read: bool,
    ) -> PokeEffect {
        if !self.drawing {
            return self.record_then_write::<ADDR>(value, cycles, last_access_was_read);
        }
        self.write_register::<ADDR>(value, cycles, last_access_was_read)
    }

    #[cold]
    #[inline(never)]
    fn record_then_write<const ADDR: usize>(
        &mut self,
        value: u8,
        cycles: u32,
        last_access_was_read: bool,
    ) -> PokeEffect {
        // The register's address, not the CPU's: replaying the write masks it the same way.
        self.record(Event::Poke { addr: ADDR as u16, value, cycles, last_access_was_read });
        self.write_register::<ADDR>(value, cycles, last_access_was_read)
    }

    /// What a write to register `ADDR` does (see `poke_register`): the picture caught up to
    /// the write, then the register's effect. Catching up by drawing (a call) and a frame's
    /// overrun are out of line, as tail calls, so that the usual write, which draws nothing,
    /// keeps nothing for after a call.
    #[inline(always)]
    fn write_register<const ADDR: usize>(
        &mut self,
        value: u8,
        cycles: u32,
        last_access_was_read: bool,
    ) -> PokeEffect {
        let clock = cycles.wrapping_mul(3) as i32;
        let target = self.write_target(ADDR, clock);
        // `(clock - frame start) / 228 > max_scanlines`, without the division.
        if clock.wrapping_sub(self.clock_when_frame_started) >= (self.max_scanlines + 1) * 228 {
            return self.overrun_then_write::<ADDR>(target, value, cycles, last_access_was_read);
        }
        if self.changes_picture(ADDR, value) {
            return self.draw_then_write::<ADDR>(target, value, cycles, last_access_was_read);
        }
        self.defer(target);
        self.register_effect::<ADDR>(value, cycles, last_access_was_read)
    }

    /// The clock up to which Stella draws before a write to register `addr` at colour clock
    /// `clock`: the clock plus the register's write delay.
    #[inline(always)]
    pub(super) fn write_target(&self, addr: usize, clock: i32) -> i32 {
        let delay = match POKE_DELAY[addr] {
            -1 => playfield_delay(clock.wrapping_sub(self.clock_when_frame_started)),
            d => d as i32,
        };
        clock.wrapping_add(delay)
    }

    #[inline(never)]
    fn draw_then_write<const ADDR: usize>(
        &mut self,
        target: i32,
        value: u8,
        cycles: u32,
        last_access_was_read: bool,
    ) -> PokeEffect {
        self.update_frame(target);
        self.register_effect::<ADDR>(value, cycles, last_access_was_read)
    }

    /// A write past the last line a frame may have: the frame ends there.
    #[cold]
    #[inline(never)]
    fn overrun_then_write<const ADDR: usize>(
        &mut self,
        target: i32,
        value: u8,
        cycles: u32,
        last_access_was_read: bool,
    ) -> PokeEffect {
        if self.changes_picture(ADDR, value) {
            self.update_frame(target);
        } else {
            self.defer(target);
        }
        self.partial_frame = false;
        self.update_frame(target);
        let mut effect = self.register_effect::<ADDR>(value, cycles, last_access_was_read);
        effect.stop = true;
        effect
    }

    /// The effect of writing `value` to register `ADDR`, once the picture is caught up to the
    /// write.
    #[inline(always)]
    fn register_effect<const ADDR: usize>(
        &mut self,
        value: u8,
        cycles: u32,
        last_access_was_read: bool,
    ) -> PokeEffect {
        let addr = ADDR;
        let clock = cycles.wrapping_mul(3) as i32;
        let mut effect = PokeEffect::default();

        // The beam position, for the registers whose effect depends on it. Never negative in a
        // real frame; rem_euclid keeps a runaway frame (clock wrapped) in range.
        let hpos = || clock.wrapping_sub(self.clock_when_frame_started).rem_euclid(228);
        match addr {
            write::VSYNC => {
                self.vsync = value;
                if self.vsync & 0x02 != 0 {
                    self.vsync_finish_clock = clock.wrapping_add(228);
                } else if clock >= self.vsync_finish_clock {
                    self.vsync_finish_clock = 0x7fff_ffff;
                    effect.stop = true;
                    self.partial_frame = false;
                }
            }
            write::VBLANK => {
                if self.vblank & 0x80 == 0 && value & 0x80 != 0 {
                    self.dump_enabled = true;
                }
                if self.vblank & 0x80 != 0 && value & 0x80 == 0 {
                    self.dump_enabled = false;
                    self.dump_disabled_cycle = cycles as i32;
                }
                self.vblank = value;
            }
            // WSYNC halts the CPU only when its previous access was a read.
            write::WSYNC if last_access_was_read => {
                let since = cycles.wrapping_sub((self.clock_when_frame_started / 3) as u32);
                let to_end = 76 - (since % 76);
                if to_end < 76 {
                    effect.extra_cycles = to_end;
                }
            }
            write::RSYNC => {}
            write::NUSIZ0 => {
                self.nusiz0 = value;
                self.p0_mask = player_mask(0, self.nusiz0, self.posp0);
                self.m0_mask = missile_mask(self.nusiz0, self.posm0);
            }
            write::NUSIZ1 => {
                self.nusiz1 = value;
                self.p1_mask = player_mask(0, self.nusiz1, self.posp1);
                self.m1_mask = missile_mask(self.nusiz1, self.posm1);
            }
            write::COLUP0..=write::COLUBK => self.colors[color_slot(addr)] = self.color(value),
            write::CTRLPF => {
                self.ctrlpf = value;
                self.playfield_priority_and_score = (self.ctrlpf & 0x06) << 5;
                if hpos() < HBLANK + 79 {
                    self.pf_reflect = (self.ctrlpf & 0x01) as usize;
                }
                self.bl_mask = ball_mask(self.ctrlpf, self.posbl);
            }
            write::REFP0 if (value & 0x08 != 0) != self.refp0 => {
                self.refp0 = value & 0x08 != 0;
                self.current_grp0 = tables().reflect[self.current_grp0 as usize];
            }
            write::REFP1 if (value & 0x08 != 0) != self.refp1 => {
                self.refp1 = value & 0x08 != 0;
                self.current_grp1 = tables().reflect[self.current_grp1 as usize];
            }
            write::PF0..=write::PF2 => {
                self.pf = self.pf_after(addr, value);
                self.set_enabled(PF_BIT, self.pf != 0);
            }
            write::RESP0 => {
                let h = hpos();
                let newx = if h < HBLANK { 3 } else { ((h - HBLANK) + 5) % 160 } as i16;
                let when = tables().reset_when(
                    (self.nusiz0 & 7) as usize,
                    self.posp0 as usize,
                    newx as usize,
                );
                if when == 1 {
                    self.update_frame(clock.wrapping_add(11));
                }
                self.posp0 = newx;
                self.p0_mask = player_mask(if when >= 0 { 1 } else { 0 }, self.nusiz0, self.posp0);
            }
            write::RESP1 => {
                let h = hpos();
                let newx = if h < HBLANK { 3 } else { ((h - HBLANK) + 5) % 160 } as i16;
                let when = tables().reset_when(
                    (self.nusiz1 & 7) as usize,
                    self.posp1 as usize,
                    newx as usize,
                );
                if when == 1 {
                    self.update_frame(clock.wrapping_add(11));
                }
                self.posp1 = newx;
                self.p1_mask = player_mask(if when >= 0 { 1 } else { 0 }, self.nusiz1, self.posp1);
            }
            write::RESM0 => {
                let h = hpos();
                self.posm0 = if h < HBLANK { 2 } else { ((h - HBLANK) + 4) % 160 } as i16;
                if clock.wrapping_sub(self.last_hmove_clock) == 20 * 3 && h == 69 {
                    self.posm0 = 8;
                }
                self.m0_mask = missile_mask(self.nusiz0, self.posm0);
            }
            write::RESM1 => {
                let h = hpos();
                self.posm1 = if h < HBLANK { 2 } else { ((h - HBLANK) + 4) % 160 } as i16;
                if clock.wrapping_sub(self.last_hmove_clock) == 3 * 3 && h == 18 {
                    self.posm1 = 3;
                }
                self.m1_mask = missile_mask(self.nusiz1, self.posm1);
            }
            write::RESBL => {
                let h = hpos();
                self.posbl = if h < HBLANK { 2 } else { ((h - HBLANK) + 4) % 160 } as i16;
                let since = clock.wrapping_sub(self.last_hmove_clock);
                if since == 18 * 3 && (h == 60 || h == 69) {
                    self.posbl = 10;
                } else if since == 3 * 3 && h == 18 {
                    self.posbl = 3;
                } else if since == 7 * 3 && h == 30 {
                    self.posbl = 6;
                } else if since == 6 * 3 && h == 27 {
                    self.posbl = 5;
                }
                self.bl_mask = ball_mask(self.ctrlpf, self.posbl);
            }
            write::AUDC0..=write::AUDV1 => {} // audio: not part of what ALE observes here
            write::GRP0 => {
                self.grp0 = value;
                self.dgrp1 = self.grp1;
                self.update_players();
            }
            write::GRP1 => {
                self.grp1 = value;
                self.dgrp0 = self.grp0;
                self.denabl = self.enabl;
                self.update_players();
                self.update_ball_enabled();
            }
            write::ENAM0 => {
                self.enam0 = value & 0x02 != 0;
                self.set_enabled(M0_BIT, self.enam0 && !self.resmp0);
            }
            write::ENAM1 => {
                self.enam1 = value & 0x02 != 0;
                self.set_enabled(M1_BIT, self.enam1 && !self.resmp1);
            }
            write::ENABL => {
                self.enabl = value & 0x02 != 0;
                self.update_ball_enabled();
            }
            write::HMP0 => self.hmp0 = value >> 4,
            write::HMP1 => self.hmp1 = value >> 4,
            write::HMM0 => {
                let tmp = value >> 4;
                // Cosmic Ark's starfield: HMM0 changed from 7 to 6 exactly 21 cycles after
                // HMOVE makes Stella move missile 0 on every line.
                if clock == self.last_hmove_clock.wrapping_add(21 * 3) && self.hmm0 == 7 && tmp == 6
                {
                    self.m0_cosmic_ark_motion = true;
                    self.m0_cosmic_ark_counter = 0;
                }
                self.hmm0 = tmp;
            }
            write::HMM1 => self.hmm1 = value >> 4,
            write::HMBL => self.hmbl = value >> 4,
            write::VDELP0 => {
                self.vdelp0 = value & 0x01 != 0;
                self.update_players();
            }
            write::VDELP1 => {
                self.vdelp1 = value & 0x01 != 0;
                self.update_players();
            }
            write::VDELBL => {
                self.vdelbl = value & 0x01 != 0;
                self.update_ball_enabled();
            }
            write::RESMP0 => {
                if self.resmp0 && value & 0x02 == 0 {
                    self.posm0 = (self.posp0 + missile_middle(self.nusiz0)) % 160;
                    self.m0_mask = missile_mask(self.nusiz0, self.posm0);
                }
                self.resmp0 = value & 0x02 != 0;
                self.set_enabled(M0_BIT, self.enam0 && !self.resmp0);
            }
            write::RESMP1 => {
                if self.resmp1 && value & 0x02 == 0 {
                    self.posm1 = (self.posp1 + missile_middle(self.nusiz1)) % 160;
                    self.m1_mask = missile_mask(self.nusiz1, self.posm1);
                }
                self.resmp1 = value & 0x02 != 0;
                self.set_enabled(M1_BIT, self.enam1 && !self.resmp1);
            }
            write::HMOVE => {
                let x = (hpos() / 3) as usize;
                if self.allow_hmove_blanks && tables::hmove_blank_enabled(x) {
                    self.hmove_blank_enabled = true;
                }
                let m = &COMPLETE_MOTION[x];
                self.posp0 = wrap160(self.posp0 + m[self.hmp0 as usize] as i16);
                self.posp1 = wrap160(self.posp1 + m[self.hmp1 as usize] as i16);
                self.posm0 = wrap160(self.posm0 + m[self.hmm0 as usize] as i16);
                self.posm1 = wrap160(self.posm1 + m[self.hmm1 as usize] as i16);
                self.posbl = wrap160(self.posbl + m[self.hmbl as usize] as i16);
                self.bl_mask = ball_mask(self.ctrlpf, self.posbl);
                self.p0_mask = player_mask(0, self.nusiz0, self.posp0);
                self.p1_mask = player_mask(0, self.nusiz1, self.posp1);
                self.m0_mask = missile_mask(self.nusiz0, self.posm0);
                self.m1_mask = missile_mask(self.nusiz1, self.posm1);
                self.last_hmove_clock = clock;
                self.m0_cosmic_ark_motion = false;
            }
            write::HMCLR => {
                self.hmp0 = 0;
                self.hmp1 = 0;
                self.hmm0 = 0;
                self.hmm1 = 0;
                self.hmbl = 0;
            }
            write::CXCLR => self.collision = 0,
            _ => {}
        }
        effect
    }

    pub(super) fn set_enabled(&mut self, bit: u8, on: bool) {
        if on {
            self.enabled_objects |= bit;
        } else {
            self.enabled_objects &= !bit;
        }
    }

    pub(super) fn update_ball_enabled(&mut self) {
        let on = if self.vdelbl { self.denabl } else { self.enabl };
        self.set_enabled(BL_BIT, on);
    }

    /// Recomputes the displayed player graphics from GRPx, the delayed copies, VDELPx and REFPx.
    pub(super) fn update_players(&mut self) {
        let reflect = &tables().reflect;
        let g0 = if self.vdelp0 { self.dgrp0 } else { self.grp0 };
        self.current_grp0 = if self.refp0 { reflect[g0 as usize] } else { g0 };
        let g1 = if self.vdelp1 { self.dgrp1 } else { self.grp1 };
        self.current_grp1 = if self.refp1 { reflect[g1 as usize] } else { g1 };
        self.set_enabled(P0_BIT, self.current_grp0 != 0);
        self.set_enabled(P1_BIT, self.current_grp1 != 0);
    }

    /// The colour register value written by `value`.
    pub(super) fn color(&self, value: u8) -> u8 {
        let mut color = value & 0xfe;
        if self.pal && self.scanline_count_for_last_frame & 1 != 0 {
            color |= 0x01;
        }
        color
    }

    /// Whether colour register `addr` can colour a pixel drawn with the registers as they are.
    /// Not while VBLANK blanks the beam, nor in a frame that is not drawn (only collisions
    /// are kept, and they do not depend on colours); COLUP0 only with P0 or M0 on, or the
    /// playfield in score mode, and COLUP1 the same; COLUPF only with the playfield or the
    /// ball on. Any change to those registers draws first, so the answer holds for all that
    /// is still to be drawn from before the write.
    pub(super) fn color_shows(&self, addr: usize) -> bool {
        if self.vblank & 0x02 != 0 || !self.drawing {
            return false;
        }
        let on = self.enabled_objects;
        let score = on & PF_BIT != 0 && self.playfield_priority_and_score & tables::SCORE_BIT != 0;
        match addr {
            write::COLUP0 => on & (P0_BIT | M0_BIT) != 0 || score,
            write::COLUP1 => on & (P1_BIT | M1_BIT) != 0 || score,
            write::COLUPF => on & (PF_BIT | BL_BIT) != 0,
            _ => true,
        }
    }

    /// The playfield bits after writing `value` to PF0, PF1 or PF2 (`addr` 0x0d to 0x0f).
    pub(super) fn pf_after(&self, addr: usize, value: u8) -> u32 {
        match addr {
            write::PF0 => (self.pf & 0x000f_fff0) | ((value as u32 >> 4) & 0x0f),
            write::PF1 => (self.pf & 0x000f_f00f) | ((value as u32) << 4),
            _ => (self.pf & 0x0000_0fff) | ((value as u32) << 12),
        }
    }

    /// Whether writing `value` to register `addr` can change how what is still to be drawn
    /// from before the write comes out (pixels or collisions). Games rewrite the playfield,
    /// colour, graphics and enable registers on every line, often with the values they
    /// already hold, and set colours that nothing on shows: such writes change nothing drawn,
    /// so drawing can wait (see `defer`). The other registers count as changed when written.
    pub(super) fn changes_picture(&self, addr: usize, value: u8) -> bool {
        // The displayed graphics are GRPx or, with VDELPx, the delayed copy (then reflected or
        // not), and the ball ENABL or its delayed copy: one changes when the value it shows is
        // replaced by a different one.
        let (grp0, grp1) = (self.grp0, self.grp1);
        let enable = value & 0x02 != 0;
        match addr {
            write::COLUP0..=write::COLUBK => {
                self.colors[color_slot(addr)] != self.color(value) && self.color_shows(addr)
            }
            write::PF0..=write::PF2 => self.pf_after(addr, value) != self.pf,
            // GRP0 also copies GRP1 to its delayed copy.
            write::GRP0 => (!self.vdelp0 && value != grp0) || (self.vdelp1 && grp1 != self.dgrp1),
            // GRP1 also copies GRP0 and ENABL to their delayed copies.
            write::GRP1 => {
                (self.vdelp0 && grp0 != self.dgrp0)
                    || (!self.vdelp1 && value != grp1)
                    || (self.vdelbl && self.enabl != self.denabl)
            }
            write::ENAM0 => !self.resmp0 && enable != self.enam0,
            write::ENAM1 => !self.resmp1 && enable != self.enam1,
            write::ENABL => !self.vdelbl && enable != self.enabl,
            _ => affects_picture(addr),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn playfield_delays_are_stellas_on_every_clock() {
        let stella = |x: i32| [4, 5, 2, 3][((x.rem_euclid(228) / 3) & 3) as usize];
        let edges = [i32::MIN, i32::MIN + 1, -1_000_000, 1_000_000, i32::MAX - 1000];
        for x in (-100_000..2_000_000).chain(edges.iter().flat_map(|&e| e..e.saturating_add(1000)))
        {
            assert_eq!(playfield_delay(x), stella(x), "{x}");
        }
    }
}
