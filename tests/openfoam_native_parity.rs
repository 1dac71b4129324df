//! Parity of the two flow engines on the same voxels, both measured by the
//! shared metrics: OpenFOAM (collocated finite volume) against the native MAC
//! Stokes solver.
//!
//! - A Zick & Homsy cell: their discretisations differ at the voxel walls
//!   (OpenFOAM −2.1 %, native about +1 % against Zick & Homsy at N = 32), so the
//!   permeabilities agree to ~1.5 %; the tortuosities agree closely. Also exercises
//!   the diffusive tortuosity-factor callback of `transport_image`.
//! - Straight channels 1, 2 and 3 voxels wide with reservoirs in z: the
//!   inlet-outlet machinery (reservoirs, inlet flux, where Δp is measured, L)
//!   is the same in both engines — K agrees to < 0.1 %.
//! - Where the engines do differ (docs/validation-openfoam.md, "Native vs
//!   OpenFOAM on the demo packing"): throats one or two voxels wide. A 1-voxel
//!   orifice and a small random packing in z (inlet-outlet) and x (periodic) show
//!   the gap and that it is a resolution effect: splitting every voxel into 2³
//!   (the same geometry) shrinks it, while the converged OpenFOAM result does not
//!   depend on its residual tolerance.

use calsim::engine::openfoam::OpenFoamSolver;
use calsim::engine::tools;
use calsim::flow::diffusion::tortuosity_factor_default;
use calsim::flow::stokes::NativeStokes;
use calsim::metrics::transport::transport_direction;
use calsim::metrics::transport::{transport_image, TransportOptions};
use calsim::model::{Axis, BoundaryKind, DirectionTransport, VoxelGrid};

#[test]
fn openfoam_and_native_agree_on_a_sphere_array() {
    if tools::require_or_skip("openfoam", "openfoam_and_native_agree_on_a_sphere_array").is_none() {
        return;
    }
    let (n, c, k_zh) = (24usize, 0.216, 7.442);
    let a = (3.0 * c / (4.0 * std::f64::consts::PI)).cbrt() * n as f64;
    let h = 1e-6;
    let mut g = VoxelGrid::new_pore([n, n, n], h);
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let p = [i, j, k].map(|q| q as f64 + 0.5 - 0.5 * n as f64);
                let idx = g.index(i, j, k);
                g.solid[idx] = p[0] * p[0] + p[1] * p[1] + p[2] * p[2] <= a * a;
            }
        }
    }
    let opts = TransportOptions {
        axes: vec![Axis::X],
        ..TransportOptions::default()
    };
    let factor = |g: &VoxelGrid, f: &[bool], ax: Axis| tortuosity_factor_default(g, f, ax);
    let of = transport_image(&g, &opts, &OpenFoamSolver::default(), Some(&factor)).unwrap();
    let nat = transport_image(&g, &opts, &NativeStokes::default(), Some(&factor)).unwrap();
    let (o, m) = (&of.directions["x"], &nat.directions["x"]);
    let k_ref = 2.0 * (a * h) * (a * h) / (9.0 * c * k_zh);
    eprintln!(
        "N={n}: OpenFOAM K={:.5e} ({:+.2}% vs ZH) tau_s={:?}; native K={:.5e} ({:+.2}%) tau_s={:?}; tau_f={:?}",
        o.permeability_m2,
        (o.permeability_m2 / k_ref - 1.0) * 100.0,
        o.tortuosity_streamline,
        m.permeability_m2,
        (m.permeability_m2 / k_ref - 1.0) * 100.0,
        m.tortuosity_streamline,
        o.tortuosity_factor
    );
    assert_eq!(o.solver, "openfoam");
    assert_eq!(m.solver, "native");
    // Tolerance 2 % (the measured gap is in docs/validation-openfoam.md).
    assert!((o.permeability_m2 / m.permeability_m2 - 1.0).abs() < 0.02);
    let (ts_o, ts_m) = (
        o.tortuosity_streamline.unwrap(),
        m.tortuosity_streamline.unwrap(),
    );
    assert!((ts_o / ts_m - 1.0).abs() < 0.01, "{ts_o} vs {ts_m}");
    // The factor does not depend on the flow engine.
    assert_eq!(o.tortuosity_factor, m.tortuosity_factor);
    assert!(o.tortuosity_factor.unwrap() > 1.0);

    // The same cell along z with reservoirs (inlet-outlet; Δp on the interior planes).
    let (n_z, o_z) = both(&g, Axis::Z, BoundaryKind::InletOutlet, 1e-6);
    eprintln!(
        "N={n} z inlet-outlet: native K={:.5e} OpenFOAM K={:.5e} ({:+.2} %), tau {:?} / {:?}",
        n_z.permeability_m2,
        o_z.permeability_m2,
        gap(&n_z, &o_z) * 100.0,
        n_z.tortuosity_streamline,
        o_z.tortuosity_streamline
    );
    // Tolerance 2 % (the measured gap is in docs/validation-openfoam.md).
    assert!(gap(&n_z, &o_z).abs() < 0.02);
    let (a, b) = (
        n_z.tortuosity_streamline.unwrap(),
        o_z.tortuosity_streamline.unwrap(),
    );
    assert!((a / b - 1.0).abs() < 0.01, "{a} vs {b}");
}

