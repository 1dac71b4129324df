//! Validation of the native Stokes solver (`calsim::flow::NativeStokes`) against analytic and
//! published references. `zick_homsy_convergence_table` prints the Zick & Homsy table of
//! docs/validation.md (N = 16 … 64) and holds it to the documented tolerances.

use calsim::flow::{darcy_permeability, NativeStokes, StokesParams};
use calsim::model::{Axis, BoundaryKind, FlowBoundary, FlowSolver, VoxelGrid};
use std::f64::consts::{FRAC_PI_6, PI};

mod common;
use common::flow::{random_spheres, request, sc_array, white_noise, zick_homsy_drag, MU, RHO};

/// Zick & Homsy dimensionless drag K = 2a²/(9 c k) of the native solve, its MINRES iterations,
/// whether it converged, and its CPU s.
fn zick_homsy_k(n: usize, c: f64, threads: usize) -> (f64, usize, bool, f64) {
    let (g, a) = sc_array(n, c, 1e-6);
    let solver = NativeStokes::new(StokesParams::default());
    let (k, info, cpu) = zick_homsy_drag(&solver, &g, a, c, threads);
    (k, info.iterations, info.converged, cpu)
}

/// Square duct of `w`×`w` fluid voxels along x, one solid layer at the high y and z sides
/// (the lateral periodicity puts a wall on both sides), `len` voxels long.
fn square_duct(w: usize, len: usize, h: f64) -> VoxelGrid {
    let mut g = VoxelGrid::new_pore([len, w + 1, w + 1], h);
    for k in 0..=w {
        for j in 0..=w {
            for i in 0..len {
                let idx = g.index(i, j, k);
                g.solid[idx] = j == w || k == w;
            }
        }
    }
    g
}

/// Analytic flow rate per (G/μ) of a square duct of side `w` (series, Boussinesq):
/// Q = G w⁴/(12 μ) [1 − (192/π⁵) Σ_{n odd} tanh(nπ/2)/n⁵].
fn square_duct_q(w: f64) -> f64 {
    let s: f64 = (0..50)
        .map(|m| (2 * m + 1) as f64)
        .map(|n| (n * PI / 2.0).tanh() / n.powi(5))
        .sum();
    w.powi(4) / 12.0 * (1.0 - 192.0 / PI.powi(5) * s)
}

#[test]
fn square_duct_poiseuille_periodic_within_1_percent() {
    let h = 1e-6;
    for w in [8usize, 16, 24, 32] {
        let g = square_duct(w, 4, h);
        let fluid: Vec<bool> = g.solid.iter().map(|s| !s).collect();
        let (field, info) = NativeStokes::default()
            .solve(&request(&g, &fluid, Axis::X, BoundaryKind::Periodic, 2))
            .unwrap();
        assert!(info.converged, "{info:?}");
        let k = darcy_permeability(&field);
        // Superficial over the (w+1)² cell: k = Q / (w+1)² with G = μ = 1 in voxel units.
        let k_ref = square_duct_q(w as f64) / ((w + 1) * (w + 1)) as f64 * h * h;
        let err = (k - k_ref) / k_ref;
        eprintln!(
            "duct w={w}: k={k:.5e} analytic {k_ref:.5e} err {:+.3}% it={} res={:e}",
            err * 100.0,
            info.iterations,
            info.final_residual
        );
        if w >= 24 {
            assert!(err.abs() < 0.01, "w={w}: error {err}");
        }
        // The Reynolds number of the request is met: Re = ρ U L / μ with U the fluid-mean
        // velocity (superficial / fluid fraction), as OpenFOAM's meanVelocityForce.
        let eps = fluid.iter().filter(|f| **f).count() as f64 / fluid.len() as f64;
        let us = field.superficial_velocity_m_s();
        let re = RHO * us / eps * 4.0 * h / MU;
        assert!((re - 1e-3).abs() < 1e-9, "Re = {re}");
        match field.boundary {
            FlowBoundary::Periodic {
                pressure_gradient_pa_m,
            } => assert!(pressure_gradient_pa_m > 0.0),
            _ => panic!("wrong boundary"),
        }
    }
}

