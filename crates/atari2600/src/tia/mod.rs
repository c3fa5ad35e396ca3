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

pub mod tables;

use tables::{
    tables, Columns, Tables, BL_BIT, COLLISION_PAIRS, COMPLETE_MOTION, M0_BIT, M1_BIT, P0_BIT,
    P1_BIT, PF_BIT, POKE_DELAY,
};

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

/// A frame emulated without drawing it: enough to draw it later, exactly, if a later frame
/// turns out to leave some of its pixels on screen.
#[derive(Debug, Clone)]
struct Undrawn {
    /// The TIA as the frame started (without frame buffers).
    start: Box<Tia>,
    /// Every TIA access of the frame, in order.
    log: Vec<Event>,
    /// How far into the buffer the frame wrote; known once it ended.
    written_end: usize,
    ended: bool,
}

/// A TIA access, as recorded for an undrawn frame.
#[derive(Debug, Clone, Copy)]
enum Event {
    Begin,
    Peek { addr: u16, cycles: u32 },
    Poke { addr: u16, value: u8, cycles: u32, last_access_was_read: bool },
    Finish { cycles: u32 },
}

/// Undrawn frames kept per buffer before the oldest is drawn anyway.
const MAX_UNDRAWN: usize = 4;

/// Records kept ready for undrawn frames: at most `MAX_UNDRAWN` stay per buffer between
/// frames, plus the one a frame end is about to trim.
const RECORDS: usize = 2 * (MAX_UNDRAWN + 1);

