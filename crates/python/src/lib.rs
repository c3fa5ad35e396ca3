//! `atari_dqn._atari_dqn`: the Rust half of the `atari_dqn` Python package. It only wires
//! crates together: ale-py's single environment ([`atari_env::AtariEnv`]) and the ROM store
//! ([`atari_roms`]); the Gymnasium classes around it are Python (`python/atari_dqn`).
//!
//! Every error becomes a Python exception with the Rust error's words: `ValueError` for bad
//! input, `RuntimeError` (as `atari_dqn.Error`'s base) for what the environment refuses. A
//! panic never crosses the boundary: PyO3 turns one into `pyo3_runtime.PanicException`.

mod outputs;
mod pool;
mod train;

use atari_env::{
    AtariConfig, AtariEnv, Autoreset, Env, EnvError, EnvPreset, RomImage, VecFrameStack, VectorEnv,
};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyByteArray, PyDict};

use crate::outputs::{write_into, Outputs, Row};

/// The ROM of a game id (`breakout`, `ALE/Breakout-v5`, ...), installed on first use as the
/// command line does (`atari-dqn roms install`: ale-py's wheel, through pip).
fn load_rom(game: &str) -> PyResult<(atari_roms::Rom, atari_roms::GameId)> {
    let id = atari_roms::parse_game_id(game).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let rom = atari_roms::RomDir::default_location()
        .load_or_install(id.rom.id, |msg| eprintln!("note: {msg}"))
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    Ok((rom, id))
}

/// The ROM of `game` and the base environment's settings: those the id registers (ale-py's
/// defaults for an ALE id) with `settings` (ale-py's keyword arguments, as text) over them.
pub(crate) fn base_env(
    game: &str,
    settings: &Bound<'_, PyDict>,
) -> PyResult<(RomImage, atari_roms::GameId, AtariConfig)> {
    let (rom, id) = load_rom(game)?;
    let mut config = AtariConfig::registered(&id).unwrap_or_default();
    for (key, value) in settings.iter() {
        let key: String = key.extract()?;
        let value: String = value.extract()?;
        config.set(&key, &value).map_err(env_error)?;
    }
    config.check_game(&rom.md5).map_err(env_error)?;
    Ok((RomImage::from(&rom), id, config))
}

pub(crate) fn env_error(e: EnvError) -> PyErr {
    match e {
        EnvError::InvalidSetting { .. }
        | EnvError::UnknownSetting { .. }
        | EnvError::Async(_)
        | EnvError::ActionOutOfRange { .. }
        | EnvError::SeedOverflow { .. } => PyValueError::new_err(e.to_string()),
        other => PyRuntimeError::new_err(other.to_string()),
    }
}

/// ale-py's `info` numbers: lives, episode_frame_number, frame_number.
type InfoNumbers = (i32, u64, u64);
/// What `reset` returns: the observation, the info numbers and the seeds ale-py reports.
type ResetOut<'py> = (Bound<'py, PyByteArray>, InfoNumbers, Option<(u32, u32)>);
/// What `step` returns: the observation, reward, terminated, truncated, the info numbers.
type StepOut<'py> = (Bound<'py, PyByteArray>, f64, bool, bool, InfoNumbers);

/// One game as ale-py's `AtariEnv`: `Env(game, settings)` with `settings` ale-py's keyword
/// arguments as text (`{"frameskip": "4", "repeat_action_probability": "0.25"}`), on top of
/// what the id registers (a Gymnasium id) or ale-py's defaults (an ALE id).
#[pyclass(module = "atari_dqn._atari_dqn", name = "Env")]
struct PyEnv {
    env: AtariEnv,
    /// The registered id, for `spec`-like descriptions.
    id: String,
    /// The screen as RGB, for `render`.
    rgb: Vec<u8>,
}

#[pymethods]
impl PyEnv {
    #[new]
    fn new(game: &str, settings: &Bound<'_, PyDict>) -> PyResult<PyEnv> {
        let (rom, id, config) = base_env(game, settings)?;
        let env = AtariEnv::new(&rom, config).map_err(env_error)?;
        Ok(PyEnv { env, id: id.canonical(), rgb: vec![0; 210 * 160 * 3] })
    }