/// Both engines on one direction of `g` (OpenFOAM with residualControl `residual`).
fn both(
    g: &VoxelGrid,
    axis: Axis,
    boundary: BoundaryKind,
    residual: f64,
) -> (DirectionTransport, DirectionTransport) {
    let mut opts = TransportOptions {
        axes: vec![axis],
        reservoir_voxels: 4,
        ..TransportOptions::default()
    };
    opts.boundary[axis.index()] = boundary;
    let of = OpenFoamSolver {
        residual,
        ..OpenFoamSolver::default()
    };
    let (o, _) = transport_direction(g, axis, &opts, &of, None).unwrap();
    let (n, _) = transport_direction(g, axis, &opts, &NativeStokes::default(), None).unwrap();
    (n, o)
}

/// native / OpenFOAM − 1 of the permeability.
fn gap(n: &DirectionTransport, o: &DirectionTransport) -> f64 {
    n.permeability_m2 / o.permeability_m2 - 1.0
}

/// Every voxel split into m³ voxels: the same geometry (a union of cubes) on a finer grid.
fn refine(g: &VoxelGrid, m: usize) -> VoxelGrid {
    let s = g.shape.map(|n| n * m);
    let mut r = VoxelGrid::new_pore(s, g.voxel_size_m / m as f64);
    for k in 0..s[2] {
        for j in 0..s[1] {
            for i in 0..s[0] {
                let idx = r.index(i, j, k);
                r.solid[idx] = g.is_solid(i / m, j / m, k / m);
            }
        }
    }
    r
}

#[test]
fn straight_channels_with_reservoirs_agree() {
    if tools::require_or_skip("openfoam", "straight_channels_with_reservoirs_agree").is_none() {
        return;
    }
    for w in 1..=3usize {
        let mut g = VoxelGrid::new_pore([8, 8, 16], 1e-6);
        let open = (8 - w) / 2..(8 - w) / 2 + w;
        for k in 0..16 {
            for j in 0..8 {
                for i in 0..8 {
                    let idx = g.index(i, j, k);
                    g.solid[idx] = !(open.contains(&i) && open.contains(&j));
                }
            }
        }
        let (n, o) = both(&g, Axis::Z, BoundaryKind::InletOutlet, 1e-6);
        eprintln!(
            "duct w={w} z inlet-outlet: native K={:.6e} OpenFOAM K={:.6e} ({:+.4} %)",
            n.permeability_m2,
            o.permeability_m2,
            gap(&n, &o) * 100.0
        );
        // Measured: −0.003 / −0.03 / −0.04 % for w = 1 / 2 / 3 (8×8×16 box).
        assert!(gap(&n, &o).abs() < 1e-3, "w={w}: {n:?} vs {o:?}");
        for t in [&n, &o] {
            assert!(
                (t.tortuosity_streamline.unwrap() - 1.0).abs() < 1e-3,
                "{t:?}"
            );
            assert!(t.converged, "{t:?}");
        }
        // Periodic along the duct the native solve is exact within 1–2 MINRES iterations
        // (before its first convergence check): still reported as converged.
        let (n, o) = both(&g, Axis::Z, BoundaryKind::Periodic, 1e-6);
        assert!(gap(&n, &o).abs() < 1e-6, "w={w}: {n:?} vs {o:?}");
        assert!(n.converged && o.converged, "{n:?} {o:?}");
    }
}

/// A 4×4-voxel duct along z (in an 8×8 box) closed by a plate two voxels thick
/// with a one-voxel hole: the smallest geometry that shows the engines' gap.
fn orifice() -> VoxelGrid {
    let mut g = VoxelGrid::new_pore([8, 8, 16], 1e-6);
    for k in 0..16 {
        for j in 0..8 {
            for i in 0..8 {
                let duct = (2..6).contains(&i) && (2..6).contains(&j);
                let hole = i == 3 && j == 3;
                let idx = g.index(i, j, k);
                g.solid[idx] = !(duct && (!(7..9).contains(&k) || hole));
            }
        }
    }
    g
}

