//! The `[cell]` block of the case file: the optional cell model fed with the
//! calendered microstructure (seed section 2.7, eq. 23–25).
//!
//! - [`CellCase`]: every key with its default (the seed's conditions: 3C, 25 °C).
//! - [`CellEngine`], [`CellModelKind`], [`TortuositySource`]: the choices.
//! - [`CellCase::validate`]: out-of-range values as `(field, message)` pairs.
//!
//! The default parameter set is PyBaMM's `Chen2020` (LG M50, NMC811 cathode):
//! at 3C its cathode is transport-limited, so porosity and tortuosity visibly
//! change the capacity (measured in `docs/cell.md`), unlike `Prada2013` (LFP),
//! whose 3C capacity is set by the graphite anode.

use crate::model::Axis;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Which engine runs the cell model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum CellEngine {
    /// No cell model (the default: the cell stage is optional).
    #[default]
    None,
    /// The native DFN (default) or SPMe with the same thermal model (`crate::cell::native`),
    /// no Python needed.
    Native,
    /// PyBaMM in the calsim venv (`crate::engine::pybamm`).
    Pybamm,
}

impl CellEngine {
    /// "none", "native" or "pybamm".
    pub fn name(self) -> &'static str {
        match self {
            CellEngine::None => "none",
            CellEngine::Native => "native",
            CellEngine::Pybamm => "pybamm",
        }
    }
}

/// The model class: PyBaMM's class for engine "pybamm"; the native engine solves "DFN" or "SPMe".
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum CellModelKind {
    /// Doyle–Fuller–Newman (the seed's pseudo-2D class of model).
    #[default]
    #[serde(rename = "DFN")]
    Dfn,
    /// Single particle model with electrolyte (valid while the electrolyte is not depleted).
    #[serde(rename = "SPMe")]
    Spme,
    /// Single particle model (no electrolyte transport: insensitive to ε and τ).
    #[serde(rename = "SPM")]
    Spm,
}

impl CellModelKind {
    /// The PyBaMM class name: "DFN", "SPMe" or "SPM".
    pub fn name(self) -> &'static str {
        match self {
            CellModelKind::Dfn => "DFN",
            CellModelKind::Spme => "SPMe",
            CellModelKind::Spm => "SPM",
        }
    }
}

/// Which tortuosity from the flow stage goes into eq. 23–25.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum TortuositySource {
    /// Streamline (geometric) tortuosity L_g/L_0 (seed eq. 21), what the seed fed into eq. 23–25.
    #[default]
    Streamline,
    /// Diffusive tortuosity factor (D_eff = D ε / τ_f), what PyBaMM's parameter means.
    Factor,
}

/// The cell the chemistry is built into.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum CellFormat {
    /// A stacked pouch of `pouch_capacity_ah` (the seed's 10 A h pouch cell): electrode
    /// pairs of `pouch_height_m` × `pouch_width_m` in parallel, cooled by convection on
    /// both faces, two-node (surface / mean) thermal model (`crate::cell::pouch`).
    #[default]
    Pouch,
    /// The parameter set's own cell as published (Chen2020: a 21700 cylinder), lumped thermal.
    Set,
}

/// The `[cell]` block. Field names carry their unit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CellCase {
    /// Engine: "none", "native" (no Python) or "pybamm".
    pub engine: CellEngine,
    /// Model class: "DFN" (default), "SPMe", "SPM" (pybamm only).
    pub model: CellModelKind,
    /// PyBaMM parameter set name (the native engine implements "Chen2020").
    pub parameter_set: String,
    /// The cell the chemistry is built into: "pouch" (default, seed-like) or "set" (as published).
    pub format: CellFormat,
    /// Pouch: target nominal capacity [A h]; the pair count is the nearest integer.
    pub pouch_capacity_ah: f64,
    /// Pouch: electrode sheet height and width [m] (Kokam SLPB 78205130H, Marquis et al. 2019).
    pub pouch_height_m: f64,
    pub pouch_width_m: f64,
    /// Convective heat-transfer coefficient on the cooled faces [W/(m² K)]
    /// (PyBaMM's "Total heat transfer coefficient"; see docs/cell.md for its source).
    pub heat_transfer_w_m2_k: f64,
    /// Constant discharge current in multiples of the nominal capacity [1/h].
    pub c_rate: f64,
    /// Ambient and initial temperature [°C].
    pub ambient_c: f64,
    /// Which tortuosity feeds eq. 23–25: "streamline" (seed) or "factor" (PyBaMM's meaning).
    pub tortuosity: TortuositySource,
    /// Flow direction whose tortuosity is used: through-plane is "z" (the calendering direction).
    pub direction: Axis,
    /// Finite-volume cells per domain across the cell (negative, separator, positive).
    pub mesh_points_x: usize,
    /// Finite-volume cells in each particle radius.
    pub mesh_points_r: usize,
    /// Points of the stored discharge curve.
    pub output_points: usize,
    /// PyBaMM parameter overrides by their PyBaMM name, applied after the coupling,
    /// e.g. `"Total heat transfer coefficient [W.m-2.K-1]" = 20.0`.
    pub overrides: BTreeMap<String, f64>,
    /// Wall-clock limit of one PyBaMM run [s].
    pub timeout_s: f64,
}

