//! Checkpoints and resume: `state.json` (everything the loop keeps between steps), the best
//! and last models with their records, and picking up a run from its newest checkpoint that
//! verifies (see the module docs of [`crate::trainer`] for the files and what a resume
//! restores).

use super::*;

pub(super) const STATE_FORMAT: u32 = 1;

/// `best.json` and `model.json`: what the model file beside them is, with its digest.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub(super) struct ModelRecord {
    #[serde(skip_serializing_if = "Option::is_none")]
    score: Option<f64>,
    step: u64,
    #[serde(skip_serializing_if = "Option::is_none")]
    games: Option<u64>,
    file: FileDigest,
}

/// Everything in `state.json`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub(super) struct TrainerState {
    format: u32,
    step: u64,
    updates: u64,
    learn_base: u64,
    games: u64,
    rng: Rng,
    replay_rng: Rng,
    /// The noise generator of noisy networks; absent in checkpoints of runs without one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    noise_rng: Option<Rng>,
    /// The current observations of all environments, hex.
    obs: String,
    prev_lives: Vec<Option<i32>>,
    scores: Vec<f64>,
    best: Option<Best>,
    loss_sum: f64,
    q_sum: f64,
    row_updates: u64,
    metrics_len: u64,
    events_file: String,
    events_len: u64,
    env_saved: bool,
    replay_saved: bool,
    threads: usize,
    /// The matrix-product path that trained (see `qnet::kernels`); empty in older checkpoints.
    #[serde(default)]
    kernels: String,
    /// [`Config::fixed_keys_toml`] of the run; absent in older checkpoints.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    fixed_keys: Option<String>,
}

pub(super) fn hex(bytes: &[u8]) -> String {
    const DIGITS: &[u8; 16] = b"0123456789abcdef";
    let mut s = String::with_capacity(2 * bytes.len());
    for b in bytes {
        s.push(DIGITS[(b >> 4) as usize] as char);
        s.push(DIGITS[(b & 15) as usize] as char);
    }
    s
}

pub(super) fn unhex(s: &str) -> Option<Vec<u8>> {
    let d = |c: u8| (c as char).to_digit(16).map(|v| v as u8);
    s.as_bytes().chunks(2).map(|p| Some(d(p[0])? << 4 | d(*p.get(1)?)?)).collect()
}

/// The checkpoint `latest` names when it has no manifest at all and is the only reason no
/// checkpoint verifies: a run of an atari-dqn from before checkpoint manifests, whose `latest`
/// was always its one complete checkpoint (newer ones are published only with a manifest).
pub(super) fn legacy_latest<'a>(
    damaged: &'a [(checkpoint::Entry, checkpoint::Damage)],
    latest: &Result<String, String>,
) -> Option<&'a checkpoint::Entry> {
    let name = latest.as_ref().ok()?;
    let (entry, damage) = damaged.first()?;
    let without_manifest = damage.file == checkpoint::MANIFEST
        && !entry.path.join(checkpoint::MANIFEST).exists()
        && entry.path.join(checkpoint::STATE).is_file();
    (entry.name == *name && without_manifest).then_some(entry)
}

/// What `checkpoints/latest` names, or why it names nothing usable.
pub(super) fn read_latest(root: &Path) -> Result<String, String> {
    let path = root.join("latest");
    let text = match std::fs::read(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Err("is missing".into()),
        Err(e) => return Err(format!("cannot be read ({e})")),
    };
    let name = String::from_utf8_lossy(&text).trim().to_string();
    if checkpoint::step_of(&name).is_none() || !root.join(&name).is_dir() {
        let shown: String = name.chars().take(40).collect();
        return Err(format!("is damaged (it names `{shown}`, which is no checkpoint)"));
    }
    Ok(name)
}

pub(super) fn state_err(path: &Path, message: impl Into<String>) -> DqnError {
    DqnError::Checkpoint { path: path.to_path_buf(), message: message.into() }
}

