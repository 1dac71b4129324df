//! Self-contained, hash-listed run archives (`calsim archive`, `.tar.zst`).
//!
//! An archive holds the run directory (resolved case, plan, rendered external
//! inputs, manifests, packings, pore summaries and masks, transport results,
//! results/, logs/) and, first in the tar, two hash lists:
//!
//! - `hashes.json` ([`ArchiveManifest`]): archive schema, case schema, calsim
//!   version, case name, the engines and versions from the manifests, and for
//!   every file its path, size and blake3 hash;
//! - `MANIFEST.blake3`: the same hashes in `b3sum` format, so that after
//!   `tar --zstd -xf` a user can check the files with `b3sum -c MANIFEST.blake3`
//!   without calsim.
//!
//! Flow fields (`flow/*/*/field.json`, large) are stored only with
//! `with_fields`; left-out files are listed in `omitted`. Entries are written
//! in sorted order with [`tar::HeaderMode::Deterministic`], so the same run
//! directory gives the same archive bytes.
//!
//! [`verify`] (in `verify.rs`) checks an archive, [`unpack`] extracts a verified
//! one, [`compare_results`] (in `reproduce.rs`) compares a re-run with it.

pub use super::reproduce::{compare_results, ReproduceItem, ReproduceReport};
pub use super::verify::{inspect, verify, FileProblem, VerifyReport};

use super::results::EngineUse;
use super::rundir::RunData;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

/// Version of the archive layout (`hashes.json` fields, file names).
pub const ARCHIVE_SCHEMA: u32 = 1;
/// Case-file schema this calsim reads.
pub const CASE_SCHEMA: i64 = 1;
/// Name of the hash list inside the archive.
pub const HASHES_FILE: &str = "hashes.json";
/// Name of the `b3sum`-format hash list inside the archive.
pub const B3SUMS_FILE: &str = "MANIFEST.blake3";
/// `format` value of [`ArchiveManifest`].
pub const FORMAT: &str = "calsim-archive";
/// zstd level: archives are written once and read rarely; 9 compresses JSON
/// well while staying fast on 2 cores.
const ZSTD_LEVEL: i32 = 9;

/// One archived file.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct FileHash {
    /// Path relative to the run directory, `/`-separated.
    pub path: String,
    pub size: u64,
    /// blake3, lowercase hex.
    pub blake3: String,
}

/// `hashes.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ArchiveManifest {
    pub format: String,
    pub archive_schema: u32,
    /// `schema` of `case.resolved.toml`.
    pub case_schema: Option<i64>,
    pub calsim_version: String,
    pub case: String,
    pub with_fields: bool,
    /// Engines and versions of every finished stage item (from the manifests).
    pub engines: Vec<EngineUse>,
    pub files: Vec<FileHash>,
    /// Files of the run directory not stored (flow fields without `with_fields`).
    pub omitted: Vec<String>,
}

impl ArchiveManifest {
    /// The `b3sum` text of the file list.
    pub fn b3sums(&self) -> String {
        self.files
            .iter()
            .map(|f| format!("{}  {}\n", f.blake3, f.path))
            .collect()
    }

