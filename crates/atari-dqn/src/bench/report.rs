//! `atari-dqn bench report`: the report's Table 7.1 ("Training Throughput and Time
//! Estimates") measured on this machine, ours beside the Python stack the report used.
//!
//! Two rows, as in the report. **Environment only**: the report's micro-benchmark, 10,000
//! random actions through its pipeline with every wrapper on (`EnvPreset::Report`:
//! ALE/Breakout-v5, Resize, Grayscale, FrameStack(4), MaxAndSkip(4); the reference is
//! `tools/report_bench_env.py`, Gymnasium + ale-py + SB3's MaxAndSkipEnv). **Full DQN**: the
//! report's first run (`report-run1`: Adam 1.25e-4, Huber loss, ε to 0.1, C = 1,000, batch 32,
//! an update every 4 steps) on the same pipeline, timed after learning starts; the reference
//! is the CleanRL-style PyTorch loop on that pipeline with that loss and learning rate
//! (`tools/train_bench_cleanrl.py --pipeline report`). The report's FIRE presses at each game
//! start are left out of both, so that both do the same work. From steps/s follow the time
//! per million steps and the time of 5M- and 10M-step runs.

use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use atari_env::{bench, EnvPreset, RomImage};
use clap::Args;

use super::train::{training_rate, BUFFER};
use crate::output::emit;
use crate::reference;

const ENV_BENCH: &str = include_str!("../../../../tools/report_bench_env.py");
const TRAIN_BENCH: &str = include_str!("../../../../tools/train_bench_cleanrl.py");

/// The markers around the table in the file `--write` updates.
const BEGIN: &str = "<!-- atari-dqn bench report: begin -->";
const END: &str = "<!-- atari-dqn bench report: end -->";

#[derive(Args)]
pub struct ReportArgs {
    /// Random steps of the environment-only row (the report used 10,000; 1 to 10,000,000).
    #[arg(long, default_value_t = 10_000, value_parser = super::steps, allow_negative_numbers = true)]
    env_steps: u64,
    /// Steps that fill the replay memory before the full-DQN row is timed (32 to 10,000,000).
    #[arg(
        long,
        default_value_t = 5_000,
        value_parser = super::learning_starts,
        allow_negative_numbers = true
    )]
    learning_starts: u64,
    /// Steps timed in the full-DQN row (1 to 10,000,000).
    #[arg(long, default_value_t = 2_000, value_parser = super::steps, allow_negative_numbers = true)]
    train_steps: u64,
    /// Skip the Python references even when installed.
    #[arg(long)]
    no_reference: bool,
    /// One JSON line instead of the table.
    #[arg(long)]
    json: bool,
    /// Also write the table into this Markdown file (e.g. BENCHMARKS.md), replacing the one
    /// written there before.
    #[arg(long, value_name = "FILE")]
    write: Option<PathBuf>,
}

/// One measured row: ours, and the reference when it ran.
struct Row {
    name: &'static str,
    ours: f64,
    reference: Option<f64>,
    /// Whether run times are projected (the report does for full training only).
    projected: bool,
}

pub fn run(args: ReportArgs) -> Result<()> {
    // The benchmarks take minutes: a --write that cannot be done fails before them.
    if let Some(path) = &args.write {
        check_destination(path)?;
    }
    let rom = atari_roms::RomDir::default_location()
        .load_or_install("breakout", |m| say!("note: {m}"))?;
    let rom = RomImage::from(&rom);
    let modules = "torch, stable_baselines3, gymnasium, ale_py";
    let with_reference = !args.no_reference && reference::has_module(modules);
    if !with_reference && !args.no_reference {
        say!(
            "note: {} cannot import {modules}; measuring ours only (set ATARI_DQN_PYTHON, e.g. to the .venv/bin/python that tools/make_venv.sh builds)",
            reference::python().to_string_lossy()
        );
    }

    say!("environment only: {} random steps through the report's pipeline", args.env_steps);
    let mut pipeline = EnvPreset::Report.pipeline(&rom)?;
    let env_ours = bench::random_steps(&mut pipeline, args.env_steps, 0)?.per_second();
    let mut versions = String::new();
    let env_reference = if with_reference {
        let argv = vec!["--steps".to_string(), args.env_steps.to_string()];
        let line = reference::run_script("tools/report_bench_env.py", ENV_BENCH, &argv)?;
        versions = format!(
            "ale-py {}, gymnasium {}",
            json_text(&line, "ale_py").unwrap_or("?"),
            json_text(&line, "gymnasium").unwrap_or("?")
        );
        Some(rate(&line, "tools/report_bench_env.py")?)
    } else {
        None
    };

    say!(
        "full DQN: report-run1 on one env, {} steps timed after {} steps of filling",
        args.train_steps,
        args.learning_starts
    );
    let (train_ours, _) = training_rate(
        &rom,
        "report-run1",
        &["fire_starts=0"],
        args.learning_starts,
        args.train_steps,
    )?;
    let train_reference = if with_reference {
        let flags = [
            ("--pipeline", "report".to_string()),
            ("--loss", "huber".into()),
            ("--lr", "1.25e-4".into()),
            ("--end-e", "0.1".into()),
            ("--learning-starts", args.learning_starts.to_string()),
            ("--exploration-steps", args.learning_starts.to_string()),
            ("--steps", args.train_steps.to_string()),
            ("--buffer-size", BUFFER.to_string()),
        ];
        let argv: Vec<String> = flags.into_iter().flat_map(|(k, v)| [k.to_string(), v]).collect();
        let line = reference::run_script("tools/train_bench_cleanrl.py", TRAIN_BENCH, &argv)?;
        versions += &format!(", torch {}", json_text(&line, "torch").unwrap_or("?"));
        Some(rate(&line, "tools/train_bench_cleanrl.py")?)
    } else {
        None
    };

    let rows = [
        Row {
            name: "Environment only",
            ours: env_ours,
            reference: env_reference,
            projected: false,
        },
        Row { name: "Full DQN", ours: train_ours, reference: train_reference, projected: true },
    ];
    let table = markdown(&rows, &versions, &args);
    if let Some(path) = &args.write {
        write_section(path, &table)?;
        say!("wrote the table into {}", path.display());
    }
    if args.json {
        let mut line =
            format!("{{\"env_steps_per_s\": {env_ours:.2}, \"train_steps_per_s\": {train_ours:.2}");
        if let (Some(e), Some(t)) = (env_reference, train_reference) {
            let _ = write!(
                line,
                ", \"reference_env_steps_per_s\": {e:.2}, \"reference_train_steps_per_s\": {t:.2}"
            );
        }
        emit(&(line + "}\n"))
    } else {
        emit(&table)
    }
}

