//! Reading a (possibly partly) finished run directory for reporting.
//!
//! The layout is the workflow's (see `docs/report.md` and the run-directory
//! contract in DESIGN.md). This reader is deliberately tolerant: anything not
//! there yet is recorded in [`RunData::missing`] instead of failing, because
//! `calsim collect` must work on a run that is still going or partly failed.
//! A file that *is* there but cannot be parsed is an error naming the file —
//! unless its stage has no manifest yet (it may be half written), in which
//! case it is listed as missing.

use crate::model::stage_record::{Failure, Manifest, FAILURE, MANIFEST};
use crate::model::{format_degree, Axis, CellResult, DirectionTransport, Packing, PoreSummary};
use crate::{Error, Result};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// One sample of the top-plate history (`dem/pressure.csv`), as the DEM stage writes it.
pub use crate::dem::PressureSample;

/// What the flow stage left for one degree and direction.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DirectionData {
    pub transport: Option<DirectionTransport>,
    /// `field.json`, when the engine wrote one.
    pub field_path: Option<PathBuf>,
    pub manifest: Option<Manifest>,
}

/// Everything found for one calendering degree.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DegreeData {
    /// Folder / file label as the workflow writes it ("0", "10", "12.5").
    pub label: String,
    pub degree_pct: f64,
    pub packing: Option<Packing>,
    pub pore: Option<PoreSummary>,
    pub pore_manifest: Option<Manifest>,
    /// `pore/<deg>/solid.npy`, when present.
    pub solid_npy: Option<PathBuf>,
    pub flow: BTreeMap<Axis, DirectionData>,
    /// `cell/<deg>/cell.json`, when the cell stage finished.
    pub cell: Option<CellResult>,
}

/// A run directory as the report sees it.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RunData {
    pub dir: PathBuf,
    /// `name` of the resolved case (the folder name when there is no case file).
    pub case_name: String,
    /// blake3 of `case.resolved.toml` (hex), when the file exists.
    pub case_hash: Option<String>,
    /// `schema` of the resolved case.
    pub case_schema: Option<i64>,
    /// Degrees sorted ascending: the case's `calendering.degrees_pct` plus any found on disk.
    pub degrees: Vec<DegreeData>,
    /// Flow directions the case asks for (`flow.directions`, default x, y, z).
    pub directions: Vec<Axis>,
    pub pressure: Vec<PressureSample>,
    /// `dem/dem.json` as written by the engine.
    pub dem_info: Option<serde_json::Value>,
    pub dem_manifest: Option<Manifest>,
    /// Every manifest found (dem, pore, flow, cell), sorted by stage and item.
    pub manifests: Vec<Manifest>,
    pub failures: Vec<Failure>,
    /// Human-readable list of what is not finished ("flow 20/z", ...).
    pub missing: Vec<String>,
}

fn read_text(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|e| Error::io(path, e))
}

/// Parse a JSON file into `T`, the error naming the file.
pub fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T> {
    let text = read_text(path)?;
    serde_json::from_str(&text).map_err(|e| {
        Error::input(
            path,
            format!("cannot parse as {}: {e}", short_type_name::<T>()),
        )
    })
}

fn short_type_name<T>() -> &'static str {
    let full = std::any::type_name::<T>();
    full.rsplit("::").next().unwrap_or(full)
}

/// Read `path` when it exists. `finished` says whether the stage that writes
/// it has its manifest: an unreadable file of an unfinished stage is treated
/// as not there yet; of a finished stage it is an error.
fn read_optional<T: serde::de::DeserializeOwned>(path: &Path, finished: bool) -> Result<Option<T>> {
    if !path.is_file() {
        return Ok(None);
    }
    match read_json(path) {
        Ok(v) => Ok(Some(v)),
        Err(e) if finished => Err(e),
        Err(_) => Ok(None),
    }
}

fn read_manifest(path: &Path) -> Result<Option<Manifest>> {
    read_optional(path, true)
}