/// Inlet-outlet with reservoirs on a long duct: the permeability approaches the periodic one;
/// the remaining difference is the entrance/exit loss between the measuring planes (< 3 % here).
#[test]
fn square_duct_inlet_outlet_matches_periodic() {
    let h = 1e-6;
    let w = 8;
    let g = square_duct(w, 64, h);
    let fluid: Vec<bool> = g.solid.iter().map(|s| !s).collect();
    let solver = NativeStokes::default();
    let (fp, _) = solver
        .solve(&request(&g, &fluid, Axis::X, BoundaryKind::Periodic, 2))
        .unwrap();
    let (fio, info) = solver
        .solve(&request(&g, &fluid, Axis::X, BoundaryKind::InletOutlet, 2))
        .unwrap();
    assert!(info.converged, "{info:?}");
    assert_eq!(fio.shape, [64 + 8, w + 1, w + 1]);
    let kp = darcy_permeability(&fp);
    let kio = darcy_permeability(&fio);
    let d = (kio - kp) / kp;
    eprintln!(
        "duct inlet-outlet k={kio:.5e} periodic {kp:.5e} diff {:+.2}% it={}",
        d * 100.0,
        info.iterations
    );
    assert!(d < 0.0 && d > -0.03, "diff {d}");
    // Mass conservation: every face layer carries the inlet flux.
    let fs = fio.face_shape(Axis::X);
    let q0: f64 = (0..fs[1] * fs[2])
        .map(|jk| fio.face_velocity_m_s[0][jk * fs[0]])
        .sum();
    for i in [1, 10, 40, fs[0] - 1] {
        let q: f64 = (0..fs[1] * fs[2])
            .map(|jk| fio.face_velocity_m_s[0][i + jk * fs[0]])
            .sum();
        assert!((q - q0).abs() < 1e-4 * q0, "layer {i}: {q} vs {q0}");
    }
}

/// A small random image: the field does not depend on the number of threads (bit for bit).
#[test]
fn results_are_bit_identical_for_1_and_2_threads() {
    let n = 20;
    let g = white_noise([n, n + 2, n - 3], 30, 7);
    let fluid: Vec<bool> = g.solid.iter().map(|s| !s).collect();
    // White-noise solid: the default (Auto) picks BFBt; the identity is checked as well.
    for (pressure, name) in [
        (calsim::flow::PressurePreconditioner::Auto, "bfbt"),
        (calsim::flow::PressurePreconditioner::Identity, "identity"),
    ] {
        let solver = NativeStokes::new(StokesParams {
            pressure,
            ..StokesParams::default()
        });
        for bc in [BoundaryKind::Periodic, BoundaryKind::InletOutlet] {
            let (f1, i1) = solver.solve(&request(&g, &fluid, Axis::Y, bc, 1)).unwrap();
            let (f2, i2) = solver.solve(&request(&g, &fluid, Axis::Y, bc, 2)).unwrap();
            assert_eq!(i1.iterations, i2.iterations);
            assert_eq!(i1.extra["pressure_preconditioner"], name);
            assert!(
                f1 == f2,
                "{bc:?}, {name}: fields differ between 1 and 2 threads"
            );
        }
    }
}

