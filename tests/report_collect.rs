//! `report::collect` on the committed small run directory (tests/data/rundir-small):
//! the pinned CSV header, rows and blanks, results.json provenance, valid PNG/SVG
//! figures, overlays of several runs, and a partly finished run.

use calsim::report::{self, PINNED_COLUMNS};
use std::path::{Path, PathBuf};

mod common;
use common::{copy_dir, small_run};

fn run_copy(tmp: &Path, name: &str) -> PathBuf {
    let d = tmp.join(name);
    copy_dir(&small_run(), &d);
    d
}

/// PNG signature, IHDR size, and a final IEND chunk.
fn png_size(path: &Path) -> (u32, u32) {
    let b = std::fs::read(path).unwrap();
    assert_eq!(
        &b[..8],
        b"\x89PNG\r\n\x1a\n",
        "{} is not a PNG",
        path.display()
    );
    assert_eq!(&b[12..16], b"IHDR");
    let w = u32::from_be_bytes(b[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(b[20..24].try_into().unwrap());
    assert_eq!(
        &b[b.len() - 8..b.len() - 4],
        b"IEND",
        "{} is truncated",
        path.display()
    );
    // A drawn figure is far larger than an empty 900×600 canvas would compress to.
    assert!(b.len() > 10_000, "{} is suspiciously small", path.display());
    (w, h)
}

fn check_svg(path: &Path) -> String {
    let s = std::fs::read_to_string(path).unwrap();
    assert!(s.trim_start().starts_with("<svg") || s.trim_start().starts_with("<?xml"));
    assert!(
        s.trim_end().ends_with("</svg>"),
        "{} is not a complete SVG",
        path.display()
    );
    assert!(
        s.contains("<polyline") || s.contains("<path"),
        "{} has no lines",
        path.display()
    );
    s
}

#[test]
fn collect_writes_the_pinned_table_and_figures() {
    let t = tempfile::tempdir().unwrap();
    let run = run_copy(t.path(), "run");
    let info = report::collect(std::slice::from_ref(&run), None).unwrap();
    assert_eq!(info.out_dir, run.join("results"));

    // CSV: pinned header exactly, in order; one row per degree.
    let csv = std::fs::read_to_string(&info.results_csv).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(&header[..PINNED_COLUMNS.len()], &PINNED_COLUMNS[..]);
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 4);
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    assert_eq!(rows[0][col("case")], "rundir-small");
    assert_eq!(
        rows.iter()
            .map(|r| r[col("degree_pct")])
            .collect::<Vec<_>>(),
        ["0.0", "10.0", "20.0", "30.0"]
    );
    assert_eq!(rows[1][col("dem_engine")], "native");
    assert_eq!(rows[1][col("flow_engine")], "native");
    // Degree 30: y failed, z never ran → blank; x there.
    assert_eq!(rows[3][col("permeability_yy_m2")], "");
    assert_eq!(rows[3][col("permeability_zz_m2")], "");
    assert!(!rows[3][col("permeability_xx_m2")].is_empty());
    // Values come from the run files (transport.json of 10/x).
    let t10: calsim::model::DirectionTransport =
        serde_json::from_slice(&std::fs::read(run.join("flow/10/x/transport.json")).unwrap())
            .unwrap();
    // The pinned column is the bulk value, the whole bed's is the confined column.
    let k: f64 = rows[1][col("permeability_xx_m2")].parse().unwrap();
    assert_eq!(Some(k), t10.bulk.as_ref().and_then(|b| b.permeability_m2));
    let k_confined: f64 = rows[1][col("permeability_xx_confined_m2")].parse().unwrap();
    assert_eq!(k_confined, t10.permeability_m2);
    // Inclination from the bodies of the packing.
    let p10: calsim::model::Packing =
        serde_json::from_slice(&std::fs::read(run.join("dem/packing-10.json")).unwrap()).unwrap();
    let inc: f64 = rows[1][col("inclination_deg_mean")].parse().unwrap();
    assert_eq!(inc, p10.mean_inclination_deg().unwrap());
    // ε/τ extra column = porosity / τ, both of the bulk region (the pinned τ is the bulk one).
    let eps: f64 = t10.bulk.as_ref().unwrap().porosity;
    let tau: f64 = rows[1][col("tortuosity_streamline_xx")].parse().unwrap();
    let eff: f64 = rows[1][col("effective_transport_streamline_xx")]
        .parse()
        .unwrap();
    assert!((eff - eps / tau).abs() < 1e-15);

    // What is missing is listed.
    assert!(
        info.missing.iter().any(|m| m.contains("flow 30/z")),
        "{:?}",
        info.missing
    );
    assert!(
        info.missing.iter().any(|m| m.contains("30/y failed")),
        "{:?}",
        info.missing
    );
    assert_eq!(info.rows.len(), 4);

    // results.json: same rows plus provenance.
    let j: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&info.results_json).unwrap()).unwrap();
    assert_eq!(j["rows"].as_array().unwrap().len(), 4);
    let case_text = std::fs::read(run.join("case.resolved.toml")).unwrap();
    assert_eq!(
        j["runs"][0]["case_hash_blake3"],
        blake3::hash(&case_text).to_hex().to_string()
    );
    assert_eq!(j["runs"][0]["engines"][0]["engine"], "native");
    assert!(j["runs"][0]["stage_wall_s"]["dem"].as_f64().unwrap() > 0.0);
    assert_eq!(j["runs"][0]["solves"].as_array().unwrap().len(), 10);
    assert_eq!(j["calsim_version"], calsim::VERSION);

    // Figures: each PNG (at least 1800 px wide: 300 dpi at 6 in) and SVG.
    let stems = [
        "porosity",
        "tortuosity_streamline",
        "tortuosity_factor",
        "permeability",
        "tortuosity_vs_porosity",
        "permeability_vs_porosity",
        "inclination",
        "top_pressure",
    ];
    for s in stems {
        assert!(
            info.plots.contains(&info.out_dir.join(format!("{s}.png"))),
            "{s}"
        );
    }
    for s in stems {
        let png = info.out_dir.join(format!("{s}.png"));
        let (w, h) = png_size(&png);
        assert!(w >= 1800 && h >= 1200, "{s}: {w} x {h}");
        let svg = check_svg(&info.out_dir.join(format!("{s}.svg")));
        assert!(!svg.contains(" um"), "{s}: µm, not um");
    }
    // The directions are in one frame with a legend; powers of ten as superscripts.
    let svg = check_svg(&info.out_dir.join("permeability.svg"));
    assert!(svg.contains("along x") && svg.contains("along y"), "{svg}");
    assert!(svg.contains("10⁻¹"), "log ticks print as powers of ten");
    // One series: no legend.
    let svg = check_svg(&info.out_dir.join("top_pressure.svg"));
    assert!(!svg.contains("\ntop plate\n"));

    // Cell results: the cell module's table and figures, and the cell_* columns.
    assert_eq!(info.cell_csv, [info.out_dir.join("cell.csv")]);
    let cell = std::fs::read_to_string(&info.cell_csv[0]).unwrap();
    assert!(cell.starts_with("degree,capacity_ah,dod,"), "{cell}");
    assert_eq!(cell.lines().count(), 1 + 3);
    assert!(!rows[2][col("cell_dod")].is_empty());
    assert_eq!(rows[3][col("cell_dod")], "");
    assert!(info.out_dir.join("cell_dod.png").is_file());

    let summary = std::fs::read_to_string(&info.summary_md).unwrap();
    assert!(summary.contains("rundir-small"));
    assert!(summary.contains("not finished"));
}