    /// The observation's shape (ale-py's `observation_space.shape`).
    #[getter]
    fn obs_shape(&self) -> Vec<usize> {
        self.env.obs_shape().to_vec()
    }

    /// `get_action_meanings()`.
    fn action_meanings(&self) -> Vec<&'static str> {
        self.env.action_meanings()
    }

    #[getter]
    fn id(&self) -> &str {
        &self.id
    }

    /// `reset(seed=...)`: the observation (a new bytearray) and the info numbers (lives,
    /// episode_frame_number, frame_number), with the seeds ale-py reports for a seed.
    fn reset<'py>(&mut self, py: Python<'py>, seed: Option<u64>) -> PyResult<ResetOut<'py>> {
        let seeds = seed.map(seeds_of);
        let env = &mut self.env;
        py.detach(|| env.reset(seed)).map_err(env_error)?;
        Ok((PyByteArray::new(py, self.env.observation()), self.info(), seeds))
    }

    /// `step(action)` with an index into the action set: the observation (a new bytearray),
    /// the reward, terminated, truncated and the info numbers.
    fn step<'py>(&mut self, py: Python<'py>, action: usize) -> PyResult<StepOut<'py>> {
        let n = self.env.action_set().len();
        if action >= n {
            return Err(PyValueError::new_err(format!(
                "action {action} is not in the action space Discrete({n}); give 0 to {}",
                n - 1
            )));
        }
        let env = &mut self.env;
        let step = py.detach(|| env.step(action)).map_err(env_error)?;
        let obs = PyByteArray::new(py, self.env.observation());
        Ok((obs, step.reward, step.terminated, step.truncated, self.info()))
    }

    /// The screen as RGB (`render()` with `render_mode="rgb_array"`), a new bytearray.
    fn render<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyByteArray> {
        let (screen, palette) = self.env.screen_and_palette();
        palette.rgb_into(screen, &mut self.rgb);
        PyByteArray::new(py, &self.rgb)
    }

    /// The console's RAM (128 bytes), a new bytearray.
    fn ram<'py>(&self, py: Python<'py>) -> Bound<'py, PyByteArray> {
        PyByteArray::new(py, self.env.ale().ram())
    }
}

impl PyEnv {
    fn info(&self) -> InfoNumbers {
        let i = self.env.info();
        (i.lives, i.episode_frame_number, i.frame_number)
    }
}

/// The largest vector env: far past what a machine steps at once, and small enough that the
/// buffers' sizes cannot overflow.
const MAX_NUM_ENVS: usize = 4096;

/// A batch of environments stepped together on Rust threads:
/// `VectorEnv(game, settings, wrappers, num_envs, num_threads)`. `wrappers="gymnasium"`:
/// Gymnasium's `AtariPreprocessing` + `FrameStackObservation(4)` with its next-step
/// autoreset; `"sb3"`: SB3's `make_atari_env` (its `Monitor` and `AtariWrapper`) +
/// `VecFrameStack(4)`, with same-step autoreset and the terminal observation; `"cleanrl"`:
/// CleanRL's `dqn_atari.py` `make_env` (SB3's wrappers, then Gymnasium's resize, grayscale and
/// frame stack), with same-step autoreset and the terminal observation. Each step writes
/// every output into bytearrays made once (`obs`, `rewards` as float64, `terminated` and
/// `truncated` as bool, `lives`, `episode_frame_number` and `frame_number` as int64, the ended
/// games' `episode_return` (float64), `episode_length` (int64) and `episode_ended` (bool), and
/// under same-step autoreset the terminal observations), which the Python class views as numpy
/// arrays: nothing is allocated per step, and the GIL is released while the environments step.
#[pyclass(module = "atari_dqn._atari_dqn", name = "VectorEnv")]
struct PyVectorEnv {
    venv: VectorEnv,
    actions: Vec<usize>,
    /// SB3's frame stack, over the batch (`"sb3"` only).
    stack: Option<VecFrameStack>,
    /// Same-step autoreset (`"sb3"`, `"cleanrl"`): the terminal observations are written.
    same_step: bool,
    outputs: Outputs,
    action_meanings: Vec<&'static str>,
}

