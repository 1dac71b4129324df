//! A `constant/polyMesh` written directly from fluid voxels.
//!
//! Every fluid voxel is one hex cell (cells numbered in x-fastest voxel order).
//! Internal faces join two fluid voxels that are neighbours inside the grid; they
//! are listed in upper-triangular order (by owner, then by neighbour), which the
//! x-fastest numbering gives by visiting +x, +y, +z of each cell in turn. Their
//! normals point from owner to neighbour (the +axis direction). Boundary faces
//! follow, grouped per patch, normals pointing out of the domain:
//!
//! - `walls`: fluid–solid faces (also across a periodic seam) and faces on a
//!   non-periodic side that is not the inlet/outlet axis;
//! - `cyclic_<a>_lo` / `cyclic_<a>_hi`: pairs across the periodic seam of axis
//!   `a` where both voxels are fluid, in the same (p, q) order on both sides, the
//!   first vertex of each face matching its partner's first vertex (OpenFOAM's
//!   convention for coupled faces);
//! - `inlet` / `outlet`: the low and high ends of the inlet-outlet axis.
//!
//! [`VoxelMesh::face_sites`] maps each face to its MAC face and the sign between
//! the face normal and the +axis direction, so face fluxes `phi` convert to the
//! face velocities of a [`crate::model::FlowField`].

use crate::{Error, Result};
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;

/// Kind of a boundary patch.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum PatchKind {
    Wall,
    /// Coupled to the named patch.
    Cyclic {
        neighbour: String,
    },
    /// A plain patch (inlet, outlet).
    Patch,
}

/// One boundary patch: a contiguous range of faces.
#[derive(Debug, Clone, PartialEq)]
pub struct Patch {
    pub name: String,
    pub kind: PatchKind,
    pub start: usize,
    pub size: usize,
    /// Translation from this patch to its neighbour (cyclic only; OpenFOAM
    /// derives the transform from the face centres, so it is not written).
    pub separation_m: [f64; 3],
}

/// Where a mesh face sits on the MAC grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FaceSite {
    /// Axis the face is normal to.
    pub axis: u8,
    /// Index into the `FlowField` face array of that axis.
    pub mac: usize,
    /// +1 when the face normal points along +axis, −1 otherwise.
    pub sign: i8,
}

/// A hex mesh of fluid voxels.
#[derive(Debug, Clone)]
pub struct VoxelMesh {
    pub shape: [usize; 3],
    pub voxel_size_m: f64,
    pub origin_m: [f64; 3],
    /// Voxel index of each cell.
    pub cells: Vec<usize>,
    pub points: Vec<[f64; 3]>,
    pub faces: Vec<[u32; 4]>,
    pub owner: Vec<u32>,
    /// Neighbour of each internal face (length = number of internal faces).
    pub neighbour: Vec<u32>,
    pub patches: Vec<Patch>,
    pub face_sites: Vec<FaceSite>,
}

/// Options for [`build`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshParams {
    pub periodic: [bool; 3],
    /// Axis whose low/high ends are `inlet`/`outlet` (must not be periodic).
    pub inlet_outlet_axis: Option<usize>,
}

/// Vertex offsets (corner units) of the face normal to `axis` at the low corner
/// of a cell, ordered so that the right-hand normal points along +axis.
fn face_corners(axis: usize) -> [[usize; 3]; 4] {
    match axis {
        0 => [[0, 0, 0], [0, 1, 0], [0, 1, 1], [0, 0, 1]],
        1 => [[0, 0, 0], [0, 0, 1], [1, 0, 1], [1, 0, 0]],
        _ => [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]],
    }
}

struct Builder {
    shape: [usize; 3],
    point_id: Vec<u32>,
}

impl Builder {
    fn corner(&self, c: [usize; 3]) -> usize {
        let [nx, ny, _] = self.shape;
        c[0] + (nx + 1) * (c[1] + (ny + 1) * c[2])
    }

    /// Face normal to `axis` at corner position `at`, normal along +axis if `positive`.
    fn face(&self, axis: usize, at: [usize; 3], positive: bool) -> [u32; 4] {
        let offs = face_corners(axis);
        let mut f = [0u32; 4];
        for (q, o) in offs.iter().enumerate() {
            let c = [at[0] + o[0], at[1] + o[1], at[2] + o[2]];
            f[q] = self.point_id[self.corner(c)];
        }
        if !positive {
            // Reverse the orientation, keeping the first vertex.
            f.swap(1, 3);
        }
        f
    }

