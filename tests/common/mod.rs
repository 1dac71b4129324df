//! Helpers shared by the integration tests that drive the `calsim` binary
//! (`mod common;` in a test file).
//!
//! - [`calsim`]: run the binary with arguments in a working directory.
//! - [`text`]: its stdout and stderr as one string, for assertion messages.
//! - [`small_run`], [`copy_dir`]: the committed small run directory
//!   (`tests/data/rundir-small`) and a recursive copy, so a test works on its own copy.

#![allow(dead_code)] // each test crate uses its own subset

use std::path::{Path, PathBuf};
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

/// The committed small run directory (a finished run plus one failed and one
/// missing flow item; see `tests/report_fixture.rs`, which writes it).
pub fn small_run() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/rundir-small")
}

/// Copy the directory tree `from` to `to` (created if missing).
pub fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let (p, q) = (e.path(), to.join(e.file_name()));
        if p.is_dir() {
            copy_dir(&p, &q)
        } else {
            std::fs::copy(&p, &q).unwrap();
        }
    }
}
