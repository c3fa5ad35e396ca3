//! `atari_dqn._atari_dqn`: the Rust half of the `atari_dqn` Python package. It only wires
//! crates together: ale-py's single environment ([`atari_env::AtariEnv`]) and the ROM store
//! ([`atari_roms`]); the Gymnasium classes around it are Python (`python/atari_dqn`).
//!
//! Every error becomes a Python exception with the Rust error's words: `ValueError` for bad
//! input, `RuntimeError` (as `atari_dqn.Error`'s base) for what the environment refuses. A
//! panic never crosses the boundary: PyO3 turns one into `pyo3_runtime.PanicException`.

use atari_env::{AtariConfig, AtariEnv, Env, EnvError, RomImage};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyByteArray, PyDict};

/// The ROM of a game id (`breakout`, `ALE/Breakout-v5`, ...), installed on first use as the
/// command line does (`atari-dqn roms install`: ale-py's wheel, through pip).
fn load_rom(game: &str) -> PyResult<(atari_roms::Rom, atari_roms::GameId)> {
    let id = atari_roms::parse_game_id(game).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let rom = atari_roms::RomDir::default_location()
        .load_or_install(id.rom.id, |msg| eprintln!("note: {msg}"))
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    Ok((rom, id))
}

fn env_error(e: EnvError) -> PyErr {
    match e {
        EnvError::InvalidSetting { .. } | EnvError::UnknownSetting { .. } => {
            PyValueError::new_err(e.to_string())
        }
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
        let (rom, id) = load_rom(game)?;
        let mut config = AtariConfig::registered(&id).unwrap_or_default();
        for (key, value) in settings.iter() {
            let key: String = key.extract()?;
            let value: String = value.extract()?;
            config.set(&key, &value).map_err(env_error)?;
        }
        config.check_game(&rom.md5).map_err(env_error)?;
        let env = AtariEnv::new(&RomImage::from(&rom), config).map_err(env_error)?;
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
        let seeds = seed.map(|s| {
            atari_env::seeding::atari_seeds(&atari_env::seeding::SeedSequence::new(s as u128))
        });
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
    m.add_function(wrap_pyfunction!(registered_ids, m)?)?;
    m.add_function(wrap_pyfunction!(registered_settings, m)?)?;
    m.add_function(wrap_pyfunction!(install_roms, m)?)?;
    m.add_function(wrap_pyfunction!(rom_dir, m)?)?;
    m.add("ALE_PY_VERSION", atari_roms::ALE_PY_VERSION)?;
    Ok(())
}
