//! Study directories through the binary with the native engines: realisations of
//! the demo (rows per realisation and degree, finite 95 % intervals, seeds in the
//! resolved cases), status, archive / verify / reproduce of a study, study files
//! and their bad input (exit 2 before anything is written), and `--executor slurm`
//! without `sbatch` (exit 2). Kept to seconds: the demo stops after the pore stage.

mod common;
use common::*;

use std::path::Path;

fn ok(o: &std::process::Output) -> String {
    assert!(
        o.status.success(),
        "exit {:?}\n{}",
        o.status.code(),
        text(o)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(path).unwrap();
    let h = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|x| x.unwrap().iter().map(String::from).collect())
        .collect();
    (h, rows)
}

#[test]
fn realisations_give_a_row_per_realisation_and_degree_with_finite_intervals() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    ok(&calsim(&["init", "c", "--preset", "demo"], d));
    ok(&calsim(
        &["prepare", "c/case.toml", "--realisations", "2", "-o", "st"],
        d,
    ));
    let st = d.join("st");
    assert!(st.join("study.json").is_file());
    for (k, seed) in [("r01", 1), ("r02", 2)] {
        let resolved = std::fs::read_to_string(st.join(k).join("case.resolved.toml")).unwrap();
        assert!(
            resolved.contains(&format!("seed = {seed}\n")),
            "{k}: {resolved}"
        );
        assert!(st.join(k).join("plan.json").is_file());
    }
    ok(&calsim(
        &[
            "run",
            "st",
            "--stop-after",
            "pore",
            "--quiet",
            "--jobs",
            "2",
        ],
        d,
    ));
    let status = ok(&calsim(&["status", "st"], d));
    assert!(
        status.contains("r02") && status.contains("done"),
        "{status}"
    );
    let out = ok(&calsim(&["collect", "st"], d));
    assert!(out.contains("8 rows"), "{out}");

    let (header, rows) = read_csv(&st.join("results/results.csv"));
    assert_eq!(rows.len(), 2 * 4, "N realisations × degrees");
    for (i, col) in calsim::report::PINNED_COLUMNS.iter().enumerate() {
        assert_eq!(header[i], *col);
    }
    let real = header.iter().position(|h| h == "realisation").unwrap();
    let seed = header.iter().position(|h| h == "seed").unwrap();
    let por = header.iter().position(|h| h == "porosity").unwrap();
    assert_eq!(rows[0][real], "1");
    assert_eq!(rows[7][real], "2");
    assert_eq!(rows[7][seed], "2");
    // Different packings: the porosities differ between the realisations.
    assert_ne!(rows[0][por], rows[4][por]);
    // Each member's own table is the same rows.
    let (_, r1) = read_csv(&st.join("r01/results/results.csv"));
    assert_eq!(r1[0][por], rows[0][por]);

    let (sh, srows) = read_csv(&st.join("results/summary.csv"));
    let col = |n: &str| sh.iter().position(|h| h == n).unwrap();
    let porosity: Vec<&Vec<String>> = srows
        .iter()
        .filter(|r| r[col("property")] == "porosity")
        .collect();
    assert_eq!(porosity.len(), 4, "one porosity row per degree");
    for r in porosity {
        assert_eq!(r[col("n")], "2");
        let lo: f64 = r[col("ci95_low")].parse().unwrap();
        let hi: f64 = r[col("ci95_high")].parse().unwrap();
        let mean: f64 = r[col("mean")].parse().unwrap();
        assert!(
            lo.is_finite() && hi.is_finite() && lo < mean && mean < hi,
            "{r:?}"
        );
    }
    let md = std::fs::read_to_string(st.join("results/summary.md")).unwrap();
    assert!(md.contains("| porosity |") && md.contains("±"), "{md}");

    // The report's figures, each with the CSV behind it; the error bars are the intervals.
    for stem in [
        "porosity",
        "tortuosity-vs-porosity",
        "permeability-vs-porosity",
    ] {
        if stem != "porosity" {
            // Stopped after pore: no flow columns, so no figures of them.
            assert!(!st.join(format!("report/{stem}.png")).exists(), "{stem}");
            continue;
        }
        for ext in ["png", "svg", "csv"] {
            assert!(
                st.join(format!("report/{stem}.{ext}")).is_file(),
                "{stem}.{ext}"
            );
        }
    }
    let fig = std::fs::read_to_string(st.join("report/porosity.csv")).unwrap();
    assert_eq!(fig.lines().count(), 1 + 4, "{fig}");
    assert!(fig.lines().nth(1).unwrap().starts_with("demo,0,,"), "{fig}");

    // Archive, verify, reproduce the study.
    let a = ok(&calsim(&["archive", "st", "-o", "st.tar.zst"], d));
    assert!(a.contains("st.tar.zst"), "{a}");
    ok(&calsim(&["verify", "st.tar.zst"], d));
    let rep = ok(&calsim(&["reproduce", "st.tar.zst", "-o", "rep"], d));
    assert!(rep.contains("r02: porosity"), "{rep}");
    assert!(d.join("rep/rerun/study.json").is_file());
}

const STUDY: &str = r#"[study]
name = "two"
realisations = 1
engines = { dem = "native", flow = "native" }
overrides.calendering.degrees_pct = [0, 30]

[[case]]
preset = "demo"

[[case]]
preset = "demo"
name = "demo-b"
realisations = 2
seed = 7
"#;

#[test]
fn study_files_prepare_members_and_bad_ones_exit_2_before_writing() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    std::fs::write(d.join("s.toml"), STUDY).unwrap();
    let out = ok(&calsim(&["prepare", "s.toml", "-o", "s"], d));
    assert!(out.contains("3 member"), "{out}");
    let b2 = std::fs::read_to_string(d.join("s/demo-b/r02/case.resolved.toml")).unwrap();
    assert!(
        b2.contains("seed = 8\n") && b2.contains("name = \"demo-b\""),
        "{b2}"
    );
    assert!(d.join("s/demo/r01/plan.json").is_file());

    for (bad, needle) in [
        (
            STUDY.replace("preset = \"demo\"\nname", "preset = \"sphere-7um\"\nname"),
            "unknown preset",
        ),
        (
            STUDY.replace("name = \"demo-b\"", "name = \"demo\""),
            "duplicate case name",
        ),
    ] {
        std::fs::write(d.join("bad.toml"), bad).unwrap();
        let o = calsim(&["prepare", "bad.toml", "-o", "bad"], d);
        assert_eq!(o.status.code(), Some(2), "{}", text(&o));
        assert!(
            text(&o).contains(needle) && text(&o).contains("bad.toml"),
            "{}",
            text(&o)
        );
        assert!(!d.join("bad").exists(), "nothing is written on bad input");
    }

    // --executor slurm without sbatch on PATH: exit 2 before anything runs.
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_calsim"))
        .current_dir(d)
        .env("PATH", d.join("no-such-dir"))
        .args(["run", "s", "--executor", "slurm"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("sbatch not found"), "{}", text(&o));
    assert!(!d.join("s/demo/r01/dem/manifest.json").exists());
}
