//! Sub-voxel no-slip walls from the analytic particle surfaces.
//!
//! On the staircase MAC grid (see [`super::stokes`]) every no-slip wall sits on a voxel face,
//! so a face-velocity node next to a closed neighbour sees the wall at a distance fixed by the
//! voxel mask: h/2 (tangential neighbour whose two voxels are solid, diagonal coefficient 2),
//! or h (a closed normal neighbour, or a tangential "edge" neighbour with one solid voxel,
//! coefficient 1). When the pore space comes from a [`Packing`] the true surfaces are known:
//! this module finds, for a node at `p₀` and the segment to one closed stencil neighbour
//! `p₀ ± h e_b`, the fraction θ ∈ (0, 1] of the spacing at which the segment first enters the
//! solid. The solver then uses the Shortley–Weller (Shortley & Weller 1938) Dirichlet
//! treatment in its symmetric, finite-volume form: the wall flux μ (u₀ − 0)/(θ h) over the
//! face area, i.e. a diagonal contribution 1/θ (lattice units) per such neighbour, with the
//! coupling to the (zero) wall value dropped. θ = ½ and θ = 1 give back exactly the staircase
//! coefficients 2 and 1, so voxel-aligned walls are unchanged. Only the diagonal changes: the
//! velocity operator stays a symmetric M-matrix, MINRES and the multigrid preconditioner apply
//! unchanged. It is an immersed boundary that is first order in the geometry (the wall is
//! located exactly along each stencil arm, the profile between node and wall is linear), on
//! the unchanged voxel mask: which faces are open, the pressure cells, the porosity and the
//! connectivity all still come from the voxels.
//!
//! Small θ (the solver's side, `StokesParams::subvoxel_min_fraction` = θ_min): a node with
//! θ < θ_min/2 on an arm is closed (u = 0 at the node), θ_min/2 ≤ θ < θ_min is raised to θ_min,
//! so the position error is at most θ_min h/2 and no diagonal exceeds 1/θ_min (conditioning of
//! the Jacobi smoother and of the Schur-complement approximation); a fluid voxel left without
//! any open face is treated as solid. Arms whose segment stays in fluid although the
//! neighbour is closed by the mask keep the staircase value ([`Crossing::Missed`]: the
//! neighbour's zero velocity is the mask's own constraint at distance h), as do nodes inside a
//! particle ([`Crossing::Inside`]). Measurements: docs/validation.md, "Sub-voxel walls".
//!
//! Inside:
//! - [`SolidSurfaces`] — spheres (whole particles and clump sub-spheres, with periodic images)
//!   and the calender plates as half-spaces, in the lattice frame of one [`VoxelGrid`]
//!   (x = (x_m − origin)/h), binned for fast segment queries;
//! - [`SolidSurfaces::crossing`] — θ for one node and one stencil arm, as a [`Crossing`];
//! - [`SegmentFrame`] — how the solver's grid maps onto the sample (periodic wrap,
//!   inlet-outlet reservoirs, where there is no solid);
//! - [`SubvoxelInfo`] — how many wall terms came from the surfaces and how many fell back to
//!   the staircase value.

use crate::model::{Packing, VoxelGrid};
use serde::{Deserialize, Serialize};

/// Result of one segment query.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Crossing {
    /// The segment enters the solid at fraction θ ∈ (0, 1] of its length.
    At(f64),
    /// The node itself lies inside the solid (its two voxels are fluid by the voxel-centre
    /// rule, but the face centre is covered by a particle).
    Inside,
    /// The segment stays in fluid over its whole length (the neighbour is closed by the voxel
    /// mask only, e.g. a voxel whose centre is inside a particle but whose face centre is not).
    Missed,
}

/// Where the solver's (possibly extended) grid sits on the sample, for segment queries.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentFrame {
    /// Solver periodicity per axis: a segment leaving the sample along a periodic axis
    /// re-enters on the other side.
    pub periodic: [bool; 3],
    /// The non-periodic (inlet-outlet) flow axis and the reservoir layers added at each of its
    /// ends: solver coordinate `s` is sample coordinate `s − reservoir`; everything outside the
    /// sample along this axis is open reservoir.
    pub open_axis: Option<(usize, usize)>,
}

