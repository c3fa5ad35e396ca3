//! `atari-dqn bench env`: steps per second of the full preprocessing pipeline in a
//! [`VectorEnv`], next to ale-py's `AtariVectorEnv` doing the same work.
//!
//! The work is what `AtariVectorEnv`'s defaults do: `ALE/<Game>-v5` settings with frameskip
//! handled by the preprocessing (4 frames, max-pooling of the last two), ALE grayscale
//! resized to 84x84, 4-frame stacks, up to 30 no-ops at reset, clipped rewards, no sticky
//! actions, uniformly random actions. Ours is [`bench_pipeline`]; the reference is
//! `tools/env_bench_ale.py`, which the command runs in a separate Python process and hands to
//! [`run`] as a measurement function. A step is one environment step (`num_envs` per batch
//! step). `AtariVectorEnv` also presses FIRE once per reset, which costs one frame per
//! episode and is left out.

use std::time::{Duration, Instant};

use crate::wrappers::{
    AtariPreprocessing, AtariPreprocessingConfig, ClipReward, FrameStackObservation,
};
use crate::{AtariConfig, AtariEnv, EnvError, Frameskip, Pipeline, RomImage, VectorEnv};

/// The (environments, threads) pairs the benchmark runs.
pub const CONFIGS: [(usize, usize); 3] = [(1, 1), (2, 2), (8, 2)];

/// The measured pipeline: `AtariPreprocessing` + `ClipReward` + `FrameStackObservation(4)`.
pub fn bench_pipeline(rom: &RomImage) -> Result<Pipeline, EnvError> {
    let base = AtariConfig {
        frameskip: Frameskip::Fixed(1),
        repeat_action_probability: 0.0,
        ..AtariConfig::v5()
    };
    let env = AtariEnv::new(rom, base)?;
    let env = ClipReward::new(AtariPreprocessing::new(env, AtariPreprocessingConfig::default())?);
    Ok(Pipeline::new(Box::new(FrameStackObservation::new(env, 4)?)))
}

/// Environment steps done in a measured time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Throughput {
    pub steps: u64,
    pub seconds: f64,
}

impl Throughput {
    pub fn per_second(&self) -> f64 {
        self.steps as f64 / self.seconds
    }
}

/// A small, fast generator for the random actions (which actions are taken is not part of
/// what is compared).
struct XorShift(u64);

impl XorShift {
    fn below(&mut self, n: usize) -> usize {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (((self.0 >> 32) * n as u64) >> 32) as usize
    }
}

/// Steps `envs` pipelines on `threads` threads with random actions for about `duration`,
/// after a warm-up of a tenth of it.
pub fn measure(
    rom: &RomImage,
    envs: usize,
    threads: usize,
    duration: Duration,
    seed: u64,
) -> Result<Throughput, EnvError> {
    let pipelines = (0..envs).map(|_| bench_pipeline(rom)).collect::<Result<Vec<_>, _>>()?;
    let mut venv = VectorEnv::new(pipelines, threads)?;
    let n = venv.num_actions();
    venv.reset(Some(seed))?;
    let mut rng = XorShift(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1);
    let mut actions = vec![0; envs];
    let mut run = |until: Duration| -> Result<Throughput, EnvError> {
        let start = Instant::now();
        let mut steps = 0;
        loop {
            for a in actions.iter_mut() {
                *a = rng.below(n);
            }
            venv.step(&actions)?;
            steps += envs as u64;
            let elapsed = start.elapsed();
            if elapsed >= until {
                return Ok(Throughput { steps, seconds: elapsed.as_secs_f64() });
            }
        }
    };
    run(duration / 10)?;
    run(duration)
}

/// Plays `steps` uniformly random actions through one pipeline, reading every observation
/// (as a Python loop receives it) and resetting when an episode ends: the report's
/// environment-only micro-benchmark (section 7.1) when `pipeline` is the report's.
pub fn random_steps(
    pipeline: &mut Pipeline,
    steps: u64,
    seed: u64,
) -> Result<Throughput, EnvError> {
    let n = pipeline.num_actions();
    let mut rng = XorShift(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1);
    pipeline.reset(Some(seed))?;
    let start = Instant::now();
    for _ in 0..steps {
        let step = pipeline.step(rng.below(n))?;
        std::hint::black_box(pipeline.observation());
        if step.done() {
            pipeline.reset(None)?;
        }
    }
    Ok(Throughput { steps, seconds: start.elapsed().as_secs_f64() })
}

/// One configuration's measurements, round by round.
#[derive(Debug, Clone)]
pub struct Row {
    pub envs: usize,
    pub threads: usize,
    pub ours: Vec<f64>,
    /// `None` when ale-py is not available.
    pub reference: Option<Vec<f64>>,
}

fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    if n % 2 == 1 {
        s[n / 2]
    } else {
        (s[n / 2 - 1] + s[n / 2]) / 2.0
    }
}

impl Row {
    pub fn ours_median(&self) -> f64 {
        median(&self.ours)
    }

    pub fn reference_median(&self) -> Option<f64> {
        self.reference.as_deref().map(median)
    }

    /// The median over the rounds of ours / reference: each round measures both back to
    /// back, so a round's ratio is the least disturbed by the machine's load drifting.
    pub fn ratio(&self) -> Option<f64> {
        let reference = self.reference.as_deref()?;
        let ratios: Vec<f64> = self.ours.iter().zip(reference).map(|(o, r)| o / r).collect();
        Some(median(&ratios))
    }
}

