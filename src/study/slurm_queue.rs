//! What Slurm says about a job array now: one `squeue` call and its parsing, shared by the
//! Slurm executor (which waits on the states) and `calsim status` (which shows them).
//!
//! - [`TaskState`]: the state and reason squeue prints for one array task, whether it has
//!   ended ([`TaskState::finished`]) and completed ([`TaskState::ok`]), and whether Slurm will
//!   ever start it ([`TaskState::never_starts`], from the reasons in [`NEVER_STARTS`]; a
//!   failed dependency apart, [`TaskState::dependency_never_satisfied`]).
//! - [`query_array`]: the states of every task of one array (`squeue -h -r -t all -j ID`;
//!   `-t all` keeps ended tasks while `MinJobAge` holds them, `-r` gives one line per task).
//! - [`parse_squeue`]: the parsing of its `%F|%K|%T|%r` lines, apart so it is tested without Slurm.

use crate::{Error, Result};
use std::collections::BTreeMap;
use std::process::Command;

/// The squeue output format [`parse_squeue`] reads: array job id, task index, state, reason.
const FORMAT: &str = "%F|%K|%T|%r";

/// The pending reason of a task whose dependency failed: Slurm 22.05 leaves it pending for
/// ever (without `kill_invalid_depend`). Its fix lies in the stage before, so the executor
/// words its failure apart from the reasons in [`NEVER_STARTS`].
pub const DEPENDENCY_NEVER_SATISFIED: &str = "DependencyNeverSatisfied";

