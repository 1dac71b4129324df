//! The committed small run directory `tests/data/rundir-small`, and its generator.
//!
//! The fixture is *synthetic*: a hand-built finished run (3 nine-sphere
//! ellipsoids, degrees 0/10/20/30, an 8×8×nz voxel mask per degree, transport
//! results per direction, two small flow fields) in the run-directory layout
//! the workflow writes, serialised from the real model types. Its numbers are
//! plausible but not physics results; they exist to test the reporting end
//! (collect, plots, VTK, archives) without running a solver. Degree 30 is
//! deliberately unfinished: flow y failed (failure.json), flow z never ran.
//!
//! `CALSIM_REGEN_FIXTURE=1 cargo test --test report_fixture` rewrites it; the
//! test otherwise checks that the committed files are exactly what the
//! generator produces from the current model types (so a change to a shared
//! type that breaks the fixture's schema is caught here).

use calsim::model::{
    Axis, Body, BulkRegion, BulkTransport, CathodeUsed, CellResult, ClumpLayout,
    DirectionTransport, FlowBoundary, FlowField, Packing, PoreSummary, Sphere,
};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

const DEGREES: [f64; 4] = [0.0, 10.0, 20.0, 30.0];
const BOX_XY: f64 = 20e-6;
const H0: f64 = 20e-6;
const VOXEL: f64 = 2.5e-6;

fn fixture_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/rundir-small")
}

fn write(root: &Path, rel: &str, bytes: &[u8]) {
    let p = root.join(rel);
    std::fs::create_dir_all(p.parent().unwrap()).unwrap();
    std::fs::write(p, bytes).unwrap();
}

fn json<T: serde::Serialize>(v: &T) -> Vec<u8> {
    let mut s = serde_json::to_vec_pretty(v).unwrap();
    s.push(b'\n');
    s
}

fn manifest(stage: &str, item: &str, engine: &str, wall_s: f64) -> serde_json::Value {
    serde_json::json!({
        "stage": stage, "item": item, "engine": engine,
        "engine_version": format!("calsim {}", "0.1.0"),
        "calsim_version": "0.1.0",
        "inputs": { "case.resolved.toml": "fixture" },
        "command": format!("calsim run (fixture) {stage} {item}"),
        "wall_s": wall_s, "finished_utc": "2026-12-14T12:00:00Z", "status": "done"
    })
}

fn label(d: f64) -> String {
    format!("{d}")
}

/// The packing at degree `d`: bodies squeezed vertically and tilted towards the plane.
fn packing(d: f64, layout: &ClumpLayout) -> Packing {
    let h = H0 * (1.0 - d / 100.0);
    let centres = [[5e-6, 5e-6, 0.3], [15e-6, 12e-6, 0.55], [8e-6, 15e-6, 0.8]];
    let tilt0 = [40f64, 25.0, 55.0];
    let mut spheres = Vec::new();
    let mut bodies = Vec::new();
    for (b, (c, t0)) in centres.iter().zip(tilt0).enumerate() {
        let theta = (t0 * (1.0 - d / 60.0)).to_radians();
        let centre = [c[0], c[1], c[2] * h];
        // Rotation about y by −θ lifts the body-x axis by θ above the plane.
        let q = [(theta / 2.0).cos(), 0.0, -(theta / 2.0).sin(), 0.0];
        let body = Body {
            id: 1000 + b as u64,
            centre_m: centre,
            quaternion: q,
            velocity_m_s: [0.0, 0.0, -0.01 * d / 30.0],
            angular_velocity_rad_s: [0.0; 3],
            semi_axes_m: layout.semi_axes_m,
        };
        let axis = body.long_axis();
        for (k, s) in layout.spheres.iter().enumerate() {
            let x = s.offset_m[0];
            let mut p = [
                centre[0] + axis[0] * x,
                centre[1] + axis[1] * x,
                centre[2] + axis[2] * x,
            ];
            p[0] = p[0].rem_euclid(BOX_XY);
            p[1] = p[1].rem_euclid(BOX_XY);
            spheres.push(Sphere {
                id: (9 * b + k + 1) as u64,
                body: Some(b),
                radius_m: s.radius_m,
                position_m: p,
                velocity_m_s: body.velocity_m_s,
            });
        }
        bodies.push(body);
    }
    // Synthetic compaction curve: pressure rising with the degree.
    let pressure = 2.0e5 * ((d / 10.0).exp() - 1.0) + 1.0e3;
    Packing {
        degree_pct: d,
        engine: "native".into(),
        box_m: [BOX_XY, BOX_XY, 2.0 * H0],
        bottom_z_m: 0.0,
        top_z_m: h,
        time_s: 1e-4 + d * 1e-5,
        top_force_n: pressure * BOX_XY * BOX_XY,
        top_pressure_pa: pressure,
        bonds_intact: Some(40 - (d as u64) / 5),
        bonds_broken: Some((d as u64) / 5),
        spheres,
        bodies,
    }
}