/// Refuses a vector env of no or absurdly many environments, or threads outside 1 to
/// `num_envs`, with the ranges.
pub(crate) fn check_counts(num_envs: usize, num_threads: usize) -> PyResult<()> {
    if num_envs == 0 || num_envs > MAX_NUM_ENVS {
        return Err(PyValueError::new_err(format!(
            "num_envs must be 1 to {MAX_NUM_ENVS}, got {num_envs}"
        )));
    }
    if num_threads == 0 || num_threads > num_envs {
        return Err(PyValueError::new_err(format!(
            "num_threads must be 1 to num_envs ({num_envs}), got {num_threads}"
        )));
    }
    Ok(())
}

/// Which wrapper stack a [`PyVectorEnv`] runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Wrappers {
    Gymnasium,
    Sb3,
    CleanRl,
}

#[pymethods]
impl PyVectorEnv {
    #[new]
    fn new(
        py: Python<'_>,
        game: &str,
        settings: &Bound<'_, PyDict>,
        wrappers: &str,
        num_envs: usize,
        num_threads: usize,
    ) -> PyResult<PyVectorEnv> {
        check_counts(num_envs, num_threads)?;
        let kind = match wrappers {
            "gymnasium" => Wrappers::Gymnasium,
            "sb3" => Wrappers::Sb3,
            "cleanrl" => Wrappers::CleanRl,
            other => {
                return Err(PyValueError::new_err(format!(
                    "wrappers must be \"gymnasium\" (AtariPreprocessing + \
                     FrameStackObservation(4)), \"sb3\" (make_atari_env + VecFrameStack(4)) or \
                     \"cleanrl\" (dqn_atari.py's make_env), got {other:?}"
                )))
            }
        };
        let (rom, _, config) = base_env(game, settings)?;
        let pipelines = (0..num_envs)
            .map(|_| match kind {
                Wrappers::Gymnasium => EnvPreset::Gymnasium.build(&rom, &config),
                Wrappers::Sb3 => atari_env::pipeline::sb3_make_atari_env(&rom, &config),
                Wrappers::CleanRl => EnvPreset::CleanRl.build(&rom, &config),
            })
            .collect::<Result<Vec<_>, _>>()
            .map_err(env_error)?;
        let action_meanings = pipelines[0].action_meanings();
        let autoreset = match kind {
            Wrappers::Gymnasium => Autoreset::NextStep,
            Wrappers::Sb3 | Wrappers::CleanRl => Autoreset::SameStep,
        };
        let venv =
            VectorEnv::with_autoreset(pipelines, num_threads, autoreset).map_err(env_error)?;
        let stack =
            (kind == Wrappers::Sb3).then(|| VecFrameStack::new(num_envs, venv.obs_len(), 4));
        let obs_len = stack.as_ref().map_or(venv.obs_len(), VecFrameStack::stacked_len);
        let same_step = autoreset == Autoreset::SameStep;
        let terminal_len = if same_step { num_envs * obs_len } else { 0 };
        let outputs = Outputs::new(py, num_envs, obs_len, terminal_len);
        Ok(PyVectorEnv {
            venv,
            actions: vec![0; num_envs],
            stack,
            same_step,
            outputs,
            action_meanings,
        })
    }

    /// One environment's observation shape: SB3's stacks have their frames on the last axis.
    #[getter]
    fn obs_shape(&self) -> Vec<usize> {
        let mut shape = self.venv.obs_shape().to_vec();
        if let (Some(stack), Some(last)) = (&self.stack, shape.last_mut()) {
            *last *= stack.stacked_len() / self.venv.obs_len();
        }
        shape
    }

    #[getter]
    fn num_actions(&self) -> usize {
        self.venv.num_actions()
    }

