//! The methods block of `summary.md` and `results.json`: how the numbers of a
//! run were made, and every warning or note a stage left, so that a reader of
//! the summary alone knows what was simulated and what to distrust.
//!
//! - [`Methods`] (with [`DemMethods`], [`PoreMethods`], [`FlowMethods`],
//!   [`CellMethods`]): engines and versions, plate speed and its acceleration
//!   factor, settling gravity, DEM time step, voxel size and voxels per Sauter
//!   diameter d32, wall treatment, boundary condition per direction, Reynolds
//!   number, the cell parameter set and its thermal parameters.
//! - [`StageNote`]: one warning or note, with the stage and item that raised it.
//! - [`methods`] builds both from a [`RunData`]; [`markdown`] renders them.
//!
//! Values come from what the stages recorded (`dem/dem.json`, `pore.json`,
//! `transport.json` and its extras, `cell.json`, the manifests) and from the
//! resolved case for what the case alone decides (the case's plate speed, the
//! Reynolds number, the cell's C-rate). Nothing is re-derived from defaults: a
//! value a record lacks (a run from an older calsim) is left out, not guessed.

use super::rundir::RunData;
use crate::case::Case;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// How serious a [`StageNote`] is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Severity {
    /// The result may be wrong or outside the model's validity.
    Warning,
    /// A fact about how the result was made (an approximation, a choice).
    Note,
}

/// One warning or note a stage produced.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
pub struct StageNote {
    pub severity: Severity,
    /// "case", "dem", "pore", "flow" or "cell".
    pub stage: String,
    /// The item ("20/z", "30"), empty for a stage with one item.
    pub item: String,
    pub text: String,
}

/// The DEM stage as it ran (from `dem/dem.json`).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct DemMethods {
    pub engine: String,
    pub engine_version: String,
    pub timestep_s: Option<f64>,
    /// The case's plate speed, m/s.
    pub case_plate_speed_m_s: Option<f64>,
    /// The plate speed simulated, m/s.
    pub plate_speed_m_s: Option<f64>,
    /// Simulated over case plate speed (quasi-static acceleration).
    pub speed_factor: Option<f64>,
    /// Particle density scale (mass scaling).
    pub density_scale: Option<f64>,
    /// Gravity while calendering, m/s².
    pub gravity_m_s2: Option<f64>,
    /// Gravity while settling, m/s².
    pub settle_gravity_m_s2: Option<f64>,
    /// Settling over calendering gravity.
    pub settle_gravity_scale: Option<f64>,
    /// The binder as simulated.
    pub bonds: Option<String>,
    /// Largest inertial number over the calendered snapshots.
    pub inertial_number_max: Option<f64>,
}

/// The pore stage (from `pore.json` and the case's particle sizes).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PoreMethods {
    pub voxel_size_m: Option<f64>,
    /// Sauter mean diameter d32 = Σd³/Σd² of the particles (for ellipsoids of the short
    /// axis the case names), m.
    pub d32_m: Option<f64>,
    /// d32 over the voxel size.
    pub voxels_per_d32: Option<f64>,
}

/// The flow stage (from `transport.json` and the case).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct FlowMethods {
    /// Solver and version per solve, deduplicated ("native calsim 0.1.0").
    pub solvers: Vec<String>,
    /// Wall treatment per direction ("staircase", "sub-voxel ...").
    pub walls: BTreeMap<String, String>,
    /// Boundary condition per direction as recorded ("periodic", "inlet-outlet"),
    /// with the plates' treatment when recorded.
    pub boundary: BTreeMap<String, String>,
    pub reynolds: Option<f64>,
    pub viscosity_pa_s: Option<f64>,
    pub density_kg_m3: Option<f64>,
    /// Which tortuosity feeds ε/τ in the cell stage is the cell's business; here: the
    /// velocity Darcy's law uses.
    pub velocity: Option<String>,
}

