//! Packing → voxel pore space, porosity and connectivity (the `pore` stage).
//!
//! - [`voxelise`](voxelise::voxelise): the bed between the plates on a cubic grid, spheres and
//!   clump sub-spheres with their periodic images in x and y (seed eq. 20 on voxels).
//! - [`geometric_porosity`](porosity::geometric_porosity): porosity of the continuum packing,
//!   overlaps counted once (exact chords along z, refined midpoint rule in x-y to 1e-4).
//! - [`connected_fluid`](connectivity::connected_fluid): pore voxels that percolate across the
//!   domain along one axis (6-connectivity, periodic-aware; closed pores removed).
//! - [`bulk_layers`](bulk::bulk_layers): the bed's bulk region away from both plates, and the
//!   planar porosity profile along z ([`bulk::planar_porosity`]).
//! - [`summarise`](summary::summarise): all of the above as a [`crate::model::PoreSummary`].

pub mod bulk;
pub mod connectivity;
pub mod plates;
pub mod porosity;
pub mod summary;
pub mod voxelise;

pub use connectivity::{connected_fluid, connected_fluid_axes};
pub use porosity::geometric_porosity;
pub use summary::summarise;
pub use voxelise::voxelise;