    /// `get_action_meanings()` of every environment's game.
    fn action_meanings(&self) -> Vec<&'static str> {
        self.action_meanings.clone()
    }

    /// Environment `i`'s console RAM (128 bytes) now, a new bytearray.
    fn ram<'py>(&self, py: Python<'py>, i: usize) -> PyResult<Bound<'py, PyByteArray>> {
        self.inspect(i, |env| PyByteArray::new(py, env.atari().ale().ram()))
    }

    /// Environment `i`'s lives now (ALE's `lives()`).
    fn lives(&self, i: usize) -> PyResult<i32> {
        self.inspect(i, |env| env.atari().ale().lives())
    }

    /// The output bytearrays, in the order of the class's documentation.
    fn outputs<'py>(&self, py: Python<'py>) -> Vec<Bound<'py, PyByteArray>> {
        self.outputs.list(py)
    }

    /// Resets every environment (environment `i` with `seed + i` when seeded).
    fn reset(&mut self, py: Python<'_>, seed: Option<u64>) -> PyResult<()> {
        let (venv, stack) = (&mut self.venv, &mut self.stack);
        py.detach(|| {
            let batch = venv.reset(seed)?;
            if let Some(stack) = stack {
                stack.reset(&batch);
            }
            Ok::<_, EnvError>(())
        })
        .map_err(env_error)?;
        self.write_outputs(py)
    }

    /// Steps every environment with its action, read from `actions` (int64 values, one per
    /// environment, checked against the action space).
    fn step(&mut self, py: Python<'_>, actions: &Bound<'_, PyByteArray>) -> PyResult<()> {
        let n = self.actions.len();
        if actions.len() != 8 * n {
            return Err(PyValueError::new_err(format!(
                "{} bytes of actions for {n} environments; give {n} int64 values",
                actions.len()
            )));
        }
        let count = self.venv.num_actions() as i64;
        // SAFETY: as in `outputs::bytes_mut`: the GIL is held, no Python code runs while the
        // bytes are read, and the slice does not outlive this block.
        let bytes = unsafe { actions.as_bytes() };
        for (slot, chunk) in self.actions.iter_mut().zip(bytes.chunks_exact(8)) {
            let a = i64::from_le_bytes(chunk.try_into().expect("chunks of 8"));
            if !(0..count).contains(&a) {
                return Err(PyValueError::new_err(format!(
                    "action {a} is not in the action space Discrete({count}); give 0 to {}",
                    count - 1
                )));
            }
            *slot = a as usize;
        }
        let (venv, actions, stack) = (&mut self.venv, &self.actions, &mut self.stack);
        py.detach(|| {
            let batch = venv.step(actions)?;
            if let Some(stack) = stack {
                stack.update(&batch);
            }
            Ok::<_, EnvError>(())
        })
        .map_err(env_error)?;
        self.write_outputs(py)
    }
}

impl PyVectorEnv {
    /// [`VectorEnv::inspect`], with an error naming the envs there are.
    fn inspect<R>(&self, i: usize, f: impl FnOnce(&atari_env::Pipeline) -> R) -> PyResult<R> {
        let n = self.actions.len();
        self.venv.inspect(i, f).ok_or_else(|| {
            PyValueError::new_err(format!("env {i} does not exist: there are {n} (0 to {})", n - 1))
        })
    }

    fn write_outputs(&self, py: Python<'_>) -> PyResult<()> {
        let b = self.venv.batch();
        let n = self.actions.len();
        let o = &self.outputs;
        let obs = self.stack.as_ref().map_or(b.obs(), VecFrameStack::stacked);
        write_into(py, &o.obs, obs.len(), |out| out.copy_from_slice(obs))?;
        if let Some(stack) = &self.stack {
            let terminals = stack.terminals();
            write_into(py, &o.extra, terminals.len(), |out| out.copy_from_slice(terminals))?;
        } else if self.same_step {
            // The last observation of each env whose episode ended (the others keep theirs).
            let len = self.venv.obs_len();
            write_into(py, &o.extra, n * len, |out| {
                for (i, chunk) in out.chunks_exact_mut(len).enumerate() {
                    if let Some(last) = b.final_obs(i) {
                        chunk.copy_from_slice(last);
                    }
                }
            })?;
        }
        o.write_rows(py, |i| {
            Some(Row {
                reward: b.rewards()[i],
                terminated: b.terminated()[i],
                truncated: b.truncated()[i],
                info: b.infos()[i],
                episode: b.episodes()[i],
            })
        })
    }
}

