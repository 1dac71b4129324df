//! The library's error type and the exit codes the binary maps it to.
//!
//! Exit codes (pinned in DESIGN.md): 0 success; 1 a stage or solver failed;
//! 2 bad usage or bad input (case file, image, dump, archive); 3 a comparison
//! (crossval, reproduce, verify) found differences beyond tolerance.

use std::path::PathBuf;

/// Result alias used throughout the library.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Everything that can go wrong, with the data its message needs.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A case file is wrong: names the file, the line, the field and the fix.
    #[error("{}", format_case_error(.file, *.line, .field, .value.as_deref(), .message))]
    Case {
        file: PathBuf,
        /// 1-based line, when the field could be located in the file.
        line: Option<usize>,
        /// Dotted field path such as `particles.count` (empty for whole-file errors).
        field: String,
        /// The offending value as written, when there is one.
        value: Option<String>,
        message: String,
    },

    /// Any other bad input file (image, dump, archive, run directory content).
    #[error("{}: {message}", .file.display())]
    Input { file: PathBuf, message: String },

    /// Bad command-line usage that clap cannot catch (conflicting options, missing run dir).
    #[error("{0}")]
    Usage(String),

    /// An external command failed; `tail` holds the last lines of its log.
    #[error("{command} failed ({status}); log: {}\n--- last lines of the log ---\n{tail}", .log.display())]
    Solver {
        command: String,
        status: String,
        log: PathBuf,
        tail: String,
    },

    /// An external tool calsim needs is not installed.
    #[error("{tool} not found: {hint}")]
    ToolMissing { tool: String, hint: String },

    /// A stage failed for a reason that is not bad input (divergence, lost atoms, ...).
    #[error("stage {stage} failed: {message}")]
    Stage { stage: String, message: String },

    /// A part of calsim that is not built yet; `hint` says what to use instead.
    #[error("{what} is not built yet; {hint}")]
    NotBuilt { what: String, hint: String },

    /// Another calsim process holds the run directory.
    #[error("{}", .0)]
    Locked(String),

    /// A comparison found differences beyond tolerance (crossval, verify, reproduce).
    #[error("{0}")]
    Mismatch(String),

    /// An I/O error on a named path.
    #[error("{}: {source}", .path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },

    /// The user interrupted the run (Ctrl-C); finished items are kept.
    #[error("interrupted: finished items are kept; run the same command again to resume")]
    Interrupted,
}

/// `case.toml:12: particles.count = -5: must be a positive integer`.
fn format_case_error(
    file: &std::path::Path,
    line: Option<usize>,
    field: &str,
    value: Option<&str>,
    message: &str,
) -> String {
    let place = match line {
        Some(l) => format!("{}:{l}", file.display()),
        None => file.display().to_string(),
    };
    match (field.is_empty(), value) {
        (true, _) => format!("{place}: {message}"),
        (false, Some(v)) => format!("{place}: {field} = {v}: {message}"),
        (false, None) => format!("{place}: {field}: {message}"),
    }
}

impl Error {
    /// The process exit code for this error (see the module doc).
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Case { .. } | Error::Input { .. } | Error::Usage(_) | Error::Locked(_) => 2,
            Error::Mismatch(_) => 3,
            Error::Solver { .. }
            | Error::ToolMissing { .. }
            | Error::Stage { .. }
            | Error::NotBuilt { .. }
            | Error::Io { .. }
            | Error::Interrupted => 1,
        }
    }

    /// Shorthand for an I/O error on `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            source,
        }
    }

    /// Shorthand for a bad input file.
    pub fn input(file: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        Error::Input {
            file: file.into(),
            message: message.into(),
        }
    }

    /// An I/O error opening or reading a file the user named on the command line
    /// (an image, an archive): a missing, unreadable or directory path is bad input
    /// (exit 2) with what to check; anything else (a disk error mid-read) stays an
    /// I/O failure (exit 1).
    pub fn user_file(path: impl Into<PathBuf>, what: &str, source: std::io::Error) -> Self {
        use std::io::ErrorKind;
        let path = path.into();
        let hint = match source.kind() {
            ErrorKind::NotFound => "does not exist; check the path",
            ErrorKind::PermissionDenied => {
                "is not readable (permission denied); check its permissions"
            }
            ErrorKind::IsADirectory => "is a directory; give the file itself",
            _ => return Error::Io { path, source },
        };
        Error::Input {
            file: path,
            message: format!("cannot read the {what}: it {hint}"),
        }
    }

    /// A directory given as a run directory that `calsim prepare` did not make:
    /// `lacks` says what is missing (e.g. "no case.resolved.toml"). One wording
    /// for `run`, `status`, `crossval`, `collect` and `archive` (exit 2).
    pub fn not_a_run_dir(dir: &std::path::Path, lacks: &str) -> Self {
        Error::Usage(format!(
            "{} is not a run directory ({lacks}): run `calsim prepare CASE.toml -o {}` first",
            dir.display(),
            dir.display()
        ))
    }

    /// Shorthand for a failed stage.
    pub fn stage(stage: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Stage {
            stage: stage.into(),
            message: message.into(),
        }
    }
}
