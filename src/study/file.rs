//! Study files (`studies/*.toml`): cases or presets, realisations, engine
//! choices and overrides, expanded into the member cases of a study directory.
//!
//! ```toml
//! [study]
//! name = "seed"
//! realisations = 1                  # per case, unless the case says otherwise
//! engines = { dem = "native", flow = "native", cell = "none" }
//! overrides.pore.voxel_size_um = 1.0   # applied to every case (case-file keys)
//!
//! [[case]]
//! preset = "sphere-6um"             # or file = "my-case.toml" (relative to this file)
//! name = "sphere-6um"               # optional; must be unique in the study
//! realisations = 2                  # optional
//! overrides.calendering.degrees_pct = [0, 30]
//!
//! [slurm]                           # optional: for `calsim run DIR --executor slurm`
//! partition = "debug"
//! time = "02:00:00"
//! mem = "8G"
//! cpus_per_task = 2
//! account = "battery"
//! ```
//!
//! A file is a study file when it has a top-level `[study]` table (a case file
//! never has one: unknown keys are errors there). Overrides are case-file keys,
//! merged into the base case in this order: the study's overrides, its engines,
//! the case's overrides; the result is validated like any case file.

use super::index::{Member, SlurmSettings};
use super::slurm_time::{parse_slurm_time, SlurmTime, TIME_FORMS};
use crate::case::{parse_case, presets, Case};
use crate::{Error, Result};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// `[study]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct StudyTable {
    name: String,
    #[serde(default = "one")]
    realisations: u32,
    #[serde(default)]
    engines: Engines,
    #[serde(default)]
    overrides: toml::Table,
}

fn one() -> u32 {
    1
}

/// `[study] engines`: the engine of each stage for every case.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct Engines {
    dem: Option<String>,
    flow: Option<String>,
    cell: Option<String>,
}

/// One `[[case]]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct CaseEntry {
    preset: Option<String>,
    file: Option<PathBuf>,
    name: Option<String>,
    realisations: Option<u32>,
    seed: Option<u64>,
    #[serde(default)]
    overrides: toml::Table,
}

/// The whole file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct StudyFile {
    schema: Option<i64>,
    study: StudyTable,
    #[serde(default, rename = "case")]
    cases: Vec<CaseEntry>,
    #[serde(default)]
    slurm: SlurmSettings,
}

/// A member case ready to prepare.
#[derive(Debug, Clone)]
pub struct PlannedMember {
    pub member: Member,
    pub case: Case,
    pub warnings: Vec<String>,
}

/// A study file expanded into its members.
#[derive(Debug, Clone)]
pub struct PlannedStudy {
    pub name: String,
    pub members: Vec<PlannedMember>,
    pub slurm: SlurmSettings,
}

/// Does the TOML text look like a study file (a top-level `[study]` table)?
pub fn is_study_text(text: &str) -> bool {
    toml::from_str::<toml::Table>(text).is_ok_and(|t| t.get("study").is_some_and(|v| v.is_table()))
}

fn case_err(
    file: &Path,
    line: Option<usize>,
    field: String,
    value: Option<String>,
    message: String,
) -> Error {
    Error::Case {
        file: file.to_path_buf(),
        line,
        field,
        value,
        message,
    }
}

/// 1-based line of the `i`-th `[[case]]` header.
fn case_line(text: &str, i: usize) -> Option<usize> {
    text.lines()
        .enumerate()
        .filter(|(_, l)| l.trim_start().starts_with("[[case]]"))
        .nth(i)
        .map(|(n, _)| n + 1)
}

