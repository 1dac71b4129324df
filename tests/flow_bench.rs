//! Native Stokes vs simpleFoam on the same voxel mesh (not a CI test: it needs OpenFOAM and
//! minutes; `scripts/bench-flow.sh` runs it). Both go through
//! `metrics::transport::transport_direction`, so they see the same connected pore voxels and
//! their permeability and tortuosities are computed by the same code.

use calsim::engine::openfoam::OpenFoamSolver;
use calsim::engine::tools;
use calsim::flow::NativeStokes;
use calsim::metrics::transport::{transport_direction, TransportOptions};
use calsim::model::{Axis, FlowSolver};

mod common;
use common::flow::sc_array;

#[test]
#[ignore]
fn native_vs_simplefoam_sc_arrays() {
    if tools::require_or_skip("openfoam", "native_vs_simplefoam_sc_arrays").is_none() {
        return;
    }
    let ns: Vec<usize> = std::env::var("CALSIM_BENCH_N")
        .unwrap_or_else(|_| "32,48".into())
        .split(',')
        .filter_map(|v| v.trim().parse().ok())
        .collect();
    let cs: Vec<f64> = std::env::var("CALSIM_BENCH_C")
        .unwrap_or_else(|_| "0.216".into())
        .split(',')
        .filter_map(|v| v.trim().parse().ok())
        .collect();
    let threads: usize = std::env::var("CALSIM_BENCH_THREADS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2);
    println!("| c | N | solver | permeability error vs Zick & Homsy | τ streamline | τ hydraulic | iterations | wall s |");
    println!("|---|---|---|---|---|---|---|---|");
    for &c in &cs {
        let k_zh = if (c - 0.216).abs() < 1e-9 {
            7.442
        } else {
            42.1
        };
        for &n in &ns {
            let (g, a) = sc_array(n, c, 1e-6);
            let k_ref = 2.0 * a * a / (9.0 * c * k_zh);
            let opts = TransportOptions {
                axes: vec![Axis::X],
                threads,
                ..TransportOptions::default()
            };
            let mut walls = Vec::new();
            let mut ks = Vec::new();
            let native = NativeStokes::default();
            let foam = OpenFoamSolver::default();
            let solvers: [&dyn FlowSolver; 2] = [&native, &foam];
            for solver in solvers {
                let (t, _) = transport_direction(&g, Axis::X, &opts, solver, None).unwrap();
                println!(
                    "| {c} | {n} | {} | {:+.2} % | {:.4} | {:.4} | {}{} | {:.2} |",
                    solver.name(),
                    (t.permeability_m2 / k_ref - 1.0) * 100.0,
                    t.tortuosity_streamline.unwrap_or(f64::NAN),
                    t.tortuosity_hydraulic.unwrap_or(f64::NAN),
                    t.iterations,
                    if t.converged { "" } else { " (not converged)" },
                    t.wall_s
                );
                walls.push(t.wall_s);
                ks.push(t.permeability_m2);
            }
            println!(
                "| {c} | {n} | ratio | k native / k openfoam − 1 = {:+.2} % | | | | simpleFoam / native = {:.1}× |",
                (ks[0] / ks[1] - 1.0) * 100.0,
                walls[1] / walls[0]
            );
        }
    }
}
