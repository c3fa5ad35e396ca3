//! The Slurm backend: the sweep as one `sbatch` job array, one array task per run.
//!
//! Each task runs `atari-dqn sweep SPEC --task I` as a job step (`srun`), which trains run I
//! (or resumes it) and evaluates it, exactly as the local backend does. Preemption: Slurm's
//! SIGTERM (preemption, `scancel --signal=TERM`, or the warning `--signal=TERM@120` gives
//! before the time limit) reaches the step, whose `train` finishes its step, writes a
//! checkpoint and exits with 143; the batch script then requeues its own task (`scontrol
//! requeue`, allowed by `--requeue`), and the requeued task's `sweep --task` resumes the run
//! from that checkpoint.

use std::path::Path;
use std::process::Command;

use crate::{Spec, State, SweepError};

/// `sbatch` options passed through.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SlurmOptions {
    pub partition: Option<String>,
    /// Per task (`--time`, as sbatch takes it: `HH:MM:SS`, `D-HH`, minutes).
    pub time: Option<String>,
    pub cpus_per_task: Option<u32>,
    /// Per node (`--mem`, as sbatch takes it: `16G`).
    pub mem: Option<String>,
    /// Tasks running at once (the array's `%N`); all at once when `None`.
    pub jobs: Option<usize>,
}

/// Quotes a word for the shell.
fn quote(s: &str) -> String {
    if !s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || "/._-=+:,@%".contains(c)) {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', "'\\''"))
    }
}

/// The batch script for the runs of `spec` that are not finished (`None` when all are).
/// `exe` is the `atari-dqn` binary the tasks run; `spec_path` the spec as the nodes see it.
pub fn script(spec: &Spec, spec_path: &Path, exe: &Path, options: &SlurmOptions) -> Option<String> {
    let todo: Vec<usize> = spec
        .runs()
        .iter()
        .filter(|r| !matches!(crate::state_of(spec, r), State::Finished))
        .map(|r| r.index)
        .collect();
    if todo.is_empty() {
        return None;
    }
    let mut array = ranges(&todo);
    if let Some(n) = options.jobs {
        array.push_str(&format!("%{n}"));
    }
    let records = spec.records();
    let cpus = options.cpus_per_task.unwrap_or(spec.threads_per_run() as u32);
    let mut s = String::new();
    s.push_str("#!/bin/bash\n");
    s.push_str(&format!(
        "# atari-dqn sweep {}: one array task per run not yet finished.\n",
        spec_path.display()
    ));
    s.push_str("#SBATCH --job-name=atari-dqn-sweep\n");
    s.push_str(&format!("#SBATCH --array={array}\n"));
    s.push_str(&format!("#SBATCH --cpus-per-task={cpus}\n"));
    if let Some(p) = &options.partition {
        s.push_str(&format!("#SBATCH --partition={p}\n"));
    }
    if let Some(t) = &options.time {
        s.push_str(&format!("#SBATCH --time={t}\n"));
    }
    if let Some(m) = &options.mem {
        s.push_str(&format!("#SBATCH --mem={m}\n"));
    }
    s.push_str("#SBATCH --requeue\n");
    // SIGTERM to the step two minutes before the time limit: a checkpoint, then a requeue.
    s.push_str("#SBATCH --signal=TERM@120\n");
    s.push_str("#SBATCH --open-mode=append\n");
    s.push_str(&format!("#SBATCH --output={}/slurm-%A_%a.out\n", records.display()));
    s.push_str(
        "\n# A SIGTERM for the batch script itself (preemption signals every process) must not end\n\
         # it before the run has checkpointed: it waits for srun, then requeues.\n\
         trap 'echo \"atari-dqn sweep: SIGTERM; waiting for the run to checkpoint\"' TERM\n\n",
    );
    s.push_str(&format!(
        "srun --ntasks=1 {} sweep {} --task \"$SLURM_ARRAY_TASK_ID\"\nstatus=$?\n",
        quote(&exe.to_string_lossy()),
        quote(&spec_path.to_string_lossy())
    ));
    s.push_str(
        "case $status in\n\
         \x20 129|130|143)\n\
         \x20   # Stopped by a signal with a checkpoint written: run again, resuming.\n\
         \x20   echo \"atari-dqn sweep: task $SLURM_ARRAY_TASK_ID stopped (status $status); requeueing\"\n\
         \x20   scontrol requeue \"${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID}\"\n\
         \x20   exit 0\n\
         \x20   ;;\n\
         esac\n\
         exit $status\n",
    );
    Some(s)
}

/// `0-3,5,7-8`: the indices as sbatch's `--array` takes them.
fn ranges(indices: &[usize]) -> String {
    let mut parts = Vec::new();
    let mut i = 0;
    while i < indices.len() {
        let start = indices[i];
        let mut end = start;
        while i + 1 < indices.len() && indices[i + 1] == end + 1 {
            i += 1;
            end = indices[i];
        }
        parts.push(if start == end { start.to_string() } else { format!("{start}-{end}") });
        i += 1;
    }
    parts.join(",")
}

/// Writes the script to `ROOT/.sweep/sweep.sbatch` and submits it; the job id.
pub fn submit(spec: &Spec, script: &str) -> Result<String, SweepError> {
    let records = spec.records();
    std::fs::create_dir_all(&records).map_err(SweepError::io(&records))?;
    let path = records.join("sweep.sbatch");
    durable::write(&path, script.as_bytes()).map_err(SweepError::io(&path))?;
    let out = Command::new("sbatch").arg("--parsable").arg(&path).output().map_err(|e| {
        SweepError::Run(format!(
            "cannot run sbatch ({e}): is Slurm installed here? `--dry-run` prints the script, \
             {} holds it",
            path.display()
        ))
    })?;
    if !out.status.success() {
        return Err(SweepError::Run(format!(
            "sbatch refused {}: {}",
            path.display(),
            String::from_utf8_lossy(&out.stderr).trim()
        )));
    }
    let id = String::from_utf8_lossy(&out.stdout).trim().to_string();
    Ok(id.split(';').next().unwrap_or("").to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn array_ranges_and_quoting() {
        assert_eq!(ranges(&[0, 1, 2, 3, 5, 7, 8]), "0-3,5,7-8");
        assert_eq!(ranges(&[4]), "4");
        assert_eq!(quote("/usr/bin/atari-dqn"), "/usr/bin/atari-dqn");
        assert_eq!(quote("/my dir/it's"), "'/my dir/it'\\''s'");
    }
}