/// Merge `over` into `base`, tables recursively, other values replaced.
fn merge(base: &mut toml::Table, over: &toml::Table) {
    for (k, v) in over {
        match (base.get_mut(k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
            _ => {
                base.insert(k.clone(), v.clone());
            }
        }
    }
}

/// The members of `realisations` packings of `case`: seeds case.seed, case.seed + 1, …
pub fn realisation_members(
    case: &Case,
    warnings: &[String],
    realisations: u32,
    prefix: &str,
    origin: &Path,
) -> Result<Vec<PlannedMember>> {
    (1..=realisations)
        .map(|k| {
            let seed = case.seed.checked_add(u64::from(k) - 1).ok_or_else(|| {
                case_err(
                    origin,
                    None,
                    "seed".into(),
                    Some(case.seed.to_string()),
                    format!(
                        "seed + {} realisations overflows a 64-bit seed; use a smaller seed",
                        realisations
                    ),
                )
            })?;
            let mut c = case.clone();
            c.seed = seed;
            let dir = format!("{prefix}{}", super::index::realisation_dir(k, realisations));
            Ok(PlannedMember {
                member: Member {
                    dir,
                    case: c.name.clone(),
                    realisation: k,
                    seed,
                    flow_memory_bytes: crate::case::validate::estimated_flow_memory_bytes(&c),
                },
                case: c,
                warnings: warnings.to_vec(),
            })
        })
        .collect()
}

/// Read and expand a study file; every error (unknown preset, duplicate name,
/// a bad override) names the file, the `[[case]]` and the field, before anything is written.
pub fn load_study(path: &Path) -> Result<PlannedStudy> {
    let bytes = crate::io::user_file::read_user_file_limited(
        path,
        "study file",
        crate::case::load::MAX_CASE_FILE_BYTES,
    )?;
    let text = String::from_utf8(bytes)
        .map_err(|_| Error::input(path, "is not UTF-8 text: a study file is TOML"))?;
    let file: StudyFile = toml::from_str(&text).map_err(|e| {
        let line = e
            .span()
            .map(|s| crate::case::spans::line_of(&text, s.start));
        case_err(
            path,
            line,
            String::new(),
            None,
            format!("not a valid study file: {}", e.message().trim()),
        )
    })?;
    if let Some(s) = file.schema.filter(|s| *s != 1) {
        return Err(case_err(
            path,
            crate::case::spans::line_of_path(&text, "schema"),
            "schema".into(),
            Some(s.to_string()),
            "this calsim reads study files with schema = 1".into(),
        ));
    }
    let study = &file.study;
    if !crate::case::validate::valid_name(&study.name) {
        return Err(case_err(path, crate::case::spans::line_of_path(&text, "study.name"), "study.name".into(), Some(format!("{:?}", study.name)), "must be 1–100 characters of letters, digits, '-', '_' or '.' (it names the study directory)".into()));
    }
    if file.cases.is_empty() {
        return Err(case_err(path, None, "case".into(), None, "the study names no case: add a [[case]] with `preset = \"demo\"` or `file = \"case.toml\"`".into()));
    }
    let mut common = study.overrides.clone();
    let mut engines = toml::Table::new();
    for (stage, engine) in [
        ("dem", &study.engines.dem),
        ("flow", &study.engines.flow),
        ("cell", &study.engines.cell),
    ] {
        if let Some(e) = engine {
            let mut t = toml::Table::new();
            t.insert("engine".into(), toml::Value::String(e.clone()));
            engines.insert(stage.into(), toml::Value::Table(t));
        }
    }
    merge(&mut common, &engines);

    let base_dir = path.parent().unwrap_or(Path::new("."));
    let mut names: Vec<String> = Vec::new();
    let mut members = Vec::new();
    for (i, entry) in file.cases.iter().enumerate() {
        let line = case_line(&text, i);
        let at = |field: &str| format!("case[{}].{field}", i + 1);
        let (mut table, default_name, origin) = match (&entry.preset, &entry.file) {
            (Some(p), None) => {
                let Some(preset) = presets::find(p) else {
                    let all: Vec<&str> = presets::PRESETS.iter().map(|p| p.name).collect();
                    return Err(case_err(
                        path,
                        line,
                        at("preset"),
                        Some(format!("{p:?}")),
                        format!(
                            "unknown preset; available: {} (`calsim presets` lists them)",
                            all.join(", ")
                        ),
                    ));
                };
                let t: toml::Table = toml::from_str(preset.text)
                    .map_err(|e| Error::stage("prepare", format!("preset {p}: {e}")))?;
                (t, p.clone(), format!("preset {p}"))
            }
            (None, Some(f)) => {
                let full = base_dir.join(f);
                // The case file's own errors name it and its lines.
                let loaded = crate::case::load_case(&full)?;
                let t: toml::Table =
                    toml::from_str(&loaded.text).map_err(|e| Error::input(&full, e.to_string()))?;
                (t, loaded.case.name.clone(), full.display().to_string())
            }
            _ => {
                return Err(case_err(
                    path,
                    line,
                    at("preset"),
                    None,
                    "give exactly one of `preset = \"NAME\"` and `file = \"CASE.toml\"`".into(),
                ));
            }
        };
        merge(&mut table, &common);
        merge(&mut table, &entry.overrides);
        let name = entry.name.clone().unwrap_or(default_name);
        table.insert("name".into(), toml::Value::String(name.clone()));
        if let Some(seed) = entry.seed {
            let seed = i64::try_from(seed).map_err(|_| {
                case_err(
                    path,
                    line,
                    at("seed"),
                    Some(seed.to_string()),
                    "must be below 2^63".into(),
                )
            })?;
            table.insert("seed".into(), toml::Value::Integer(seed));
        }
        if let Some(j) = names.iter().position(|n| *n == name) {
            return Err(case_err(
                path,
                line,
                at("name"),
                Some(format!("{name:?}")),
                format!(
                    "duplicate case name (also case[{}]): give one of them `name = \"...\"`",
                    j + 1
                ),
            ));
        }
        names.push(name.clone());
        let merged = toml::to_string(&table).map_err(|e| Error::stage("prepare", e.to_string()))?;
        let loaded = parse_case(&merged, Path::new(&origin)).map_err(|e| match e {
            Error::Case {
                field,
                value,
                message,
                ..
            } => {
                let field = if field.is_empty() {
                    at("overrides")
                } else {
                    format!("{} ({name}: {field})", at("overrides"))
                };
                case_err(path, line, field, value, message)
            }
            other => other,
        })?;
        let warnings: Vec<String> = loaded
            .warnings
            .iter()
            .map(|w| format!("{name}: {w}"))
            .collect();
        let n = entry.realisations.unwrap_or(study.realisations);
        if n == 0 {
            return Err(case_err(
                path,
                line,
                at("realisations"),
                Some("0".into()),
                "must be at least 1".into(),
            ));
        }
        members.extend(realisation_members(
            &loaded.case,
            &warnings,
            n,
            &format!("{name}/"),
            path,
        )?);
    }
    if study.realisations == 0 {
        return Err(case_err(
            path,
            crate::case::spans::line_of_path(&text, "study.realisations"),
            "study.realisations".into(),
            Some("0".into()),
            "must be at least 1".into(),
        ));
    }
    if let Some(t) = &file.slurm.time {
        if parse_slurm_time(t).is_none_or(|t| t == SlurmTime::NotSet) {
            return Err(case_err(
                path,
                crate::case::spans::line_of_path(&text, "slurm.time"),
                "slurm.time".into(),
                Some(format!("{t:?}")),
                format!("not a Slurm time: write it as {TIME_FORMS}"),
            ));
        }
    }
    Ok(PlannedStudy {
        name: study.name.clone(),
        members,
        slurm: file.slurm,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(dir: &Path, text: &str) -> PathBuf {
        let p = dir.join("study.toml");
        std::fs::write(&p, text).unwrap();
        p
    }

    #[test]
    fn presets_expand_with_overrides_and_seeds() {
        let tmp = tempfile::tempdir().unwrap();
        let p = write(
            tmp.path(),
            "[study]\nname = \"s\"\nrealisations = 2\nengines = { flow = \"native\" }\noverrides.pore.voxel_size_um = 2.0\n\n[[case]]\npreset = \"demo\"\n\n[[case]]\npreset = \"demo\"\nname = \"demo-b\"\nrealisations = 1\nseed = 40\noverrides.calendering.degrees_pct = [0, 30]\n",
        );
        assert!(is_study_text(&std::fs::read_to_string(&p).unwrap()));
        let s = load_study(&p).unwrap();
        let dirs: Vec<&str> = s.members.iter().map(|m| m.member.dir.as_str()).collect();
        assert_eq!(dirs, ["demo/r01", "demo/r02", "demo-b/r01"]);
        let demo = presets::preset_case("demo").unwrap();
        assert_eq!(s.members[1].case.seed, demo.seed + 1);
        assert_eq!(s.members[2].case.seed, 40);
        assert_eq!(s.members[2].case.calendering.degrees_pct, vec![0.0, 30.0]);
        assert!(s.members.iter().all(|m| m.case.pore.voxel_size_um == 2.0));
    }

    #[test]
    fn slurm_times_of_a_study_file() {
        let tmp = tempfile::tempdir().unwrap();
        for t in ["30", "02:00:00", "1-12", "infinite"] {
            let text = format!(
                "[study]\nname = \"s\"\n[[case]]\npreset = \"demo\"\n[slurm]\ntime = \"{t}\"\n"
            );
            let s = load_study(&write(tmp.path(), &text)).unwrap();
            assert_eq!(s.slurm.time.as_deref(), Some(t));
        }
        let text =
            "[study]\nname = \"s\"\n[[case]]\npreset = \"demo\"\n\n[slurm]\ntime = \"2 hours\"\n";
        let e = load_study(&write(tmp.path(), text))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("study.toml") && e.contains(":7") && e.contains("HH:MM:SS"),
            "{e}"
        );
    }

    #[test]
    fn bad_studies_name_the_case_and_field() {
        let tmp = tempfile::tempdir().unwrap();
        let cases = [
            ("[study]\nname = \"s\"\n[[case]]\npreset = \"nope\"\n", "case[1].preset"),
            ("[study]\nname = \"s\"\n[[case]]\npreset = \"demo\"\n[[case]]\npreset = \"demo\"\n", "duplicate case name"),
            ("[study]\nname = \"s\"\n[[case]]\npreset = \"demo\"\noverrides.particles.count = -3\n", "case[1].overrides"),
            ("[study]\nname = \"s\"\nbogus = 1\n[[case]]\npreset = \"demo\"\n", "bogus"),
            ("[study]\nname = \"s\"\n[[case]]\npreset = \"demo\"\n[slurm]\ntime = \"2h\"\n", "slurm.time"),
            ("[study]\nname = \"s\"\n[[case]]\npreset = \"demo\"\n[slurm]\ntime = \"n/a\"\n", "not a Slurm time"),
        ];
        for (text, needle) in cases {
            let e = load_study(&write(tmp.path(), text)).unwrap_err();
            assert_eq!(e.exit_code(), 2, "{e}");
            assert!(e.to_string().contains(needle), "{needle}: {e}");
            assert!(e.to_string().contains("study.toml"), "{e}");
        }
    }
}
