//! A one-line progress display on standard error: steps, steps/s, ε, recent scores and the time
//! left. It draws only when standard error is a terminal, so logs and pipes stay clean.

use std::io::{IsTerminal, Write};
use std::time::{Duration, Instant};

/// What the trainer reports after each step.
#[derive(Clone, Copy, Debug)]
pub struct Status {
    pub step: u64,
    pub total: u64,
    pub epsilon: f64,
    pub games: u64,
    /// Mean raw score of the last (up to) 100 games.
    pub recent_score: Option<f64>,
}

/// Redraws at most five times a second; the rate is measured over the last redraws.
pub struct ProgressBar {
    enabled: bool,
    last_draw: Instant,
    last_step: u64,
    rate: Option<f64>,
    line: String,
}

impl ProgressBar {
    /// Draws when standard error is a terminal.
    pub fn new() -> ProgressBar {
        ProgressBar::with(std::io::stderr().is_terminal())
    }

    pub fn with(enabled: bool) -> ProgressBar {
        ProgressBar {
            enabled,
            last_draw: Instant::now(),
            last_step: 0,
            rate: None,
            line: String::new(),
        }
    }

    /// Starts measuring from `step` (a resumed run starts mid-way).
    pub fn start(&mut self, step: u64) {
        self.last_step = step;
        self.last_draw = Instant::now();
    }

    pub fn update(&mut self, s: &Status) {
        if !self.enabled {
            return;
        }
        let now = Instant::now();
        let dt = now.duration_since(self.last_draw);
        if dt < Duration::from_millis(200) && s.step < s.total {
            return;
        }
        let instant = (s.step - self.last_step.min(s.step)) as f64 / dt.as_secs_f64().max(1e-9);
        let rate = match self.rate {
            // The last draw comes early; so few steps say little about the rate.
            Some(r) if dt < Duration::from_millis(200) => r,
            Some(r) => 0.8 * r + 0.2 * instant,
            None => instant,
        };
        self.rate = Some(rate);
        self.last_draw = now;
        self.last_step = s.step;
        self.line.clear();
        let frac = (s.step as f64 / s.total.max(1) as f64).min(1.0);
        let filled = (frac * 24.0) as usize;
        let score = s.recent_score.map_or("-".into(), |v| format!("{v:.1}"));
        let eta = if rate > 0.0 {
            format_duration((s.total.saturating_sub(s.step)) as f64 / rate)
        } else {
            "-".into()
        };
        use std::fmt::Write as _;
        let _ = write!(
            self.line,
            "\r[{}{}] {:5.1}% {}/{} steps | {:.0} steps/s | eps {:.3} | score {} ({} games) | ETA {}\x1b[K",
            "#".repeat(filled),
            "-".repeat(24 - filled),
            100.0 * frac,
            s.step,
            s.total,
            rate,
            s.epsilon,
            score,
            s.games,
            eta
        );
        let mut err = std::io::stderr().lock();
        let _ = err.write_all(self.line.as_bytes());
        let _ = err.flush();
    }

    /// Says `text` on a line of its own (a training video written, a warning), in place of
    /// the bar when one is drawn (the next update draws it again below). Said whether or not
    /// the bar is drawn: it is a message, not progress.
    pub fn note(&mut self, text: &str) {
        let mut err = std::io::stderr().lock();
        let clear = if self.enabled { "\r\x1b[K" } else { "" };
        let _ = writeln!(err, "{clear}{text}");
        let _ = err.flush();
    }

    /// Ends the line so that later messages start on their own.
    pub fn finish(&mut self) {
        if self.enabled {
            let _ = std::io::stderr().write_all(b"\n");
        }
    }
}

impl Default for ProgressBar {
    fn default() -> Self {
        ProgressBar::new()
    }
}

fn format_duration(secs: f64) -> String {
    let s = secs.max(0.0) as u64;
    match s {
        0..=59 => format!("{s}s"),
        60..=3599 => format!("{}m{:02}s", s / 60, s % 60),
        _ => format!("{}h{:02}m", s / 3600, (s % 3600) / 60),
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn durations_read_naturally() {
        assert_eq!(super::format_duration(42.0), "42s");
        assert_eq!(super::format_duration(125.0), "2m05s");
        assert_eq!(super::format_duration(3.0 * 3600.0 + 60.0), "3h01m");
    }
}
