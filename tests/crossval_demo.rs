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
//! - the streamline tortuosities pass. At 30 % the bulk region's throats are one
//!   or two voxels wide, so there the test allows up to 3 % (0.5 % measured at 16
//!   voxels per diameter, 1.4 % at the earlier 10);
//! - the permeability does not reach the 2 % engine agreement at the demo's 16
//!   voxels per particle diameter. The native MAC scheme and OpenFOAM's
//!   collocated scheme differ at throats one or two voxels wide: native is
//!   higher by 4.5–8.8 % along x and y and 7.0–17.7 % along z, and the gap halves
//!   with each halving of the voxel. The test pins that state: crossval exits 3
//!   naming only permeability rows, native above OpenFOAM in each by less than
//!   25 %, and prints the resolution note. Once the gap closes it expects exit 0.

mod common;
use common::*;

use calsim::engine::tools::require_or_skip;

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
    // Flow part: τ passes everywhere; K is native-high by less than 25 %.
    for r in flow_rows {
        let q = r["quantity"].as_str().unwrap();
        match q {
            // The bulk region at 30 % (porosity about 0.2, throats one or two voxels wide) is
            // where the two fields differ most; elsewhere τ is within the 1 % tolerance.
            "tortuosity_streamline" if r["degree_pct"].as_f64() == Some(30.0) => {
                let d = r["rel_diff"].as_f64().unwrap();
                assert!(d.abs() < 0.03, "{r}");
            }
            "tortuosity_streamline" => assert_eq!(r["pass"], true, "{r}"),
            "permeability_m2" => {
                let (n, e) = (
                    r["native"].as_f64().unwrap(),
                    r["external"].as_f64().unwrap(),
                );
                assert!(n > e && n / e - 1.0 < 0.25, "{r}");
            }
            other => panic!("unexpected flow quantity {other}"),
        }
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
