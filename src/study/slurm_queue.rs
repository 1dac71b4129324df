//! What Slurm says about a job array now: one `squeue` call and its parsing, shared by the
//! Slurm executor (which waits on the states) and `calsim status` (which shows them).
//!
//! - [`TaskState`]: the state and reason squeue prints for one array task, whether it has
//!   ended ([`TaskState::finished`]) and completed ([`TaskState::ok`]).
//! - [`query_array`]: the states of every task of one array (`squeue -h -r -t all -j ID`;
//!   `-t all` keeps ended tasks while `MinJobAge` holds them, `-r` gives one line per task).
//! - [`parse_squeue`]: the parsing of its `%F|%K|%T|%r` lines, apart so it is tested without Slurm.

use crate::{Error, Result};
use std::collections::BTreeMap;
use std::process::Command;

/// The squeue output format [`parse_squeue`] reads: array job id, task index, state, reason.
const FORMAT: &str = "%F|%K|%T|%r";

/// The state of one array task.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TaskState {
    /// squeue's long state name (PENDING, RUNNING, COMPLETED, FAILED, CANCELLED, …).
    pub state: String,
    /// squeue's reason (Dependency, DependencyNeverSatisfied, Resources, …; `None` when there is none).
    pub reason: String,
}

impl TaskState {
    /// The task has ended, one way or another.
    pub fn finished(&self) -> bool {
        !matches!(
            self.state.as_str(),
            "PENDING"
                | "RUNNING"
                | "CONFIGURING"
                | "COMPLETING"
                | "SUSPENDED"
                | "REQUEUED"
                | "RESIZING"
                | "SIGNALING"
                | "STAGE_OUT"
        )
    }

    /// The task ended with exit code 0.
    pub fn ok(&self) -> bool {
        self.state == "COMPLETED"
    }

    /// The reason, unless squeue printed none (it prints `None` for most running and ended tasks).
    pub fn reason(&self) -> Option<&str> {
        let r = self.reason.trim();
        (!r.is_empty() && r != "None").then_some(r)
    }
}

/// The tasks of array `job_id` in squeue lines of [`FORMAT`], by task index. Lines of other
/// jobs, and lines that do not parse (a job that is not an array prints `N/A` as its task),
/// are left out.
pub fn parse_squeue(job_id: &str, text: &str) -> BTreeMap<usize, TaskState> {
    let mut tasks = BTreeMap::new();
    for line in text.lines() {
        let f: Vec<&str> = line.trim().splitn(4, '|').collect();
        if f.len() < 4 || f[0] != job_id {
            continue;
        }
        if let Ok(i) = f[1].parse::<usize>() {
            tasks.insert(
                i,
                TaskState {
                    state: f[2].to_string(),
                    reason: f[3].to_string(),
                },
            );
        }
    }
    tasks
}

/// States of the tasks of `job_id` by task index; `None` when Slurm does not know the job
/// (it has left the queue, or was never submitted to this cluster). An error when squeue
/// cannot be run or fails for another reason (no controller, say).
pub fn query_array(job_id: &str) -> Result<Option<BTreeMap<usize, TaskState>>> {
    let out = Command::new("squeue")
        .args(["-h", "-r", "-t", "all", "-j", job_id, "-o", FORMAT])
        .output()
        .map_err(|e| Error::stage("slurm", format!("cannot run squeue: {e}")))?;
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        if err.contains("Invalid job id") {
            return Ok(None);
        }
        return Err(Error::stage(
            "slurm",
            format!("squeue -j {job_id} failed ({}): {}", out.status, err.trim()),
        ));
    }
    let tasks = parse_squeue(job_id, &String::from_utf8_lossy(&out.stdout));
    Ok((!tasks.is_empty()).then_some(tasks))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn task_states() {
        let t = |s: &str| TaskState {
            state: s.into(),
            reason: String::new(),
        };
        assert!(!t("PENDING").finished() && !t("RUNNING").finished());
        assert!(t("COMPLETED").finished() && t("COMPLETED").ok());
        assert!(t("FAILED").finished() && !t("FAILED").ok());
        assert!(t("CANCELLED").finished() && t("TIMEOUT").finished());
    }

    #[test]
    fn squeue_lines_of_one_array_by_task() {
        let text = "\
12|0|COMPLETED|None
12|1|PENDING|DependencyNeverSatisfied
12|2|RUNNING|None
13|0|PENDING|Dependency
12|N/A|PENDING|Resources
garbage
12|3|FAILED|NonZeroExitCode|with|bars
";
        let t = parse_squeue("12", text);
        assert_eq!(t.keys().copied().collect::<Vec<_>>(), [0, 1, 2, 3]);
        assert_eq!(t[&0].state, "COMPLETED");
        assert_eq!(t[&0].reason(), None, "squeue's `None` is no reason");
        assert_eq!(t[&1].reason(), Some("DependencyNeverSatisfied"));
        assert_eq!(t[&3].reason(), Some("NonZeroExitCode|with|bars"));
        assert!(parse_squeue("99", text).is_empty());
    }
}
