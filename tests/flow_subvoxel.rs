//! Sub-voxel no-slip walls of the native Stokes solver (`calsim::flow::subvoxel`): accuracy
//! against Zick & Homsy (1982) on the same voxel count as the staircase walls, no change where
//! walls are voxel-aligned, determinism, cost. The N = 48/64 table and the θ lower-bound scan
//! of docs/validation.md ("Sub-voxel walls") come from the `#[ignore]`d tests here.

use calsim::flow::{darcy_permeability, NativeStokes, SolidSurfaces, StokesParams};
use calsim::model::{Axis, BoundaryKind, FlowSolveInfo, FlowSolver, VoxelGrid};
use std::f64::consts::FRAC_PI_6;

mod common;
use common::flow::{cpu_seconds, request, sc_array, zick_homsy_drag};

struct ZhRun {
    k_drag: f64,
    info: FlowSolveInfo,
    cpu_s: f64,
}

/// The Zick & Homsy cell and its sphere (centre, radius) in m.
fn sc_array_sphere(n: usize, c: f64, h: f64) -> (VoxelGrid, ([f64; 3], f64)) {
    let (g, a) = sc_array(n, c, h);
    (g, ([0.5 * n as f64 * h; 3], a))
}

/// Zick & Homsy dimensionless drag K = 2a²/(9 c k) along x, staircase or sub-voxel walls.
fn zick_homsy(n: usize, c: f64, subvoxel: bool, params: StokesParams, threads: usize) -> ZhRun {
    let (g, sphere) = sc_array_sphere(n, c, 1e-6);
    let mut solver = NativeStokes::new(params);
    if subvoxel {
        solver = solver.with_surfaces(SolidSurfaces::from_spheres(&g, &[sphere], [true; 3]));
    }
    let (k_drag, info, cpu_s) = zick_homsy_drag(&solver, &g, sphere.1, c, threads);
    ZhRun {
        k_drag,
        info,
        cpu_s,
    }
}

/// The comma-separated numbers of the environment variable `var`, or of `default`.
fn env_list(var: &str, default: &str) -> Vec<f64> {
    std::env::var(var)
        .unwrap_or_else(|_| default.into())
        .split(',')
        .map(|s| s.trim().parse().unwrap())
        .collect()
}

const ZH: [(f64, f64); 2] = [(0.216, 7.442), (FRAC_PI_6, 42.1)];

fn fallback(info: &FlowSolveInfo) -> String {
    let setup = format!(
        "setup {:.2} s; ",
        info.extra["setup_s"].as_f64().unwrap_or(f64::NAN)
    );
    setup
        + &match info.extra.get("subvoxel") {
        Some(v) => format!(
            "walls {} clamped {} closed-near {} missed {} inside {} closed {} isolated {} mean θ {:.3}",
            v["walls"],
            v["clamped"],
            v["closed_near"],
            v["missed"],
            v["inside"],
            v["closed"],
            v["isolated"],
            v["mean_theta"].as_f64().unwrap_or(f64::NAN)
        ),
        None => "staircase".into(),
    }
}

/// Sub-voxel walls on the Zick & Homsy arrays at N = 16: within 2 % of the published K for
/// both concentrations (measured +1.07 % and −1.00 %), where the staircase walls are at
/// +3.32 % / +2.00 % and need N = 32 for 3 %; at N = 8 closer than the staircase.
#[test]
fn zick_homsy_subvoxel_beats_staircase_at_n8_n16() {
    for (c, k_ref) in ZH {
        for n in [8, 16] {
            let st = zick_homsy(n, c, false, StokesParams::default(), 2);
            let sv = zick_homsy(n, c, true, StokesParams::default(), 2);
            let e_st = (st.k_drag - k_ref) / k_ref;
            let e_sv = (sv.k_drag - k_ref) / k_ref;
            eprintln!(
                "ZH c={c:.4} N={n}: staircase K={:.4} ({:+.2} %, {} it) | sub-voxel K={:.4} ({:+.2} %, {} it; {})",
                st.k_drag,
                e_st * 100.0,
                st.info.iterations,
                sv.k_drag,
                e_sv * 100.0,
                sv.info.iterations,
                fallback(&sv.info)
            );
            assert!(st.info.converged && sv.info.converged);
            if n == 16 {
                assert!(e_sv.abs() < 0.02, "c={c} N={n}: sub-voxel error {e_sv}");
            }
            assert!(
                e_sv.abs() < e_st.abs(),
                "c={c} N={n}: sub-voxel {e_sv} vs staircase {e_st}"
            );
        }
    }
}

