//! Helpers shared by the integration tests that drive the `calsim` binary
//! (`mod common;` in a test file).
//!
//! - [`calsim`]: run the binary with arguments in a working directory.
//! - [`text`]: its stdout and stderr as one string, for assertion messages.
//! - [`small_run`], [`copy_dir`]: the committed small run directory
//!   (`tests/data/rundir-small`) and a recursive copy, so a test works on its own copy.
//! - [`flow`]: the Zick & Homsy array image and a flow request, for the flow tests.
//! - [`cell`]: discharge comparisons and the demo's cell inputs, for the cell tests.
//! - [`ellipsoid_bed`]: the 6c bed of the DEM parity checks and studies, its LIGGGHTS run
//!   and the measures both take of it.
//! - [`rewrite_output`]: replace an output of a finished item and record it in the item's
//!   manifest, so a test can plant a fault or a note in a finished run.
//! - [`bruggeman_cell_inputs`]: cell-model inputs from a calendering model instead
//!   of a flow run (solid volume conserved, Bruggeman tortuosity).

#![allow(dead_code)] // each test crate uses its own subset

pub mod cell;
pub mod ellipsoid_bed;
pub mod flow;

use calsim::cell::CellInputs;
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

/// Cell inputs at `degree` % calendering of an electrode of porosity `eps0`:
/// the solid volume is conserved while the thickness shrinks by s = 1 − d/100,
/// so ε = 1 − (1 − ε₀)/s, and the tortuosity is Bruggeman's τ = ε^(−1/2).
pub fn bruggeman_cell_inputs(degree: f64, eps0: f64, particle_radius_m: f64) -> CellInputs {
    let s = 1.0 - degree / 100.0;
    let eps = 1.0 - (1.0 - eps0) / s;
    CellInputs {
        degree_pct: degree,
        porosity: eps,
        tortuosity_streamline: Some(eps.powf(-0.5)),
        tortuosity_factor: None,
        thickness_scale: s,
        particle_radius_m,
        porosity_uncalendered: eps0,
    }
}

/// Replace the output `name` of the finished item in `item_dir` with `bytes` and record the
/// new content in the item's manifest, as if the stage had written it. How a test plants a
/// fault or a note in a finished run: an edit alone makes the item stale, and `run` redoes it.
pub fn rewrite_output(item_dir: &Path, name: &str, bytes: &[u8]) {
    use calsim::workflow::manifest::{hash_file, Manifest};
    std::fs::write(item_dir.join(name), bytes).unwrap();
    let mut m = Manifest::read(item_dir).expect("a finished item");
    m.outputs
        .insert(name.into(), hash_file(&item_dir.join(name)).unwrap());
    m.write(item_dir).unwrap();
}
