//! Built-in cases: the seed's nine particle sets (section 2.4) and a small demo.
//!
//! Each preset is a short file in `cases/` (only what differs from the schema
//! defaults), compiled into the binary; [`render_commented`] expands a case
//! into the fully commented file `calsim init` writes.

use super::load::parse_case;
use super::schema::Case;
use crate::{Error, Result};
use std::path::Path;

/// A built-in case.
#[derive(Debug, Clone, Copy)]
pub struct Preset {
    pub name: &'static str,
    /// One line for `calsim presets`.
    pub summary: &'static str,
    /// The preset file's text.
    pub text: &'static str,
}

macro_rules! preset {
    ($name:literal, $summary:literal) => {
        Preset {
            name: $name,
            summary: $summary,
            text: include_str!(concat!("../../cases/", $name, ".toml")),
        }
    };
}

/// All presets, demo first.
pub const PRESETS: [Preset; 10] = [
    preset!(
        "demo",
        "90 spheres of 10 µm in a 30 µm box: the whole pipeline in under two minutes"
    ),
    preset!("sphere-6um", "640 spheres of 6 µm, 50 µm box (seed 2.4)"),
    preset!("sphere-8um", "270 spheres of 8 µm, 50 µm box (seed 2.4)"),
    preset!("sphere-10um", "137 spheres of 10 µm, 50 µm box (seed 2.4)"),
    preset!("sphere-12um", "60 spheres of 12 µm, 50 µm box (seed 2.4)"),
    preset!(
        "poly-6-12um",
        "247 polydisperse spheres 6–12 µm by volume fraction, 50 µm box (seed 2.4, Fig. 3d)"
    ),
    preset!(
        "ellipsoid-6um",
        "460 9-sphere ellipsoids, short axis 6 µm, aspect 1.5 (seed 2.4)"
    ),
    preset!(
        "ellipsoid-8um",
        "197 9-sphere ellipsoids, short axis 8 µm, aspect 1.5 (seed 2.4)"
    ),
    preset!(
        "ellipsoid-10um",
        "102 9-sphere ellipsoids, short axis 10 µm, aspect 1.5 (seed 2.4)"
    ),
    preset!(
        "ellipsoid-12um",
        "55 9-sphere ellipsoids, short axis 12 µm, aspect 1.5 (seed 2.4)"
    ),
];

/// Find a preset by name.
pub fn find(name: &str) -> Option<&'static Preset> {
    PRESETS.iter().find(|p| p.name == name)
}

/// The preset's case with every default filled in.
pub fn preset_case(name: &str) -> Result<Case> {
    let p = find(name).ok_or_else(|| {
        let names: Vec<&str> = PRESETS.iter().map(|p| p.name).collect();
        Error::Usage(format!(
            "unknown preset {name:?}; available: {} (`calsim presets` lists them)",
            names.join(", ")
        ))
    })?;
    let path = format!("cases/{}.toml", p.name);
    Ok(parse_case(p.text, Path::new(&path))?.case)
}

const COMMENTED_TEMPLATE: &str = include_str!("../../templates/case.toml.tera");

/// The fully commented case file: every key with its value and a comment
/// giving its meaning, unit and allowed range.
pub fn render_commented(case: &Case, preset: &str) -> Result<String> {
    let value = toml::Value::try_from(case)
        .map_err(|e| Error::stage("init", format!("cannot serialise the case: {e}")))?;
    let mut flat = serde_json::Map::new();
    flatten(&value, "", &mut flat);
    let mut ctx = tera::Context::new();
    ctx.insert("v", &flat);
    ctx.insert("preset", preset);
    tera::Tera::one_off(COMMENTED_TEMPLATE, &ctx, false)
        .map_err(|e| Error::stage("init", format!("cannot render the case template: {e:?}")))
}

/// `{a: {b: 1}}` → `{"a__b": "1"}` with each leaf rendered as inline TOML.
fn flatten(v: &toml::Value, prefix: &str, out: &mut serde_json::Map<String, serde_json::Value>) {
    match v {
        toml::Value::Table(t) if !is_inline_leaf(prefix) => {
            for (k, v) in t {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}__{k}")
                };
                flatten(v, &key, out);
            }
        }
        leaf => {
            out.insert(
                prefix.to_string(),
                serde_json::Value::String(inline_toml(leaf)),
            );
        }
    }
}

/// Tables rendered inline as one value (the `{ min, max }` diameter form).
fn is_inline_leaf(prefix: &str) -> bool {
    prefix == "particles__diameter_um" || prefix == "cell__overrides"
}

/// A TOML value as it would appear on the right of `key = `.
fn inline_toml(v: &toml::Value) -> String {
    match v {
        toml::Value::Float(f) => {
            let s = format!("{f:?}");
            if s.contains('e') && !s.contains('.') {
                s.replacen('e', ".0e", 1)
            } else {
                s
            }
        }
        toml::Value::Array(a) => {
            let items: Vec<String> = a.iter().map(inline_toml).collect();
            format!("[{}]", items.join(", "))
        }
        toml::Value::Table(t) => {
            let items: Vec<String> = t
                .iter()
                .map(|(k, v)| format!("{k} = {}", inline_toml(v)))
                .collect();
            format!("{{ {} }}", items.join(", "))
        }
        other => other.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_preset_parses_without_warnings() {
        for p in PRESETS {
            let loaded =
                parse_case(p.text, Path::new(p.name)).unwrap_or_else(|e| panic!("{}: {e}", p.name));
            assert_eq!(loaded.case.name, p.name);
            // The one warning a preset may carry is the resolution forecast: at the default
            // voxel the 30 % beds are expected short of the target (docs/bulk.md).
            let others: Vec<&String> = loaded
                .warnings
                .iter()
                .filter(|w| !w.contains("flow.target_rel_error"))
                .collect();
            assert!(others.is_empty(), "{}: {:?}", p.name, loaded.warnings);
        }
    }

    #[test]
    fn seed_particle_counts() {
        let counts = [
            ("sphere-6um", 640),
            ("sphere-8um", 270),
            ("sphere-10um", 137),
            ("sphere-12um", 60),
            ("poly-6-12um", 247),
            ("ellipsoid-6um", 460),
            ("ellipsoid-8um", 197),
            ("ellipsoid-10um", 102),
            ("ellipsoid-12um", 55),
        ];
        for (name, n) in counts {
            assert_eq!(preset_case(name).unwrap().particles.count, n, "{name}");
        }
        let e = preset_case("ellipsoid-8um").unwrap();
        assert_eq!(e.particles.spheres_per_particle, 9);
        assert_eq!(e.particles.aspect_ratio, 1.5);
    }

    #[test]
    fn commented_file_round_trips_with_every_key() {
        for p in PRESETS {
            let case = preset_case(p.name).unwrap();
            let text = render_commented(&case, p.name).unwrap();
            let back = parse_case(&text, Path::new("init.toml"))
                .unwrap_or_else(|e| panic!("{}: {e}\n{text}", p.name));
            assert_eq!(back.case, case, "{}", p.name);
            // Every leaf key appears uncommented, preceded by a comment line.
            let value = toml::Value::try_from(&case).unwrap();
            let mut flat = serde_json::Map::new();
            flatten(&value, "", &mut flat);
            for key in flat.keys() {
                let leaf = key.rsplit("__").next().unwrap();
                assert!(
                    text.lines().any(|l| l.starts_with(&format!("{leaf} = "))),
                    "{}: key {key} missing\n{text}",
                    p.name
                );
            }
        }
    }
}
