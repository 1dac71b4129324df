//! Metrics on analytic fields through the public API: permeability of a
//! constructed Poiseuille slit, unit tortuosity of straight flow, 1/cos θ for
//! inclined uniform flow, streamline vs hydraulic tortuosity on a divergence-free
//! MAC field with cross-flow, a no-percolation direction in `transport_image`, and a
//! non-finite result failing its direction.

use calsim::metrics::hydraulic::hydraulic_tortuosity;
use calsim::metrics::permeability::darcy;
use calsim::metrics::tracer::{streamline_tortuosity, TracerParams};
use calsim::metrics::transport::{transport_image, TransportOptions};
use calsim::model::{
    Axis, FlowBoundary, FlowField, FlowRequest, FlowSolveInfo, FlowSolver, VoxelGrid,
};

fn empty_field(shape: [usize; 3], direction: Axis) -> FlowField {
    let boundary = FlowBoundary::Periodic {
        pressure_gradient_pa_m: 1.0,
    };
    FlowField::uniform(shape, [0.0; 3], direction, boundary)
}

/// Plane Poiseuille flow between walls at z = 0 and z = H (cell-averaged
/// profile on the x faces), driven by G: K = H²/12 · (H / box height).
#[test]
fn slit_poiseuille_permeability_and_unit_tortuosity() {
    let (nz, h, g, mu) = (20usize, 1e-6, 3.0, 1e-3);
    let height = nz as f64 * h;
    let mut f = empty_field([6, 3, nz + 2], Axis::X);
    f.boundary = FlowBoundary::Periodic {
        pressure_gradient_pa_m: g,
    };
    f.periodic = [true, true, false];
    for k in 0..nz + 2 {
        let wall = k == 0 || k == nz + 1;
        for j in 0..3 {
            for i in 0..6 {
                let c = f.cell_index(i, j, k);
                f.fluid[c] = !wall;
            }
            if wall {
                continue;
            }
            // Exact mean of u(z) = G/(2μ) z (H − z) over the cell [z0, z1].
            let (z0, z1) = ((k - 1) as f64 * h, k as f64 * h);
            let prim = |z: f64| g / (2.0 * mu) * (height * z * z / 2.0 - z * z * z / 3.0);
            let u = (prim(z1) - prim(z0)) / h;
            for i in 0..7 {
                let q = f.face_index(Axis::X, i, j, k);
                f.face_velocity_m_s[0][q] = u;
            }
        }
    }
    let k = darcy(&f);
    let want = height * height / 12.0 * (height / ((nz + 2) as f64 * h));
    assert!((k / want - 1.0).abs() < 1e-12, "{k} vs {want}");
    let t = streamline_tortuosity(&f, &TracerParams::default());
    assert!(
        (t.mean - 1.0).abs() < 1e-12 && t.stalled_fraction == 0.0,
        "{t:?}"
    );
    assert!(t.seeds >= 1000);
    assert!((hydraulic_tortuosity(&f) - 1.0).abs() < 1e-12);
}

#[test]
fn inclined_uniform_flow_is_one_over_cos() {
    for deg in [15.0f64, 40.0] {
        let th = deg.to_radians();
        let mut f = empty_field([12, 5, 9], Axis::Y);
        // Flow along y tilted towards z by θ.
        for v in f.face_velocity_m_s[1].iter_mut() {
            *v = th.cos();
        }
        for v in f.face_velocity_m_s[2].iter_mut() {
            *v = th.sin();
        }
        let t = streamline_tortuosity(&f, &TracerParams::default());
        assert!((t.mean * th.cos() - 1.0).abs() < 1e-9, "{deg}: {t:?}");
        assert!((hydraulic_tortuosity(&f) * th.cos() - 1.0).abs() < 1e-9);
    }
}

