//! Stage manifests: what finished, from which inputs, with which engine.
//!
//! Every stage item writes its outputs first and `manifest.json` last,
//! atomically (temporary file + rename), so a manifest on disk means the item
//! is complete. An item is current when its manifest's inputs and engine equal
//! the ones the run would use now and the outputs it recorded are still the bytes
//! it wrote ([`damaged_output`]); otherwise it re-runs (and, since its outputs
//! change, so do the items that hash them). A failed item writes
//! `failure.json` instead, which never counts as done. The record types live in
//! `model::stage_record` because the report reads them too; their writing,
//! hashing and currency rules are here.

use crate::{Error, Result};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

pub use crate::model::stage_record::{Failure, Manifest, FAILURE, MANIFEST};

/// blake3 hex of bytes.
pub fn hash_bytes(bytes: &[u8]) -> String {
    blake3::hash(bytes).to_hex().to_string()
}

/// blake3 hex of a file's content.
pub fn hash_file(path: &Path) -> Result<String> {
    let mut hasher = blake3::Hasher::new();
    let mut f = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    std::io::copy(&mut f, &mut hasher).map_err(|e| Error::io(path, e))?;
    Ok(hasher.finalize().to_hex().to_string())
}

/// blake3 hex of a value's canonical JSON.
pub fn hash_json<T: Serialize>(value: &T) -> String {
    hash_bytes(&serde_json::to_vec(value).unwrap_or_default())
}

/// Write `bytes` to `path` atomically: a temporary file in the same directory, then rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = path.parent().unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let tmp = dir.join(format!(
        ".{}.tmp-{}",
        path.file_name().and_then(|n| n.to_str()).unwrap_or("file"),
        std::process::id()
    ));
    let written = (|| {
        use std::io::Write;
        let mut f = std::fs::File::create(&tmp).map_err(|e| Error::io(&tmp, e))?;
        f.write_all(bytes).map_err(|e| Error::io(&tmp, e))?;
        f.sync_all().map_err(|e| Error::io(&tmp, e))?;
        std::fs::rename(&tmp, path).map_err(|e| Error::io(path, e))
    })();
    if written.is_err() {
        // A full disk must not leave the half-written file behind.
        let _ = std::fs::remove_file(&tmp);
    }
    written
}

/// Remove the temporary files [`write_atomic`] leaves when its process was killed
/// (`.NAME.tmp-PID` whose PID is gone) anywhere under `root`; `calsim run` calls it once
/// it holds the run lock. Returns how many it removed.
pub fn remove_stale_temps(root: &Path) -> usize {
    let mut removed = 0;
    let Ok(entries) = std::fs::read_dir(root) else {
        return 0;
    };
    for e in entries.flatten() {
        let path = e.path();
        let Ok(kind) = e.file_type() else { continue };
        if kind.is_dir() {
            removed += remove_stale_temps(&path);
            continue;
        }
        let name = e.file_name().to_string_lossy().into_owned();
        let pid = name
            .strip_prefix('.')
            .and_then(|n| n.rsplit_once(".tmp-"))
            .and_then(|(_, pid)| pid.parse::<i32>().ok());
        if let Some(pid) = pid {
            if !super::lock::process_alive(pid) && std::fs::remove_file(&path).is_ok() {
                removed += 1;
            }
        }
    }
    removed
}

/// Write a value as pretty JSON, atomically.
pub fn write_json_atomic<T: Serialize>(path: &Path, value: &T) -> Result<()> {
    let bytes = serde_json::to_vec_pretty(value).map_err(|e| {
        Error::stage(
            "write",
            format!("{}: cannot serialise: {e}", path.display()),
        )
    })?;
    write_atomic(path, &bytes)
}

/// Read a JSON file into a value; a malformed file is bad input (exit 2).
pub fn read_json<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<T> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    serde_json::from_slice(&bytes).map_err(|e| Error::input(path, format!("malformed JSON: {e}")))
}

