//! The TIA (Television Interface Adaptor), as Stella 2.x emulates it in ALE 0.12.1.
//!
//! Stella's TIA is not a per-clock model. It renders lazily: the screen is brought up to date
//! ("caught up") only when a register is written or read, from the last update to the current
//! beam position (plus a per-register write delay), using the register values of that moment.
//! Positions are stored directly, and HMOVE applies a precomputed motion table indexed by the
//! CPU cycle of the write. Every one of those approximations shows in ALE's frames, so they are
//! reproduced here: the write delays, the RESPx "when" table, the HMOVE blanking (written as
//! colour 0), the Cosmic Ark and RESBL special cases, the frame boundary (VSYNC cleared a line
//! after it was set, or 290 lines), and partial frames greyed out when the CPU never finishes
//! one.
//!
//! Clocks here are colour clocks (3 per CPU cycle) counted from the system clock, which the
//! console rewinds to zero at the start of each frame.
//!
//! This module holds the TIA's state and its frame bookkeeping (frame start and end, the
//! grey-out of partial frames); the rest is in parts: `registers` (reads and writes, by
//! register name), `drawing` (catching the picture up to the beam), `collisions`, `undrawn`
//! (frames emulated without drawing, drawn later from their log when needed) and [`tables`]
//! (Stella's precomputed tables).

mod collisions;
mod drawing;
mod registers;
pub mod tables;
#[cfg(test)]
mod tests;
mod undrawn;

use collisions::collisions;
use drawing::{ObjectColumns, Pens};
use tables::{
    tables, Columns, Tables, BL_BIT, COLLISION_PAIRS, COMPLETE_MOTION, M0_BIT, M1_BIT, P0_BIT,
    P1_BIT, PF_BIT, POKE_DELAY,
};
use undrawn::{Event, Undrawn, EVENTS_PER_RECORD, RECORDS};

use crate::input::{Input, MAX_RESISTANCE, MIN_RESISTANCE};

/// Colour clocks of horizontal blank at the start of each line.
const HBLANK: i32 = 68;
/// Colour clocks per line.
const CLOCKS_PER_LINE: i32 = 228;
/// Size of each frame buffer (Stella allocates 160 x 300).
pub const BUFFER_LEN: usize = 160 * 300;

/// Frame geometry from the cartridge properties.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Geometry {
    pub ystart: u32,
    pub height: u32,
}

impl Default for Geometry {
    fn default() -> Self {
        Geometry { ystart: 34, height: 210 }
    }
}

/// What a TIA write asks of the rest of the machine.
#[derive(Debug, Default, Clone, Copy, PartialEq, Eq)]
pub struct PokeEffect {
    /// CPU cycles to add (WSYNC halting the CPU to the end of the line).
    pub extra_cycles: u32,
    /// The frame is over: the CPU should stop after this instruction.
    pub stop: bool,
}

#[derive(Debug, Clone)]
pub struct Tia {
    geometry: Geometry,
    allow_hmove_blanks: bool,
    pal: bool,

    // Frame buffers: Stella swaps them at each frame start; the screen is `current`.
    current: Vec<u8>,
    previous: Vec<u8>,
    frame_pos: usize,
    frame_greyed: bool,
    pub(crate) partial_frame: bool,
    frame_counter: u32,

    clock_when_frame_started: i32,
    clock_start_display: i32,
    clock_stop_display: i32,
    clock_at_last_update: i32,
    clocks_to_end_of_scanline: i32,
    scanline_count_for_last_frame: u32,
    current_scanline: u32,
    vsync_finish_clock: i32,
    max_scanlines: i32,

