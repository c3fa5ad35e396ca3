//! `atari_dqn.make_pool`: EnvPool's asynchronous interface (`async_reset`, `send(actions,
//! env_id)`, `recv()`) over [`atari_env::AsyncVectorEnv`], with Gymnasium's Atari stack
//! (AtariPreprocessing + FrameStackObservation(4)) in every environment. `recv` waits with the
//! GIL released and writes the `batch_size` results into bytearrays made once.

use atari_env::{AsyncVectorEnv, EnvPreset, Job};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyByteArray, PyDict};

use crate::outputs::{write_into, Outputs, Row};
use crate::{base_env, check_counts, env_error};

#[pyclass(module = "atari_dqn._atari_dqn", name = "Pool")]
pub struct PyPool {
    pool: AsyncVectorEnv,
    batch_size: usize,
    jobs: Vec<(usize, Job)>,
    ids: Vec<usize>,
    /// `batch_size` of each, and the env ids of the results as int32.
    outputs: Outputs,
    action_meanings: Vec<&'static str>,
}

/// Reads the first `len` little-endian int64 values of a bytearray.
fn int64s<'a>(
    what: &str,
    bytes: &'a Bound<'_, PyByteArray>,
    len: usize,
) -> PyResult<impl Iterator<Item = i64> + 'a> {
    if bytes.len() < 8 * len {
        return Err(PyValueError::new_err(format!(
            "{} bytes of {what} for {len} values; give {len} int64 values",
            bytes.len()
        )));
    }
    // SAFETY: the GIL is held while the iterator is used (it borrows `bytes`, whose `Bound`
    // proves the GIL), no Python code runs meanwhile (the caller only reads the values into
    // Rust memory), and the slice does not outlive that borrow.
    let slice = unsafe { &bytes.as_bytes()[..8 * len] };
    Ok(slice.chunks_exact(8).map(|c| i64::from_le_bytes(c.try_into().expect("chunks of 8"))))
}

#[pymethods]
impl PyPool {
    #[new]
    fn new(
        py: Python<'_>,
        game: &str,
        settings: &Bound<'_, PyDict>,
        num_envs: usize,
        batch_size: usize,
        num_threads: usize,
    ) -> PyResult<PyPool> {
        check_counts(num_envs, num_threads)?;
        if batch_size == 0 || batch_size > num_envs {
            return Err(PyValueError::new_err(format!(
                "batch_size must be 1 to num_envs ({num_envs}), got {batch_size}"
            )));
        }
        let (rom, _, config) = base_env(game, settings)?;
        let pipelines = (0..num_envs)
            .map(|_| EnvPreset::Gymnasium.build(&rom, &config))
            .collect::<Result<Vec<_>, _>>()
            .map_err(env_error)?;
        let action_meanings = pipelines[0].action_meanings();
        let pool = AsyncVectorEnv::new(pipelines, num_threads).map_err(env_error)?;
        let outputs = Outputs::new(py, batch_size, pool.obs_len(), 4 * batch_size);
        Ok(PyPool {
            pool,
            batch_size,
            jobs: Vec::with_capacity(num_envs),
            ids: Vec::with_capacity(num_envs),
            outputs,
            action_meanings,
        })
    }

    #[getter]
    fn obs_shape(&self) -> Vec<usize> {
        self.pool.obs_shape().to_vec()
    }

    #[getter]
    fn num_actions(&self) -> usize {
        self.pool.num_actions()
    }

    /// Environments sent a job whose result was not received yet.
    #[getter]
    fn pending(&self) -> usize {
        self.pool.pending()
    }