/// Sub-directories of `dir` whose names parse as a degree, with the value.
fn degree_dirs(dir: &Path) -> Vec<(String, f64)> {
    let mut out = Vec::new();
    if let Ok(rd) = std::fs::read_dir(dir) {
        for e in rd.flatten() {
            if !e.path().is_dir() {
                continue;
            }
            let name = e.file_name().to_string_lossy().into_owned();
            if let Ok(v) = name.parse::<f64>() {
                out.push((name, v));
            }
        }
    }
    out
}

/// Labels of `dem/packing-<deg>.json` files.
fn packing_files(dem: &Path) -> Vec<(String, f64)> {
    let mut out = Vec::new();
    if let Ok(rd) = std::fs::read_dir(dem) {
        for e in rd.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if let Some(label) = name
                .strip_prefix("packing-")
                .and_then(|s| s.strip_suffix(".json"))
            {
                if let Ok(v) = label.parse::<f64>() {
                    out.push((label.to_string(), v));
                }
            }
        }
    }
    out
}

/// Read `dem/pressure.csv` (header `time_s,strain,top_z_m,top_force_n,top_pressure_pa`).
pub fn read_pressure_csv(path: &Path) -> Result<Vec<PressureSample>> {
    let mut rdr = csv::Reader::from_path(path).map_err(|e| Error::input(path, e.to_string()))?;
    let mut out = Vec::new();
    for (i, rec) in rdr.deserialize::<PressureSample>().enumerate() {
        let rec = rec.map_err(|e| {
            Error::input(
                path,
                format!(
                    "row {}: {e} (expected columns time_s,strain,top_z_m,top_force_n,top_pressure_pa)",
                    i + 2
                ),
            )
        })?;
        out.push(rec);
    }
    Ok(out)
}

fn toml_number(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Integer(i) => Some(*i as f64),
        toml::Value::Float(f) => Some(*f),
        _ => None,
    }
}

