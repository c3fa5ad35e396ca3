//! Aggregate metrics over a benchmark's human-normalised scores, as Agarwal et al. (2021),
//! "Deep Reinforcement Learning at the Edge of the Statistical Precipice", define them and
//! their library rliable (`rliable.metrics`) computes them.

use serde::Serialize;

/// Scores of several runs on each of several games: `games[g]` holds game g's runs. Games may
/// have different numbers of runs (a failed run of a sweep); rliable's score matrix is the
/// case where all have the same.
#[derive(Clone, Debug, PartialEq)]
pub struct Scores {
    pub games: Vec<Vec<f64>>,
}

impl Scores {
    /// How many runs in all.
    pub fn runs(&self) -> usize {
        self.games.iter().map(Vec::len).sum()
    }

    fn all(&self) -> Vec<f64> {
        self.games.iter().flatten().copied().collect()
    }

    fn game_means(&self) -> Vec<f64> {
        self.games.iter().map(|g| mean(g)).collect()
    }
}

/// The four aggregates of Agarwal et al. (2021), Figure 9.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Metric {
    /// Median over games of each game's mean over runs (`aggregate_median`).
    Median,
    /// Mean over games of each game's mean over runs (`aggregate_mean`).
    Mean,
    /// Interquartile mean: the mean of the middle 50% of all run scores pooled over games
    /// (`aggregate_iqm`, SciPy's `trim_mean(scores, 0.25, axis=None)`).
    Iqm,
    /// How far the scores fall short of human level on average: the mean over all runs of
    /// `max(1 - score, 0)` (`aggregate_optimality_gap` with γ = 1). Lower is better.
    OptimalityGap,
}

/// The metrics in the order the paper shows them.
pub const METRICS: [Metric; 4] = [Metric::Median, Metric::Iqm, Metric::Mean, Metric::OptimalityGap];

impl Metric {
    pub fn name(self) -> &'static str {
        match self {
            Metric::Median => "median",
            Metric::Mean => "mean",
            Metric::Iqm => "IQM",
            Metric::OptimalityGap => "optimality gap",
        }
    }

    /// The metric's value on `scores` (every game with at least one run).
    pub fn of(self, scores: &Scores) -> f64 {
        match self {
            Metric::Median => median(&mut scores.game_means()),
            Metric::Mean => mean(&scores.game_means()),
            Metric::Iqm => iqm(&mut scores.all()),
            Metric::OptimalityGap => {
                let all = scores.all();
                1.0 - mean(&all.iter().map(|&s| s.min(1.0)).collect::<Vec<_>>())
            }
        }
    }
}

pub fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// numpy's median: the middle value, or the mean of the two middle ones.
pub fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}

/// SciPy's `trim_mean(v, 0.25)`: `floor(n / 4)` values cut from each end, the rest averaged.
pub fn iqm(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let cut = v.len() / 4;
    mean(&v[cut..v.len() - cut])
}

/// numpy's `percentile` with its default linear interpolation, on sorted `v`.
pub fn percentile(sorted: &[f64], q: f64) -> f64 {
    let pos = q / 100.0 * (sorted.len() - 1) as f64;
    let lo = pos.floor() as usize;
    let hi = (lo + 1).min(sorted.len() - 1);
    let frac = pos - lo as f64;
    sorted[lo] + (sorted[hi] - sorted[lo]) * frac
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metrics_on_a_small_matrix() {
        let s = Scores { games: vec![vec![0.0, 1.0], vec![2.0, 4.0], vec![0.5, 0.5]] };
        assert_eq!(Metric::Mean.of(&s), (0.5 + 3.0 + 0.5) / 3.0);
        assert_eq!(Metric::Median.of(&s), 0.5);
        // Pooled: 0, .5, .5, 1, 2, 4; one cut from each end: .5, .5, 1, 2.
        assert_eq!(Metric::Iqm.of(&s), 1.0);
        // 1 - mean(min(s, 1)) = 1 - (0 + 1 + 1 + 1 + .5 + .5) / 6.
        assert!((Metric::OptimalityGap.of(&s) - (1.0 - 4.0 / 6.0)).abs() < 1e-15);
        assert_eq!(s.runs(), 6);
    }

    #[test]
    fn percentile_interpolates_as_numpy() {
        let v = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(percentile(&v, 0.0), 1.0);
        assert_eq!(percentile(&v, 100.0), 4.0);
        assert_eq!(percentile(&v, 50.0), 2.5);
        assert!((percentile(&v, 2.5) - 1.075).abs() < 1e-12);
    }
}