/// Voxel-centre-in-sphere mask, x fastest; shape [8, 8, nz].
fn mask(p: &Packing) -> ([usize; 3], Vec<bool>) {
    let nz = ((p.bed_height_m() / VOXEL).round() as usize).max(1);
    let shape = [8, 8, nz];
    let mut solid = vec![false; 8 * 8 * nz];
    for k in 0..nz {
        for j in 0..8 {
            for i in 0..8 {
                let c = [
                    (i as f64 + 0.5) * VOXEL,
                    (j as f64 + 0.5) * VOXEL,
                    (k as f64 + 0.5) * VOXEL,
                ];
                solid[i + 8 * (j + 8 * k)] = p.spheres.iter().any(|s| {
                    // Periodic in x and y.
                    let mut d2 = 0.0;
                    for (a, (ca, pa)) in c.iter().zip(&s.position_m).enumerate() {
                        let mut d = ca - pa;
                        if a < 2 {
                            d -= BOX_XY * (d / BOX_XY).round();
                        }
                        d2 += d * d;
                    }
                    d2 <= s.radius_m * s.radius_m
                });
            }
        }
    }
    (shape, solid)
}

fn transport(eps: f64, axis: Axis, d: f64) -> DirectionTransport {
    let aniso = match axis {
        Axis::X => 1.0,
        Axis::Y => 0.95,
        Axis::Z => 0.7,
    };
    let mut extra = BTreeMap::new();
    extra.insert("boundary".to_string(), serde_json::json!("periodic"));
    DirectionTransport {
        connected_porosity: eps * 0.98,
        // Kozeny–Carman-like scaling, synthetic.
        permeability_m2: aniso * 2.0e-13 * eps.powi(3) / (1.0 - eps).powi(2),
        tortuosity_streamline: Some(1.0 + (0.12 + 0.002 * d) / aniso),
        tortuosity_hydraulic: Some(1.0 + (0.125 + 0.002 * d) / aniso),
        tortuosity_factor: Some((1.0 + (0.12 + 0.002 * d) / aniso).powi(2) * 1.1),
        solver: "native".into(),
        cells: 512,
        iterations: 180 + d as usize,
        converged: true,
        wall_s: 0.05,
        // The bulk region's numbers: a little less permeable and more tortuous than the
        // confined ones (synthetic).
        bulk: Some(BulkTransport {
            z_layers: [1, 5],
            z_lo_m: VOXEL,
            z_hi_m: 5.0 * VOXEL,
            thickness_diameters: 1.6,
            porosity: eps * 0.97,
            connected_porosity: Some(eps * 0.95),
            permeability_m2: Some(0.8 * aniso * 2.0e-13 * eps.powi(3) / (1.0 - eps).powi(2)),
            tortuosity_streamline: Some(1.02 + (0.12 + 0.002 * d) / aniso),
            tortuosity_hydraulic: Some(1.02 + (0.125 + 0.002 * d) / aniso),
            tortuosity_factor: Some((1.02 + (0.12 + 0.002 * d) / aniso).powi(2) * 1.1),
            permeability_coarse_m2: Some(0.9 * aniso * 2.0e-13 * eps.powi(3) / (1.0 - eps).powi(2)),
            coarse_voxel_size_m: Some(2.0 * VOXEL),
            permeability_extrapolated_m2: Some(
                0.7 * aniso * 2.0e-13 * eps.powi(3) / (1.0 - eps).powi(2),
            ),
            convergence_order: Some(1.0),
            permeability_rel_error: Some(1.0 / 7.0),
            resolved: Some(false),
            notes: vec![],
        }),
        extra,
    }
}

