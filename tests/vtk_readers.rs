//! The VTK files `collect` writes, read back with vtkio and with VTK's own
//! Python readers (skipped with a printed reason when `python -c 'import vtk'`
//! fails; required under CALSIM_REQUIRE_EXTERNAL=1).

use calsim::model::{FlowField, Packing, PoreSummary};
use std::path::{Path, PathBuf};
use vtkio::model::{Attribute, DataSet, Piece};

mod common;
use common::{copy_dir, small_run};

/// Collect a copy of the fixture; returns (run dir, vtk dir).
fn collected(tmp: &Path) -> (PathBuf, PathBuf) {
    let run = tmp.join("run");
    copy_dir(&small_run(), &run);
    let info = calsim::report::collect(std::slice::from_ref(&run), None).unwrap();
    assert!(!info.vtk.is_empty());
    (run.clone(), run.join("results/vtk"))
}

fn names(attrs: &[Attribute]) -> Vec<String> {
    attrs.iter().map(|a| a.name().to_string()).collect()
}

fn f64s(attrs: &[Attribute], name: &str) -> Vec<f64> {
    let a = attrs.iter().find(|a| a.name() == name).unwrap();
    match a {
        Attribute::DataArray(d) => d.data.clone().cast_into::<f64>().unwrap(),
        _ => panic!("{name} is not a data array"),
    }
}

#[test]
fn vtkio_reads_particles_masks_and_fields() {
    let t = tempfile::tempdir().unwrap();
    let (run, vtk) = collected(t.path());

    // Particles: one point per sphere, the arrays, radii as in the packing.
    let p: Packing =
        serde_json::from_slice(&std::fs::read(run.join("dem/packing-10.json")).unwrap()).unwrap();
    let v = vtkio::Vtk::import(vtk.join("particles-10.vtp")).unwrap();
    let DataSet::PolyData { pieces, .. } = v.data else {
        panic!("not poly data")
    };
    let Piece::Inline(piece) = &pieces[0] else {
        panic!("not inline")
    };
    assert_eq!(piece.num_points(), p.spheres.len());
    assert_eq!(piece.num_verts(), p.spheres.len());
    assert_eq!(
        names(&piece.data.point),
        [
            "radius_m",
            "sphere_id",
            "body_id",
            "velocity_m_s",
            "orientation_wxyz",
            "long_axis"
        ]
    );
    let r = f64s(&piece.data.point, "radius_m");
    assert_eq!(r, p.spheres.iter().map(|s| s.radius_m).collect::<Vec<_>>());
    let axis = f64s(&piece.data.point, "long_axis");
    let want = p.bodies[p.spheres[0].body.unwrap()].long_axis();
    assert_eq!(&axis[..3], &want[..]);

    // Pore mask: solid fraction = 1 − voxel porosity.
    let s: PoreSummary =
        serde_json::from_slice(&std::fs::read(run.join("pore/20/pore.json")).unwrap()).unwrap();
    let v = vtkio::Vtk::import(vtk.join("pore-20.vti")).unwrap();
    let DataSet::ImageData {
        extent,
        spacing,
        pieces,
        ..
    } = v.data
    else {
        panic!("not image data")
    };
    assert_eq!(
        extent.into_dims(),
        [
            s.shape[0] as u32 + 1,
            s.shape[1] as u32 + 1,
            s.shape[2] as u32 + 1
        ]
    );
    assert!((spacing[0] as f64 - s.voxel_size_m).abs() < 1e-12);
    let Piece::Inline(piece) = &pieces[0] else {
        panic!()
    };
    let solid = f64s(&piece.data.cell, "solid");
    let frac = solid.iter().sum::<f64>() / solid.len() as f64;
    assert!(
        (frac - (1.0 - s.porosity_voxel)).abs() < 1e-12,
        "{frac} vs {}",
        s.porosity_voxel
    );

    // Flow field: cell-centred velocity = mean of the two MAC faces.
    let f: FlowField =
        serde_json::from_slice(&std::fs::read(run.join("flow/0/x/field.json")).unwrap()).unwrap();
    let v = vtkio::Vtk::import(vtk.join("flow-0-x.vti")).unwrap();
    let DataSet::ImageData { pieces, .. } = v.data else {
        panic!()
    };
    let Piece::Inline(piece) = &pieces[0] else {
        panic!()
    };
    assert_eq!(
        names(&piece.data.cell),
        ["fluid", "pressure_pa", "velocity_m_s"]
    );
    let u = f64s(&piece.data.cell, "velocity_m_s");
    let c = f.cell_index(3, 2, 1);
    assert_eq!(&u[3 * c..3 * c + 3], &f.cell_velocity(3, 2, 1)[..]);
    assert_eq!(f64s(&piece.data.cell, "pressure_pa"), f.pressure_pa);

    // The collection lists every data set with the degree as its time.
    let pvd = std::fs::read_to_string(vtk.join("rundir-small.pvd")).unwrap();
    for (deg, file) in [
        (0, "particles-0.vtp"),
        (10, "flow-10-x.vti"),
        (30, "pore-30.vti"),
    ] {
        assert!(pvd.contains(&format!("timestep=\"{deg}\"")));
        assert!(
            pvd.contains(&format!("file=\"{file}\"")),
            "{file} not in the .pvd"
        );
        assert!(vtk.join(file).is_file());
    }
}

