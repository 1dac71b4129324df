//! Studies behind the numbers in docs/cell.md (ignored in CI; run with
//! `scripts/cell-study.sh`). They print tables and assert only that the runs finish.

use calsim::case::cell::{CellCase, CellEngine, CellModelKind};
use calsim::cell::native;
use calsim::engine::{pybamm, tools};

mod common;
use common::bruggeman_cell_inputs as inputs;

#[test]
#[ignore = "study: scripts/cell-study.sh"]
fn cell_study_engines_per_degree() {
    if tools::require_or_skip("pybamm", "cell_study_engines_per_degree").is_none() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    println!("| R (µm) | degree | ε | τ | L_p (µm) | ε_am | engine | capacity (A h) | DoD | energy (W h) | T max (°C) | end |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    for radius in [3e-6, 6e-6] {
        for d in [0.0, 10.0, 20.0, 30.0] {
            let inp = inputs(d, 0.45, radius);
            let mut rows = vec![native::run(&CellCase::default(), &inp).unwrap()];
            for model in [CellModelKind::Spme, CellModelKind::Dfn] {
                let case = CellCase {
                    engine: CellEngine::Pybamm,
                    model,
                    ..CellCase::default()
                };
                let dir = tmp.path().join(format!("{radius}-{d}-{}", model.name()));
                rows.push(pybamm::run(&case, &inp, &dir, tmp.path()).unwrap());
            }
            for r in rows {
                println!(
                    "| {:.0} | {d} | {:.3} | {:.3} | {:.1} | {:.3} | {} {} | {:.3} | {:.3} | {:.2} | {:.1} | {} |",
                    radius * 1e6,
                    r.cathode.porosity,
                    r.cathode.tortuosity_electrolyte,
                    r.cathode.thickness_m * 1e6,
                    r.cathode.active_fraction,
                    r.engine,
                    r.model,
                    r.capacity_ah,
                    r.dod,
                    r.energy_wh,
                    r.t_mean_max_c,
                    r.termination
                );
            }
        }
    }
}

#[test]
#[ignore = "study: scripts/cell-study.sh"]
fn cell_study_prada2013() {
    if tools::require_or_skip("pybamm", "cell_study_prada2013").is_none() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let case = CellCase {
        engine: CellEngine::Pybamm,
        parameter_set: "Prada2013".into(),
        ..CellCase::default()
    };
    for d in [0.0, 30.0] {
        let mut inp = inputs(d, 0.45, 4e-6);
        inp.porosity_uncalendered = 0.45;
        let r = pybamm::run(&case, &inp, &tmp.path().join(format!("{d}")), tmp.path()).unwrap();
        println!(
            "Prada2013 DFN degree {d}: ε {:.3} τ {:.3}: {:.4} A h of {} (DoD {:.4}), T max {:.2} °C, {}; notes: {:?}",
            r.cathode.porosity,
            r.cathode.tortuosity_electrolyte,
            r.capacity_ah,
            r.nominal_capacity_ah,
            r.dod,
            r.t_mean_max_c,
            r.termination,
            r.notes
        );
    }
}
