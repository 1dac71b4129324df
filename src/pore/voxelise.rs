//! Voxelisation of a packing's bed (seed eq. 20 evaluated on voxels).
//!
//! The grid spans x ∈ [0, box_x), y ∈ [0, box_y) and z between the plates. The
//! voxel edge is adjusted from the requested size so that a whole number of
//! voxels fits the x side exactly (the periodic seam then matches); y and z take
//! the nearest whole number of those voxels. A voxel is solid when its centre lies
//! inside any sphere or any periodic image of one in x and y. Sub-spheres of
//! clumps are listed as spheres, so clumps are covered.
//!
//! Before allocating, [`voxelise`] checks the grid against this machine's memory (the
//! native flow solve's need per voxel, [`crate::model::memory`]) and refuses a grid that
//! cannot be solved here, naming `pore.voxel_size_um` and a size that fits.

use crate::case::validate::fmt_num;
use crate::model::memory::{check_grid_voxels, physical_memory_bytes};
use crate::model::{Packing, VoxelGrid};
use crate::{Error, Result};

/// Voxel counts and the adjusted voxel edge for a packing at about `voxel_size_m`.
/// (Counts saturate at `usize::MAX` for absurd sizes; [`voxelise`] refuses those.)
pub fn grid_shape(packing: &Packing, voxel_size_m: f64) -> ([usize; 3], f64) {
    let lx = packing.box_m[0];
    let nx = ((lx / voxel_size_m).round() as usize).max(1);
    let h = lx / nx as f64;
    let ny = ((packing.box_m[1] / h).round() as usize).max(1);
    let nz = ((packing.bed_height_m() / h).round() as usize).max(1);
    ([nx, ny, nz], h)
}

/// Voxelise the bed of `packing` at (about) `voxel_size_m`; see the module doc.
///
/// `voxel_size_m` must be positive and the bed height positive (callers validate). A grid
/// whose flow solve would not fit this machine's memory is an [`Error::Usage`] (exit 2).
pub fn voxelise(packing: &Packing, voxel_size_m: f64) -> Result<VoxelGrid> {
    let (shape, h) = grid_shape(packing, voxel_size_m);
    let voxels = shape.iter().map(|&n| n as f64).product::<f64>();
    if let Some(total) = physical_memory_bytes() {
        if let Err(e) = check_grid_voxels(voxels, voxel_size_m * 1e6, total as f64) {
            return Err(Error::Usage(format!(
                "pore.voxel_size_um = {}: the bed of the {} % packing is {}×{}×{} voxels, {}; set it in the case file and run `calsim prepare --force`",
                fmt_num(voxel_size_m * 1e6),
                fmt_num(packing.degree_pct),
                shape[0],
                shape[1],
                shape[2],
                e.describe("this machine's")
            )));
        }
    }
    let [nx, ny, nz] = shape;
    let mut grid = VoxelGrid {
        shape,
        voxel_size_m: h,
        origin_m: [0.0, 0.0, packing.bottom_z_m],
        solid: vec![false; nx * ny * nz],
    };
    for sp in &packing.spheres {
        let r = sp.radius_m;
        let [cx, cy, cz] = sp.position_m;
        let cz = cz - packing.bottom_z_m;
        // Voxel index ranges (unwrapped in x, y) whose centres may lie inside.
        let range = |c: f64| {
            let lo = ((c - r) / h - 0.5).ceil() as i64;
            let hi = ((c + r) / h - 0.5).floor() as i64;
            (lo, hi)
        };
        let (k0, k1) = range(cz);
        let k0 = k0.max(0);
        let k1 = k1.min(nz as i64 - 1);
        let (j0, j1) = range(cy);
        let (i0, i1) = range(cx);
        for k in k0..=k1 {
            let z = (k as f64 + 0.5) * h - cz;
            let rz2 = r * r - z * z;
            if rz2 < 0.0 {
                continue;
            }
            for j in j0..=j1 {
                let y = (j as f64 + 0.5) * h - cy;
                let ryz2 = rz2 - y * y;
                if ryz2 < 0.0 {
                    continue;
                }
                let jw = wrap(j, ny);
                for i in i0..=i1 {
                    let x = (i as f64 + 0.5) * h - cx;
                    if x * x <= ryz2 {
                        let iw = wrap(i, nx);
                        let idx = iw + nx * (jw + ny * k as usize);
                        grid.solid[idx] = true;
                    }
                }
            }
        }
    }
    Ok(grid)
}

/// Periodic wrap of a voxel index.
fn wrap(i: i64, n: usize) -> usize {
    i.rem_euclid(n as i64) as usize
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Sphere;

    pub(crate) fn packing(spheres: Vec<([f64; 3], f64)>, side: f64, height: f64) -> Packing {
        let spheres = spheres.into_iter().enumerate();
        let spheres = spheres
            .map(|(i, (p, r))| Sphere::free(i as u64, p, r))
            .collect();
        Packing::of_spheres("test", [side, side, 2.0 * height], height, spheres)
    }

    #[test]
    fn sphere_volume_converges() {
        let r = 3e-6;
        let p = packing(vec![([5e-6, 5e-6, 5e-6], r)], 10e-6, 10e-6);
        let g = voxelise(&p, 0.125e-6).unwrap();
        let v = (1.0 - g.porosity()) * 1e-15;
        let exact = 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
        assert!((v / exact - 1.0).abs() < 5e-3, "{}", v / exact);
    }

    #[test]
    fn periodic_images_wrap_across_x_and_y() {
        // A sphere centred on the corner: four quarter... eight pieces in x, y
        // (cut by the bottom plate in z: half below is outside the bed).
        let r = 2e-6;
        let centred = packing(vec![([5e-6, 5e-6, 5e-6], r)], 10e-6, 10e-6);
        let corner = packing(vec![([0.0, 0.0, 5e-6], r)], 10e-6, 10e-6);
        let a = voxelise(&centred, 0.25e-6).unwrap();
        let b = voxelise(&corner, 0.25e-6).unwrap();
        let solid = |g: &VoxelGrid| g.solid.iter().filter(|s| **s).count();
        assert_eq!(solid(&a), solid(&b));
        assert!(b.solid[b.index(0, 0, 20)] && b.solid[b.index(39, 39, 20)]);
    }

    #[test]
    fn a_grid_beyond_the_memory_is_refused_before_allocating() {
        // 1e-12 m voxels: 1e7 per side, 1e21 voxels (the product overflows usize).
        let p = packing(vec![([5e-6, 5e-6, 5e-6], 2e-6)], 10e-6, 10e-6);
        let e = voxelise(&p, 1e-12).unwrap_err().to_string();
        assert!(e.contains("pore.voxel_size_um = 1e-6:"), "{e}");
        assert!(e.contains("use voxel_size_um ≥"), "{e}");
    }
}