fn rate(line: &str, script: &str) -> Result<f64> {
    reference::json_number(line, "steps_per_s")
        .with_context(|| format!("unexpected output from {script}: {line}"))
}

/// The string after `"key": "` in a JSON line.
fn json_text<'a>(line: &'a str, key: &str) -> Option<&'a str> {
    let tag = format!("\"{key}\": \"");
    let rest = &line[line.find(&tag)? + tag.len()..];
    Some(&rest[..rest.find('"')?])
}

/// The table in the report's layout, one line per implementation, with the ratios under it.
fn markdown(rows: &[Row], versions: &str, args: &ReportArgs) -> String {
    let mut t = String::new();
    let _ = writeln!(
        t,
        "Measured {} on {} ({} logical CPUs), Breakout; `atari-dqn bench report` \
         (environment only: {} random steps; full DQN: {} steps timed after {} of filling).\n",
        today(),
        cpu_model(),
        std::thread::available_parallelism().map_or(0, |n| n.get()),
        args.env_steps,
        args.train_steps,
        args.learning_starts
    );
    t += "| configuration | implementation | steps/s | time per 1M steps | total time (5M steps) | projected time (10M steps) |\n";
    t += "|---|---|---:|---:|---:|---:|\n";
    let reference_name = |projected: bool| {
        if projected {
            "CleanRL-style loop, PyTorch (CPU)"
        } else {
            "Gymnasium + ale-py"
        }
    };
    for row in rows {
        let mut line = |who: &str, rate: f64| {
            let (five, ten) = if row.projected {
                (hours(5e6 / rate), hours(1e7 / rate))
            } else {
                ("—".to_string(), "—".to_string())
            };
            let _ = writeln!(
                t,
                "| {} | {who} | {rate:.0} | {:.0} s | {five} | {ten} |",
                row.name,
                1e6 / rate
            );
        };
        line("atari-dqn", row.ours);
        if let Some(r) = row.reference {
            line(reference_name(row.projected), r);
        }
    }
    let ratios: Vec<String> = rows
        .iter()
        .filter_map(|r| r.reference.map(|x| format!("{} {:.2}x", r.name, r.ours / x)))
        .collect();
    if !ratios.is_empty() {
        let _ = writeln!(t, "\nOurs over the reference: {} ({versions}).", ratios.join(", "));
    }
    t
}

fn hours(seconds: f64) -> String {
    format!("{:.1} h", seconds / 3600.0)
}

/// The text of the file `--write` updates; empty when it does not exist yet.
fn read_destination(path: &Path) -> Result<String> {
    match fs::read_to_string(path) {
        Ok(s) => Ok(s),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(String::new()),
        Err(e) => Err(e).with_context(|| {
            format!("cannot read {} (--write updates a Markdown file in place)", path.display())
        }),
    }
}

/// `old` (the text of `path`) with its marked section replaced by `table`, or one appended.
fn splice(path: &Path, old: &str, table: &str) -> Result<String> {
    let section = format!("{BEGIN}\n{table}{END}");
    Ok(match (old.find(BEGIN), old.find(END)) {
        (Some(b), Some(e)) if b < e => format!("{}{section}{}", &old[..b], &old[e + END.len()..]),
        (None, None) => {
            let sep = if old.is_empty() || old.ends_with("\n\n") { "" } else { "\n" };
            format!("{old}{sep}## The report's Table 7.1 on this machine\n\n{section}\n")
        }
        _ => bail!(
            "{} has only one of the markers `{BEGIN}` and `{END}`; restore or remove both",
            path.display()
        ),
    })
}