fn dqn_error(e: dqn::DqnError) -> PyErr {
    match e {
        dqn::DqnError::Config(_) => PyValueError::new_err(e.to_string()),
        dqn::DqnError::Io { .. } => pyo3::exceptions::PyOSError::new_err(e.to_string()),
        other => PyRuntimeError::new_err(other.to_string()),
    }
}

/// A trained (or freshly initialised) Q-network acting as `atari-dqn eval` acts: the greedy
/// action of the network (noisy layers at their mean weights), or with probability ε a uniform
/// random one, the decisions drawn from the ε stream seeded by `seed` as `eval --seed` draws
/// them. Observations are the training preset's stacks (`obs_shape`, uint8).
#[pyclass(module = "atari_dqn._atari_dqn", name = "Agent")]
struct PyAgent {
    net: qnet::QNet,
    shape: [usize; 3],
    action_meanings: Vec<&'static str>,
    rng: dqn::Rng,
    q: Vec<f32>,
    greedy: Vec<usize>,
}

/// The observation shape (stack, height, width) and actions the networks of `config` act on:
/// those of its evaluation environment, as `atari-dqn eval` builds it.
fn acting_env(config: &dqn::Config) -> PyResult<([usize; 3], Vec<&'static str>)> {
    let rom = atari_roms::RomDir::default_location()
        .load_or_install(&config.game, |msg| eprintln!("note: {msg}"))
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    let eval = dqn::eval::EvalConfig::for_training(config).map_err(dqn_error)?;
    let env = eval.pipeline(&RomImage::from(&rom)).map_err(dqn_error)?;
    // SB3's WarpFrame keeps a channel axis of 1: the same bytes as [stack, height, width].
    let (&[c, h, w] | &[c, h, w, 1]) = env.obs_shape() else {
        return Err(PyValueError::new_err(format!(
            "the {} preset's observations ({:?}) are not image stacks",
            config.env_preset,
            env.obs_shape()
        )));
    };
    Ok(([c, h, w], env.action_meanings()))
}

/// The training configuration of `preset` on `game`.
fn preset_on(game: &str, preset: Option<&str>) -> PyResult<dqn::Config> {
    let id = atari_roms::parse_game_id(game).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let mut config =
        dqn::Config::preset(preset.unwrap_or(dqn::DEFAULT_PRESET)).map_err(dqn_error)?;
    config.game = id.rom.id.to_string();
    Ok(config)
}

impl PyAgent {
    fn with(net: qnet::QNet, shape: [usize; 3], actions: Vec<&'static str>, seed: u64) -> PyAgent {
        PyAgent {
            net,
            shape,
            action_meanings: actions,
            rng: dqn::Rng::new(seed, dqn::stream::EVAL_EPSILON),
            q: Vec::new(),
            greedy: Vec::new(),
        }
    }

    /// How many observations `obs` holds, or the error saying what it should hold.
    fn batch_of(&self, obs: &[u8]) -> PyResult<usize> {
        let len: usize = self.shape.iter().product();
        if obs.is_empty() || !obs.len().is_multiple_of(len) {
            return Err(PyValueError::new_err(format!(
                "{} bytes are not whole observations of shape {:?} (uint8, {len} bytes each)",
                obs.len(),
                self.shape
            )));
        }
        Ok(obs.len() / len)
    }
}

