//! Reading the JSON the PyBaMM script writes (`cell_pybamm.json`).

use crate::cell::pouch::{core_temperature, surface_temperature};
use crate::model::{CathodeUsed, CellResult, ThermalUsed};
use crate::{Error, Result};
use serde::Deserialize;
use std::path::Path;

/// The script's output, as written by `templates/pybamm/run_pybamm.py.tera`.
#[derive(Debug, Deserialize)]
struct ScriptOutput {
    pybamm_version: String,
    model: String,
    parameter_set: String,
    current_a: f64,
    nominal_capacity_ah: f64,
    capacity_ah: f64,
    energy_wh: f64,
    t_mean_max_c: f64,
    termination: String,
    time_s: Vec<f64>,
    discharged_ah: Vec<f64>,
    voltage_v: Vec<f64>,
    temperature_c: Vec<f64>,
    cathode: CathodeUsed,
    /// The cell format and thermal model (same formulas as `crate::cell::pouch`).
    thermal: ThermalUsed,
    ambient_c: f64,
    wall_s: f64,
    #[serde(default)]
    notes: Vec<String>,
}

/// Parse a finished `cell_pybamm.json` into a [`CellResult`] for `degree_pct`.
pub fn parse(path: &Path, degree_pct: f64) -> Result<CellResult> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let o: ScriptOutput = serde_json::from_str(&text)
        .map_err(|e| Error::input(path, format!("not a calsim PyBaMM output: {e}")))?;
    let n = o.time_s.len();
    if n < 2 || o.discharged_ah.len() != n || o.voltage_v.len() != n || o.temperature_c.len() != n {
        return Err(Error::input(
            path,
            format!(
                "discharge curve arrays must have one equal length ≥ 2 (time {n}, capacity {}, voltage {}, temperature {})",
                o.discharged_ah.len(),
                o.voltage_v.len(),
                o.temperature_c.len()
            ),
        ));
    }
    if o.nominal_capacity_ah.is_nan() || o.nominal_capacity_ah <= 0.0 {
        return Err(Error::input(path, "nominal_capacity_ah must be > 0"));
    }
    Ok(CellResult {
        degree_pct,
        engine: "pybamm".into(),
        engine_version: o.pybamm_version,
        model: o.model,
        parameter_set: o.parameter_set,
        current_a: o.current_a,
        nominal_capacity_ah: o.nominal_capacity_ah,
        capacity_ah: o.capacity_ah,
        dod: o.capacity_ah / o.nominal_capacity_ah,
        energy_wh: o.energy_wh,
        t_mean_max_c: o.t_mean_max_c,
        // The lumped (mean) temperature mapped to the two-node core and face
        // temperatures, as the native engine does.
        t_max_c: core_temperature(o.t_mean_max_c, o.ambient_c, o.thermal.biot),
        t_surface_max_c: Some(surface_temperature(
            o.t_mean_max_c,
            o.ambient_c,
            o.thermal.biot,
        )),
        surface_temperature_c: o
            .temperature_c
            .iter()
            .map(|&t| surface_temperature(t, o.ambient_c, o.thermal.biot))
            .collect(),
        termination: o.termination,
        time_s: o.time_s,
        discharged_ah: o.discharged_ah,
        voltage_v: o.voltage_v,
        temperature_c: o.temperature_c,
        thermal: Some(o.thermal),
        cathode: o.cathode,
        wall_s: o.wall_s,
        notes: o.notes,
    })
}