fn field(shape: [usize; 3], solid: &[bool], dir: Axis) -> FlowField {
    let fluid: Vec<bool> = solid.iter().map(|s| !s).collect();
    let cell = |i: usize, j: usize, k: usize| i + shape[0] * (j + shape[1] * k);
    let mut faces: [Vec<f64>; 3] = Default::default();
    for a in Axis::ALL {
        let mut s = shape;
        s[a.index()] += 1;
        let mut v = vec![0.0; s[0] * s[1] * s[2]];
        for k in 0..s[2] {
            for j in 0..s[1] {
                for i in 0..s[0] {
                    // A face is open when the cells on both sides are fluid (periodic wrap).
                    let mut lo = [i, j, k];
                    let hi = [
                        i.min(shape[0] - 1),
                        j.min(shape[1] - 1),
                        k.min(shape[2] - 1),
                    ];
                    lo[a.index()] = (lo[a.index()] + shape[a.index()] - 1) % shape[a.index()];
                    let lo = [
                        lo[0].min(shape[0] - 1),
                        lo[1].min(shape[1] - 1),
                        lo[2].min(shape[2] - 1),
                    ];
                    let open = fluid[cell(lo[0], lo[1], lo[2])] && fluid[cell(hi[0], hi[1], hi[2])];
                    if open {
                        let idx = i + s[0] * (j + s[1] * k);
                        v[idx] = if a == dir {
                            1e-4 * (1.0 + 0.1 * ((i + 2 * j + 3 * k) % 5) as f64)
                        } else {
                            1e-5 * (((i + j + k) % 3) as f64 - 1.0)
                        };
                    }
                }
            }
        }
        faces[a.index()] = v;
    }
    let pressure = (0..fluid.len())
        .map(|n| {
            let c = [
                n % shape[0],
                (n / shape[0]) % shape[1],
                n / (shape[0] * shape[1]),
            ];
            if fluid[n] {
                -1.0e3 * c[dir.index()] as f64
            } else {
                0.0
            }
        })
        .collect();
    FlowField {
        direction: dir,
        shape,
        voxel_size_m: VOXEL,
        viscosity_pa_s: 1e-3,
        periodic: [true, true, true],
        fluid,
        face_velocity_m_s: faces,
        pressure_pa: pressure,
        boundary: FlowBoundary::Periodic {
            pressure_gradient_pa_m: 4.0e8,
        },
    }
}

fn npy_u8(shape: [usize; 3], solid: &[bool], path: &Path) {
    let mut a = ndarray::Array3::<u8>::zeros((shape[0], shape[1], shape[2]));
    for ((i, j, k), v) in a.indexed_iter_mut() {
        *v = u8::from(solid[i + shape[0] * (j + shape[1] * k)]);
    }
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    ndarray_npy::write_npy(path, &a).unwrap();
}

/// A synthetic discharge at degree `d` (capacity falling with compaction).
fn cell(d: f64, eps: f64, tau: f64) -> CellResult {
    let cap = 10.0 * (0.97 - 0.004 * d);
    let n = 5;
    let time_s: Vec<f64> = (0..n).map(|i| i as f64 * 300.0).collect();
    let discharged_ah: Vec<f64> = (0..n).map(|i| cap * i as f64 / (n - 1) as f64).collect();
    let voltage_v: Vec<f64> = (0..n)
        .map(|i| 3.4 - 0.2 * i as f64 / (n - 1) as f64 - 0.4 * (i == n - 1) as u8 as f64)
        .collect();
    let temperature_c: Vec<f64> = (0..n)
        .map(|i| 25.0 + (2.0 + 0.05 * d) * i as f64 / (n - 1) as f64)
        .collect();
    CellResult {
        degree_pct: d,
        engine: "native".into(),
        engine_version: "calsim 0.1.0".into(),
        model: "SPMe".into(),
        parameter_set: "synthetic".into(),
        current_a: 30.0,
        nominal_capacity_ah: 10.0,
        capacity_ah: cap,
        dod: cap / 10.0,
        energy_wh: cap * 3.25,
        t_mean_max_c: *temperature_c.last().unwrap(),
        t_max_c: *temperature_c.last().unwrap(),
        // A result from before the two-node model (no surface temperature):
        // the fixture's files stay as committed.
        t_surface_max_c: None,
        surface_temperature_c: Vec::new(),
        thermal: None,
        termination: "voltage cut-off".into(),
        time_s,
        discharged_ah,
        voltage_v,
        temperature_c,
        cathode: CathodeUsed {
            porosity: eps,
            tortuosity_electrolyte: tau,
            tortuosity_electrode: tau,
            thickness_m: 70e-6 * (1.0 - d / 100.0),
            active_fraction: 1.0 - eps - 0.05,
            particle_radius_m: 4e-6,
        },
        wall_s: 0.3,
        notes: vec!["synthetic fixture".into()],
    }
}

