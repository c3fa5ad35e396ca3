//! Axis ticks at "nice" values and their labels.
//!
//! Linear axes: the step is 1, 2, 2.5 or 5 times a power of ten, whichever gives the tick
//! count nearest the target, and the axis is widened to whole steps (so the curve never
//! touches the frame and the end ticks are labelled). Labels share one number of decimals
//! and a unit suffix (k, M, G) chosen from the largest tick: 0, 2M, 4M or 0, 0.5, 1.0.
//! Log axes: ticks at powers of ten, with 2 and 5 in between when the axis spans few decades.

#[derive(Clone, Debug, PartialEq)]
pub struct Ticks {
    /// The axis range, which the ticks span.
    pub lo: f64,
    pub hi: f64,
    pub values: Vec<f64>,
}

pub fn linear(min: f64, max: f64, target: usize) -> Ticks {
    let (mut min, mut max) =
        if min.is_finite() && max.is_finite() && min <= max { (min, max) } else { (0.0, 1.0) };
    let span = max - min;
    if span <= 1e-12 * min.abs().max(max.abs()) || span == 0.0 {
        let pad = if min == 0.0 { 1.0 } else { min.abs() * 0.1 };
        min -= pad;
        max += pad;
    }
    let target = target.max(2) as f64;
    let raw = (max - min) / (target - 1.0);
    let mag = 10f64.powf(raw.log10().floor());
    // (lo, hi, step, cost) of the best candidate so far.
    let mut best: Option<(f64, f64, f64, f64)> = None;
    for scale in [0.1, 1.0, 10.0] {
        for m in [1.0, 2.0, 2.5, 5.0] {
            let step = m * mag * scale;
            // The tolerance keeps a value that is a whole step up to rounding (such as
            // 0.3 / 0.1) from adding a tick.
            let lo = (min / step + 1e-9).floor() * step;
            let hi = (max / step - 1e-9).ceil() * step;
            let count = ((hi - lo) / step).round() as usize + 1;
            // Distance from the wanted tick count, plus empty axis around the data (a
            // quarter of the axis empty costs as much as 1.25 ticks too many), plus a
            // penalty on 2.5 so that it wins only when clearly better: 0, 2, 4 reads more
            // easily than 0, 2.5, 5.0.
            let empty = 1.0 - (max - min) / (hi - lo);
            let cost =
                (count as f64 - target).abs() + 5.0 * empty + if m == 2.5 { 1.5 } else { 0.0 };
            let better = match best {
                None => true,
                Some((_, _, best_step, best_cost)) => {
                    cost < best_cost - 1e-9 || (cost <= best_cost + 1e-9 && step > best_step)
                }
            };
            if count >= 2 && better {
                best = Some((lo, hi, step, cost));
            }
        }
    }
    let (lo, hi, step, _) = best.unwrap_or((min, max, max - min, 0.0));
    let count = ((hi - lo) / step).round() as usize + 1;
    let values = (0..count)
        .map(|i| {
            let v = lo + i as f64 * step;
            if v.abs() < step * 1e-9 {
                0.0
            } else {
                v
            }
        })
        .collect();
    Ticks { lo, hi, values }
}

/// Ticks for a log axis over positive `min..=max`.
pub fn log10(min: f64, max: f64) -> Ticks {
    let (min, max) =
        if min > 0.0 && max >= min && max.is_finite() { (min, max) } else { (1.0, 10.0) };
    let e0 = (min.log10() + 1e-9).floor() as i32;
    let mut e1 = (max.log10() - 1e-9).ceil() as i32;
    if e1 <= e0 {
        e1 = e0 + 1;
    }
    let decades = e1 - e0;
    let every = (decades as f64 / 8.0).ceil().max(1.0) as i32;
    let mut values = Vec::new();
    let mut e = e0;
    while e <= e1 {
        let p = 10f64.powi(e);
        values.push(p);
        if decades <= 2 && e < e1 {
            values.push(2.0 * p);
            values.push(5.0 * p);
        }
        e += every;
    }
    let hi = 10f64.powi(e1.max(e - every));
    Ticks { lo: 10f64.powi(e0), hi, values }
}

