//! Cancelling a running native solve from another thread: [`request`], [`clear`],
//! [`requested`].
//!
//! Why process-wide: a cancel is what Ctrl-C asks for, and a signal is process-wide too. The
//! caller that waits for a solve (the Python bindings, which poll the interpreter's signal
//! handlers while the solve runs on another thread) calls [`request`]; the Stokes MINRES and
//! the diffusion CG check [`requested`] once per iteration and then end with
//! [`crate::Error::Interrupted`]. The waiting caller calls [`clear`] once the solve has ended.

use std::sync::atomic::{AtomicBool, Ordering};

static REQUESTED: AtomicBool = AtomicBool::new(false);

/// Ask every running native solve to stop at its next iteration.
pub fn request() {
    REQUESTED.store(true, Ordering::SeqCst);
}

/// Withdraw the request (after the cancelled solve has returned).
pub fn clear() {
    REQUESTED.store(false, Ordering::SeqCst);
}

/// Whether a stop has been requested.
pub fn requested() -> bool {
    REQUESTED.load(Ordering::Relaxed)
}

/// `Err(Interrupted)` when a stop has been requested: for the steps between iterations.
pub fn check() -> crate::Result<()> {
    if requested() {
        Err(crate::Error::Interrupted)
    } else {
        Ok(())
    }
}
