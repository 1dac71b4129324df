//! `calsim status STUDYDIR`: every member's items with their state, and a count per state.

use super::index::StudyDir;
use crate::workflow::status::{status, ItemStatus};
use crate::Result;
use serde::Serialize;

/// One member's status.
#[derive(Debug, Clone, Serialize)]
pub struct MemberStatus {
    pub member: String,
    pub case: String,
    pub realisation: u32,
    pub seed: u64,
    pub items: Vec<ItemStatus>,
}

/// Status of every member, in index order.
pub fn study_status(study: &StudyDir) -> Result<Vec<MemberStatus>> {
    let index = study.load()?;
    index
        .members
        .iter()
        .map(|m| {
            Ok(MemberStatus {
                member: m.dir.clone(),
                case: m.case.clone(),
                realisation: m.realisation,
                seed: m.seed,
                items: status(&study.member(m))?,
            })
        })
        .collect()
}

/// An aligned table: the member column, then the run table's columns; a tally at the end.
pub fn format_study_table(members: &[MemberStatus]) -> String {
    let width = members
        .iter()
        .map(|m| m.member.len())
        .max()
        .unwrap_or(6)
        .max(6);
    let mut s = format!(
        "{:<width$} {:<6} {:<8} {:<8} {:<9} {:>9}  {}\n",
        "member", "stage", "item", "state", "engine", "wall_s", "detail"
    );
    let (mut done, mut pending, mut failed) = (0, 0, 0);
    for m in members {
        for i in &m.items {
            match i.state.as_str() {
                "done" => done += 1,
                "failed" => failed += 1,
                _ => pending += 1,
            }
            s.push_str(&format!(
                "{:<width$} {:<6} {:<8} {:<8} {:<9} {:>9}  {}\n",
                m.member,
                i.stage,
                if i.item.is_empty() { "-" } else { &i.item },
                i.state,
                i.engine.as_deref().unwrap_or("-"),
                i.wall_s
                    .map(|w| format!("{w:.2}"))
                    .unwrap_or_else(|| "-".into()),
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
