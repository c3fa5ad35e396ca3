//! Gymnasium's `AtariPreprocessing` (Machado et al. 2018's protocol).

use crate::image::{map_rows, map_rows_max, max_in_place, AreaResize};
use crate::state;
use crate::{AtariEnv, Env, EnvError, Frameskip, Step};
use atari2600::state::Persist;

/// ALE's screens are 160 pixels wide.
const SCREEN_WIDTH: usize = 160;

/// The constructor arguments of `AtariPreprocessing` (without `scale_obs`, whose float
/// observations nothing here uses, and `grayscale_newaxis`, which only reshapes).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AtariPreprocessingConfig {
    /// Up to this many no-ops after each reset; 0 for none.
    pub noop_max: u32,
    pub frame_skip: u32,
    /// Gymnasium's `screen_size = (width, height)`.
    pub width: usize,
    pub height: usize,
    pub terminal_on_life_loss: bool,
    /// ALE's grayscale screen (`getScreenGrayscale`), else RGB.
    pub grayscale_obs: bool,
}

impl Default for AtariPreprocessingConfig {
    /// Gymnasium's defaults.
    fn default() -> Self {
        AtariPreprocessingConfig {
            noop_max: 30,
            frame_skip: 4,
            width: 84,
            height: 84,
            terminal_on_life_loss: false,
            grayscale_obs: true,
        }
    }
}

/// Frame skipping with max-pooling of the last two frames, no-op starts, optional life-loss
/// terminals, and the resize, reading ALE's screen directly as the Python wrapper does.
///
/// The two screen buffers persist as in Python: the pooled frame is written back into the
/// first buffer, and a step that ends before the last frames pools what the buffers held.
/// The frames it does not grab are emulated without drawing; it drops hints from above.
pub struct AtariPreprocessing<E> {
    inner: E,
    config: AtariPreprocessingConfig,
    shape: Vec<usize>,
    /// Python's `obs_buffer`: [0] the last frame (then the pooled one), [1] the one before.
    buffers: [Vec<u8>; 2],
    lives: i32,
    resize: AreaResize,
    out: Vec<u8>,
    fresh: bool,
}

impl<E: Env> AtariPreprocessing<E> {
    pub fn new(inner: E, config: AtariPreprocessingConfig) -> Result<Self, EnvError> {
        let fail = |reason: String| super::incompatible("AtariPreprocessing", reason);
        if config.frame_skip == 0 {
            return Err(fail("frame_skip must be positive".into()));
        }
        let base_skip = inner.atari().config().frameskip;
        if config.frame_skip > 1 && base_skip != Frameskip::Fixed(1) {
            return Err(fail(format!(
                "the base env already skips {base_skip} frames; build it with frameskip 1"
            )));
        }
        if config.noop_max > 0 && inner.atari().action_meanings().first() != Some(&"NOOP") {
            return Err(fail("when noop_max > 0, action 0 must be NOOP".into()));
        }
        let ale = inner.atari().ale();
        let (h, w) = (ale.screen_height(), SCREEN_WIDTH);
        let channels = if config.grayscale_obs { 1 } else { 3 };
        let resize = AreaResize::new((h, w), (config.height, config.width), channels)?;
        let mut shape = vec![config.height, config.width];
        if !config.grayscale_obs {
            shape.push(3);
        }
        Ok(AtariPreprocessing {
            inner,
            shape,
            buffers: [vec![0; h * w * channels], vec![0; h * w * channels]],
            lives: 0,
            out: vec![0; resize.dst_len()],
            resize,
            config,
            fresh: false,
        })
    }

    fn grab(atari: &mut AtariEnv, grayscale: bool, out: &mut [u8]) {
        let (screen, palette) = atari.screen_and_palette();
        if grayscale {
            map_rows(screen, out, SCREEN_WIDTH, |v| palette.gray(v));
        } else {
            palette.rgb_into(screen, out);
        }
    }

