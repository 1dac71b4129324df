//! The run directory's contract, end to end through the binary with the native
//! engines on a tiny bed: skip-if-current, a changed input re-runs exactly its
//! dependants, `--force`, the lock, status, and resuming after `kill -9`.

mod common;
use common::*;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const TINY: &str = r#"schema = 1
name = "tiny"
seed = 3

[particles]
shape = "sphere"
diameter_um = 8.0
count = 12

[box]
side_um = 20.0

[calendering]
degrees_pct = [0, 20]

[pore]
voxel_size_um = 1.0

[flow]
directions = ["x", "z"]

[cell]
engine = "none"
"#;

fn ok(out: &Output) -> String {
    let stdout = String::from_utf8_lossy(&out.stdout).to_string();
    assert!(
        out.status.success(),
        "exit {:?}\nstdout: {stdout}\nstderr: {}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

fn prepare(dir: &Path, text: &str) -> PathBuf {
    std::fs::write(dir.join("case.toml"), text).unwrap();
    ok(&calsim(
        &["prepare", "case.toml", "-o", "run", "--force"],
        dir,
    ));
    dir.join("run")
}

/// A direction's transport record without its timings (which differ run to run).
fn transport(run: &Path, deg: &str, axis: &str) -> serde_json::Value {
    let text =
        std::fs::read_to_string(run.join("flow").join(deg).join(axis).join("transport.json"))
            .unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    if let Some(m) = v.as_object_mut() {
        m.retain(|k, _| !k.contains("wall") && !k.ends_with("_s"));
    }
    v
}

#[test]
fn changed_inputs_rerun_exactly_their_dependants() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    prepare(dir, TINY);
    let first = ok(&calsim(&["run", "run", "--quiet"], dir));
    assert!(
        first.contains("dem 1 run, 0 current; pore 2 run, 0 current; flow 4 run, 0 current"),
        "{first}"
    );

    // Nothing changed: everything is current.
    let again = ok(&calsim(&["run", "run", "--quiet"], dir));
    assert!(
        again.contains("dem 0 run, 1 current; pore 0 run, 2 current; flow 0 run, 4 current"),
        "{again}"
    );

    // A flow-only change re-runs the flow items only.
    prepare(
        dir,
        &TINY.replace(
            "directions = [\"x\", \"z\"]",
            "directions = [\"x\", \"z\"]\nviscosity_pa_s = 1e-3",
        ),
    );
    let flow_only = ok(&calsim(&["run", "run", "--quiet"], dir));
    assert!(
        flow_only.contains("dem 0 run, 1 current; pore 0 run, 2 current; flow 4 run, 0 current"),
        "{flow_only}"
    );

    // A voxel-size change re-runs pore and, because the masks change, flow; not the DEM.
    prepare(
        dir,
        &TINY.replace("voxel_size_um = 1.0", "voxel_size_um = 0.8"),
    );
    let pore = ok(&calsim(&["run", "run", "--quiet"], dir));
    assert!(
        pore.contains("dem 0 run, 1 current; pore 2 run, 0 current; flow 4 run, 0 current"),
        "{pore}"
    );

    // --force re-runs everything.
    let forced = ok(&calsim(
        &["run", "run", "--quiet", "--force", "--stop-after", "dem"],
        dir,
    ));
    assert!(forced.contains("dem 1 run, 0 current"), "{forced}");

    // Status lists every item as done.
    let status = ok(&calsim(&["status", "run"], dir));
    assert_eq!(
        status.lines().filter(|l| l.contains(" done ")).count(),
        1 + 2 + 4,
        "{status}"
    );
}

#[test]
fn a_second_run_on_a_locked_directory_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let run = prepare(tmp.path(), TINY);
    // pid 1 is always alive: the directory looks busy.
    std::fs::write(run.join(".calsim.lock"), "1\n").unwrap();
    let out = calsim(&["run", "run", "--quiet"], tmp.path());
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("in use by another calsim (pid 1)"),
        "{stderr}"
    );
    assert!(!run.join("dem/manifest.json").exists());
}

#[test]
fn sigkill_mid_run_then_resume_gives_the_uninterrupted_results() {
    let tmp = tempfile::tempdir().unwrap();
    let a = tmp.path().join("a");
    let b = tmp.path().join("b");
    std::fs::create_dir_all(&a).unwrap();
    std::fs::create_dir_all(&b).unwrap();
    prepare(&a, TINY);
    prepare(&b, TINY);
    ok(&calsim(&["run", "run", "--quiet"], &a));

    // Start b, kill -9 it once its DEM has finished (mid pore/flow), then resume.
    let mut child = Command::new(env!("CARGO_BIN_EXE_calsim"))
        .current_dir(&b)
        .args(["run", "run", "--quiet"])
        .spawn()
        .unwrap();
    let dem_manifest = b.join("run/dem/manifest.json");
    let start = std::time::Instant::now();
    while !dem_manifest.exists() && start.elapsed().as_secs() < 120 {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let _ = child.kill(); // SIGKILL
    let _ = child.wait();
    let resumed = ok(&calsim(&["run", "run", "--quiet"], &b));
    assert!(
        resumed.contains("dem 0 run, 1 current"),
        "the finished DEM must be kept: {resumed}"
    );
    for deg in ["0", "20"] {
        for axis in ["x", "z"] {
            assert_eq!(
                transport(&a.join("run"), deg, axis),
                transport(&b.join("run"), deg, axis),
                "{deg}/{axis}"
            );
        }
    }
}