/// Pending reasons after which Slurm (22.05) never starts the task as it was submitted, each
/// with what to change. Slurm accepts such a job and keeps it pending until an administrator
/// changes the cluster or the user changes or cancels the job, so the executor cancels it
/// instead of waiting for ever. The meanings come from Slurm's manual (squeue(1) "JOB REASON
/// CODES", resource_limits.html and job_reason_codes.html) and its source at
/// slurm-22-05-8-1 (src/slurmctld):
///
/// - `PartitionConfig` ("the job violates some limit on the partition"): job_limits_check()
///   in job_mgr.c gives it for every refusal of _part_access_check() other than time and node
///   count, such as more CPUs than the partition's nodes have (measured here:
///   `--cpus-per-task=3` on a 2-CPU node), a root-only or group-restricted partition; and
///   node_scheduler.c says a job with it "can not be initiated until the partition's
///   configuration changes". Measured here too: a task whose `--time` is above MaxTime,
///   pending while other jobs ran on the node, showed it instead of `PartitionTimeLimit`.
/// - `BadConstraints` ("never expected to be runnable"): job_scheduler.c sets it, and holds
///   the job, when select_nodes() answers that the request "can never be satisfied" by any
///   node (CPUs, memory, features).
/// - `AccountNotAllowed`, `QOSNotAllowed`: partition_mgr.c sets them when the partition's
///   AllowAccounts / DenyAccounts or AllowQos / DenyQos refuse the job's account or QOS.
/// - `PartitionTimeLimit`: _part_access_check() gives it for a `--time` above the
///   partition's MaxTime (without `EnforcePartLimits`, which would refuse it at submit).
///   [`super::slurm_fit`] refuses such a study before submitting when sinfo answers, so a
///   task pends with it when sinfo could not be asked, or when the site lowered MaxTime
///   after the submit. That may clear if the site raises it again, but nothing says when;
///   a cancelled stage is submitted again by the next `calsim run` of the study, so
///   cancelling costs a re-run, while waiting could cost for ever.
///
/// Left out on purpose, because they clear without anyone touching the job:
/// `PartitionNodeLimit` (the node limit also stands for DOWN or DRAINED nodes);
/// `InvalidAccount` and `InvalidQOS` (Slurm looks the association and QOS
/// up again on every scheduling pass and clears them, e.g. once slurmctld has reached the
/// accounting database after a restart); every `QOS*`/`Assoc*` limit (usage and running
/// jobs change); holds, `Resources`, `Priority`, `Dependency`, `BeginTime`,
/// `ReqNodeNotAvail`, `NodeDown`, `PartitionDown`.
pub const NEVER_STARTS: &[(&str, &str)] = &[
    (
        "PartitionConfig",
        "the task asks for more than the partition allows, such as more CPUs than any of its nodes has or a longer time than its limit, or the partition does not admit this user: lower [slurm] cpus_per_task / mem / time, or use another partition",
    ),
    (
        "BadConstraints",
        "no node can ever satisfy the task's request (CPUs, memory, features): lower [slurm] cpus_per_task / mem, or drop the constraint from --slurm-args",
    ),
    (
        "AccountNotAllowed",
        "the partition does not admit the task's account: change [slurm] account, or use another partition",
    ),
    (
        "PartitionTimeLimit",
        "the task's time is longer than the partition's limit (sinfo -o \"%P %l\" shows it): lower [slurm] time or --time in --slurm-args, or use a partition with a longer limit",
    ),
    (
        "QOSNotAllowed",
        "the partition or the account does not admit the task's QOS: change the QOS in --slurm-args, or use another partition",
    ),
];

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

    /// When Slurm will never start this pending task as submitted: its reason and what to
    /// change (from [`NEVER_STARTS`]). `None` for every other state and reason, including
    /// [`DEPENDENCY_NEVER_SATISFIED`].
    pub fn never_starts(&self) -> Option<(&'static str, &'static str)> {
        if self.state != "PENDING" {
            return None;
        }
        let reason = self.reason.trim();
        NEVER_STARTS.iter().copied().find(|(r, _)| *r == reason)
    }

    /// A pending task whose dependency failed ([`DEPENDENCY_NEVER_SATISFIED`]): it never
    /// starts either, but its fix lies in the stage before.
    pub fn dependency_never_satisfied(&self) -> bool {
        self.state == "PENDING" && self.reason.trim() == DEPENDENCY_NEVER_SATISFIED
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
    fn reasons_after_which_slurm_never_starts_a_task() {
        let t = |state: &str, reason: &str| TaskState {
            state: state.into(),
            reason: reason.into(),
        };
        for r in [
            "PartitionConfig",
            "BadConstraints",
            "AccountNotAllowed",
            "PartitionTimeLimit",
            "QOSNotAllowed",
        ] {
            let (reason, fix) = t("PENDING", r).never_starts().unwrap();
            assert_eq!(reason, r);
            assert!(!fix.is_empty());
        }
        let (_, fix) = t("PENDING", "PartitionConfig").never_starts().unwrap();
        assert!(fix.contains("cpus_per_task"), "{fix}");
        let (_, fix) = t("PENDING", "PartitionTimeLimit").never_starts().unwrap();
        assert!(fix.contains("[slurm] time"), "{fix}");
        // Transient, or cleared by Slurm itself: keep waiting.
        for r in [
            "PartitionNodeLimit",
            "InvalidAccount",
            "InvalidQOS",
            "QOSMaxJobsPerUserLimit",
            "AssocGrpCpuLimit",
            "QOSJobLimit",
            "Resources",
            "Priority",
            "Dependency",
            "BeginTime",
            "JobHeldUser",
            "JobHeldAdmin",
            "ReqNodeNotAvail",
            "NodeDown",
            "PartitionDown",
            "None",
            "",
            DEPENDENCY_NEVER_SATISFIED,
        ] {
            assert_eq!(t("PENDING", r).never_starts(), None, "{r}");
        }
        // Once cancelled, squeue keeps the reason; the task has ended, not pending.
        assert_eq!(t("CANCELLED", "PartitionConfig").never_starts(), None);
        // A failed dependency: apart from the reasons above, and only while pending.
        assert!(t("PENDING", DEPENDENCY_NEVER_SATISFIED).dependency_never_satisfied());
        assert!(t("PENDING", " DependencyNeverSatisfied ").dependency_never_satisfied());
        assert!(!t("CANCELLED", DEPENDENCY_NEVER_SATISFIED).dependency_never_satisfied());
        for r in ["Dependency", "PartitionConfig", "None", ""] {
            assert!(!t("PENDING", r).dependency_never_satisfied(), "{r}");
        }
        assert!(t("PENDING", " BadConstraints ").never_starts().is_some());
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