/// Fails now if [`write_section`] would fail later: the file must be readable with its
/// markers in order, and a temporary file must be creatable beside it (the final write
/// creates one there and renames it over the file).
fn check_destination(path: &Path) -> Result<()> {
    splice(path, &read_destination(path)?, "")?;
    // Dropped at once: the probe is removed.
    durable::AtomicFile::create(path).with_context(|| {
        format!(
            "cannot write {}; check that its folder exists and is writable, or choose another \
             --write FILE",
            path.display()
        )
    })?;
    Ok(())
}

/// Replaces the marked section of `path` with `table` (or appends one), atomically: a crash
/// or a full disk leaves the old file, and no temporary file.
fn write_section(path: &Path, table: &str) -> Result<()> {
    let new = splice(path, &read_destination(path)?, table)?;
    durable::write(path, new.as_bytes())
        .with_context(|| format!("cannot write {}", path.display()))?;
    Ok(())
}

fn cpu_model() -> String {
    fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, m)| m.trim().to_string())
        })
        .unwrap_or_else(|| "an unknown CPU".into())
}

/// Today's date (UTC) as YYYY-MM-DD.
fn today() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let (y, m, d) = civil_from_days((secs / 86_400) as i64);
    format!("{y:04}-{m:02}-{d:02}")
}

/// The proleptic Gregorian date of a day count since 1970-01-01 (Howard Hinnant's algorithm).
fn civil_from_days(z: i64) -> (i64, u32, u32) {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    let y = yoe + era * 400 + (m <= 2) as i64;
    (y, m, d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dates_are_civil() {
        assert_eq!(civil_from_days(0), (1970, 1, 1));
        assert_eq!(civil_from_days(11_016), (2000, 2, 29));
        assert_eq!(civil_from_days(20_800), (2026, 12, 13));
    }

    #[test]
    fn the_section_is_replaced_in_place_and_appended_once() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("BENCHMARKS.md");
        fs::write(&path, "# Benchmarks\n\nintro\n").unwrap();
        write_section(&path, "first table\n").unwrap();
        write_section(&path, "second table\n").unwrap();
        let text = fs::read_to_string(&path).unwrap();
        assert!(text.starts_with("# Benchmarks\n\nintro\n"), "{text}");
        assert!(text.contains("second table") && !text.contains("first table"), "{text}");
        assert_eq!(text.matches(BEGIN).count(), 1);
        assert_eq!(text.matches("Table 7.1").count(), 1);
        fs::write(&path, format!("x\n{BEGIN}\nno end\n")).unwrap();
        assert!(write_section(&path, "t\n").is_err());
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1, "no temporary file is left");
    }

    #[test]
    fn a_destination_that_cannot_be_written_is_found_before_the_benchmarks() {
        let dir = tempfile::tempdir().unwrap();
        let good = dir.path().join("BENCHMARKS.md");
        check_destination(&good).unwrap();
        assert!(!good.exists(), "the check writes nothing");
        fs::write(&good, "# Benchmarks\n").unwrap();
        check_destination(&good).unwrap();
        assert_eq!(fs::read_to_string(&good).unwrap(), "# Benchmarks\n");
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1, "the probe is removed");

        // Refusals that hold for root too: a missing folder, a folder below a regular file,
        // a folder instead of a file.
        let missing = dir.path().join("missing").join("BENCHMARKS.md");
        let msg = format!("{:#}", check_destination(&missing).unwrap_err());
        assert!(msg.contains("cannot write") && msg.contains("--write FILE"), "{msg}");
        for unreadable in [good.join("BENCHMARKS.md"), dir.path().to_path_buf()] {
            let msg = format!("{:#}", check_destination(&unreadable).unwrap_err());
            assert!(msg.contains("cannot read"), "{msg}");
        }
        fs::write(&good, format!("{END}\n{BEGIN}\n")).unwrap();
        let msg = format!("{:#}", check_destination(&good).unwrap_err());
        assert!(msg.contains("only one of the markers"), "{msg}");
    }

    #[test]
    fn the_table_projects_run_times_for_training_only() {
        let args = ReportArgs {
            env_steps: 10,
            learning_starts: 32,
            train_steps: 10,
            no_reference: true,
            json: false,
            write: None,
        };
        let rows = [
            Row {
                name: "Environment only",
                ours: 2000.0,
                reference: Some(1000.0),
                projected: false,
            },
            Row { name: "Full DQN", ours: 250.0, reference: None, projected: true },
        ];
        let t = markdown(&rows, "v", &args);
        assert!(t.contains("| Environment only | atari-dqn | 2000 | 500 s | — | — |"), "{t}");
        assert!(t.contains("| Full DQN | atari-dqn | 250 | 4000 s | 5.6 h | 11.1 h |"), "{t}");
        assert!(t.contains("Environment only 2.00x"), "{t}");
        assert!(
            !t.contains("Full DQN 0") && !t.contains("x, Full DQN"),
            "no ratio without a reference: {t}"
        );
    }
}