    enabled_objects: u8,
    vsync: u8,
    vblank: u8,
    nusiz0: u8,
    nusiz1: u8,
    playfield_priority_and_score: u8,
    /// COLUBK, COLUPF, COLUP0, COLUP1, in the order the priority encoder numbers them.
    colors: [u8; 4],
    ctrlpf: u8,
    refp0: bool,
    refp1: bool,
    pf: u32,
    grp0: u8,
    grp1: u8,
    dgrp0: u8,
    dgrp1: u8,
    enam0: bool,
    enam1: bool,
    enabl: bool,
    denabl: bool,
    hmp0: u8,
    hmp1: u8,
    hmm0: u8,
    hmm1: u8,
    hmbl: u8,
    vdelp0: bool,
    vdelp1: bool,
    vdelbl: bool,
    resmp0: bool,
    resmp1: bool,
    pub(crate) collision: u16,
    posp0: i16,
    posp1: i16,
    posm0: i16,
    posm1: i16,
    posbl: i16,
    current_grp0: u8,
    current_grp1: u8,

    // Row offsets into the mask tables (Stella's `myCurrent*Mask` pointers).
    bl_mask: usize,
    m0_mask: usize,
    m1_mask: usize,
    p0_mask: usize,
    p1_mask: usize,
    pf_reflect: usize,

    last_hmove_clock: i32,
    hmove_blank_enabled: bool,
    m0_cosmic_ark_motion: bool,
    m0_cosmic_ark_counter: u32,
    dump_enabled: bool,
    dump_disabled_cycle: i32,

    /// The columns the movable objects cover, for the registers they were computed from.
    object_columns: ObjectColumns,
    /// `playfield_groups` of PFx and the reflection, with the two as key (not saved: a pure
    /// function of its key).
    groups: (u32, u64),
    /// The pens of both halves of the line, with the colours and mode as key (not saved).
    pens: (u64, [Pens; 2]),
    /// The furthest clock an access asked Stella to draw to while drawing was deferred.
    pending_clock: i32,

    /// Whether frames starting from now are drawn (see [`Tia::set_drawing`]).
    draw_next: bool,
    /// Whether the frame being emulated is drawn; latched when it starts.
    drawing: bool,
    /// Which of the two buffers `current` is (they swap at every frame).
    current_id: usize,
    /// How far into `current` this frame has written (pixels and HMOVE blanks).
    written_end: usize,
    /// Frames emulated without drawing, per buffer, that the buffer still depends on.
    undrawn: [Vec<Undrawn>; 2],
    /// Records of undrawn frames no longer needed, kept so that recording allocates nothing
    /// once warmed up. Not part of the state.
    spare: Vec<Undrawn>,
    /// A buffer for drawing undrawn frames beside the current one. Not part of the state.
    scratch: Vec<u8>,
}

impl Tia {
    pub fn new(geometry: Geometry, allow_hmove_blanks: bool) -> Self {
        let mut t = Tia::bare(geometry, allow_hmove_blanks);
        // Everything undrawn frames need is allocated now, so that emulating never allocates.
        t.undrawn = [Vec::with_capacity(RECORDS), Vec::with_capacity(RECORDS)];
        t.spare = (0..RECORDS)
            .map(|_| Undrawn {
                start: Box::new(Tia::bare(geometry, allow_hmove_blanks)),
                log: Vec::with_capacity(EVENTS_PER_RECORD),
                written_end: 0,
                ended: false,
            })
            .collect();
        t.scratch = vec![0; BUFFER_LEN];
        t
    }

