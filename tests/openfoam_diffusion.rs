//! The native diffusive tortuosity factor τ_f against OpenFOAM's `laplacianFoam` on a random
//! packing: a seeded Boolean medium of overlapping spheres (diameter 10 voxels, cut off at
//! the faces, porosity ≈ 0.4) in 48³ voxels, along x, y and z.
//!
//! Both solve the same finite-volume system (one unknown per connected pore voxel, DT A / h
//! between pore neighbours, DT A / (h/2) to the fixed end values, zero flux through solid and
//! the four sides), each converged far below the discretisation error, so τ_f must agree to
//! the solver tolerances, not to a modelling gap. The tolerance [`RATIO_TOL`] stands well
//! above the measured gap and well below any change of convention (L = (N − 1) h instead of
//! N h alone moves τ_f by N/(N − 1) − 1 = 2.1 %, periodic sides by ~1 %); the measured numbers are in
//! docs/validation-openfoam.md, "Diffusive tortuosity factor against laplacianFoam".
//!
//! Needs OpenFOAM (skips with a printed reason when it is missing, fails under
//! `CALSIM_REQUIRE_EXTERNAL=1`).

mod common;

use calsim::engine::openfoam::diffusion::OpenFoamDiffusion;
use calsim::engine::tools;
use calsim::flow::diffusion::tortuosity_factor;
use calsim::flow::DiffusionParams;
use calsim::model::Axis;
use common::flow::random_spheres_cut;
use std::time::Instant;

/// Allowed |τ_native / τ_OpenFOAM − 1|.
const RATIO_TOL: f64 = 1e-9;
/// Allowed |J_in / J_out − 1| of the OpenFOAM solution (flux balance).
const BALANCE_TOL: f64 = 1e-9;

#[test]
fn native_tortuosity_factor_matches_laplacianfoam_on_random_spheres() {
    let name = "native_tortuosity_factor_matches_laplacianfoam_on_random_spheres";
    if tools::require_or_skip("openfoam", name).is_none() {
        return;
    }
    let t0 = Instant::now();
    let g = random_spheres_cut(48, 5.0, 0.40, 2026);
    let fluid: Vec<bool> = g.solid.iter().map(|s| !s).collect();
    let native = DiffusionParams {
        tolerance: 1e-11,
        max_iterations: 5000,
        ..DiffusionParams::default()
    };
    let external = OpenFoamDiffusion::default();
    let dir = tempfile::tempdir().unwrap();
    for axis in [Axis::X, Axis::Y, Axis::Z] {
        let n = tortuosity_factor(&g, &fluid, axis, &native).unwrap();
        assert!(n.converged, "native solve along {axis} did not converge");
        let o = external
            .tortuosity_factor(&g, axis, &dir.path().join(axis.to_string()))
            .unwrap();
        let gap = n.tau_factor / o.tau_factor - 1.0;
        let balance = o.inlet_flux / o.outlet_flux - 1.0;
        eprintln!(
            "{axis}: eps {:.5} native tau_f {:.10} ({} it) OpenFOAM tau_f {:.10} ({} PCG it, \
             residual {:e}, {} cells, {:.1} s); gap {gap:+.3e}, flux balance {balance:+.3e}",
            n.porosity,
            n.tau_factor,
            n.iterations,
            o.tau_factor,
            o.iterations,
            o.final_residual,
            o.cells,
            o.wall_s
        );
        assert!(
            (0.35..=0.45).contains(&o.porosity),
            "porosity {} outside the intended range",
            o.porosity
        );
        assert_eq!(n.porosity, o.porosity);
        assert!(
            o.tau_factor > 1.0 && o.tau_factor.is_finite(),
            "{}",
            o.tau_factor
        );
        assert!(
            balance.abs() < BALANCE_TOL,
            "flux balance along {axis}: {balance:e}"
        );
        assert!(gap.abs() < RATIO_TOL, "τ_f gap along {axis}: {gap:e}");
    }
    eprintln!("total {:.1} s", t0.elapsed().as_secs_f64());
}