    /// Refuse a layout or case schema this calsim does not read (exit 2).
    pub fn check_schema(&self, archive: &Path) -> Result<()> {
        if self.format != FORMAT {
            return Err(Error::input(
                archive,
                format!(
                    "not a calsim archive ({HASHES_FILE} has format {:?}, expected {FORMAT:?})",
                    self.format
                ),
            ));
        }
        if self.archive_schema != ARCHIVE_SCHEMA {
            return Err(Error::input(
                archive,
                format!(
                    "archive schema {} (written by calsim {}); this calsim {} reads archive schema {ARCHIVE_SCHEMA}: \
                     use calsim {} to read it",
                    self.archive_schema,
                    self.calsim_version,
                    crate::VERSION,
                    self.calsim_version
                ),
            ));
        }
        if let Some(s) = self.case_schema {
            if s != CASE_SCHEMA {
                return Err(Error::input(
                    archive,
                    format!(
                        "the archived case has schema {s} (calsim {}); this calsim {} reads case schema {CASE_SCHEMA}: \
                         use calsim {} to reproduce it",
                        self.calsim_version,
                        crate::VERSION,
                        self.calsim_version
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// What [`create`] wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct ArchiveInfo {
    pub path: PathBuf,
    pub manifest: ArchiveManifest,
    /// Sum of the stored files' sizes.
    pub bytes_in: u64,
    /// Size of the `.tar.zst`.
    pub bytes_out: u64,
}

/// The line `calsim archive` prints: "wrote FILE (N files, OUT bytes from IN bytes)".
impl std::fmt::Display for ArchiveInfo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "wrote {} ({} files, {} bytes from {} bytes)",
            self.path.display(),
            self.manifest.files.len(),
            self.bytes_out,
            self.bytes_in
        )
    }
}

/// blake3 and size of a file, streaming.
pub fn hash_file(path: &Path) -> Result<(u64, String)> {
    let mut f = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let mut h = blake3::Hasher::new();
    let n = std::io::copy(&mut f, &mut h).map_err(|e| Error::io(path, e))?;
    Ok((n, h.finalize().to_hex().to_string()))
}

/// Is `rel` a flow field (stored only with `with_fields`)?
pub fn is_field_file(rel: &str) -> bool {
    rel.starts_with("flow/") && rel.ends_with("/field.json")
}

/// The run lock and half-written temporary files (`.name.tmp-PID`) are not run content.
pub(crate) fn is_transient(rel: &str) -> bool {
    let name = rel.rsplit('/').next().unwrap_or(rel);
    rel == ".calsim.lock" || (name.starts_with('.') && name.contains(".tmp-"))
}

/// Regular files under `root`, relative, `/`-separated, sorted.
pub(crate) fn walk(root: &Path) -> Result<Vec<String>> {
    fn rec(root: &Path, dir: &Path, out: &mut Vec<String>) -> Result<()> {
        let rd = std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))?;
        for e in rd {
            let e = e.map_err(|e| Error::io(dir, e))?;
            let p = e.path();
            let ft = e.file_type().map_err(|e| Error::io(&p, e))?;
            if ft.is_dir() {
                rec(root, &p, out)?;
            } else if ft.is_file() {
                let rel = p.strip_prefix(root).unwrap_or(&p);
                let parts: Vec<String> = rel
                    .components()
                    .map(|c| c.as_os_str().to_string_lossy().into_owned())
                    .collect();
                out.push(parts.join("/"));
            }
            // Symlinks and special files are not archived: an archive must be self-contained.
        }
        Ok(())
    }
    let mut out = Vec::new();
    rec(root, root, &mut out)?;
    out.sort();
    Ok(out)
}

/// Pack `run_dir` into `out` (`.tar.zst`), see the module doc.
pub fn create(run_dir: &Path, out: &Path, with_fields: bool) -> Result<ArchiveInfo> {
    let run = RunData::load(run_dir)?;
    if !run_dir.join("case.resolved.toml").is_file() {
        return Err(Error::not_a_run_dir(run_dir, "no case.resolved.toml"));
    }
    crate::io::output_path::check_file("archive", out, "run.tar.zst")?;
    let Listing {
        files,
        omitted,
        bytes_in,
    } = list_files(run_dir, out, with_fields, |rel| rel)?;
    let mut engines: Vec<EngineUse> = super::results::provenance(&run).engines;
    engines.sort_by(|a, b| (&a.stage, &a.item).cmp(&(&b.stage, &b.item)));
    let manifest = ArchiveManifest {
        format: FORMAT.to_string(),
        archive_schema: ARCHIVE_SCHEMA,
        case_schema: run.case_schema,
        calsim_version: crate::VERSION.to_string(),
        case: run.case_name.clone(),
        with_fields,
        engines,
        files,
        omitted,
    };
    let bytes_out = write_archive_file(run_dir, out, &manifest)?;
    Ok(ArchiveInfo {
        path: out.to_path_buf(),
        manifest,
        bytes_in,
        bytes_out,
    })
}

/// The files an archive of `root` holds, hashed, and the field files it leaves out.
pub(crate) struct Listing {
    pub files: Vec<FileHash>,
    pub omitted: Vec<String>,
    pub bytes_in: u64,
}

/// Hash every regular file under `root` that an archive written to `out` holds: not the
/// archive itself (`-o` inside the directory), not the hash lists, not transient files
/// (locks, temporaries) and, unless `with_fields`, not the flow fields (listed as omitted).
/// `in_run` maps a path under `root` to the path inside its run directory, by which
/// transient and field files are judged (the identity for a run; a study strips the
/// member's directory).
pub(crate) fn list_files(
    root: &Path,
    out: &Path,
    with_fields: bool,
    in_run: impl Fn(&str) -> &str,
) -> Result<Listing> {
    let out_abs = std::fs::canonicalize(out.parent().unwrap_or(Path::new(".")))
        .ok()
        .and_then(|d| out.file_name().map(|n| d.join(n)));
    let root_abs = std::fs::canonicalize(root).map_err(|e| Error::io(root, e))?;
    let mut listing = Listing {
        files: Vec::new(),
        omitted: Vec::new(),
        bytes_in: 0,
    };
    for rel in walk(root)? {
        if out_abs.as_deref() == Some(root_abs.join(&rel).as_path()) {
            continue;
        }
        if rel == HASHES_FILE || rel == B3SUMS_FILE || is_transient(&rel) {
            continue;
        }
        let inner = in_run(&rel);
        if is_transient(inner) {
            continue;
        }
        if !with_fields && is_field_file(inner) {
            listing.omitted.push(rel);
            continue;
        }
        let (size, blake3) = hash_file(&root.join(&rel))?;
        listing.bytes_in += size;
        listing.files.push(FileHash {
            path: rel,
            size,
            blake3,
        });
    }
    Ok(listing)
}

/// Write the archive of `root` to `out` through a temporary file next to it, renamed when
/// complete (a half-written archive never looks finished); `out`'s directory is created
/// if missing (as `prepare -o` and `transport --vtk` do). Returns the archive's size.
pub(crate) fn write_archive_file(
    root: &Path,
    out: &Path,
    manifest: &ArchiveManifest,
) -> Result<u64> {
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    }
    let tmp = out.with_extension("tmp-calsim");
    if let Err(e) = write_archive(root, &tmp, manifest) {
        let _ = std::fs::remove_file(&tmp);
        return Err(e);
    }
    std::fs::rename(&tmp, out).map_err(|e| Error::io(out, e))?;
    Ok(std::fs::metadata(out).map_err(|e| Error::io(out, e))?.len())
}