/// Counts of the wall terms of one solve (reported in the solve's `extra`).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct SubvoxelInfo {
    /// Wall terms taken from the surfaces (1/θ).
    pub walls: usize,
    /// Of those, θ raised to the lower bound.
    pub clamped: usize,
    /// Staircase fallbacks: the segment stayed in fluid.
    pub missed: usize,
    /// Staircase fallbacks: the node's own face centre is inside a particle.
    pub inside: usize,
    /// Mean θ of the wall terms taken from the surfaces (after clamping).
    pub mean_theta: f64,
    /// Faces closed because the surface is closer than half the θ lower bound along an arm.
    pub closed_near: usize,
    /// Fluid voxels left with no open face (then treated as solid).
    pub isolated: usize,
    /// Faces closed because their centre is inside a particle although both voxels are fluid
    /// (only with `StokesParams::subvoxel_close_covered_faces`).
    pub closed: usize,
}

impl SubvoxelInfo {
    /// Fraction of wall terms that fell back to the staircase value.
    pub fn fallback_fraction(&self) -> f64 {
        let all = self.walls + self.missed + self.inside;
        if all == 0 {
            0.0
        } else {
            (self.missed + self.inside) as f64 / all as f64
        }
    }
}

/// A solid half-space bounded by a plane normal to z (a calender plate), lattice units.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Plate {
    z: f64,
    /// Solid below `z` (bottom plate) or above it (top plate).
    below: bool,
}

/// Analytic solid surfaces in the lattice frame of one grid (see the module doc).
#[derive(Debug, Clone)]
pub struct SolidSurfaces {
    /// Sample grid shape (the voxel image the surfaces belong to).
    shape: [usize; 3],
    /// Sphere images: centre (lattice units) and radius.
    spheres: Vec<[f64; 4]>,
    plates: Vec<Plate>,
    /// Uniform bins of edge `bin` over [−1, n + 1] per axis; each lists the spheres whose
    /// bounding box overlaps it.
    bin: f64,
    bins_shape: [usize; 3],
    bins: Vec<Vec<u32>>,
}

impl SolidSurfaces {
    /// Spheres given in metres (`(centre, radius)`) on the lattice of `grid`; images are added
    /// along the axes where `periodic_geometry` is true, with the grid's own period (n h, as
    /// [`crate::pore::voxelise`] wraps).
    pub fn from_spheres(
        grid: &VoxelGrid,
        spheres_m: &[([f64; 3], f64)],
        periodic_geometry: [bool; 3],
    ) -> Self {
        let h = grid.voxel_size_m;
        let shape = grid.shape;
        let mut images = Vec::new();
        for (c, r) in spheres_m {
            let c = [0, 1, 2].map(|a| (c[a] - grid.origin_m[a]) / h);
            let r = r / h;
            let shifts = |a: usize| -> Vec<f64> {
                let n = shape[a] as f64;
                if !periodic_geometry[a] {
                    return vec![0.0];
                }
                let reach = (r / n).ceil() as i64 + 1;
                (-reach..=reach)
                    .map(|m| m as f64 * n)
                    .filter(|s| c[a] + s + r >= -1.0 && c[a] + s - r <= n + 1.0)
                    .collect()
            };
            for sx in shifts(0) {
                for sy in shifts(1) {
                    for sz in shifts(2) {
                        images.push([c[0] + sx, c[1] + sy, c[2] + sz, r]);
                    }
                }
            }
        }
        Self::build(shape, images, Vec::new())
    }