#[pymethods]
impl PyAgent {
    /// The network of a run directory (its `best.safetensors`) or of a model file; a file
    /// outside a run needs `game`, and takes its environment from `preset` (default: the
    /// default preset's).
    #[staticmethod]
    #[pyo3(signature = (path, game=None, preset=None, seed=0))]
    fn load(path: &str, game: Option<&str>, preset: Option<&str>, seed: u64) -> PyResult<PyAgent> {
        let source = dqn::eval::locate_model(std::path::Path::new(path)).map_err(dqn_error)?;
        let config = match source.run_config {
            Some(_) if preset.is_some() => {
                return Err(PyValueError::new_err(format!(
                    "{path} comes with its run directory's config.toml; leave out preset"
                )))
            }
            Some(config) => {
                if let Some(asked) = game.map(|g| preset_on(g, None)).transpose()? {
                    if asked.game != config.game {
                        return Err(PyValueError::new_err(format!(
                            "{path} was trained on {}, not {}; leave out game",
                            config.game, asked.game
                        )));
                    }
                }
                config
            }
            None => match game {
                Some(g) => preset_on(g, preset)?,
                None => {
                    return Err(PyValueError::new_err(format!(
                        "{path} is a model file outside a run directory: give the game it \
                         plays (game=\"breakout\") and the preset it was trained with \
                         (preset=...)"
                    )))
                }
            },
        };
        let (shape, actions) = acting_env(&config)?;
        let net = dqn::eval::load_trained_network(
            &source.model,
            shape,
            &config.game,
            &actions,
            Some(&config),
        )
        .map_err(dqn_error)?;
        Ok(PyAgent::with(net, shape, actions, seed))
    }

    /// A network of `preset` on `game` as a run starts it (seeded with `seed`), untrained.
    #[staticmethod]
    #[pyo3(signature = (game, preset=None, seed=0))]
    fn untrained(game: &str, preset: Option<&str>, seed: u64) -> PyResult<PyAgent> {
        let config = preset_on(game, preset)?;
        let (shape, actions) = acting_env(&config)?;
        let layout = dqn::ObsLayout {
            stack: shape[0],
            height: shape[1],
            width: shape[2],
            planes_per_step: 1,
        };
        let spec = dqn::network_spec(&config, layout).map_err(dqn_error)?;
        let net = qnet::QNet::new(&spec, actions.len(), seed)
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        Ok(PyAgent::with(net, shape, actions, seed))
    }

    /// Saves the network (safetensors, PyTorch `state_dict` names), atomically.
    fn save(&self, path: &str) -> PyResult<()> {
        self.net
            .save(std::path::Path::new(path))
            .map(drop)
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))
    }

    #[getter]
    fn obs_shape(&self) -> Vec<usize> {
        self.shape.to_vec()
    }

    fn action_meanings(&self) -> Vec<&'static str> {
        self.action_meanings.clone()
    }

    /// The Q-values (float32, little-endian, `[batch, actions]`) of `obs`, whole observations
    /// one after another; for a distributional network, each action's mean.
    fn q_values<'py>(&mut self, py: Python<'py>, obs: &[u8]) -> PyResult<Bound<'py, PyByteArray>> {
        let batch = self.batch_of(obs)?;
        self.q.resize(batch * self.action_meanings.len(), 0.0);
        let (net, q) = (&mut self.net, &mut self.q);
        py.detach(|| net.q_values(obs, batch, q))
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        let bytes: Vec<u8> = self.q.iter().flat_map(|v| v.to_le_bytes()).collect();
        Ok(PyByteArray::new(py, &bytes))
    }

    /// One action per observation of `obs`, as `eval` chooses them with this ε.
    fn act(&mut self, py: Python<'_>, obs: &[u8], epsilon: f64) -> PyResult<Vec<usize>> {
        if !(0.0..=1.0).contains(&epsilon) {
            return Err(PyValueError::new_err(format!("epsilon must be in [0, 1], got {epsilon}")));
        }
        let batch = self.batch_of(obs)?;
        self.greedy.resize(batch, 0);
        let (net, greedy) = (&mut self.net, &mut self.greedy);
        py.detach(|| net.greedy_actions(obs, batch, greedy))
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        let n = self.action_meanings.len() as u64;
        // `eval`'s rule and draws, observation by observation.
        Ok(self.greedy.iter().map(|&g| self.rng.explore(epsilon, n).unwrap_or(g)).collect())
    }
}

