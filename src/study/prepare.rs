//! `calsim prepare CASE.toml --realisations N` and `calsim prepare STUDY.toml`:
//! one ordinary run directory per case and realisation, plus `study.json`.
//!
//! Everything is checked before anything is written: the cases, the member
//! directories (a member holding a different case needs `--force`, as for one run).

use super::file::{load_study, realisation_members, PlannedMember};
use super::index::{SlurmSettings, StudyDir, StudyIndex, FORMAT, STUDY_SCHEMA};
use crate::case::{load_case, parse_case, resolved};
use crate::workflow::prepare::{default_run_dir, prepare_case};
use crate::workflow::RunDir;
use crate::{Error, Result};
use std::path::{Path, PathBuf};

/// What preparing a study did.
#[derive(Debug, Clone)]
pub struct StudyPrepared {
    pub dir: StudyDir,
    pub index: StudyIndex,
    /// Warnings of the member cases, once per case.
    pub warnings: Vec<String>,
    /// Members whose directory already held exactly this case.
    pub unchanged: usize,
}

/// Prepare `realisations` packings of the case file `case_path` into `out`
/// (default `runs/<name>`): members `r01` … with seeds seed, seed + 1, …
pub fn prepare_realisations(
    case_path: &Path,
    realisations: u32,
    out: Option<&Path>,
    force: bool,
) -> Result<StudyPrepared> {
    if realisations == 0 {
        return Err(Error::Usage("--realisations must be at least 1".into()));
    }
    let loaded = load_case(case_path)?;
    let root = out
        .map(Path::to_path_buf)
        .unwrap_or_else(|| default_run_dir(&loaded.case.name));
    let members = realisation_members(&loaded.case, &loaded.warnings, realisations, "", case_path)?;
    write_study(
        &root,
        &loaded.case.name,
        format!("{} --realisations {realisations}", case_path.display()),
        members,
        SlurmSettings::default(),
        force,
    )
}

/// Prepare the study file `study_path` into `out` (default `runs/<study name>`).
pub fn prepare_study_file(
    study_path: &Path,
    out: Option<&Path>,
    force: bool,
) -> Result<StudyPrepared> {
    let planned = load_study(study_path)?;
    let root = out
        .map(Path::to_path_buf)
        .unwrap_or_else(|| default_run_dir(&planned.name));
    write_study(
        &root,
        &planned.name,
        study_path.display().to_string(),
        planned.members,
        planned.slurm,
        force,
    )
}

/// Does the member directory hold a different case than `case`?
fn holds_other_case(dir: &RunDir, case: &crate::case::Case) -> Result<bool> {
    if !dir.is_prepared() {
        return Ok(false);
    }
    let old = std::fs::read_to_string(dir.resolved_case()).unwrap_or_default();
    let old_hash = parse_case(&old, &dir.resolved_case())
        .ok()
        .and_then(|l| resolved::case_hash(&l.case).ok());
    Ok(old_hash != Some(resolved::case_hash(case)?))
}

fn write_study(
    root: &Path,
    name: &str,
    source: String,
    members: Vec<PlannedMember>,
    slurm: SlurmSettings,
    force: bool,
) -> Result<StudyPrepared> {
    crate::io::output_path::check_dir("study directory", root)?;
    if RunDir::new(root).is_prepared() {
        return Err(Error::Usage(format!(
            "{} is a single run directory, not a study directory: give the study another directory with -o",
            root.display()
        )));
    }
    let study = StudyDir::new(root);
    if !force {
        for m in &members {
            let dir = RunDir::new(root.join(&m.member.dir));
            if holds_other_case(&dir, &m.case)? {
                return Err(Error::Usage(format!(
                    "{} already holds a different case; use --force to re-prepare the study (finished stages re-run where their inputs changed), or -o to pick another directory",
                    dir.root.display()
                )));
            }
        }
    }
    std::fs::create_dir_all(root).map_err(|e| Error::io(root, e))?;
    let mut warnings: Vec<String> = Vec::new();
    let mut unchanged = 0;
    for m in &members {
        let p = prepare_case(
            m.case.clone(),
            Vec::new(),
            Some(&root.join(&m.member.dir)),
            force,
        )?;
        unchanged += usize::from(p.unchanged);
        for w in &m.warnings {
            if !warnings.contains(w) {
                warnings.push(w.clone());
            }
        }
    }
    let index = StudyIndex {
        format: FORMAT.into(),
        study_schema: STUDY_SCHEMA,
        name: name.into(),
        calsim_version: crate::VERSION.into(),
        source,
        members: members.into_iter().map(|m| m.member).collect(),
        slurm,
    };
    study.write(&index)?;
    Ok(StudyPrepared {
        dir: study,
        index,
        warnings,
        unchanged,
    })
}

/// Is `path` a study file (rather than a case file)? Decided by its content.
pub fn is_study_file(path: &Path) -> bool {
    // Read as a case file is (a FIFO or a device is not read; `load_case` then says why).
    crate::io::user_file::read_user_file_limited(
        path,
        "case file",
        crate::case::load::MAX_CASE_FILE_BYTES,
    )
    .ok()
    .and_then(|b| String::from_utf8(b).ok())
    .is_some_and(|t| super::file::is_study_text(&t))
}

/// The member run directories of a study directory, in index order.
pub fn member_dirs(dir: &Path) -> Result<Vec<PathBuf>> {
    let study = StudyDir::new(dir);
    let index = study.load()?;
    Ok(index.members.iter().map(|m| study.member(m).root).collect())
}