/// Sub-voxel walls, the default, on the Zick & Homsy arrays from N = 32 to 64: within the 1 %
/// goal for both concentrations (docs/validation.md, "staircase vs sub-voxel": +0.81 … +0.61 %
/// and +0.13 … +0.38 % measured).
#[test]
fn zick_homsy_subvoxel_within_one_percent_from_n32() {
    for (c, k_ref) in ZH {
        for n in [32, 48, 64] {
            let sv = zick_homsy(n, c, true, StokesParams::default(), 2);
            let err = (sv.k_drag - k_ref) / k_ref;
            eprintln!(
                "ZH c={c:.4} N={n}: sub-voxel K={:.4} ({:+.2} %, {} it)",
                sv.k_drag,
                err * 100.0,
                sv.info.iterations
            );
            assert!(sv.info.converged, "c={c} N={n}");
            assert!(err.abs() < 0.01, "c={c} N={n}: sub-voxel error {err}");
        }
    }
}

/// The convergence table of docs/validation.md, staircase vs sub-voxel, N = 8…64, and the
/// scan of the θ lower bound (`CALSIM_SV_MIN=0.01,0.05,0.1,0.25`, default 0.1;
/// `CALSIM_SV_N=8,16,32,48,64`).
#[test]
#[ignore]
fn zick_homsy_subvoxel_convergence_table() {
    let ns = env_list("CALSIM_SV_N", "8,16,32,48,64");
    let mins = env_list("CALSIM_SV_MIN", "0.1");
    println!("| c | N | walls | θ_min | K | error | MINRES it | CPU s | wall terms |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for (c, k_ref) in ZH {
        for &n in &ns {
            let n = n as usize;
            let st = zick_homsy(n, c, false, StokesParams::default(), 2);
            println!(
                "| {c:.4} | {n} | staircase | | {:.4} | {:+.2} % | {} | {:.2} | |",
                st.k_drag,
                (st.k_drag - k_ref) / k_ref * 100.0,
                st.info.iterations,
                st.cpu_s
            );
            for &m in &mins {
                let p = StokesParams {
                    subvoxel_min_fraction: m,
                    ..StokesParams::default()
                };
                let sv = zick_homsy(n, c, true, p, 2);
                println!(
                    "| {c:.4} | {n} | sub-voxel | {m} | {:.4} | {:+.2} % | {} | {:.2} | {} |",
                    sv.k_drag,
                    (sv.k_drag - k_ref) / k_ref * 100.0,
                    sv.info.iterations,
                    sv.cpu_s,
                    fallback(&sv.info)
                );
            }
        }
    }
}

/// A channel along x between the two calender plates of an empty packing, on the grid with
/// one plate layer at each end (as `calsim run` solves flow along the bed): `w` bed voxels,
/// the top plate at `top_z` voxels above the bottom one.
fn plate_channel(w: usize, top_z: f64) -> (VoxelGrid, calsim::model::Packing) {
    let h = 1e-6;
    let packing = calsim::model::Packing::of_spheres(
        "test",
        [4.0 * h, 4.0 * h, 2.0 * w as f64 * h],
        top_z * h,
        vec![],
    );
    let bed = calsim::pore::voxelise(&packing, h).unwrap();
    assert_eq!(bed.shape, [4, 4, w]);
    (calsim::pore::plates::with_plate_walls(&bed).grid, packing)
}

fn channel_solve(g: &VoxelGrid, surfaces: Option<SolidSurfaces>) -> calsim::model::FlowField {
    let fluid: Vec<bool> = g.solid.iter().map(|s| !s).collect();
    let mut solver = NativeStokes::default();
    if let Some(s) = surfaces {
        solver = solver.with_surfaces(s);
    }
    let (field, info) = solver
        .solve(&request(g, &fluid, Axis::X, BoundaryKind::Periodic, 2))
        .unwrap();
    assert!(info.converged);
    field
}

/// Walls on voxel faces (θ = ½ exactly): sub-voxel walls give the staircase field bit for bit.
#[test]
fn voxel_aligned_plates_change_nothing() {
    let (g, packing) = plate_channel(8, 8.0);
    let st = channel_solve(&g, None);
    let sv = channel_solve(&g, Some(SolidSurfaces::from_packing(&packing, &g, true)));
    assert_eq!(st.face_velocity_m_s, sv.face_velocity_m_s);
    assert_eq!(st.pressure_pa, sv.pressure_pa);
}