    /// A TIA with its frame buffers but without the records of undrawn frames.
    fn bare(geometry: Geometry, allow_hmove_blanks: bool) -> Self {
        let mut t = Tia {
            geometry,
            allow_hmove_blanks,
            pal: false,
            current: vec![0; BUFFER_LEN],
            previous: vec![0; BUFFER_LEN],
            frame_pos: 0,
            frame_greyed: false,
            partial_frame: false,
            frame_counter: 0,
            clock_when_frame_started: 0,
            clock_start_display: 0,
            clock_stop_display: 0,
            clock_at_last_update: 0,
            clocks_to_end_of_scanline: CLOCKS_PER_LINE,
            scanline_count_for_last_frame: 0,
            current_scanline: 0,
            vsync_finish_clock: 0x7fff_ffff,
            max_scanlines: 290,
            enabled_objects: 0,
            vsync: 0,
            vblank: 0,
            nusiz0: 0,
            nusiz1: 0,
            playfield_priority_and_score: 0,
            colors: [0; 4],
            ctrlpf: 0,
            refp0: false,
            refp1: false,
            pf: 0,
            grp0: 0,
            grp1: 0,
            dgrp0: 0,
            dgrp1: 0,
            enam0: false,
            enam1: false,
            enabl: false,
            denabl: false,
            hmp0: 0,
            hmp1: 0,
            hmm0: 0,
            hmm1: 0,
            hmbl: 0,
            vdelp0: false,
            vdelp1: false,
            vdelbl: false,
            resmp0: false,
            resmp1: false,
            collision: 0,
            posp0: 0,
            posp1: 0,
            posm0: 0,
            posm1: 0,
            posbl: 0,
            current_grp0: 0,
            current_grp1: 0,
            bl_mask: 0,
            m0_mask: 0,
            m1_mask: 0,
            p0_mask: 0,
            p1_mask: 0,
            pf_reflect: 0,
            last_hmove_clock: 0,
            hmove_blank_enabled: false,
            m0_cosmic_ark_motion: false,
            m0_cosmic_ark_counter: 0,
            dump_enabled: false,
            dump_disabled_cycle: 0,
            object_columns: ObjectColumns::empty(),
            groups: (u32::MAX, 0),
            pens: (
                u64::MAX,
                [Pens::new([0; 4], 0, false, false), Pens::new([0; 4], 1, false, false)],
            ),
            pending_clock: i32::MIN,
            draw_next: true,
            drawing: true,
            current_id: 0,
            written_end: 0,
            undrawn: [Vec::new(), Vec::new()],
            spare: Vec::new(),
            scratch: Vec::new(),
        };
        t.reset(0, false);
        t
    }

    /// The finished frame: `height` rows of 160 palette indices (colour register values).
    pub fn screen(&self) -> &[u8] {
        &self.current[..(self.geometry.height as usize * 160).min(BUFFER_LEN)]
    }

    pub fn geometry(&self) -> Geometry {
        self.geometry
    }

    /// Changes the display window; it takes effect at the next reset, as in Stella.
    pub fn set_geometry(&mut self, geometry: Geometry) {
        self.geometry = geometry;
    }

    pub fn frame_counter(&self) -> u32 {
        self.frame_counter
    }

    /// Scanlines of the last complete frame.
    pub fn scanlines_last_frame(&self) -> u32 {
        self.scanline_count_for_last_frame
    }

    /// Console reset. `cycles` is the system clock; `pal` chooses 342 lines instead of 290.
    pub fn reset(&mut self, cycles: u32, pal: bool) {
        self.enabled_objects = 0;
        self.vsync = 0;
        self.vblank = 0;
        self.nusiz0 = 0;
        self.nusiz1 = 0;
        self.colors = [0; 4];
        self.playfield_priority_and_score = 0;
        self.ctrlpf = 0;
        self.refp0 = false;
        self.refp1 = false;
        self.pf = 0;
        self.grp0 = 0;
        self.grp1 = 0;
        self.dgrp0 = 0;
        self.dgrp1 = 0;
        self.enam0 = false;
        self.enam1 = false;
        self.enabl = false;
        self.denabl = false;
        self.hmp0 = 0;
        self.hmp1 = 0;
        self.hmm0 = 0;
        self.hmm1 = 0;
        self.hmbl = 0;
        self.vdelp0 = false;
        self.vdelp1 = false;
        self.vdelbl = false;
        self.resmp0 = false;
        self.resmp1 = false;
        self.collision = 0;
        self.posp0 = 0;
        self.posp1 = 0;
        self.posm0 = 0;
        self.posm1 = 0;
        self.posbl = 0;
        self.current_grp0 = 0;
        self.current_grp1 = 0;
        // Stella points every mask at column 0 of the first row, not at a position.
        self.bl_mask = Tables::ball_row(0);
        self.m0_mask = Tables::missile_row(0, 0);
        self.m1_mask = Tables::missile_row(0, 0);
        self.p0_mask = Tables::player_row(0, 0);
        self.p1_mask = Tables::player_row(0, 0);
        self.pf_reflect = 0;
        self.last_hmove_clock = 0;
        self.hmove_blank_enabled = false;
        self.m0_cosmic_ark_motion = false;
        self.m0_cosmic_ark_counter = 0;
        self.dump_enabled = false;
        self.dump_disabled_cycle = 0;
        self.pal = pal;
        self.max_scanlines = if pal { 342 } else { 290 };
        self.frame_reset(cycles);
    }

