//! Trends of the native cell model (DFN by default) at the seed's conditions (3C, 25 °C, Chen2020),
//! with inputs computed from a calendering model rather than typed in:
//! the solid volume is conserved while the thickness shrinks by s = 1 − d/100,
//! so ε(d) = 1 − (1 − ε₀)/s, and the tortuosity follows Bruggeman's relation
//! τ = ε^(−1/2). (Once the workflow runs, the lead's demo test feeds the flow
//! stage's computed ε and τ through `CellInputs::from_stage_results`.)

use calsim::case::cell::CellCase;
use calsim::cell::{native, write_cell_csv};

mod common;
use common::bruggeman_cell_inputs as inputs;

#[test]
fn cell_native_calendering_lowers_capacity_at_3c() {
    let case = CellCase {
        engine: calsim::case::cell::CellEngine::Native,
        ..CellCase::default()
    };
    let results: Vec<_> = [0.0, 10.0, 20.0, 30.0]
        .iter()
        .map(|&d| native::run(&case, &inputs(d, 0.45, 4e-6)).unwrap())
        .collect();
    for w in results.windows(2) {
        // Less porosity, more tortuosity: electrolyte transport limits the 3C
        // discharge earlier (the loading, hence the nominal capacity, is the same).
        assert!(
            w[1].capacity_ah < w[0].capacity_ah,
            "degree {} {} A h vs degree {} {} A h",
            w[0].degree_pct,
            w[0].capacity_ah,
            w[1].degree_pct,
            w[1].capacity_ah
        );
        assert_eq!(w[0].nominal_capacity_ah, w[1].nominal_capacity_ah);
    }
    for r in &results {
        assert!(r.t_mean_max_c > case.ambient_c);
        assert!(r.dod > 0.0 && r.dod < 1.0);
        assert!(
            r.voltage_v.windows(2).all(|v| v[1] <= v[0] + 1e-3),
            "voltage must fall"
        );
    }
    let tmp = tempfile::tempdir().unwrap();
    // The stage item writes cell.json, which reads back identically.
    let item = tmp.path().join("cell/10");
    let r10 =
        calsim::workflow::engines::run_cell(&case, &inputs(10.0, 0.45, 4e-6), &item, tmp.path())
            .unwrap();
    assert_eq!(
        calsim::cell::read_result(&item.join("cell.json")).unwrap(),
        r10
    );
    // Deterministic: the same inputs give the same discharge.
    assert_eq!(r10.voltage_v, results[1].voltage_v);
    assert_eq!(r10.capacity_ah, results[1].capacity_ah);
    let csv = tmp.path().join("cell.csv");
    write_cell_csv(&results, &csv).unwrap();
    let text = std::fs::read_to_string(csv).unwrap();
    assert_eq!(text.lines().count(), 5);
    assert!(text.lines().nth(1).unwrap().starts_with("0,"));
    let runs = [calsim::cell::CellRun {
        label: "R 4 µm".into(),
        results,
    }];
    let files = calsim::cell::draw_cell_figures(&runs, &tmp.path().join("plots")).unwrap();
    assert_eq!(files.len(), 12);
    for f in &files {
        assert!(
            std::fs::metadata(f).unwrap().len() > 1000,
            "{}",
            f.display()
        );
    }
    if let Ok(dir) = std::env::var("CALSIM_CELL_PLOTS") {
        for f in &files {
            std::fs::copy(f, std::path::Path::new(&dir).join(f.file_name().unwrap())).unwrap();
        }
    }
}

#[test]
fn cell_native_smaller_particles_discharge_deeper() {
    let case = CellCase::default();
    let dod = |r: f64| native::run(&case, &inputs(0.0, 0.45, r)).unwrap().dod;
    let (small, large) = (dod(3e-6), dod(6e-6));
    // Solid diffusion in the NMC particles (D = 4e-15 m²/s) limits 3C when
    // the electrolyte does not: R²/D grows with the radius.
    assert!(small > large + 0.02, "DoD R=3 µm {small} vs R=6 µm {large}");
}

#[test]
fn cell_native_bad_inputs_are_errors_not_panics() {
    let case = CellCase::default();
    let mut inp = inputs(0.0, 0.45, 4e-6);
    inp.tortuosity_streamline = None;
    let e = native::run(&case, &inp).unwrap_err();
    assert!(e.to_string().contains("tortuosity_streamline"), "{e}");
    let mut inp = inputs(0.0, 0.45, 4e-6);
    inp.porosity = 1.2;
    assert!(native::run(&case, &inp).is_err());
    let mut case2 = CellCase::default();
    case2.overrides.insert("No such parameter".into(), 1.0);
    let e = native::run(&case2, &inputs(0.0, 0.45, 4e-6)).unwrap_err();
    assert_eq!(e.exit_code(), 2);
    assert!(e.to_string().contains("No such parameter"), "{e}");
    let case3 = CellCase {
        parameter_set: "Prada2013".into(),
        ..CellCase::default()
    };
    let e = native::run(&case3, &inputs(0.0, 0.45, 4e-6)).unwrap_err();
    assert!(e.to_string().contains("pybamm"), "{e}");
}

#[test]
fn cell_native_time_step_is_converged() {
    // Halving the step changes the 1C capacity and final temperature by < 0.1 %.
    use calsim::cell::native::{coupled_params, solve, SolveParams};
    let case = CellCase {
        c_rate: 1.0,
        ..CellCase::default()
    };
    let (params, _, _) = coupled_params(&case, &inputs(10.0, 0.45, 4e-6)).unwrap();
    let mut sp = SolveParams::from_case(&case);
    let a = solve(&params, &sp).unwrap();
    sp.steps_per_c_hour *= 2;
    let b = solve(&params, &sp).unwrap();
    assert!((a.capacity_ah / b.capacity_ah - 1.0).abs() < 1e-3);
    assert!(((a.t_max_c - 25.0) / (b.t_max_c - 25.0) - 1.0).abs() < 1e-3);
}
