//! `calsim verify ARCHIVE`: check every file of an archive against its hash list.
//!
//! [`inspect`] reads the whole archive once, hashing every entry, and returns
//! a [`VerifyReport`] naming each file that differs (size or blake3), is
//! missing, or is in the archive but not listed, and each member that is not a regular
//! file or directory (a link, a FIFO, a device: calsim never writes those). [`verify`] turns any problem
//! into [`Error::Mismatch`] (exit 3). An unreadable, truncated or non-calsim
//! archive, or one of another schema, is [`Error::Input`] (exit 2).

use super::archive::{open_tar, unreadable, ArchiveManifest, FileHash, B3SUMS_FILE, HASHES_FILE};
use crate::{Error, Result};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::io::Read;
use std::path::{Path, PathBuf};

/// A file that does not match its hash list.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct FileProblem {
    pub path: String,
    /// "differs", "missing", "not listed" or what a member that is not a regular file is.
    pub problem: String,
    pub expected: Option<FileHash>,
    pub found: Option<FileHash>,
}

/// The result of checking an archive.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VerifyReport {
    pub archive: PathBuf,
    pub manifest: ArchiveManifest,
    /// Files whose size and hash match.
    pub files_ok: usize,
    pub problems: Vec<FileProblem>,
}

impl VerifyReport {
    /// True when every listed file is there and matches, and nothing else is.
    pub fn ok(&self) -> bool {
        self.problems.is_empty()
    }
}

impl std::fmt::Display for VerifyReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "{}: case {}, calsim {}, {} files listed",
            self.archive.display(),
            self.manifest.case,
            self.manifest.calsim_version,
            self.manifest.files.len()
        )?;
        if self.ok() {
            writeln!(f, "all {} files match their blake3 hashes", self.files_ok)
        } else {
            for p in &self.problems {
                writeln!(f, "  {}: {}", p.path, p.problem)?;
            }
            writeln!(
                f,
                "{} problem(s), {} files ok",
                self.problems.len(),
                self.files_ok
            )
        }
    }
}

/// Read and hash every entry of `archive`; problems are data (see [`verify`]).
pub fn inspect(archive: &Path) -> Result<VerifyReport> {
    let mut tar = open_tar(archive)?;
    let mut found: BTreeMap<String, FileHash> = BTreeMap::new();
    let mut hashes_json: Option<Vec<u8>> = None;
    let mut b3sums: Option<Vec<u8>> = None;
    let mut problems = Vec::new();
    let entries = tar.entries().map_err(|e| unreadable(archive, e))?;
    for entry in entries {
        let mut entry = entry.map_err(|e| unreadable(archive, e))?;
        let kind = entry.header().entry_type();
        // A pax global header is metadata for the entries, not a member.
        if kind.is_dir() || kind.is_pax_global_extensions() {
            continue;
        }
        let path = entry
            .path()
            .map_err(|e| unreadable(archive, e))?
            .to_string_lossy()
            .replace('\\', "/");
        if !kind.is_file() {
            // calsim writes only regular files (and directories): anything else was added
            // after, and unpacking it could point outside the run directory.
            problems.push(FileProblem {
                path,
                problem: format!(
                    "{}, not a regular file or directory (calsim archives hold only those)",
                    member_kind(&entry)
                ),
                expected: None,
                found: None,
            });
            continue;
        }
        if path == HASHES_FILE || path == B3SUMS_FILE {
            let mut buf = Vec::new();
            entry
                .read_to_end(&mut buf)
                .map_err(|e| unreadable(archive, e))?;
            if path == HASHES_FILE {
                hashes_json = Some(buf);
            } else {
                b3sums = Some(buf);
            }
            continue;
        }
        let mut h = blake3::Hasher::new();
        let n = std::io::copy(&mut entry, &mut h).map_err(|e| unreadable(archive, e))?;
        found.insert(
            path.clone(),
            FileHash {
                path,
                size: n,
                blake3: h.finalize().to_hex().to_string(),
            },
        );
    }
    let Some(json) = hashes_json else {
        return Err(Error::input(
            archive,
            format!("not a calsim archive: it has no {HASHES_FILE} (write archives with `calsim archive`)"),
        ));
    };
    let manifest: ArchiveManifest = serde_json::from_slice(&json)
        .map_err(|e| Error::input(archive, format!("{HASHES_FILE} cannot be parsed: {e}")))?;
    manifest.check_schema(archive)?;

    let mut files_ok = 0;
    for want in &manifest.files {
        match found.remove(&want.path) {
            None => problems.push(FileProblem {
                path: want.path.clone(),
                problem: "missing".into(),
                expected: Some(want.clone()),
                found: None,
            }),
            Some(got) if got.size != want.size || got.blake3 != want.blake3 => {
                problems.push(FileProblem {
                    path: want.path.clone(),
                    problem: format!(
                        "differs (size {} vs {} listed, blake3 {} vs {} listed)",
                        got.size,
                        want.size,
                        &got.blake3[..16],
                        &want.blake3[..want.blake3.len().min(16)]
                    ),
                    expected: Some(want.clone()),
                    found: Some(got),
                })
            }
            Some(_) => files_ok += 1,
        }
    }
    for (path, got) in found {
        problems.push(FileProblem {
            path,
            problem: "not listed in hashes.json".into(),
            expected: None,
            found: Some(got),
        });
    }
    if b3sums.as_deref() != Some(manifest.b3sums().as_bytes()) {
        problems.push(FileProblem {
            path: B3SUMS_FILE.into(),
            problem: if b3sums.is_none() {
                "missing".into()
            } else {
                format!("differs from {HASHES_FILE}")
            },
            expected: None,
            found: None,
        });
    }
    Ok(VerifyReport {
        archive: archive.to_path_buf(),
        manifest,
        files_ok,
        problems,
    })
}

/// What a tar member that is not a regular file is, for messages ("a symbolic link to
/// ../x").
fn member_kind<R: Read>(entry: &tar::Entry<'_, R>) -> String {
    let kind = entry.header().entry_type();
    let target = || {
        entry
            .link_name()
            .ok()
            .flatten()
            .map(|p| p.display().to_string())
            .unwrap_or_else(|| "?".into())
    };
    if kind.is_symlink() {
        format!("a symbolic link to {}", target())
    } else if kind.is_hard_link() {
        format!("a hard link to {}", target())
    } else if kind.is_fifo() {
        "a FIFO".into()
    } else if kind.is_character_special() {
        "a character device".into()
    } else if kind.is_block_special() {
        "a block device".into()
    } else {
        format!("a tar member of type {:?}", kind.as_byte() as char)
    }
}

/// Check every hash of `archive`: `Ok(report)` when all match,
/// [`Error::Mismatch`] naming each file that differs or is missing (exit 3),
/// [`Error::Input`] for an unreadable / truncated / foreign archive (exit 2).
pub fn verify(archive: &Path) -> Result<VerifyReport> {
    let report = inspect(archive)?;
    if report.ok() {
        return Ok(report);
    }
    let list: Vec<String> = report
        .problems
        .iter()
        .map(|p| format!("{}: {}", p.path, p.problem))
        .collect();
    Err(Error::Mismatch(format!(
        "{}: {} file(s) do not match the archive's hash list:\n  {}",
        archive.display(),
        list.len(),
        list.join("\n  ")
    )))
}