    fn action_meanings(&self) -> Vec<&'static str> {
        self.action_meanings.clone()
    }

    /// The output bytearrays (see `Outputs::list`), the env ids (int32) as the owner's own.
    fn outputs<'py>(&self, py: Python<'py>) -> Vec<Bound<'py, PyByteArray>> {
        self.outputs.list(py)
    }

    /// Sends a reset to each env of `env_ids` (int64 values), env `i` seeded with `seed + i`
    /// when seeded.
    fn send_reset(
        &mut self,
        env_ids: &Bound<'_, PyByteArray>,
        count: usize,
        seed: Option<u64>,
    ) -> PyResult<()> {
        self.jobs.clear();
        for id in int64s("env ids", env_ids, count)? {
            self.jobs.push((self.env_index(id)?, Job::Reset(seed)));
        }
        self.pool.send(&self.jobs).map_err(env_error)
    }

    /// Sends a step to each env of `env_ids` with its action (both int64 values).
    fn send(
        &mut self,
        actions: &Bound<'_, PyByteArray>,
        env_ids: &Bound<'_, PyByteArray>,
        count: usize,
    ) -> PyResult<()> {
        self.jobs.clear();
        let n = self.pool.num_actions() as i64;
        for (a, id) in int64s("actions", actions, count)?.zip(int64s("env ids", env_ids, count)?) {
            if !(0..n).contains(&a) {
                return Err(PyValueError::new_err(format!(
                    "action {a} is not in the action space Discrete({n}); give 0 to {}",
                    n - 1
                )));
            }
            self.jobs.push((self.env_index(id)?, Job::Step(a as usize)));
        }
        self.pool.send(&self.jobs).map_err(env_error)
    }

    /// Waits (the GIL released) for `count` results (1 to batch_size) and writes them into
    /// the outputs' first `count` places, in the order they finished.
    fn recv(&mut self, py: Python<'_>, count: usize) -> PyResult<()> {
        if count == 0 || count > self.batch_size {
            return Err(PyValueError::new_err(format!(
                "recv takes 1 to batch_size ({}) results, got {count}",
                self.batch_size
            )));
        }
        let (pool, ids) = (&mut self.pool, &mut self.ids);
        py.detach(|| pool.recv(count, ids)).map_err(env_error)?;
        self.write_outputs(py)
    }

    /// Environment `i`'s console RAM (128 bytes) now; refused while it has a job in flight.
    fn ram<'py>(&self, py: Python<'py>, i: usize) -> PyResult<Bound<'py, PyByteArray>> {
        self.inspect(i, |env| PyByteArray::new(py, env.atari().ale().ram()))
    }

    /// Environment `i`'s lives now; refused while it has a job in flight.
    fn lives(&self, i: usize) -> PyResult<i32> {
        self.inspect(i, |env| env.atari().ale().lives())
    }
}

impl PyPool {
    fn env_index(&self, id: i64) -> PyResult<usize> {
        let n = self.pool.num_envs();
        usize::try_from(id).ok().filter(|&i| i < n).ok_or_else(|| {
            PyValueError::new_err(format!(
                "env {id} does not exist: there are {n} (0 to {})",
                n - 1
            ))
        })
    }

    fn inspect<R>(&self, i: usize, f: impl FnOnce(&atari_env::Pipeline) -> R) -> PyResult<R> {
        self.env_index(i as i64)?;
        self.pool.inspect(i, f).ok_or_else(|| {
            PyValueError::new_err(format!(
                "env {i} has a job in flight; recv() its result before reading its state"
            ))
        })
    }

    fn write_outputs(&self, py: Python<'_>) -> PyResult<()> {
        let o = &self.outputs;
        let len = self.pool.obs_len();
        let ids = &self.ids;
        // The slots of received results are idle, so their locks are free.
        write_into(py, &o.obs, self.batch_size * len, |out| {
            for (&i, chunk) in ids.iter().zip(out.chunks_exact_mut(len)) {
                if let Some(r) = self.pool.result(i) {
                    chunk.copy_from_slice(r.obs());
                }
            }
        })?;
        write_into(py, &o.extra, self.batch_size * 4, |out| {
            for (&i, chunk) in ids.iter().zip(out.chunks_exact_mut(4)) {
                chunk.copy_from_slice(&(i as i32).to_le_bytes());
            }
        })?;
        o.write_rows(py, |k| {
            let r = self.pool.result(*ids.get(k)?)?;
            Some(Row {
                reward: r.reward(),
                terminated: r.terminated(),
                truncated: r.truncated(),
                info: r.info(),
                episode: r.episode(),
            })
        })
    }
}
