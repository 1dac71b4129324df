//! A study through the Slurm executor on a real (one-node) Slurm: the demo × 2
//! realisations with the native engines (degrees 0 and 30, flow along z, to keep
//! it to seconds). Checks that `results.csv` is byte-identical to the local
//! executor's, that a failed item cancels its member's later stages (exit 1,
//! `failure.json` naming why), and that killing calsim mid-study and running it
//! again reconnects to the submitted job arrays instead of submitting them again.
//!
//! Needs `sbatch` and a running cluster (`scripts/start-slurm.sh`; `.ci/run` starts
//! one): skips with a reason without `sbatch`, fails under `CALSIM_REQUIRE_EXTERNAL=1`.

mod common;
use common::*;

use calsim::engine::tools::require_or_skip;
use std::path::Path;
use std::time::{Duration, Instant};

const STUDY: &str = r#"[study]
name = "slurm-demo"
realisations = 2
engines = { dem = "native", flow = "native", cell = "none" }
overrides.calendering.degrees_pct = [0, 30]
overrides.flow.directions = ["z"]
# Coarser than the default voxel: this test is about the executor, not the numbers.
overrides.pore.voxel_size_um = 1.0

[[case]]
preset = "demo"

[slurm]
cpus_per_task = 1
"#;

fn ok(o: &std::process::Output) -> String {
    assert!(
        o.status.success(),
        "exit {:?}\n{}",
        o.status.code(),
        text(o)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn prepare(d: &Path, name: &str) {
    std::fs::write(d.join("s.toml"), STUDY).unwrap();
    ok(&calsim(&["prepare", "s.toml", "-o", name], d));
}

fn jobs(d: &Path, name: &str) -> serde_json::Value {
    let p = d.join(name).join("slurm/jobs.json");
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

#[test]
fn slurm_executor_matches_local_cancels_dependents_and_reconnects() {
    let test = "slurm_executor_matches_local_cancels_dependents_and_reconnects";
    if require_or_skip("sbatch", test).is_none() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();

    // The local executor's results, then the same study through Slurm.
    prepare(d, "local");
    ok(&calsim(&["run", "local", "--quiet"], d));
    ok(&calsim(&["collect", "local"], d));
    prepare(d, "slurm");
    let out = ok(&calsim(&["run", "slurm", "--executor", "slurm"], d));
    assert!(out.contains("demo/r02: done (slurm)"), "{out}");
    ok(&calsim(&["collect", "slurm"], d));
    let a = std::fs::read(d.join("local/results/results.csv")).unwrap();
    let b = std::fs::read(d.join("slurm/results/results.csv")).unwrap();
    assert_eq!(String::from_utf8_lossy(&a), String::from_utf8_lossy(&b));
    let arrays = jobs(d, "slurm")["arrays"].as_array().unwrap().len();
    assert_eq!(arrays, 3, "one array per stage: dem, pore, flow");

    // A second run reconnects to the finished arrays: nothing is submitted again.
    let again = calsim(&["run", "slurm", "--executor", "slurm"], d);
    assert!(text(&again).contains("reconnected"), "{}", text(&again));
    assert_eq!(jobs(d, "slurm")["history"].as_array().unwrap().len(), 0);

    // A failed item cancels its member's later stages; the other member finishes.
    prepare(d, "fail");
    ok(&calsim(
        &["run", "fail", "--stop-after", "dem", "--quiet"],
        d,
    ));
    rewrite_output(&d.join("fail/demo/r02/dem"), "packing-0.json", b"{}");
    let o = calsim(&["run", "fail", "--executor", "slurm"], d);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(text(&o).contains("demo/r02"), "{}", text(&o));
    let pore_fail = d.join("fail/demo/r02/pore/0/failure.json");
    assert!(pore_fail.is_file(), "{}", text(&o));
    let cancelled = std::fs::read_to_string(d.join("fail/demo/r02/flow/0/z/failure.json")).unwrap();
    assert!(
        cancelled.contains("cancelled") && cancelled.contains("pore job"),
        "{cancelled}"
    );
    assert!(d.join("fail/demo/r01/flow/30/z/manifest.json").is_file());
    let status = ok(&calsim(&["status", "fail"], d));
    assert!(status.contains("failed"), "{status}");

    // Kill calsim once every array is submitted; the re-run reconnects and finishes.
    prepare(d, "kill");
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_calsim"))
        .current_dir(d)
        .args(["run", "kill", "--executor", "slurm", "--quiet"])
        .spawn()
        .unwrap();
    let start = Instant::now();
    let submitted = loop {
        let p = d.join("kill/slurm/jobs.json");
        if let Ok(t) = std::fs::read_to_string(&p) {
            let v: serde_json::Value = serde_json::from_str(&t).unwrap_or_default();
            if v["arrays"].as_array().is_some_and(|a| a.len() == 3) {
                break v;
            }
        }
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "arrays not submitted"
        );
        std::thread::sleep(Duration::from_millis(50));
    };
    child.kill().unwrap();
    let _ = child.wait();
    let o = calsim(&["run", "kill", "--executor", "slurm"], d);
    ok(&o);
    assert!(!text(&o).contains("submitted"), "{}", text(&o));
    let after = jobs(d, "kill");
    assert_eq!(after["arrays"], submitted["arrays"], "the same job ids");
    ok(&calsim(&["collect", "kill"], d));
    let c = std::fs::read(d.join("kill/results/results.csv")).unwrap();
    assert_eq!(String::from_utf8_lossy(&a), String::from_utf8_lossy(&c));
}
