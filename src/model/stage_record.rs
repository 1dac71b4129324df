//! What a finished or failed stage item leaves on disk, shared by the workflow
//! (which writes and checks these records) and the report (which reads them
//! from runs that may be partly finished or written by an older calsim).
//!
//! - [`Manifest`] (`manifest.json`): a finished item — inputs' hashes, engine and
//!   version, command, timing. Written last, so its presence means "done".
//! - [`Failure`] (`failure.json`): a failed item — the error and, when an external
//!   solver failed, its log.
//!
//! Both read permissively (`#[serde(default)]`): a field a record lacks takes
//! its default, and such a record never counts as current because its inputs
//! and engine cannot match.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// File name of a manifest inside a stage item directory.
pub const MANIFEST: &str = "manifest.json";
/// File name of a failure record.
pub const FAILURE: &str = "failure.json";

/// The record of one finished stage item.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Manifest {
    pub stage: String,
    pub item: String,
    pub engine: String,
    pub engine_version: String,
    pub calsim_version: String,
    /// Input name → blake3 hex of its content.
    pub inputs: BTreeMap<String, String>,
    /// Output file (path inside the item's directory) → blake3 hex of the content the item
    /// wrote: an output changed or removed since then makes the item stale (absent in
    /// manifests written before outputs were recorded, which are then not checked).
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub outputs: BTreeMap<String, String>,
    pub command: String,
    pub wall_s: f64,
    pub finished_utc: String,
    pub status: String,
    /// Engine notes (e.g. approximations it made).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
}

/// The record of a failed item.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Failure {
    pub stage: String,
    pub item: String,
    pub engine: String,
    pub error: String,
    /// Log of the external command that failed, when one did.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub log: Option<PathBuf>,
    pub finished_utc: String,
}