/// Current UTC time as RFC 3339 (seconds).
pub fn now_utc() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs() as i64)
        .unwrap_or(0);
    let days = secs.div_euclid(86_400);
    let rem = secs.rem_euclid(86_400);
    let (y, m, d) = civil_from_days(days);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        (rem / 60) % 60,
        rem % 60
    )
}

/// Gregorian date from days since 1970-01-01 (H. Hinnant's algorithm).
fn civil_from_days(z: i64) -> (i64, u32, u32) {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let y = yoe + era * 400;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    (if m <= 2 { y + 1 } else { y }, m, d)
}

impl Manifest {
    /// A manifest for a finished item.
    pub fn new(
        stage: &str,
        item: &str,
        engine: &str,
        engine_version: &str,
        inputs: BTreeMap<String, String>,
    ) -> Self {
        Manifest {
            stage: stage.into(),
            item: item.into(),
            engine: engine.into(),
            engine_version: engine_version.into(),
            calsim_version: crate::VERSION.into(),
            inputs,
            outputs: BTreeMap::new(),
            command: std::env::args().collect::<Vec<_>>().join(" "),
            wall_s: 0.0,
            finished_utc: now_utc(),
            status: "done".into(),
            notes: Vec::new(),
        }
    }

    /// Record the content hash of each output file (paths inside `dir`, or relative to
    /// it), read back from disk after the item wrote it.
    pub fn record_outputs<P: AsRef<Path>>(&mut self, dir: &Path, files: &[P]) -> Result<()> {
        for file in files {
            let rel = file.as_ref().strip_prefix(dir).unwrap_or(file.as_ref());
            let hash = hash_file(&dir.join(rel))?;
            self.outputs
                .insert(rel.to_string_lossy().into_owned(), hash);
        }
        Ok(())
    }

    /// Write it last into `dir` (atomically) and remove any old failure record.
    pub fn write(&self, dir: &Path) -> Result<()> {
        let _ = std::fs::remove_file(dir.join(FAILURE));
        write_json_atomic(&dir.join(MANIFEST), self)
    }

    /// The manifest in `dir`, if there is a readable one.
    pub fn read(dir: &Path) -> Option<Manifest> {
        let bytes = std::fs::read(dir.join(MANIFEST)).ok()?;
        serde_json::from_slice(&bytes).ok()
    }
}

/// Is the item in `dir` finished with these inputs and this engine, with its outputs intact?
pub fn is_current(dir: &Path, engine: &str, inputs: &BTreeMap<String, String>) -> bool {
    Manifest::read(dir).is_some_and(|m| {
        m.status == "done"
            && m.engine == engine
            && &m.inputs == inputs
            && damaged_output(dir, &m).is_none()
    })
}

/// The first output `m` recorded (in `dir`) that is gone or no longer the bytes the item
/// wrote, as a reason ("its output pore.json changed after it was written"): a damaged
/// or edited file under an intact manifest is not a finished result.
pub fn damaged_output(dir: &Path, m: &Manifest) -> Option<String> {
    m.outputs
        .iter()
        .find_map(|(rel, want)| match hash_file(&dir.join(rel)) {
            Ok(hash) if &hash == want => None,
            Ok(_) => Some(format!("its output {rel} changed after it was written")),
            Err(_) => Some(format!("its output {rel} is missing or unreadable")),
        })
}

