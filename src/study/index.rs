//! `STUDYDIR/study.json`: what a study directory holds — its members (one
//! ordinary run directory per case and realisation) and how to run them.
//!
//! A directory is a study directory when it holds `study.json`; each member is
//! a run directory with the same contract as one `calsim prepare` writes.

use crate::workflow::manifest::{read_json, write_json_atomic};
use crate::workflow::RunDir;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// `format` of `study.json`.
pub const FORMAT: &str = "calsim-study";
/// Version of the `study.json` layout.
pub const STUDY_SCHEMA: u32 = 1;
/// File name of the index inside a study directory.
pub const INDEX_FILE: &str = "study.json";

/// One member: a run directory inside the study directory.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Member {
    /// Path relative to the study directory, `/`-separated (e.g. `r01`, `sphere-6um/r02`).
    pub dir: String,
    /// The member's case name (shared by the realisations of one case).
    pub case: String,
    /// 1-based realisation number within its case.
    pub realisation: u32,
    /// The member's seed: the case seed + realisation − 1.
    pub seed: u64,
    /// Estimated peak memory of one native flow solve of this member, bytes
    /// (from the case's bed volume and voxel size); `None` when it cannot be estimated.
    pub flow_memory_bytes: Option<f64>,
}

/// Scheduler settings of the `[slurm]` table of a study file.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SlurmSettings {
    /// `--partition`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub partition: Option<String>,
    /// `--time`, e.g. "02:00:00".
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time: Option<String>,
    /// `--mem`, e.g. "8G".
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mem: Option<String>,
    /// `--cpus-per-task`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cpus_per_task: Option<u32>,
    /// `--account`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub account: Option<String>,
}

/// `study.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudyIndex {
    pub format: String,
    pub study_schema: u32,
    pub name: String,
    pub calsim_version: String,
    /// What the study was prepared from (the case or study file as given).
    pub source: String,
    pub members: Vec<Member>,
    #[serde(default)]
    pub slurm: SlurmSettings,
}

/// A study directory and the places in it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StudyDir {
    pub root: PathBuf,
}

impl StudyDir {
    pub fn new(root: impl Into<PathBuf>) -> Self {
        StudyDir { root: root.into() }
    }
    pub fn index(&self) -> PathBuf {
        self.root.join(INDEX_FILE)
    }
    pub fn lock(&self) -> PathBuf {
        self.root.join(".calsim.lock")
    }
    pub fn results(&self) -> PathBuf {
        self.root.join("results")
    }
    /// Where the Slurm executor keeps its job records.
    pub fn slurm_dir(&self) -> PathBuf {
        self.root.join("slurm")
    }
    pub fn member(&self, m: &Member) -> RunDir {
        RunDir::new(self.root.join(&m.dir))
    }

    /// Does `dir` hold a study index?
    pub fn is_study(dir: &Path) -> bool {
        dir.join(INDEX_FILE).is_file()
    }

    /// Read and check the index (exit 2 on a foreign or newer layout).
    pub fn load(&self) -> Result<StudyIndex> {
        let path = self.index();
        let index: StudyIndex = read_json(&path)?;
        if index.format != FORMAT {
            return Err(Error::input(
                &path,
                format!(
                    "not a calsim study index (format {:?}, expected {FORMAT:?})",
                    index.format
                ),
            ));
        }
        if index.study_schema != STUDY_SCHEMA {
            return Err(Error::input(
                &path,
                format!(
                    "study schema {} (written by calsim {}); this calsim reads study schema {STUDY_SCHEMA}",
                    index.study_schema, index.calsim_version
                ),
            ));
        }
        Ok(index)
    }

    pub fn write(&self, index: &StudyIndex) -> Result<()> {
        write_json_atomic(&self.index(), index)
    }
}

/// Member directory name of realisation `k` of `n`: `r01` … (at least two digits).
pub fn realisation_dir(k: u32, n: u32) -> String {
    let width = n.to_string().len().max(2);
    format!("r{k:0width$}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn realisation_names_sort_in_order() {
        assert_eq!(realisation_dir(1, 2), "r01");
        assert_eq!(realisation_dir(7, 120), "r007");
        assert_eq!(realisation_dir(120, 120), "r120");
    }
}
