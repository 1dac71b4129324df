//! What `calsim doctor` reports: every external tool calsim can drive, where it
//! was found and its version, asked of the tool itself.
//!
//! - LIGGGHTS: the banner it prints on start ("LIGGGHTS-PUBLIC 3.8.0"), from a
//!   run with no input;
//! - OpenFOAM: `WM_PROJECT_VERSION` of the installation's `etc/bashrc` ("v1912");
//! - PyBaMM: the installed distribution's version, read by the venv's Python
//!   (`importlib.metadata`, which does not import PyBaMM, so it takes a fraction of a second);
//! - Open MPI: the first line of `mpirun --version`.
//!
//! Probes run through [`super::runner`] (the one place calsim starts programs) in a
//! scratch directory under the system temp directory, with a 30 s timeout each; a
//! probe that fails leaves the version unknown rather than failing the command.

use super::runner::{self, ExternalCommand};
use super::tools::{self, ToolInfo};
use std::path::{Path, PathBuf};
use std::time::Duration;

/// Longest a version probe may take.
pub const PROBE_TIMEOUT: Duration = Duration::from_secs(30);

/// Every external tool, found or not, with its version when found.
pub fn installed_tools() -> Vec<ToolInfo> {
    let scratch = std::env::temp_dir().join(format!("calsim-doctor-{}", std::process::id()));
    let liggghts = tools::liggghts();
    let openfoam = tools::openfoam_dir();
    let python = tools::pybamm_python();
    let mpirun = tools::which("mpirun");
    let out = vec![
        ToolInfo {
            name: "liggghts",
            version: liggghts.as_deref().and_then(|p| {
                probe(&scratch, p, &[], tools::liggghts_env(), &|l| {
                    l.strip_prefix("LIGGGHTS (Version ")
                        .and_then(|r| r.split(',').next())
                        .map(str::to_string)
                })
            }),
            path: liggghts,
            hint: tools::INSTALL_HINT,
        },
        ToolInfo {
            name: "openfoam (WM_PROJECT_DIR)",
            version: openfoam.as_deref().and_then(openfoam_version),
            path: openfoam,
            hint: tools::INSTALL_HINT,
        },
        ToolInfo {
            name: "pybamm python",
            version: python.as_deref().and_then(|p| {
                let script = "import importlib.metadata as m, sys; \
                              print('PyBaMM', m.version('pybamm'), 'on Python', sys.version.split()[0])";
                probe(&scratch, p, &["-c", script], Vec::new(), &|l| {
                    l.starts_with("PyBaMM ").then(|| l.to_string())
                })
            }),
            path: python,
            hint: tools::INSTALL_HINT,
        },
        ToolInfo {
            name: "mpirun",
            version: mpirun.as_deref().and_then(|p| {
                probe(&scratch, p, &["--version"], Vec::new(), &|l| {
                    l.strip_prefix("mpirun ").map(str::to_string)
                })
            }),
            path: mpirun,
            hint: tools::INSTALL_HINT,
        },
    ];
    let _ = std::fs::remove_dir_all(&scratch);
    out
}

/// `WM_PROJECT_VERSION` as the installation's `etc/bashrc` exports it.
fn openfoam_version(dir: &Path) -> Option<String> {
    let text = std::fs::read_to_string(dir.join("etc/bashrc")).ok()?;
    text.lines().find_map(|l| {
        l.trim()
            .strip_prefix("export WM_PROJECT_VERSION=")
            .map(|v| v.trim_matches('"').to_string())
    })
}

/// Run `program args` in `scratch` and return the first output line `pick` accepts.
fn probe(
    scratch: &Path,
    program: &Path,
    args: &[&str],
    env: Vec<(String, String)>,
    pick: &(dyn Fn(&str) -> Option<String> + Sync),
) -> Option<String> {
    std::fs::create_dir_all(scratch).ok()?;
    let name = program.file_name()?.to_string_lossy().into_owned();
    let log: PathBuf = scratch.join(format!("{name}.log"));
    let cmd = ExternalCommand::new(program, scratch, &log)
        .args(args.iter().copied())
        .envs(env)
        .timeout(PROBE_TIMEOUT);
    let mut found: Option<String> = None;
    let mut on_line = |l: &str| {
        if found.is_none() {
            found = pick(l.trim());
        }
    };
    // A tool that exits non-zero after printing its version still told it.
    let _ = runner::run(&cmd, &mut on_line);
    found
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn openfoam_version_comes_from_bashrc() {
        let t = std::env::temp_dir().join(format!("calsim-of-version-{}", std::process::id()));
        std::fs::create_dir_all(t.join("etc")).unwrap();
        std::fs::write(
            t.join("etc/bashrc"),
            "# comment\nexport WM_PROJECT=OpenFOAM\nexport WM_PROJECT_VERSION=v1912\n",
        )
        .unwrap();
        assert_eq!(openfoam_version(&t).as_deref(), Some("v1912"));
        std::fs::remove_dir_all(&t).unwrap();
        assert_eq!(openfoam_version(Path::new("/nonexistent")), None);
    }
}
