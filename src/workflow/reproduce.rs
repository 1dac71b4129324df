//! `calsim reproduce ARCHIVE -o DIR`: unpack an archive into `DIR/archived`,
//! re-run every stage it finished from its resolved case into `DIR/rerun` with the
//! engines the archive records, and compare the results (native stages bit-identical,
//! external ones within the crossval tolerances: `report::reproduce`).

use super::crossval::tolerances;
use super::prepare::prepare;
use super::run::{load_resolved, run, RunOptions};
use super::{RunDir, Stage};
use crate::case::{cell::CellEngine, DemEngine, FlowEngine};
use crate::report::archive::{compare_results, unpack, ReproduceReport};
use crate::{Error, Result};
use std::path::Path;

/// Unpack, re-run and compare.
pub fn reproduce(archive: &Path, dir: &Path) -> Result<ReproduceReport> {
    crate::io::output_path::check_dir("reproduce directory", dir)?;
    let archived = dir.join("archived");
    let rerun = dir.join("rerun");
    for d in [&archived, &rerun] {
        if d.exists() {
            std::fs::remove_dir_all(d).map_err(|e| Error::io(d, e))?;
        }
    }
    let manifest = unpack(archive, &archived)?;
    let engine = |stage: &str| {
        manifest
            .engines
            .iter()
            .find(|e| e.stage == stage)
            .map(|e| e.engine.clone())
    };
    let dem = match engine("dem").as_deref() {
        Some("liggghts") => DemEngine::Liggghts,
        _ => DemEngine::Native,
    };
    let flow = match engine("flow").as_deref() {
        Some("openfoam") => FlowEngine::Openfoam,
        _ => FlowEngine::Native,
    };
    let cell = match engine("cell").as_deref() {
        Some("pybamm") => CellEngine::Pybamm,
        Some("native") => CellEngine::Native,
        _ => CellEngine::None,
    };
    let archived_rd = RunDir::new(&archived);
    let case = load_resolved(&archived_rd)?;
    prepare(&archived_rd.resolved_case(), Some(&rerun), true)?;
    let opts = RunOptions {
        dem: Some(dem),
        flow: Some(flow),
        cell: Some(cell),
        // Re-run as far as the archived run got: a run stopped after the DEM is compared
        // on its DEM, not failed for the pore and flow values it never had.
        stop_after: [Stage::Cell, Stage::Flow, Stage::Pore, Stage::Dem]
            .into_iter()
            .find(|s| engine(s.name()).is_some())
            .filter(|s| *s != Stage::Cell),
        quiet: true,
        ..RunOptions::default()
    };
    run(&RunDir::new(&rerun), &opts)?;
    compare_results(&archived, &rerun, &tolerances(&case))
}