    /// [`Builder::face`] with its place on the MAC grid: the index into the face array
    /// of `axis` and the sign between the face normal and +axis.
    fn sited_face(&self, axis: usize, at: [usize; 3], positive: bool) -> ([u32; 4], FaceSite) {
        let mut s = self.shape;
        s[axis] += 1;
        let site = FaceSite {
            axis: axis as u8,
            mac: at[0] + s[0] * (at[1] + s[1] * at[2]),
            sign: if positive { 1 } else { -1 },
        };
        (self.face(axis, at, positive), site)
    }
}

/// Build the mesh of the `fluid` voxels (x fastest) of a grid of `shape`.
pub fn build(
    fluid: &[bool],
    shape: [usize; 3],
    voxel_size_m: f64,
    origin_m: [f64; 3],
    params: MeshParams,
) -> VoxelMesh {
    let [nx, ny, nz] = shape;
    let vidx = |c: [usize; 3]| c[0] + nx * (c[1] + ny * c[2]);
    let coords = |v: usize| [v % nx, (v / nx) % ny, v / (nx * ny)];
    let mut cell_of = vec![u32::MAX; fluid.len()];
    let mut cells = Vec::new();
    for (v, &f) in fluid.iter().enumerate() {
        if f {
            cell_of[v] = cells.len() as u32;
            cells.push(v);
        }
    }
    // Points: corners of fluid cells, numbered in corner order.
    let n_corners = (nx + 1) * (ny + 1) * (nz + 1);
    let mut used = vec![false; n_corners];
    let mut b = Builder {
        shape,
        point_id: Vec::new(),
    };
    for &v in &cells {
        let c = coords(v);
        for dz in 0..2 {
            for dy in 0..2 {
                for dx in 0..2 {
                    used[b.corner([c[0] + dx, c[1] + dy, c[2] + dz])] = true;
                }
            }
        }
    }
    let mut point_id = vec![u32::MAX; n_corners];
    let mut points = Vec::new();
    for (q, &u) in used.iter().enumerate() {
        if u {
            point_id[q] = points.len() as u32;
            let i = q % (nx + 1);
            let j = (q / (nx + 1)) % (ny + 1);
            let k = q / ((nx + 1) * (ny + 1));
            points.push([
                origin_m[0] + i as f64 * voxel_size_m,
                origin_m[1] + j as f64 * voxel_size_m,
                origin_m[2] + k as f64 * voxel_size_m,
            ]);
        }
    }
    b.point_id = point_id;

    let mut faces = Vec::new();
    let mut owner = Vec::new();
    let mut neighbour = Vec::new();
    let mut sites = Vec::new();

    // Internal faces.
    for (ci, &v) in cells.iter().enumerate() {
        let c = coords(v);
        for axis in 0..3 {
            if c[axis] + 1 >= shape[axis] {
                continue;
            }
            let mut d = c;
            d[axis] += 1;
            let w = vidx(d);
            if fluid[w] {
                let (face, site) = b.sited_face(axis, d, true);
                faces.push(face);
                owner.push(ci as u32);
                neighbour.push(cell_of[w]);
                sites.push(site);
            }
        }
    }

    let mut patches = Vec::new();
    let push_patch = |patches: &mut Vec<Patch>,
                      name: String,
                      kind: PatchKind,
                      start: usize,
                      size: usize,
                      sep: [f64; 3]| {
        patches.push(Patch {
            name,
            kind,
            start,
            size,
            separation_m: sep,
        });
    };

    // Walls.
    let start = faces.len();
    for (ci, &v) in cells.iter().enumerate() {
        let c = coords(v);
        for axis in 0..3 {
            for up in [false, true] {
                let edge = if up {
                    c[axis] + 1 == shape[axis]
                } else {
                    c[axis] == 0
                };
                let solid_beyond = if edge {
                    if params.periodic[axis] {
                        let mut d = c;
                        d[axis] = if up { 0 } else { shape[axis] - 1 };
                        !fluid[vidx(d)]
                    } else {
                        params.inlet_outlet_axis != Some(axis)
                    }
                } else {
                    let mut d = c;
                    if up {
                        d[axis] += 1;
                    } else {
                        d[axis] -= 1;
                    }
                    !fluid[vidx(d)]
                };
                if solid_beyond {
                    let mut at = c;
                    if up {
                        at[axis] += 1;
                    }
                    let (face, site) = b.sited_face(axis, at, up);
                    faces.push(face);
                    owner.push(ci as u32);
                    sites.push(site);
                }
            }
        }
    }
    push_patch(
        &mut patches,
        "walls".into(),
        PatchKind::Wall,
        start,
        faces.len() - start,
        [0.0; 3],
    );

    // Cyclic pairs.
    for axis in 0..3 {
        if !params.periodic[axis] {
            continue;
        }
        let (p, q) = ((axis + 1) % 3, (axis + 2) % 3);
        let mut pairs = Vec::new();
        for iq in 0..shape[q] {
            for ip in 0..shape[p] {
                let mut lo = [0usize; 3];
                lo[p] = ip;
                lo[q] = iq;
                let mut hi = lo;
                hi[axis] = shape[axis] - 1;
                if fluid[vidx(lo)] && fluid[vidx(hi)] {
                    pairs.push((lo, hi));
                }
            }
        }
        let name = ["x", "y", "z"][axis];
        let length = shape[axis] as f64 * voxel_size_m;
        for side in [false, true] {
            let start = faces.len();
            for &(lo, hi) in &pairs {
                let (cell, at) = if side {
                    let mut at = hi;
                    at[axis] += 1;
                    (hi, at)
                } else {
                    (lo, lo)
                };
                let (face, site) = b.sited_face(axis, at, side);
                faces.push(face);
                owner.push(cell_of[vidx(cell)]);
                sites.push(site);
            }
            let (me, other) = if side { ("hi", "lo") } else { ("lo", "hi") };
            let mut sep = [0.0; 3];
            sep[axis] = if side { -length } else { length };
            push_patch(
                &mut patches,
                format!("cyclic_{name}_{me}"),
                PatchKind::Cyclic {
                    neighbour: format!("cyclic_{name}_{other}"),
                },
                start,
                pairs.len(),
                sep,
            );
        }
    }

    // Inlet and outlet.
    if let Some(axis) = params.inlet_outlet_axis {
        for up in [false, true] {
            let start = faces.len();
            for (ci, &v) in cells.iter().enumerate() {
                let c = coords(v);
                let on = if up {
                    c[axis] + 1 == shape[axis]
                } else {
                    c[axis] == 0
                };
                if on {
                    let mut at = c;
                    if up {
                        at[axis] += 1;
                    }
                    let (face, site) = b.sited_face(axis, at, up);
                    faces.push(face);
                    owner.push(ci as u32);
                    sites.push(site);
                }
            }
            let name = if up { "outlet" } else { "inlet" };
            push_patch(
                &mut patches,
                name.into(),
                PatchKind::Patch,
                start,
                faces.len() - start,
                [0.0; 3],
            );
        }
    }

    VoxelMesh {
        shape,
        voxel_size_m,
        origin_m,
        cells,
        points,
        faces,
        owner,
        neighbour,
        patches,
        face_sites: sites,
    }
}