/// The seeds ale-py's `seed_game(seed)` gives its generator and ALE (what its `info["seeds"]`
/// reports after `reset(seed=seed)`).
#[pyfunction]
fn seeds_of(seed: u64) -> (u32, u32) {
    atari_env::seeding::atari_seeds(&atari_env::seeding::SeedSequence::new(u128::from(seed)))
}

/// Every game id the package registers: ALE's ids and, for each, the Gymnasium ids ale-py
/// 0.12.1 registers (`ALE/Breakout-v5`, `Breakout-v0`, `Breakout-v4`, `BreakoutNoFrameskip-v0`,
/// `BreakoutNoFrameskip-v4`).
#[pyfunction]
fn registered_ids() -> Vec<String> {
    atari_roms::SUPPORTED
        .iter()
        .flat_map(|rom| atari_roms::id_forms(rom.id))
        .filter(|(_, flavour)| flavour.is_some_and(|f| f.registered_by_ale_py()))
        .map(|(id, _)| id)
        .collect()
}

/// The keyword arguments ale-py 0.12.1 registers a Gymnasium id with (`game`,
/// `repeat_action_probability`, `full_action_space`, `frameskip` (an int, or a `(low, high)`
/// tuple), `max_num_frames_per_episode`); a `ValueError` that names the nearest ids for an
/// unknown one, and for an ALE id (which has no registration).
#[pyfunction]
fn registered_settings<'py>(py: Python<'py>, id: &str) -> PyResult<Bound<'py, PyDict>> {
    let game = atari_roms::parse_game_id(id).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let Some(config) = AtariConfig::registered(&game) else {
        let forms: Vec<String> =
            atari_roms::id_forms(game.rom.id).into_iter().skip(1).map(|(f, _)| f).collect();
        return Err(PyValueError::new_err(format!(
            "{id} is ALE's name of the game, not a Gymnasium id; give one of {}",
            forms.join(", ")
        )));
    };
    let kwargs = PyDict::new(py);
    kwargs.set_item("game", game.rom.id)?;
    kwargs.set_item("repeat_action_probability", f64::from(config.repeat_action_probability))?;
    kwargs.set_item("full_action_space", config.full_action_space)?;
    match config.frameskip {
        atari_env::Frameskip::Fixed(n) => kwargs.set_item("frameskip", n)?,
        atari_env::Frameskip::Uniform { low, high } => kwargs.set_item("frameskip", (low, high))?,
    }
    kwargs.set_item("max_num_frames_per_episode", config.max_num_frames_per_episode)?;
    Ok(kwargs)
}

/// Installs every ROM (`atari-dqn roms install`); returns how many were installed and where.
#[pyfunction]
fn install_roms() -> PyResult<(usize, String)> {
    let store = atari_roms::RomDir::default_location();
    let report = store.install_from_pypi().map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    Ok((report.installed.len(), store.dir.display().to_string()))
}

/// Where the ROMs are looked for and installed.
#[pyfunction]
fn rom_dir() -> String {
    atari_roms::RomDir::default_location().dir.display().to_string()
}

#[pymodule]
fn _atari_dqn(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyEnv>()?;
    m.add_class::<PyVectorEnv>()?;
    m.add_class::<PyAgent>()?;
    m.add_class::<pool::PyPool>()?;
    m.add_function(wrap_pyfunction!(registered_ids, m)?)?;
    m.add_function(wrap_pyfunction!(seeds_of, m)?)?;
    m.add_function(wrap_pyfunction!(registered_settings, m)?)?;
    m.add_function(wrap_pyfunction!(install_roms, m)?)?;
    m.add_function(wrap_pyfunction!(rom_dir, m)?)?;
    m.add_function(wrap_pyfunction!(train::train, m)?)?;
    m.add_function(wrap_pyfunction!(train::train_config, m)?)?;
    m.add("DEFAULT_PRESET", dqn::DEFAULT_PRESET)?;
    m.add("ALE_PY_VERSION", atari_roms::ALE_PY_VERSION)?;
    Ok(())
}
