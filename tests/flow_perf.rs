//! Wall time of the native solvers on random-sphere images (not a CI test: run by hand, see
//! docs/performance.md):
//! `CALSIM_PERF_N=128 CALSIM_PERF_AXES=x cargo test --test flow_perf random_sphere_image_all_directions -- --ignored --nocapture`
//! (peak memory: `/usr/bin/time -v` on the test binary under `target/debug/deps/`, not on
//! cargo). `CALSIM_PERF_SC=c` swaps the random packing for an SC array of solid fraction c;
//! see [`stokes_params_from_env`] for the solver-setting variables.

use calsim::flow::{
    darcy_permeability, tortuosity_factor, DiffusionParams, NativeStokes, PressurePreconditioner,
    StokesParams,
};
use calsim::model::{Axis, BoundaryKind, FlowRequest, FlowSolver};
use std::time::Instant;

mod common;
use common::flow::{cpu_seconds, random_spheres, sc_array};

/// The environment variable `name` parsed as a `T`, when it is set and parses.
fn env_value<T: std::str::FromStr>(name: &str) -> Option<T> {
    std::env::var(name).ok().and_then(|v| v.parse().ok())
}

/// Default Stokes settings, with the pressure preconditioner (`CALSIM_PERF_PRESSURE` =
/// identity | diagonal | bfbt | auto), the velocity and BFBt-Poisson cycles (`CALSIM_PERF_MG`,
/// `CALSIM_PERF_BFBT_MG` = "sweeps,cycle_index" or "sweeps,cycle_index,coarsest_nodes"),
/// their Chebyshev fractions (`CALSIM_PERF_CHEB`, `CALSIM_PERF_BFBT_CHEB`; 0 = plain Jacobi),
/// over-corrections (`CALSIM_PERF_CS`, `CALSIM_PERF_BFBT_CS`), cycles per application
/// (`CALSIM_PERF_CYCLES`, `CALSIM_PERF_BFBT_CYCLES`) and the BFBt shift (`CALSIM_PERF_BFBT_SHIFT`)
/// overridable for comparisons.
fn stokes_params_from_env() -> StokesParams {
    let mut p = StokesParams::default();
    match std::env::var("CALSIM_PERF_PRESSURE").as_deref() {
        Ok("identity") => p.pressure = PressurePreconditioner::Identity,
        Ok("diagonal") => p.pressure = PressurePreconditioner::Diagonal,
        Ok("bfbt") => p.pressure = PressurePreconditioner::Bfbt,
        Ok("auto") => p.pressure = PressurePreconditioner::Auto,
        _ => {}
    }
    // "sweeps,cycle_index", e.g. "1,1" for V(1,1).
    let mg = |name: &str, m: &mut calsim::flow::MultigridParams| {
        if let Ok(v) = std::env::var(name) {
            let f: Vec<usize> = v.split(',').filter_map(|x| x.parse().ok()).collect();
            if let [s, c, ..] = f[..] {
                m.smoothing_sweeps = s;
                m.cycle_index = c;
            }
            // Optional third field: the coarsest level's node bound.
            if let [_, _, n] = f[..] {
                m.coarsest_nodes = n;
            }
        }
    };
    mg("CALSIM_PERF_MG", &mut p.multigrid);
    if let Some(c) = env_value("CALSIM_PERF_BFBT_CS") {
        p.bfbt.multigrid.coarse_scale = c;
    }
    if let Some(c) = env_value("CALSIM_PERF_CS") {
        p.multigrid.coarse_scale = c;
    }
    if let Some(c) = env_value("CALSIM_PERF_BFBT_CYCLES") {
        p.bfbt.multigrid.cycles = c;
    }
    if let Some(c) = env_value("CALSIM_PERF_CYCLES") {
        p.multigrid.cycles = c;
    }
    if let Some(f) = env_value("CALSIM_PERF_CHEB") {
        p.multigrid.chebyshev_fraction = f;
    }
    if let Some(f) = env_value("CALSIM_PERF_BFBT_CHEB") {
        p.bfbt.multigrid.chebyshev_fraction = f;
    }
    if let Ok(v) = std::env::var("CALSIM_PERF_BFBT_SCALED") {
        p.bfbt.scaled = v == "1";
    }
    mg("CALSIM_PERF_BFBT_MG", &mut p.bfbt.multigrid);
    if let Some(a) = env_value("CALSIM_PERF_BFBT_SHIFT") {
        p.bfbt.identity_shift = a;
    }
    p
}