fn suffix_for(max_abs: f64) -> (f64, &'static str) {
    if max_abs >= 1e9 {
        (1e9, "G")
    } else if max_abs >= 1e6 {
        (1e6, "M")
    } else if max_abs >= 1e4 {
        (1e3, "k")
    } else {
        (1.0, "")
    }
}

fn decimals_for(values: &[f64]) -> usize {
    (0..=6)
        .find(|&d| {
            let f = 10f64.powi(d as i32);
            values.iter().all(|v| {
                let s = v * f;
                (s - s.round()).abs() < 1e-6 * s.abs().max(1.0)
            })
        })
        .unwrap_or(6)
}

fn clean(s: String) -> String {
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}

/// Labels for linear ticks, all with the same decimals and unit.
pub fn labels(values: &[f64]) -> Vec<String> {
    let max_abs = values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if max_abs > 0.0 && max_abs < 1e-3 {
        return values.iter().map(|&v| scientific(v)).collect();
    }
    let (unit, suffix) = suffix_for(max_abs);
    let scaled: Vec<f64> = values.iter().map(|v| v / unit).collect();
    let d = decimals_for(&scaled);
    scaled
        .iter()
        .map(|&v| if v == 0.0 { "0".to_string() } else { clean(format!("{v:.d$}")) + suffix })
        .collect()
}

/// A label for one value on its own (log axes): 0.01, 1, 10, 10k, 1M, 1e-5.
pub fn label(v: f64) -> String {
    if v != 0.0 && v.abs() < 1e-3 {
        return scientific(v);
    }
    let (unit, suffix) = suffix_for(v.abs());
    let s = v / unit;
    let d = decimals_for(&[s]);
    let text = clean(format!("{s:.d$}"));
    if text == "0" {
        text
    } else {
        text + suffix
    }
}

fn scientific(v: f64) -> String {
    let e = v.abs().log10().floor() as i32;
    let m = v / 10f64.powi(e);
    let d = decimals_for(&[m]).min(3);
    format!("{m:.d$}e{e}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_ticks_are_nice_and_cover_the_data() {
        let t = linear(0.0, 10_000_000.0, 6);
        assert_eq!(t.values, vec![0.0, 2e6, 4e6, 6e6, 8e6, 1e7]);
        assert_eq!(labels(&t.values), vec!["0", "2M", "4M", "6M", "8M", "10M"]);

        let t = linear(-21.0, 21.0, 6);
        assert!(t.lo <= -21.0 && t.hi >= 21.0);
        assert_eq!(labels(&t.values), vec!["-30", "-20", "-10", "0", "10", "20", "30"]);

        let t = linear(0.03, 1.47, 5);
        assert_eq!(labels(&t.values), vec!["0", "0.5", "1.0", "1.5"]);

        let t = linear(0.0, 9_300_000.0, 5);
        assert_eq!(labels(&t.values), vec!["0", "2M", "4M", "6M", "8M", "10M"]);

        let t = linear(0.0, 0.9, 3);
        assert_eq!(labels(&t.values), vec!["0", "0.5", "1.0"]);

        let t = linear(0.0, 250_000.0, 6);
        assert_eq!(labels(&t.values), vec!["0", "50k", "100k", "150k", "200k", "250k"]);
    }

    #[test]
    fn degenerate_ranges_still_give_an_axis() {
        let t = linear(5.0, 5.0, 5);
        assert!(t.lo < 5.0 && t.hi > 5.0 && t.values.len() >= 2);
        let t = linear(0.0, 0.0, 5);
        assert!(t.lo < 0.0 && t.hi > 0.0);
        let t = linear(f64::NAN, 3.0, 5);
        assert_eq!((t.lo, t.hi), (0.0, 1.0));
    }

    #[test]
    fn log_ticks_are_powers_of_ten() {
        let t = log10(0.5, 2000.0);
        assert_eq!(t.values, vec![0.1, 1.0, 10.0, 100.0, 1000.0, 10000.0]);
        let labels: Vec<String> = t.values.iter().map(|&v| label(v)).collect();
        assert_eq!(labels, vec!["0.1", "1", "10", "100", "1000", "10k"]);
        let t = log10(1.5, 40.0);
        assert_eq!(t.values, vec![1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0]);
        assert_eq!(label(2e-5), "2e-5");
        assert_eq!(label(1e6), "1M");
    }
}
