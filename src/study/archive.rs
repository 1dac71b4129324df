//! Archives of a study directory and their reproduction.
//!
//! [`create_study_archive`] writes the same `.tar.zst` layout as `calsim archive`
//! on one run (`hashes.json` and `MANIFEST.blake3` first, sorted entries,
//! deterministic headers), over the whole study directory: `study.json`, every
//! member and the study's `results/`. `calsim verify` checks it unchanged.
//! [`reproduce_study`] unpacks one, re-prepares and re-runs every member from its
//! resolved case with the engines its manifests record, and compares each member
//! with the rules of a single run's reproduction (native bit-identical, external
//! within the crossval tolerances).

use super::index::StudyDir;
use crate::case::{cell::CellEngine, DemEngine, FlowEngine};
use crate::report::archive::{
    compare_results, list_files, unpack, write_archive_file, ArchiveInfo, ArchiveManifest, Listing,
    ReproduceReport, ARCHIVE_SCHEMA, CASE_SCHEMA, FORMAT,
};
use crate::report::rundir::RunData;
use crate::workflow::crossval::tolerances;
use crate::workflow::prepare::prepare;
use crate::workflow::run::{load_resolved, run, RunOptions};
use crate::workflow::{RunDir, Stage};
use crate::{Error, Result};
use std::path::Path;

/// Pack the study directory `dir` into `out` (flow fields only `with_fields`).
pub fn create_study_archive(dir: &Path, out: &Path, with_fields: bool) -> Result<ArchiveInfo> {
    let study = StudyDir::new(dir);
    let index = study.load()?;
    crate::io::output_path::check_file("archive", out, "study.tar.zst")?;
    let mut engines = Vec::new();
    for m in &index.members {
        let run = RunData::load(&study.member(m).root)?;
        for mut e in crate::report::results::provenance(&run).engines {
            e.item = if e.item.is_empty() {
                m.dir.clone()
            } else {
                format!("{}/{}", m.dir, e.item)
            };
            engines.push(e);
        }
    }
    engines.sort_by(|a, b| (&a.item, &a.stage).cmp(&(&b.item, &b.stage)));
    // Transient and field files are judged by their path inside their member.
    let member_dirs: Vec<String> = index
        .members
        .iter()
        .map(|m| format!("{}/", m.dir))
        .collect();
    let Listing {
        files,
        omitted,
        bytes_in,
    } = list_files(dir, out, with_fields, |rel| {
        member_dirs
            .iter()
            .find_map(|m| rel.strip_prefix(m.as_str()))
            .unwrap_or(rel)
    })?;
    let manifest = ArchiveManifest {
        format: FORMAT.to_string(),
        archive_schema: ARCHIVE_SCHEMA,
        case_schema: Some(CASE_SCHEMA),
        calsim_version: crate::VERSION.to_string(),
        case: format!("study {}", index.name),
        with_fields,
        engines,
        files,
        omitted,
    };
    let bytes_out = write_archive_file(dir, out, &manifest)?;
    Ok(ArchiveInfo {
        path: out.to_path_buf(),
        manifest,
        bytes_in,
        bytes_out,
    })
}

/// Does the archive hold a study directory (rather than one run)?
pub fn is_study_archive(manifest: &ArchiveManifest) -> bool {
    manifest
        .files
        .iter()
        .any(|f| f.path == super::index::INDEX_FILE)
}

/// Reproduce an unpacked study archive (`archived`, already verified and unpacked)
/// into `rerun`; the members' comparisons in one report (each value named by its member).
pub fn reproduce_study(
    manifest: &ArchiveManifest,
    archived: &Path,
    rerun: &Path,
) -> Result<ReproduceReport> {
    let study = StudyDir::new(archived);
    let index = study.load()?;
    let mut items = Vec::new();
    for m in &index.members {
        let prefix = format!("{}/", m.dir);
        let engine = |stage: &str| {
            manifest
                .engines
                .iter()
                .find(|e| e.stage == stage && (e.item == m.dir || e.item.starts_with(&prefix)))
                .map(|e| e.engine.clone())
        };
        let opts = RunOptions {
            dem: Some(match engine("dem").as_deref() {
                Some("liggghts") => DemEngine::Liggghts,
                _ => DemEngine::Native,
            }),
            flow: Some(match engine("flow").as_deref() {
                Some("openfoam") => FlowEngine::Openfoam,
                _ => FlowEngine::Native,
            }),
            cell: Some(match engine("cell").as_deref() {
                Some("pybamm") => CellEngine::Pybamm,
                Some("native") => CellEngine::Native,
                _ => CellEngine::None,
            }),
            // Re-run as far as the archived member got (a study stopped after pore stays so).
            stop_after: [Stage::Cell, Stage::Flow, Stage::Pore, Stage::Dem]
                .into_iter()
                .find(|s| engine(s.name()).is_some())
                .filter(|s| *s != Stage::Cell),
            quiet: true,
            ..RunOptions::default()
        };
        let from = RunDir::new(archived.join(&m.dir));
        let to = rerun.join(&m.dir);
        let case = load_resolved(&from)?;
        prepare(&from.resolved_case(), Some(&to), true)?;
        run(&RunDir::new(&to), &opts)?;
        let report = compare_results(&from.root, &to, &tolerances(&case))?;
        items.extend(report.items.into_iter().map(|mut i| {
            i.what = format!("{}: {}", m.dir, i.what);
            i
        }));
    }
    // The re-run is a study directory too: `calsim collect` works on it.
    StudyDir::new(rerun).write(&index)?;
    Ok(ReproduceReport { items })
}

/// `calsim reproduce` on a study archive: unpack into `DIR/archived`, re-run into `DIR/rerun`.
pub fn reproduce_study_archive(archive: &Path, dir: &Path) -> Result<ReproduceReport> {
    crate::io::output_path::check_dir("reproduce directory", dir)?;
    let archived = dir.join("archived");
    let rerun = dir.join("rerun");
    for d in [&archived, &rerun] {
        if d.exists() {
            std::fs::remove_dir_all(d).map_err(|e| Error::io(d, e))?;
        }
    }
    let manifest = unpack(archive, &archived)?;
    reproduce_study(&manifest, &archived, &rerun)
}
