//! SIGINT (Ctrl-C), SIGTERM (a cluster's preemption, `kill`) and SIGHUP (a closed terminal)
//! stop a command cleanly: the first sets a flag that the command checks between steps, so it
//! finishes the step, writes what it must and exits with 128 + the signal's number; a second
//! one of the same kind ends the process at once with that status. The work is arranged so
//! that such an abort loses nothing already saved (see the trainer's checkpoints).

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Duration;

use anyhow::{Context, Result};
use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};

/// The stop request of the signals above, installed for the life of the process.
pub struct StopSignals {
    stop: Arc<AtomicBool>,
    which: Arc<AtomicUsize>,
    notice: Arc<Notice>,
}

/// The message a stop prints, once, by whichever comes first: the signal thread, or the
/// command about to act on the stop.
struct Notice {
    doing: &'static str,
    said: AtomicBool,
}

impl Notice {
    fn say(&self, signal: i32) {
        if !self.said.swap(true, Ordering::SeqCst) {
            let again = if signal == SIGINT { "Ctrl-C again" } else { "send it again" };
            say!("\n{}: {} ({again} to abort)", describe(signal), self.doing);
        }
    }
}

fn describe(signal: i32) -> &'static str {
    match signal {
        SIGINT => "Ctrl-C",
        SIGTERM => "SIGTERM",
        SIGHUP => "SIGHUP",
        _ => "a signal",
    }
}

impl StopSignals {
    /// Installs the handlers; `doing` says what the command does on a stop ("finishing the
    /// step and writing a checkpoint").
    pub fn install(doing: &'static str) -> Result<StopSignals> {
        let stop = Arc::new(AtomicBool::new(false));
        let which = Arc::new(AtomicUsize::new(0));
        for sig in [SIGINT, SIGTERM, SIGHUP] {
            let status = 128 + sig;
            // Registered first, so that it sees the flag as it was before this signal.
            signal_hook::flag::register_conditional_shutdown(sig, status, Arc::clone(&stop))
                .context("cannot install the signal handlers")?;
            signal_hook::flag::register_usize(sig, Arc::clone(&which), sig as usize)
                .context("cannot install the signal handlers")?;
            signal_hook::flag::register(sig, Arc::clone(&stop))
                .context("cannot install the signal handlers")?;
        }
        // The handlers only set flags (all a handler may safely do); this thread says what
        // happens next, at once rather than when the step ends.
        let notice = Arc::new(Notice { doing, said: AtomicBool::new(false) });
        let (flag, sig, n) = (Arc::clone(&stop), Arc::clone(&which), Arc::clone(&notice));
        std::thread::Builder::new()
            .name("signals".into())
            .spawn(move || {
                while !flag.load(Ordering::SeqCst) {
                    std::thread::sleep(Duration::from_millis(25));
                }
                n.say(sig.load(Ordering::SeqCst) as i32);
            })
            .context("cannot start the signal thread")?;
        Ok(StopSignals { stop, which, notice })
    }

    /// Prints what the stop does, unless the signal thread already has: called by a command
    /// right before it acts on the stop.
    pub fn announce(&self) {
        self.notice.say(self.which.load(Ordering::SeqCst) as i32);
    }

    /// Set once a stop signal has arrived.
    pub fn flag(&self) -> &AtomicBool {
        &self.stop
    }

    pub fn stopped(&self) -> bool {
        self.stop.load(Ordering::SeqCst)
    }

    /// 128 + the number of the signal that stopped the command (130 before any arrived).
    pub fn exit_status(&self) -> u8 {
        match self.which.load(Ordering::SeqCst) {
            0 => 130,
            s => (128 + s).min(255) as u8,
        }
    }
}