    /// `buffers[0] = max(screen, buffers[1])`: the last grab and the pooling in one pass,
    /// equal to grabbing then pooling.
    fn grab_pooled(atari: &mut AtariEnv, grayscale: bool, [last, previous]: &mut [Vec<u8>; 2]) {
        let (screen, palette) = atari.screen_and_palette();
        if grayscale {
            map_rows_max(screen, previous, last, SCREEN_WIDTH, |v| palette.gray(v));
        } else {
            let pixels = last.chunks_exact_mut(3).zip(previous.chunks_exact(3));
            for ((o, p), &v) in pixels.zip(screen.iter()) {
                let rgb = palette.rgb(v);
                for c in 0..3 {
                    o[c] = rgb[c].max(p[c]);
                }
            }
        }
    }
}

impl<E: Env> Env for AtariPreprocessing<E> {
    forward_to_inner!(atari, atari_mut, episode);

    fn obs_shape(&self) -> &[usize] {
        &self.shape
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<(), EnvError> {
        self.inner.reset(seed)?;
        let noops = if self.config.noop_max > 0 {
            self.inner.atari_mut().np_random().integers(1, self.config.noop_max as i64 + 1)?
        } else {
            0
        };
        for k in 0..noops {
            // Only the screen after the last no-op is looked at.
            if k + 1 < noops {
                self.inner.skip_drawing_next_step();
            }
            if self.inner.step(0)?.done() {
                self.inner.reset(seed)?;
            }
        }
        let atari = self.inner.atari_mut();
        self.lives = atari.ale().lives();
        Self::grab(atari, self.config.grayscale_obs, &mut self.buffers[0]);
        // The second buffer is zeroed, so pooling leaves the first unchanged.
        self.buffers[1].fill(0);
        self.fresh = false;
        Ok(())
    }

    fn step(&mut self, action: usize) -> Result<Step, EnvError> {
        let skip = self.config.frame_skip;
        let gray = self.config.grayscale_obs;
        let mut total = Step { reward: 0.0, terminated: false, truncated: false };
        let mut pooled = false;
        for t in 0..skip {
            // Only the last two frames are grabbed.
            if t + 2 < skip {
                self.inner.skip_drawing_next_step();
            }
            let step = self.inner.step(action)?;
            total.reward += step.reward;
            total.terminated = step.terminated;
            total.truncated = step.truncated;
            if self.config.terminal_on_life_loss {
                let lives = self.inner.atari().ale().lives();
                total.terminated |= lives < self.lives;
                self.lives = lives;
            }
            if total.done() {
                break;
            }
            let atari = self.inner.atari_mut();
            if t + 2 == skip {
                Self::grab(atari, gray, &mut self.buffers[1]);
            } else if t + 1 == skip {
                if skip > 1 {
                    Self::grab_pooled(atari, gray, &mut self.buffers);
                    pooled = true;
                } else {
                    Self::grab(atari, gray, &mut self.buffers[0]);
                }
            }
        }
        if skip > 1 && !pooled {
            let [last, previous] = &mut self.buffers;
            max_in_place(last, previous);
        }
        self.fresh = false;
        Ok(total)
    }

    fn observation(&mut self) -> &[u8] {
        if !self.fresh {
            self.resize.run(&self.buffers[0], &mut self.out);
            self.fresh = true;
        }
        &self.out
    }

    fn save_state(&self, out: &mut Vec<u8>) {
        state::save_tag(out, "AtariPreprocessing");
        state::save_bytes(out, &self.buffers[0]);
        state::save_bytes(out, &self.buffers[1]);
        self.lives.save(out);
        self.inner.save_state(out);
    }

    fn load_state(&mut self, input: &mut &[u8]) -> Result<(), EnvError> {
        state::load_tag(input, "AtariPreprocessing")?;
        state::load_bytes(input, &mut self.buffers[0])?;
        state::load_bytes(input, &mut self.buffers[1])?;
        self.lives.load(input)?;
        self.fresh = false;
        self.inner.load_state(input)
    }
}