/// The cell stage (from `cell.json` and the case).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct CellMethods {
    pub engine: String,
    pub engine_version: String,
    pub model: String,
    pub parameter_set: String,
    pub c_rate: Option<f64>,
    pub current_a: Option<f64>,
    pub ambient_c: Option<f64>,
    /// "streamline" or "factor": the tortuosity the cathode was given.
    pub tortuosity: Option<String>,
    /// The flow direction whose tortuosity was used.
    pub direction: Option<String>,
    /// Thermal parameters: as `cell.json` recorded them (`thermal`), else for the native
    /// engine its set with the case's overrides; empty for an older PyBaMM record.
    pub thermal: BTreeMap<String, f64>,
    /// "pouch" or "set", when the stage recorded it.
    #[serde(default)]
    pub thermal_format: Option<String>,
    /// The case's `cell.overrides`.
    pub overrides: BTreeMap<String, f64>,
}

/// The methods block of one run.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Methods {
    /// "stage: engine version", deduplicated, in stage order.
    pub engines: Vec<String>,
    pub dem: Option<DemMethods>,
    pub pore: Option<PoreMethods>,
    pub flow: Option<FlowMethods>,
    pub cell: Option<CellMethods>,
    /// Every warning and note the case validation and the stages produced, warnings first.
    pub notes: Vec<StageNote>,
}

fn num(v: &Value, key: &str) -> Option<f64> {
    v.get(key).and_then(Value::as_f64).filter(|x| x.is_finite())
}

fn strings(v: &Value, key: &str) -> Vec<String> {
    v.get(key)
        .and_then(Value::as_array)
        .map(|a| {
            a.iter()
                .filter_map(|s| s.as_str().map(str::to_string))
                .collect()
        })
        .unwrap_or_default()
}

/// The resolved case and its validation warnings, when it parses.
fn resolved_case(run: &RunData) -> (Option<Case>, Vec<String>) {
    let path = run.dir.join("case.resolved.toml");
    let Ok(text) = std::fs::read_to_string(&path) else {
        return (None, Vec::new());
    };
    match crate::case::parse_case(&text, &path) {
        Ok(l) => (Some(l.case), l.warnings),
        Err(_) => (None, Vec::new()),
    }
}

/// Collects notes without repeating one (engines copy notes into manifests).
#[derive(Default)]
struct Notes(Vec<StageNote>);

impl Notes {
    fn add(&mut self, severity: Severity, stage: &str, item: &str, text: &str) {
        let text = text.trim();
        if text.is_empty() || self.0.iter().any(|n| n.stage == stage && n.text == text) {
            return;
        }
        self.0.push(StageNote {
            severity,
            stage: stage.to_string(),
            item: item.to_string(),
            text: text.to_string(),
        });
    }

    /// A note that an engine marked as a warning in its text is a warning.
    fn add_classified(&mut self, stage: &str, item: &str, text: &str) {
        let t = text.trim();
        match t.strip_prefix("warning: ") {
            Some(rest) => self.add(Severity::Warning, stage, item, rest),
            None => {
                let severity = if looks_like_a_warning(t) {
                    Severity::Warning
                } else {
                    Severity::Note
                };
                self.add(severity, stage, item, t)
            }
        }
    }
}

/// Engine notes that say a result is doubtful, by their wording (LIGGGHTS' notes,
/// cell notes): a stop at a limit, a depleted electrolyte, a LIGGGHTS WARNING.
fn looks_like_a_warning(text: &str) -> bool {
    let t = text.to_lowercase();
    [
        "warning",
        "stopped at the",
        "still moving",
        "depleted",
        "not quasi-static",
        "not valid",
        "did not converge",
        "not converged",
    ]
    .iter()
    .any(|w| t.contains(w))
}

