//! Finding the external tools calsim drives, and the skip-or-fail rule for tests.
//!
//! - LIGGGHTS: `liggghts` on PATH (Debian package), or `CALSIM_LIGGGHTS`.
//! - OpenFOAM: `simpleFoam` on PATH (Debian package `openfoam`, v1912); every
//!   OpenFOAM application needs `WM_PROJECT_DIR` (see [`openfoam_env`]).
//! - PyBaMM: the venv made by `scripts/install-solvers.sh` (`/opt/calsim-venv`),
//!   or the interpreter named by `CALSIM_PYTHON`.

use serde::Serialize;
use std::path::{Path, PathBuf};

/// An external tool as found on this machine.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ToolInfo {
    pub name: &'static str,
    pub path: Option<PathBuf>,
    pub version: Option<String>,
    /// How to install it when missing.
    pub hint: &'static str,
}

/// The hint printed when a tool is missing.
pub const INSTALL_HINT: &str = "run scripts/install-solvers.sh (as root) to install it";

/// Search PATH for an executable.
pub fn which(program: &str) -> Option<PathBuf> {
    let p = Path::new(program);
    if p.components().count() > 1 {
        return is_executable(p).then(|| p.to_path_buf());
    }
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|dir| dir.join(program))
        .find(|candidate| is_executable(candidate))
}

fn is_executable(p: &Path) -> bool {
    use std::os::unix::fs::PermissionsExt;
    std::fs::metadata(p)
        .map(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
        .unwrap_or(false)
}

/// The LIGGGHTS executable.
pub fn liggghts() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("CALSIM_LIGGGHTS") {
        return which(&p.to_string_lossy());
    }
    which("liggghts").or_else(|| which("lmp_auto"))
}

/// The OpenFOAM installation directory (`WM_PROJECT_DIR`), when simpleFoam is on PATH.
pub fn openfoam_dir() -> Option<PathBuf> {
    which("simpleFoam")?;
    if let Some(d) = std::env::var_os("WM_PROJECT_DIR") {
        return Some(PathBuf::from(d));
    }
    let debian = PathBuf::from("/usr/share/openfoam");
    debian.is_dir().then_some(debian)
}

/// Environment every OpenFOAM application needs.
pub fn openfoam_env() -> Vec<(String, String)> {
    let dir = openfoam_dir().unwrap_or_else(|| PathBuf::from("/usr/share/openfoam"));
    vec![(
        "WM_PROJECT_DIR".to_string(),
        dir.to_string_lossy().into_owned(),
    )]
}

/// Environment for a LIGGGHTS process. Debian's LIGGGHTS is linked with Open MPI 4, whose
/// singleton start (a binary run without `mpirun`) forks an `orted` daemon; when that fails
/// (seen here after an interrupted run: "Unable to start a daemon on the local node") the run
/// dies in `MPI_Init` before reading its deck. calsim runs LIGGGHTS as one process, which needs
/// no daemon, so it asks Open MPI to start the singleton isolated.
pub fn liggghts_env() -> Vec<(String, String)> {
    vec![(
        "OMPI_MCA_ess_singleton_isolated".to_string(),
        "1".to_string(),
    )]
}

/// The Python interpreter with PyBaMM.
pub fn pybamm_python() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("CALSIM_PYTHON") {
        return which(&p.to_string_lossy());
    }
    let venv = std::env::var_os("CALSIM_VENV")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("/opt/calsim-venv"));
    let py = venv.join("bin/python");
    is_executable(&py).then_some(py)
}

/// True when tests must fail rather than skip on a missing external tool.
pub fn external_required() -> bool {
    std::env::var("CALSIM_REQUIRE_EXTERNAL").is_ok_and(|v| v == "1")
}

/// For tests: `Some(path)` when the tool is there; otherwise print why the test
/// is skipped and return `None`, or panic when `CALSIM_REQUIRE_EXTERNAL=1`.
///
/// `tool` is one of "liggghts", "openfoam", "pybamm".
pub fn require_or_skip(tool: &str, test: &str) -> Option<PathBuf> {
    let found = match tool {
        "liggghts" => liggghts(),
        "openfoam" => openfoam_dir(),
        "pybamm" => pybamm_python(),
        other => which(other),
    };
    match found {
        Some(p) => Some(p),
        None if external_required() => {
            panic!("{test}: {tool} is required (CALSIM_REQUIRE_EXTERNAL=1) but not found; {INSTALL_HINT}")
        }
        None => {
            eprintln!("skipping {test}: {tool} not found ({INSTALL_HINT})");
            None
        }
    }
}
