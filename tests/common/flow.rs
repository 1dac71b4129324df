//! Inputs shared by the flow tests: the Zick & Homsy simple cubic array image
//! ([`sc_array`]) and its drag under a given solver ([`zick_homsy_drag`]), seeded
//! random overlapping-sphere images, periodic ([`random_spheres`]) or cut off at the faces
//! ([`random_spheres_cut`]), a seeded white-noise image
//! ([`white_noise`]), a native flow request with the
//! project's test fluid ([`request`]), and the process CPU time for cost comparisons
//! ([`cpu_seconds`]).

use calsim::flow::{darcy_permeability, NativeStokes};
use calsim::model::{Axis, BoundaryKind, FlowRequest, FlowSolveInfo, FlowSolver, VoxelGrid};
use std::f64::consts::PI;

/// Test fluid: an electrolyte-like viscosity (Pa s) and density (kg/m³).
pub const MU: f64 = 3.2e-3;
pub const RHO: f64 = 1300.0;

/// One sphere of solid fraction `c` centred in an N³ periodic cell of voxel size `h`
/// (the simple cubic array of Zick & Homsy 1982), a voxel solid when its centre is
/// inside; returns the grid and the sphere radius in m. The centre is at N·h/2.
pub fn sc_array(n: usize, c: f64, h: f64) -> (VoxelGrid, f64) {
    let a = (3.0 * c / (4.0 * PI)).cbrt() * n as f64;
    let mut g = VoxelGrid::new_pore([n, n, n], h);
    let m = n as f64 / 2.0;
    for idx in 0..g.len() {
        let [i, j, k] = g.coords(idx);
        let d2 = (i as f64 + 0.5 - m).powi(2)
            + (j as f64 + 0.5 - m).powi(2)
            + (k as f64 + 0.5 - m).powi(2);
        g.solid[idx] = d2 <= a * a;
    }
    (g, a * h)
}

/// Zick & Homsy dimensionless drag K = 2a²/(9 c k) of `solver` on the array `g` of
/// [`sc_array`] (sphere radius `a` in m, solid fraction `c`), periodic flow along x; with
/// the solve's info and its CPU seconds.
pub fn zick_homsy_drag(
    solver: &NativeStokes,
    g: &VoxelGrid,
    a: f64,
    c: f64,
    threads: usize,
) -> (f64, FlowSolveInfo, f64) {
    let fluid: Vec<bool> = g.solid.iter().map(|s| !s).collect();
    let cpu0 = cpu_seconds();
    let (field, info) = solver
        .solve(&request(
            g,
            &fluid,
            Axis::X,
            BoundaryKind::Periodic,
            threads,
        ))
        .unwrap();
    let cpu = cpu_seconds() - cpu0;
    let k = darcy_permeability(&field);
    (2.0 * a * a / (9.0 * c * k), info, cpu)
}

/// A creeping-flow request (Re 1e-3, 4 reservoir layers, no work directory).
pub fn request<'a>(
    grid: &'a VoxelGrid,
    fluid: &'a [bool],
    dir: Axis,
    bc: BoundaryKind,
    threads: usize,
) -> FlowRequest<'a> {
    FlowRequest {
        grid,
        fluid,
        direction: dir,
        boundary: bc,
        reservoir_voxels: 4,
        viscosity_pa_s: MU,
        density_kg_m3: RHO,
        reynolds: 1e-3,
        workdir: None,
        log_dir: None,
        threads,
    }
}

/// A grid of `shape` (voxel size 1 µm) whose voxels are solid with probability
/// `solid_percent` %, independently, from a seeded linear congruential generator: the same
/// seed gives the same image.
pub fn white_noise(shape: [usize; 3], solid_percent: u64, seed: u64) -> VoxelGrid {
    let mut g = VoxelGrid::new_pore(shape, 1e-6);
    let mut s = seed;
    for v in g.solid.iter_mut() {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        *v = (s >> 40) % 100 < solid_percent;
    }
    g
}

/// Overlapping spheres of radius `r` voxels at seeded random centres (periodic), added
/// until the solid fraction reaches 1 − `porosity`; voxel size 1 µm. The same seed gives
/// the same image (the 128³ and 256³ images of docs/performance.md come from here).
pub fn random_spheres(n: usize, r: f64, porosity: f64, seed: u64) -> VoxelGrid {
    boolean_spheres(n, r, porosity, seed, true)
}

/// [`random_spheres`] without wrapping: centres uniform in the box, each sphere cut off at
/// the image's faces (a Boolean model seen through a window, like a tomogram).
pub fn random_spheres_cut(n: usize, r: f64, porosity: f64, seed: u64) -> VoxelGrid {
    boolean_spheres(n, r, porosity, seed, false)
}

fn boolean_spheres(n: usize, r: f64, porosity: f64, seed: u64, periodic: bool) -> VoxelGrid {
    let mut g = VoxelGrid::new_pore([n, n, n], 1e-6);
    let mut s = seed;
    let mut next = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut solid = 0usize;
    let target = ((1.0 - porosity) * g.len() as f64) as usize;
    let ri = r.ceil() as i64;
    while solid < target {
        let c = [next() * n as f64, next() * n as f64, next() * n as f64];
        for dk in -ri..=ri {
            for dj in -ri..=ri {
                for di in -ri..=ri {
                    let p = [
                        c[0].floor() as i64 + di,
                        c[1].floor() as i64 + dj,
                        c[2].floor() as i64 + dk,
                    ];
                    let d2: f64 = (0..3).map(|a| (p[a] as f64 + 0.5 - c[a]).powi(2)).sum();
                    if d2 > r * r {
                        continue;
                    }
                    if !periodic && p.iter().any(|&v| v < 0 || v >= n as i64) {
                        continue;
                    }
                    let w = |v: i64| v.rem_euclid(n as i64) as usize;
                    let idx = g.index(w(p[0]), w(p[1]), w(p[2]));
                    if !g.solid[idx] {
                        g.solid[idx] = true;
                        solid += 1;
                    }
                }
            }
        }
    }
    g
}

/// User + system CPU seconds of this process so far (all threads): solver costs are
/// compared in CPU time because wall time on the shared machine says little.
pub fn cpu_seconds() -> f64 {
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: getrusage writes into the struct we own.
    unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut u) };
    let t = |v: libc::timeval| v.tv_sec as f64 + v.tv_usec as f64 * 1e-6;
    t(u.ru_utime) + t(u.ru_stime)
}
