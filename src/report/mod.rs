//! Results tables, plots, cross-validation and archives: the
//! user-facing end of `calsim prepare / run / collect`.
//!
//! - [`rundir`]: reading a (partly) finished run directory ([`rundir::RunData`]).
//! - [`results`]: [`results::ResultRow`], `results.csv` (pinned columns), `results.json`, `summary.md`.
//! - [`methods`]: the methods block and every stage's warnings and notes ([`methods::methods`]).
//! - [`plots`]: the seed's figures (porosity, τ, K, inclination vs degree; plate pressure vs strain).
//! - [`profile`]: the planar porosity profile along z (`porosity_profile.csv` and its figure).
//! - [`collect`](mod@collect): [`collect()`] — all of the above plus VTK (`crate::io::vtk`) for ParaView.
//! - [`crossval`]: native vs external comparison table and its documented tolerances.
//! - [`study_plots`]: a study's figures with 95 % error bars over realisations.
//! - [`archive`]: `.tar.zst` archives with a blake3 hash list; [`verify`](mod@verify) checks one,
//!   [`reproduce`] compares a re-run with it.
//!
//! Running engines is the workflow's job; these functions read and write files only.

pub mod archive;
pub mod collect;
pub mod crossval;
pub mod methods;
pub mod plots;
pub mod profile;
pub mod reproduce;
pub mod results;
pub mod rundir;
pub mod study_plots;
pub mod verify;

pub use collect::{collect, CollectInfo};
pub use results::{ResultRow, PINNED_COLUMNS};