    /// The spheres of a packing (clump sub-spheres included) on the lattice of `grid` (the bed
    /// grid of [`crate::pore::voxelise`], or that grid with plate layers from
    /// [`crate::pore::plates::with_plate_walls`]); periodic in x and y. With `plates` the
    /// bottom and top plates are solid half-spaces: the bottom at `bottom_z_m`, the top at
    /// `top_z_m` or at the top of the voxel bed if that is lower (the grid has no fluid cells
    /// above it to open).
    pub fn from_packing(packing: &Packing, grid: &VoxelGrid, plates: bool) -> Self {
        let spheres: Vec<([f64; 3], f64)> = packing
            .spheres
            .iter()
            .map(|s| (s.position_m, s.radius_m))
            .collect();
        let mut out = Self::from_spheres(grid, &spheres, [true, true, false]);
        if plates {
            let h = grid.voxel_size_m;
            let bottom = (packing.bottom_z_m - grid.origin_m[2]) / h;
            let nz_bed = crate::pore::voxelise::grid_shape(packing, h).0[2] as f64;
            let top = ((packing.top_z_m - grid.origin_m[2]) / h).min(bottom + nz_bed);
            out.plates = vec![
                Plate {
                    z: bottom,
                    below: true,
                },
                Plate {
                    z: top,
                    below: false,
                },
            ];
        }
        out
    }

    fn build(shape: [usize; 3], spheres: Vec<[f64; 4]>, plates: Vec<Plate>) -> Self {
        let rmax = spheres.iter().map(|s| s[3]).fold(0.0f64, f64::max);
        // Bins about one sphere diameter wide (at least 2 voxels): each sphere lands in ≤ 8
        // bins, a unit segment touches ≤ 2.
        let bin = (2.0 * rmax).max(2.0);
        let bins_shape = shape.map(|n| ((n as f64 + 2.0) / bin).ceil() as usize + 1);
        let mut bins = vec![Vec::new(); bins_shape.iter().product()];
        let clampi = |v: f64, a: usize| -> usize {
            (((v + 1.0) / bin).floor().max(0.0) as usize).min(bins_shape[a] - 1)
        };
        for (id, s) in spheres.iter().enumerate() {
            let lo = [0, 1, 2].map(|a| clampi(s[a] - s[3], a));
            let hi = [0, 1, 2].map(|a| clampi(s[a] + s[3], a));
            for k in lo[2]..=hi[2] {
                for j in lo[1]..=hi[1] {
                    for i in lo[0]..=hi[0] {
                        bins[i + bins_shape[0] * (j + bins_shape[1] * k)].push(id as u32);
                    }
                }
            }
        }
        SolidSurfaces {
            shape,
            spheres,
            plates,
            bin,
            bins_shape,
            bins,
        }
    }

    /// Shape of the grid the surfaces were built for.
    pub fn shape(&self) -> [usize; 3] {
        self.shape
    }

    fn bin_of(&self, p: [f64; 3]) -> usize {
        let idx = [0, 1, 2].map(|a| {
            (((p[a] + 1.0) / self.bin).floor().max(0.0) as usize).min(self.bins_shape[a] - 1)
        });
        idx[0] + self.bins_shape[0] * (idx[1] + self.bins_shape[1] * idx[2])
    }