#[test]
fn orifice_gap_shrinks_with_refinement_and_not_with_tolerance() {
    if tools::require_or_skip(
        "openfoam",
        "orifice_gap_shrinks_with_refinement_and_not_with_tolerance",
    )
    .is_none()
    {
        return;
    }
    let g1 = orifice();
    let (n1, o1) = both(&g1, Axis::Z, BoundaryKind::Periodic, 1e-6);
    let (_, o1_tight) = both(&g1, Axis::Z, BoundaryKind::Periodic, 1e-9);
    let (n2, o2) = both(&refine(&g1, 2), Axis::Z, BoundaryKind::Periodic, 1e-6);
    let (g1p, g2p) = (gap(&n1, &o1), gap(&n2, &o2));
    eprintln!(
        "orifice z periodic: m=1 native {:.5e} OpenFOAM {:.5e} ({:+.2} %), OpenFOAM at residual 1e-9 {:.5e}; m=2 native {:.5e} OpenFOAM {:.5e} ({:+.2} %)",
        n1.permeability_m2,
        o1.permeability_m2,
        g1p * 100.0,
        o1_tight.permeability_m2,
        n2.permeability_m2,
        o2.permeability_m2,
        g2p * 100.0
    );
    // The converged OpenFOAM answer does not move with a 1000× tighter residual.
    assert!((o1_tight.permeability_m2 / o1.permeability_m2 - 1.0).abs() < 1e-4);
    // Measured: +10.7 % at m = 1, +7.4 % at m = 2 (+4.8 % at m = 3).
    assert!(g1p > 0.05, "the 1-voxel throat gap is gone? {g1p}");
    assert!(g2p > 0.0 && g2p < 0.8 * g1p, "m=1 {g1p}, m=2 {g2p}");
    // Both engines converge towards the same, lower, value of the voxel geometry.
    assert!(n2.permeability_m2 < n1.permeability_m2 && o2.permeability_m2 < o1.permeability_m2);
}

/// A demo-like bed: overlapping spheres 6 voxels across (the demo has 10 µm
/// particles on 1 µm voxels) at ~45 % porosity in a 12³ box, periodic in x and y.
fn small_packing() -> VoxelGrid {
    let n = 12usize;
    let mut g = VoxelGrid::new_pore([n, n, n], 1e-6);
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let r = 3.0;
    while g.porosity() > 0.45 {
        let c = [
            next() * n as f64,
            next() * n as f64,
            r + next() * (n as f64 - 2.0 * r),
        ];
        for k in 0..n {
            for j in 0..n {
                for i in 0..n {
                    let p = [i, j, k].map(|q| q as f64 + 0.5);
                    let d2: f64 = (0..3)
                        .map(|b| {
                            let d = (p[b] - c[b]).abs();
                            let d = if b < 2 { d.min(n as f64 - d) } else { d };
                            d * d
                        })
                        .sum();
                    if d2 <= r * r {
                        let idx = g.index(i, j, k);
                        g.solid[idx] = true;
                    }
                }
            }
        }
    }
    g
}

#[test]
fn packing_gap_in_z_and_x_is_a_resolution_effect() {
    if tools::require_or_skip("openfoam", "packing_gap_in_z_and_x_is_a_resolution_effect").is_none()
    {
        return;
    }
    let g1 = small_packing();
    let g2 = refine(&g1, 2);
    for (axis, boundary) in [
        (Axis::Z, BoundaryKind::InletOutlet),
        (Axis::X, BoundaryKind::Periodic),
    ] {
        let (n1, o1) = both(&g1, axis, boundary, 1e-6);
        let (n2, o2) = both(&g2, axis, boundary, 1e-6);
        let (a, b) = (gap(&n1, &o1), gap(&n2, &o2));
        let tau = |t: &DirectionTransport| t.tortuosity_streamline.unwrap();
        eprintln!(
            "packing {axis} ({boundary:?}), porosity {:.3}: m=1 K native {:.5e} OpenFOAM {:.5e} ({:+.2} %), tau {:.5} / {:.5}; m=2 K {:.5e} / {:.5e} ({:+.2} %), tau {:.5} / {:.5}",
            g1.porosity(),
            n1.permeability_m2,
            o1.permeability_m2,
            a * 100.0,
            tau(&n1),
            tau(&o1),
            n2.permeability_m2,
            o2.permeability_m2,
            b * 100.0,
            tau(&n2),
            tau(&o2)
        );
        // The streamline tortuosity is set by the flow pattern and agrees at both resolutions.
        assert!((tau(&n1) / tau(&o1) - 1.0).abs() < 0.01);
        assert!((tau(&n2) / tau(&o2) - 1.0).abs() < 0.01);
        // The permeability gap (native above OpenFOAM) shrinks on the finer grid of the same voxels.
        assert!(
            a > 0.0 && b > 0.0 && b < 0.75 * a,
            "{axis}: m=1 {a}, m=2 {b}"
        );
    }
}