impl<E: TrainingEnv> Trainer<E> {
    /// Continues the run in `dir` from its newest checkpoint that verifies, with `overrides`
    /// applied to its config (e.g. `total_steps=N` to extend it). `make_env` builds the
    /// environments from the resolved config; `note` hears what will not be exact and which
    /// checkpoints were passed over. Nothing in `dir` changes unless the resume goes ahead.
    pub fn resume(
        dir: &Path,
        overrides: &[String],
        make_env: impl FnOnce(&Config) -> Result<E, DqnError>,
        note: &mut dyn FnMut(&str),
    ) -> Result<Trainer<E>, DqnError> {
        let config_path = RunDir::new(dir).config();
        if !config_path.exists() {
            return Err(DqnError::RunDir {
                path: dir.to_path_buf(),
                message: "has no config.toml: it is not a run directory (a run is started with \
                          `train --run-dir DIR`)"
                    .into(),
            });
        }
        let lock = lock_run_dir(dir)?;
        let text = std::fs::read_to_string(&config_path).map_err(DqnError::io(&config_path))?;
        let saved = Config::from_toml(&text).map_err(|e| {
            state_err(
                &config_path,
                format!(
                    "is damaged ({e}); repair it, or start afresh with `train --run-dir {} \
                     --restart`",
                    dir.display()
                ),
            )
        })?;
        let mut config = saved.clone();
        config.apply_overrides(overrides)?;
        let diff = config.differences(&saved);
        if let Some(k) = diff.keys().find(|k| config::key(k).is_some_and(|k| k.fixed_on_resume)) {
            return Err(DqnError::Config(format!(
                "`{k}` cannot change when resuming (the saved state depends on it); keys fixed for \
                 a run: {}",
                config::fixed_on_resume().join(", ")
            )));
        }
        // A schedule given as a fraction of the run keeps the span it had: extending a run
        // must not send ε back up.
        if let Some(f) = saved.exploration_fraction.filter(|_| {
            config.total_steps != saved.total_steps
                && config.exploration_fraction == saved.exploration_fraction
        }) {
            let steps = (f * saved.total_steps as f64).round() as u64;
            config.exploration_fraction = None;
            config.exploration_steps = Some(steps);
            config.validate()?;
            note(&format!(
                "total_steps changed from {}: epsilon keeps its schedule, exploration_fraction \
                 {f} of those steps, now written as exploration_steps = {steps}",
                saved.total_steps
            ));
        }
        // So does prioritized replay's β, annealed over the run unless given in steps.
        if config.prioritized
            && config.total_steps != saved.total_steps
            && config.priority_beta_steps.is_none()
        {
            config.priority_beta_steps = Some(saved.total_steps);
            config.validate()?;
            note(&format!(
                "total_steps changed from {}: prioritized replay's beta keeps its schedule, \
                 written as priority_beta_steps = {}",
                saved.total_steps, saved.total_steps
            ));
        }
        let root = RunDir::new(dir).checkpoints();
        let latest = read_latest(&root);
        let (chosen, skipped) = match checkpoint::choose(&root) {
            Ok(Some(choice)) => (choice.entry, choice.skipped),
            Ok(None) => {
                note(&format!(
                    "{} has no checkpoint (the run was stopped before its first one, at \
                     checkpoint_every = {} steps): it starts again from step 0 with its saved \
                     configuration",
                    dir.display(),
                    saved.checkpoint_every
                ));
                let env = make_env(&config)?;
                clear_run_files(dir)?;
                return Trainer::start(config, env, dir, lock);
            }
            Err(damaged) if legacy_latest(&damaged, &latest).is_some() => {
                let entry = legacy_latest(&damaged, &latest).expect("just matched").clone();
                note(&format!(
                    "checkpoint {} was written by an atari-dqn without checksums: resuming from \
                     it unverified (the checkpoints from now on have manifests)",
                    entry.name
                ));
                (entry, Vec::new())
            }
            Err(damaged) => {
                let list: Vec<String> =
                    damaged.iter().map(|(e, d)| format!("{}: {d}", e.name)).collect();
                return Err(state_err(
                    &root,
                    format!(
                        "holds no checkpoint that can be resumed ({}); start the run afresh \
                         with `train --run-dir {} --restart`",
                        list.join("; "),
                        dir.display()
                    ),
                ));
            }
        };
        for (entry, damage) in &skipped {
            note(&format!(
                "checkpoint {} cannot be used ({damage}); resuming from the older {} instead",
                entry.name, chosen.name
            ));
        }
        match &latest {
            Err(why) => {
                note(&format!("{}: {why}; using {}", root.join("latest").display(), chosen.name))
            }
            Ok(name) if *name != chosen.name && skipped.is_empty() => note(&format!(
                "{} names {name}, but {} is newer and complete (the run stopped before naming \
                 it); resuming from it",
                root.join("latest").display(),
                chosen.name
            )),
            Ok(_) => {}
        }
        let ckpt = chosen.path.clone();
        let state_path = ckpt.join(checkpoint::STATE);
        let bytes = std::fs::read(&state_path).map_err(DqnError::io(&state_path))?;
        let state: TrainerState = serde_json::from_slice(&bytes)
            .map_err(|e| state_err(&state_path, format!("is not a trainer state: {e}")))?;
        if state.format != STATE_FORMAT {
            return Err(state_err(
                &state_path,
                format!("has format {}, this build reads {STATE_FORMAT}", state.format),
            ));
        }
        // Names are derived, never paths: a state naming another file is damaged (or
        // hostile), and resuming from it would write outside the run directory.
        if !crate::tensorboard::is_events_file_name(&state.events_file) {
            return Err(state_err(
                &state_path,
                format!(
                    "names the event file {:?}, which is not a TensorBoard event file's name in \
                     the run directory",
                    state.events_file
                ),
            ));
        }
        // Every field against the rest of the checkpoint: a resealed state is not trusted.
        if state.step != chosen.step {
            return Err(state_err(
                &state_path,
                format!(
                    "holds step {}, but it is the checkpoint of step {}",
                    state.step, chosen.step
                ),
            ));
        }
        if !state.kernels.is_empty() && qnet::kernels::Kernels::from_name(&state.kernels).is_none()
        {
            let names: Vec<&str> = qnet::kernels::Kernels::ALL.iter().map(|k| k.name()).collect();
            return Err(state_err(
                &state_path,
                format!(
                    "names the matrix-product path {:?}, which is none of {}",
                    state.kernels,
                    names.join(", ")
                ),
            ));
        }
        if state.metrics_len < crate::metrics::CSV_HEADER.len() as u64 || state.events_len == 0 {
            return Err(state_err(
                &state_path,
                format!(
                    "records metrics.csv as {} bytes and the event file as {}: shorter than what \
                     a run writes before its first checkpoint",
                    state.metrics_len, state.events_len
                ),
            ));
        }
        // config.toml is outside the checksums: its fixed keys must be those the run had.
        if let Some(fixed) = &state.fixed_keys {
            let changed = saved.fixed_key_differences(fixed);
            if !changed.is_empty() {
                let list: Vec<String> = changed
                    .iter()
                    .map(|(k, (now, then))| format!("{k} = {now}, the run's {then}"))
                    .collect();
                return Err(state_err(
                    &config_path,
                    format!(
                        "was changed after the run wrote it ({}): these keys are fixed for a run; \
                         put back the run's values",
                        list.join("; ")
                    ),
                ));
            }
        }
        if state.step >= config.total_steps {
            return Err(DqnError::RunDir {
                path: dir.to_path_buf(),
                message: format!(
                    "is already at step {} of total_steps = {}; resume with --set \
                     total_steps=N (N larger) to extend it",
                    state.step, config.total_steps
                ),
            });
        }
        if state.prev_lives.len() != config.num_envs {
            return Err(state_err(
                &state_path,
                format!(
                    "holds the lives of {} environments, the run has num_envs = {}",
                    state.prev_lives.len(),
                    config.num_envs
                ),
            ));
        }
        let env = make_env(&config)?;
        let metrics =
            || Metrics::resume(dir, state.metrics_len, &state.events_file, state.events_len);
        let mut t = Trainer::build(config, env, dir, lock, metrics)?;
        t.learner.load(&ckpt)?;
        if t.learner.updates() != state.updates {
            return Err(state_err(&ckpt, "the optimizer's step count does not match state.json"));
        }
        if state.scores.len() > t.stats.scores.capacity() {
            return Err(state_err(&state_path, "holds more recent scores than the run keeps"));
        }
        t.step = state.step;
        t.learn_base = state.learn_base;
        t.rng = state.rng;
        if let Some(noise_rng) = &state.noise_rng {
            t.noise_rng.clone_from(noise_rng);
        }
        t.stats.games = state.games;
        t.stats.scores.extend(state.scores.iter().copied());
        t.stats.best = state.best.clone();
        t.stats.loss_sum = state.loss_sum;
        t.stats.q_sum = state.q_sum;
        t.stats.row_updates = state.row_updates;
        t.stats.row_step = state.step;
        if let Some(best) = &t.stats.best {
            let path = RunDir::new(dir).best();
            let loaded = checkpoint::verify_model_file(&path)
                .and_then(|verified| {
                    if verified {
                        Ok(())
                    } else {
                        Err("has no record in best.json to check it against".into())
                    }
                })
                .and_then(|()| t.best_net.load(&path).map_err(|e| e.to_string()));
            if let Err(why) = loaded {
                note(&format!(
                    "{} {why}: it is a copy kept for evaluation, so the run goes on and writes \
                     a new one at the next finished game (the record of {} at step {} is \
                     dropped)",
                    path.display(),
                    best.score,
                    best.step
                ));
                t.stats.best = None;
            }
        }
        let kernels = qnet::kernels::active().name();
        if !state.kernels.is_empty() && state.kernels != kernels {
            note(&format!(
                "the matrix products ran on the {} path and now run on {kernels}: they round \
                 differently, so the continuation differs from the original run at float \
                 rounding (ATARI_DQN_KERNELS={} resumes it exactly)",
                state.kernels, state.kernels
            ));
        }
        if state.threads != t.config.threads {
            note(&format!(
                "threads changed from {} to {}: updates sum gradients in another order, so the \
                 continuation differs from the original run at float rounding",
                state.threads, t.config.threads
            ));
        }
        let mut exact_env = false;
        if state.env_saved {
            let path = ckpt.join("env.bin");
            let bytes = std::fs::read(&path).map_err(DqnError::io(&path))?;
            t.env.load_state(&bytes)?;
            let obs = unhex(&state.obs).filter(|o| o.len() == t.obs.len()).ok_or_else(|| {
                state_err(&state_path, "the saved observations do not fit this environment")
            })?;
            t.obs.copy_from_slice(&obs);
            t.prev_lives.clone_from(&state.prev_lives);
            exact_env = true;
        }
        let replay_path = ckpt.join(checkpoint::REPLAY);
        if state.replay_saved && exact_env {
            let file = std::fs::File::open(&replay_path).map_err(DqnError::io(&replay_path))?;
            t.replay
                .load(&mut std::io::BufReader::with_capacity(8 << 20, file))
                .map_err(|m| state_err(&replay_path, m))?;
        } else {
            // A fresh memory: same sampling stream, new episodes or the current observations.
            let mut replay = ReplayMemory::with_options(
                t.layout,
                t.config.buffer_size,
                t.num_envs,
                state.replay_rng.clone(),
                t.config.replay_options(),
            )?;
            std::mem::swap(&mut t.replay, &mut replay);
            t.learn_base = t.step;
            if exact_env {
                let len = t.layout.obs_len();
                for i in 0..t.num_envs {
                    t.replay.begin(i, &t.obs[i * len..(i + 1) * len])?;
                }
            }
            note(&format!(
                "the checkpoint has no replay memory{}: it starts empty and updates pause for {} \
                 steps while it refills, so this continuation is not the uninterrupted run \
                 (start runs with --save-replay for exact resumes)",
                if state.replay_saved { " usable without the environments' state" } else { "" },
                t.config.learning_starts
            ));
        }
        if !exact_env {
            let seed = t.config.seed.wrapping_add(t.step);
            t.start_episodes(seed)?;
            note(&format!(
                "the checkpoint has no environment state (this environment cannot save it): the \
                 environments start new games seeded with {seed}, and the games in progress are \
                 not logged"
            ));
        }
        // Every check has passed: from here on the directory changes. The logs lose what was
        // written after the checkpoint; what a crash left half-written goes.
        t.metrics.cut()?;
        if t.config != saved {
            // TensorBoard keeps a run's first HParams; the new keys are shown as text.
            t.metrics.config_text(wall_time(), t.step, &t.config)?;
        }
        checkpoint::remove_leftovers(&root)?;
        durable::remove_stale_temps(dir, durable::Stale::AllButOurs).map_err(DqnError::io(dir))?;
        if let Some(video) = &t.video {
            video.remove_leftovers()?;
            // The checkpoint is written before the video of its step: if that video is
            // missing, the run stopped (or failed) while recording it.
            let before = t.step.saturating_sub(t.num_envs as u64);
            let due = t.step / t.config.video_every > before / t.config.video_every;
            t.video_owed = due && !video.exists(t.step);
        }
        t.last_checkpoint = Some((t.step, ckpt));
        write_bytes_atomic(&config_path, t.config.to_toml().as_bytes())?;
        Ok(t)
    }