    fn frame_reset(&mut self, cycles: u32) {
        self.current.fill(0);
        self.previous.fill(0);
        for id in 0..2 {
            let frames = std::mem::take(&mut self.undrawn[id]);
            self.recycle(id, frames);
        }
        self.written_end = 0;
        self.frame_pos = 0;
        let start_offset = 228 * self.geometry.ystart as i32;
        let stop_offset = start_offset + 228 * self.geometry.height as i32;
        self.clock_when_frame_started = cycles.wrapping_mul(3) as i32;
        self.clock_start_display = self.clock_when_frame_started + start_offset;
        self.clock_stop_display = self.clock_when_frame_started + stop_offset;
        self.clock_at_last_update = self.clock_when_frame_started;
        self.clocks_to_end_of_scanline = CLOCKS_PER_LINE;
        self.pending_clock = i32::MIN;
        self.vsync_finish_clock = 0x7fff_ffff;
        self.scanline_count_for_last_frame = 0;
        self.current_scanline = 0;
    }

    /// The system clock is about to be rewound by `cycles`.
    pub fn system_cycles_reset(&mut self, cycles: u32) {
        self.dump_disabled_cycle = self.dump_disabled_cycle.wrapping_sub(cycles as i32);
        let clocks = cycles.wrapping_mul(3) as i32;
        self.clock_when_frame_started = self.clock_when_frame_started.wrapping_sub(clocks);
        self.clock_start_display = self.clock_start_display.wrapping_sub(clocks);
        self.clock_stop_display = self.clock_stop_display.wrapping_sub(clocks);
        self.clock_at_last_update = self.clock_at_last_update.wrapping_sub(clocks);
        self.vsync_finish_clock = self.vsync_finish_clock.wrapping_sub(clocks);
        self.last_hmove_clock = self.last_hmove_clock.wrapping_sub(clocks);
    }

    /// Colour clocks since the frame started, for `cycles` of system clock.
    fn frame_clocks(&self, cycles: u32) -> u32 {
        cycles.wrapping_mul(3).wrapping_sub(self.clock_when_frame_started as u32)
    }

    /// Start of `TIA::update`: if the last frame finished, begin a new one. Returns the clock
    /// offset within the line that the console must apply after rewinding the system clock.
    pub fn needs_new_frame(&self) -> bool {
        !self.partial_frame
    }

    /// Colour clocks into the current line, which a new frame keeps (`startFrame`).
    pub fn clocks_into_line(&self, cycles: u32) -> u32 {
        self.frame_clocks(cycles) % 228
    }

