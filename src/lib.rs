//! calsim: how calendering changes the transport properties of Li-ion cathodes.
//!
//! The pipeline, one module per stage (see `README.md` and `DESIGN.md`):
//!
//! - [`case`]: the TOML case file (schema 1), defaults from the seed paper, validation, presets.
//! - [`model`]: data shared between stages and engines: [`model::Packing`], [`model::VoxelGrid`],
//!   [`model::FlowField`], transport results.
//! - [`dem`]: the native discrete-element engine (EEPA contacts, binder bonds, clumps, plates).
//! - [`engine`]: external solvers (LIGGGHTS, OpenFOAM, PyBaMM) and the process runner they share.
//! - [`pore`]: packing → voxel pore space, porosity, connectivity.
//! - [`flow`]: the native voxel Stokes and diffusion solvers.
//! - [`metrics`]: permeability, streamline tracer, tortuosities, inclination.
//! - [`cell`]: the native reduced cell model.
//! - [`workflow`]: run directories, stages, manifests, locks, prepare/run/status.
//! - [`io`]: file formats (images, dumps, OpenFOAM fields, VTK).
//! - [`report`]: results tables, plots, cross-validation, archives.
//! - [`study`]: study directories (cases × realisations): prepare, executors, status, aggregate.
//! - [`figure`]: the house style of every figure and its PNG/SVG renderer (panels, error bars).
//! - [`cli`]: command-line definitions (the binary in `main.rs` only parses and dispatches).
//! - [`huge_pages`]: the binary's global allocator (transparent huge pages for large blocks).
//!
//! The library never prints to stdout on its own and never exits; errors are
//! [`Error`] values whose [`Error::exit_code`] the binary maps to the process status.

pub mod case;
pub mod cell;
pub mod cli;
pub mod dem;
pub mod engine;
pub mod error;
pub mod figure;
pub mod flow;
pub mod huge_pages;
pub mod io;
pub mod metrics;
pub mod model;
pub mod pore;
pub mod report;
pub mod study;
pub mod workflow;

pub use error::{Error, Result};

/// The calsim version recorded in every manifest, resolved case and archive.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