/// Plates off the voxel faces: plane Poiseuille with the true gap g, superficial permeability
/// k = g³/(12 (w + 2) h) over the padded cross-section. The staircase sees the voxel gap w
/// whatever g is; sub-voxel walls follow g: within 3 % at w = 8 (measured +2.55 % against
/// +15.65 % staircase) and 1 % at w = 16 (+0.43 %, +0.75 %), at least 4× closer than the
/// staircase. (A top plate above the voxel bed, g > w, cannot be followed: the grid has no
/// fluid cells there, and the surfaces then put it on the bed top, i.e. the staircase.)
#[test]
fn off_grid_plates_follow_the_true_gap() {
    let h = 1e-6;
    for (w, top) in [(8usize, 7.7), (16, 15.6), (16, 15.85)] {
        let (g, packing) = plate_channel(w, top);
        let exact = top.powi(3) / (12.0 * (w + 2) as f64) * h * h;
        let k_st = darcy_permeability(&channel_solve(&g, None));
        let k_sv = darcy_permeability(&channel_solve(
            &g,
            Some(SolidSurfaces::from_packing(&packing, &g, true)),
        ));
        let (e_st, e_sv) = (k_st / exact - 1.0, k_sv / exact - 1.0);
        eprintln!(
            "plates w={w} gap {top}: staircase {:+.2} %, sub-voxel {:+.2} %",
            e_st * 100.0,
            e_sv * 100.0
        );
        let tol = if w == 8 { 0.03 } else { 0.01 };
        assert!(e_sv.abs() < tol, "w={w} gap {top}: {e_sv}");
        assert!(
            e_sv.abs() < 0.25 * e_st.abs(),
            "w={w} gap {top}: {e_sv} vs {e_st}"
        );
    }
}

/// Random overlapping spheres (periodic x, y), voxelised by the voxel-centre rule.
fn random_spheres(n: usize, count: usize, r: f64, seed: u64) -> (VoxelGrid, Vec<([f64; 3], f64)>) {
    let h = 1e-6;
    let mut state = seed;
    let mut rnd = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let spheres: Vec<([f64; 3], f64)> = (0..count)
        .map(|_| {
            (
                [
                    rnd() * n as f64 * h,
                    rnd() * n as f64 * h,
                    rnd() * n as f64 * h,
                ],
                r * h,
            )
        })
        .collect();
    let mut g = VoxelGrid::new_pore([n, n, n], h);
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let p = [i, j, k].map(|v| (v as f64 + 0.5) * h);
                let solid = spheres.iter().any(|(c, rr)| {
                    let d2: f64 = (0..3)
                        .map(|a| {
                            let mut d = (p[a] - c[a]).abs();
                            if a < 2 {
                                d = d.min(n as f64 * h - d);
                            }
                            d * d
                        })
                        .sum();
                    d2 <= rr * rr
                });
                let idx = g.index(i, j, k);
                g.solid[idx] = solid;
            }
        }
    }
    (g, spheres)
}

/// Sub-voxel walls keep the solver bit-identical for 1 and 2 threads (periodic along x and
/// inlet-outlet along z, where the reservoirs shift the sample and the spheres are cut at
/// its ends), converge in at most 20 % more MINRES iterations than the staircase, and report
/// their wall counts.
#[test]
fn random_packing_bit_identical_threads_and_iterations() {
    let (g, spheres) = random_spheres(24, 14, 4.0, 7);
    let surfaces = SolidSurfaces::from_spheres(&g, &spheres, [true, true, false]);
    for (axis, bc) in [
        (Axis::X, BoundaryKind::Periodic),
        (Axis::Z, BoundaryKind::InletOutlet),
    ] {
        let fluid = calsim::pore::connected_fluid(
            &g,
            axis,
            calsim::metrics::transport::solve_periodicity(axis, bc),
        );
        let st = NativeStokes::default();
        let sv = NativeStokes::default().with_surfaces(surfaces.clone());
        let (f_st, i_st) = st.solve(&request(&g, &fluid, axis, bc, 2)).unwrap();
        let (f1, i1) = sv.solve(&request(&g, &fluid, axis, bc, 1)).unwrap();
        let (f2, i2) = sv.solve(&request(&g, &fluid, axis, bc, 2)).unwrap();
        assert!(i_st.converged && i1.converged && i2.converged);
        assert_eq!(f1.face_velocity_m_s, f2.face_velocity_m_s, "{axis}");
        assert_eq!(f1.pressure_pa, f2.pressure_pa, "{axis}");
        assert_eq!(i1.iterations, i2.iterations);
        let counts = &i1.extra["subvoxel"];
        let (k_st, k_sv) = (darcy_permeability(&f_st), darcy_permeability(&f1));
        eprintln!(
            "{axis} {bc:?}: k staircase {k_st:.4e} sub-voxel {k_sv:.4e} ({:+.2} %), iterations {} / {}; {counts}",
            (k_sv / k_st - 1.0) * 100.0,
            i_st.iterations,
            i1.iterations
        );
        assert!(counts["walls"].as_u64().unwrap() > 0);
        assert!(
            i1.iterations as f64 <= 1.2 * i_st.iterations as f64 + 5.0,
            "{} vs {}",
            i1.iterations,
            i_st.iterations
        );
        assert!((k_sv / k_st - 1.0).abs() > 1e-3, "the walls had no effect");
    }
}

