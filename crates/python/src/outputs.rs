//! The output bytearrays of a vector env (`VectorEnv`) and of an asynchronous pool (`Pool`):
//! made once, `rows` places each (one per env, or one per result `recv` returns), written in
//! place at every step and viewed from Python as numpy arrays (`_Outputs` of
//! `python/atari_dqn/vector.py` reads them in [`Outputs::list`]'s order).

use atari_env::{Episode, Info};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyByteArray;

/// One result as the outputs hold it: an env's step in a vector env's batch, or a result the
/// pool received.
pub(crate) struct Row {
    pub(crate) reward: f64,
    pub(crate) terminated: bool,
    pub(crate) truncated: bool,
    pub(crate) info: Info,
    /// The game that ended with this step, if one did.
    pub(crate) episode: Option<Episode>,
}

/// The bytearrays, each its own (no two share bytes).
pub(crate) struct Outputs {
    rows: usize,
    /// `rows` observations.
    pub(crate) obs: Py<PyByteArray>,
    /// float64.
    rewards: Py<PyByteArray>,
    /// bool.
    terminated: Py<PyByteArray>,
    truncated: Py<PyByteArray>,
    /// int64.
    lives: Py<PyByteArray>,
    episode_frame_number: Py<PyByteArray>,
    frame_number: Py<PyByteArray>,
    /// The owner's own output: the vector env's terminal observations, the pool's env ids.
    pub(crate) extra: Py<PyByteArray>,
    /// The ended games' return (float64), length (int64), and whether one ended (bool).
    episode_return: Py<PyByteArray>,
    episode_length: Py<PyByteArray>,
    episode_ended: Py<PyByteArray>,
}

impl Outputs {
    /// Zeroed outputs for `rows` results of `obs_len` observation bytes, and `extra_len` bytes
    /// of the owner's own output.
    pub(crate) fn new(py: Python<'_>, rows: usize, obs_len: usize, extra_len: usize) -> Outputs {
        let bytes = |n: usize| PyByteArray::new(py, &vec![0; n]).unbind();
        Outputs {
            rows,
            obs: bytes(rows * obs_len),
            rewards: bytes(rows * 8),
            terminated: bytes(rows),
            truncated: bytes(rows),
            lives: bytes(rows * 8),
            episode_frame_number: bytes(rows * 8),
            frame_number: bytes(rows * 8),
            extra: bytes(extra_len),
            episode_return: bytes(rows * 8),
            episode_length: bytes(rows * 8),
            episode_ended: bytes(rows),
        }
    }

    /// The bytearrays in the order the Python side reads them: obs, rewards, terminated,
    /// truncated, lives, episode_frame_number, frame_number, the owner's own output,
    /// episode_return, episode_length, episode_ended.
    pub(crate) fn list<'py>(&self, py: Python<'py>) -> Vec<Bound<'py, PyByteArray>> {
        [&self.obs, &self.rewards, &self.terminated, &self.truncated, &self.lives]
            .into_iter()
            .chain([&self.episode_frame_number, &self.frame_number, &self.extra])
            .chain([&self.episode_return, &self.episode_length, &self.episode_ended])
            .map(|b| b.bind(py).clone())
            .collect()
    }

    /// Writes every output but the observations and the owner's own from `row(k)` into place
    /// `k`, for each place; a place whose row is `None` keeps its bytes. Each row is read once.
    pub(crate) fn write_rows(
        &self,
        py: Python<'_>,
        mut row: impl FnMut(usize) -> Option<Row>,
    ) -> PyResult<()> {
        let n = self.rows;
        let rewards = bytes_mut(py, &self.rewards, 8 * n)?;
        let terminated = bytes_mut(py, &self.terminated, n)?;
        let truncated = bytes_mut(py, &self.truncated, n)?;
        let lives = bytes_mut(py, &self.lives, 8 * n)?;
        let episode_frame_number = bytes_mut(py, &self.episode_frame_number, 8 * n)?;
        let frame_number = bytes_mut(py, &self.frame_number, 8 * n)?;
        let episode_return = bytes_mut(py, &self.episode_return, 8 * n)?;
        let episode_length = bytes_mut(py, &self.episode_length, 8 * n)?;
        let episode_ended = bytes_mut(py, &self.episode_ended, n)?;
        for k in 0..n {
            let Some(r) = row(k) else { continue };
            let at = 8 * k..8 * k + 8;
            rewards[at.clone()].copy_from_slice(&r.reward.to_le_bytes());
            terminated[k] = u8::from(r.terminated);
            truncated[k] = u8::from(r.truncated);
            lives[at.clone()].copy_from_slice(&i64::from(r.info.lives).to_le_bytes());
            let frames = r.info.episode_frame_number as i64;
            episode_frame_number[at.clone()].copy_from_slice(&frames.to_le_bytes());
            frame_number[at.clone()].copy_from_slice(&(r.info.frame_number as i64).to_le_bytes());
            let (total, length) = r.episode.map_or((0.0, 0), |e| (e.total_reward, e.length));
            episode_return[at.clone()].copy_from_slice(&total.to_le_bytes());
            episode_length[at].copy_from_slice(&(length as i64).to_le_bytes());
            episode_ended[k] = u8::from(r.episode.is_some());
        }
        Ok(())
    }
}

/// The bytes of the output bytearray `target`, which must still be `len` long.
#[allow(clippy::mut_from_ref)]
fn bytes_mut<'a>(
    py: Python<'a>,
    target: &'a Py<PyByteArray>,
    len: usize,
) -> PyResult<&'a mut [u8]> {
    let array = target.bind(py);
    if array.len() != len {
        return Err(PyRuntimeError::new_err(
            "an output buffer was resized by Python code; make a new vector env or pool",
        ));
    }
    // SAFETY: `data()` points to the bytearray's `len` bytes (checked just above), and they
    // stay there for `'a`: `target` keeps the bytearray alive, and only Python code could
    // resize it, which needs the GIL, held for all of `'a` (`py`) while the callers, which
    // write plain Rust values into the slices and return, run no Python code. No other
    // reference to these bytes exists meanwhile: each output is its own bytearray
    // (`Outputs::new`), and each is taken once per write.
    Ok(unsafe { std::slice::from_raw_parts_mut(array.data(), len) })
}

/// Writes `fill`'s bytes into the bytearray `target`, which must still be `len` long.
pub(crate) fn write_into(
    py: Python<'_>,
    target: &Py<PyByteArray>,
    len: usize,
    fill: impl FnOnce(&mut [u8]),
) -> PyResult<()> {
    fill(bytes_mut(py, target, len)?);
    Ok(())
}
