//! VTK XML output for ParaView (written with `vtkio`, inline base64 binary):
//!
//! - [`write_particles_vtp`]: a packing's spheres as `.vtp` vertices with point data
//!   `radius_m`, `sphere_id`, `body_id` (−1 for a free sphere), `velocity_m_s`,
//!   `orientation_wxyz` (the body's quaternion, identity for a free sphere) and
//!   `long_axis` (the body's long axis in the lab frame, zero for a free sphere);
//!   render with ParaView's "Point Gaussian" representation scaled by `radius_m`.
//! - [`write_plates_vtp`]: the bottom and top plates as two quads.
//! - [`write_mask_vti`]: a voxel mask (solid = 1) as `.vti` cell data.
//! - [`write_flow_vti`]: a [`FlowField`] as `.vti` cell data: `fluid`, `pressure_pa`
//!   and the cell-centred `velocity_m_s` (mean of the two MAC faces per axis).
//! - [`write_streamlines_vtp`]: traced streamlines ([`Streamline`]) as `.vtp`
//!   poly-lines with point data `speed_m_s` and per-line `length_m`, `tortuosity`,
//!   `weight`, `stalled`.
//! - [`write_pvd`]: a `.pvd` collection whose time value is the calendering degree;
//!   [`read_pvd`] and [`append_pvd`] read one back and add data sets to it.
//!
//! VTK image data is x fastest, the same order as [`crate::model::VoxelGrid`].
//! `vtkio` stores origin and spacing as f32 (7 significant digits: enough for
//! voxel sizes of micrometres in boxes of millimetres).

use crate::model::{FlowField, Packing, Streamline};
use crate::{Error, Result};
use std::fmt::Write as _;
use std::path::Path;
use vtkio::model::{
    Attribute, Attributes, ByteOrder, DataSet, Extent, ImageDataPiece, Piece, PolyDataPiece,
    Version, VertexNumbers, Vtk,
};

fn export(vtk: Vtk, path: &Path) -> Result<()> {
    vtk.export(path).map_err(|e| {
        Error::io(
            path,
            std::io::Error::other(format!("cannot write VTK file: {e}")),
        )
    })
}

fn vtk_file(title: &str, data: DataSet) -> Vtk {
    Vtk {
        version: Version::new_xml(1, 0),
        title: title.to_string(),
        byte_order: ByteOrder::LittleEndian,
        data,
        file_path: None,
    }
}

/// The spheres of `packing` as a `.vtp` point cloud (see the module doc for the arrays).
pub fn write_particles_vtp(packing: &Packing, path: &Path) -> Result<()> {
    let n = packing.spheres.len();
    let mut points = Vec::with_capacity(3 * n);
    let mut radius = Vec::with_capacity(n);
    let mut sphere_id = Vec::with_capacity(n);
    let mut body_id = Vec::with_capacity(n);
    let mut velocity = Vec::with_capacity(3 * n);
    let mut orientation = Vec::with_capacity(4 * n);
    let mut long_axis = Vec::with_capacity(3 * n);
    for s in &packing.spheres {
        points.extend_from_slice(&s.position_m);
        radius.push(s.radius_m);
        sphere_id.push(s.id as i64);
        velocity.extend_from_slice(&s.velocity_m_s);
        match s.body.and_then(|b| packing.bodies.get(b)) {
            Some(b) => {
                body_id.push(b.id as i64);
                orientation.extend_from_slice(&b.quaternion);
                long_axis.extend_from_slice(&b.long_axis());
            }
            None => {
                body_id.push(-1);
                orientation.extend_from_slice(&[1.0, 0.0, 0.0, 0.0]);
                long_axis.extend_from_slice(&[0.0; 3]);
            }
        }
    }
    let piece = PolyDataPiece {
        points: points.into(),
        verts: Some(VertexNumbers::XML {
            connectivity: (0..n as u64).collect(),
            offsets: (1..=n as u64).collect(),
        }),
        data: Attributes {
            point: vec![
                Attribute::scalars("radius_m", 1).with_data(radius),
                Attribute::scalars("sphere_id", 1).with_data(sphere_id),
                Attribute::scalars("body_id", 1).with_data(body_id),
                Attribute::vectors("velocity_m_s").with_data(velocity),
                Attribute::generic("orientation_wxyz", 4).with_data(orientation),
                Attribute::vectors("long_axis").with_data(long_axis),
            ],
            cell: vec![],
        },
        ..PolyDataPiece::default()
    };
    let title = format!(
        "calsim packing at {} % ({})",
        packing.degree_pct, packing.engine
    );
    export(vtk_file(&title, DataSet::inline(piece)), path)
}