    /// First entry into the solid of the piece `p0 + s t e_axis`, t ∈ [t0, t1] (sample
    /// frame, p0 the point at t = 0), or `None`. Returns `Some(t0)` when the piece starts in
    /// the solid.
    fn first_entry(&self, p0: [f64; 3], axis: usize, s: f64, t0: f64, t1: f64) -> Option<f64> {
        let mut best: Option<f64> = None;
        let mut take = |t: f64| {
            if best.is_none_or(|b| t < b) {
                best = Some(t);
            }
        };
        let mut a = p0;
        a[axis] += s * t0;
        let mut b = p0;
        b[axis] += s * t1;
        let (ba, bb) = (self.bin_of(a), self.bin_of(b));
        let lists: &[usize] = if ba == bb { &[ba][..] } else { &[ba, bb][..] };
        for &bi in lists {
            for &id in &self.bins[bi] {
                let [cx, cy, cz, r] = self.spheres[id as usize];
                let c = [cx, cy, cz];
                let mut perp2 = 0.0;
                for q in 0..3 {
                    if q != axis {
                        perp2 += (p0[q] - c[q]) * (p0[q] - c[q]);
                    }
                }
                let w2 = r * r - perp2;
                if w2 <= 0.0 {
                    continue;
                }
                let w = w2.sqrt();
                let d = s * (c[axis] - p0[axis]);
                let (enter, leave) = (d - w, d + w);
                if leave <= t0 || enter > t1 {
                    continue;
                }
                take(enter.max(t0));
            }
        }
        for pl in &self.plates {
            if axis == 2 {
                // z(t) = p0z + s t; solid where z < pl.z (below) or z > pl.z.
                let t_cross = s * (pl.z - p0[2]);
                let solid_at = |t: f64| {
                    let z = p0[2] + s * t;
                    if pl.below {
                        z < pl.z
                    } else {
                        z > pl.z
                    }
                };
                if solid_at(t0) {
                    take(t0);
                } else if t_cross > t0 && t_cross <= t1 && solid_at(t1) {
                    take(t_cross);
                }
            } else {
                let z = p0[2];
                if (pl.below && z < pl.z) || (!pl.below && z > pl.z) {
                    take(t0);
                }
            }
        }
        best
    }

