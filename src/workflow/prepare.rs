//! `calsim prepare`: validate the case, fill in every default, write the run directory.
//!
//! Everything that can refuse the case runs before anything is written: the case
//! validation, then the DEM engines' own parameter checks ([`check_engines`]), so a bad
//! case leaves no run directory and no `plan.json` that `calsim run` would accept. The
//! writes happen under the run lock: `prepare --force` refuses while a run works there.

use super::lock::RunLock;
use super::manifest::{write_atomic, write_json_atomic};
use super::plan::Plan;
use super::rundir::RunDir;
use crate::case::{load_case, resolved, Case, LoadedCase};
use crate::{Error, Result};
use std::path::{Path, PathBuf};

/// What `prepare` did.
#[derive(Debug, Clone)]
pub struct Prepared {
    pub run_dir: RunDir,
    pub warnings: Vec<String>,
    /// External inputs rendered (paths relative to the run directory).
    pub rendered: Vec<PathBuf>,
    /// True when the directory already held this exact case.
    pub unchanged: bool,
}

/// Default run directory for a case name: `runs/<name>`.
pub fn default_run_dir(name: &str) -> PathBuf {
    Path::new("runs").join(name)
}

/// Prepare `case_path` into `out` (or `runs/<name>`).
pub fn prepare(case_path: &Path, out: Option<&Path>, force: bool) -> Result<Prepared> {
    let loaded = load_case(case_path)?;
    check_engines(&loaded)?;
    let mut warnings = loaded.warnings.clone();
    if let Some(e) = super::dem_estimate::DemEstimate::of_case(&loaded.case) {
        warnings.extend(e.warnings(&loaded.case, case_path));
    }
    prepare_case(loaded.case, warnings, out, force)
}

/// Prepare an already loaded and validated `case` (a study's members are cases
/// derived from a file: another seed, overrides); `warnings` are passed through.
pub fn prepare_case(
    case: Case,
    warnings: Vec<String>,
    out: Option<&Path>,
    force: bool,
) -> Result<Prepared> {
    let root = out
        .map(Path::to_path_buf)
        .unwrap_or_else(|| default_run_dir(&case.name));
    let run_dir = RunDir::new(&root);
    let hash = resolved::case_hash(&case)?;
    let text = resolved::to_resolved_toml(&case)?;

    let mut unchanged = false;
    if run_dir.is_prepared() {
        let old = std::fs::read_to_string(run_dir.resolved_case()).unwrap_or_default();
        let old_hash = crate::case::parse_case(&old, &run_dir.resolved_case())
            .ok()
            .and_then(|l| resolved::case_hash(&l.case).ok());
        if old_hash.as_deref() == Some(hash.as_str()) {
            unchanged = true;
        } else if !force {
            return Err(Error::Usage(format!(
                "{} already holds a different case; use --force to re-prepare it (its finished stages will re-run where their inputs changed), or -o to pick another directory",
                root.display()
            )));
        }
    } else {
        crate::io::output_path::check_dir("run directory", &root)?;
    }
    std::fs::create_dir_all(&root).map_err(|e| Error::io(&root, e))?;
    let _lock = RunLock::acquire(&run_dir.lock())?;
    std::fs::create_dir_all(run_dir.logs()).map_err(|e| Error::io(run_dir.logs(), e))?;
    if !unchanged {
        write_atomic(&run_dir.resolved_case(), text.as_bytes())?;
        write_json_atomic(&run_dir.plan(), &Plan::for_case(&case, &hash))?;
    }
    let rendered = super::engines::render_external_inputs(&case, &run_dir)?;
    Ok(Prepared {
        run_dir,
        warnings,
        rendered,
        unchanged,
    })
}

/// The DEM engines' parameter checks on a validated case (the native engine's and
/// LIGGGHTS'), so that a case one of them would refuse at run time is refused now, naming
/// the case file (and the field's line where the engine names the field).
pub fn check_engines(loaded: &LoadedCase) -> Result<()> {
    let case: &Case = &loaded.case;
    let as_case_error = |e: Error| {
        let message = match e {
            Error::Stage { message, .. } | Error::Usage(message) => message,
            other => return other,
        };
        // The native engine words its findings `field.name: what is wrong`.
        let (field, message) = match message.split_once(": ") {
            Some((f, m)) if f.contains('.') && !f.contains(' ') => (f.to_string(), m.to_string()),
            _ => (String::new(), message),
        };
        Error::Case {
            file: loaded.path.clone(),
            line: crate::case::spans::line_of_path(&loaded.text, &field),
            field,
            value: None,
            message,
        }
    };
    crate::dem::DemParams::from_case(case)
        .validate()
        .map_err(as_case_error)?;
    crate::engine::liggghts::LiggghtsParams::from_case(case).map_err(as_case_error)?;
    Ok(())
}
