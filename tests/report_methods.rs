//! The methods block and the stages' warnings in `summary.md` and `results.json`,
//! on a tiny bed run end to end with the native engines (DEM, pore, flow, cell):
//! the values come from the stage records, and a warning written into a stage
//! record (here `dem/dem.json` and a flow `transport.json`) reaches the summary.

mod common;
use common::*;

use std::path::Path;

const TINY: &str = r#"schema = 1
name = "tiny-methods"
seed = 5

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
engine = "native"
direction = "z"
"#;

fn ok(out: &std::process::Output) {
    assert!(
        out.status.success(),
        "exit {:?}\nstdout: {}\nstderr: {}",
        out.status.code(),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Add `text` to the JSON array `key` of the record at `path` (creating the array), as
/// the stage that wrote the record would have.
fn inject(path: &Path, key: &str, text: &str) {
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let o = v.as_object_mut().unwrap();
    let arr = o
        .entry(key)
        .or_insert_with(|| serde_json::json!([]))
        .as_array_mut()
        .unwrap();
    arr.push(serde_json::json!(text));
    let name = path.file_name().unwrap().to_str().unwrap();
    rewrite_output(
        path.parent().unwrap(),
        name,
        serde_json::to_string_pretty(&v).unwrap().as_bytes(),
    );
}

#[test]
fn summary_states_the_methods_and_every_stage_warning() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    std::fs::write(dir.join("case.toml"), TINY).unwrap();
    ok(&calsim(&["prepare", "case.toml", "-o", "run"], dir));
    ok(&calsim(&["run", "run", "--quiet"], dir));
    let run = dir.join("run");

    inject(
        &run.join("dem/dem.json"),
        "warnings",
        "injected DEM warning: bed still moving",
    );
    inject(
        &run.join("flow/20/z/transport.json"),
        "warnings",
        "injected flow warning: check me",
    );
    ok(&calsim(&["collect", "run"], dir));

    let summary = std::fs::read_to_string(run.join("results/summary.md")).unwrap();
    for want in [
        "### Methods",
        // From dem.json: the simulated plate speed over the case's (speed_scale 10).
        "plate speed 1.000e-1 m/s simulated = 10 × the case's 1.000e-2 m/s",
        "time step ",
        "settling gravity ",
        "Potyondy–Cundall binder bonds",
        // pore.json voxel and the case's d32.
        "voxel 1 µm, d32 8 µm, 8.0 voxels per d32",
        // The default since sub-voxel walls became it.
        "sub-voxel walls on",
        "x: periodic, plates as no-slip walls; z: inlet-outlet",
        "Re = 0.001",
        "parameter set Chen2020",
        "Total heat transfer coefficient [W.m-2.K-1] = 10",
        "### Warnings and notes",
        "**warning** (dem): injected DEM warning: bed still moving",
        "**warning** (flow 20/z): injected flow warning: check me",
        "note (dem): plate speed",
    ] {
        assert!(
            summary.contains(want),
            "summary.md lacks {want:?}:\n{summary}"
        );
    }
    assert!(summary.contains("warning(s)**: see Warnings and notes below"));

    // results.json carries the same block as data.
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("results/results.json")).unwrap())
            .unwrap();
    let m = &json["runs"][0]["methods"];
    let close = |v: &serde_json::Value, want: f64| (v.as_f64().unwrap() - want).abs() < 1e-9;
    assert!(close(&m["dem"]["speed_factor"], 10.0), "{m}");
    assert!(close(&m["pore"]["voxels_per_d32"], 8.0), "{m}");
    assert_eq!(m["flow"]["boundary"]["z"], "inlet-outlet");
    let notes = m["notes"].as_array().unwrap();
    assert!(notes
        .iter()
        .any(|n| n["severity"] == "warning" && n["stage"] == "flow" && n["item"] == "20/z"));
}