/// The methods block and notes of `run`.
pub fn methods(run: &RunData) -> Methods {
    let (case, case_warnings) = resolved_case(run);
    let mut notes = Notes::default();
    for w in &case_warnings {
        notes.add(Severity::Warning, "case", "", w);
    }
    let mut m = Methods {
        engines: engines(run),
        ..Methods::default()
    };
    m.dem = dem_methods(run, case.as_ref(), &mut notes);
    m.pore = pore_methods(run, case.as_ref());
    m.flow = flow_methods(run, case.as_ref(), &mut notes);
    m.cell = cell_methods(run, case.as_ref(), &mut notes);
    // Notes of every manifest not seen yet (a stage may note only there).
    for man in &run.manifests {
        for n in &man.notes {
            notes.add_classified(&man.stage, &man.item, n);
        }
    }
    let mut all = notes.0;
    // Warnings first; otherwise the order the stages ran in.
    all.sort_by_key(|n| n.severity);
    m.notes = all;
    m
}

fn engines(run: &RunData) -> Vec<String> {
    let order = |s: &str| match s {
        "dem" => 0,
        "pore" => 1,
        "flow" => 2,
        "cell" => 3,
        _ => 4,
    };
    let mut list: Vec<(usize, String)> = run
        .manifests
        .iter()
        .map(|e| {
            (
                order(&e.stage),
                format!("{}: {} ({})", e.stage, e.engine, e.engine_version),
            )
        })
        .collect();
    list.sort();
    list.dedup();
    list.into_iter().map(|(_, s)| s).collect()
}

fn dem_methods(run: &RunData, case: Option<&Case>, notes: &mut Notes) -> Option<DemMethods> {
    let info = run.dem_info.as_ref()?;
    let engine = info
        .get("engine")
        .and_then(Value::as_str)
        .unwrap_or_default()
        .to_string();
    let mut d = DemMethods {
        engine_version: run
            .dem_manifest
            .as_ref()
            .map(|m| m.engine_version.clone())
            .unwrap_or_default(),
        timestep_s: num(info, "timestep_s"),
        plate_speed_m_s: num(info, "plate_speed_m_s"),
        density_scale: num(info, "density_scale"),
        gravity_m_s2: num(info, "gravity_m_s2"),
        case_plate_speed_m_s: case.map(|c| c.calendering.plate_speed_m_s),
        ..DemMethods::default()
    };
    if let (Some(v), Some(c)) = (d.plate_speed_m_s, d.case_plate_speed_m_s) {
        if c > 0.0 {
            d.speed_factor = Some(v / c);
        }
    }
    // Native records the scale, LIGGGHTS the settling gravity itself.
    let scale = num(info, "settle_gravity_scale").filter(|s| *s > 0.0);
    let settle_g = num(info, "settle_gravity_m_s2");
    match (scale, settle_g, d.gravity_m_s2) {
        (Some(s), _, Some(g)) => {
            d.settle_gravity_scale = Some(s);
            d.settle_gravity_m_s2 = Some(s * g);
        }
        (None, Some(sg), g) => {
            d.settle_gravity_m_s2 = Some(sg);
            d.settle_gravity_scale = g.filter(|g| *g > 0.0).map(|g| sg / g);
        }
        _ => {}
    }
    d.inertial_number_max = info
        .get("inertial_number")
        .and_then(Value::as_array)
        .and_then(|a| a.iter().filter_map(Value::as_f64).reduce(f64::max));
    if engine == "native" {
        d.bonds = num(info, "bonds_formed").map(|n| {
            let broken = info
                .get("bonds_broken")
                .and_then(Value::as_array)
                .and_then(|a| a.last())
                .and_then(Value::as_u64);
            match broken {
                Some(b) => format!(
                    "Potyondy–Cundall binder bonds: {n} formed, {b} broken at the last degree"
                ),
                None => format!("Potyondy–Cundall binder bonds: {n} formed"),
            }
        });
    }
    for w in strings(info, "warnings") {
        notes.add(Severity::Warning, "dem", "", &w);
    }
    for n in strings(info, "notes") {
        if engine == "liggghts" && n.contains("no granular bond model") && d.bonds.is_none() {
            d.bonds = Some("none: LIGGGHTS has no granular bond model (see the notes)".into());
            notes.add(Severity::Warning, "dem", "", &n);
            continue;
        }
        notes.add_classified("dem", "", &n);
    }
    d.engine = engine;
    Some(d)
}

