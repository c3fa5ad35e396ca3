//! PNG line charts for training curves, drawn in pure Rust with an embedded bitmap font.
//!
//! The trainer's `plot` command turns logged episode returns into figures like those of
//! DQN reports: one curve per game or seed, the mean of several seeds with a shaded
//! spread, averaged per block of steps. Everything needed is here, so a figure looks the
//! same on every machine: a raster with anti-aliased lines, a 5x9 pixel font made for this
//! crate ([`font`]), "nice" axis ticks, and a small PNG encoder (zlib by miniz_oxide).
//!
//! ```no_run
//! use plot::{stats, Chart, Series};
//! let episodes = vec![(1_000.0, 1.0), (12_000.0, 3.0), (25_000.0, 8.0)];
//! let curve = stats::bucket_mean(&episodes, 10_000.0);
//! Chart::new("Breakout")
//!     .x_label("environment steps")
//!     .y_label("episode return")
//!     .series(Series::line("DQN", curve))
//!     .render(1000, 600)
//!     .save_png("breakout.png")?;
//! # Ok::<(), plot::PlotError>(())
//! ```

mod chart;
mod error;
pub mod font;
mod image;
mod png;
pub mod stats;
pub mod ticks;

#[cfg(test)]
mod tests;

pub use chart::{check_size, Chart, Series, MAX_SIZE, MIN_SIZE, PALETTE};
pub use error::PlotError;
pub use image::{Image, Rgb};
pub use stats::{Aggregate, Spread};
