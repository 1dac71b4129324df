//! What the pore stage reports for one calendering degree (`RUNDIR/pore/<deg>/pore.json`).

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Porosities of one packing's pore space.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PoreSummary {
    pub degree_pct: f64,
    /// Bed height between the plates.
    pub bed_height_m: f64,
    /// Geometric porosity of the continuum packing (overlaps counted once).
    pub porosity: f64,
    /// Pore fraction of the voxel image.
    pub porosity_voxel: f64,
    /// Pore fraction connected across the domain, keyed "x", "y", "z".
    pub connected_porosity: BTreeMap<String, f64>,
    pub shape: [usize; 3],
    pub voxel_size_m: f64,
    /// How the geometric porosity was computed (method and its tolerance).
    #[serde(default)]
    pub porosity_method: String,
    /// The bed's bulk region (where the headline transport numbers are measured).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bulk: Option<super::BulkRegion>,
    /// Pore fraction of every z layer of the voxel image, bottom plate first.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub porosity_profile: Vec<f64>,
}
