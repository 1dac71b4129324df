//! Probe: both flow engines on the same voxels, with per-layer diagnostics.
//! Usage: flowpar_probe GEOM AXIS BOUNDARY [RESIDUAL]
//!   GEOM = duct1|duct2|duct3|constrict|npy:PATH ; AXIS = x|y|z ; BOUNDARY = io|per
use calsim::engine::openfoam::OpenFoamSolver;
use calsim::flow::stokes::NativeStokes;
use calsim::metrics::permeability::darcy;
use calsim::metrics::tracer::{streamline_tortuosity, TracerParams};
use calsim::model::{Axis, BoundaryKind, FlowField, FlowRequest, FlowSolver, VoxelGrid};

fn geom(name: &str) -> VoxelGrid {
    if let Some(p) = name.strip_prefix("npy:") {
        let mut g = calsim::io::image::read_image(
            std::path::Path::new(p),
            &calsim::io::image::ImageOptions::default(),
        )
        .unwrap();
        g.voxel_size_m = 1e-6;
        let m: usize = std::env::var("SCALE").ok().map(|s| s.parse().unwrap()).unwrap_or(1);
        if m > 1 {
            let s = g.shape.map(|n| n * m);
            let mut r = VoxelGrid::new_pore(s, 1e-6);
            for k in 0..s[2] {
                for j in 0..s[1] {
                    for i in 0..s[0] {
                        let idx = r.index(i, j, k);
                        r.solid[idx] = g.is_solid(i / m, j / m, k / m);
                    }
                }
            }
            return r;
        }
        return g;
    }
    let m: usize = std::env::var("SCALE").ok().map(|s| s.parse().unwrap()).unwrap_or(1);
    let (n, nz) = (8 * m, 16 * m);
    let mut g = VoxelGrid::new_pore([n, n, nz], 1e-6);
    for k in 0..nz {
        for j in 0..n {
            for i in 0..n {
                let idx = g.index(i, j, k);
                let solid = match name {
                    "duct1" => !(i == 3 && j == 3),
                    "duct2" => !((3..5).contains(&i) && (3..5).contains(&j)),
                    "duct3" => !((2..5).contains(&i) && (2..5).contains(&j)),
                    "duct4" => !((2..6).contains(&i) && (2..6).contains(&j)),
                    // 4x4 duct with a 1-voxel hole constriction in the middle layers
                    "constrict" => {
                        let (i, j, k) = (i / m, j / m, k / m);
                        let duct = (2..6).contains(&i) && (2..6).contains(&j);
                        let hole = i == 3 && j == 3;
                        !(duct && (!(7..9).contains(&k) || hole))
                    }
                    _ => panic!("geom"),
                };
                g.solid[idx] = solid;
            }
        }
    }
    g
}

fn layer_p(f: &FlowField, a: usize) -> Vec<f64> {
    let n = f.shape[a];
    let mut s = vec![0.0; n];
    let mut c = vec![0usize; n];
    for (v, (&p, &fl)) in f.pressure_pa.iter().zip(&f.fluid).enumerate() {
        let q = [v % f.shape[0], (v / f.shape[0]) % f.shape[1], v / (f.shape[0] * f.shape[1])];
        if fl {
            s[q[a]] += p;
            c[q[a]] += 1;
        }
    }
    s.iter().zip(&c).map(|(s, &c)| if c > 0 { s / c as f64 } else { f64::NAN }).collect()
}

fn layer_flux(f: &FlowField, a: usize) -> Vec<f64> {
    let fs = f.face_shape(f.direction);
    let n = fs[a];
    let mut s = vec![0.0; n];
    for (v, &u) in f.face_velocity_m_s[a].iter().enumerate() {
        let q = [v % fs[0], (v / fs[0]) % fs[1], v / (fs[0] * fs[1])];
        s[q[a]] += u;
    }
    s
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let g = geom(&args[1]);
    let axis = match args[2].as_str() {
        "x" => Axis::X,
        "y" => Axis::Y,
        _ => Axis::Z,
    };
    let boundary = if args[3] == "io" { BoundaryKind::InletOutlet } else { BoundaryKind::Periodic };
    let residual: f64 = args.get(4).map(|s| s.parse().unwrap()).unwrap_or(1e-6);
    let reservoir: usize = args.get(5).map(|s| s.parse().unwrap()).unwrap_or(4 * std::env::var("SCALE").ok().map(|s| s.parse::<usize>().unwrap()).unwrap_or(1));
    let mut periodic = [true; 3];
    periodic[axis.index()] = boundary == BoundaryKind::Periodic;
    let fluid = calsim::pore::connected_fluid(&g, axis, periodic);
    let req = FlowRequest {
        grid: &g,
        fluid: &fluid,
        direction: axis,
        boundary,
        reservoir_voxels: reservoir,
        viscosity_pa_s: 3.2e-3,
        density_kg_m3: 1300.0,
        reynolds: 1e-3,
        workdir: Some(std::path::PathBuf::from(format!("/tmp/fp_probe_{}", std::process::id()))),
        log_dir: None,
        threads: std::env::var("THREADS").ok().map(|s| s.parse().unwrap()).unwrap_or(1),
    };
    let urf: f64 = std::env::var("URF").ok().map(|s| s.parse().unwrap()).unwrap_or(0.9);
    let of = OpenFoamSolver { residual, u_relaxation: urf, max_iterations: 200_000, ..OpenFoamSolver::default() };
    let edge: f64 = std::env::var("EDGE").ok().map(|s| s.parse().unwrap()).unwrap_or(1.0);
    let nat = NativeStokes::new(calsim::flow::StokesParams { edge_wall_coefficient: edge, ..Default::default() });
    let mut res = Vec::new();
    let mut solvers: Vec<&dyn FlowSolver> = vec![&nat, &of];
    if let Ok(v) = std::env::var("KOF") { solvers[1] = &nat; println!("(skip OF, reference K_of={v})"); }
    for s in solvers {
        let (f, info) = s.solve(&req).unwrap();
        let k = darcy(&f);
        let t = streamline_tortuosity(&f, &TracerParams::default());
        println!(
            "{}: K={:.6e} Us={:.6e} tau={:.5} iters={} conv={} res={:e} boundary={:?}",
            info.solver, k, f.superficial_velocity_m_s(), t.mean, info.iterations, info.converged, info.final_residual, f.boundary
        );
        res.push((f, k));
    }
    let a = axis.index();
    let (pn, po) = (layer_p(&res[0].0, a), layer_p(&res[1].0, a));
    let (qn, qo) = (layer_flux(&res[0].0, a), layer_flux(&res[1].0, a));
    println!("layer  p_native  p_openfoam  ratio  | flux_native flux_of");
    for l in 0..pn.len() {
        println!("{l:3} {:12.5e} {:12.5e} {:8.4} | {:12.5e} {:12.5e}", pn[l], po[l], po[l] / pn[l], qn[l], qo[l]);
    }
    println!("K native/openfoam - 1 = {:+.3} %", (res[0].1 / res[1].1 - 1.0) * 100.0);
}
