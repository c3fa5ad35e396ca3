//! SB3's `VecFrameStack` over a [`crate::VectorEnv`] with same-step autoreset: the last
//! `stack` observations of each environment along their last (channel) axis, zeros before an
//! episode's first frames, and at an episode's end the stack of its last frames as SB3's
//! `terminal_observation`.

use crate::BatchView;

/// `VecFrameStack(venv, n_stack)` with `channels_order="last"` (what it picks for SB3's
/// `(84, 84, 1)` Atari frames): `StackedObservations.reset` and `.update`, byte for byte.
pub struct VecFrameStack {
    stack: usize,
    /// Bytes of one environment's frame (a frame's last axis is its channel axis of 1).
    frame_len: usize,
    stacked: Vec<u8>,
    terminal: Vec<u8>,
    ended: Vec<bool>,
}

impl VecFrameStack {
    pub fn new(num_envs: usize, frame_len: usize, stack: usize) -> VecFrameStack {
        let len = num_envs * frame_len * stack;
        VecFrameStack {
            stack,
            frame_len,
            stacked: vec![0; len],
            terminal: vec![0; len],
            ended: vec![false; num_envs],
        }
    }

    /// Bytes of one environment's stack.
    pub fn stacked_len(&self) -> usize {
        self.frame_len * self.stack
    }

    /// `reset`: every stack zeros, with the reset frame last.
    pub fn reset(&mut self, batch: &BatchView<'_>) {
        let stack = self.stack;
        let len = self.stacked_len();
        for (i, out) in self.stacked.chunks_exact_mut(len).enumerate() {
            out.fill(0);
            for (pixel, &v) in out.chunks_exact_mut(stack).zip(batch.obs_of(i)) {
                pixel[stack - 1] = v;
            }
            self.ended[i] = false;
        }
    }

    /// `update` after a step: each stack moves by one frame and takes the step's frame; where
    /// the episode ended, its stack with the final frame becomes the terminal observation and
    /// the new episode's stack starts from zeros and its reset frame.
    pub fn update(&mut self, batch: &BatchView<'_>) {
        let stack = self.stack;
        let len = self.stacked_len();
        let stacks = self.stacked.chunks_exact_mut(len).zip(self.terminal.chunks_exact_mut(len));
        for (i, (out, terminal)) in stacks.enumerate() {
            let frame = batch.obs_of(i);
            self.ended[i] = batch.done(i);
            if let Some(last) = batch.final_obs(i) {
                for ((t, s), &v) in
                    terminal.chunks_exact_mut(stack).zip(out.chunks_exact(stack)).zip(last)
                {
                    t[..stack - 1].copy_from_slice(&s[1..]);
                    t[stack - 1] = v;
                }
                out.fill(0);
                for (pixel, &v) in out.chunks_exact_mut(stack).zip(frame) {
                    pixel[stack - 1] = v;
                }
            } else {
                for (pixel, &v) in out.chunks_exact_mut(stack).zip(frame) {
                    pixel.copy_within(1.., 0);
                    pixel[stack - 1] = v;
                }
            }
        }
    }

    /// Every environment's stack, one after another.
    pub fn stacked(&self) -> &[u8] {
        &self.stacked
    }

    /// The terminal observation of environment `i`, when its episode ended at the last step.
    pub fn terminal(&self, i: usize) -> Option<&[u8]> {
        let len = self.stacked_len();
        self.ended[i].then(|| &self.terminal[i * len..(i + 1) * len])
    }

    /// Every environment's last terminal observation, one after another (meaningful for
    /// those whose [`VecFrameStack::terminal`] is `Some`).
    pub fn terminals(&self) -> &[u8] {
        &self.terminal
    }
}