const PY_CHECK: &str = r#"
import json, sys, os
import xml.etree.ElementTree as ET
import vtk
d = sys.argv[1]
out = {}
pvd = ET.parse(os.path.join(d, "rundir-small.pvd")).getroot()
for ds in pvd.iter("DataSet"):
    f = ds.get("file")
    r = vtk.vtkXMLPolyDataReader() if f.endswith(".vtp") else vtk.vtkXMLImageDataReader()
    r.SetFileName(os.path.join(d, f))
    r.Update()
    o = r.GetOutput()
    pd, cd = o.GetPointData(), o.GetCellData()
    info = {
        "time": float(ds.get("timestep")),
        "points": o.GetNumberOfPoints(),
        "cells": o.GetNumberOfCells(),
        "point_arrays": [pd.GetArrayName(i) for i in range(pd.GetNumberOfArrays())],
        "cell_arrays": [cd.GetArrayName(i) for i in range(cd.GetNumberOfArrays())],
    }
    if pd.GetArray("radius_m") is not None:
        info["radius_range"] = list(pd.GetArray("radius_m").GetRange())
    if cd.GetArray("solid") is not None:
        a = cd.GetArray("solid")
        info["solid_sum"] = sum(a.GetValue(i) for i in range(a.GetNumberOfTuples()))
    if f.endswith(".vti"):
        info["spacing"] = list(o.GetSpacing())
    out[f] = info
print(json.dumps(out))
"#;

