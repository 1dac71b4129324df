//! `calsim status STUDYDIR`: every member's items with their state, and a count per state;
//! for a study run with the Slurm executor also the job array task behind each item and
//! its state in the queue ([`super::slurm_status`]).
//!
//! - [`StudyStatus`], [`MemberStatus`], [`StudyItemStatus`]: what `status --json` prints
//!   (the members) and the note on missing Slurm states.
//! - [`study_status`]: read it from the members' files (and squeue).
//! - [`format_study_table`]: the aligned table with its tally.

use super::index::StudyDir;
use super::slurm_status::{SlurmQueue, SlurmTaskStatus};
use crate::workflow::status::{status, ItemStatus};
use crate::Result;
use serde::Serialize;

/// One item of a member: its run status and, under Slurm, the task that runs it.
#[derive(Debug, Clone, Serialize)]
pub struct StudyItemStatus {
    #[serde(flatten)]
    pub item: ItemStatus,
    /// Absent when the study has no Slurm jobs for this stage, or squeue could not be asked.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub slurm: Option<SlurmTaskStatus>,
}

/// One member's status.
#[derive(Debug, Clone, Serialize)]
pub struct MemberStatus {
    pub member: String,
    pub case: String,
    pub realisation: u32,
    pub seed: u64,
    pub items: Vec<StudyItemStatus>,
}

/// The status of a study.
#[derive(Debug, Clone)]
pub struct StudyStatus {
    /// Every member, in index order.
    pub members: Vec<MemberStatus>,
    /// The study went through the Slurm executor (it has `slurm/jobs.json`).
    pub slurm: bool,
    /// Why there are no Slurm states although there are jobs (squeue missing or failing).
    pub slurm_note: Option<String>,
}

/// Status of every member, in index order, with the Slurm task of each item when there is one.
pub fn study_status(study: &StudyDir) -> Result<StudyStatus> {
    let index = study.load()?;
    let queue = SlurmQueue::of_study(study)?;
    let members = index
        .members
        .iter()
        .map(|m| {
            let items = status(&study.member(m))?
                .into_iter()
                .map(|item| StudyItemStatus {
                    slurm: queue.as_ref().and_then(|q| q.task(&m.dir, &item.stage)),
                    item,
                })
                .collect();
            Ok(MemberStatus {
                member: m.dir.clone(),
                case: m.case.clone(),
                realisation: m.realisation,
                seed: m.seed,
                items,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(StudyStatus {
        members,
        slurm: queue.is_some(),
        slurm_note: queue.and_then(|q| q.note().map(str::to_string)),
    })
}

/// An aligned table: the member column, then the run table's columns (with a `slurm` column
/// before the detail when the study has Slurm jobs); a tally at the end.
pub fn format_study_table(status: &StudyStatus) -> String {
    let members = &status.members;
    let width = members
        .iter()
        .map(|m| m.member.len())
        .max()
        .unwrap_or(6)
        .max(6);
    let slurm_cell = |i: &StudyItemStatus| {
        i.slurm
            .as_ref()
            .map(SlurmTaskStatus::column)
            .unwrap_or_else(|| "-".into())
    };
    let slurm_width = members
        .iter()
        .flat_map(|m| m.items.iter().map(|i| slurm_cell(i).len()))
        .max()
        .unwrap_or(5)
        .max(5);
    let slurm_col = |cell: &str| {
        if status.slurm {
            format!("{cell:<slurm_width$}  ")
        } else {
            String::new()
        }
    };
    let mut s = format!(
        "{:<width$} {:<6} {:<8} {:<8} {:<9} {:>9}  {}{}\n",
        "member",
        "stage",
        "item",
        "state",
        "engine",
        "wall_s",
        slurm_col("slurm"),
        "detail"
    );
    let (mut done, mut pending, mut failed) = (0, 0, 0);
    for m in members {
        for si in &m.items {
            let i = &si.item;
            match i.state.as_str() {
                "done" => done += 1,
                "failed" => failed += 1,
                _ => pending += 1,
            }
            s.push_str(&format!(
                "{:<width$} {:<6} {:<8} {:<8} {:<9} {:>9}  {}{}\n",
                m.member,
                i.stage,
                if i.item.is_empty() { "-" } else { &i.item },
                i.state,
                i.engine.as_deref().unwrap_or("-"),
                i.wall_s
                    .map(|w| format!("{w:.2}"))
                    .unwrap_or_else(|| "-".into()),
                slurm_col(&slurm_cell(si)),
                i.detail.as_deref().unwrap_or("")
            ));
        }
    }
    s.push_str(&format!(
        "{} members: {done} items done, {pending} pending, {failed} failed\n",
        members.len()
    ));
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn item(stage: &str, detail: &str, slurm: Option<SlurmTaskStatus>) -> StudyItemStatus {
        StudyItemStatus {
            item: ItemStatus {
                stage: stage.into(),
                item: String::new(),
                state: "pending".into(),
                engine: None,
                wall_s: None,
                detail: Some(detail.into()),
            },
            slurm,
        }
    }

    #[test]
    fn slurm_column_only_for_a_study_with_jobs() {
        let task = SlurmTaskStatus {
            job: "123".into(),
            task: 4,
            in_queue: true,
            state: Some("PENDING".into()),
            reason: Some("Dependency".into()),
        };
        let mut st = StudyStatus {
            members: vec![MemberStatus {
                member: "demo/r05".into(),
                case: "demo".into(),
                realisation: 5,
                seed: 1,
                items: vec![
                    item("dem", "why-dem", Some(task)),
                    item("cell", "why-cell", None),
                ],
            }],
            slurm: true,
            slurm_note: None,
        };
        let table = format_study_table(&st);
        let lines: Vec<&str> = table.lines().collect();
        assert!(lines[0].contains(" slurm "), "{table}");
        assert!(lines[1].contains("123_4 PENDING(Dependency)"), "{table}");
        // The detail column starts at the same place on every line.
        let at = lines[0].find("detail");
        assert!(at.is_some(), "{table}");
        assert_eq!(lines[1].find("why-dem"), at, "{table}");
        assert_eq!(lines[2].find("why-cell"), at, "{table}");
        let json = serde_json::to_value(&st.members).unwrap();
        assert_eq!(json[0]["items"][0]["slurm"]["job"], "123");
        assert_eq!(
            json[0]["items"][0]["stage"], "dem",
            "item fields stay at the top"
        );
        assert!(json[0]["items"][1].get("slurm").is_none());
        st.slurm = false;
        assert!(!format_study_table(&st).contains("slurm"));
    }
}
