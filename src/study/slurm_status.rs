//! The Slurm job behind each item in `calsim status STUDYDIR`, for a study run with the
//! Slurm executor: the array task that runs a member's stage, and what squeue says of it now.
//!
//! - [`SlurmTaskStatus`]: job id, task index and state (with reason), or that the task has
//!   left the queue; the `slurm` field of an item in `status --json`.
//! - [`SlurmQueue`]: the study's `jobs.json` with one squeue answer per array, and why there
//!   are no states when squeue is missing or fails ([`SlurmQueue::note`]).
//! - [`SlurmTaskStatus::column`]: the table's `slurm` column (`123_4 PENDING(Dependency)`).

use super::index::StudyDir;
use super::slurm_jobs::JobsFile;
use super::slurm_queue::{query_array, TaskState};
use crate::engine::tools::which;
use crate::Result;
use serde::Serialize;
use std::collections::BTreeMap;

/// The array task behind one item.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SlurmTaskStatus {
    pub job: String,
    pub task: usize,
    /// False when Slurm no longer lists the task (it ended longer ago than the cluster's
    /// `MinJobAge`, or the cluster was reset); then there is no state, rather than a guess.
    pub in_queue: bool,
    /// squeue's state: PENDING, RUNNING, COMPLETED, FAILED, CANCELLED, TIMEOUT, …
    #[serde(skip_serializing_if = "Option::is_none")]
    pub state: Option<String>,
    /// squeue's reason, when it gives one (Dependency, DependencyNeverSatisfied, Resources, …).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
}

impl SlurmTaskStatus {
    fn new(job: &str, task: usize, state: Option<&TaskState>) -> Self {
        SlurmTaskStatus {
            job: job.to_string(),
            task,
            in_queue: state.is_some(),
            state: state.map(|s| s.state.clone()),
            reason: state.and_then(|s| s.reason().map(str::to_string)),
        }
    }

    /// `JOB_TASK STATE(REASON)`, or `JOB_TASK not in queue`.
    pub fn column(&self) -> String {
        let id = format!("{}_{}", self.job, self.task);
        match (&self.state, &self.reason) {
            (Some(s), Some(r)) => format!("{id} {s}({r})"),
            (Some(s), None) => format!("{id} {s}"),
            (None, _) => format!("{id} not in queue"),
        }
    }
}

/// What Slurm says of a study's arrays, asked once per array.
#[derive(Debug, Clone, Default)]
pub struct SlurmQueue {
    jobs: JobsFile,
    /// squeue's answer per array job id (`None`: the job is unknown to Slurm).
    arrays: BTreeMap<String, Option<BTreeMap<usize, TaskState>>>,
    note: Option<String>,
}

impl SlurmQueue {
    /// The queue state of the study's arrays; `None` when the study has no `slurm/jobs.json`.
    /// squeue missing or failing is no error: the states are left out and [`Self::note`] says why.
    pub fn of_study(study: &StudyDir) -> Result<Option<SlurmQueue>> {
        let Some(jobs) = JobsFile::load(study)? else {
            return Ok(None);
        };
        let mut q = SlurmQueue {
            jobs,
            ..SlurmQueue::default()
        };
        if which("squeue").is_none() {
            q.note = Some(
                "no Slurm job states: squeue is not on PATH (the job ids are in slurm/jobs.json)"
                    .into(),
            );
            return Ok(Some(q));
        }
        for a in &q.jobs.arrays {
            match query_array(&a.job_id) {
                Ok(tasks) => {
                    q.arrays.insert(a.job_id.clone(), tasks);
                }
                Err(e) => {
                    q.arrays.clear();
                    q.note = Some(format!(
                        "no Slurm job states: {}",
                        e.to_string().lines().next().unwrap_or("squeue failed")
                    ));
                    break;
                }
            }
        }
        Ok(Some(q))
    }

    /// Why the states are missing, when they are.
    pub fn note(&self) -> Option<&str> {
        self.note.as_deref()
    }

    /// The task behind `member`'s items of `stage` (None: no array of that stage holds the
    /// member, or squeue could not be asked).
    pub fn task(&self, member: &str, stage: &str) -> Option<SlurmTaskStatus> {
        let (array, task) = self.jobs.task_of(stage, member)?;
        let tasks = self.arrays.get(&array.job_id)?;
        let state = tasks.as_ref().and_then(|t| t.get(&task));
        Some(SlurmTaskStatus::new(&array.job_id, task, state))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(s: &str, r: &str) -> TaskState {
        TaskState {
            state: s.into(),
            reason: r.into(),
        }
    }

    #[test]
    fn column_and_json_of_a_task() {
        let pending = SlurmTaskStatus::new("123", 4, Some(&state("PENDING", "Dependency")));
        assert_eq!(pending.column(), "123_4 PENDING(Dependency)");
        assert_eq!(
            serde_json::to_value(&pending).unwrap(),
            serde_json::json!({"job": "123", "task": 4, "in_queue": true, "state": "PENDING", "reason": "Dependency"})
        );
        let running = SlurmTaskStatus::new("123", 0, Some(&state("RUNNING", "None")));
        assert_eq!(running.column(), "123_0 RUNNING");
        assert!(serde_json::to_value(&running)
            .unwrap()
            .get("reason")
            .is_none());
        let gone = SlurmTaskStatus::new("7", 1, None);
        assert_eq!(gone.column(), "7_1 not in queue");
        assert_eq!(
            serde_json::to_value(&gone).unwrap(),
            serde_json::json!({"job": "7", "task": 1, "in_queue": false})
        );
    }
}