#[test]
fn several_runs_overlay_in_one_set_of_figures() {
    let t = tempfile::tempdir().unwrap();
    let a = run_copy(t.path(), "a");
    let b = run_copy(t.path(), "b");
    let case = b.join("case.resolved.toml");
    let text = std::fs::read_to_string(&case)
        .unwrap()
        .replace("\"rundir-small\"", "\"second\"");
    std::fs::write(&case, text).unwrap();
    let out = t.path().join("combined");
    let info = report::collect(&[a, b], Some(&out)).unwrap();
    let csv = std::fs::read_to_string(out.join("results.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 8);
    assert!(csv.contains("\nsecond,"));
    let svg = std::fs::read_to_string(out.join("porosity.svg")).unwrap();
    assert!(svg.contains("rundir-small") && svg.contains("second"));
    // Per-direction figures of several runs: one panel per direction.
    let svg = std::fs::read_to_string(out.join("permeability.svg")).unwrap();
    assert!(
        svg.contains("\nalong x\n") && svg.contains("\nalong y\n"),
        "{svg}"
    );
    assert!(info.missing.iter().any(|m| m.starts_with("second: ")));
    // VTK per run.
    assert!(out.join("vtk/rundir-small/rundir-small.pvd").is_file());
    assert!(out.join("vtk/second/second.pvd").is_file());
}

#[test]
fn a_run_without_flow_still_collects() {
    let t = tempfile::tempdir().unwrap();
    let run = run_copy(t.path(), "run");
    std::fs::remove_dir_all(run.join("flow")).unwrap();
    let info = report::collect(&[run], None).unwrap();
    assert!(info.missing.iter().any(|m| m == "flow 0/x"));
    let stems: Vec<String> = info
        .plots
        .iter()
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    assert!(!stems.contains(&"permeability".to_string()));
    assert!(stems.contains(&"porosity".to_string()));
    assert!(info.rows.iter().all(|r| r.permeability_xx_m2.is_none()));
}

#[test]
fn a_broken_file_of_a_finished_stage_names_the_file() {
    let t = tempfile::tempdir().unwrap();
    let run = run_copy(t.path(), "run");
    std::fs::write(run.join("pore/10/pore.json"), "{ not json").unwrap();
    let e = report::collect(&[run], None).unwrap_err();
    assert_eq!(e.exit_code(), 2);
    assert!(e.to_string().contains("pore/10/pore.json"), "{e}");
}