fn pore_methods(run: &RunData, case: Option<&Case>) -> Option<PoreMethods> {
    let voxel = run
        .degrees
        .iter()
        .find_map(|d| d.pore.as_ref().map(|p| p.voxel_size_m));
    let d32 = case.map(|c| c.particles.sauter_mean_diameter_m(c.seed));
    if voxel.is_none() && d32.is_none() {
        return None;
    }
    Some(PoreMethods {
        voxel_size_m: voxel,
        d32_m: d32,
        voxels_per_d32: match (voxel, d32) {
            (Some(v), Some(d)) if v > 0.0 => Some(d / v),
            _ => None,
        },
    })
}

fn flow_methods(run: &RunData, case: Option<&Case>, notes: &mut Notes) -> Option<FlowMethods> {
    let mut f = FlowMethods {
        reynolds: case.map(|c| c.flow.reynolds),
        viscosity_pa_s: case.map(|c| c.flow.viscosity_pa_s),
        density_kg_m3: case.map(|c| c.flow.density_kg_m3),
        ..FlowMethods::default()
    };
    let mut any = false;
    for d in &run.degrees {
        for (axis, dd) in &d.flow {
            let Some(t) = &dd.transport else { continue };
            any = true;
            let item = format!("{}/{}", d.label, axis.name());
            let x = &t.extra;
            let text = |k: &str| x.get(k).and_then(Value::as_str).map(str::to_string);
            let version = text("solver_version")
                .or_else(|| dd.manifest.as_ref().map(|m| m.engine_version.clone()))
                .unwrap_or_default();
            let solver = format!("{} ({version})", t.solver);
            if !f.solvers.contains(&solver) {
                f.solvers.push(solver);
            }
            let walls = text("solver_walls").unwrap_or_else(|| "staircase (voxel faces)".into());
            f.walls.entry(axis.name().to_string()).or_insert(walls);
            if let Some(b) = text("boundary") {
                let b = match text("plates") {
                    Some(_) => format!("{b}, plates as no-slip walls"),
                    None => b,
                };
                f.boundary.entry(axis.name().to_string()).or_insert(b);
            }
            if f.velocity.is_none() {
                f.velocity = text("velocity");
            }
            // Notes and warnings the flow stage wrote into the record.
            for key in ["note", "warning"] {
                if let Some(n) = text(key) {
                    let sev = if key == "warning" {
                        Severity::Warning
                    } else {
                        Severity::Note
                    };
                    notes.add(sev, "flow", &item, &n);
                }
            }
            for key in ["notes", "warnings"] {
                for n in x
                    .get(key)
                    .and_then(Value::as_array)
                    .into_iter()
                    .flatten()
                    .filter_map(Value::as_str)
                {
                    if key == "warnings" {
                        notes.add(Severity::Warning, "flow", &item, n);
                    } else {
                        notes.add_classified("flow", &item, n);
                    }
                }
            }
            if let Some(s) = text("subvoxel") {
                notes.add(Severity::Note, "flow", &item, &format!("subvoxel {s}"));
            }
            if !t.converged {
                notes.add(
                    Severity::Warning,
                    "flow",
                    &item,
                    &format!(
                        "the flow solve did not converge ({} iterations)",
                        t.iterations
                    ),
                );
            }
            if x.get("tortuosity_factor_converged")
                .and_then(Value::as_bool)
                == Some(false)
            {
                notes.add(
                    Severity::Warning,
                    "flow",
                    &item,
                    "the diffusion solve for the tortuosity factor did not converge",
                );
            }
            if let Some(s) = x
                .get("streamline_stalled_fraction")
                .and_then(Value::as_f64)
                .filter(|s| *s > 0.01)
            {
                notes.add(
                    Severity::Warning,
                    "flow",
                    &item,
                    &format!(
                        "{:.1} % of the streamlines stalled before leaving the domain",
                        100.0 * s
                    ),
                );
            }
        }
    }
    any.then_some(f)
}

