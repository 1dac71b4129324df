//! External solvers and what they share.
//!
//! - [`tools`]: finding LIGGGHTS, OpenFOAM and PyBaMM; the skip-or-fail rule for tests.
//! - [`tool_versions`]: what `calsim doctor` reports (each tool's path and version).
//! - [`interrupt`]: Ctrl-C and SIGTERM: stop the run, stop a solver's process group.
//! - [`runner`]: running an external command with a log, a timeout and process-group kill.
//! - [`liggghts`]: the LIGGGHTS DEM engine (decks, runs, dump parsing).
//! - [`openfoam`]: the OpenFOAM engine (voxel polyMesh, simpleFoam, fields; laplacianFoam for
//!   the diffusive tortuosity factor).
//! - [`pybamm`]: the PyBaMM cell-model engine (scripts, runs, JSON output).

pub mod interrupt;
pub mod liggghts;
pub mod openfoam;
pub mod pybamm;
pub mod runner;
pub mod tool_versions;
pub mod tools;
