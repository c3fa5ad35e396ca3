//! Gymnasium's `FrameStackObservation`.

use crate::state;
use crate::{Env, EnvError, Step};
use atari2600::state::{Persist, StateError};

/// The last `stack` observations, oldest first, shape `(stack, ...)`. After a reset every
/// slot holds the reset observation (Gymnasium's default `padding_type="reset"`), so the
/// network never sees frames of the previous episode. Every observation enters the stack, so
/// drawing hints from above are dropped.
pub struct FrameStackObservation<E> {
    inner: E,
    shape: Vec<usize>,
    stack: usize,
    frame_len: usize,
    /// A ring of `stack` frames; `next` is the slot the next frame goes to (the oldest).
    ring: Vec<u8>,
    next: usize,
    out: Vec<u8>,
    fresh: bool,
}

impl<E: Env> FrameStackObservation<E> {
    pub fn new(inner: E, stack: usize) -> Result<Self, EnvError> {
        if stack == 0 {
            return Err(super::incompatible(
                "FrameStackObservation",
                "stack_size must be positive",
            ));
        }
        let frame_len = inner.obs_len();
        let mut shape = vec![stack];
        shape.extend_from_slice(inner.obs_shape());
        Ok(FrameStackObservation {
            inner,
            shape,
            stack,
            frame_len,
            ring: vec![0; stack * frame_len],
            next: 0,
            out: vec![0; stack * frame_len],
            fresh: false,
        })
    }

    fn push(&mut self) {
        let at = self.next * self.frame_len;
        self.ring[at..at + self.frame_len].copy_from_slice(self.inner.observation());
        self.next = (self.next + 1) % self.stack;
        self.fresh = false;
    }
}

impl<E: Env> Env for FrameStackObservation<E> {
    forward_to_inner!(atari, atari_mut, episode);

    fn obs_shape(&self) -> &[usize] {
        &self.shape
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<(), EnvError> {
        self.inner.reset(seed)?;
        let frame = self.inner.observation();
        for slot in self.ring.chunks_exact_mut(self.frame_len) {
            slot.copy_from_slice(frame);
        }
        self.next = 0;
        self.fresh = false;
        Ok(())
    }

    fn step(&mut self, action: usize) -> Result<Step, EnvError> {
        let step = self.inner.step(action)?;
        self.push();
        Ok(step)
    }

    fn observation(&mut self) -> &[u8] {
        if !self.fresh {
            let split = self.next * self.frame_len;
            let (newer, older) = self.ring.split_at(split);
            self.out[..older.len()].copy_from_slice(older);
            self.out[older.len()..].copy_from_slice(newer);
            self.fresh = true;
        }
        &self.out
    }

    fn save_state(&self, out: &mut Vec<u8>) {
        state::save_tag(out, "FrameStackObservation");
        state::save_bytes(out, &self.ring);
        self.next.save(out);
        self.inner.save_state(out);
    }

    fn load_state(&mut self, input: &mut &[u8]) -> Result<(), EnvError> {
        state::load_tag(input, "FrameStackObservation")?;
        state::load_bytes(input, &mut self.ring)?;
        self.next.load(input)?;
        if self.next >= self.stack {
            return Err(StateError::Invalid("frame stack position out of range").into());
        }
        self.fresh = false;
        self.inner.load_state(input)
    }
}