/// TIA accesses a record has room for before it grows (a busy frame makes a few thousand).
const EVENTS_PER_RECORD: usize = 4096;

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

    /// Keeps the records of undrawn frames no longer needed for reuse, and hands the emptied
    /// list (with its capacity) back to buffer `id`, whose list it was taken from.
    fn recycle(&mut self, id: usize, mut frames: Vec<Undrawn>) {
        self.spare.append(&mut frames);
        debug_assert!(self.undrawn[id].is_empty());
        self.undrawn[id] = frames;
    }

    /// Whether the frames that start from now on are drawn. A frame that is not drawn is still
    /// emulated exactly (collisions included) but its pixels are not computed: callers that
    /// will not look at a frame's screen (frame skipping) save most of the TIA's work. The
    /// screen stays exact: when a later frame leaves pixels of an undrawn one on screen (a
    /// frame that ends early), that frame is drawn then from its recorded TIA accesses.
    pub fn set_drawing(&mut self, draw: bool) {
        self.draw_next = draw;
    }

    /// Whether the frame last emulated was drawn, so that [`Tia::screen`] shows it.
    pub fn frame_drawn(&self) -> bool {
        self.drawing
    }

    /// Copies the TIA into `dst` without its frame buffers, undrawn frames or spares: the
    /// registers and clocks a replay starts from. Allocates nothing (the vectors left out are
    /// empty in the copy).
    fn copy_registers_into(&mut self, dst: &mut Tia) {
        let current = std::mem::take(&mut self.current);
        let previous = std::mem::take(&mut self.previous);
        let undrawn = std::mem::take(&mut self.undrawn);
        let spare = std::mem::take(&mut self.spare);
        let scratch = std::mem::take(&mut self.scratch);
        dst.clone_from(self);
        self.current = current;
        self.previous = previous;
        self.undrawn = undrawn;
        self.spare = spare;
        self.scratch = scratch;
    }

    fn record(&mut self, event: Event) {
        if let Some(u) = self.undrawn[self.current_id].last_mut() {
            u.log.push(event);
        }
    }

    /// Replays an undrawn frame onto `buf`, drawing it.
    fn replay(frame: &Undrawn, buf: &mut Vec<u8>) {
        // The clone allocates nothing: the start state's vectors are all empty. A frame's
        // accesses only draw into `current` (buffers swap at frame starts, which the log of
        // one frame does not contain), so `previous` can stay empty.
        let mut tia = (*frame.start).clone();
        tia.current = std::mem::take(buf);
        tia.drawing = true;
        let input = Input::default();
        for &event in &frame.log {
            match event {
                Event::Begin => tia.begin_update(),
                Event::Peek { addr, cycles } => {
                    tia.peek(addr, cycles, 0, &input);
                }
                Event::Poke { addr, value, cycles, last_access_was_read } => {
                    tia.poke(addr, value, cycles, last_access_was_read);
                }
                Event::Finish { cycles } => tia.finish_update(cycles),
            }
        }
        *buf = std::mem::take(&mut tia.current);
    }

    /// Makes the current buffer exact beyond `keep` (what the current, drawn, frame wrote) by
    /// drawing the undrawn frames it still depends on.
    fn resolve(&mut self, keep: usize) {
        let frames = std::mem::take(&mut self.undrawn[self.current_id]);
        let full = self.full_len();
        if !frames.is_empty() && keep < full {
            let mut scratch = std::mem::take(&mut self.scratch);
            scratch.clear();
            scratch.extend_from_slice(&self.current);
            for f in &frames {
                Self::replay(f, &mut scratch);
            }
            self.current[keep..full].copy_from_slice(&scratch[keep..full]);
            self.scratch = scratch;
        }
        self.recycle(self.current_id, frames);
    }

    /// Bytes of the buffer that make up the screen.
    fn full_len(&self) -> usize {
        (self.geometry.height as usize * 160).min(BUFFER_LEN)
    }

    /// The screen of the last frame, exact even if that frame was not drawn: then the frames
    /// the buffer depends on are drawn into it now, for good (as if they had been drawn as
    /// they ran). A frame still running stays recorded, so that the rest of it can be drawn
    /// later; replaying it again redraws the same pixels.
    pub fn screen_exact(&mut self) -> &[u8] {
        if !self.drawing {
            let mut frames = std::mem::take(&mut self.undrawn[self.current_id]);
            let mut buf = std::mem::take(&mut self.current);
            for f in &frames {
                Self::replay(f, &mut buf);
            }
            self.current = buf;
            let running = match frames.last() {
                Some(f) if !f.ended => frames.pop(),
                _ => None,
            };
            self.recycle(self.current_id, frames);
            if let Some(f) = running {
                self.undrawn[self.current_id].push(f);
            }
        }
        self.screen()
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

    /// Bookkeeping of undrawn frames when a frame ends.
    fn end_of_frame(&mut self) {
        if self.drawing {
            self.resolve(self.written_end);
            return;
        }
        let written_end = self.written_end;
        let frames = &mut self.undrawn[self.current_id];
        if let Some(last) = frames.last_mut() {
            last.written_end = written_end;
            last.ended = true;
        }
        // An earlier undrawn frame is irrelevant once a later one overwrote all it wrote.
        let mut i = 0;
        while i + 1 < frames.len() {
            if frames[i].ended && frames[i].written_end <= written_end {
                self.spare.push(frames.remove(i));
            } else {
                i += 1;
            }
        }
        if frames.len() > MAX_UNDRAWN {
            // The buffer is exact as of before the oldest: draw that one into it for good.
            let oldest = frames.remove(0);
            Self::replay(&oldest, &mut self.current);
            self.spare.push(oldest);
        }
    }

    /// Lines emulated so far in this frame.
    pub fn scanlines(&self, cycles: u32) -> u32 {
        self.frame_clocks(cycles) / 228
    }

    fn grey_out_frame(&mut self, cycles: u32) {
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

    // ---------------------------------------------------------------- rendering

    /// Brings the frame buffer up to colour clock `clock` (Stella's `updateFrame`).
    fn update_frame(&mut self, mut clock: i32) {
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
    fn defer(&mut self, clock: i32) {
        self.pending_clock = self.pending_clock.max(clock);
    }

    /// What Stella recomputes when the beam wraps to a new line.
    fn start_scanline(&mut self) {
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
    fn render(&mut self, count: usize, hpos: usize) {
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
            self.update_object_columns(objects);
            let groups = self.playfield_groups();
            self.collision |= collisions(&self.object_columns, groups, from, to);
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
        for (half, pens) in self.pens.1.iter().enumerate() {
            let (lo, hi) = (from.max(80 * half), to.min(80 * half + 80));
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
    fn playfield_groups(&mut self) -> u64 {
        let key = self.pf | (self.pf_reflect as u32) << 20;
        if self.groups.0 != key {
            self.groups = (key, playfield_groups(self.pf, self.pf_reflect != 0));
        }
        self.groups.1
    }

    /// Brings `pens` up to date with the colours and the encoder's mode.
    fn update_pens(&mut self, priority: bool, score: bool) {
        let key =
            u32::from_le_bytes(self.colors) as u64 | (priority as u64) << 32 | (score as u64) << 33;
        if self.pens.0 != key {
            let pens = |half| Pens::new(self.colors, half, priority, score);
            self.pens = (key, [pens(0), pens(1)]);
        }
    }

    /// Brings `object_columns` up to date with the movable objects' registers.
    fn update_object_columns(&mut self, objects: u8) {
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

    // ---------------------------------------------------------------- bus access

    /// A read of a TIA register. `noise` is the data bus left by the previous access: the
    /// bits the TIA does not drive.
    pub fn peek(&mut self, addr: u16, cycles: u32, noise: u8, input: &Input) -> u8 {
        if !self.drawing {
            self.record(Event::Peek { addr, cycles });
        }
        let clock = cycles.wrapping_mul(3) as i32;
        if addr & 0x0f < 0x08 {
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
            0x00 => bits(0x0001, 0x0002) | noise,
            0x01 => bits(0x0004, 0x0008) | noise,
            0x02 => bits(0x0010, 0x0020) | noise,
            0x03 => bits(0x0040, 0x0080) | noise,
            0x04 => bits(0x0100, 0x0200) | noise,
            0x05 => bits(0x0400, 0x0800) | noise,
            0x06 => bits(0x1000, 0) | noise,
            0x07 => bits(0x2000, 0x4000) | noise,
            0x08 => self.paddle(input.analog(0, true), cycles) | noise,
            0x09 => self.paddle(input.analog(0, false), cycles) | noise,
            0x0a => self.paddle(input.analog(1, true), cycles) | noise,
            0x0b => self.paddle(input.analog(1, false), cycles) | noise,
            0x0c => (if input.pin_six(0) { 0x80 } else { 0 }) | noise,
            0x0d => (if input.pin_six(1) { 0x80 } else { 0 }) | noise,
            _ => noise,
        }
    }

    /// A paddle's capacitor: it reads high once enough time passed since the dump (VBLANK bit
    /// 7) was released, proportionally to the resistance.
    fn paddle(&self, resistance: i32, cycles: u32) -> u8 {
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
    pub fn poke(
        &mut self,
        addr: u16,
        value: u8,
        cycles: u32,
        last_access_was_read: bool,
    ) -> PokeEffect {
        if !self.drawing {
            self.record(Event::Poke { addr, value, cycles, last_access_was_read });
        }
        let addr = (addr & 0x3f) as usize;
        let clock = cycles.wrapping_mul(3) as i32;
        let mut delay = POKE_DELAY[addr] as i32;
        if delay == -1 {
            const D: [i32; 4] = [4, 5, 2, 3];
            let x = clock.wrapping_sub(self.clock_when_frame_started).rem_euclid(228);
            delay = D[((x / 3) & 3) as usize];
        }
        let target = clock.wrapping_add(delay);
        if self.changes_picture(addr, value) {
            self.update_frame(target);
        } else {
            self.defer(target);
        }

        let mut effect = PokeEffect::default();
        // `(clock - frame start) / 228 > max_scanlines`, without the division.
        if clock.wrapping_sub(self.clock_when_frame_started) >= (self.max_scanlines + 1) * 228 {
            effect.stop = true;
            self.partial_frame = false;
            self.update_frame(target);
        }

        // The beam position, for the registers whose effect depends on it. Never negative in a
        // real frame; rem_euclid keeps a runaway frame (clock wrapped) in range.
        let hpos = || clock.wrapping_sub(self.clock_when_frame_started).rem_euclid(228);
        match addr {
            0x00 => {
                self.vsync = value;
                if self.vsync & 0x02 != 0 {
                    self.vsync_finish_clock = clock.wrapping_add(228);
                } else if clock >= self.vsync_finish_clock {
                    self.vsync_finish_clock = 0x7fff_ffff;
                    effect.stop = true;
                    self.partial_frame = false;
                }
            }
            0x01 => {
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
            0x02 if last_access_was_read => {
                let since = cycles.wrapping_sub((self.clock_when_frame_started / 3) as u32);
                let to_end = 76 - (since % 76);
                if to_end < 76 {
                    effect.extra_cycles = to_end;
                }
            }
            0x03 => {}
            0x04 => {
                self.nusiz0 = value;
                self.p0_mask = player_mask(0, self.nusiz0, self.posp0);
                self.m0_mask = missile_mask(self.nusiz0, self.posm0);
            }
            0x05 => {
                self.nusiz1 = value;
                self.p1_mask = player_mask(0, self.nusiz1, self.posp1);
                self.m1_mask = missile_mask(self.nusiz1, self.posm1);
            }
            0x06..=0x09 => self.colors[color_slot(addr)] = self.color(value),
            0x0a => {
                self.ctrlpf = value;
                self.playfield_priority_and_score = (self.ctrlpf & 0x06) << 5;
                if hpos() < HBLANK + 79 {
                    self.pf_reflect = (self.ctrlpf & 0x01) as usize;
                }
                self.bl_mask = ball_mask(self.ctrlpf, self.posbl);
            }
            0x0b if (value & 0x08 != 0) != self.refp0 => {
                self.refp0 = value & 0x08 != 0;
                self.current_grp0 = tables().reflect[self.current_grp0 as usize];
            }
            0x0c if (value & 0x08 != 0) != self.refp1 => {
                self.refp1 = value & 0x08 != 0;
                self.current_grp1 = tables().reflect[self.current_grp1 as usize];
            }
            0x0d..=0x0f => {
                self.pf = self.pf_after(addr, value);
                self.set_enabled(PF_BIT, self.pf != 0);
            }
            0x10 => {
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
            0x11 => {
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
            0x12 => {
                let h = hpos();
                self.posm0 = if h < HBLANK { 2 } else { ((h - HBLANK) + 4) % 160 } as i16;
                if clock.wrapping_sub(self.last_hmove_clock) == 20 * 3 && h == 69 {
                    self.posm0 = 8;
                }
                self.m0_mask = missile_mask(self.nusiz0, self.posm0);
            }
            0x13 => {
                let h = hpos();
                self.posm1 = if h < HBLANK { 2 } else { ((h - HBLANK) + 4) % 160 } as i16;
                if clock.wrapping_sub(self.last_hmove_clock) == 3 * 3 && h == 18 {
                    self.posm1 = 3;
                }
                self.m1_mask = missile_mask(self.nusiz1, self.posm1);
            }
            0x14 => {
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
            0x15..=0x1a => {} // audio: not part of what ALE observes here
            0x1b => {
                self.grp0 = value;
                self.dgrp1 = self.grp1;
                self.update_players();
            }
            0x1c => {
                self.grp1 = value;
                self.dgrp0 = self.grp0;
                self.denabl = self.enabl;
                self.update_players();
                self.update_ball_enabled();
            }
            0x1d => {
                self.enam0 = value & 0x02 != 0;
                self.set_enabled(M0_BIT, self.enam0 && !self.resmp0);
            }
            0x1e => {
                self.enam1 = value & 0x02 != 0;
                self.set_enabled(M1_BIT, self.enam1 && !self.resmp1);
            }
            0x1f => {
                self.enabl = value & 0x02 != 0;
                self.update_ball_enabled();
            }
            0x20 => self.hmp0 = value >> 4,
            0x21 => self.hmp1 = value >> 4,
            0x22 => {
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
            0x23 => self.hmm1 = value >> 4,
            0x24 => self.hmbl = value >> 4,
            0x25 => {
                self.vdelp0 = value & 0x01 != 0;
                self.update_players();
            }
            0x26 => {
                self.vdelp1 = value & 0x01 != 0;
                self.update_players();
            }
            0x27 => {
                self.vdelbl = value & 0x01 != 0;
                self.update_ball_enabled();
            }
            0x28 => {
                if self.resmp0 && value & 0x02 == 0 {
                    self.posm0 = (self.posp0 + missile_middle(self.nusiz0)) % 160;
                    self.m0_mask = missile_mask(self.nusiz0, self.posm0);
                }
                self.resmp0 = value & 0x02 != 0;
                self.set_enabled(M0_BIT, self.enam0 && !self.resmp0);
            }
            0x29 => {
                if self.resmp1 && value & 0x02 == 0 {
                    self.posm1 = (self.posp1 + missile_middle(self.nusiz1)) % 160;
                    self.m1_mask = missile_mask(self.nusiz1, self.posm1);
                }
                self.resmp1 = value & 0x02 != 0;
                self.set_enabled(M1_BIT, self.enam1 && !self.resmp1);
            }
            0x2a => {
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
            0x2b => {
                self.hmp0 = 0;
                self.hmp1 = 0;
                self.hmm0 = 0;
                self.hmm1 = 0;
                self.hmbl = 0;
            }
            0x2c => self.collision = 0,
            _ => {}
        }
        effect
    }

    fn set_enabled(&mut self, bit: u8, on: bool) {
        if on {
            self.enabled_objects |= bit;
        } else {
            self.enabled_objects &= !bit;
        }
    }

    fn update_ball_enabled(&mut self) {
        let on = if self.vdelbl { self.denabl } else { self.enabl };
        self.set_enabled(BL_BIT, on);
    }

    /// Recomputes the displayed player graphics from GRPx, the delayed copies, VDELPx and REFPx.
    fn update_players(&mut self) {
        let reflect = &tables().reflect;
        let g0 = if self.vdelp0 { self.dgrp0 } else { self.grp0 };
        self.current_grp0 = if self.refp0 { reflect[g0 as usize] } else { g0 };
        let g1 = if self.vdelp1 { self.dgrp1 } else { self.grp1 };
        self.current_grp1 = if self.refp1 { reflect[g1 as usize] } else { g1 };
        self.set_enabled(P0_BIT, self.current_grp0 != 0);
        self.set_enabled(P1_BIT, self.current_grp1 != 0);
    }

    /// The colour register value written by `value`.
    fn color(&self, value: u8) -> u8 {
        let mut color = value & 0xfe;
        if self.pal && self.scanline_count_for_last_frame & 1 != 0 {
            color |= 0x01;
        }
        color
    }

    /// The playfield bits after writing `value` to PF0, PF1 or PF2 (`addr` 0x0d to 0x0f).
    fn pf_after(&self, addr: usize, value: u8) -> u32 {
        match addr {
            0x0d => (self.pf & 0x000f_fff0) | ((value as u32 >> 4) & 0x0f),
            0x0e => (self.pf & 0x000f_f00f) | ((value as u32) << 4),
            _ => (self.pf & 0x0000_0fff) | ((value as u32) << 12),
        }
    }

    /// Whether writing `value` to register `addr` can change pixels or collisions from now on.
    /// Games rewrite the playfield, colour, graphics and enable registers on every line, often
    /// with the values they already hold: such writes change nothing drawn, so drawing can wait
    /// (see `defer`). The other registers count as changed when written.
    fn changes_picture(&self, addr: usize, value: u8) -> bool {
        // The displayed graphics are GRPx or, with VDELPx, the delayed copy (then reflected or
        // not), and the ball ENABL or its delayed copy: one changes when the value it shows is
        // replaced by a different one.
        let (grp0, grp1) = (self.grp0, self.grp1);
        let enable = value & 0x02 != 0;
        match addr {
            0x06..=0x09 => self.colors[color_slot(addr)] != self.color(value),
            0x0d..=0x0f => self.pf_after(addr, value) != self.pf,
            // GRP0 also copies GRP1 to its delayed copy.
            0x1b => (!self.vdelp0 && value != grp0) || (self.vdelp1 && grp1 != self.dgrp1),
            // GRP1 also copies GRP0 and ENABL to their delayed copies.
            0x1c => {
                (self.vdelp0 && grp0 != self.dgrp0)
                    || (!self.vdelp1 && value != grp1)
                    || (self.vdelbl && self.enabl != self.denabl)
            }
            0x1d => !self.resmp0 && enable != self.enam0,
            0x1e => !self.resmp1 && enable != self.enam1,
            0x1f => !self.vdelbl && enable != self.enabl,
            _ => affects_picture(addr),
        }
    }
}

/// The encoder slot of colour register `addr`: COLUP0, COLUP1, COLUPF, COLUBK are slots 2, 3,
/// 1, 0.
fn color_slot(addr: usize) -> usize {
    [2, 3, 1, 0][addr - 0x06]
}

/// Whether writing TIA register `addr` can change pixels or collisions from now on. WSYNC,
/// RSYNC, the audio registers, the motion registers (which act only through HMOVE) and HMCLR do
/// not.
fn affects_picture(addr: usize) -> bool {
    !matches!(addr, 0x02 | 0x03 | 0x15..=0x1a | 0x20..=0x24 | 0x2b | 0x2d..=0x3f)
}

fn wrap160(p: i16) -> i16 {
    if p >= 160 {
        p - 160
    } else if p < 0 {
        p + 160
    } else {
        p
    }
}

/// Where RESMPx leaves a missile: the middle of its player.
fn missile_middle(nusiz: u8) -> i16 {
    match nusiz & 0x07 {
        0x05 => 8,
        0x07 => 16,
        _ => 4,
    }
}

fn player_mask(enable: usize, nusiz: u8, pos: i16) -> usize {
    Tables::player_row(enable, (nusiz & 0x07) as usize) + 160 - pos as usize
}

fn missile_mask_sized(nusiz: u8, size: u8, pos: i16) -> usize {
    Tables::missile_row((nusiz & 0x07) as usize, size as usize) + 160 - pos as usize
}

fn missile_mask(nusiz: u8, pos: i16) -> usize {
    missile_mask_sized(nusiz, (nusiz & 0x30) >> 4, pos)
}

fn ball_mask(ctrlpf: u8, pos: i16) -> usize {
    Tables::ball_row(((ctrlpf & 0x30) >> 4) as usize) + 160 - pos as usize
}

/// The columns the movable objects cover, for the registers in `key` (see
/// `Tia::update_object_columns`). A pure function of its key, so not part of the saved state.
#[derive(Debug, Clone)]
struct ObjectColumns {
    key: [u64; 2],
    /// P0, M0, P1, M1 and BL (in the order of their bits), empty when disabled.
    sets: [Columns; 5],
    /// Columns drawn in COLUP0 or COLUP1 unless something of higher priority shows: P0 or M0,
    /// and P1 or M1.
    p0_color: Columns,
    p1_color: Columns,
    /// Columns some movable object covers.
    any: Columns,
    /// Bit `w` set when some movable object covers a column of the 8-column word `w`.
    busy_words: u32,
}

impl ObjectColumns {
    /// Matches no registers.
    fn empty() -> Self {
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

/// The collision latches set by the objects of `cols` and the playfield (`groups`, see
/// `playfield_groups`) over columns `from..to`: a pair collides if both cover one column.
fn collisions(cols: &ObjectColumns, groups: u64, from: usize, to: usize) -> u16 {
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
        // Nothing collides where no column is covered twice, the usual case.
        let (mut once, mut twice) = (0, 0);
        for c in sets {
            twice |= once & c;
            once |= c;
        }
        if twice == 0 {
            continue;
        }
        for (a, b, bit) in COLLISION_PAIRS {
            if sets[a.trailing_zeros() as usize] & sets[b.trailing_zeros() as usize] != 0 {
                latched |= bit;
            }
        }
    }
    latched
}

/// Bit `i` set when byte `i` of `x` is not zero.
fn nonzero_bytes(x: u64) -> u32 {
    const LOW7: u64 = 0x7f7f_7f7f_7f7f_7f7f;
    // The top bit of each byte: set when its low seven bits or its top bit are.
    let tops = (((x & LOW7) + LOW7) | x) & !LOW7;
    // The multiplication moves the top bit of byte i to bit 56 + i, without carries.
    ((tops >> 7).wrapping_mul(0x0102_0408_1020_4080) >> 56) as u32
}

/// The playfield as 40 four-pixel groups, bit `g` set when group `g` (columns 4g..4g+3) shows
/// playfield: PF0 D4-D7, PF1 D7-D0 and PF2 D0-D7 on the left half, the same again on the right
/// half, or mirrored there when `reflect` is set. (Stella's `ourPlayfieldTable`, per group.)
#[inline(always)]
fn playfield_groups(pf: u32, reflect: bool) -> u64 {
    let pf1 = ((pf >> 4) & 0xff) as u8;
    let left = (pf & 0x0000f) as u64 | ((pf1.reverse_bits() as u64) << 4) | (pf & 0xff000) as u64;
    let right = if reflect { (left as u32).reverse_bits() as u64 >> 12 } else { left };
    left | (right << 20)
}

/// The playfield columns `64 i..64 i + 64` of `groups`, as word `i` of a 160-bit set.
fn playfield_columns(groups: u64, i: usize) -> u64 {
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

/// Each bit of the index as a byte: 0xff where set, 0 where clear.
const BYTE_MASK: [u64; 256] = {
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
struct Pens {
    bk: u64,
    /// The playfield where no object shows.
    pf: u64,
    layers: [u64; 3],
    /// 0xff for the layer the playfield joins, 0 for the others.
    pf_joins: [u8; 3],
}

impl Pens {
    fn new(colors: [u8; 4], half: usize, priority: bool, score: bool) -> Pens {
        let rep = |slot: usize| colors[slot] as u64 * 0x0101_0101_0101_0101;
        let (layers, pf_joins) = if priority {
            ([rep(3), rep(2), rep(1)], [0, 0, 0xff])
        } else if score {
            ([rep(1), rep(3), rep(2)], if half == 0 { [0, 0, 0xff] } else { [0, 0xff, 0] })
        } else {
            ([rep(1), rep(3), rep(2)], [0xff, 0, 0])
        };
        let pf = if score { rep(2 + half) } else { rep(1) };
        Pens { bk: rep(0), pf, layers, pf_joins }
    }

    /// Word `w` (columns 8w..8w+8) where only the playfield may show.
    #[inline(always)]
    fn playfield(&self, w: usize, groups: u64) -> u64 {
        const GROUP_PAIR: [u64; 4] = [0, 0x0000_0000_ffff_ffff, 0xffff_ffff_0000_0000, u64::MAX];
        let lit = GROUP_PAIR[((groups >> (2 * w)) & 3) as usize];
        self.bk ^ ((self.bk ^ self.pf) & lit)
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
fn draw_span(line: &mut [u8; 160], lo: usize, hi: usize, mut word: impl FnMut(usize) -> u64) {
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

crate::persist_fields!(Geometry { ystart, height });

impl crate::state::Blank for Tia {
    fn blank() -> Self {
        Tia::bare(Geometry::default(), true)
    }
}

impl crate::state::Blank for Undrawn {
    fn blank() -> Self {
        Undrawn {
            start: crate::state::Blank::blank(),
            log: Vec::new(),
            written_end: 0,
            ended: false,
        }
    }
}

crate::persist_fields!(Undrawn { start, log, written_end, ended });

impl crate::state::Blank for Event {
    fn blank() -> Self {
        Event::Begin
    }
}

impl crate::state::Persist for Event {
    fn save(&self, out: &mut Vec<u8>) {
        match *self {
            Event::Begin => 0u8.save(out),
            Event::Peek { addr, cycles } => {
                1u8.save(out);
                addr.save(out);
                cycles.save(out);
            }
            Event::Poke { addr, value, cycles, last_access_was_read } => {
                2u8.save(out);
                addr.save(out);
                value.save(out);
                cycles.save(out);
                last_access_was_read.save(out);
            }
            Event::Finish { cycles } => {
                3u8.save(out);
                cycles.save(out);
            }
        }
    }
    fn load(&mut self, input: &mut &[u8]) -> Result<(), crate::state::StateError> {
        let mut code = 0u8;
        code.load(input)?;
        let (mut addr, mut value, mut cycles, mut read) = (0u16, 0u8, 0u32, false);
        *self = match code {
            0 => Event::Begin,
            1 => {
                addr.load(input)?;
                cycles.load(input)?;
                Event::Peek { addr, cycles }
            }
            2 => {
                addr.load(input)?;
                value.load(input)?;
                cycles.load(input)?;
                read.load(input)?;
                Event::Poke { addr, value, cycles, last_access_was_read: read }
            }
            3 => {
                cycles.load(input)?;
                Event::Finish { cycles }
            }
            _ => return Err(crate::state::StateError::Invalid("unknown TIA event")),
        };
        Ok(())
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

#[cfg(test)]
mod tests {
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
        let mut tia = Tia::new(Geometry::default(), true);
        let mut quiet = 0;
        for step in 0..200_000u32 {
            if step % 4000 == 0 {
                tia.reset(0, false);
            }
            let r = rng.next_u32();
            let addr = 0x04 + (r % 0x2a) as u16;
            let value = [0x00, 0x01, 0x02, 0x08, 0xf0, 0xff, r as u8][(r >> 8) as usize % 7];
            let cycles = 76 * 40 + (step % 4000) * 5;
            if !tia.changes_picture(addr as usize, value) {
                quiet += 1;
                let before = picture_state(&tia);
                tia.poke(addr, value, cycles, true);
                assert_eq!(picture_state(&tia), before, "write {value:02x} to {addr:02x}");
            } else {
                tia.poke(addr, value, cycles, true);
            }
        }
        assert!(quiet > 20_000, "only {quiet} writes changed nothing");
    }
}
