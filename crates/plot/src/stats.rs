//! Smoothing and aggregation for training curves.
//!
//! Episode returns are noisy and arrive at irregular steps, so DQN papers plot the average
//! per fixed block of steps ("average per 10,000 steps") and, for several seeds, the mean
//! with a band. All functions ignore points with a non-finite coordinate.

fn finite(points: &[(f64, f64)]) -> impl Iterator<Item = (f64, f64)> + '_ {
    points.iter().copied().filter(|(x, y)| x.is_finite() && y.is_finite())
}

/// The mean of the last `window` points (fewer at the start) at each point: a trailing
/// moving average that keeps the curve's x positions. `window` 0 or 1 returns the points.
pub fn moving_average(points: &[(f64, f64)], window: usize) -> Vec<(f64, f64)> {
    let pts: Vec<(f64, f64)> = finite(points).collect();
    let window = window.max(1);
    let mut sum = 0.0;
    let mut out = Vec::with_capacity(pts.len());
    for (i, &(x, y)) in pts.iter().enumerate() {
        sum += y;
        if i >= window {
            sum -= pts[i - window].1;
        }
        out.push((x, sum / (i + 1).min(window) as f64));
    }
    out
}

/// The mean of the points in each block `[k * width, (k + 1) * width)` of x, placed at the
/// block's end `(k + 1) * width`: the point at 10,000 averages what happened during the
/// first 10,000 steps, so every run bucketed alike shares the same x values. Empty blocks
/// give no point. A non-positive or non-finite `width` returns no points.
pub fn bucket_mean(points: &[(f64, f64)], width: f64) -> Vec<(f64, f64)> {
    if !(width.is_finite() && width > 0.0) {
        return Vec::new();
    }
    let mut buckets: std::collections::BTreeMap<i64, (f64, usize)> = Default::default();
    for (x, y) in finite(points) {
        let k = (x / width).floor() as i64;
        let e = buckets.entry(k).or_insert((0.0, 0));
        e.0 += y;
        e.1 += 1;
    }
    buckets.into_iter().map(|(k, (sum, n))| ((k + 1) as f64 * width, sum / n as f64)).collect()
}

/// Several runs summarised on a common x grid.
#[derive(Clone, Debug, PartialEq)]
pub struct Aggregate {
    pub x: Vec<f64>,
    pub mean: Vec<f64>,
    /// Population standard deviation across runs (0 where one run covers the point).
    pub std: Vec<f64>,
    pub min: Vec<f64>,
    pub max: Vec<f64>,
    /// How many runs cover each grid point.
    pub runs: Vec<usize>,
}

/// Which spread a band shows around the mean.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Spread {
    /// From the lowest to the highest run.
    MinMax,
    /// Mean plus and minus this many standard deviations.
    Std(f64),
}

impl Aggregate {
    pub fn mean_points(&self) -> Vec<(f64, f64)> {
        self.x.iter().copied().zip(self.mean.iter().copied()).collect()
    }

    /// Lower and upper edges of the band.
    pub fn band(&self, spread: Spread) -> (Vec<f64>, Vec<f64>) {
        match spread {
            Spread::MinMax => (self.min.clone(), self.max.clone()),
            Spread::Std(k) => (
                self.mean.iter().zip(&self.std).map(|(m, s)| m - k * s).collect(),
                self.mean.iter().zip(&self.std).map(|(m, s)| m + k * s).collect(),
            ),
        }
    }
}

