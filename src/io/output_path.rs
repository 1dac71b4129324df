//! Output paths checked before any work, so that a command whose results could not be
//! written fails at once (exit 2, naming the path and the fix) instead of after its solves.
//!
//! - [`check_dir`]: a directory the command writes into (created if missing).
//! - [`check_file`]: a file the command writes (its directory created if missing).
//!
//! Writability is tried, not inferred from permission bits (which the superuser and
//! read-only mounts make unreliable): a probe file is created in the nearest existing
//! directory and removed at once. Nothing else is created.

use crate::{Error, Result};
use std::path::{Path, PathBuf};

/// `path` is, or can become, a writable directory. `what` names it in the message (the
/// option, e.g. `--vtk`, or the kind of directory).
pub fn check_dir(what: &str, path: &Path) -> Result<()> {
    if path.exists() && !path.is_dir() {
        return Err(Error::Usage(format!(
            "{what} {}: exists and is not a directory; give a directory (it is created if missing)",
            path.display()
        )));
    }
    let base = existing_base(what, path)?;
    probe(what, path, &base)
}

/// `path` can be written as a file: it is not a directory, and its directory is, or can
/// become, a writable directory. `example` is a file name the message suggests inside a
/// directory given instead.
pub fn check_file(what: &str, path: &Path, example: &str) -> Result<()> {
    if path.is_dir() {
        return Err(Error::Usage(format!(
            "{what} {}: is a directory; give a file name, e.g. {}",
            path.display(),
            path.join(example).display()
        )));
    }
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let base = existing_base(what, &parent)?;
    probe(what, path, &base)
}

/// The nearest existing ancestor of `path` (itself included), which must be a directory
/// for `path` to be created under it.
fn existing_base(what: &str, path: &Path) -> Result<PathBuf> {
    let mut cur = path.to_path_buf();
    loop {
        if cur.as_os_str().is_empty() {
            return Ok(PathBuf::from("."));
        }
        if cur.exists() {
            if cur.is_dir() {
                return Ok(cur);
            }
            return Err(Error::Usage(format!(
                "{what} {}: {} is not a directory, so nothing can be created under it; choose another path",
                path.display(),
                cur.display()
            )));
        }
        match cur.parent() {
            Some(p) => cur = p.to_path_buf(),
            None => return Ok(PathBuf::from(".")),
        }
    }
}

/// Create and remove a probe file in `dir`.
fn probe(what: &str, path: &Path, dir: &Path) -> Result<()> {
    let file = dir.join(format!(".calsim-write-check-{}", std::process::id()));
    match std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&file)
    {
        Ok(_) => {
            let _ = std::fs::remove_file(&file);
            Ok(())
        }
        // A probe left by a killed process of the same pid: the directory is writable.
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => Ok(()),
        Err(e) => Err(Error::Usage(format!(
            "{what} {}: cannot write in {}: {e}; choose a writable directory",
            path.display(),
            dir.display()
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrong_kinds_are_refused_and_missing_directories_accepted() {
        let t = std::env::temp_dir().join(format!("calsim-output-path-{}", std::process::id()));
        std::fs::create_dir_all(&t).unwrap();
        let file = t.join("a-file");
        std::fs::write(&file, "x").unwrap();
        assert!(check_dir("-o", &t.join("new/deeper")).is_ok());
        assert!(check_file("-o", &t.join("new/run.tar.zst"), "run.tar.zst").is_ok());
        let e = check_dir("-o", &file).unwrap_err().to_string();
        assert!(e.contains("exists and is not a directory"), "{e}");
        let e = check_dir("-o", &file.join("sub")).unwrap_err().to_string();
        assert!(e.contains("a-file is not a directory"), "{e}");
        let e = check_file("-o", &t, "run.tar.zst").unwrap_err().to_string();
        assert!(e.contains("is a directory; give a file name"), "{e}");
        let e = check_file("-o", &file.join("x.tar.zst"), "run.tar.zst").unwrap_err();
        assert_eq!(e.exit_code(), 2);
        assert!(!t.join("new").exists(), "a check created a directory");
        std::fs::remove_dir_all(&t).unwrap();
    }
}
