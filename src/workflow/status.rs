//! `calsim status`: per stage and item, done / stale / pending / failed (and why).
//!
//! An item is done only when its manifest's inputs equal the inputs `calsim run` would
//! give it now (the same functions compute both) and no item it reads from is stale: after
//! `prepare --force` with a changed case, or an upstream item re-run, the old results show
//! as stale, not as current. So does an item whose recorded outputs were edited, damaged or
//! removed after it finished (`manifest::damaged_output`). [`stale_dirs`] lists them for `calsim collect`.

use super::manifest::{damaged_output, Failure, Manifest, FAILURE};
use super::run::{cell_inputs, dem_inputs, flow_inputs, load_resolved, pore_inputs};
use super::rundir::{format_degree, RunDir};
use crate::Result;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// State of one item.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ItemStatus {
    pub stage: String,
    pub item: String,
    /// "done", "pending" or "failed".
    pub state: String,
    pub engine: Option<String>,
    pub wall_s: Option<f64>,
    /// Failure message or engine notes.
    pub detail: Option<String>,
}

fn item_status(stage: &str, item: &str, dir: &Path) -> ItemStatus {
    if let Some(m) = Manifest::read(dir) {
        return ItemStatus {
            stage: stage.into(),
            item: item.into(),
            state: "done".into(),
            engine: Some(m.engine),
            wall_s: Some(m.wall_s),
            detail: (!m.notes.is_empty()).then(|| m.notes.join("; ")),
        };
    }
    if let Ok(bytes) = std::fs::read(dir.join(FAILURE)) {
        if let Ok(f) = serde_json::from_slice::<Failure>(&bytes) {
            return ItemStatus {
                stage: stage.into(),
                item: item.into(),
                state: "failed".into(),
                engine: Some(f.engine),
                wall_s: None,
                detail: Some(f.error.lines().next().unwrap_or("").to_string()),
            };
        }
    }
    ItemStatus {
        stage: stage.into(),
        item: item.into(),
        state: "pending".into(),
        engine: None,
        wall_s: None,
        detail: None,
    }
}

/// A done item whose recorded inputs are not `expected` (or whose inputs cannot be read
/// now, whose outputs are not what it wrote, or that reads from a stale item) becomes
/// stale, with the reason.
fn check_current(
    mut st: ItemStatus,
    dir: &Path,
    expected: Result<BTreeMap<String, String>>,
    stale_upstream: Option<String>,
) -> ItemStatus {
    if st.state != "done" {
        return st;
    }
    let reason = if let Some(up) = stale_upstream {
        Some(format!("it reads from {up}, which is stale"))
    } else {
        match (Manifest::read(dir), expected) {
            (_, Err(e)) => Some(format!("an input cannot be read now: {e}")),
            (Some(m), Ok(want)) if m.inputs != want => {
                let changed: Vec<&str> = want
                    .keys()
                    .chain(m.inputs.keys())
                    .filter(|k| m.inputs.get(*k) != want.get(*k))
                    .map(String::as_str)
                    .collect::<std::collections::BTreeSet<_>>()
                    .into_iter()
                    .collect();
                Some(format!(
                    "its inputs changed since it ran ({})",
                    changed.join(", ")
                ))
            }
            (Some(m), Ok(_)) => damaged_output(dir, &m),
            _ => None,
        }
    };
    if let Some(r) = reason {
        st.state = "stale".into();
        st.detail = Some(format!("{r}; `calsim run` redoes it"));
    }
    st
}

/// Every item of the run's plan with its state, and the directory of each.
fn items(run_dir: &RunDir) -> Result<Vec<(ItemStatus, PathBuf)>> {
    let case = load_resolved(run_dir)?;
    let degrees = case.calendering.degrees_pct.clone();
    let mut out = Vec::new();
    let is_stale = |out: &[(ItemStatus, PathBuf)], stage: &str, item: &str| {
        out.iter()
            .any(|(s, _)| s.stage == stage && s.item == item && s.state == "stale")
            .then(|| {
                if item.is_empty() {
                    stage.to_string()
                } else {
                    format!("{stage} {item}")
                }
            })
    };
    let dem = run_dir.dem();
    let st = item_status("dem", "", &dem);
    out.push((check_current(st, &dem, Ok(dem_inputs(&case)), None), dem));
    for &d in &degrees {
        let dir = run_dir.pore(d);
        let st = item_status("pore", &format_degree(d), &dir);
        let up = is_stale(&out, "dem", "");
        let st = check_current(st, &dir, pore_inputs(run_dir, &case, d), up);
        out.push((st, dir));
    }
    for &d in &degrees {
        for a in &case.flow.directions {
            let dir = run_dir.flow(d, *a);
            let st = item_status("flow", &format!("{}/{}", format_degree(d), a), &dir);
            let up = is_stale(&out, "pore", &format_degree(d));
            let st = check_current(st, &dir, flow_inputs(run_dir, &case, d), up);
            out.push((st, dir));
        }
    }
    let first = degrees.first().copied();
    for &d in &degrees {
        let dir = run_dir.cell(d);
        if dir.exists() {
            let st = item_status("cell", &format_degree(d), &dir);
            let flow_item = format!("{}/{}", format_degree(d), case.cell.direction);
            let up = is_stale(&out, "pore", &format_degree(d))
                .or_else(|| first.and_then(|f| is_stale(&out, "pore", &format_degree(f))))
                .or_else(|| is_stale(&out, "flow", &flow_item));
            let st = check_current(st, &dir, cell_inputs(run_dir, &case, d), up);
            out.push((st, dir));
        }
    }
    Ok(out)
}

/// Every item of the run's plan with its state.
pub fn status(run_dir: &RunDir) -> Result<Vec<ItemStatus>> {
    Ok(items(run_dir)?.into_iter().map(|(s, _)| s).collect())
}

/// The directories of the run's stale items (see the module doc), with the reason of each:
/// `calsim collect` reports them as not finished instead of showing their old numbers.
pub fn stale_dirs(run_dir: &RunDir) -> Result<Vec<(PathBuf, String)>> {
    Ok(items(run_dir)?
        .into_iter()
        .filter(|(s, _)| s.state == "stale")
        .map(|(s, d)| {
            let what = if s.item.is_empty() {
                s.stage.clone()
            } else {
                format!("{} {}", s.stage, s.item)
            };
            (
                d,
                format!("{what}: stale: {}", s.detail.unwrap_or_default()),
            )
        })
        .collect())
}

/// The status as an aligned table.
pub fn format_table(items: &[ItemStatus]) -> String {
    let mut s = format!(
        "{:<6} {:<8} {:<8} {:<9} {:>9}  {}\n",
        "stage", "item", "state", "engine", "wall_s", "detail"
    );
    for i in items {
        s.push_str(&format!(
            "{:<6} {:<8} {:<8} {:<9} {:>9}  {}\n",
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
    s
}