fn write_archive(run_dir: &Path, tmp: &Path, manifest: &ArchiveManifest) -> Result<()> {
    let io = |e: std::io::Error| Error::io(tmp, e);
    let file = std::fs::File::create(tmp).map_err(io)?;
    let enc =
        zstd::stream::write::Encoder::new(std::io::BufWriter::new(file), ZSTD_LEVEL).map_err(io)?;
    let mut tar = tar::Builder::new(enc);
    tar.mode(tar::HeaderMode::Deterministic);
    tar.follow_symlinks(false);

    let json = serde_json::to_vec_pretty(manifest)
        .map_err(|e| Error::input(tmp, format!("cannot serialise {HASHES_FILE}: {e}")))?;
    append_bytes(&mut tar, HASHES_FILE, &json).map_err(io)?;
    append_bytes(&mut tar, B3SUMS_FILE, manifest.b3sums().as_bytes()).map_err(io)?;
    for f in &manifest.files {
        let full = run_dir.join(&f.path);
        let mut src = std::fs::File::open(&full).map_err(|e| Error::io(&full, e))?;
        let mut header = tar::Header::new_gnu();
        header.set_size(f.size);
        header.set_mode(0o644);
        header.set_mtime(0);
        header.set_entry_type(tar::EntryType::Regular);
        // Read exactly the hashed size: a file growing meanwhile must not corrupt the tar.
        let mut limited = (&mut src).take(f.size);
        tar.append_data(&mut header, &f.path, &mut limited)
            .map_err(|e| Error::io(&full, e))?;
    }
    // Finish the tar (end-of-archive blocks), then the zstd frame, then flush.
    let enc = tar.into_inner().map_err(io)?;
    let mut buf = enc.finish().map_err(io)?;
    buf.flush().map_err(io)?;
    let file = buf.into_inner().map_err(|e| io(e.into_error()))?;
    file.sync_all().map_err(io)?;
    Ok(())
}