/// A python that can `import vtk` (the install script's venv first), or `None`
/// after printing why the test is skipped; a panic under `CALSIM_REQUIRE_EXTERNAL=1`.
fn python_with_vtk(test: &str) -> Option<PathBuf> {
    let required = calsim::engine::tools::external_required();
    let Some(py) =
        calsim::engine::tools::pybamm_python().or_else(|| calsim::engine::tools::which("python3"))
    else {
        assert!(
            !required,
            "{test}: no python found (CALSIM_REQUIRE_EXTERNAL=1)"
        );
        eprintln!("skipping {test}: no python found");
        return None;
    };
    let has_vtk = std::process::Command::new(&py)
        .args(["-c", "import vtk"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !has_vtk {
        assert!(
            !required,
            "{test}: `{} -c 'import vtk'` fails (CALSIM_REQUIRE_EXTERNAL=1); run scripts/install-solvers.sh",
            py.display()
        );
        eprintln!(
            "skipping {test}: `{} -c 'import vtk'` fails (install the vtk wheel: scripts/install-solvers.sh)",
            py.display()
        );
        return None;
    }
    Some(py)
}

/// Runs `script` with `arg` as its argument under `py` and parses what it prints as JSON.
fn python_json(py: &std::path::Path, script: &str, arg: &std::path::Path) -> serde_json::Value {
    let o = std::process::Command::new(py)
        .args(["-c", script])
        .arg(arg)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "python failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn vtk_python_readers_load_every_file() {
    let test = "vtk_python_readers_load_every_file";
    let Some(py) = python_with_vtk(test) else {
        return;
    };
    let t = tempfile::tempdir().unwrap();
    let (run, vtk) = collected(t.path());
    let j = python_json(&py, PY_CHECK, &vtk);
    let files = j.as_object().unwrap();
    // 14 data sets without streamlines, and one streamline .vtp per flow field.
    let flows: Vec<&String> = files.keys().filter(|f| f.starts_with("flow-")).collect();
    assert!(!flows.is_empty(), "{files:?}");
    assert_eq!(files.len(), 14 + flows.len(), "{files:?}");
    for f in flows {
        let s = f
            .replacen("flow-", "streamlines-", 1)
            .replace(".vti", ".vtp");
        let lines = &j[s.as_str()];
        assert!(lines["cells"].as_u64().unwrap() > 0, "{s}: {lines}");
        assert_eq!(
            lines["point_arrays"],
            serde_json::json!(["speed_m_s"]),
            "{s}"
        );
    }

    let p: Packing =
        serde_json::from_slice(&std::fs::read(run.join("dem/packing-0.json")).unwrap()).unwrap();
    let part = &j["particles-0.vtp"];
    assert_eq!(part["points"], p.spheres.len());
    assert_eq!(part["cells"], p.spheres.len());
    assert_eq!(
        part["point_arrays"],
        serde_json::json!([
            "radius_m",
            "sphere_id",
            "body_id",
            "velocity_m_s",
            "orientation_wxyz",
            "long_axis"
        ])
    );
    let rmin = p
        .spheres
        .iter()
        .map(|s| s.radius_m)
        .fold(f64::INFINITY, f64::min);
    assert_eq!(part["radius_range"][0].as_f64().unwrap(), rmin);

    let s: PoreSummary =
        serde_json::from_slice(&std::fs::read(run.join("pore/10/pore.json")).unwrap()).unwrap();
    let pore = &j["pore-10.vti"];
    let n = s.shape.iter().product::<usize>();
    assert_eq!(pore["cells"], n);
    let solid = pore["solid_sum"].as_f64().unwrap();
    assert!((1.0 - solid / n as f64 - s.porosity_voxel).abs() < 1e-12);
    assert!((pore["spacing"][0].as_f64().unwrap() - s.voxel_size_m).abs() < 1e-12);

    let flow = &j["flow-0-x.vti"];
    assert_eq!(
        flow["cell_arrays"],
        serde_json::json!(["fluid", "pressure_pa", "velocity_m_s"])
    );
    assert_eq!(flow["cells"], 512);
    assert_eq!(j["plates-20.vtp"]["cells"], 2);
}

/// A solved native field along x through six overlapping spheres in a 16³ periodic
/// box (a real, divergence-free field: the collect fixture's fields are hand-made),
/// and its streamlines written as `.vtp`.
fn fixture_streamlines(dir: &Path) -> (FlowField, PathBuf, usize) {
    use calsim::metrics::transport::{transport_direction, TransportOptions};
    use calsim::model::{Axis, VoxelGrid};
    let n = 16usize;
    let mut g = VoxelGrid::new_pore([n, n, n], 1e-6);
    let spheres = [
        ([4.0, 4.0, 4.0], 3.5),
        ([11.0, 6.0, 3.0], 3.0),
        ([7.0, 12.0, 8.0], 4.0),
        ([13.0, 13.0, 12.0], 3.0),
        ([3.0, 9.0, 13.0], 3.5),
        ([10.0, 3.0, 10.0], 3.0),
    ];
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let p = [i, j, k].map(|q| q as f64 + 0.5);
                let idx = g.index(i, j, k);
                g.solid[idx] = spheres.iter().any(|(c, r)| {
                    (0..3)
                        .map(|b| {
                            let d = (p[b] - c[b]).abs();
                            d.min(n as f64 - d).powi(2)
                        })
                        .sum::<f64>()
                        <= r * r
                });
            }
        }
    }
    let solver = calsim::flow::NativeStokes::default();
    let (_, field) =
        transport_direction(&g, Axis::X, &TransportOptions::default(), &solver, None).unwrap();
    let f = field.unwrap();
    let path = dir.join("streamlines-0-x.vtp");
    let n = calsim::report::collect::write_field_streamlines(&f, 200, &path).unwrap();
    (f, path, n)
}

