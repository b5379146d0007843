//! Interruption: Ctrl-C, SIGTERM and SIGHUP (the `ctrlc` crate with its `termination`
//! feature) set a process-wide flag instead of killing the process, so a run can finish
//! the frame in flight, flush its queued PNGs and write run.json with
//! `"status": "interrupted"` (exit code 130). A second signal exits at once with 130,
//! after the run's "last words" (`LastWords`: run.json or validate.json brought up to
//! what is on disk, status "interrupted"; an unclosed video's temporary removed), so the
//! record never stays at "running". The frames already on disk are whole; a PNG being
//! written may leave its `.frame_NNNNN.png.tmp`, which a later `--force` run removes.
//!
//! Invariant: a command writes its record under the same lock its last words take, and
//! marks it final there, so the last words never overwrite a finished record.

use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::{Mutex, OnceLock};

type Words = Box<dyn FnOnce() + Send>;

static LAST_WORDS: Mutex<Option<Words>> = Mutex::new(None);

/// Exit code of an interrupted run (128 + SIGINT).
pub const EXIT_INTERRUPTED: u8 = 130;

static SIGNALS: AtomicU32 = AtomicU32::new(0);
static INSTALLED: OnceLock<Result<(), String>> = OnceLock::new();

/// Installs the handler once per process (later calls return the first outcome).
pub fn install() -> Result<(), String> {
    INSTALLED
        .get_or_init(|| {
            ctrlc::set_handler(|| {
                if SIGNALS.fetch_add(1, Ordering::SeqCst) >= 1 {
                    crate::app::console::error("\ninterrupted again: exiting now");
                    let words = LAST_WORDS.lock().unwrap_or_else(|e| e.into_inner()).take();
                    if let Some(words) = words {
                        words();
                    }
                    exit_now(i32::from(EXIT_INTERRUPTED));
                }
                crate::app::console::error(
                    "\ninterrupted: finishing the frame in flight (interrupt again to exit at once)",
                );
            })
            .map_err(|e| format!("cannot install the Ctrl-C handler: {e}"))
        })
        .clone()
}

/// Ends the process at once from the handler's thread. On Unix `_exit`: `exit` would run
/// the C atexit handlers (the GL driver's teardown among them) while the main thread is
/// still inside the driver, which can corrupt its heap and abort instead of exiting.
fn exit_now(code: i32) -> ! {
    #[cfg(unix)]
    // SAFETY: `_exit` takes a plain status and never returns; nothing is left to unwind
    // that the last words have not already written (the files are renamed into place).
    unsafe {
        libc::_exit(code)
    }
    #[cfg(not(unix))]
    std::process::exit(code)
}

/// Whether a signal arrived since the last `reset`.
pub fn requested() -> bool {
    SIGNALS.load(Ordering::SeqCst) > 0
}

/// Forgets earlier signals (at the start of a run).
pub fn reset() {
    SIGNALS.store(0, Ordering::SeqCst);
}

/// Acts as if a signal had arrived (tests, or a caller that wants the run to stop).
pub fn request() {
    SIGNALS.fetch_add(1, Ordering::SeqCst);
}

/// What a second signal runs before the process exits, while the guard lives (one at a
/// time: a new one replaces the old).
pub struct LastWords(());

impl LastWords {
    pub fn new(words: impl FnOnce() + Send + 'static) -> LastWords {
        *LAST_WORDS.lock().unwrap_or_else(|e| e.into_inner()) = Some(Box::new(words));
        LastWords(())
    }
}

impl Drop for LastWords {
    fn drop(&mut self) {
        LAST_WORDS.lock().unwrap_or_else(|e| e.into_inner()).take();
    }
}