/// Write the whole fixture into `root`.
pub fn build_fixture(root: &Path) {
    let case = "# calsim_version = \"0.1.0\" (synthetic test fixture, see tests/report_fixture.rs)\n\
schema = 1\nname = \"rundir-small\"\nseed = 7\n\n[particles]\nshape = \"ellipsoid\"\ndiameter_um = 8.0\n\
aspect_ratio = 1.5\nspheres_per_particle = 9\ncount = 3\n\n[box]\nside_um = 20.0\n\n[calendering]\n\
degrees_pct = [0, 10, 20, 30]\nplate_speed_m_s = 0.1\n\n[pore]\nvoxel_size_um = 2.5\n\n[flow]\n\
directions = [\"x\", \"y\", \"z\"]\nviscosity_pa_s = 0.001\ndensity_kg_m3 = 1000.0\n";
    write(root, "case.resolved.toml", case.as_bytes());
    write(
        root,
        "plan.json",
        &json(&serde_json::json!({
            "stages": ["dem", "pore", "flow"],
            "degrees": ["0", "10", "20", "30"],
            "directions": ["x", "y", "z"]
        })),
    );
    let layout = ClumpLayout::ellipsoid(8e-6, 1.5, 9).unwrap();
    // Top-plate history: 31 samples to 30 % strain.
    let mut csv = String::from("time_s,strain,top_z_m,top_force_n,top_pressure_pa\n");
    for i in 0..=30 {
        let strain = i as f64 / 100.0;
        let p = 2.0e5 * ((strain * 10.0).exp() - 1.0) + 1.0e3;
        csv.push_str(&format!(
            "{},{},{},{},{}\n",
            1e-4 + i as f64 * 1e-5,
            strain,
            H0 * (1.0 - strain),
            p * BOX_XY * BOX_XY,
            p
        ));
    }
    write(root, "dem/pressure.csv", csv.as_bytes());
    write(
        root,
        "dem/dem.json",
        &json(&serde_json::json!({
            "engine": "native", "version": "calsim 0.1.0",
            "notes": ["synthetic fixture"],
            "bonds_broken": 6, "inertial_number_max": 2.0e-4,
            "clump_volume_error": layout.volume_error
        })),
    );
    for d in DEGREES {
        let l = label(d);
        let p = packing(d, &layout);
        write(root, &format!("dem/packing-{l}.json"), &json(&p));
        let (shape, solid) = mask(&p);
        let eps_voxel = solid.iter().filter(|s| !**s).count() as f64 / solid.len() as f64;
        let mut connected = BTreeMap::new();
        for a in ["x", "y", "z"] {
            connected.insert(a.to_string(), eps_voxel * 0.98);
        }
        let summary = PoreSummary {
            degree_pct: d,
            bed_height_m: p.bed_height_m(),
            porosity: eps_voxel + 0.004,
            porosity_voxel: eps_voxel,
            connected_porosity: connected,
            shape,
            voxel_size_m: VOXEL,
            porosity_method: "synthetic fixture".into(),
            bulk: Some(BulkRegion {
                z_layers: [1, shape[2] - 1],
                z_lo_m: VOXEL,
                z_hi_m: (shape[2] - 1) as f64 * VOXEL,
                diameter_m: 6e-6,
                thickness_diameters: (shape[2] - 2) as f64 * VOXEL / 6e-6,
                margin_diameters: 1.0,
                porosity: eps_voxel * 0.97,
                too_thin: None,
            }),
            porosity_profile: (0..shape[2])
                .map(|k| {
                    let plane = &solid[k * shape[0] * shape[1]..(k + 1) * shape[0] * shape[1]];
                    plane.iter().filter(|s| !**s).count() as f64 / plane.len() as f64
                })
                .collect(),
        };
        write(root, &format!("pore/{l}/pore.json"), &json(&summary));
        npy_u8(shape, &solid, &root.join(format!("pore/{l}/solid.npy")));
        write(
            root,
            &format!("pore/{l}/manifest.json"),
            &json(&manifest("pore", &l, "native", 0.2)),
        );
        if d <= 20.0 {
            let tau = transport(summary.porosity, Axis::Z, d)
                .tortuosity_streamline
                .unwrap();
            write(
                root,
                &format!("cell/{l}/cell.json"),
                &json(&cell(d, summary.porosity, tau)),
            );
            write(
                root,
                &format!("cell/{l}/manifest.json"),
                &json(&manifest("cell", &l, "native", 0.3)),
            );
        }
        for axis in Axis::ALL {
            let item = format!("{l}/{}", axis.name());
            if d == 30.0 && axis == Axis::Y {
                write(
                    root,
                    &format!("flow/{item}/failure.json"),
                    &json(&serde_json::json!({
                        "stage": "flow", "item": item,
                        "error": "native Stokes did not converge in 2000 iterations (synthetic)",
                        "log": "logs/flow-30-y.log"
                    })),
                );
                write(
                    root,
                    "logs/flow-30-y.log",
                    b"synthetic log: residual 3.2e-3 after 2000 iterations\n",
                );
                continue;
            }
            if d == 30.0 && axis == Axis::Z {
                continue;
            }
            let t = transport(summary.porosity, axis, d);
            write(root, &format!("flow/{item}/transport.json"), &json(&t));
            if d <= 10.0 && axis == Axis::X {
                write(
                    root,
                    &format!("flow/{item}/field.json"),
                    &json(&field(shape, &solid, axis)),
                );
            }
            write(
                root,
                &format!("flow/{item}/manifest.json"),
                &json(&manifest("flow", &item, "native", 0.05)),
            );
        }
    }
    write(
        root,
        "dem/manifest.json",
        &json(&manifest("dem", "", "native", 3.5)),
    );
}