/// Record a failure in `dir` (and drop a stale manifest so the item never counts as done).
pub fn write_failure(
    dir: &Path,
    stage: &str,
    item: &str,
    engine: &str,
    error: &Error,
) -> Result<PathBuf> {
    let _ = std::fs::remove_file(dir.join(MANIFEST));
    let f = Failure {
        stage: stage.into(),
        item: item.into(),
        engine: engine.into(),
        error: error.to_string(),
        log: match error {
            Error::Solver { log, .. } => Some(log.clone()),
            _ => None,
        },
        finished_utc: now_utc(),
    };
    let path = dir.join(FAILURE);
    write_json_atomic(&path, &f)?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn current_only_with_equal_inputs_and_engine() {
        let d = tempfile::tempdir().unwrap();
        let mut inputs = BTreeMap::new();
        inputs.insert("packing".to_string(), hash_bytes(b"a"));
        assert!(!is_current(d.path(), "native", &inputs));
        Manifest::new("pore", "10", "native", "0.1", inputs.clone())
            .write(d.path())
            .unwrap();
        assert!(is_current(d.path(), "native", &inputs));
        assert!(!is_current(d.path(), "openfoam", &inputs));
        let mut changed = inputs.clone();
        changed.insert("packing".to_string(), hash_bytes(b"b"));
        assert!(!is_current(d.path(), "native", &changed));
        // A failure record removes the manifest.
        write_failure(d.path(), "pore", "10", "native", &Error::stage("pore", "x")).unwrap();
        assert!(!is_current(d.path(), "native", &inputs));
    }

    #[test]
    fn an_output_changed_or_removed_after_the_manifest_makes_the_item_not_current() {
        let d = tempfile::tempdir().unwrap();
        let inputs = BTreeMap::from([("case".to_string(), hash_bytes(b"c"))]);
        std::fs::write(d.path().join("pore.json"), b"{}").unwrap();
        std::fs::write(d.path().join("solid.npy"), b"abc").unwrap();
        let mut m = Manifest::new("pore", "10", "native", "0.1", inputs.clone());
        m.record_outputs(d.path(), &[d.path().join("pore.json"), "solid.npy".into()])
            .unwrap();
        m.write(d.path()).unwrap();
        assert!(is_current(d.path(), "native", &inputs));
        let read = Manifest::read(d.path()).unwrap();
        assert_eq!(
            read.outputs.keys().collect::<Vec<_>>(),
            ["pore.json", "solid.npy"]
        );

        std::fs::write(d.path().join("solid.npy"), b"abd").unwrap();
        assert!(!is_current(d.path(), "native", &inputs));
        assert_eq!(
            damaged_output(d.path(), &read).as_deref(),
            Some("its output solid.npy changed after it was written")
        );
        std::fs::write(d.path().join("solid.npy"), b"abc").unwrap();
        assert!(is_current(d.path(), "native", &inputs));
        std::fs::remove_file(d.path().join("pore.json")).unwrap();
        assert_eq!(
            damaged_output(d.path(), &read).as_deref(),
            Some("its output pore.json is missing or unreadable")
        );
    }

    #[test]
    fn a_failed_solver_leaves_its_log_in_the_failure_record() {
        let d = tempfile::tempdir().unwrap();
        let solver = Error::Solver {
            command: "simpleFoam".into(),
            status: "exit status: 1".into(),
            log: "logs/flow-0-x.log".into(),
            tail: "FOAM FATAL ERROR".into(),
        };
        let path = write_failure(d.path(), "flow", "0/x", "openfoam", &solver).unwrap();
        let f: Failure = read_json(&path).unwrap();
        assert_eq!(f.log, Some(PathBuf::from("logs/flow-0-x.log")));
        assert!(f.error.contains("FOAM FATAL ERROR"), "{}", f.error);
        // Other errors have no log, and the field is then left out of the file.
        let path =
            write_failure(d.path(), "pore", "10", "native", &Error::stage("pore", "x")).unwrap();
        assert_eq!(read_json::<Failure>(&path).unwrap().log, None);
        assert!(!std::fs::read_to_string(&path).unwrap().contains("\"log\""));
    }

    #[test]
    fn atomic_write_leaves_no_temporary() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("x.json");
        write_atomic(&p, b"{}").unwrap();
        let names: Vec<_> = std::fs::read_dir(d.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 1);
    }

    #[test]
    fn dates_are_gregorian() {
        assert_eq!(civil_from_days(0), (1970, 1, 1));
        assert_eq!(civil_from_days(20_801), (2026, 12, 14));
    }
}
