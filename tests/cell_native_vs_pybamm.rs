//! Validation of the native SPMe + lumped thermal against PyBaMM's SPMe with the
//! same parameters (Chen2020 coupled to the same inputs), mesh (20 cells per
//! domain and per particle) and thermal model. Tolerances (docs/cell.md):
//! terminal-voltage RMS difference < 10 mV over the discharge, capacity within
//! 1 %, temperature rise within 5 %. Needs the venv.

mod common;

use calsim::case::cell::{CellCase, CellEngine, CellModelKind};
use calsim::cell::{native, CellInputs};
use calsim::engine::{pybamm, tools};
use common::cell::discharge_difference;

#[test]
fn cell_native_spme_matches_pybamm_spme() {
    let test = "cell_native_spme_matches_pybamm_spme";
    if tools::require_or_skip("pybamm", test).is_none() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    // (C-rate, degree, porosity, tortuosity, thickness scale, uncalendered porosity,
    // radius): an uncalendered and a 30 % calendered cathode at 1C, and a porous
    // cathode at 3C (where the SPMe stays valid: the electrolyte is not depleted).
    let cases = [
        (1.0, 0.0, 0.42, 1.45, 1.0, 0.42, 4.0e-6),
        (1.0, 30.0, 0.28, 1.9, 0.7, 0.42, 4.0e-6),
        (3.0, 0.0, 0.45, 0.45f64.powf(-0.5), 1.0, 0.45, 4.0e-6),
    ];
    for (c_rate, deg, eps, tau, s, eps0, radius) in cases {
        let case = CellCase {
            engine: CellEngine::Pybamm,
            model: CellModelKind::Spme,
            output_points: 400,
            c_rate,
            ..CellCase::default()
        };
        let inp = CellInputs {
            degree_pct: deg,
            porosity: eps,
            tortuosity_streamline: Some(tau),
            tortuosity_factor: None,
            thickness_scale: s,
            particle_radius_m: radius,
            porosity_uncalendered: eps0,
        };
        let dir = tmp.path().join(format!("{c_rate}-{deg}"));
        let py = pybamm::run(&case, &inp, &dir, tmp.path()).unwrap();
        let nat = native::run(&case, &inp).unwrap();
        assert_eq!(
            py.cathode, nat.cathode,
            "both engines must couple identically"
        );
        let (rms, cap, rise) = discharge_difference(&nat, &py, case.ambient_c);
        eprintln!(
            "{c_rate}C degree {deg}: native {:.4} A h, {:.3} °C; pybamm {:.4} A h, {:.3} °C; \
             V rms {:.2} mV, capacity {:.3} %, rise {:.2} %",
            nat.capacity_ah,
            nat.t_mean_max_c,
            py.capacity_ah,
            py.t_mean_max_c,
            rms * 1e3,
            cap * 100.0,
            rise * 100.0
        );
        assert!(rms < 0.010, "voltage RMS {rms} V");
        assert!(cap < 0.01, "capacity {cap}");
        assert!(rise < 0.05, "temperature rise {rise}");
    }
}