/// An engine keeping its periodic system solves x, y and z (and a second mask, and an
/// inlet-outlet request in between) exactly as fresh engines do, and reuses the system only
/// where it fits.
#[test]
fn a_kept_system_gives_the_same_fields_as_a_fresh_one() {
    let n = 18;
    let g = white_noise([n, n + 1, n - 2], 30, 11);
    let fluid: Vec<bool> = g.solid.iter().map(|s| !s).collect();
    // A second mask: one more solid voxel in a fluid one.
    let mut other = fluid.clone();
    let first_fluid = other.iter().position(|f| *f).unwrap();
    other[first_fluid] = false;
    let kept = NativeStokes::new(StokesParams::default()).keeping_system();
    let periodic = BoundaryKind::Periodic;
    let steps = [
        (&fluid, Axis::X, periodic, false),
        (&fluid, Axis::Y, periodic, true),
        (&fluid, Axis::Z, BoundaryKind::InletOutlet, false),
        (&fluid, Axis::Z, periodic, false),
        (&fluid, Axis::X, periodic, true),
        (&other, Axis::X, periodic, false),
        (&other, Axis::Y, periodic, true),
    ];
    for (mask, axis, bc, reuse) in steps {
        let (f_kept, i_kept) = kept.solve(&request(&g, mask, axis, bc, 2)).unwrap();
        let fresh = NativeStokes::new(StokesParams::default());
        let (f_fresh, i_fresh) = fresh.solve(&request(&g, mask, axis, bc, 2)).unwrap();
        assert_eq!(i_kept.extra["system_reused"], reuse, "{axis} {bc:?}");
        assert_eq!(i_fresh.extra["system_reused"], false);
        assert_eq!(i_kept.iterations, i_fresh.iterations, "{axis} {bc:?}");
        assert!(
            f_kept == f_fresh,
            "{axis} {bc:?}: the kept system gave another field"
        );
    }
}

#[test]
fn bad_requests_are_errors_not_panics() {
    let g = VoxelGrid::new_pore([4, 4, 4], 1e-6);
    let fluid = vec![true; 10];
    assert!(NativeStokes::default()
        .solve(&request(&g, &fluid, Axis::X, BoundaryKind::Periodic, 1))
        .is_err());
    let fluid = vec![true; 64];
    // No solid at all: periodic permeability is infinite.
    assert!(NativeStokes::default()
        .solve(&request(&g, &fluid, Axis::X, BoundaryKind::Periodic, 1))
        .is_err());
    let mut r = request(&g, &fluid, Axis::X, BoundaryKind::InletOutlet, 1);
    r.reservoir_voxels = 0;
    assert!(NativeStokes::default().solve(&r).is_err());
}

/// The convergence table of docs/validation.md, staircase walls, with its tolerances: 3 % from
/// N = 32, 2 % at N = 48 and 64 (a few CPU s in all):
/// `cargo test --test flow_stokes zick_homsy_convergence_table -- --nocapture`
#[test]
fn zick_homsy_convergence_table() {
    println!(
        "| c | N | K (native) | K (Zick & Homsy) | error | MINRES iterations | CPU s (2 threads) |"
    );
    println!("|---|---|---|---|---|---|---|");
    for (c, k_ref) in [(0.216, 7.442), (FRAC_PI_6, 42.1)] {
        for n in [16, 32, 48, 64] {
            let (k, it, conv, wall) = zick_homsy_k(n, c, 2);
            let err = (k - k_ref) / k_ref;
            println!(
                "| {c:.4} | {n} | {k:.4} | {k_ref} | {:+.2} % | {it}{} | {wall:.2} |",
                err * 100.0,
                if conv { "" } else { " (not converged)" }
            );
            assert!(conv);
            let tol = if n >= 48 {
                0.02
            } else if n >= 32 {
                0.03
            } else {
                1.0
            };
            assert!(err.abs() < tol, "c={c} N={n}: {err}");
        }
    }
}