impl RunData {
    /// Read everything the report needs from `dir`.
    pub fn load(dir: &Path) -> Result<RunData> {
        if !dir.is_dir() {
            return Err(Error::not_a_run_dir(dir, "does not exist"));
        }
        let mut run = RunData {
            dir: dir.to_path_buf(),
            ..RunData::default()
        };

        // The resolved case: name, schema, degrees, directions. Parsed as a
        // generic table: the schema struct belongs to the case module.
        let case_path = dir.join("case.resolved.toml");
        let mut expected_degrees: Vec<f64> = Vec::new();
        let mut directions: Vec<Axis> = Axis::ALL.to_vec();
        if case_path.is_file() {
            let text = read_text(&case_path)?;
            run.case_hash = Some(blake3::hash(text.as_bytes()).to_hex().to_string());
            let table: toml::Table = text
                .parse()
                .map_err(|e| Error::input(&case_path, format!("cannot parse TOML: {e}")))?;
            if let Some(name) = table.get("name").and_then(|v| v.as_str()) {
                run.case_name = name.to_string();
            }
            run.case_schema = table.get("schema").and_then(|v| v.as_integer());
            if let Some(degs) = table
                .get("calendering")
                .and_then(|c| c.get("degrees_pct"))
                .and_then(|d| d.as_array())
            {
                expected_degrees = degs.iter().filter_map(toml_number).collect();
            }
            if let Some(dirs) = table
                .get("flow")
                .and_then(|c| c.get("directions"))
                .and_then(|d| d.as_array())
            {
                directions = dirs
                    .iter()
                    .filter_map(|d| d.as_str().and_then(Axis::parse))
                    .collect();
            }
        } else if ["dem", "pore", "flow"].iter().any(|s| dir.join(s).is_dir()) {
            // Stage outputs without the case (e.g. copied out of a run): collect
            // what is there and say what is missing.
            run.missing
                .push("case.resolved.toml (run `calsim prepare` first)".to_string());
        } else {
            // Neither a case nor any stage output: a wrong path, not a partial run.
            // Refuse before `collect` creates `results/` in it.
            return Err(Error::not_a_run_dir(
                dir,
                "no case.resolved.toml, no dem/, pore/ or flow/",
            ));
        }
        if run.case_name.is_empty() {
            run.case_name = dir
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_else(|| "run".to_string());
        }
        run.directions = directions;

        // Degrees: from the case and from what is on disk.
        let mut labels: BTreeMap<String, f64> = BTreeMap::new();
        for d in &expected_degrees {
            labels.insert(format_degree(*d), *d);
        }
        for (l, v) in packing_files(&dir.join("dem"))
            .into_iter()
            .chain(degree_dirs(&dir.join("pore")))
            .chain(degree_dirs(&dir.join("flow")))
        {
            // Keep one label per value (the case's spelling wins).
            if !labels.values().any(|x| *x == v) {
                labels.insert(l, v);
            }
        }
        let mut degs: Vec<(String, f64)> = labels.into_iter().collect();
        degs.sort_by(|a, b| a.1.total_cmp(&b.1));

        // DEM stage.
        let dem = dir.join("dem");
        run.dem_manifest = read_manifest(&dem.join(MANIFEST))?;
        let dem_done = run.dem_manifest.is_some();
        run.dem_info = read_optional(&dem.join("dem.json"), dem_done)?;
        let pcsv = dem.join("pressure.csv");
        if pcsv.is_file() {
            match read_pressure_csv(&pcsv) {
                Ok(p) => run.pressure = p,
                Err(e) if dem_done => return Err(e),
                Err(_) => {}
            }
        }
        if !dem_done {
            run.missing
                .push("dem: not finished (no dem/manifest.json)".to_string());
        }
        collect_failure(&dem.join(FAILURE), &mut run.failures)?;

        for (label, value) in degs {
            let mut d = DegreeData {
                label: label.clone(),
                degree_pct: value,
                ..DegreeData::default()
            };
            d.packing = read_optional(&dem.join(format!("packing-{label}.json")), dem_done)?;
            if d.packing.is_none() {
                run.missing.push(format!("dem packing {label} %"));
            }

            let pdir = dir.join("pore").join(&label);
            d.pore_manifest = read_manifest(&pdir.join(MANIFEST))?;
            let pore_done = d.pore_manifest.is_some();
            d.pore = read_optional(&pdir.join("pore.json"), pore_done)?;
            let npy = pdir.join("solid.npy");
            if npy.is_file() && pore_done {
                d.solid_npy = Some(npy);
            }
            let failed = collect_failure(&pdir.join(FAILURE), &mut run.failures)?;
            if !failed && (!pore_done || d.pore.is_none()) {
                run.missing.push(format!("pore {label}"));
            }

            for &axis in &run.directions {
                let fdir = dir.join("flow").join(&label).join(axis.name());
                let manifest = read_manifest(&fdir.join(MANIFEST))?;
                let done = manifest.is_some();
                let transport: Option<DirectionTransport> =
                    read_optional(&fdir.join("transport.json"), done)?;
                let field = fdir.join("field.json");
                let failed = collect_failure(&fdir.join(FAILURE), &mut run.failures)?;
                if !failed && (!done || transport.is_none()) {
                    run.missing.push(format!("flow {label}/{axis}"));
                }
                d.flow.insert(
                    axis,
                    DirectionData {
                        transport: if done { transport } else { None },
                        field_path: (done && field.is_file()).then_some(field),
                        manifest,
                    },
                );
            }
            run.degrees.push(d);
        }

        // Every manifest, for provenance.
        let mut manifests = Vec::new();
        if let Some(m) = &run.dem_manifest {
            manifests.push(m.clone());
        }
        for d in &run.degrees {
            if let Some(m) = &d.pore_manifest {
                manifests.push(m.clone());
            }
            for dd in d.flow.values() {
                if let Some(m) = &dd.manifest {
                    manifests.push(m.clone());
                }
            }
        }
        for d in &mut run.degrees {
            let cdir = dir.join("cell").join(&d.label);
            let m = read_manifest(&cdir.join(MANIFEST))?;
            d.cell = read_optional(&cdir.join("cell.json"), m.is_some())?;
            if m.is_none() {
                d.cell = None;
            }
            manifests.extend(m);
            collect_failure(&cdir.join(FAILURE), &mut run.failures)?;
        }
        run.manifests = manifests;
        for f in &run.failures {
            let log = f.log.as_ref().map(|l| format!(" (log: {})", l.display()));
            run.missing.push(format!(
                "{} {} failed: {}{}",
                f.stage,
                f.item,
                f.error.lines().next().unwrap_or(""),
                log.unwrap_or_default()
            ));
        }
        Ok(run)
    }

