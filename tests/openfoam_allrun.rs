//! The OpenFOAM case calsim writes runs by hand with `./Allrun` and gives the
//! same permeability; a 2-rank parallel run (decomposePar + mpirun +
//! reconstructPar) agrees with the serial one.

use calsim::engine::openfoam::case::{write_case, CaseParams};
use calsim::engine::openfoam::log::SimpleFoamLog;
use calsim::engine::openfoam::solver::field_from_case;
use calsim::engine::openfoam::OpenFoamSolver;
use calsim::engine::runner::{run, ExternalCommand};
use calsim::engine::tools;
use calsim::metrics::permeability::darcy;
use calsim::metrics::transport::{transport_direction, TransportOptions};
use calsim::model::{Axis, BoundaryKind, VoxelGrid};
use calsim::pore::connected_fluid;

/// A simple cubic cell (N = 16, c = 0.216) rotated into nothing special: flow along y.
fn sc16() -> VoxelGrid {
    let n = 16;
    let a = (3.0 * 0.216 / (4.0 * std::f64::consts::PI)).cbrt() * n as f64;
    let mut g = VoxelGrid::new_pore([n, n, n], 1e-6);
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let p = [i, j, k].map(|q| q as f64 + 0.5 - 0.5 * n as f64);
                let idx = g.index(i, j, k);
                g.solid[idx] = p[0] * p[0] + p[1] * p[1] + p[2] * p[2] <= a * a;
            }
        }
    }
    g
}

#[test]
fn allrun_by_hand_gives_the_same_permeability() {
    if tools::require_or_skip("openfoam", "allrun_by_hand_gives_the_same_permeability").is_none() {
        return;
    }
    let grid = sc16();
    let d = tempfile::tempdir().unwrap();
    let opts = TransportOptions {
        axes: vec![Axis::Y],
        workdir: Some(d.path().join("calsim")),
        ..TransportOptions::default()
    };
    let (t, _) =
        transport_direction(&grid, Axis::Y, &opts, &OpenFoamSolver::default(), None).unwrap();
    // calsim kept its case where the run directory layout expects it.
    assert!(d.path().join("calsim/openfoam/Allrun").is_file());
    assert!(d.path().join("calsim/openfoam/log.simpleFoam").is_file());

    // The same case written afresh and run by hand.
    let fluid = connected_fluid(&grid, Axis::Y, [true; 3]);
    let params = CaseParams {
        direction: Axis::Y,
        boundary: BoundaryKind::Periodic,
        reservoir_voxels: 0,
        viscosity_pa_s: opts.viscosity_pa_s,
        density_kg_m3: opts.density_kg_m3,
        reynolds: opts.reynolds,
        max_iterations: 20_000,
        u_relaxation: 0.9,
        residual: 1e-6,
        ranks: 1,
        binary: false,
    };
    let case = write_case(&d.path().join("byhand"), &grid, &fluid, &params).unwrap();
    let cmd = ExternalCommand::new("./Allrun", &case.dir, d.path().join("allrun.log"));
    run(&cmd, &mut |_| {}).unwrap();
    let mut log = SimpleFoamLog::default();
    for line in std::fs::read_to_string(case.dir.join("log.simpleFoam"))
        .unwrap()
        .lines()
    {
        log.line(line);
    }
    assert!(log.converged);
    let k = darcy(&field_from_case(&case, &params, &log).unwrap());
    eprintln!("calsim K = {:.8e}, ./Allrun K = {k:.8e}", t.permeability_m2);
    // ASCII vs binary output and the printed gradient's 14 digits: agree to 1e-6.
    assert!(
        (k / t.permeability_m2 - 1.0).abs() < 1e-6,
        "{k} vs {}",
        t.permeability_m2
    );
}

#[test]
fn two_ranks_match_serial() {
    if tools::require_or_skip("openfoam", "two_ranks_match_serial").is_none() {
        return;
    }
    let grid = sc16();
    let opts = TransportOptions {
        axes: vec![Axis::X],
        threads: 2,
        ..TransportOptions::default()
    };
    let serial = OpenFoamSolver::default();
    let parallel = OpenFoamSolver {
        parallel_min_cells: 0,
        ..OpenFoamSolver::default()
    };
    let (s, _) = transport_direction(
        &grid,
        Axis::X,
        &TransportOptions {
            threads: 1,
            ..opts.clone()
        },
        &serial,
        None,
    )
    .unwrap();
    let (p, _) = transport_direction(&grid, Axis::X, &opts, &parallel, None).unwrap();
    assert_eq!(p.extra["solver_ranks"], 2);
    let rel = p.permeability_m2 / s.permeability_m2 - 1.0;
    eprintln!(
        "serial K = {:.8e}, 2 ranks K = {:.8e} ({rel:+.2e})",
        s.permeability_m2, p.permeability_m2
    );
    // Both stop at residual 1e-6; the decomposed GAMG takes a different path there.
    assert!(rel.abs() < 1e-3, "{rel}");
}