    /// `startFrame`, after the console rewound the system clock to 0.
    pub fn start_frame(&mut self, clocks_into_line: u32) {
        std::mem::swap(&mut self.current, &mut self.previous);
        self.current_id ^= 1;
        self.written_end = 0;
        self.clock_when_frame_started = -(clocks_into_line as i32);
        let start_offset = 228 * self.geometry.ystart as i32;
        let stop_offset = start_offset + 228 * self.geometry.height as i32;
        self.clock_start_display = self.clock_when_frame_started + start_offset;
        self.clock_stop_display = self.clock_when_frame_started + stop_offset;
        self.clock_at_last_update = self.clock_start_display;
        self.clocks_to_end_of_scanline = CLOCKS_PER_LINE;
        self.frame_pos = 0;
        self.pending_clock = i32::MIN;
        if self.pal {
            let odd = self.scanline_count_for_last_frame & 1 != 0;
            for c in self.colors.iter_mut() {
                if odd {
                    *c |= 0x01;
                } else {
                    *c &= 0xfe;
                }
            }
        }
        self.frame_greyed = false;
        self.drawing = self.draw_next;
        if !self.drawing {
            let mut record = self.spare.pop().unwrap_or_else(|| Undrawn {
                start: Box::new(Tia::bare(self.geometry, self.allow_hmove_blanks)),
                log: Vec::with_capacity(EVENTS_PER_RECORD),
                written_end: 0,
                ended: false,
            });
            self.copy_registers_into(&mut record.start);
            record.log.clear();
            record.written_end = 0;
            record.ended = false;
            self.undrawn[self.current_id].push(record);
        }
    }

    /// Start of one `TIA::update` call (a run of the CPU towards the end of the frame).
    pub fn begin_update(&mut self) {
        if !self.drawing {
            self.record(Event::Begin);
        }
        self.partial_frame = true;
    }

    /// The end of `TIA::update`, once the CPU has run.
    pub fn finish_update(&mut self, cycles: u32) {
        if !self.drawing {
            self.record(Event::Finish { cycles });
        }
        self.current_scanline = self.frame_clocks(cycles) / 228;
        if self.partial_frame {
            // The grey-out applies to what Stella had drawn by now: catch up first.
            self.update_frame(self.pending_clock);
            if !self.frame_greyed && self.drawing {
                // Greying transforms what is on screen, so that must be exact first.
                self.resolve(self.written_end);
                self.grey_out_frame(cycles);
            }
            self.frame_greyed = true;
        } else {
            self.scanline_count_for_last_frame = self.current_scanline;
            self.frame_counter = self.frame_counter.wrapping_add(1);
            self.frame_greyed = false;
            self.end_of_frame();
        }
    }

    /// Lines emulated so far in this frame.
    pub fn scanlines(&self, cycles: u32) -> u32 {
        self.frame_clocks(cycles) / 228
    }
}

crate::persist_fields!(Geometry { ystart, height });

impl crate::state::Blank for Tia {
    fn blank() -> Self {
        Tia::bare(Geometry::default(), true)
    }
}

crate::persist_fields!(Tia {
    geometry,
    allow_hmove_blanks,
    pal,
    current,
    previous,
    frame_pos,
    frame_greyed,
    partial_frame,
    frame_counter,
    clock_when_frame_started,
    clock_start_display,
    clock_stop_display,
    clock_at_last_update,
    clocks_to_end_of_scanline,
    scanline_count_for_last_frame,
    current_scanline,
    vsync_finish_clock,
    max_scanlines,
    enabled_objects,
    vsync,
    vblank,
    nusiz0,
    nusiz1,
    playfield_priority_and_score,
    colors,
    ctrlpf,
    refp0,
    refp1,
    pf,
    grp0,
    grp1,
    dgrp0,
    dgrp1,
    enam0,
    enam1,
    enabl,
    denabl,
    hmp0,
    hmp1,
    hmm0,
    hmm1,
    hmbl,
    vdelp0,
    vdelp1,
    vdelbl,
    resmp0,
    resmp1,
    collision,
    posp0,
    posp1,
    posm0,
    posm1,
    posbl,
    current_grp0,
    current_grp1,
    bl_mask,
    m0_mask,
    m1_mask,
    p0_mask,
    p1_mask,
    pf_reflect,
    last_hmove_clock,
    hmove_blank_enabled,
    m0_cosmic_ark_motion,
    m0_cosmic_ark_counter,
    dump_enabled,
    dump_disabled_cycle,
    pending_clock,
    draw_next,
    drawing,
    current_id,
    written_end,
    undrawn,
});
