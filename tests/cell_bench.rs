//! Wall time per discharge, native DFN vs PyBaMM DFN, side by side (a study,
//! run by `scripts/cell-bench.sh`; numbers in docs/cell.md). Same case as the
//! validation (Chen2020 in the default pouch, mesh 20/20, the demo's 0 % and
//! 30 % inputs, 3C). PyBaMM's time is the whole subprocess: interpreter start,
//! `import pybamm`, model build, discretisation and solve. Runs alternate
//! (native, PyBaMM, native, …) so both see the same machine load.

mod common;

use calsim::case::cell::{CellCase, CellEngine, CellModelKind};
use calsim::cell::native;
use calsim::engine::{pybamm, tools};
use common::cell::demo_cell_inputs;
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

#[test]
#[ignore = "study: scripts/cell-bench.sh"]
fn cell_bench_native_dfn_vs_pybamm_dfn() {
    if tools::require_or_skip("pybamm", "cell_bench_native_dfn_vs_pybamm_dfn").is_none() {
        return;
    }
    let repeats: usize = std::env::var("CELL_BENCH_REPEATS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3);
    let tmp = tempfile::tempdir().unwrap();
    println!("| C-rate | degree | native DFN (s) | PyBaMM DFN, whole process (s) | PyBaMM solve only (s) | ratio |");
    println!("|---|---|---|---|---|---|");
    for c_rate in [1.0, 3.0] {
        for deg in [0.0, 30.0] {
            let case = CellCase {
                engine: CellEngine::Pybamm,
                model: CellModelKind::Dfn,
                c_rate,
                ..CellCase::default()
            };
            let (mut nat, mut py, mut solve) = (Vec::new(), Vec::new(), Vec::new());
            for k in 0..repeats {
                let t0 = Instant::now();
                let r = native::run(&case, &demo_cell_inputs(deg)).unwrap();
                nat.push(t0.elapsed().as_secs_f64());
                assert_eq!(r.model, "DFN");
                let dir = tmp.path().join(format!("{c_rate}-{deg}-{k}"));
                let t0 = Instant::now();
                pybamm::run(&case, &demo_cell_inputs(deg), &dir, tmp.path()).unwrap();
                py.push(t0.elapsed().as_secs_f64());
                let out: serde_json::Value = serde_json::from_str(
                    &std::fs::read_to_string(dir.join(pybamm::OUTPUT)).unwrap(),
                )
                .unwrap();
                solve.push(out["solve_s"].as_f64().unwrap());
            }
            let (n, p, s) = (median(nat), median(py), median(solve));
            println!(
                "| {c_rate} | {deg} | {n:.3} | {p:.2} | {s:.2} | {:.1} |",
                p / n
            );
        }
    }
}
