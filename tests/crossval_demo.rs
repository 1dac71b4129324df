//! `calsim crossval` on the built-in demo with both engines: the
//! native run, then LIGGGHTS on the same settled bed and OpenFOAM on the same
//! pore voxels, each comparison against its documented tolerance
//! (`report::crossval` module doc). Needs LIGGGHTS and OpenFOAM: skips with a
//! reason when either is missing, fails under `CALSIM_REQUIRE_EXTERNAL=1`.
//!
//! What is expected, and why (measured at the defaults on 2026-12-22 in
//! `docs/validation-openfoam.md`, "At the defaults"):
//! - the DEM part (like for like) passes: porosity is judged everywhere. The
//!   pressures of so small a bed may be "not judged" at any degree (twice the
//!   native self-spread above the tolerance, `docs/dem.md`). All four were judged
//!   and within 1.3 % when measured, but the bed is chaotic before it jams, so
//!   that is not pinned;
//! - the streamline tortuosities pass (within the 1 % tolerance; at most 0.8 % was
//!   measured);
//! - the permeability does not reach the 2 % engine agreement at the demo's 16
//!   voxels per particle diameter. The native MAC scheme and OpenFOAM's
//!   collocated scheme differ at throats one or two voxels wide: native is
//!   higher by 4.5–8.8 % along x and y and 7.0–17.7 % along z, and the gap halves
//!   with each halving of the voxel. The test pins that state: crossval exits 3
//!   naming only permeability rows, and prints the resolution note. Every gap is
//!   the one the doc's table gives ([`DOCUMENTED_K_GAP_PCT`]) within one percentage
//!   point: both engines are deterministic on one input, so a gap that moves means
//!   the table in the doc no longer describes the software.

mod common;
use common::*;

use calsim::engine::tools::require_or_skip;

/// native / OpenFOAM − 1 of the bulk K, in per cent, at 0 / 10 / 20 / 30 % (rows) along
/// x / y / z (columns): the table "At the defaults" of `docs/validation-openfoam.md`.
const DOCUMENTED_K_GAP_PCT: [[f64; 3]; 4] = [
    [4.7, 4.5, 7.0],
    [5.7, 5.2, 8.5],
    [7.0, 7.3, 11.3],
    [8.8, 8.5, 17.7],
];
/// How far (percentage points) a measured gap may lie from the documented one: the table
/// rounds to 0.1, and the allowance leaves room for a different floating-point order in an
/// external solver build, not for a change of method.
const GAP_ALLOWANCE_PCT: f64 = 1.0;

#[test]
fn crossval_on_the_demo_dem_and_tau_pass_k_gap_is_pinned() {
    let test = "crossval_on_the_demo_dem_and_tau_pass_k_gap_is_pinned";
    if require_or_skip("liggghts", test).is_none() || require_or_skip("openfoam", test).is_none() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let demo = calsim(&["demo", "-o", "demo", "--quiet"], d);
    assert!(demo.status.success(), "{}", text(&demo));

    let cv = calsim(&["crossval", "demo/run", "--json"], d);
    let out = String::from_utf8_lossy(&cv.stdout).into_owned();
    let v: serde_json::Value = serde_json::from_str(&out)
        .unwrap_or_else(|e| panic!("crossval --json is not JSON ({e}):\n{}", text(&cv)));
    let tables = v["tables"].as_array().expect("tables");
    let parts: Vec<&str> = tables.iter().filter_map(|t| t["part"].as_str()).collect();
    assert_eq!(parts, ["dem", "flow"], "{out}");
    for t in tables {
        let rows = t["table"]["rows"].as_array().expect("rows");
        assert!(!rows.is_empty(), "{out}");
        // Every row names its tolerance and both values.
        for r in rows {
            assert!(r["native"].is_number() && r["external"].is_number(), "{r}");
        }
    }
    // The flow part compares permeability and streamline tortuosity in x, y, z at every degree.
    let flow_rows = tables[1]["table"]["rows"].as_array().unwrap();
    assert_eq!(flow_rows.len(), 4 * 3 * 2, "{out}");
    // DEM part: every row passes, or (pressure only) is not judged because the
    // native engine's own self-spread is too large on this 30-sphere bed; porosity
    // is always judged.
    let dem_rows = tables[0]["table"]["rows"].as_array().unwrap();
    assert_eq!(tables[0]["pass"], true, "{out}");
    for r in dem_rows {
        if r["quantity"] == "porosity" {
            assert_eq!(r["pass"], true, "DEM row beyond tolerance: {r}");
        } else {
            assert_eq!(r["quantity"], "top_pressure_pa", "{r}");
            assert!(r["pass"] == true || r["unresolvable"] == true, "{r}");
        }
    }
    // Flow part: τ passes everywhere; every K gap is the documented one.
    let mut gaps = Vec::new();
    for r in flow_rows {
        let q = r["quantity"].as_str().unwrap();
        match q {
            "tortuosity_streamline" => assert_eq!(r["pass"], true, "{r}"),
            "permeability_m2" => {
                let (n, e) = (
                    r["native"].as_f64().unwrap(),
                    r["external"].as_f64().unwrap(),
                );
                let degree = r["degree_pct"].as_f64().unwrap();
                let row = [0.0, 10.0, 20.0, 30.0]
                    .iter()
                    .position(|&d| d == degree)
                    .unwrap_or_else(|| panic!("unexpected degree: {r}"));
                let col = ["x", "y", "z"]
                    .iter()
                    .position(|&a| r["direction"] == a)
                    .unwrap_or_else(|| panic!("unexpected direction: {r}"));
                let gap = 100.0 * (n / e - 1.0);
                let documented = DOCUMENTED_K_GAP_PCT[row][col];
                println!(
                    "K gap at {degree} % along {}: {gap:+.2} % (documented {documented:+.1} %)",
                    r["direction"]
                );
                gaps.push((gap, documented, r.clone()));
            }
            other => panic!("unexpected flow quantity {other}"),
        }
    }
    assert_eq!(gaps.len(), 12, "{out}");
    for (gap, documented, r) in &gaps {
        assert!(
            (gap - documented).abs() < GAP_ALLOWANCE_PCT,
            "K gap {gap:+.2} % against the documented {documented:+.1} %: {r}"
        );
    }
    let k_fail = flow_rows.iter().any(|r| r["pass"] == false);
    let expected = if k_fail { 3 } else { 0 };
    assert_eq!(cv.status.code(), Some(expected), "{}", text(&cv));
    if k_fail {
        let notes = v["notes"].as_array().expect("notes");
        assert!(
            notes.iter().any(|n| n
                .as_str()
                .unwrap_or("")
                .contains("voxels per particle diameter")),
            "{out}"
        );
    }
}