    /// Forget what the items in `stale` (item directory, reason) left: their inputs changed
    /// since they ran, so their numbers are not this run's. Each reason joins `missing`.
    pub fn drop_stale(&mut self, stale: &[(PathBuf, String)]) {
        if stale.is_empty() {
            return;
        }
        let is_stale = |d: &Path| stale.iter().any(|(s, _)| s == d);
        if is_stale(&self.dir.join("dem")) {
            self.dem_manifest = None;
            self.dem_info = None;
            self.pressure.clear();
            for d in &mut self.degrees {
                d.packing = None;
            }
        }
        for d in &mut self.degrees {
            if is_stale(&self.dir.join("pore").join(&d.label)) {
                d.pore_manifest = None;
                d.pore = None;
                d.solid_npy = None;
            }
            for (axis, dd) in d.flow.iter_mut() {
                if is_stale(&self.dir.join("flow").join(&d.label).join(axis.name())) {
                    *dd = DirectionData::default();
                }
            }
            if is_stale(&self.dir.join("cell").join(&d.label)) {
                d.cell = None;
            }
        }
        let kept = |m: &Manifest| {
            let dir = match (m.stage.as_str(), m.item.as_str()) {
                ("dem", _) => self.dir.join("dem"),
                (stage, item) => self.dir.join(stage).join(item),
            };
            !is_stale(&dir)
        };
        let manifests: Vec<Manifest> = self.manifests.iter().filter(|m| kept(m)).cloned().collect();
        self.manifests = manifests;
        self.missing
            .extend(stale.iter().map(|(_, reason)| reason.clone()));
    }

    /// The DEM engine name (manifest first, then the packings).
    pub fn dem_engine(&self) -> Option<String> {
        if let Some(m) = &self.dem_manifest {
            if !m.engine.is_empty() {
                return Some(m.engine.clone());
            }
        }
        self.degrees
            .iter()
            .find_map(|d| d.packing.as_ref().map(|p| p.engine.clone()))
    }
}

/// Record `path` when it is a failure record; returns whether it was.
fn collect_failure(path: &Path, out: &mut Vec<Failure>) -> Result<bool> {
    if let Some(f) = read_optional::<Failure>(path, true)? {
        out.push(f);
        return Ok(true);
    }
    Ok(false)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn missing_dir_is_an_input_error() {
        let e = RunData::load(Path::new("/nonexistent/calsim-run")).unwrap_err();
        assert_eq!(e.exit_code(), 2);
    }

    #[test]
    fn empty_dir_is_not_a_run_and_a_bare_stage_dir_lists_everything_missing() {
        let t = tempfile::tempdir().unwrap();
        let e = RunData::load(t.path()).unwrap_err();
        assert_eq!(e.exit_code(), 2);
        assert!(e.to_string().contains("calsim prepare"), "{e}");
        std::fs::create_dir(t.path().join("dem")).unwrap();
        let r = RunData::load(t.path()).unwrap();
        assert!(r.degrees.is_empty());
        assert!(r.missing.iter().any(|m| m.contains("case.resolved.toml")));
        assert!(r.missing.iter().any(|m| m.starts_with("dem")));
    }
}
