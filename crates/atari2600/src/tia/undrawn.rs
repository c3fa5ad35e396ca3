//! Frames emulated without drawing them (frame skipping), and drawing them after all.
//!
//! An undrawn frame keeps the TIA as the frame started and a log of every TIA access it made.
//! When a later frame leaves some of its pixels on screen (a frame that ends early), or when
//! the caller asks for the exact screen, the frame is replayed from its log: the same accesses
//! at the same cycles draw the same pixels.

use super::*;

/// A frame emulated without drawing it: enough to draw it later, exactly, if a later frame
/// turns out to leave some of its pixels on screen.
#[derive(Debug, Clone)]
pub(super) struct Undrawn {
    /// The TIA as the frame started (without frame buffers).
    pub(super) start: Box<Tia>,
    /// Every TIA access of the frame, in order.
    pub(super) log: Vec<Event>,
    /// How far into the buffer the frame wrote; known once it ended.
    pub(super) written_end: usize,
    pub(super) ended: bool,
}
/// A TIA access, as recorded for an undrawn frame.
#[derive(Debug, Clone, Copy)]
pub(super) enum Event {
    Begin,
    Peek { addr: u16, cycles: u32 },
    Poke { addr: u16, value: u8, cycles: u32, last_access_was_read: bool },
    Finish { cycles: u32 },
}
/// Undrawn frames kept per buffer before the oldest is drawn anyway.
pub(super) const MAX_UNDRAWN: usize = 4;
/// Records kept ready for undrawn frames: at most `MAX_UNDRAWN` stay per buffer between
/// frames, plus the one a frame end is about to trim.
pub(super) const RECORDS: usize = 2 * (MAX_UNDRAWN + 1);
/// TIA accesses a record has room for before it grows (a busy frame makes a few thousand).
pub(super) const EVENTS_PER_RECORD: usize = 4096;

impl Tia {
    /// Keeps the records of undrawn frames no longer needed for reuse, and hands the emptied
    /// list (with its capacity) back to buffer `id`, whose list it was taken from.
    pub(super) fn recycle(&mut self, id: usize, mut frames: Vec<Undrawn>) {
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
    pub(super) fn copy_registers_into(&mut self, dst: &mut Tia) {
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

    pub(super) fn record(&mut self, event: Event) {
        if let Some(u) = self.undrawn[self.current_id].last_mut() {
            u.log.push(event);
        }
    }

    /// Replays an undrawn frame onto `buf`, drawing it.
    pub(super) fn replay(frame: &Undrawn, buf: &mut Vec<u8>) {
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
    pub(super) fn resolve(&mut self, keep: usize) {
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
    pub(super) fn full_len(&self) -> usize {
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

    /// Bookkeeping of undrawn frames when a frame ends.
    pub(super) fn end_of_frame(&mut self) {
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