    /// θ of the stencil arm from `node` (solver coordinates, lattice units: a face of
    /// component `c` at index `f` sits at `f[c]` along `c` and `f[b] + ½` along the others)
    /// one spacing along `axis` up (`up`) or down. See [`Crossing`].
    pub fn crossing(
        &self,
        frame: &SegmentFrame,
        node: [f64; 3],
        axis: usize,
        up: bool,
    ) -> Crossing {
        let s = if up { 1.0 } else { -1.0 };
        let mut p0 = node;
        // Sample-frame interval of t (along `axis`) where solid may exist, per open axis.
        let mut t_lo = 0.0f64;
        let mut t_hi = 1.0f64;
        if let Some((oa, res)) = frame.open_axis {
            p0[oa] -= res as f64;
            let n = self.shape[oa] as f64;
            if oa == axis {
                // Points p0 + s t inside [0, n].
                let (ta, tb) = if up {
                    (-p0[oa], n - p0[oa])
                } else {
                    (p0[oa] - n, p0[oa])
                };
                t_lo = t_lo.max(ta);
                t_hi = t_hi.min(tb);
            } else if p0[oa] < 0.0 || p0[oa] > n {
                return Crossing::Missed;
            }
        }
        if t_lo > t_hi {
            return Crossing::Missed;
        }
        // Split at the periodic seam of `axis` (a unit segment crosses it at most once).
        let n = self.shape[axis] as f64;
        let mut pieces: Vec<([f64; 3], f64, f64)> = Vec::with_capacity(2);
        let end = p0[axis] + s;
        if frame.periodic[axis] && (end > n || end < 0.0) {
            let t_seam = if up { n - p0[axis] } else { p0[axis] };
            let mut shifted = p0;
            shifted[axis] -= s * n;
            pieces.push((p0, t_lo, t_hi.min(t_seam)));
            pieces.push((shifted, t_lo.max(t_seam), t_hi));
        } else {
            pieces.push((p0, t_lo, t_hi));
        }
        let mut first: Option<f64> = None;
        for (q, a, b) in pieces {
            if a > b {
                continue;
            }
            if let Some(t) = self.first_entry(q, axis, s, a, b) {
                if first.is_none_or(|f| t < f) {
                    first = Some(t);
                }
            }
        }
        match first {
            None => Crossing::Missed,
            Some(t) if t <= 0.0 => Crossing::Inside,
            Some(t) => Crossing::At(t),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(n: usize) -> VoxelGrid {
        VoxelGrid::new_pore([n, n, n], 1.0)
    }

    const PERIODIC: SegmentFrame = SegmentFrame {
        periodic: [true; 3],
        open_axis: None,
    };

    #[test]
    fn sphere_crossing_along_each_axis_and_direction() {
        let g = grid(10);
        let s = SolidSurfaces::from_spheres(&g, &[([5.0, 5.0, 5.0], 2.0)], [true; 3]);
        // x-face node at (2.5, 5.5, 5.5): perpendicular offset 0.5 in y and z along x.
        let node = [2.5, 5.5, 5.5];
        let w = (4.0f64 - 0.5).sqrt();
        match s.crossing(&PERIODIC, node, 0, true) {
            Crossing::At(t) => assert!((t - (5.0 - w - 2.5)).abs() < 1e-12, "{t}"),
            c => panic!("{c:?}"),
        }
        assert_eq!(s.crossing(&PERIODIC, node, 0, false), Crossing::Missed);
        assert_eq!(
            s.crossing(&PERIODIC, [5.0, 5.0, 5.0], 1, true),
            Crossing::Inside
        );
        // Down along z from above the sphere.
        match s.crossing(&PERIODIC, [5.0, 5.0, 7.5], 2, false) {
            Crossing::At(t) => assert!((t - 0.5).abs() < 1e-12, "{t}"),
            c => panic!("{c:?}"),
        }
    }

    #[test]
    fn periodic_images_and_seam() {
        let g = grid(10);
        // Sphere centred on the x = 0 seam: its image at x = 10 is hit from x = 9.5 upwards.
        let s = SolidSurfaces::from_spheres(&g, &[([0.0, 5.0, 5.0], 0.2)], [true; 3]);
        match s.crossing(&PERIODIC, [9.5, 5.0, 5.0], 0, true) {
            Crossing::At(t) => assert!((t - 0.3).abs() < 1e-9, "{t}"),
            c => panic!("{c:?}"),
        }
        // Without geometric periodicity the sphere has no image, but the solver wraps the
        // segment from 9.5 to 10.5 onto 0 … 0.5, where the sphere is: θ = 0.5.
        let s = SolidSurfaces::from_spheres(&g, &[([0.0, 5.0, 5.0], 0.2)], [false; 3]);
        match s.crossing(&PERIODIC, [9.5, 5.0, 5.0], 0, true) {
            Crossing::At(t) => assert!((t - 0.5).abs() < 1e-12, "{t}"),
            c => panic!("{c:?}"),
        }
        // An open (inlet-outlet) x axis with 2 reservoir layers: no wrap, no solid outside.
        let open = SegmentFrame {
            periodic: [false, true, true],
            open_axis: Some((0, 2)),
        };
        assert_eq!(
            s.crossing(&open, [11.5, 5.0, 5.0], 0, true),
            Crossing::Missed
        );
        // From the low reservoir into the sample: the sphere is cut at the sample face x = 0.
        match s.crossing(&open, [1.5, 5.0, 5.0], 0, true) {
            Crossing::At(t) => assert!((t - 0.5).abs() < 1e-12, "{t}"),
            c => panic!("{c:?}"),
        }
    }

    #[test]
    fn plates_are_half_spaces() {
        let mut g = grid(10);
        g.origin_m = [0.0, 0.0, -1.0];
        let p = Packing::of_spheres("test", [10.0, 10.0, 8.0], 7.7, vec![]);
        // Bed of round(7.7) = 8 voxels, plate layers at k = 0 and k = 9; the real top plate
        // at lattice z = 8.7 is below the bed top (9), so it is used.
        let s = SolidSurfaces::from_packing(&p, &g, true);
        match s.crossing(&PERIODIC, [5.5, 5.5, 8.0], 2, true) {
            Crossing::At(t) => assert!((t - 0.7).abs() < 1e-12, "{t}"),
            c => panic!("{c:?}"),
        }
        match s.crossing(&PERIODIC, [5.5, 5.5, 1.5], 2, false) {
            Crossing::At(t) => assert!((t - 0.5).abs() < 1e-12, "{t}"),
            c => panic!("{c:?}"),
        }
        assert_eq!(
            s.crossing(&PERIODIC, [5.5, 5.5, 9.0], 0, true),
            Crossing::Inside
        );
        assert_eq!(
            s.crossing(&PERIODIC, [5.5, 5.5, 5.0], 0, true),
            Crossing::Missed
        );
    }
}
