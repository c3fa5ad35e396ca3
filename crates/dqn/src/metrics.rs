//! The run's logs: `metrics.csv` and a TensorBoard event file with the same scalars.
//!
//! `metrics.csv` has one header and two kinds of rows, told apart by the `kind` column:
//!
//! | kind | step | return | length | epsilon | loss | mean_q | steps_per_s | wall_time |
//! |---|---|---|---|---|---|---|---|---|
//! | `game`: a finished game | env steps so far | raw score | agent steps | ε | | | | seconds |
//! | `train`: every `log_every_updates` updates | env steps so far | | | ε | mean loss | mean Q(s, a) | env steps/s since the last row | seconds |
//!
//! A game's `return` is its raw score and `length` the steps of the environment right under
//! `RecordEpisodeStatistics`, as CleanRL's `episodic_return` and `episodic_length` are: emulated
//! frames for the NoFrameskip presets (`cleanrl`, `sb3`), 4-frame steps for the v5 ones
//! (`report`, `gymnasium`). `step` counts agent steps over all environments.
//!
//! The TensorBoard tags are CleanRL's: `charts/episodic_return`, `charts/episodic_length`,
//! `charts/epsilon`, `losses/td_loss`, `losses/q_values`, `charts/SPS`.

use std::fmt::Write as _;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use std::time::{Duration, Instant};

use crate::tensorboard::{cut_for_append, open_for_append, EventWriter};
use crate::DqnError;

pub const CSV_HEADER: &str = "kind,step,return,length,epsilon,loss,mean_q,steps_per_s,wall_time\n";

/// Rows reach the files at least this often, so that `plot`, `tail -f` and TensorBoard follow
/// a running run even when its `train` rows are far apart (a write each time, no fsync).
pub const FLUSH_EVERY: Duration = Duration::from_secs(2);

/// The CSV and event writers of one run directory.
pub struct Metrics {
    csv_path: PathBuf,
    csv: BufWriter<File>,
    events: EventWriter,
    line: String,
    flush_every: Duration,
    /// When the rows last reached the files; `None` before the first row.
    last_flush: Option<Instant>,
    /// The lengths to cut the files to before the first row of a resumed run.
    cut_to: Option<(u64, u64)>,
}

impl Metrics {
    /// New files in `dir`.
    pub fn create(dir: &Path, wall_time: f64) -> Result<Metrics, DqnError> {
        let csv_path = dir.join("metrics.csv");
        let file = File::create(&csv_path).map_err(DqnError::io(&csv_path))?;
        let mut csv = BufWriter::new(file);
        csv.write_all(CSV_HEADER.as_bytes()).map_err(DqnError::io(&csv_path))?;
        let events = EventWriter::create(dir, wall_time)?;
        let mut m = Metrics::with(csv_path, csv, events, None);
        m.flush()?;
        m.last_flush = None;
        Ok(m)
    }

    fn with(
        csv_path: PathBuf,
        csv: BufWriter<File>,
        events: EventWriter,
        cut_to: Option<(u64, u64)>,
    ) -> Metrics {
        Metrics {
            csv_path,
            csv,
            events,
            line: String::with_capacity(256),
            flush_every: FLUSH_EVERY,
            last_flush: None,
            cut_to,
        }
    }

    /// The files of `dir`, to be continued from the lengths a checkpoint recorded. Nothing is
    /// changed until [`Metrics::cut`], so that a resume refused later leaves the logs as they
    /// were.
    pub fn resume(
        dir: &Path,
        csv_len: u64,
        events_file: &str,
        events_len: u64,
    ) -> Result<Metrics, DqnError> {
        let csv_path = dir.join("metrics.csv");
        let csv = BufWriter::new(open_for_append(&csv_path, csv_len)?);
        let events = EventWriter::resume(&dir.join(events_file), events_len)?;
        Ok(Metrics::with(csv_path, csv, events, Some((csv_len, events_len))))
    }

    /// Drops the rows written after the checkpoint a resume continues from.
    pub fn cut(&mut self) -> Result<(), DqnError> {
        if let Some((csv_len, events_len)) = self.cut_to.take() {
            cut_for_append(self.csv.get_mut(), &self.csv_path, csv_len)?;
            self.events.cut(events_len)?;
        }
        Ok(())
    }

    /// How often rows reach the files at least (tests shorten it).
    pub fn set_flush_every(&mut self, every: Duration) {
        self.flush_every = every;
    }

    /// Flushes both files when [`Metrics::set_flush_every`]'s interval has passed since the
    /// last flush, or at the first row.
    fn flush_if_due(&mut self) -> Result<(), DqnError> {
        if self.last_flush.is_some_and(|t| t.elapsed() < self.flush_every) {
            return Ok(());
        }
        self.flush()
    }

    fn flush(&mut self) -> Result<(), DqnError> {
        self.csv.flush().map_err(DqnError::io(&self.csv_path))?;
        self.events.flush()?;
        self.last_flush = Some(Instant::now());
        Ok(())
    }

    pub fn events_file(&self) -> String {
        self.events.path().file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default()
    }

