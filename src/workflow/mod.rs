//! Run directories, stages, manifests and locks: `prepare`, `run`, `status`.
//!
//! - [`rundir`]: paths inside a run directory.
//! - [`plan`]: `plan.json`, the stages and their items.
//! - [`prepare`]: validate a case and write the run directory.
//! - [`run`]: the stage loop with skip-if-current and `--jobs` workers.
//! - [`crossval`]: `calsim crossval` (the other engine on the same inputs).
//! - [`engines`]: glue from stages to the engines of each stage.
//! - [`flow_item`]: one flow item: confined and bulk numbers, and the resolution estimate.
//! - [`manifest`]: manifests, failure records, hashing, atomic writes.
//! - [`lock`]: one `calsim run` per directory.
//! - [`dem_estimate`]: the bed height and DEM work of a case, before it runs.
//! - [`status`]: the done / pending / failed table.
//! - [`progress`]: progress bars.

pub mod crossval;
pub mod dem_estimate;
pub mod engines;
pub mod flow_item;
pub mod lock;
pub mod manifest;
pub mod plan;
pub mod prepare;
pub mod progress;
pub mod reproduce;
pub mod run;
pub mod rundir;
pub mod status;

pub use plan::Stage;
pub use rundir::{format_degree, RunDir};
