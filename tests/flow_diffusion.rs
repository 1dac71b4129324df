//! Validation of the diffusive tortuosity factor (`calsim::flow::tortuosity_factor`):
//! straight channels (τ_f = 1), layered media (exact series / parallel values), the SC array
//! against TauFactor's value on the same kind of image, determinism and edge cases.

use calsim::flow::{
    effective_diffusivity, tortuosity_factor, tortuosity_factor_default, DiffusionParams, SideWalls,
};
use calsim::model::{Axis, VoxelGrid};

mod common;
use common::flow::{sc_array, white_noise};

fn params(side: SideWalls) -> DiffusionParams {
    DiffusionParams {
        side_walls: side,
        ..DiffusionParams::default()
    }
}

/// Tight tolerance: the discrete solutions of these cases are exact, so the error measures the solver.
fn tight(side: SideWalls) -> DiffusionParams {
    DiffusionParams {
        side_walls: side,
        tolerance: 1e-10,
        max_iterations: 500,
        ..DiffusionParams::default()
    }
}

#[test]
fn straight_channels_have_tau_one() {
    // Solid columns along x at pseudo-random (y, z): every fluid path is straight along x.
    let (nx, ny, nz) = (17, 12, 10);
    let mut g = VoxelGrid::new_pore([nx, ny, nz], 1e-6);
    for k in 0..nz {
        for j in 0..ny {
            let solid = (j * 7 + k * 3) % 5 < 2;
            for i in 0..nx {
                let idx = g.index(i, j, k);
                g.solid[idx] = solid;
            }
        }
    }
    let fluid: Vec<bool> = g.solid.iter().map(|s| !s).collect();
    for side in [SideWalls::NoFlux, SideWalls::Periodic] {
        let info = tortuosity_factor(&g, &fluid, Axis::X, &tight(side)).unwrap();
        let loose = tortuosity_factor(&g, &fluid, Axis::X, &params(side)).unwrap();
        assert!(loose.converged && (loose.tau_factor - 1.0).abs() < 1e-4);
        assert!(info.converged);
        assert!(
            (info.tau_factor - 1.0).abs() < 1e-6,
            "{side:?}: τ = {}",
            info.tau_factor
        );
        assert!((info.effective_porosity - info.porosity).abs() < 1e-6);
        // The concentration is linear: first cell 1 − 1/(2N).
        let c0 = info.concentration[g.index(0, 0, 0)];
        assert!(g.solid[g.index(0, 0, 0)] || (c0 - (1.0 - 0.5 / nx as f64)).abs() < 1e-6);
    }
}

#[test]
fn layered_media_match_series_and_parallel_values() {
    let n = 16;
    let g = VoxelGrid::new_pore([n, n, n], 1e-6);
    // Layers normal to x of thickness 4 with D = 1, 0.1, 1, 0.1: along x they are in series,
    // along y and z in parallel.
    let d: Vec<f64> = (0..g.len())
        .map(|idx| {
            if (g.coords(idx)[0] / 4) % 2 == 0 {
                1.0
            } else {
                0.1
            }
        })
        .collect();
    let series = 1.0 / (0.5 / 1.0 + 0.5 / 0.1);
    let parallel = 0.5 * (1.0 + 0.1);
    for side in [SideWalls::NoFlux, SideWalls::Periodic] {
        let (dx, ix) = effective_diffusivity(&g, &d, Axis::X, &tight(side)).unwrap();
        let (dy, _) = effective_diffusivity(&g, &d, Axis::Y, &tight(side)).unwrap();
        let (dz, _) = effective_diffusivity(&g, &d, Axis::Z, &tight(side)).unwrap();
        assert!(ix.converged);
        assert!(
            (dx - series).abs() < 1e-5 * series,
            "series {dx} vs {series}"
        );
        assert!(
            (dy - parallel).abs() < 1e-5 * parallel,
            "parallel {dy} vs {parallel}"
        );
        assert!(
            (dz - parallel).abs() < 1e-5 * parallel,
            "parallel {dz} vs {parallel}"
        );
        // τ_f relative to the faster phase: ε = 1, τ = D_max / D_eff.
        assert!((ix.tau_factor - 1.0 / series).abs() < 1e-5 / series);
    }
}

/// TauFactor 1.2.1 gives τ = 1.1246 on the SC array c = 0.216, N = 48 (peer-tool measurement,
/// same end convention). Both side-wall conventions agree on this mirror-symmetric cell.
#[test]
fn sc_array_matches_taufactor_and_is_direction_independent() {
    let (g, _) = sc_array(48, 0.216, 1e-6);
    let fluid: Vec<bool> = g.solid.iter().map(|s| !s).collect();
    let nf = tortuosity_factor(&g, &fluid, Axis::X, &params(SideWalls::NoFlux)).unwrap();
    let per = tortuosity_factor(&g, &fluid, Axis::Z, &params(SideWalls::Periodic)).unwrap();
    eprintln!(
        "SC c=0.216 N=48: τ no-flux {:.5} ({} it, {:.2}s), periodic z {:.5}",
        nf.tau_factor, nf.iterations, nf.wall_s, per.tau_factor
    );
    assert!(nf.converged && per.converged);
    assert!(
        (nf.tau_factor - 1.1246).abs() < 0.005 * 1.1246,
        "τ = {}",
        nf.tau_factor
    );
    assert!((nf.tau_factor - per.tau_factor).abs() < 1e-4);
    // Maxwell's dilute bound for insulating spheres, τ = (3 − ε)/2, is a lower bound here.
    let eps = nf.porosity;
    assert!(nf.tau_factor > (3.0 - eps) / 2.0);
}

#[test]
fn bit_identical_for_1_and_2_threads_and_wrapper_agrees() {
    let g = white_noise([24, 20, 18], 35, 99);
    let fluid: Vec<bool> = g.solid.iter().map(|s| !s).collect();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            tortuosity_factor(&g, &fluid, Axis::Y, &DiffusionParams::default()).unwrap()
        })
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(a.tau_factor.to_bits(), b.tau_factor.to_bits());
    assert!(a.concentration == b.concentration);
    let (tau, it, conv) = tortuosity_factor_default(&g, &fluid, Axis::Y).unwrap();
    assert_eq!((tau, it, conv), (a.tau_factor, a.iterations, a.converged));
    assert!(conv && tau > 1.0 && tau.is_finite());
}

#[test]
fn blocked_image_gives_infinite_tau_and_bad_input_is_an_error() {
    let mut g = VoxelGrid::new_pore([8, 8, 8], 1e-6);
    for j in 0..8 {
        for k in 0..8 {
            let idx = g.index(4, j, k);
            g.solid[idx] = true;
        }
    }
    let fluid: Vec<bool> = g.solid.iter().map(|s| !s).collect();
    let info = tortuosity_factor(&g, &fluid, Axis::X, &DiffusionParams::default()).unwrap();
    assert!(info.tau_factor.is_infinite(), "{}", info.tau_factor);
    let y = tortuosity_factor(&g, &fluid, Axis::Y, &DiffusionParams::default()).unwrap();
    assert!((y.tau_factor - 1.0).abs() < 1e-6);
    assert!(tortuosity_factor(&g, &fluid[..10], Axis::X, &DiffusionParams::default()).is_err());
}