/// A divergence-free cellular flow superposed on a mean flow along x:
/// streamfunction ψ = U z − A sin(2πx/L) sin(2πz/L), face velocities as exact
/// flux differences of ψ (discretely divergence-free). The flux-weighted
/// streamline tortuosity must agree with the hydraulic one (Duda et al. 2011:
/// Σ dQ·L_g = ∫|u| dV when no streamline closes on itself; A < U keeps u_x > 0).
#[test]
fn streamline_and_hydraulic_tortuosity_agree_on_cross_flow() {
    let n = 32usize;
    let l = n as f64;
    let (u0, amp) = (1.0, 0.7);
    let psi = |x: f64, z: f64| {
        u0 * z
            - amp * l / (2.0 * std::f64::consts::PI)
                * (2.0 * std::f64::consts::PI * x / l).sin()
                * (2.0 * std::f64::consts::PI * z / l).sin()
    };
    let mut f = empty_field([n, 1, n], Axis::X);
    for k in 0..n {
        for i in 0..=n {
            // u_x on the face at x = i spanning z ∈ [k, k+1]: ψ(z+1) − ψ(z).
            let q = f.face_index(Axis::X, i, 0, k);
            f.face_velocity_m_s[0][q] = psi(i as f64, k as f64 + 1.0) - psi(i as f64, k as f64);
        }
    }
    for k in 0..=n {
        for i in 0..n {
            let q = f.face_index(Axis::Z, i, 0, k);
            f.face_velocity_m_s[2][q] = -(psi(i as f64 + 1.0, k as f64) - psi(i as f64, k as f64));
        }
    }
    let t = streamline_tortuosity(
        &f,
        &TracerParams {
            min_seeds: 4000,
            ..TracerParams::default()
        },
    );
    let th = hydraulic_tortuosity(&f);
    eprintln!("cross flow: streamline {t:?}, hydraulic {th}");
    assert!(
        t.mean > 1.05,
        "the cross flow must bend the streamlines: {t:?}"
    );
    assert!(t.stalled_fraction == 0.0);
    assert!(
        (t.mean / th - 1.0).abs() < 0.005,
        "streamline {} vs hydraulic {th}",
        t.mean
    );
}

/// A solver that must not be called.
struct Never;
impl FlowSolver for Never {
    fn name(&self) -> &'static str {
        "never"
    }
    fn solve(&self, _: &FlowRequest<'_>) -> calsim::Result<(FlowField, FlowSolveInfo)> {
        panic!("the solver ran although nothing percolates")
    }
}

#[test]
fn non_percolating_direction_gives_zero_without_a_solve() {
    // A solid wall across x at i = 2: nothing percolates along x.
    let mut g = VoxelGrid::new_pore([5, 4, 4], 1e-6);
    for k in 0..4 {
        for j in 0..4 {
            let idx = g.index(2, j, k);
            g.solid[idx] = true;
        }
    }
    let opts = TransportOptions {
        axes: vec![Axis::X],
        ..TransportOptions::default()
    };
    let r = transport_image(&g, &opts, &Never, None).unwrap();
    let x = &r.directions["x"];
    assert_eq!(x.permeability_m2, 0.0);
    assert_eq!(x.connected_porosity, 0.0);
    assert!(x.tortuosity_streamline.is_none());
    assert!((r.porosity - 0.8).abs() < 1e-12);
    // The pinned JSON keys are there.
    let v = serde_json::to_value(&r).unwrap();
    for key in [
        "connected_porosity",
        "permeability_m2",
        "tortuosity_streamline",
        "tortuosity_hydraulic",
        "tortuosity_factor",
        "solver",
        "cells",
        "iterations",
        "converged",
        "wall_s",
    ] {
        assert!(v["directions"]["x"].get(key).is_some(), "{key}");
    }
}

/// A converged solve whose SI scaling overflows (voxel edge 1e300 m: h² is infinite) is a
/// failure of the direction naming the ranges, not a NaN permeability beside
/// `converged = true`; the same duct at 1 µm gives a finite permeability.
#[test]
fn a_non_finite_result_fails_the_direction() {
    let solver = calsim::flow::NativeStokes::new(calsim::flow::StokesParams::default());
    let opts = TransportOptions {
        axes: vec![Axis::X],
        ..TransportOptions::default()
    };
    let duct = |h: f64| {
        let mut g = VoxelGrid::new_pore([6, 6, 6], h);
        for k in 0..6 {
            for j in 0..6 {
                for i in 0..6 {
                    let idx = g.index(i, j, k);
                    g.solid[idx] = !(1..5).contains(&j) || !(1..5).contains(&k);
                }
            }
        }
        g
    };
    let ok = transport_image(&duct(1e-6), &opts, &solver, None).unwrap();
    let k = ok.directions["x"].permeability_m2;
    assert!(k.is_finite() && k > 0.0, "{k}");
    for h in [1e300, 1e-300] {
        let e = transport_image(&duct(h), &opts, &solver, None).unwrap_err();
        let msg = e.to_string();
        assert_eq!(e.exit_code(), 1, "{msg}");
        assert!(msg.contains("the direction fails"), "{msg}");
        assert!(msg.contains("voxel size [1e-10, 1] m"), "{msg}");
    }
}