impl Default for CellCase {
    fn default() -> Self {
        CellCase {
            engine: CellEngine::None,
            model: CellModelKind::Dfn,
            parameter_set: "Chen2020".to_string(),
            format: CellFormat::Pouch,
            pouch_capacity_ah: 10.0,
            pouch_height_m: 0.137,
            pouch_width_m: 0.207,
            heat_transfer_w_m2_k: 10.0,
            c_rate: 3.0,
            ambient_c: 25.0,
            tortuosity: TortuositySource::Streamline,
            direction: Axis::Z,
            mesh_points_x: 20,
            mesh_points_r: 20,
            output_points: 200,
            overrides: BTreeMap::new(),
            timeout_s: 600.0,
        }
    }
}

/// Parameter sets the pybamm engine accepts (PyBaMM 26.10 lithium-ion sets with
/// the lumped-thermal parameters, plus `Prada2013` with thermal data filled in).
pub const PYBAMM_SETS: &[&str] = &[
    "Ai2020",
    "Chen2020",
    "Ecker2015",
    "Marquis2019",
    "Mohtat2020",
    "NCA_Kim2011",
    "OKane2022",
    "ORegan2022",
    "Prada2013",
    "Ramadass2004",
];

/// Parameter sets the native engine implements.
pub const NATIVE_SETS: &[&str] = &["Chen2020"];

impl CellCase {
    /// Out-of-range or unsupported values as `(dotted field, message)`; empty when valid.
    pub fn validate(&self) -> Vec<(String, String)> {
        let mut out = Vec::new();
        let mut err = |field: &str, msg: String| out.push((format!("cell.{field}"), msg));
        if !(self.c_rate.is_finite() && self.c_rate > 0.0 && self.c_rate <= 20.0) {
            err(
                "c_rate",
                format!("{} must be in (0, 20] (1/h)", self.c_rate),
            );
        }
        if !(self.heat_transfer_w_m2_k.is_finite()
            && (0.0..=1000.0).contains(&self.heat_transfer_w_m2_k))
        {
            err(
                "heat_transfer_w_m2_k",
                format!(
                    "{} must be in [0, 1000] W/(m² K) (0 = adiabatic)",
                    self.heat_transfer_w_m2_k
                ),
            );
        }
        if !(self.pouch_capacity_ah.is_finite()
            && self.pouch_capacity_ah > 0.0
            && self.pouch_capacity_ah <= 1000.0)
        {
            err(
                "pouch_capacity_ah",
                format!("{} must be in (0, 1000] A h", self.pouch_capacity_ah),
            );
        }
        for (field, v) in [
            ("pouch_height_m", self.pouch_height_m),
            ("pouch_width_m", self.pouch_width_m),
        ] {
            if !(v.is_finite() && v > 0.0 && v <= 2.0) {
                err(field, format!("{v} must be in (0, 2] m"));
            }
        }
        if !(self.ambient_c.is_finite() && (-40.0..=80.0).contains(&self.ambient_c)) {
            err(
                "ambient_c",
                format!("{} must be in [-40, 80] °C", self.ambient_c),
            );
        }
        if !(5..=200).contains(&self.mesh_points_x) {
            err(
                "mesh_points_x",
                format!("{} must be in [5, 200]", self.mesh_points_x),
            );
        }
        if !(5..=200).contains(&self.mesh_points_r) {
            err(
                "mesh_points_r",
                format!("{} must be in [5, 200]", self.mesh_points_r),
            );
        }
        if !(10..=10_000).contains(&self.output_points) {
            err(
                "output_points",
                format!("{} must be in [10, 10000]", self.output_points),
            );
        }
        if !(self.timeout_s.is_finite() && self.timeout_s > 0.0) {
            err("timeout_s", format!("{} must be > 0 s", self.timeout_s));
        }
        if self.engine == CellEngine::Native && self.model == CellModelKind::Spm {
            err(
                "model",
                "\"SPM\": the native engine solves \"DFN\" or \"SPMe\"; use engine = \"pybamm\" for the SPM".into(),
            );
        }
        match self.engine {
            _ if !PYBAMM_SETS.contains(&self.parameter_set.as_str()) => err(
                "parameter_set",
                format!(
                    "\"{}\" is not a PyBaMM set calsim supports; use one of {}",
                    self.parameter_set,
                    PYBAMM_SETS.join(", ")
                ),
            ),
            CellEngine::Native if !NATIVE_SETS.contains(&self.parameter_set.as_str()) => err(
                "parameter_set",
                format!(
                    "the native engine implements {} only (\"{}\" given); use engine = \"pybamm\" for other sets",
                    NATIVE_SETS.join(", "),
                    self.parameter_set
                ),
            ),
            _ => {}
        }
        for (k, v) in &self.overrides {
            if !v.is_finite() {
                err(
                    &format!("overrides.\"{k}\""),
                    format!("{v} is not a finite number"),
                );
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_roundtrip() {
        let c = CellCase::default();
        assert!(c.validate().is_empty());
        let s = toml::to_string(&c).unwrap();
        let back: CellCase = toml::from_str(&s).unwrap();
        assert_eq!(back, c);
    }

    #[test]
    fn unknown_keys_and_bad_values_are_reported() {
        assert!(toml::from_str::<CellCase>("crate = 3").is_err());
        let c: CellCase = toml::from_str(
            "c_rate = -1\nengine = \"native\"\nparameter_set = \"Prada2013\"\ntortuosity = \"factor\"",
        )
        .unwrap();
        let fields: Vec<String> = c.validate().into_iter().map(|(f, _)| f).collect();
        assert_eq!(fields, vec!["cell.c_rate", "cell.parameter_set"]);
        assert_eq!(c.tortuosity, TortuositySource::Factor);
    }
}