fn files(root: &Path) -> Vec<PathBuf> {
    fn rec(dir: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                rec(&p, out)
            } else {
                out.push(p)
            }
        }
    }
    let mut out = Vec::new();
    if root.is_dir() {
        rec(root, &mut out);
    }
    let mut rel: Vec<PathBuf> = out
        .into_iter()
        .map(|p| p.strip_prefix(root).unwrap().to_path_buf())
        .collect();
    rel.sort();
    rel
}

#[test]
fn committed_fixture_matches_its_generator() {
    let dir = fixture_dir();
    if std::env::var("CALSIM_REGEN_FIXTURE").is_ok_and(|v| v == "1") {
        let _ = std::fs::remove_dir_all(&dir);
        build_fixture(&dir);
    }
    let t = tempfile::tempdir().unwrap();
    build_fixture(t.path());
    let want = files(t.path());
    let have = files(&dir);
    assert_eq!(
        have, want,
        "file list differs; regenerate with CALSIM_REGEN_FIXTURE=1"
    );
    for rel in want {
        let a = std::fs::read(t.path().join(&rel)).unwrap();
        let b = std::fs::read(dir.join(&rel)).unwrap();
        assert!(
            a == b,
            "{} differs from the generator; regenerate with CALSIM_REGEN_FIXTURE=1",
            rel.display()
        );
    }
}

#[test]
fn fixture_parses_as_the_model_types() {
    let dir = fixture_dir();
    let p: Packing =
        serde_json::from_slice(&std::fs::read(dir.join("dem/packing-10.json")).unwrap()).unwrap();
    assert_eq!(p.spheres.len(), 27);
    assert_eq!(p.bodies.len(), 3);
    // Tilt decreases with the degree, as built.
    let p30: Packing =
        serde_json::from_slice(&std::fs::read(dir.join("dem/packing-30.json")).unwrap()).unwrap();
    assert!(p30.mean_inclination_deg().unwrap() < p.mean_inclination_deg().unwrap());
    let f: FlowField =
        serde_json::from_slice(&std::fs::read(dir.join("flow/0/x/field.json")).unwrap()).unwrap();
    assert_eq!(f.shape, [8, 8, 8]);
    let s: PoreSummary =
        serde_json::from_slice(&std::fs::read(dir.join("pore/20/pore.json")).unwrap()).unwrap();
    assert!(s.porosity_voxel > 0.0 && s.porosity_voxel < 1.0);
}
