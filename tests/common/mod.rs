//! Helpers shared by the integration tests that drive the `calsim` binary
//! (`mod common;` in a test file).
//!
//! - [`calsim`]: run the binary with arguments in a working directory.
//! - [`text`]: its stdout and stderr as one string, for assertion messages.

#![allow(dead_code)] // each test crate uses its own subset

use std::path::Path;
use std::process::{Command, Output};

/// Run `calsim ARGS` in `cwd` and wait for it.
pub fn calsim(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_calsim"))
        .current_dir(cwd)
        .args(args)
        .output()
        .unwrap()
}

/// Stdout followed by stderr.
pub fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}