/// Measures every configuration of [`CONFIGS`] `rounds` times, ours and then the reference
/// (`reference(envs, threads, seed)`, steps per second, `None` when it is not available)
/// back to back in each round: the machine is noisy, so [`Row::ratio`] is the median of the
/// rounds' ratios. `progress` hears about each measurement as it finishes.
pub fn run<E: From<EnvError>>(
    rom: &RomImage,
    duration: Duration,
    rounds: usize,
    mut reference: impl FnMut(usize, usize, u64) -> Result<Option<f64>, E>,
    mut progress: impl FnMut(&str),
) -> Result<Vec<Row>, E> {
    let mut rows: Vec<Row> = CONFIGS
        .iter()
        .map(|&(envs, threads)| Row { envs, threads, ours: Vec::new(), reference: None })
        .collect();
    for round in 0..rounds {
        for row in rows.iter_mut() {
            let seed = round as u64;
            let ours = measure(rom, row.envs, row.threads, duration, seed)?.per_second();
            row.ours.push(ours);
            let mut line = format!(
                "round {}: {} envs / {} threads: ours {ours:.0} steps/s",
                round + 1,
                row.envs,
                row.threads
            );
            if let Some(theirs) = reference(row.envs, row.threads, seed)? {
                row.reference.get_or_insert_with(Vec::new).push(theirs);
                line += &format!(", ale-py {theirs:.0} steps/s");
            }
            progress(&line);
        }
    }
    Ok(rows)
}

/// The results as a table, one row per configuration (medians over the rounds).
pub fn table(rows: &[Row], game: &str, duration: Duration, rounds: usize) -> String {
    let mut out = format!(
        "{game}, AtariPreprocessing + ClipReward + FrameStack(4) (4 frames per step), \
         environment steps/s, medians of {rounds} round(s) of {:.1} s (ratio: median of the \
         rounds' ratios)\n",
        duration.as_secs_f64()
    );
    out +=
        &format!("{:>5} {:>8} {:>10} {:>10} {:>7}\n", "envs", "threads", "ours", "ale-py", "ratio");
    for r in rows {
        let reference = r.reference_median().map_or("-".into(), |v| format!("{v:.0}"));
        let ratio = r.ratio().map_or("-".into(), |v| format!("{v:.2}x"));
        out += &format!(
            "{:>5} {:>8} {:>10.0} {:>10} {:>7}\n",
            r.envs,
            r.threads,
            r.ours_median(),
            reference,
            ratio
        );
    }
    out
}

/// The results as one JSON object (every round, the medians and the ratios).
pub fn json(rows: &[Row], game: &str, duration: Duration, rounds: usize) -> String {
    let list = |v: &[f64]| {
        let items: Vec<String> = v.iter().map(|x| format!("{x:.1}")).collect();
        format!("[{}]", items.join(", "))
    };
    let opt = |v: Option<f64>| v.map_or("null".into(), |x| format!("{x:.3}"));
    let rows: Vec<String> = rows
        .iter()
        .map(|r| {
            format!(
                "{{\"envs\": {}, \"threads\": {}, \"ours\": {}, \"ours_median\": {:.1}, \
                 \"ale_py\": {}, \"ale_py_median\": {}, \"ratio\": {}}}",
                r.envs,
                r.threads,
                list(&r.ours),
                r.ours_median(),
                r.reference.as_deref().map_or("null".into(), list),
                opt(r.reference_median()),
                opt(r.ratio()),
            )
        })
        .collect();
    format!(
        "{{\"benchmark\": \"env\", \"game\": \"{game}\", \"seconds\": {}, \"rounds\": {rounds}, \
         \"unit\": \"environment steps per second\", \"rows\": [{}]}}\n",
        duration.as_secs_f64(),
        rows.join(", ")
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn medians_and_ratios() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[4.0, 1.0, 2.0, 3.0]), 2.5);
        let row = Row { envs: 1, threads: 1, ours: vec![10.0, 30.0, 20.0], reference: None };
        assert_eq!(row.ratio(), None);
        // Round ratios 2, 1 and 4: their median, not the ratio of the medians (20 / 10).
        let row = Row { reference: Some(vec![5.0, 30.0, 5.0]), ..row };
        assert_eq!(row.ratio(), Some(2.0));
        let row = Row { reference: Some(vec![10.0, 10.0, 5.0]), ..row };
        assert_eq!(row.ratio(), Some(3.0));
    }

    #[test]
    fn reports_show_medians_and_missing_references() {
        let rows = [
            Row { envs: 1, threads: 1, ours: vec![100.0], reference: Some(vec![50.0]) },
            Row { envs: 8, threads: 2, ours: vec![300.0, 100.0], reference: None },
        ];
        let d = Duration::from_secs(2);
        let t = table(&rows, "breakout", d, 1);
        assert!(t.lines().nth(2).unwrap().ends_with("2.00x"), "{t}");
        assert!(t.lines().nth(3).unwrap().contains("200"), "{t}");
        let j = json(&rows, "breakout", d, 1);
        assert!(j.contains("\"ratio\": 2.000") && j.contains("\"ale_py\": null"), "{j}");
    }

    #[test]
    fn random_actions_stay_below_the_bound() {
        let mut rng = XorShift(12345);
        let mut seen = [false; 4];
        for _ in 0..1000 {
            seen[rng.below(4)] = true;
        }
        assert_eq!(seen, [true; 4]);
    }
}
