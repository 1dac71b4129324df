//! The pore stage's report for one packing: voxel and geometric porosity and the
//! connected porosity per direction.
//!
//! A packing is periodic in x and y and bounded by plates in z, so connectivity
//! along x and y uses periodic flow axes ([`PACKING_PERIODIC`]) and along z a
//! non-periodic one (inlet at the bottom plate, outlet at the top).

use super::{connected_fluid_axes, geometric_porosity, voxelise};
use crate::model::{Axis, Packing, PoreSummary, VoxelGrid};
use crate::Result;
use std::collections::BTreeMap;

/// Periodicity of a packing's voxel grid: x and y wrap, z is bounded by the plates.
pub const PACKING_PERIODIC: [bool; 3] = [true, true, false];

/// Voxelise `packing` and report its porosities (an error when the grid cannot fit, see
/// [`voxelise`]).
pub fn summarise(packing: &Packing, voxel_size_m: f64) -> Result<(PoreSummary, VoxelGrid)> {
    let grid = voxelise(packing, voxel_size_m)?;
    let (porosity, method) = geometric_porosity(packing);
    let mut connected = BTreeMap::new();
    // One flood fill for the three axes (the same masks as one fill per axis).
    let masks = connected_fluid_axes(&grid, &Axis::ALL, PACKING_PERIODIC);
    for (axis, mask) in Axis::ALL.into_iter().zip(masks) {
        let frac = if grid.is_empty() {
            0.0
        } else {
            mask.iter().filter(|v| **v).count() as f64 / grid.len() as f64
        };
        connected.insert(axis.name().to_string(), frac);
    }
    let summary = PoreSummary {
        degree_pct: packing.degree_pct,
        bed_height_m: packing.bed_height_m(),
        porosity,
        porosity_voxel: grid.porosity(),
        connected_porosity: connected,
        shape: grid.shape,
        voxel_size_m: grid.voxel_size_m,
        porosity_method: method,
        bulk: None,
        porosity_profile: super::bulk::planar_porosity(&grid),
    };
    Ok((summary, grid))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Sphere;

    #[test]
    fn simple_cubic_cell_summary() {
        // One sphere of radius 0.4 L in a periodic cell (touching nothing): all
        // the pore is connected in x and y; in z it spans plate to plate too.
        let l = 10e-6;
        let r = 0.4 * l;
        let sphere = Sphere::free(0, [0.5 * l; 3], r);
        let mut p = Packing::of_spheres("test", [l, l, l], l, vec![sphere]);
        p.degree_pct = 10.0;
        let (s, g) = summarise(&p, l / 40.0).unwrap();
        assert_eq!(g.shape, [40, 40, 40]);
        let exact = 1.0 - 4.0 / 3.0 * std::f64::consts::PI * 0.4f64.powi(3);
        assert!((s.porosity - exact).abs() < 1e-4, "{s:?}");
        assert!((s.porosity_voxel - exact).abs() < 5e-3, "{s:?}");
        for d in ["x", "y", "z"] {
            assert!(
                (s.connected_porosity[d] - s.porosity_voxel).abs() < 1e-12,
                "{s:?}"
            );
        }
        assert!(s.porosity_method.contains("column integration"));
    }
}
