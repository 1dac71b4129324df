//! `STUDYDIR/slurm/jobs.json`: the job arrays the Slurm executor submitted for a study, kept
//! so that a re-run reconnects to them and `calsim status` can name the job behind each item.
//!
//! - [`ArrayRecord`]: one submitted array (its stage, job id, members by task index, dependency).
//! - [`JobsFile`]: the current array per stage and the ones submitted before them;
//!   [`JobsFile::load`] reads it, [`JobsFile::task_of`] finds a member's task of a stage.

use super::index::StudyDir;
use crate::workflow::manifest::read_json;
use crate::workflow::Stage;
use crate::Result;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// One submitted job array.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ArrayRecord {
    pub stage: Stage,
    pub job_id: String,
    /// Member directories, by task index.
    pub members: Vec<String>,
    /// The array this one depends on (task by task).
    pub after: Option<String>,
    /// The `sbatch` command line.
    pub command: Vec<String>,
}

/// `STUDYDIR/slurm/jobs.json`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct JobsFile {
    /// Current array per stage (earlier submissions in `history`).
    pub arrays: Vec<ArrayRecord>,
    #[serde(default)]
    pub history: Vec<ArrayRecord>,
}

impl JobsFile {
    /// Where a study keeps it.
    pub fn path(study: &StudyDir) -> PathBuf {
        study.slurm_dir().join("jobs.json")
    }

    /// The study's jobs file; `None` when the study never went through the Slurm executor.
    pub fn load(study: &StudyDir) -> Result<Option<JobsFile>> {
        let path = Self::path(study);
        if !path.is_file() {
            return Ok(None);
        }
        read_json(&path).map(Some)
    }

    /// The current array of `stage` and the task index of `member` in it.
    pub fn task_of(&self, stage: &str, member: &str) -> Option<(&ArrayRecord, usize)> {
        let a = self.arrays.iter().find(|a| a.stage.name() == stage)?;
        let task = a.members.iter().position(|m| m == member)?;
        Some((a, task))
    }
}
