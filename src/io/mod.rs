//! File formats.
//!
//! - [`image`]: 3D images for `calsim transport` (`.npy`, `.tif` stacks, `.raw`).
//! - [`openfoam`]: OpenFOAM mesh and field files (writer and reader).
//! - [`liggghts_dump`]: LIGGGHTS `dump custom` files, streamed.
//! - [`vtk`]: VTK XML output for ParaView (particles, images, fields, collections).
//! - [`user_file`]: opening a file the user named, with a wrong path reported as bad input.
//! - [`output_path`]: output paths checked before any work (kind and writability).

pub mod image;
pub mod liggghts_dump;
pub mod openfoam;
pub mod output_path;
pub mod user_file;
pub mod vtk;