fn header(class: &str, object: &str, note: Option<&str>) -> String {
    let mut s = String::from(
        "/*--------------------------------*- C++ -*----------------------------------*\\\n\
         | Written by calsim                                                           |\n\
         \\*---------------------------------------------------------------------------*/\n\
         FoamFile\n{\n    version     2.0;\n    format      ascii;\n",
    );
    let _ = writeln!(s, "    class       {class};");
    if let Some(n) = note {
        let _ = writeln!(s, "    note        \"{n}\";");
    }
    let _ = writeln!(
        s,
        "    location    \"constant/polyMesh\";\n    object      {object};\n}}\n"
    );
    s
}

fn write_file(
    path: &Path,
    body: impl FnOnce(&mut dyn std::io::Write) -> std::io::Result<()>,
) -> Result<()> {
    let f = std::fs::File::create(path).map_err(|e| Error::io(path, e))?;
    let mut w = std::io::BufWriter::new(f);
    body(&mut w)
        .and_then(|_| w.flush())
        .map_err(|e| Error::io(path, e))
}

impl VoxelMesh {
    /// Number of internal faces.
    pub fn n_internal(&self) -> usize {
        self.neighbour.len()
    }

    /// Write `points`, `faces`, `owner`, `neighbour` and `boundary` into `dir`
    /// (normally `CASE/constant/polyMesh`), ASCII.
    pub fn write(&self, dir: &Path) -> Result<()> {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        write_file(&dir.join("points"), |w| {
            w.write_all(header("vectorField", "points", None).as_bytes())?;
            writeln!(w, "{}\n(", self.points.len())?;
            for p in &self.points {
                writeln!(w, "({:e} {:e} {:e})", p[0], p[1], p[2])?;
            }
            writeln!(w, ")")
        })?;
        write_file(&dir.join("faces"), |w| {
            w.write_all(header("faceList", "faces", None).as_bytes())?;
            writeln!(w, "{}\n(", self.faces.len())?;
            for f in &self.faces {
                writeln!(w, "4({} {} {} {})", f[0], f[1], f[2], f[3])?;
            }
            writeln!(w, ")")
        })?;
        let note = format!(
            "nPoints:{}  nCells:{}  nFaces:{}  nInternalFaces:{}",
            self.points.len(),
            self.cells.len(),
            self.faces.len(),
            self.n_internal()
        );
        for (name, list) in [("owner", &self.owner), ("neighbour", &self.neighbour)] {
            write_file(&dir.join(name), |w| {
                w.write_all(header("labelList", name, Some(&note)).as_bytes())?;
                writeln!(w, "{}\n(", list.len())?;
                for l in list.iter() {
                    writeln!(w, "{l}")?;
                }
                writeln!(w, ")")
            })?;
        }
        write_file(&dir.join("boundary"), |w| {
            w.write_all(header("polyBoundaryMesh", "boundary", None).as_bytes())?;
            writeln!(w, "{}\n(", self.patches.len())?;
            for p in &self.patches {
                writeln!(w, "    {}\n    {{", p.name)?;
                match &p.kind {
                    PatchKind::Wall => writeln!(
                        w,
                        "        type            wall;\n        inGroups        1(wall);"
                    )?,
                    PatchKind::Patch => writeln!(w, "        type            patch;")?,
                    PatchKind::Cyclic { neighbour } => {
                        writeln!(
                            w,
                            "        type            cyclic;\n        inGroups        1(cyclic);"
                        )?;
                        writeln!(w, "        matchTolerance  0.0001;")?;
                        writeln!(w, "        neighbourPatch  {neighbour};")?;
                    }
                }
                writeln!(
                    w,
                    "        nFaces          {};\n        startFace       {};\n    }}",
                    p.size, p.start
                )?;
            }
            writeln!(w, ")")
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    }

    #[test]
    fn faces_are_consistent() {
        // A 3×2×2 grid with one solid voxel, periodic in x and y, inlet-outlet in z.
        let shape = [3, 2, 2];
        let mut fluid = vec![true; 12];
        fluid[4] = false;
        let m = build(
            &fluid,
            shape,
            1.0,
            [0.0; 3],
            MeshParams {
                periodic: [true, true, false],
                inlet_outlet_axis: Some(2),
            },
        );
        assert_eq!(m.cells.len(), 11);
        // Every cell has 6 faces.
        let mut count = vec![0; m.cells.len()];
        for &o in &m.owner {
            count[o as usize] += 1;
        }
        for &n in &m.neighbour {
            count[n as usize] += 1;
        }
        assert!(count.iter().all(|c| *c == 6), "{count:?}");
        // Upper-triangular order.
        for w in 0..m.n_internal() {
            assert!(m.owner[w] < m.neighbour[w]);
            if w > 0 {
                assert!((m.owner[w - 1], m.neighbour[w - 1]) < (m.owner[w], m.neighbour[w]));
            }
        }
        // Normals agree with the recorded sign and axis.
        for (f, s) in m.faces.iter().zip(&m.face_sites) {
            let p: Vec<[f64; 3]> = f.iter().map(|&q| m.points[q as usize]).collect();
            let e1 = [p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]];
            let e2 = [p[2][0] - p[1][0], p[2][1] - p[1][1], p[2][2] - p[1][2]];
            let n = cross(e1, e2);
            assert_eq!(n[s.axis as usize].signum() as i8, s.sign);
        }
        // Cyclic halves have the same size and start right after each other.
        let lo = m.patches.iter().find(|p| p.name == "cyclic_x_lo").unwrap();
        let hi = m.patches.iter().find(|p| p.name == "cyclic_x_hi").unwrap();
        assert_eq!(lo.size, hi.size);
        assert_eq!(lo.start + lo.size, hi.start);
        // Total face count: each patch covers its range.
        let last = m.patches.last().unwrap();
        assert_eq!(last.start + last.size, m.faces.len());
    }
}
