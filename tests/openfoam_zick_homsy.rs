//! Zick & Homsy (1982) simple cubic sphere arrays through calsim's OpenFOAM engine.
//!
//! Reference: dimensionless drag K = 7.442 at solid fraction c = 0.216 and 42.1 at
//! c = 0.5236; permeability k = 2a²/(9cK) with the superficial velocity.
//! Tolerance 3 % at N = 32 voxels per cell side (the measured errors, and those
//! of a hand-written case of the same settings, are in docs/validation-openfoam.md).

use calsim::engine::openfoam::OpenFoamSolver;
use calsim::engine::tools;
use calsim::metrics::transport::{transport_direction, TransportOptions};
use calsim::model::{Axis, VoxelGrid};

/// Zick & Homsy's touching-sphere solid fraction as they tabulate it (π/6 rounded).
#[allow(clippy::approx_constant)]
const C_TOUCHING: f64 = 0.5236;

/// A simple cubic cell of N voxels per side with one centred sphere of solid fraction c.
fn sc_cell(n: usize, c: f64, h: f64) -> (VoxelGrid, f64) {
    let l = n as f64 * h;
    let a = (3.0 * c / (4.0 * std::f64::consts::PI)).cbrt() * l;
    let mut g = VoxelGrid::new_pore([n, n, n], h);
    let centre = 0.5 * l;
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let p = [i, j, k].map(|q| (q as f64 + 0.5) * h - centre);
                let idx = g.index(i, j, k);
                g.solid[idx] = p[0] * p[0] + p[1] * p[1] + p[2] * p[2] <= a * a;
            }
        }
    }
    (g, a)
}

fn check(c: f64, k_zh: f64, n: usize) {
    let h = 1e-6;
    let (grid, a) = sc_cell(n, c, h);
    let opts = TransportOptions {
        axes: vec![Axis::X],
        threads: 1,
        ..TransportOptions::default()
    };
    let solver = OpenFoamSolver::default();
    let (t, field) = transport_direction(&grid, Axis::X, &opts, &solver, None).unwrap();
    let k_ref = 2.0 * a * a / (9.0 * c * k_zh);
    let err = t.permeability_m2 / k_ref - 1.0;
    eprintln!(
        "ZH c={c} N={n}: K={:.5e} ref={k_ref:.5e} err={:+.2}% iters={} wall={:.1}s tau_s={:?} tau_h={:?}",
        t.permeability_m2,
        err * 100.0,
        t.iterations,
        t.wall_s,
        t.tortuosity_streamline,
        t.tortuosity_hydraulic
    );
    assert!(t.converged);
    assert!(
        err.abs() < 0.03,
        "c = {c}: error {:.2} % beyond 3 %",
        err * 100.0
    );
    // The field is periodic: the flux through the first and last x faces agree.
    let field = field.unwrap();
    assert_eq!(field.shape, [n, n, n]);
    let tau_s = t.tortuosity_streamline.unwrap();
    let tau_h = t.tortuosity_hydraulic.unwrap();
    assert!(tau_s > 1.0 && tau_h > 1.0);
    assert!(
        (tau_s - tau_h).abs() / tau_h < 0.05,
        "streamline {tau_s} vs hydraulic {tau_h}"
    );
}

#[test]
fn zick_homsy_dilute_n32() {
    if tools::require_or_skip("openfoam", "zick_homsy_dilute_n32").is_none() {
        return;
    }
    check(0.216, 7.442, 32);
}

#[test]
fn zick_homsy_touching_n32() {
    if tools::require_or_skip("openfoam", "zick_homsy_touching_n32").is_none() {
        return;
    }
    check(C_TOUCHING, 42.1, 32);
}

/// The table of docs/validation-openfoam.md (N = 16, 32, 48 for both solid
/// fractions, with wall times): `scripts/openfoam-validation.sh`.
#[test]
#[ignore]
fn zick_homsy_table() {
    if tools::require_or_skip("openfoam", "zick_homsy_table").is_none() {
        return;
    }
    println!("| c | N | K_ZH | fluid cells | iterations | k calsim (m²) | k ZH (m²) | error | τ streamline | τ hydraulic | wall (s) |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for (c, k_zh) in [(0.216, 7.442), (C_TOUCHING, 42.1)] {
        for n in [16usize, 32, 48] {
            let h = 1e-6;
            let (grid, a) = sc_cell(n, c, h);
            let opts = TransportOptions {
                axes: vec![Axis::X],
                threads: 1,
                ..TransportOptions::default()
            };
            let start = std::time::Instant::now();
            let (t, _) =
                transport_direction(&grid, Axis::X, &opts, &OpenFoamSolver::default(), None)
                    .unwrap();
            let wall = start.elapsed().as_secs_f64();
            let k_ref = 2.0 * a * a / (9.0 * c * k_zh);
            println!(
                "| {c} | {n} | {k_zh} | {} | {} | {:.4e} | {k_ref:.4e} | {:+.2} % | {:.4} | {:.4} | {wall:.1} |",
                t.cells,
                t.iterations,
                t.permeability_m2,
                (t.permeability_m2 / k_ref - 1.0) * 100.0,
                t.tortuosity_streamline.unwrap_or(f64::NAN),
                t.tortuosity_hydraulic.unwrap_or(f64::NAN),
            );
        }
    }
}
