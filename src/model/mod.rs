//! Data shared between stages and between the native and external engines.
//!
//! - [`Axis`]: x, y, z.
//! - [`packing`]: [`Packing`] — one DEM snapshot (spheres, rigid bodies, plates, box).
//! - [`voxel`]: [`VoxelGrid`] — a 3D solid/pore image with its voxel size.
//! - [`bulk_region`]: [`BulkRegion`] — the interior layers of a bed where bulk numbers are measured.
//! - [`flow_field`]: [`FlowField`] — a solved Stokes field on the voxel grid (face velocities).
//! - [`transport`]: per-direction transport results ([`DirectionTransport`], [`TransportReport`]).
//! - [`streamline`]: [`Streamline`] — one traced path through a flow field.
//! - [`degree`]: [`format_degree`] — a calendering degree as written in paths and item names.
//! - [`cell_result`]: [`CellResult`] — one discharge of the cell model at one degree.
//! - [`clump`]: the multi-sphere layout of an ellipsoid, shared by both DEM engines.
//! - [`stage_record`]: the `manifest.json` / `failure.json` records of stage items.
//! - [`memory`]: the memory a voxel grid needs and whether this machine has it.
//! - [`physical_range`]: the voxel sizes, viscosities, densities and Reynolds numbers a flow
//!   solve accepts (beyond them its SI scaling over- or underflows).
//!
//! SI units throughout.

pub mod bulk_region;
pub mod cell_result;
pub mod clump;
pub mod degree;
pub mod flow_field;
pub mod flow_solver;
pub mod memory;
pub mod packing;
pub mod physical_range;
pub mod pore_summary;
pub mod stage_record;
pub mod streamline;
pub mod transport;
pub mod voxel;

pub use bulk_region::BulkRegion;
pub use cell_result::{CathodeUsed, CellResult, ThermalUsed};
pub use clump::{ClumpLayout, SubSphere};
pub use degree::format_degree;
pub use flow_field::{FlowBoundary, FlowField};
pub use flow_solver::{BoundaryKind, FlowRequest, FlowSolveInfo, FlowSolver};
pub use packing::{Body, Packing, Sphere};
pub use pore_summary::PoreSummary;
pub use streamline::Streamline;
pub use transport::{BulkTransport, DirectionTransport, TransportReport};
pub use voxel::VoxelGrid;

use serde::{Deserialize, Serialize};

/// A Cartesian axis; also a flow direction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    X,
    Y,
    Z,
}

impl Axis {
    /// All three axes in order.
    pub const ALL: [Axis; 3] = [Axis::X, Axis::Y, Axis::Z];

    /// 0, 1, 2 for x, y, z.
    pub fn index(self) -> usize {
        self as usize
    }

    /// The axis with index 0, 1 or 2.
    pub fn from_index(i: usize) -> Option<Axis> {
        Axis::ALL.get(i).copied()
    }

    /// "x", "y" or "z".
    pub fn name(self) -> &'static str {
        match self {
            Axis::X => "x",
            Axis::Y => "y",
            Axis::Z => "z",
        }
    }

    /// Doubled name used for tensor components in result columns ("xx", "yy", "zz").
    pub fn component(self) -> &'static str {
        match self {
            Axis::X => "xx",
            Axis::Y => "yy",
            Axis::Z => "zz",
        }
    }

    /// Parse "x", "y" or "z" (case-insensitive).
    pub fn parse(s: &str) -> Option<Axis> {
        match s.trim().to_ascii_lowercase().as_str() {
            "x" => Some(Axis::X),
            "y" => Some(Axis::Y),
            "z" => Some(Axis::Z),
            _ => None,
        }
    }
}

impl std::fmt::Display for Axis {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
