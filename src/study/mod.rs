//! Study directories: many ordinary run directories (cases × realisations)
//! prepared, run, watched and collected as one.
//!
//! - [`index`]: `study.json` ([`index::StudyIndex`]), the members and their seeds.
//! - [`file`]: study files (`[study]`, `[[case]]`, `[slurm]`) expanded into member cases.
//! - [`prepare`]: `calsim prepare CASE --realisations N` and `calsim prepare STUDY.toml`.
//! - [`executor_local`]: members concurrently on this machine, within the cores and memory.
//! - [`executor_slurm`]: one Slurm job array per stage, per-task dependencies, reconnecting re-runs;
//!   [`slurm_jobs`]: the arrays it submitted (`slurm/jobs.json`); [`slurm_queue`]: squeue's
//!   states of an array, and the reasons after which Slurm never starts a task;
//!   [`slurm_fit`]: `sinfo`'s check that a task's CPUs fit on a node and its time in the
//!   partition's limit; [`slurm_time`]: Slurm's time strings.
//! - [`status`]: every member's items, with the Slurm task behind each ([`slurm_status`]).
//! - [`collect`](mod@collect): each member's results, then [`aggregate`]: one table
//!   with a row per member and degree, and mean / std / 95 % interval per property
//!   (the Student-t quantile in [`stats`]).
//! - [`archive`]: archive a study directory; reproduce one from its archive.

pub mod aggregate;
pub mod archive;
pub mod collect;
pub mod executor_local;
pub mod executor_slurm;
pub mod file;
pub mod index;
pub mod prepare;
pub mod slurm_fit;
pub mod slurm_jobs;
pub mod slurm_queue;
pub mod slurm_status;
pub mod slurm_time;
pub mod stats;
pub mod status;

pub use index::{StudyDir, StudyIndex};