/// Surfaces of another grid are a usage error, not a panic.
#[test]
fn surfaces_of_another_grid_are_rejected() {
    let (g, sphere) = sc_array_sphere(8, 0.216, 1e-6);
    let other = VoxelGrid::new_pore([8, 8, 9], 1e-6);
    let fluid: Vec<bool> = g.solid.iter().map(|s| !s).collect();
    let solver = NativeStokes::default().with_surfaces(SolidSurfaces::from_spheres(
        &other,
        &[sphere],
        [true; 3],
    ));
    let err = solver
        .solve(&request(&g, &fluid, Axis::X, BoundaryKind::Periodic, 1))
        .unwrap_err();
    assert!(err.to_string().contains("sub-voxel surfaces"), "{err}");
}

/// One direction of a packing at one voxel size, solved as `calsim run` does (plate layers
/// for x, y; inlet-outlet or periodic per the case), staircase or sub-voxel:
/// (k over the bed cross-section, MINRES iterations, CPU s of the solve, wall counts).
fn packing_direction(
    packing: &calsim::model::Packing,
    flow: &calsim::case::Flow,
    voxel_m: f64,
    axis: Axis,
    subvoxel: bool,
    min_theta: f64,
) -> (f64, usize, f64, String) {
    let bed = calsim::pore::voxelise(packing, voxel_m).unwrap();
    let (grid, area) = if axis == Axis::Z {
        (bed, 1.0)
    } else {
        let w = calsim::pore::plates::with_plate_walls(&bed);
        (w.grid, w.area_factor)
    };
    let bc = if axis == Axis::Z {
        flow.boundary_z
    } else {
        flow.boundary_xy
    };
    let fluid = calsim::pore::connected_fluid(
        &grid,
        axis,
        calsim::metrics::transport::solve_periodicity(axis, bc),
    );
    let params = StokesParams {
        subvoxel_min_fraction: min_theta,
        subvoxel_close_covered_faces: std::env::var("CALSIM_SV_CLOSE").is_ok(),
        ..StokesParams::default()
    };
    let mut solver = NativeStokes::new(params);
    if subvoxel {
        solver = solver.with_surfaces(SolidSurfaces::from_packing(packing, &grid, axis != Axis::Z));
    }
    let mut req = request(&grid, &fluid, axis, bc, 2);
    req.reservoir_voxels = flow.reservoir_voxels;
    let cpu0 = cpu_seconds();
    let (field, info) = solver.solve(&req).unwrap();
    let cpu = cpu_seconds() - cpu0;
    assert!(info.converged, "{axis} {voxel_m}");
    (
        darcy_permeability(&field) * area,
        info.iterations,
        cpu,
        fallback(&info),
    )
}

