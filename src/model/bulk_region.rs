//! The bulk region of a bed: the interior z layers where the headline transport numbers are
//! measured (chosen by `crate::pore::bulk`; the definition is in `docs/bulk.md`).

use serde::{Deserialize, Serialize};

/// The interior layers of a bed grid, away from both plates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BulkRegion {
    /// Bed-grid z layers `[first, end)` of the region (layer 0 touches the bottom plate).
    pub z_layers: [usize; 2],
    /// Height of the region's ends above the bottom plate (m).
    pub z_lo_m: f64,
    pub z_hi_m: f64,
    /// The particle diameter the rule is measured in (m): Sauter mean; for ellipsoids the
    /// diameter of the sphere of equal volume.
    pub diameter_m: f64,
    /// Thickness in particle diameters.
    pub thickness_diameters: f64,
    /// Layers left out next to each plate, in particle diameters.
    pub margin_diameters: f64,
    /// Pore fraction of the region's voxels.
    pub porosity: f64,
    /// Why the region is too thin for a bulk number (None: numbers are reported).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub too_thin: Option<String>,
}

impl BulkRegion {
    /// The region's bed-grid layers as a range.
    pub fn layers(&self) -> std::ops::Range<usize> {
        self.z_layers[0]..self.z_layers[1]
    }

    /// The same layers shifted by `offset` (the solve grid's layers below the bed: a plate
    /// wall layer or an inlet reservoir).
    pub fn shifted(&self, offset: usize) -> std::ops::Range<usize> {
        self.z_layers[0] + offset..self.z_layers[1] + offset
    }
}