    pub fn game(
        &mut self,
        wall: f64,
        step: u64,
        score: f64,
        length: u64,
        epsilon: f64,
    ) -> Result<(), DqnError> {
        self.line.clear();
        let _ = writeln!(self.line, "game,{step},{score},{length},{epsilon},,,,{wall:.3}");
        self.csv.write_all(self.line.as_bytes()).map_err(DqnError::io(&self.csv_path))?;
        self.events.scalars(
            wall,
            step,
            &[
                ("charts/episodic_return", score as f32),
                ("charts/episodic_length", length as f32),
                ("charts/epsilon", epsilon as f32),
            ],
        )?;
        self.flush_if_due()
    }

    pub fn train(
        &mut self,
        wall: f64,
        step: u64,
        epsilon: f64,
        loss: f64,
        mean_q: f64,
        steps_per_s: f64,
    ) -> Result<(), DqnError> {
        self.line.clear();
        let _ = writeln!(
            self.line,
            "train,{step},,,{epsilon},{loss},{mean_q},{steps_per_s:.1},{wall:.3}"
        );
        self.csv.write_all(self.line.as_bytes()).map_err(DqnError::io(&self.csv_path))?;
        self.events.scalars(
            wall,
            step,
            &[
                ("losses/td_loss", loss as f32),
                ("losses/q_values", mean_q as f32),
                ("charts/SPS", steps_per_s as f32),
            ],
        )?;
        // These rows come every `log_every_updates` updates: the moment to let `plot`, `tail`
        // and TensorBoard see a running run (a write each, no fsync).
        self.flush()
    }

    /// Flushes and syncs both files; returns their lengths (CSV, events).
    pub fn sync(&mut self) -> Result<(u64, u64), DqnError> {
        self.flush()?;
        let f = self.csv.get_ref();
        f.sync_data().map_err(DqnError::io(&self.csv_path))?;
        let csv_len = f.metadata().map_err(DqnError::io(&self.csv_path))?.len();
        Ok((csv_len, self.events.sync()?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn train_rows_reach_the_files_at_once_for_a_run_being_watched() {
        let dir = tempfile::tempdir().unwrap();
        let mut m = Metrics::create(dir.path(), 1.0).unwrap();
        m.game(2.0, 10, 3.0, 120, 0.9).unwrap();
        m.train(3.0, 40, 0.8, 0.25, 1.5, 99.0).unwrap();
        let csv = std::fs::read_to_string(dir.path().join("metrics.csv")).unwrap();
        assert_eq!(
            csv,
            format!("{CSV_HEADER}game,10,3,120,0.9,,,,2.000\ntrain,40,,,0.8,0.25,1.5,99.0,3.000\n")
        );
        let events = crate::tensorboard::read_events(&dir.path().join(m.events_file())).unwrap();
        let sps = events.iter().find(|e| e.step == 40).expect("the train row's event");
        assert!(sps.scalars.contains(&("charts/SPS".to_string(), 99.0)), "{:?}", sps.scalars);
    }

    /// A run whose `train` rows are far apart (few updates, a long checkpoint interval) still
    /// shows its games: the first row at once, later ones within the flush interval.
    #[test]
    fn game_rows_reach_the_files_without_train_rows() {
        let dir = tempfile::tempdir().unwrap();
        let csv = dir.path().join("metrics.csv");
        let mut m = Metrics::create(dir.path(), 1.0).unwrap();
        m.game(2.0, 10, 3.0, 120, 0.9).unwrap();
        let rows = |p: &Path| std::fs::read_to_string(p).unwrap().lines().count();
        assert_eq!(rows(&csv), 2, "header and the first game");
        m.set_flush_every(Duration::from_secs(3600));
        m.game(3.0, 20, 4.0, 130, 0.9).unwrap();
        assert_eq!(rows(&csv), 2, "within the interval the row waits in the buffer");
        m.set_flush_every(Duration::ZERO);
        m.game(4.0, 30, 5.0, 140, 0.9).unwrap();
        assert_eq!(rows(&csv), 4);
        let events = crate::tensorboard::read_events(&dir.path().join(m.events_file())).unwrap();
        assert!(events.iter().any(|e| e.step == 30), "{events:?}");
    }

    /// A resume's files stay as they were until `cut`, then continue from the recorded lengths.
    #[test]
    fn a_resume_changes_the_logs_only_when_cut() {
        let dir = tempfile::tempdir().unwrap();
        let mut m = Metrics::create(dir.path(), 1.0).unwrap();
        m.game(2.0, 10, 3.0, 120, 0.9).unwrap();
        let (csv_len, events_len) = m.sync().unwrap();
        m.game(3.0, 20, 4.0, 130, 0.9).unwrap();
        m.sync().unwrap();
        let events = m.events_file();
        drop(m);
        let csv = dir.path().join("metrics.csv");
        let before = std::fs::read(&csv).unwrap();
        let mut r = Metrics::resume(dir.path(), csv_len, &events, events_len).unwrap();
        assert_eq!(std::fs::read(&csv).unwrap(), before);
        r.cut().unwrap();
        r.game(5.0, 30, 6.0, 140, 0.9).unwrap();
        r.sync().unwrap();
        let text = std::fs::read_to_string(&csv).unwrap();
        assert_eq!(
            text,
            format!("{CSV_HEADER}game,10,3,120,0.9,,,,2.000\ngame,30,6,140,0.9,,,,5.000\n")
        );
        let too_long = Metrics::resume(dir.path(), 1 << 30, &events, events_len);
        assert!(too_long.is_err());
    }
}
