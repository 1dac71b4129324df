//! Transport properties per direction: the pinned `calsim transport --json` shape.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Transport properties along one direction (pinned keys first, extras after).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct DirectionTransport {
    /// Pore fraction of voxels connected across the domain in this direction.
    pub connected_porosity: f64,
    /// Darcy permeability with the superficial velocity (m²); 0 when no path percolates.
    pub permeability_m2: f64,
    /// Flux-weighted mean streamline length over the straight length (seed eq. 21).
    pub tortuosity_streamline: Option<f64>,
    /// ⟨|u|⟩ / ⟨u_i⟩ over the pore cells (Duda et al. 2011).
    pub tortuosity_hydraulic: Option<f64>,
    /// Diffusive tortuosity factor, D_eff = D ε / τ_f (TauFactor/PyBaMM sense).
    pub tortuosity_factor: Option<f64>,
    /// "native" or "openfoam".
    pub solver: String,
    /// Fluid cells in the solve.
    pub cells: usize,
    /// Solver iterations.
    pub iterations: usize,
    pub converged: bool,
    pub wall_s: f64,
    /// The same numbers in the bulk of a bed (runs only; `calsim transport` on an image has
    /// none): the interior layers away from both plates, see `crate::metrics::bulk`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bulk: Option<BulkTransport>,
    /// Everything else an engine wants to report (boundary condition, stalled
    /// streamline fraction, residuals, effective transport ε/τ, ...).
    #[serde(default, flatten)]
    pub extra: BTreeMap<String, serde_json::Value>,
}

/// Transport properties of one image in every requested direction.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TransportReport {
    pub shape: [usize; 3],
    pub voxel_size_m: f64,
    pub porosity: f64,
    /// Keyed "x", "y", "z".
    pub directions: BTreeMap<String, DirectionTransport>,
}

/// Transport numbers of one direction measured in a bed's bulk region, with the resolution
/// estimate of the permeability from a companion solve on a grid twice as coarse.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct BulkTransport {
    /// The region: bed-grid z layers `[first, end)`, heights above the bottom plate (m).
    pub z_layers: [usize; 2],
    pub z_lo_m: f64,
    pub z_hi_m: f64,
    /// Thickness in particle diameters.
    pub thickness_diameters: f64,
    /// Pore fraction of the region's voxels.
    pub porosity: f64,
    /// Fraction of the region's voxels in the percolating pore space of this direction.
    pub connected_porosity: Option<f64>,
    /// Superficial Darcy permeability of the region (m²).
    pub permeability_m2: Option<f64>,
    pub tortuosity_streamline: Option<f64>,
    pub tortuosity_hydraulic: Option<f64>,
    pub tortuosity_factor: Option<f64>,
    /// Bulk permeability of the companion solve (voxel `coarse_voxel_size_m`).
    pub permeability_coarse_m2: Option<f64>,
    pub coarse_voxel_size_m: Option<f64>,
    /// Richardson extrapolation of the two permeabilities with order `convergence_order`.
    pub permeability_extrapolated_m2: Option<f64>,
    pub convergence_order: Option<f64>,
    /// Estimated relative error of `permeability_m2`: |K − K_extrapolated| / K_extrapolated.
    pub permeability_rel_error: Option<f64>,
    /// `permeability_rel_error` ≤ the case's `[flow] target_rel_error`.
    pub resolved: Option<bool>,
    /// Why a number is missing (too thin a region, no companion solve, ...).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
}