/// The pressure preconditioner changes the iteration count, not the answer: on a tortuous
/// random packing BFBt and the identity give the same permeability within the stopping
/// tolerance, BFBt in less than half the MINRES iterations, and `Auto` picks BFBt there and
/// the identity on a dilute SC array (where it is the cheaper one).
#[test]
fn pressure_preconditioners_agree_and_auto_picks_bfbt_for_tortuous_pores() {
    use calsim::flow::PressurePreconditioner as P;
    let g = random_spheres(24, 1.5, 0.5, 7);
    let fluid = calsim::pore::connected_fluid(&g, Axis::X, [true; 3]);
    let solve = |pressure: P, g: &VoxelGrid, fluid: &[bool]| {
        let params = StokesParams {
            pressure,
            ..StokesParams::default()
        };
        let (field, info) = NativeStokes::new(params)
            .solve(&request(g, fluid, Axis::X, BoundaryKind::Periodic, 2))
            .unwrap();
        assert!(info.converged, "{pressure:?}: {info:?}");
        let chosen = info.extra["pressure_preconditioner"]
            .as_str()
            .unwrap()
            .to_string();
        (darcy_permeability(&field), info.iterations, chosen)
    };
    let (k_id, it_id, _) = solve(P::Identity, &g, &fluid);
    let (k_b, it_b, _) = solve(P::Bfbt, &g, &fluid);
    let (k_auto, it_auto, chosen) = solve(P::Auto, &g, &fluid);
    eprintln!("random 24³: identity {it_id} it, BFBt {it_b} it, k {k_id:.6e} / {k_b:.6e}");
    assert!((k_b - k_id).abs() < 2e-5 * k_id, "{k_b} vs {k_id}");
    assert!(
        2 * it_b < it_id,
        "BFBt {it_b} vs identity {it_id} iterations"
    );
    assert_eq!((chosen.as_str(), k_auto, it_auto), ("bfbt", k_b, it_b));
    let (sc, _) = sc_array(24, 0.216, 1e-6);
    let sc_fluid: Vec<bool> = sc.solid.iter().map(|s| !s).collect();
    let (_, _, chosen) = solve(P::Auto, &sc, &sc_fluid);
    assert_eq!(chosen, "identity");
}

/// On a random sphere packing, through the shared transport path: the metrics' Darcy
/// permeability equals the solver's own, and hydraulic and flux-weighted streamline
/// tortuosities of the native field agree within 2 %.
#[test]
fn random_packing_tortuosities_agree_through_transport_path() {
    use calsim::metrics::transport::{transport_direction, TransportOptions};
    let g = random_spheres(32, 4.0, 0.55, 42);
    let opts = TransportOptions {
        axes: vec![Axis::Z],
        threads: 2,
        ..TransportOptions::default()
    };
    let (t, field) =
        transport_direction(&g, Axis::Z, &opts, &NativeStokes::default(), None).unwrap();
    let field = field.unwrap();
    assert!(t.converged);
    let k_own = darcy_permeability(&field);
    assert!((t.permeability_m2 - k_own).abs() < 1e-12 * k_own);
    let (ts, th) = (
        t.tortuosity_streamline.unwrap(),
        t.tortuosity_hydraulic.unwrap(),
    );
    eprintln!(
        "random 32³ z: k = {:.4e}, τ_streamline {ts:.4}, τ_hydraulic {th:.4}, {} it",
        t.permeability_m2, t.iterations
    );
    assert!(ts > 1.05 && th > 1.05);
    assert!(
        (ts - th).abs() / th < 0.02,
        "streamline {ts} vs hydraulic {th}"
    );
    // The same image with reservoirs, inlet velocity and outlet pressure: on a sample only
    // four sphere diameters long the open ends raise k (simpleFoam on the same voxels:
    // +17.7 % over its periodic k; native +11.2 %, and native vs simpleFoam inlet-outlet
    // −1.9 %, docs/validation.md), so the check is the sign and size of that end effect.
    let mut opts_io = opts.clone();
    opts_io.boundary = [BoundaryKind::InletOutlet; 3];
    let (tio, _) =
        transport_direction(&g, Axis::Z, &opts_io, &NativeStokes::default(), None).unwrap();
    let d = tio.permeability_m2 / t.permeability_m2 - 1.0;
    eprintln!(
        "random 32³ z inlet-outlet: k = {:.4e} ({:+.2} % vs periodic), {} it",
        tio.permeability_m2,
        d * 100.0,
        tio.iterations
    );
    assert!(tio.converged);
    assert!(d > 0.0 && d < 0.2, "inlet-outlet vs periodic: {d}");
}
