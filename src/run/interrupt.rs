//! SIGINT and SIGTERM: the process-wide interrupt state (docs/formats.md,
//! "Output files").
//!
//! [`install`] starts one listener thread (the `signal-hook` crate, so the
//! handler itself only writes to a pipe: nothing unsafe runs in signal
//! context). On a signal the listener sets the flag that [`requested`]
//! reads, removes every temporary file registered with [`Temporary`]
//! (an output being written), and ends the process as the signal would
//! have (`emulate_default_handler`: the shell sees "killed by SIGINT").
//!
//! What the run does on an interrupt is decided here, in one place. By
//! default a signal ends the process at once and leaves nothing behind. A
//! run that finishes its current unit of work and writes what it has done
//! (`radsense run`: the measurement vector marked `interrupted` and the
//! checkpoint; docs/scaling.md) polls [`requested`] between units and sets
//! [`set_exit_on_signal`]`(false)`, so the first signal only sets the flag;
//! a second one removes the temporaries and ends the process at once, so
//! the last checkpoint in place stays intact.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicI32, AtomicU32, Ordering};
use std::sync::{Mutex, Once};

static REQUESTED: AtomicBool = AtomicBool::new(false);
static EXIT_ON_SIGNAL: AtomicBool = AtomicBool::new(true);
static SIGNALS_SEEN: AtomicU32 = AtomicU32::new(0);
static SIGNAL: AtomicI32 = AtomicI32::new(0);
static TEMPORARIES: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
static INSTALL: Once = Once::new();

/// Start listening for SIGINT and SIGTERM (idempotent). Without it the
/// signals keep their default action and temporaries are left behind,
/// to be swept by the next writer (`output::file`).
pub fn install() {
    INSTALL.call_once(|| {
        use signal_hook::consts::{SIGINT, SIGTERM};
        let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) else {
            return;
        };
        let spawned = std::thread::Builder::new()
            .name("radsense-signals".into())
            .spawn(move || {
                for sig in signals.forever() {
                    let _ = SIGNAL.compare_exchange(0, sig, Ordering::SeqCst, Ordering::SeqCst);
                    REQUESTED.store(true, Ordering::SeqCst);
                    let seen = SIGNALS_SEEN.fetch_add(1, Ordering::SeqCst) + 1;
                    if EXIT_ON_SIGNAL.load(Ordering::SeqCst) || seen > 1 {
                        // The temporaries go only when the process ends:
                        // a run that stops gracefully is still writing
                        // its checkpoint and outputs through them.
                        remove_temporaries();
                        let _ = signal_hook::low_level::emulate_default_handler(sig);
                        std::process::exit(128 + sig);
                    }
                }
            });
        // A process that cannot start the thread keeps the default actions.
        drop(spawned);
    });
}

/// Whether SIGINT or SIGTERM has been received.
pub fn requested() -> bool {
    REQUESTED.load(Ordering::SeqCst)
}

/// The first signal received (2 for SIGINT, 15 for SIGTERM), if any.
pub fn signal() -> Option<i32> {
    match SIGNAL.load(Ordering::SeqCst) {
        0 => None,
        s => Some(s),
    }
}

/// The name of signal `sig` ("SIGINT", "SIGTERM").
pub fn signal_name(sig: i32) -> &'static str {
    match sig {
        2 => "SIGINT",
        15 => "SIGTERM",
        _ => "a signal",
    }
}

/// Whether the first signal ends the process (the default) or only sets
/// [`requested`] for the run to stop at its next unit boundary.
pub fn set_exit_on_signal(exit: bool) {
    EXIT_ON_SIGNAL.store(exit, Ordering::SeqCst);
}

fn remove_temporaries() {
    let list = match TEMPORARIES.lock() {
        Ok(l) => l,
        Err(poisoned) => poisoned.into_inner(),
    };
    for p in list.iter() {
        let _ = std::fs::remove_file(p);
    }
}

/// A file to remove if a signal ends the process while it exists; it is
/// forgotten when the guard is dropped (after the file was renamed into
/// place or removed).
pub struct Temporary {
    path: PathBuf,
}

impl Temporary {
    /// Register `path`.
    pub fn new(path: &Path) -> Temporary {
        let mut list = TEMPORARIES.lock().unwrap_or_else(|p| p.into_inner());
        list.push(path.to_path_buf());
        Temporary {
            path: path.to_path_buf(),
        }
    }
}

impl Drop for Temporary {
    fn drop(&mut self) {
        let mut list = TEMPORARIES.lock().unwrap_or_else(|p| p.into_inner());
        if let Some(i) = list.iter().position(|p| *p == self.path) {
            list.swap_remove(i);
        }
    }
}
