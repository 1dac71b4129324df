//! The case file (TOML, `schema = 1`): what a run computes.
//!
//! - [`schema`]: the serde types with the seed's defaults ([`Case`] and its sections).
//! - [`load`]: reading a file: syntax, schema version, types, then [`validate`].
//! - [`validate`]: range and physics checks — errors and warnings naming the field.
//! - [`spans`]: dotted field paths ↔ line numbers in the file.
//! - [`particles`]: particle-size arithmetic shared by the engines (sampling, Sauter mean).
//! - [`presets`]: the built-in cases and the fully commented file `calsim init` writes.
//! - [`cell`]: the `[cell]` block (cell-model stage).
//! - [`resolution`]: the voxel a case needs for its bulk permeability target (the forecast
//!   `prepare` warns with).
//! - [`resolved`]: `case.resolved.toml` (every default filled in) and the case hash.

pub mod cell;
pub mod load;
pub mod particles;
pub mod presets;
pub mod resolution;
pub mod resolved;
pub mod schema;
pub mod spans;
pub mod validate;

pub use load::{load_case, parse_case, LoadedCase};
pub use schema::*;