fn cell_methods(run: &RunData, case: Option<&Case>, notes: &mut Notes) -> Option<CellMethods> {
    let first = run.degrees.iter().find_map(|d| d.cell.as_ref())?;
    let mut c = CellMethods {
        engine: first.engine.clone(),
        engine_version: first.engine_version.clone(),
        model: first.model.clone(),
        parameter_set: first.parameter_set.clone(),
        current_a: Some(first.current_a),
        ..CellMethods::default()
    };
    if let Some(case) = case {
        let cc = &case.cell;
        c.c_rate = Some(cc.c_rate);
        c.ambient_c = Some(cc.ambient_c);
        c.tortuosity = serde_json::to_value(cc.tortuosity)
            .ok()
            .and_then(|v| v.as_str().map(str::to_string));
        c.direction = Some(cc.direction.name().to_string());
        c.overrides = cc.overrides.clone();
    }
    if let Some(t) = &first.thermal {
        // What the stage recorded (both engines, since the two-node pouch model).
        c.thermal = BTreeMap::from([
            ("electrode pairs".to_string(), t.pairs),
            ("Cell volume [m3]".to_string(), t.cell_volume_m3),
            (
                "Cell cooling surface area [m2]".to_string(),
                t.cooling_area_m2,
            ),
            (
                "Total heat transfer coefficient [W.m-2.K-1]".to_string(),
                t.heat_transfer_w_m2_k,
            ),
            (
                "through-thickness conductivity [W.m-1.K-1]".to_string(),
                t.conductivity_through_w_m_k,
            ),
            ("Biot number".to_string(), t.biot),
        ]);
        c.thermal_format = Some(t.format.clone());
    } else if c.engine == "native" {
        // The native engine's thermal data: its parameter set with the case's overrides,
        // exactly as `cell::native` builds them.
        if let Ok(mut p) = crate::cell::params::CellParams::by_name(&c.parameter_set) {
            for (k, v) in &c.overrides {
                p.set(k, *v);
            }
            c.thermal = BTreeMap::from([
                (
                    "Total heat transfer coefficient [W.m-2.K-1]".to_string(),
                    p.heat_transfer_w_m2_k,
                ),
                (
                    "Cell cooling surface area [m2]".to_string(),
                    p.cooling_area_m2,
                ),
                ("Cell volume [m3]".to_string(), p.cell_volume_m3),
                (
                    "Positive electrode specific heat capacity [J.kg-1.K-1]".to_string(),
                    p.positive.heat_capacity_j_kg_k,
                ),
                (
                    "Negative electrode specific heat capacity [J.kg-1.K-1]".to_string(),
                    p.negative.heat_capacity_j_kg_k,
                ),
            ]);
        }
    }
    for d in &run.degrees {
        let Some(r) = &d.cell else { continue };
        let explained = r.notes.iter().any(|n| looks_like_a_warning(n));
        if r.termination != "voltage cut-off" && !r.termination.is_empty() && !explained {
            notes.add(
                Severity::Warning,
                "cell",
                &d.label,
                &format!(
                    "discharge at {} % ended by {}, not at the voltage cut-off (DoD {:.1} %)",
                    d.label,
                    r.termination,
                    100.0 * r.dod
                ),
            );
        }
        for n in &r.notes {
            // The same remark at every degree is worth one line; the degree stays in the item.
            notes.add_classified("cell", &d.label, n);
        }
    }
    Some(c)
}

