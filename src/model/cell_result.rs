//! [`CellResult`]: one constant-current discharge of the cell model at one
//! calendering degree, from either engine (native SPMe or PyBaMM).
//!
//! Written as `RUNDIR/cell/<deg>/cell.json`; `results/cell.csv` is one row per
//! result (`crate::cell::write_cell_csv`).

use serde::{Deserialize, Serialize};

/// The cathode parameters the coupling gave the cell model (PyBaMM names in the docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct CathodeUsed {
    /// "Positive electrode porosity".
    pub porosity: f64,
    /// "Positive electrode tortuosity factor (electrolyte)" (seed eq. 23–24).
    pub tortuosity_electrolyte: f64,
    /// "Positive electrode tortuosity factor (electrode)" (seed eq. 25).
    pub tortuosity_electrode: f64,
    /// "Positive electrode thickness [m]".
    pub thickness_m: f64,
    /// "Positive electrode active material volume fraction".
    pub active_fraction: f64,
    /// "Positive particle radius [m]".
    pub particle_radius_m: f64,
}

/// The cell format and its thermal model (both engines compute the same values).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct ThermalUsed {
    /// "pouch" or "set".
    pub format: String,
    /// Electrode pairs in parallel.
    pub pairs: f64,
    /// Electrode-pair area of one layer [m²].
    pub sheet_area_m2: f64,
    /// Stack thickness [m] (pairs × layer thickness at this degree).
    pub stack_thickness_m: f64,
    pub cell_volume_m3: f64,
    pub cooling_area_m2: f64,
    /// Convective coefficient on the cooled faces [W/(m² K)].
    pub heat_transfer_w_m2_k: f64,
    /// Through-thickness conductivity of the layer stack [W/(m K)] (series of the layers).
    pub conductivity_through_w_m_k: f64,
    /// Biot number h b / k (b = half the stack thickness).
    pub biot: f64,
    /// The coefficient the mean-temperature balance sees: h / (1 + Bi/3).
    pub heat_transfer_effective_w_m2_k: f64,
}

/// One discharge at one degree.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CellResult {
    /// Calendering degree [%].
    pub degree_pct: f64,
    /// "native" or "pybamm".
    pub engine: String,
    /// Engine version: calsim's for native, PyBaMM's for pybamm.
    pub engine_version: String,
    /// Model solved: "SPMe" (native) or the PyBaMM class ("DFN", "SPMe", "SPM"); always lumped thermal.
    pub model: String,
    pub parameter_set: String,
    /// Applied current [A] (C-rate × nominal capacity).
    pub current_a: f64,
    /// Nominal cell capacity [A h] of the parameter set.
    pub nominal_capacity_ah: f64,
    /// Discharged capacity at the voltage cut-off (or at the end of the time window) [A h].
    pub capacity_ah: f64,
    /// Depth of discharge at cut-off: capacity_ah / nominal_capacity_ah.
    pub dod: f64,
    /// Energy delivered ∫ V I dt up to cut-off [W h].
    pub energy_wh: f64,
    /// Maximum over time of the volume-averaged cell temperature [°C].
    pub t_mean_max_c: f64,
    /// Maximum over time and space of the cell temperature [°C]: the core
    /// (mid-plane) temperature of the two-node pouch model; equal to
    /// `t_mean_max_c` for format "set" (one lumped temperature).
    pub t_max_c: f64,
    /// Maximum over time of the cooled-face (surface) temperature [°C] (seed
    /// Fig. 16a); `None` in results written before the two-node model.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub t_surface_max_c: Option<f64>,
    /// Why the discharge ended: "voltage cut-off", "time limit" or (native SPMe)
    /// "electrolyte depleted", where the SPMe stops being valid.
    pub termination: String,
    /// The discharge curve, all of one length.
    pub time_s: Vec<f64>,
    pub discharged_ah: Vec<f64>,
    pub voltage_v: Vec<f64>,
    pub temperature_c: Vec<f64>,
    /// Surface temperature [°C] at the same times (empty in older results).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub surface_temperature_c: Vec<f64>,
    /// The cell format and thermal model used (`None` in older results).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub thermal: Option<ThermalUsed>,
    /// The coupled cathode parameters.
    pub cathode: CathodeUsed,
    /// Solver wall time [s].
    pub wall_s: f64,
    /// Remarks (e.g. active fraction + porosity above 1).
    #[serde(default)]
    pub notes: Vec<String>,
}
