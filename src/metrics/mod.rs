//! Transport metrics computed from a solved [`crate::model::FlowField`], the same way for
//! both flow engines (native voxel Stokes and OpenFOAM).
//!
//! - [`permeability`]: Darcy permeability with the superficial velocity (seed eq. 22).
//! - [`tracer`]: streamline (geometric) tortuosity by Pollock's semi-analytic tracer on the
//!   face velocities, across periodic boundaries (seed eq. 21).
//! - [`bulk`]: the same numbers measured inside the bulk window of a bed (z layers away from
//!   both plates): permeability, hydraulic tortuosity, diffusive factor, connected porosity.
//! - [`hydraulic`]: hydraulic tortuosity ⟨|u|⟩/⟨u_i⟩ over the pore cells (Duda et al. 2011).
//! - [`transport`]: one image → connected pore space → solve per direction → the pinned
//!   [`crate::model::TransportReport`] (`calsim transport`).

pub mod bulk;
pub mod hydraulic;
pub mod permeability;
pub mod tracer;
pub mod transport;