    pub(super) fn flush_best(&mut self) -> Result<(), DqnError> {
        if let (true, Some(best)) = (self.stats.best_dirty, &self.stats.best) {
            let digest = self.best_net.save(&RunDir::new(&self.dir).best())?;
            let record = ModelRecord {
                score: Some(best.score),
                step: best.step,
                games: Some(best.games),
                file: digest.into(),
            };
            let json = serde_json::to_string_pretty(&record).expect("plain data");
            write_bytes_atomic(&RunDir::new(&self.dir).best_record(), json.as_bytes())?;
            self.stats.best_dirty = false;
        }
        Ok(())
    }

    /// Step 5: writes a complete checkpoint, publishes it and names it in
    /// `checkpoints/latest`, then strips the checkpoints past `keep_checkpoints`; returns its
    /// directory.
    pub fn checkpoint(&mut self) -> Result<PathBuf, DqnError> {
        self.flush_best()?;
        let (metrics_len, events_len) = self.metrics.sync()?;
        let root = RunDir::new(&self.dir).checkpoints();
        std::fs::create_dir_all(&root).map_err(DqnError::io(&root))?;
        let name = checkpoint::dir_name(self.step);
        let done = root.join(&name);
        // Staged: a failure from here on (a full disk) removes the half-written folder.
        let staged = durable::StagedDir::create(&root.join(format!("{name}.partial"))).map_err(
            |e| match e {
                durable::StageError::Io { path, source } => DqnError::Io { path, source },
                in_use => DqnError::RunDir { path: root.clone(), message: in_use.to_string() },
            },
        )?;
        let tmp = staged.path();
        let mut manifest = Manifest::new(self.step);
        let digests = self.learner.save(tmp)?;
        for (file, digest) in Learner::FILES.iter().zip(digests) {
            manifest.add(file, digest);
        }
        let env_state = self.env.save_state();
        if let Some(bytes) = &env_state {
            manifest.add("env.bin", write_bytes_atomic(&tmp.join("env.bin"), bytes)?);
        }
        if self.config.save_replay {
            let digest = write_atomic(&tmp.join(checkpoint::REPLAY), |w| self.replay.save(w))?;
            manifest.add(checkpoint::REPLAY, digest);
        }
        let state = TrainerState {
            format: STATE_FORMAT,
            step: self.step,
            updates: self.learner.updates(),
            learn_base: self.learn_base,
            games: self.stats.games,
            rng: self.rng.clone(),
            replay_rng: self.replay.rng().clone(),
            noise_rng: self.config.noisy.then(|| self.noise_rng.clone()),
            obs: hex(&self.obs),
            prev_lives: self.prev_lives.clone(),
            scores: self.stats.scores.iter().copied().collect(),
            best: self.stats.best.clone(),
            loss_sum: self.stats.loss_sum,
            q_sum: self.stats.q_sum,
            row_updates: self.stats.row_updates,
            metrics_len,
            events_file: self.metrics.events_file(),
            events_len,
            env_saved: env_state.is_some(),
            replay_saved: self.config.save_replay,
            threads: self.config.threads,
            kernels: qnet::kernels::active().name().to_string(),
            fixed_keys: Some(self.config.fixed_keys_toml()),
        };
        let json = serde_json::to_vec_pretty(&state).expect("plain data");
        manifest.add(checkpoint::STATE, write_bytes_atomic(&tmp.join(checkpoint::STATE), &json)?);
        // Last: the manifest is what makes the directory a checkpoint.
        manifest.write(tmp)?;
        if done.exists() {
            // A checkpoint of this step from before a resume that passed over it as damaged.
            std::fs::remove_dir_all(&done).map_err(DqnError::io(&done))?;
        }
        staged.publish(&done).map_err(DqnError::io(&done))?;
        write_bytes_atomic(&root.join("latest"), name.as_bytes())?;
        let digest = self.learner.online().save(&RunDir::new(&self.dir).model())?;
        let record = ModelRecord { score: None, step: self.step, games: None, file: digest.into() };
        let json = serde_json::to_string_pretty(&record).expect("plain data");
        write_bytes_atomic(&RunDir::new(&self.dir).model_record(), json.as_bytes())?;
        sync_dir(&self.dir)?;
        checkpoint::prune(&root, self.config.keep_checkpoints)?;
        self.last_checkpoint = Some((self.step, done.clone()));
        Ok(done)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hex_round_trips() {
        let bytes = [0u8, 1, 127, 128, 255];
        assert_eq!(unhex(&hex(&bytes)).unwrap(), bytes);
        assert_eq!(unhex("0g"), None);
    }

    /// The checkpoint's `state.json` holds running sums (loss, Q) and other floats that a resume
    /// must get back to the bit, or its logs differ from the uninterrupted run's in the last
    /// digit (serde_json parses floats exactly only with its `float_roundtrip` feature).
    #[test]
    fn floats_of_the_saved_state_read_back_to_the_bit() {
        let mut rng = Rng::new(11, 5);
        for _ in 0..100_000 {
            let x = rng.unit() * 10f64.powi(rng.below(12) as i32 - 4);
            let back: f64 = serde_json::from_str(&serde_json::to_string(&x).unwrap()).unwrap();
            assert_eq!(back.to_bits(), x.to_bits(), "{x:?}");
        }
    }
}