/// The parity table of docs/validation-openfoam.md on a finished run directory
/// (`scripts/openfoam-parity.sh RUNDIR`): for every degree's pore voxels, both
/// engines along x and y (plates as walls, periodic) and z (inlet-outlet), at the
/// run's voxels (m = 1) and with every voxel split into m³ (`CALSIM_PARITY_REFINE`,
/// e.g. `1,2`; the same geometry on a finer grid). Minutes; not run in CI.
#[test]
#[ignore]
fn parity_table() {
    let Ok(run) = std::env::var("CALSIM_PARITY_RUN") else {
        eprintln!("parity_table: set CALSIM_PARITY_RUN to a run directory");
        return;
    };
    if tools::require_or_skip("openfoam", "parity_table").is_none() {
        return;
    }
    let run = std::path::PathBuf::from(run);
    let list = |var: &str, default: &str| -> Vec<String> {
        std::env::var(var)
            .unwrap_or_else(|_| default.into())
            .split(',')
            .map(|s| s.trim().to_string())
            .filter(|s| !s.is_empty())
            .collect()
    };
    let refine_by: Vec<usize> = list("CALSIM_PARITY_REFINE", "1")
        .iter()
        .map(|s| s.parse().unwrap())
        .collect();
    let degrees = list("CALSIM_PARITY_DEGREES", "0,10,20,30");
    let axes = list("CALSIM_PARITY_AXES", "x,y,z");
    println!("| degree % | dir | boundary | m | cells | K native (m²) | K OpenFOAM (m²) | native/OpenFOAM − 1 | τ native | τ OpenFOAM | OpenFOAM iterations |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for deg in &degrees {
        let dir = run.join("pore").join(deg);
        let summary: calsim::model::PoreSummary =
            serde_json::from_slice(&std::fs::read(dir.join("pore.json")).unwrap()).unwrap();
        let mut bed = calsim::io::image::read_image(
            &dir.join("solid.npy"),
            &calsim::io::image::ImageOptions::default(),
        )
        .unwrap();
        bed.voxel_size_m = summary.voxel_size_m;
        for ax in &axes {
            let axis = match ax.as_str() {
                "x" => Axis::X,
                "y" => Axis::Y,
                _ => Axis::Z,
            };
            for &m in &refine_by {
                // As the flow stage does it: z inlet-outlet between the plates; x, y
                // periodic with one solid layer per plate (pore::plates).
                // K refers to the bed's cross-section (as in the flow stage).
                let (grid, boundary, area) = if axis == Axis::Z {
                    (refine(&bed, m), BoundaryKind::InletOutlet, 1.0)
                } else {
                    let walls = calsim::pore::plates::with_plate_walls(&bed);
                    (
                        refine(&walls.grid, m),
                        BoundaryKind::Periodic,
                        walls.area_factor,
                    )
                };
                let mut opts = TransportOptions {
                    axes: vec![axis],
                    reservoir_voxels: 4 * m,
                    threads: 2,
                    ..TransportOptions::default()
                };
                opts.boundary[axis.index()] = boundary;
                let (o, _) =
                    transport_direction(&grid, axis, &opts, &OpenFoamSolver::default(), None)
                        .unwrap();
                let (n, _) =
                    transport_direction(&grid, axis, &opts, &NativeStokes::default(), None)
                        .unwrap();
                println!(
                    "| {deg} | {ax} | {boundary:?} | {m} | {} | {:.4e} | {:.4e} | {:+.2} % | {:.5} | {:.5} | {} |",
                    n.cells,
                    n.permeability_m2 * area,
                    o.permeability_m2 * area,
                    gap(&n, &o) * 100.0,
                    n.tortuosity_streamline.unwrap_or(f64::NAN),
                    o.tortuosity_streamline.unwrap_or(f64::NAN),
                    o.iterations
                );
            }
        }
    }
}
