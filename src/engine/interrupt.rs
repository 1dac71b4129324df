//! Ctrl-C (SIGINT) and SIGTERM while calsim works: the whole run stops, every finished item
//! is kept, and an external solver is stopped with its process group.
//!
//! [`install`] puts one handler on SIGINT and SIGTERM for the life of the process. While an
//! external command runs ([`ExternalGuard`]), the handler only records the signal: the
//! runner then stops the command's process group (SIGTERM, then SIGKILL) and returns
//! [`crate::Error::Interrupted`], and the stage loops start no further item
//! ([`requested`]). While only native code runs, the handler restores the default action
//! and re-raises the signal, so calsim ends at once as it would without a handler: every
//! item writes its manifest last and atomically, so a killed run resumes where it stopped.
//! The handler never swallows a signal: after the first one, a second ends calsim at once.

use std::sync::atomic::{AtomicI32, AtomicUsize, Ordering};

/// The signal received (0: none).
static RECEIVED: AtomicI32 = AtomicI32::new(0);

/// External commands running now.
static EXTERNAL: AtomicUsize = AtomicUsize::new(0);

extern "C" fn on_signal(sig: libc::c_int) {
    // Only async-signal-safe calls here: atomics, signal, raise.
    let first = RECEIVED
        .compare_exchange(0, sig, Ordering::SeqCst, Ordering::SeqCst)
        .is_ok();
    if !first || EXTERNAL.load(Ordering::SeqCst) == 0 {
        // SAFETY: resetting to the default action and re-raising ends the process as the
        // signal would have without a handler.
        unsafe {
            libc::signal(sig, libc::SIG_DFL);
            libc::raise(sig);
        }
    }
}

/// Install the handler on SIGINT and SIGTERM (idempotent). The binary calls it once at
/// start; a library user who does not keeps the default actions.
pub fn install() {
    let handler = on_signal as extern "C" fn(libc::c_int) as libc::sighandler_t;
    // SAFETY: the handler only touches atomics and calls async-signal-safe functions.
    unsafe {
        libc::signal(libc::SIGINT, handler);
        libc::signal(libc::SIGTERM, handler);
    }
}

/// The signal that asked calsim to stop, if one did.
pub fn requested() -> Option<i32> {
    match RECEIVED.load(Ordering::SeqCst) {
        0 => None,
        s => Some(s),
    }
}

/// Held while an external command runs: a signal then stops the command instead of calsim.
pub struct ExternalGuard(());

impl ExternalGuard {
    pub fn new() -> ExternalGuard {
        EXTERNAL.fetch_add(1, Ordering::SeqCst);
        ExternalGuard(())
    }
}

impl Default for ExternalGuard {
    fn default() -> Self {
        ExternalGuard::new()
    }
}

impl Drop for ExternalGuard {
    fn drop(&mut self) {
        EXTERNAL.fetch_sub(1, Ordering::SeqCst);
    }
}