/// The bottom and top plates of `packing` as two quads spanning the box.
pub fn write_plates_vtp(packing: &Packing, path: &Path) -> Result<()> {
    let [lx, ly, _] = packing.box_m;
    let mut points = Vec::new();
    for z in [packing.bottom_z_m, packing.top_z_m] {
        points.extend_from_slice(&[0.0, 0.0, z, lx, 0.0, z, lx, ly, z, 0.0, ly, z]);
    }
    let piece = PolyDataPiece {
        points: points.into(),
        polys: Some(VertexNumbers::XML {
            connectivity: (0..8).collect(),
            offsets: vec![4, 8],
        }),
        data: Attributes {
            point: vec![],
            // 0 = bottom (aluminium current collector), 1 = top (steel roll).
            cell: vec![Attribute::scalars("plate", 1).with_data(vec![0i32, 1])],
        },
        ..PolyDataPiece::default()
    };
    export(vtk_file("calsim plates", DataSet::inline(piece)), path)
}

fn image_data(
    shape: [usize; 3],
    voxel_size_m: f64,
    origin_m: [f64; 3],
    cell: Vec<Attribute>,
) -> DataSet {
    let extent = Extent::Ranges([
        0..=shape[0] as i32,
        0..=shape[1] as i32,
        0..=shape[2] as i32,
    ]);
    let h = voxel_size_m as f32;
    DataSet::ImageData {
        extent: extent.clone(),
        origin: [origin_m[0] as f32, origin_m[1] as f32, origin_m[2] as f32],
        spacing: [h, h, h],
        meta: None,
        pieces: vec![Piece::Inline(Box::new(ImageDataPiece {
            extent,
            data: Attributes {
                point: vec![],
                cell,
            },
        }))],
    }
}

/// A voxel mask (x fastest, `values.len() == nx·ny·nz`) as `.vti` cell data named `name`.
pub fn write_mask_vti(
    shape: [usize; 3],
    voxel_size_m: f64,
    origin_m: [f64; 3],
    name: &str,
    values: Vec<u8>,
    path: &Path,
) -> Result<()> {
    let n = shape[0] * shape[1] * shape[2];
    if values.len() != n {
        return Err(Error::input(
            path,
            format!(
                "mask has {} values, shape {shape:?} needs {n}",
                values.len()
            ),
        ));
    }
    let data = image_data(
        shape,
        voxel_size_m,
        origin_m,
        vec![Attribute::scalars(name, 1).with_data(values)],
    );
    export(vtk_file("calsim voxel mask", data), path)
}

/// A solved flow field as `.vti` cell data (`fluid`, `pressure_pa`, `velocity_m_s`).
pub fn write_flow_vti(field: &FlowField, path: &Path) -> Result<()> {
    let [nx, ny, nz] = field.shape;
    let n = nx * ny * nz;
    let bad = |what: &str| {
        Error::input(
            path,
            format!(
                "flow field {what} does not match its shape {:?}",
                field.shape
            ),
        )
    };
    if field.fluid.len() != n || field.pressure_pa.len() != n {
        return Err(bad("fluid/pressure length"));
    }
    for axis in crate::model::Axis::ALL {
        let s = field.face_shape(axis);
        if field.face_velocity_m_s[axis.index()].len() != s[0] * s[1] * s[2] {
            return Err(bad("face velocity length"));
        }
    }
    let mut velocity = Vec::with_capacity(3 * n);
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                velocity.extend_from_slice(&field.cell_velocity(i, j, k));
            }
        }
    }
    let fluid: Vec<u8> = field.fluid.iter().map(|&f| u8::from(f)).collect();
    let data = image_data(
        field.shape,
        field.voxel_size_m,
        [0.0; 3],
        vec![
            Attribute::scalars("fluid", 1).with_data(fluid),
            Attribute::scalars("pressure_pa", 1).with_data(field.pressure_pa.clone()),
            Attribute::vectors("velocity_m_s").with_data(velocity),
        ],
    );
    let title = format!("calsim flow along {}", field.direction);
    export(vtk_file(&title, data), path)
}