#[test]
#[ignore]
fn random_sphere_image_all_directions() {
    let n: usize = std::env::var("CALSIM_PERF_N")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(64);
    let dirs: Vec<Axis> = std::env::var("CALSIM_PERF_AXES")
        .unwrap_or_else(|_| "x,y,z".into())
        .split(',')
        .filter_map(Axis::parse)
        .collect();
    let params = stokes_params_from_env();
    println!("Stokes settings: {params:?}");
    let t0 = Instant::now();
    // CALSIM_PERF_SC=c: one sphere of solid fraction c per N³ cell instead (simple cubic array).
    let g = match std::env::var("CALSIM_PERF_SC")
        .ok()
        .and_then(|v| v.parse::<f64>().ok())
    {
        Some(c) => sc_array(n, c, 1e-6).0,
        None => random_spheres(n, n as f64 / 20.0, 0.5, 42),
    };
    let fluid: Vec<bool> = g.solid.iter().map(|s| !s).collect();
    println!(
        "image {n}^3, porosity {:.4}, built in {:.1} s",
        g.porosity(),
        t0.elapsed().as_secs_f64()
    );
    for dir in dirs {
        let req = FlowRequest {
            grid: &g,
            fluid: &fluid,
            direction: dir,
            boundary: BoundaryKind::Periodic,
            reservoir_voxels: 4,
            viscosity_pa_s: 3.2e-3,
            density_kg_m3: 1300.0,
            reynolds: 1e-3,
            workdir: None,
            log_dir: None,
            threads: 2,
        };
        let c0 = cpu_seconds();
        let (field, info) = NativeStokes::new(params.clone()).solve(&req).unwrap();
        let c1 = cpu_seconds();
        let k = darcy_permeability(&field);
        drop(field);
        let d = tortuosity_factor(&g, &fluid, dir, &DiffusionParams::default()).unwrap();
        let c2 = cpu_seconds();
        println!(
            "{dir}: K = {k:.4e} m² ({} MINRES it, converged {}, residual {:.1e}, {:.1} s wall, {:.1} CPU-s); τ_f = {:.4} ({} CG it, converged {}, {:.1} s wall, {:.1} CPU-s)",
            info.iterations, info.converged, info.final_residual, info.wall_s, c1 - c0, d.tau_factor, d.iterations, d.converged, d.wall_s, c2 - c1
        );
    }
    println!("total {:.1} s", t0.elapsed().as_secs_f64());
}

/// Write the random-sphere image used for the TauFactor comparison as a u8 .npy (1 = solid,
/// axis 0 = x): `CALSIM_WRITE_IMAGE=path CALSIM_PERF_N=200 cargo test --test flow_perf write_random_sphere_image -- --ignored`
#[test]
#[ignore]
fn write_random_sphere_image() {
    let Ok(path) = std::env::var("CALSIM_WRITE_IMAGE") else {
        eprintln!("set CALSIM_WRITE_IMAGE");
        return;
    };
    let n: usize = std::env::var("CALSIM_PERF_N")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(200);
    let g = random_spheres(n, n as f64 / 20.0, 0.5, 42);
    calsim::io::image::write_npy_mask(&g, std::path::Path::new(&path)).unwrap();
    println!("wrote {path}: {n}^3, porosity {:.4}", g.porosity());
}

/// τ_f of an image file along x, y, z (nonzero = solid):
/// `CALSIM_TAU_IMAGE=path cargo test --test flow_perf tau_factor_of_image -- --ignored --nocapture`
/// `CALSIM_TAU_SIDES=periodic` switches the side walls from no-flux; `CALSIM_TAU_THREADS` sets the threads.
#[test]
#[ignore]
fn tau_factor_of_image() {
    let Ok(path) = std::env::var("CALSIM_TAU_IMAGE") else {
        eprintln!("set CALSIM_TAU_IMAGE");
        return;
    };
    let opts = calsim::io::image::ImageOptions {
        invert: false,
        raw_shape: None,
        raw_dtype: None,
    };
    let g = calsim::io::image::read_image(std::path::Path::new(&path), &opts).unwrap();
    let fluid: Vec<bool> = g.solid.iter().map(|s| !s).collect();
    let mut p = DiffusionParams::default();
    if std::env::var("CALSIM_TAU_SIDES").as_deref() == Ok("periodic") {
        p.side_walls = calsim::flow::SideWalls::Periodic;
    }
    let threads: usize = std::env::var("CALSIM_TAU_THREADS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    println!(
        "image {:?}, porosity {:.4}, sides {:?}, {threads} threads",
        g.shape,
        g.porosity(),
        p.side_walls
    );
    for axis in Axis::ALL {
        let c0 = cpu_seconds();
        let d = pool.install(|| tortuosity_factor(&g, &fluid, axis, &p).unwrap());
        println!(
            "calsim tau {axis} = {:.5} (eps {:.4}, {} CG it, converged {}, residual {:.1e}, {:.2} s wall, {:.2} CPU-s)",
            d.tau_factor, d.porosity, d.iterations, d.converged, d.residual, d.wall_s, cpu_seconds() - c0
        );
    }
}
