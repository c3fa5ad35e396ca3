//! Performance profiles (Agarwal et al. 2021, Section 4; Dolan and Moré 2002, "Benchmarking
//! optimization software with performance profiles"): for each threshold τ, the fraction of
//! all runs, pooled over games, whose human-normalised score is above τ (rliable's
//! `create_performance_profile` with `use_score_distribution=True`: its
//! `run_score_deviation`, `np.mean(scores > tau)`).

use crate::aggregate::Scores;

/// The fraction of run scores strictly above `tau`.
pub fn score_distribution(scores: &Scores, tau: f64) -> f64 {
    let above = scores.games.iter().flatten().filter(|&&s| s > tau).count();
    above as f64 / scores.runs() as f64
}

/// The profile at every threshold.
pub fn profile(scores: &Scores, taus: &[f64]) -> Vec<f64> {
    taus.iter().map(|&t| score_distribution(scores, t)).collect()
}

/// Thresholds from 0 to a round value at or above the best score (at least 1, human level),
/// `n` of them evenly spaced, as rliable's figures use `np.linspace(0, 8, 81)` for Atari.
pub fn thresholds(scores: &Scores, n: usize) -> Vec<f64> {
    let best = scores.games.iter().flatten().copied().fold(1.0_f64, f64::max);
    plot::stats::linspace(0.0, plot::ticks::linear(0.0, best, 5).hi.max(best), n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_profile_counts_scores_strictly_above() {
        let s = Scores { games: vec![vec![0.0, 1.0], vec![2.0, 0.5]] };
        assert_eq!(profile(&s, &[-1.0, 0.0, 0.5, 1.0, 2.0]), vec![1.0, 0.75, 0.5, 0.25, 0.0]);
        let taus = thresholds(&s, 5);
        assert_eq!(taus.first(), Some(&0.0));
        assert!(*taus.last().unwrap() >= 2.0 && taus.len() == 5, "{taus:?}");
    }
}
