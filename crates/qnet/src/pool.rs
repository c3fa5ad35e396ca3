//! A fixed set of worker threads that run one closure on every thread and wait for all.
//!
//! The learner splits each update into a few data-parallel phases; a phase is one call to
//! [`Pool::run`]. Unlike spawning scoped threads or queueing boxed jobs, a call allocates
//! nothing (the closure is passed by reference), which is what lets an update run without
//! touching the heap.

use std::panic::{catch_unwind, resume_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// The most threads a pool (and so a learner) may have.
pub const MAX_THREADS: usize = 64;

/// How long a thread spins before it sleeps while waiting for work or for the other threads.
/// Long enough to bridge the gaps between the phases of an update and between the layers of a
/// forward pass (a sleeping thread takes several microseconds to wake), short enough not to
/// steal much from an emulator running between two actions.
const SPIN: Duration = Duration::from_micros(50);

/// A lifetime-erased reference to the closure of the current call.
#[derive(Clone, Copy)]
struct Job {
    call: unsafe fn(*const (), usize),
    data: *const (),
}

// SAFETY: `data` points to a closure that is `Sync` (required by `Pool::run`), so calling it
// from another thread through a shared reference is allowed; the pointer itself is only
// dereferenced while `Pool::run` keeps the closure alive (see there).
unsafe impl Send for Job {}

#[derive(Default)]
struct Sleep {
    /// Workers blocked on `start`.
    workers: usize,
    /// Whether the caller is blocked on `done`.
    caller: bool,
}

#[derive(Default)]
struct Shared {
    generation: AtomicU64,
    pending: AtomicUsize,
    worker_panicked: AtomicBool,
    shutdown: AtomicBool,
    job: Mutex<Option<Job>>,
    sleep: Mutex<Sleep>,
    start: Condvar,
    done: Condvar,
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    // A poisoned lock only means a thread panicked while holding it; the guarded data is plain
    // and stays consistent, and the panic itself is reported by `run`.
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// Waits until `ready()` or `SPIN` has passed, without sleeping; returns whether it became
/// ready. After a short pure spin it yields the core at each check, so that on a busy machine
/// (another process, or our own descheduled worker) the waiting thread gives way instead of
/// burning the time slice the others need.
fn spin_until(ready: impl Fn() -> bool) -> bool {
    for _ in 0..256 {
        if ready() {
            return true;
        }
        std::hint::spin_loop();
    }
    let started = Instant::now();
    while started.elapsed() < SPIN {
        if ready() {
            return true;
        }
        std::thread::yield_now();
    }
    ready()
}

/// `threads - 1` workers plus the calling thread.
pub struct Pool {
    threads: usize,
    shared: Arc<Shared>,
    workers: Vec<JoinHandle<()>>,
    /// Serialises callers that share this pool (clones of a network acting on two threads).
    calls: Mutex<()>,
}

impl Pool {
    pub fn new(threads: usize) -> Pool {
        let threads = threads.max(1);
        let shared = Arc::new(Shared::default());
        let workers = (1..threads)
            .map(|tid| {
                let shared = Arc::clone(&shared);
                std::thread::Builder::new()
                    .name(format!("qnet-{tid}"))
                    .spawn(move || worker(&shared, tid))
                    .expect("spawning a qnet worker thread")
            })
            .collect();
        Pool { threads, shared, workers, calls: Mutex::new(()) }
    }

    pub fn threads(&self) -> usize {
        self.threads
    }

    /// Calls `f(tid)` once for every `tid` in `0..threads` (0 on the calling thread) and
    /// returns when all calls have returned. A panic in any call is re-raised here.
    pub fn run<F: Fn(usize) + Sync>(&self, f: F) {
        if self.threads == 1 {
            f(0);
            return;
        }
        unsafe fn call<F: Fn(usize) + Sync>(data: *const (), tid: usize) {
            // SAFETY: `data` was made from `&F` in `run`, which outlives every call (below).
            let f = unsafe { &*(data as *const F) };
            f(tid);
        }
        let _serial = lock(&self.calls);
        let sh = &*self.shared;
        *lock(&sh.job) = Some(Job { call: call::<F>, data: &f as *const F as *const () });
        sh.pending.store(self.threads - 1, Ordering::Release);
        sh.generation.fetch_add(1, Ordering::AcqRel);
        {
            // Workers re-check the generation under this lock before they sleep, so taking it
            // here after the bump means none can miss it.
            let sleep = lock(&sh.sleep);
            if sleep.workers > 0 {
                sh.start.notify_all();
            }
        }
        let mine = catch_unwind(AssertUnwindSafe(|| f(0)));
        // Soundness: `f` lives on this stack frame; no worker still uses the job after this
        // wait, since each decrements `pending` only after its call returned (or unwound), and
        // we wait for all of them whether or not our own call panicked.
        let finished = || sh.pending.load(Ordering::Acquire) == 0;
        if !spin_until(finished) {
            let mut sleep = lock(&sh.sleep);
            sleep.caller = true;
            while !finished() {
                sleep = sh.done.wait(sleep).unwrap_or_else(|e| e.into_inner());
            }
            sleep.caller = false;
        }
        *lock(&sh.job) = None;
        let worker_panicked = sh.worker_panicked.swap(false, Ordering::AcqRel);
        if let Err(payload) = mine {
            resume_unwind(payload);
        }
        if worker_panicked {
            panic!("a qnet worker thread panicked (see its message above)");
        }
    }

    /// Calls `f(tid, &mut items[tid])` for every `tid < items.len()` (at most `threads`), in
    /// parallel, each item seen by exactly one thread.
    pub fn for_each_mut<T: Send, F: Fn(usize, &mut T) + Sync>(&self, items: &mut [T], f: F) {
        assert!(items.len() <= self.threads, "more items than threads");
        let len = items.len();
        let base = SendPtr(items.as_mut_ptr());
        self.run(|tid| {
            if tid < len {
                let base = &base;
                // SAFETY: `tid` is distinct on every thread of one `run` call, so each thread
                // forms the only reference to element `tid`; `items` is mutably borrowed for
                // the whole call and `run` returns only after every thread is done.
                let item = unsafe { &mut *base.0.add(tid) };
                f(tid, item);
            }
        });
    }
}

struct SendPtr<T>(*mut T);
// SAFETY: used only by `for_each_mut`, which hands each element to one thread; `T: Send`
// makes moving that exclusive access to another thread allowed.
unsafe impl<T: Send> Sync for SendPtr<T> {}

fn worker(sh: &Shared, tid: usize) {
    let mut seen = 0;
    loop {
        let fresh =
            || sh.generation.load(Ordering::Acquire) != seen || sh.shutdown.load(Ordering::Acquire);
        if !spin_until(fresh) {
            let mut sleep = lock(&sh.sleep);
            sleep.workers += 1;
            while !fresh() {
                sleep = sh.start.wait(sleep).unwrap_or_else(|e| e.into_inner());
            }
            sleep.workers -= 1;
        }
        if sh.shutdown.load(Ordering::Acquire) {
            return;
        }
        seen = sh.generation.load(Ordering::Acquire);
        let job = lock(&sh.job).expect("a new generation always carries a job");
        // SAFETY: `run` keeps the closure alive until `pending` reaches zero, which happens only
        // after this call returns (see `Pool::run`).
        if catch_unwind(|| unsafe { (job.call)(job.data, tid) }).is_err() {
            sh.worker_panicked.store(true, Ordering::Release);
        }
        if sh.pending.fetch_sub(1, Ordering::AcqRel) == 1 {
            let sleep = lock(&sh.sleep);
            if sleep.caller {
                sh.done.notify_one();
            }
        }
    }
}

impl Drop for Pool {
    fn drop(&mut self) {
        self.shared.shutdown.store(true, Ordering::Release);
        {
            let _sleep = lock(&self.shared.sleep);
            self.shared.start.notify_all();
        }
        for w in self.workers.drain(..) {
            let _ = w.join();
        }
    }
}

impl std::fmt::Debug for Pool {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Pool").field("threads", &self.threads).finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    #[test]
    fn every_thread_runs_once_per_call_and_sees_its_own_item() {
        let pool = Pool::new(3);
        let count = AtomicUsize::new(0);
        for _ in 0..100 {
            pool.run(|_| {
                count.fetch_add(1, Ordering::Relaxed);
            });
        }
        assert_eq!(count.load(Ordering::Relaxed), 300);
        let mut items = [0usize; 3];
        pool.for_each_mut(&mut items, |tid, x| *x = tid * 10 + 1);
        assert_eq!(items, [1, 11, 21]);
    }

    #[test]
    fn a_panic_in_a_worker_reaches_the_caller_and_the_pool_stays_usable() {
        let pool = Pool::new(2);
        let r = catch_unwind(AssertUnwindSafe(|| {
            pool.run(|tid| {
                if tid == 1 {
                    panic!("boom");
                }
            })
        }));
        assert!(r.is_err());
        let count = AtomicUsize::new(0);
        pool.run(|_| {
            count.fetch_add(1, Ordering::Relaxed);
        });
        assert_eq!(count.load(Ordering::Relaxed), 2);
    }
}