/// Streamlines as `.vtp` poly-lines: point data `speed_m_s` (velocity magnitude),
/// cell data (one value per line) `length_m`, `tortuosity` (length over the porous
/// length, NaN for a stalled line), `weight` (the seed face's velocity) and
/// `stalled` (1 when the particle stopped before crossing the porous region).
/// Points are in the flow field's frame, the same as [`write_flow_vti`]'s.
pub fn write_streamlines_vtp(lines: &[Streamline], path: &Path) -> Result<()> {
    let mut points = Vec::new();
    let mut speed = Vec::new();
    let mut connectivity = Vec::new();
    let mut offsets = Vec::with_capacity(lines.len());
    let mut n = 0u64;
    for line in lines {
        if line.speed_m_s.len() != line.points_m.len() {
            return Err(Error::input(
                path,
                format!(
                    "a streamline has {} points but {} speeds",
                    line.points_m.len(),
                    line.speed_m_s.len()
                ),
            ));
        }
        for (p, v) in line.points_m.iter().zip(&line.speed_m_s) {
            points.extend_from_slice(p);
            speed.push(*v);
            connectivity.push(n);
            n += 1;
        }
        offsets.push(n);
    }
    let piece = PolyDataPiece {
        points: points.into(),
        lines: Some(VertexNumbers::XML {
            connectivity,
            offsets,
        }),
        data: Attributes {
            point: vec![Attribute::scalars("speed_m_s", 1).with_data(speed)],
            cell: vec![
                Attribute::scalars("length_m", 1)
                    .with_data(lines.iter().map(|l| l.length_m).collect::<Vec<_>>()),
                Attribute::scalars("tortuosity", 1)
                    .with_data(lines.iter().map(|l| l.tortuosity).collect::<Vec<_>>()),
                Attribute::scalars("weight", 1)
                    .with_data(lines.iter().map(|l| l.weight).collect::<Vec<_>>()),
                Attribute::scalars("stalled", 1).with_data(
                    lines
                        .iter()
                        .map(|l| u8::from(l.stalled))
                        .collect::<Vec<_>>(),
                ),
            ],
        },
        ..PolyDataPiece::default()
    };
    export(vtk_file("calsim streamlines", DataSet::inline(piece)), path)
}