/// Four significant digits without float noise (29.999999999999996 → "30"),
/// scientific notation outside 1e-3 ≤ |v| < 1e5.
pub fn fmt_num(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if !(1e-3..1e5).contains(&a) {
        return format!("{v:.3e}");
    }
    let decimals = (3 - a.log10().floor() as i64).max(0) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// The methods block as markdown (a `### Methods` and a `### Warnings and notes` section).
pub fn markdown(m: &Methods) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "### Methods\n");
    if !m.engines.is_empty() {
        let _ = writeln!(s, "- engines: {}", m.engines.join("; "));
    }
    if let Some(d) = &m.dem {
        let mut parts = Vec::new();
        if let Some(dt) = d.timestep_s {
            parts.push(format!("time step {dt:.3e} s"));
        }
        match (d.plate_speed_m_s, d.speed_factor, d.case_plate_speed_m_s) {
            (Some(v), Some(k), Some(c)) => parts.push(format!(
                "plate speed {v:.3e} m/s simulated = {} × the case's {c:.3e} m/s",
                fmt_num(k)
            )),
            (Some(v), _, _) => parts.push(format!("plate speed {v:.3e} m/s")),
            _ => {}
        }
        if let Some(k) = d.density_scale {
            parts.push(format!("density × {}", fmt_num(k)));
        }
        if let (Some(sg), Some(g)) = (d.settle_gravity_m_s2, d.gravity_m_s2) {
            let scale = d
                .settle_gravity_scale
                .map(|k| format!(" = {} × g", fmt_num(k)))
                .unwrap_or_default();
            parts.push(format!(
                "settling gravity {sg:.3e} m/s²{scale}, calendering gravity {} m/s²",
                fmt_num(g)
            ));
        } else if let Some(sg) = d.settle_gravity_m_s2 {
            parts.push(format!("settling gravity {sg:.3e} m/s²"));
        }
        if let Some(i) = d.inertial_number_max {
            parts.push(format!("largest inertial number {i:.2e}"));
        }
        let _ = writeln!(s, "- DEM ({}): {}", d.engine, parts.join("; "));
        if let Some(b) = &d.bonds {
            let _ = writeln!(s, "- binder: {b}");
        }
    }
    if let Some(p) = &m.pore {
        let mut parts = Vec::new();
        if let Some(v) = p.voxel_size_m {
            parts.push(format!("voxel {} µm", fmt_num(v * 1e6)));
        }
        if let Some(d) = p.d32_m {
            parts.push(format!("d32 {} µm", fmt_num(d * 1e6)));
        }
        if let Some(n) = p.voxels_per_d32 {
            parts.push(format!("{n:.1} voxels per d32"));
        }
        let _ = writeln!(s, "- pore space: {}", parts.join(", "));
    }
    if let Some(f) = &m.flow {
        let _ = writeln!(s, "- flow solver: {}", f.solvers.join("; "));
        let per_dir = |map: &BTreeMap<String, String>| {
            let mut vals: Vec<&String> = map.values().collect();
            vals.dedup();
            if vals.len() == 1 && map.len() > 1 {
                format!("{} (every direction)", vals[0])
            } else {
                map.iter()
                    .map(|(k, v)| format!("{k}: {v}"))
                    .collect::<Vec<_>>()
                    .join("; ")
            }
        };
        if !f.walls.is_empty() {
            let subvoxel = f.walls.values().any(|w| w.starts_with("sub-voxel"));
            let _ = writeln!(
                s,
                "- walls: {} — sub-voxel walls {}",
                per_dir(&f.walls),
                if subvoxel { "on" } else { "off" }
            );
        }
        if !f.boundary.is_empty() {
            let _ = writeln!(s, "- boundary conditions: {}", per_dir(&f.boundary));
        }
        let mut parts = Vec::new();
        if let Some(re) = f.reynolds {
            parts.push(format!("Re = {}", fmt_num(re)));
        }
        if let Some(mu) = f.viscosity_pa_s {
            parts.push(format!("μ = {} mPa·s", fmt_num(mu * 1e3)));
        }
        if let Some(rho) = f.density_kg_m3 {
            parts.push(format!("ρ = {} kg/m³", fmt_num(rho)));
        }
        if let Some(v) = &f.velocity {
            parts.push(format!("{v} velocity in Darcy's law"));
        }
        if !parts.is_empty() {
            let _ = writeln!(s, "- electrolyte flow: {}", parts.join(", "));
        }
    }
    if let Some(c) = &m.cell {
        let mut parts = vec![format!(
            "{} {} ({}), parameter set {}",
            c.engine, c.model, c.engine_version, c.parameter_set
        )];
        if let Some(r) = c.c_rate {
            parts.push(format!("{}C", fmt_num(r)));
        }
        if let Some(i) = c.current_a {
            parts.push(format!("{} A", fmt_num(i)));
        }
        if let Some(t) = c.ambient_c {
            parts.push(format!("ambient {} °C", fmt_num(t)));
        }
        if let (Some(t), Some(d)) = (&c.tortuosity, &c.direction) {
            parts.push(format!("cathode τ: {t} along {d}"));
        }
        let _ = writeln!(s, "- cell: {}", parts.join(", "));
        if c.thermal.is_empty() {
            let _ = writeln!(
                s,
                "- cell thermal model: lumped, the parameter set's values (see `cell/<degree>/pybamm/`)"
            );
        } else {
            let t: Vec<String> = c
                .thermal
                .iter()
                .map(|(k, v)| format!("{k} = {}", fmt_num(*v)))
                .collect();
            let format = c
                .thermal_format
                .as_deref()
                .map(|f| format!(", {f}"))
                .unwrap_or_default();
            let _ = writeln!(s, "- cell thermal model{format}: {}", t.join("; "));
        }
        if !c.overrides.is_empty() {
            let o: Vec<String> = c
                .overrides
                .iter()
                .map(|(k, v)| format!("{k} = {}", fmt_num(*v)))
                .collect();
            let _ = writeln!(s, "- cell overrides: {}", o.join("; "));
        }
    }
    let _ = writeln!(s);
    let _ = writeln!(s, "### Warnings and notes\n");
    if m.notes.is_empty() {
        let _ = writeln!(s, "None.");
    }
    for n in &m.notes {
        let where_ = if n.item.is_empty() {
            n.stage.clone()
        } else {
            format!("{} {}", n.stage, n.item)
        };
        match n.severity {
            Severity::Warning => {
                let _ = writeln!(s, "- **warning** ({where_}): {}", n.text);
            }
            Severity::Note => {
                let _ = writeln!(s, "- note ({where_}): {}", n.text);
            }
        }
    }
    let _ = writeln!(s);
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_print_without_float_noise() {
        assert_eq!(fmt_num(29.999999999999996), "30");
        assert_eq!(fmt_num(10.0), "10");
        assert_eq!(fmt_num(0.001), "0.001");
        assert_eq!(fmt_num(0.0125), "0.0125");
        assert_eq!(fmt_num(3.2), "3.2");
        assert_eq!(fmt_num(1300.0), "1300");
        assert_eq!(fmt_num(1e5), "1.000e5");
        assert_eq!(fmt_num(0.0), "0");
    }

    #[test]
    fn engine_notes_marked_as_warnings_are_warnings() {
        let mut n = Notes::default();
        n.add_classified(
            "dem",
            "",
            "warning: inertial number 2e-3 at 30 % exceeds 1e-3",
        );
        n.add_classified("dem", "", "plate speed 1e-1 m/s = 10 x the case speed");
        n.add_classified("dem", "", "plate speed 1e-1 m/s = 10 x the case speed");
        n.add_classified("cell", "30", "the electrolyte was depleted at t = 47 s");
        let sev: Vec<Severity> = n.0.iter().map(|x| x.severity).collect();
        assert_eq!(sev, [Severity::Warning, Severity::Note, Severity::Warning]);
        assert!(n.0[0].text.starts_with("inertial number"));
    }
}