/// Evaluates every run at each grid x by linear interpolation between its neighbouring
/// points; a run counts at x only inside its own x range (no extrapolation), and grid
/// points no run covers are left out. Runs need not share x values or be sorted.
pub fn aggregate(runs: &[Vec<(f64, f64)>], grid: &[f64]) -> Aggregate {
    let runs: Vec<Vec<(f64, f64)>> = runs
        .iter()
        .map(|r| {
            let mut r: Vec<(f64, f64)> = finite(r).collect();
            r.sort_by(|a, b| a.0.total_cmp(&b.0));
            r
        })
        .filter(|r| !r.is_empty())
        .collect();
    let mut out =
        Aggregate { x: vec![], mean: vec![], std: vec![], min: vec![], max: vec![], runs: vec![] };
    for &x in grid.iter().filter(|x| x.is_finite()) {
        let values: Vec<f64> = runs.iter().filter_map(|r| interpolate(r, x)).collect();
        if values.is_empty() {
            continue;
        }
        let n = values.len() as f64;
        let mean = values.iter().sum::<f64>() / n;
        let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
        out.x.push(x);
        out.mean.push(mean);
        out.std.push(var.sqrt());
        out.min.push(values.iter().copied().fold(f64::INFINITY, f64::min));
        out.max.push(values.iter().copied().fold(f64::NEG_INFINITY, f64::max));
        out.runs.push(values.len());
    }
    out
}

/// `n` evenly spaced values from `lo` to `hi` inclusive, for a common grid.
pub fn linspace(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    match n {
        0 => vec![],
        1 => vec![lo],
        _ => (0..n).map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64).collect(),
    }
}

/// `run` is sorted by x and finite.
fn interpolate(run: &[(f64, f64)], x: f64) -> Option<f64> {
    let (first, last) = (run.first()?, run.last()?);
    if x < first.0 || x > last.0 {
        return None;
    }
    let i = run.partition_point(|p| p.0 < x);
    if i < run.len() && run[i].0 == x {
        return Some(run[i].1);
    }
    let (a, b) = (run[i - 1], run[i]);
    Some(a.1 + (b.1 - a.1) * (x - a.0) / (b.0 - a.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moving_average_trails_and_skips_nan() {
        let pts = [(1.0, 2.0), (2.0, 4.0), (3.0, f64::NAN), (4.0, 6.0), (5.0, 8.0)];
        assert_eq!(moving_average(&pts, 2), vec![(1.0, 2.0), (2.0, 3.0), (4.0, 5.0), (5.0, 7.0)]);
        assert_eq!(moving_average(&pts, 0).len(), 4);
        assert!(moving_average(&[], 10).is_empty());
    }

    #[test]
    fn buckets_average_per_block_at_the_block_end() {
        let pts = [(100.0, 1.0), (9_999.0, 3.0), (10_000.0, 10.0), (35_000.0, 7.0)];
        assert_eq!(
            bucket_mean(&pts, 10_000.0),
            vec![(10_000.0, 2.0), (20_000.0, 10.0), (40_000.0, 7.0)]
        );
        assert!(bucket_mean(&pts, 0.0).is_empty());
        assert!(bucket_mean(&pts, f64::NAN).is_empty());
    }

    #[test]
    fn aggregate_interpolates_and_counts_covering_runs() {
        let a = vec![(0.0, 0.0), (10.0, 10.0)];
        let b = vec![(5.0, 20.0), (0.0, 10.0)]; // unsorted, ends at 5
        let agg = aggregate(&[a, b, vec![]], &[0.0, 5.0, 10.0, 20.0]);
        assert_eq!(agg.x, vec![0.0, 5.0, 10.0]);
        assert_eq!(agg.mean, vec![5.0, 12.5, 10.0]);
        assert_eq!(agg.min, vec![0.0, 5.0, 10.0]);
        assert_eq!(agg.max, vec![10.0, 20.0, 10.0]);
        assert_eq!(agg.std, vec![5.0, 7.5, 0.0]);
        assert_eq!(agg.runs, vec![2, 2, 1]);
        assert_eq!(agg.band(Spread::Std(1.0)), (vec![0.0, 5.0, 10.0], vec![10.0, 20.0, 10.0]));
        assert_eq!(linspace(0.0, 1.0, 3), vec![0.0, 0.5, 1.0]);
    }
}