/// One data set of a `.pvd` collection.
#[derive(Debug, Clone, PartialEq)]
pub struct PvdEntry {
    /// Time value (the calendering degree in %).
    pub time: f64,
    /// Part index (one per kind of data set: particles, plates, pore, flow x, ...).
    pub part: usize,
    /// File name relative to the `.pvd`.
    pub file: String,
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('"', "&quot;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Write a ParaView collection (`.pvd`).
pub fn write_pvd(entries: &[PvdEntry], path: &Path) -> Result<()> {
    let mut s = String::new();
    s.push_str("<?xml version=\"1.0\"?>\n");
    s.push_str("<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n");
    s.push_str("  <Collection>\n");
    for e in entries {
        let _ = writeln!(
            s,
            "    <DataSet timestep=\"{}\" group=\"\" part=\"{}\" file=\"{}\"/>",
            e.time,
            e.part,
            xml_escape(&e.file)
        );
    }
    s.push_str("  </Collection>\n</VTKFile>\n");
    std::fs::write(path, s).map_err(|e| Error::io(path, e))
}

fn xml_unescape(s: &str) -> String {
    s.replace("&quot;", "\"")
        .replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&amp;", "&")
}

/// The entries of a `.pvd` written by [`write_pvd`] (one `<DataSet .../>` per line).
pub fn read_pvd(path: &Path) -> Result<Vec<PvdEntry>> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let attr = |line: &str, name: &str| -> Option<String> {
        let key = format!("{name}=\"");
        let start = line.find(&key)? + key.len();
        let end = start + line[start..].find('"')?;
        Some(xml_unescape(&line[start..end]))
    };
    let mut out = Vec::new();
    for (no, line) in text.lines().enumerate() {
        if !line.trim_start().starts_with("<DataSet") {
            continue;
        }
        let bad = |what: &str| {
            Error::input(
                path,
                format!("line {}: DataSet without a valid {what} attribute", no + 1),
            )
        };
        out.push(PvdEntry {
            time: attr(line, "timestep")
                .and_then(|v| v.parse().ok())
                .ok_or_else(|| bad("timestep"))?,
            part: attr(line, "part")
                .and_then(|v| v.parse().ok())
                .ok_or_else(|| bad("part"))?,
            file: attr(line, "file").ok_or_else(|| bad("file"))?,
        });
    }
    Ok(out)
}

/// Add `entries` to the collection at `path` (created when missing); an entry whose
/// file is already listed replaces it. Lets a later step (e.g. streamlines) join the
/// run's `.pvd` that `collect` wrote.
pub fn append_pvd(path: &Path, entries: &[PvdEntry]) -> Result<()> {
    let mut all = if path.exists() {
        read_pvd(path)?
    } else {
        Vec::new()
    };
    all.retain(|e| !entries.iter().any(|n| n.file == e.file));
    all.extend_from_slice(entries);
    write_pvd(&all, path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mask_length_is_checked() {
        let t = tempfile::tempdir().unwrap();
        let e = write_mask_vti(
            [2, 2, 2],
            1e-6,
            [0.0; 3],
            "solid",
            vec![0; 7],
            &t.path().join("m.vti"),
        )
        .unwrap_err();
        assert_eq!(e.exit_code(), 2);
    }

    #[test]
    fn streamlines_round_trip_through_vtkio() {
        let t = tempfile::tempdir().unwrap();
        let p = t.path().join("s.vtp");
        let line = |pts: Vec<[f64; 3]>, tau: f64| Streamline {
            speed_m_s: vec![2.0; pts.len()],
            points_m: pts,
            weight: 0.5,
            length_m: 5.0,
            tortuosity: tau,
            stalled: tau.is_nan(),
        };
        let lines = vec![
            line(vec![[0.0, 0.0, 0.0], [3.0, 4.0, 0.0]], 1.25),
            line(
                vec![[0.0, 1.0, 0.0], [1.0, 1.0, 0.0], [2.0, 1.0, 0.0]],
                f64::NAN,
            ),
        ];
        write_streamlines_vtp(&lines, &p).unwrap();
        let v = Vtk::import(&p).unwrap();
        let DataSet::PolyData { pieces, .. } = v.data else {
            panic!()
        };
        let Piece::Inline(piece) = &pieces[0] else {
            panic!()
        };
        assert_eq!(piece.num_points(), 5);
        assert_eq!(piece.num_lines(), 2);
        let Attribute::DataArray(tau) = &piece.data.cell[1] else {
            panic!()
        };
        let tau = tau.data.clone().cast_into::<f64>().unwrap();
        assert_eq!(tau[0], 1.25);
        assert!(tau[1].is_nan());
        let Attribute::DataArray(speed) = &piece.data.point[0] else {
            panic!()
        };
        assert_eq!(speed.name, "speed_m_s");
        let mut bad = lines.clone();
        bad[0].speed_m_s.pop();
        assert_eq!(write_streamlines_vtp(&bad, &p).unwrap_err().exit_code(), 2);
    }

    #[test]
    fn pvd_escapes_names() {
        let t = tempfile::tempdir().unwrap();
        let p = t.path().join("a.pvd");
        write_pvd(
            &[PvdEntry {
                time: 10.0,
                part: 0,
                file: "a&b.vtp".into(),
            }],
            &p,
        )
        .unwrap();
        let s = std::fs::read_to_string(&p).unwrap();
        assert!(s.contains("timestep=\"10\""));
        assert!(s.contains("a&amp;b.vtp"));
        // Appending keeps the entries, replaces one with the same file, adds the rest.
        let more = [
            PvdEntry {
                time: 10.0,
                part: 6,
                file: "a&b.vtp".into(),
            },
            PvdEntry {
                time: 12.5,
                part: 7,
                file: "streamlines-12.5-y.vtp".into(),
            },
        ];
        append_pvd(&p, &more).unwrap();
        assert_eq!(read_pvd(&p).unwrap(), more.to_vec());
        std::fs::write(&p, "<DataSet part=\"1\" file=\"x\"/>\n").unwrap();
        assert_eq!(read_pvd(&p).unwrap_err().exit_code(), 2);
    }
}
