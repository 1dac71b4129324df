//! Validation of the native DFN against PyBaMM's DFN with the same parameters
//! (Chen2020 coupled to the same inputs, built into the default 10 A h pouch),
//! the same mesh (20 cells per domain and per particle) and the same thermal
//! model (lumped balance with h_eff, two-node surface). Conditions: 1C and 3C
//! on the demo's computed inputs at 0 % and 30 % (ε and streamline τ_zz of the
//! demo's native DEM + flow run, R = 5 µm). Tolerances: terminal-voltage RMS
//! difference < 10 mV over the common time span, capacity within 0.25 %
//! (the measured gaps and the margin are in docs/cell.md), temperature rise
//! (mean) within 5 %; the native run must reach the voltage cut-off. Needs
//! the venv; the four PyBaMM runs go two at a time.

mod common;

use calsim::case::cell::{CellCase, CellEngine, CellModelKind};
use calsim::cell::native;
use calsim::engine::{pybamm, tools};
use calsim::model::CellResult;
use common::cell::{demo_cell_inputs, discharge_difference};

#[test]
fn cell_native_dfn_matches_pybamm_dfn() {
    let test = "cell_native_dfn_matches_pybamm_dfn";
    if tools::require_or_skip("pybamm", test).is_none() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let conditions = [(1.0, 0.0), (1.0, 30.0), (3.0, 0.0), (3.0, 30.0)];
    let case_of = |c_rate: f64| CellCase {
        engine: CellEngine::Pybamm,
        model: CellModelKind::Dfn,
        output_points: 400,
        c_rate,
        ..CellCase::default()
    };
    let py: Vec<CellResult> = std::thread::scope(|scope| {
        let runs: Vec<_> = conditions
            .chunks(2)
            .map(|pair| {
                let dir = tmp.path();
                scope.spawn(move || {
                    pair.iter()
                        .map(|&(c, d)| {
                            let out = dir.join(format!("{c}-{d}"));
                            pybamm::run(&case_of(c), &demo_cell_inputs(d), &out, dir).unwrap()
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        runs.into_iter().flat_map(|h| h.join().unwrap()).collect()
    });
    let mut failures = Vec::new();
    for (&(c_rate, deg), py) in conditions.iter().zip(&py) {
        let case = case_of(c_rate);
        let nat = native::run(&case, &demo_cell_inputs(deg)).unwrap();
        assert_eq!(nat.model, "DFN");
        assert_eq!(
            py.cathode, nat.cathode,
            "both engines must couple identically"
        );
        let (tn, tp) = (nat.thermal.as_ref().unwrap(), py.thermal.as_ref().unwrap());
        assert_eq!(tn.pairs, tp.pairs);
        assert!(
            (tn.biot / tp.biot - 1.0).abs() < 1e-9,
            "{} vs {}",
            tn.biot,
            tp.biot
        );
        assert!((nat.nominal_capacity_ah / py.nominal_capacity_ah - 1.0).abs() < 1e-9);
        let (rms, cap, rise) = discharge_difference(&nat, py, case.ambient_c);
        eprintln!(
            "{c_rate}C degree {deg}: native {:.4} A h, {:.3} °C, {}; pybamm {:.4} A h, {:.3} °C; \
             V rms {:.2} mV, capacity {:.3} %, rise {:.2} %; wall native {:.2} s, pybamm {:.2} s",
            nat.capacity_ah,
            nat.t_mean_max_c,
            nat.termination,
            py.capacity_ah,
            py.t_mean_max_c,
            rms * 1e3,
            cap * 100.0,
            rise * 100.0,
            nat.wall_s,
            py.wall_s,
        );
        // Step control follows the final voltage collapse to the cut-off
        // (no early end where Newton stopped converging).
        assert_eq!(nat.termination, "voltage cut-off");
        assert!(
            nat.notes.iter().all(|n| !n.contains("stopped converging")),
            "{c_rate}C {deg} %: {:?}",
            nat.notes
        );
        if !(rms < 0.010 && cap < 0.0025 && rise < 0.05) {
            failures.push(format!(
                "{c_rate}C {deg} %: V rms {rms} V, capacity {cap}, rise {rise}"
            ));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
