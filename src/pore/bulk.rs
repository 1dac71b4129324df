//! The bed's bulk: the interior layers away from both plates, and the planar porosity profile
//! along z that shows why the edges are left out.
//!
//! A bed between two flat plates has loose layers at its edges: the planar porosity tends to 1
//! at a flat wall, and at 0 % the top plate rests on the highest particle, so the top one or two
//! diameters are looser still. Flow along the bed runs mostly through those layers, and flow
//! through it sees them as entrance and exit resistances. The headline transport numbers are
//! therefore measured in the bulk:
//!
//! - [`BulkRule`]: leave `margin_diameters` × d (the Sauter mean diameter) next to each plate;
//!   the rest is the bulk. It is reported only when it is at least `min_thickness_diameters`
//!   × d thick (a thinner window measures one layer of particles, not a material).
//! - [`bulk_layers`]: that rule on a bed's voxel grid, as a [`BulkRegion`].
//! - [`planar_porosity`]: pore fraction of every z layer of a grid (the profile).
//!
//! The margins are justified by the measured profiles in `docs/bulk.md`.

use crate::model::{BulkRegion, VoxelGrid};

/// How the bulk region of a bed is chosen (see the module doc).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BulkRule {
    /// Layers left out next to each plate, in particle diameters (Sauter mean).
    pub margin_diameters: f64,
    /// Thinnest bulk region that gets numbers, in particle diameters.
    pub min_thickness_diameters: f64,
}

impl Default for BulkRule {
    fn default() -> Self {
        BulkRule {
            margin_diameters: 1.0,
            min_thickness_diameters: 1.5,
        }
    }
}

/// The bulk region of a bed grid (z layers `0..nz` between the plates) for particles of
/// (Sauter mean) diameter `diameter_m`.
pub fn bulk_layers(grid: &VoxelGrid, diameter_m: f64, rule: &BulkRule) -> BulkRegion {
    let nz = grid.shape[2];
    let h = grid.voxel_size_m;
    let margin = ((rule.margin_diameters * diameter_m / h).round() as usize).min(nz / 2);
    let layers = margin..nz - margin;
    let thickness_m = layers.len() as f64 * h;
    let thickness_diameters = if diameter_m > 0.0 {
        thickness_m / diameter_m
    } else {
        0.0
    };
    let too_thin = (thickness_diameters < rule.min_thickness_diameters).then(|| {
        format!(
            "the bulk region is {:.1} µm = {:.2} particle diameters thick (the bed is {:.1} µm, {:.1} diameters are left out next to each plate), below the {:.1} diameters a bulk number needs; for bulk numbers use a taller bed (raise particles.count, and box.height_um if it is set)",
            thickness_m * 1e6,
            thickness_diameters,
            nz as f64 * h * 1e6,
            rule.margin_diameters,
            rule.min_thickness_diameters
        )
    });
    BulkRegion {
        z_layers: [layers.start, layers.end],
        z_lo_m: layers.start as f64 * h,
        z_hi_m: layers.end as f64 * h,
        diameter_m,
        thickness_diameters,
        margin_diameters: rule.margin_diameters,
        porosity: layer_range_porosity(grid, layers.clone()),
        too_thin,
    }
}

/// Pore fraction of each z layer of `grid` (index = layer).
pub fn planar_porosity(grid: &VoxelGrid) -> Vec<f64> {
    let [nx, ny, nz] = grid.shape;
    let plane = nx * ny;
    (0..nz)
        .map(|k| {
            let layer = &grid.solid[k * plane..(k + 1) * plane];
            layer.iter().filter(|s| !**s).count() as f64 / plane.max(1) as f64
        })
        .collect()
}

/// Pore fraction of z layers `layers` of `grid`.
fn layer_range_porosity(grid: &VoxelGrid, layers: std::ops::Range<usize>) -> f64 {
    let plane = grid.shape[0] * grid.shape[1];
    let cells = &grid.solid[layers.start * plane..layers.end * plane];
    if cells.is_empty() {
        return 0.0;
    }
    cells.iter().filter(|s| !**s).count() as f64 / cells.len() as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn margins_are_whole_layers_and_thin_beds_are_flagged() {
        let mut g = VoxelGrid::new_pore([4, 4, 40], 1e-6);
        // Bottom layer solid: the profile sees it.
        for i in 0..16 {
            g.solid[i] = true;
        }
        let p = planar_porosity(&g);
        assert_eq!(p.len(), 40);
        assert_eq!(p[0], 0.0);
        assert_eq!(p[1], 1.0);
        let rule = BulkRule::default();
        let b = bulk_layers(&g, 10e-6, &rule);
        assert_eq!(b.z_layers, [10, 30]);
        assert!((b.thickness_diameters - 2.0).abs() < 1e-12);
        assert!(b.too_thin.is_none());
        assert_eq!(b.porosity, 1.0);
        let thin = bulk_layers(&g, 16e-6, &rule);
        assert_eq!(thin.z_layers, [16, 24]);
        let why = thin.too_thin.expect("0.5 diameters is too thin");
        assert!(why.contains("particles.count"), "{why}");
    }
}