#[test]
fn streamlines_vtp_reads_back_with_vtkio() {
    use calsim::metrics::tracer::{streamline_tortuosity, trace_streamlines, TracerParams};
    let t = tempfile::tempdir().unwrap();
    let (f, path, n) = fixture_streamlines(t.path());
    assert!(n > 100 && n <= 200, "{n} lines");
    let v = vtkio::Vtk::import(&path).unwrap();
    let DataSet::PolyData { pieces, .. } = v.data else {
        panic!("not poly data")
    };
    let Piece::Inline(piece) = &pieces[0] else {
        panic!("not inline")
    };
    assert_eq!(piece.num_lines(), n);
    assert_eq!(names(&piece.data.point), ["speed_m_s"]);
    assert_eq!(
        names(&piece.data.cell),
        ["length_m", "tortuosity", "weight", "stalled"]
    );
    let lines = trace_streamlines(&f, &TracerParams::default(), 200);
    assert_eq!(
        piece.num_points(),
        lines.iter().map(|l| l.points_m.len()).sum::<usize>()
    );
    // Each line's length is the arc length of its points.
    let stalled = lines.iter().filter(|l| l.stalled).count();
    eprintln!("{n} lines, {stalled} stalled");
    assert!(stalled * 10 < n, "{stalled} of {n} lines stalled");
    for l in lines.iter().filter(|l| !l.stalled) {
        let arc: f64 = l
            .points_m
            .windows(2)
            .map(|w| {
                (0..3)
                    .map(|b| (w[1][b] - w[0][b]).powi(2))
                    .sum::<f64>()
                    .sqrt()
            })
            .sum();
        assert!(
            (arc / l.length_m - 1.0).abs() < 1e-9,
            "{arc} vs {}",
            l.length_m
        );
    }
    // The lines are a flux-weighted sample: their plain mean tortuosity estimates
    // the flux-weighted mean over all seeds.
    let arrived: Vec<f64> = lines
        .iter()
        .filter(|l| !l.stalled)
        .map(|l| l.tortuosity)
        .collect();
    let sample = arrived.iter().sum::<f64>() / arrived.len() as f64;
    let all = streamline_tortuosity(&f, &TracerParams::default()).mean;
    assert!(
        (sample / all - 1.0).abs() < 0.01,
        "sample {sample} vs all seeds {all}"
    );
    assert_eq!(f64s(&piece.data.cell, "tortuosity")[0], lines[0].tortuosity);
    let speed = f64s(&piece.data.point, "speed_m_s");
    assert!(speed.iter().all(|s| s.is_finite() && *s >= 0.0));
    assert!(speed.iter().any(|s| *s > 0.0));
}

const PY_STREAMLINES: &str = r#"
import json, sys
import vtk
r = vtk.vtkXMLPolyDataReader()
r.SetFileName(sys.argv[1])
r.Update()
o = r.GetOutput()
lengths = []
for c in range(o.GetNumberOfCells()):
    ids = o.GetCell(c).GetPointIds()
    s = 0.0
    for q in range(1, ids.GetNumberOfIds()):
        a, b = o.GetPoint(ids.GetId(q - 1)), o.GetPoint(ids.GetId(q))
        s += sum((a[i] - b[i]) ** 2 for i in range(3)) ** 0.5
    lengths.append(s)
cd, pd = o.GetCellData(), o.GetPointData()
print(json.dumps({
    "lines": o.GetNumberOfLines(),
    "points": o.GetNumberOfPoints(),
    "point_arrays": [pd.GetArrayName(i) for i in range(pd.GetNumberOfArrays())],
    "cell_arrays": [cd.GetArrayName(i) for i in range(cd.GetNumberOfArrays())],
    "vtk_lengths": lengths,
    "length_m": [cd.GetArray("length_m").GetValue(i) for i in range(o.GetNumberOfCells())],
}))
"#;

#[test]
fn streamlines_vtp_reads_back_with_python_vtk() {
    let test = "streamlines_vtp_reads_back_with_python_vtk";
    let Some(py) = python_with_vtk(test) else {
        return;
    };
    let t = tempfile::tempdir().unwrap();
    let (_, path, n) = fixture_streamlines(t.path());
    let j = python_json(&py, PY_STREAMLINES, &path);
    assert_eq!(j["lines"], n);
    assert_eq!(j["point_arrays"], serde_json::json!(["speed_m_s"]));
    assert_eq!(
        j["cell_arrays"],
        serde_json::json!(["length_m", "tortuosity", "weight", "stalled"])
    );
    // VTK's own reading of the points gives each line the length calsim wrote.
    let (a, b) = (
        j["vtk_lengths"].as_array().unwrap(),
        j["length_m"].as_array().unwrap(),
    );
    assert_eq!(a.len(), n);
    for (x, y) in a.iter().zip(b) {
        let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
        assert!((x - y).abs() <= 1e-9 * y, "{x} vs {y}");
    }
}