/// The demo packing study of docs/validation.md: `CALSIM_SV_DEMO=<run dir of calsim demo>`
/// (e.g. `calsim demo -o D` → `D/run`), `CALSIM_SV_DEGREES=0,30`,
/// `CALSIM_SV_SIZES=1,0.5` (µm; the last is the reference), `CALSIM_SV_MIN=0.1`,
/// `CALSIM_SV_AXES=x,y,z`; `CALSIM_SV_CLOSE=1` closes the faces covered by a particle,
/// `CALSIM_SV_FINE_SUBVOXEL=1` also solves the finest size with sub-voxel walls.
#[test]
#[ignore]
fn demo_packing_staircase_vs_subvoxel() {
    let Ok(dir) = std::env::var("CALSIM_SV_DEMO") else {
        eprintln!("set CALSIM_SV_DEMO to a demo run directory");
        return;
    };
    let dir = std::path::PathBuf::from(dir);
    let case = calsim::case::load::load_case(&dir.join("case.resolved.toml"))
        .unwrap()
        .case;
    let degrees = env_list("CALSIM_SV_DEGREES", "0,30");
    let sizes = env_list("CALSIM_SV_SIZES", "1,0.5");
    let min_theta = env_list("CALSIM_SV_MIN", "0.1")[0];
    let axes: Vec<Axis> = std::env::var("CALSIM_SV_AXES")
        .unwrap_or_else(|_| "x,y,z".into())
        .split(',')
        .map(|s| match s.trim() {
            "x" => Axis::X,
            "y" => Axis::Y,
            _ => Axis::Z,
        })
        .collect();
    println!("| degree | axis | voxel µm | walls | k (m²) | vs finest staircase | MINRES it | CPU s | wall terms |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for deg in degrees {
        let name = calsim::workflow::format_degree(deg);
        let text = std::fs::read_to_string(dir.join(format!("dem/packing-{name}.json"))).unwrap();
        let packing: calsim::model::Packing = serde_json::from_str(&text).unwrap();
        for &axis in &axes {
            let mut rows = Vec::new();
            for (si, &s) in sizes.iter().enumerate() {
                let last = si + 1 == sizes.len();
                for sv in [false, true] {
                    if last && sv && std::env::var("CALSIM_SV_FINE_SUBVOXEL").is_err() {
                        continue;
                    }
                    let r = packing_direction(&packing, &case.flow, s * 1e-6, axis, sv, min_theta);
                    rows.push((s, sv, r));
                }
            }
            let reference = rows
                .iter()
                .rev()
                .find(|(_, sv, _)| !sv)
                .map(|(_, _, r)| r.0)
                .unwrap();
            for (s, sv, (k, it, cpu, counts)) in rows {
                println!(
                    "| {name} | {axis} | {s} | {} | {k:.4e} | {:+.2} % | {it} | {cpu:.2} | {counts} |",
                    if sv { "sub-voxel" } else { "staircase" },
                    (k / reference - 1.0) * 100.0
                );
            }
        }
    }
}

/// `calsim init` writes the `subvoxel` key (on by default); `calsim run` with `[flow] subvoxel = true` solves
/// the native flow stage with the packing's surfaces (recorded in transport.json), and
/// differs from the staircase run on the same voxels.
#[test]
fn calsim_run_honours_flow_subvoxel() {
    let tmp = tempfile::tempdir().unwrap();
    let init = common::calsim(&["init", "c"], tmp.path());
    assert!(init.status.success(), "{}", common::text(&init));
    let template = std::fs::read_to_string(tmp.path().join("c/case.toml")).unwrap();
    assert!(template.contains("\nsubvoxel = true\n"), "{template}");
    let case = |sub: bool| {
        format!(
            "schema = 1\nname = \"tiny\"\nseed = 3\n\n[particles]\nshape = \"sphere\"\n\
             diameter_um = 8.0\ncount = 12\n\n[box]\nside_um = 20.0\n\n[calendering]\n\
             degrees_pct = [0]\n\n[pore]\nvoxel_size_um = 1.0\n\n[flow]\n\
             directions = [\"x\", \"z\"]\nsubvoxel = {sub}\n\n[cell]\nengine = \"none\"\n"
        )
    };
    let mut k = Vec::new();
    for sub in [false, true] {
        let d = tmp.path().join(format!("sub-{sub}"));
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(d.join("case.toml"), case(sub)).unwrap();
        let prep = common::calsim(&["prepare", "case.toml", "-o", "run"], &d);
        assert!(prep.status.success(), "{}", common::text(&prep));
        let out = common::calsim(&["run", "run", "--quiet"], &d);
        assert!(out.status.success(), "{}", common::text(&out));
        for axis in ["x", "z"] {
            let p = d.join("run/flow/0").join(axis).join("transport.json");
            let t: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
            let walls = t["solver_walls"].as_str().unwrap().to_string();
            assert_eq!(walls.starts_with("sub-voxel"), sub, "{axis}: {walls}");
            if sub {
                assert!(t["solver_subvoxel"]["walls"].as_u64().unwrap() > 0);
            }
            k.push(t["permeability_m2"].as_f64().unwrap());
        }
    }
    eprintln!(
        "k staircase x, z = {:.4e}, {:.4e}; sub-voxel {:.4e}, {:.4e}",
        k[0], k[1], k[2], k[3]
    );
    assert!((k[2] / k[0] - 1.0).abs() > 1e-3 && (k[3] / k[1] - 1.0).abs() > 1e-3);
}
