//! Benchmark statistics over seeds and games, as Agarwal et al. (2021), "Deep Reinforcement
//! Learning at the Edge of the Statistical Precipice", recommend reporting them and their
//! library rliable computes them.
//!
//! - [`reference`]: the random and human scores of the Atari-57 games, for human-normalised
//!   scores.
//! - [`aggregate`]: median, mean, interquartile mean (IQM) and optimality gap.
//! - [`bootstrap`]: stratified bootstrap confidence intervals (runs resampled within games).
//! - [`profile`]: performance profiles (the fraction of runs above each score).
//! - [`summary`]: all of it for a set of run directories (`atari-dqn summarize`), written as
//!   Markdown, CSV, JSON and PNG figures.
//!
//! ```
//! use stats::aggregate::{Metric, Scores};
//! use stats::bootstrap::Bootstrap;
//! let scores = Scores { games: vec![vec![0.1, 0.4, 0.3], vec![1.5, 0.9, 1.1]] };
//! let iqm = Metric::Iqm.of(&scores);
//! let ci = Bootstrap::new(0).intervals(&scores, |s| vec![Metric::Iqm.of(s)]);
//! assert!(ci[0].0 <= iqm && iqm <= ci[0].1);
//! ```

pub mod aggregate;
pub mod bootstrap;
pub mod profile;
pub mod reference;
pub mod summary;

pub use summary::{Summary, SummaryError, SummaryOptions};
