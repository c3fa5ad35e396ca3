//! An Atari 2600 emulator that reproduces ALE 0.12.1's Stella core frame for frame.
//!
//! The Arcade Learning Environment runs a 2007-era Stella with a low-compatibility CPU core.
//! Agents trained on ALE learned *that* machine, quirks included, so this crate emulates that
//! machine rather than the real hardware: one module per chip, the bus as the only coupling.
//!
//! - [`cpu`]: the 6507 as Stella's `M6502Low` runs it;
//! - [`riot`]: the 6532 RAM/timer/I/O chip;
//! - [`tia`]: the video chip, with Stella's lazy renderer;
//! - [`cart`]: cartridges and bank switching;
//! - [`bus`]: address decoding and the clock;
//! - [`console`]: power-on, reset and frame stepping;
//! - [`input`], [`properties`], [`palette`], [`random`]: controllers, per-game properties,
//!   colours and Stella's RNG;
//! - [`state`]: the machine state as bytes, for save states and exact resumption.

pub mod bus;
pub mod cart;
pub mod console;
pub mod cpu;
pub mod input;
pub mod palette;
mod palette_table;
pub mod properties;
mod properties_table;
pub mod random;
pub mod riot;
pub mod state;
pub mod tia;

pub use cart::{CartError, CartKind};
pub use console::Console;
pub use input::{Controller, Input};
pub use palette::Palette;
pub use properties::Properties;
pub use random::Mt19937;

/// Width of the screen in pixels.
pub const SCREEN_WIDTH: usize = 160;