fn append_bytes<W: Write>(
    tar: &mut tar::Builder<W>,
    name: &str,
    data: &[u8],
) -> std::io::Result<()> {
    let mut header = tar::Header::new_gnu();
    header.set_size(data.len() as u64);
    header.set_mode(0o644);
    header.set_mtime(0);
    header.set_entry_type(tar::EntryType::Regular);
    tar.append_data(&mut header, name, data)
}

/// Open an archive as a tar stream over zstd.
pub(crate) fn open_tar(archive: &Path) -> Result<tar::Archive<impl Read>> {
    let f = crate::io::user_file::open_user_file(archive, "archive")?;
    let dec = zstd::stream::read::Decoder::new(f).map_err(|e| Error::io(archive, e))?;
    Ok(tar::Archive::new(dec))
}

/// The message for an archive that cannot be read (exit 2).
pub(crate) fn unreadable(archive: &Path, e: impl std::fmt::Display) -> Error {
    Error::input(
        archive,
        format!("truncated or not a calsim archive (.tar.zst written by `calsim archive`): {e}"),
    )
}

/// Verify `archive` (every hash; see [`verify`]) and extract it into `dir`,
/// which must not exist or be empty. Returns the archive's manifest.
pub fn unpack(archive: &Path, dir: &Path) -> Result<ArchiveManifest> {
    let report = verify(archive)?;
    if dir.exists() {
        let non_empty = std::fs::read_dir(dir)
            .map_err(|e| Error::io(dir, e))?
            .next()
            .is_some();
        if non_empty {
            return Err(Error::Usage(format!(
                "{} is not empty: choose a new directory to unpack into",
                dir.display()
            )));
        }
    }
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let mut tar = open_tar(archive)?;
    // Archived mtimes are 0 (deterministic archives): give the files the unpack time.
    tar.set_preserve_mtime(false);
    let entries = tar.entries().map_err(|e| unreadable(archive, e))?;
    for entry in entries {
        let mut entry = entry.map_err(|e| unreadable(archive, e))?;
        // `unpack_in` refuses paths that would escape `dir` (`..`, absolute).
        let ok = entry.unpack_in(dir).map_err(|e| unreadable(archive, e))?;
        if !ok {
            return Err(Error::input(
                archive,
                "an entry's path leaves the target directory; refusing to unpack",
            ));
        }
    }
    Ok(report.manifest)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn locks_and_temporaries_are_skipped() {
        assert!(is_transient(".calsim.lock"));
        assert!(is_transient("flow/0/x/.manifest.json.tmp-1234"));
        assert!(!is_transient("flow/0/x/manifest.json"));
    }

    #[test]
    fn field_files_are_recognised() {
        assert!(is_field_file("flow/10/x/field.json"));
        assert!(!is_field_file("flow/10/x/transport.json"));
        assert!(!is_field_file("pore/10/field.json"));
    }

    #[test]
    fn other_schema_is_a_clear_error() {
        let mut m = ArchiveManifest {
            format: FORMAT.into(),
            archive_schema: ARCHIVE_SCHEMA,
            case_schema: Some(1),
            calsim_version: "9.9.9".into(),
            case: "c".into(),
            with_fields: false,
            engines: vec![],
            files: vec![],
            omitted: vec![],
        };
        assert!(m.check_schema(Path::new("a.tar.zst")).is_ok());
        m.case_schema = Some(2);
        let e = m.check_schema(Path::new("a.tar.zst")).unwrap_err();
        assert_eq!(e.exit_code(), 2);
        assert!(e.to_string().contains("schema 2"), "{e}");
        assert!(e.to_string().contains("calsim 9.9.9"), "{e}");
        m.case_schema = Some(1);
        m.archive_schema = 7;
        assert!(m
            .check_schema(Path::new("a"))
            .unwrap_err()
            .to_string()
            .contains("archive schema 7"));
    }
}
