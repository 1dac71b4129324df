//! Parameters of the native cell model: PyBaMM's `Chen2020` set (LG M50 21700,
//! NMC811 / graphite-SiOx), written as data and functions.
//!
//! Source: C.-H. Chen, F. Brosa Planella, K. O'Regan, D. Gastol, W. D. Widanage,
//! E. Kendrick, "Development of experimental techniques for parameterization of
//! multi-scale lithium-ion battery models", J. Electrochem. Soc. 167 (2020)
//! 080534, as transcribed in PyBaMM 26.10 `input/parameters/lithium_ion/Chen2020.py`
//! (OCP fits, exchange-current densities with Arrhenius factors, electrolyte
//! diffusivity and conductivity of LiPF6 in EC:EMC from Nyman et al. 2008, and the
//! cell's thermal data). Names in [`CellParams::set`] are PyBaMM's, so a case's
//! `cell.overrides` mean the same thing to both engines.

use crate::{Error, Result};

/// Faraday constant [C/mol] (CODATA 2018, as PyBaMM).
pub const F: f64 = 96485.33212;
/// Gas constant [J/(mol K)] (CODATA 2018, as PyBaMM).
pub const R_GAS: f64 = 8.314462618;

/// One porous electrode.
#[derive(Debug, Clone, PartialEq)]
pub struct ElectrodeParams {
    pub thickness_m: f64,
    pub porosity: f64,
    pub active_fraction: f64,
    pub particle_radius_m: f64,
    pub max_concentration: f64,
    pub initial_concentration: f64,
    pub diffusivity_m2_s: f64,
    pub conductivity_s_m: f64,
    /// "tortuosity factor (electrolyte)": B_e = ε / τ_e.
    pub tau_electrolyte: f64,
    /// "tortuosity factor (electrode)": B_s = (1 − ε) / τ_s.
    pub tau_electrode: f64,
    /// Exchange-current reference m_ref [(A/m²)(m³/mol)^1.5] and activation energy [J/mol].
    pub j0_ref: f64,
    pub j0_activation_j_mol: f64,
    pub density_kg_m3: f64,
    pub heat_capacity_j_kg_k: f64,
    /// Thermal conductivity of the layer [W/(m K)] (through-thickness stack conductivity).
    pub thermal_conductivity_w_m_k: f64,
    /// dU/dT [V/K] (zero in Chen2020).
    pub entropic_v_k: f64,
}

/// A current collector.
#[derive(Debug, Clone, PartialEq)]
pub struct CollectorParams {
    pub thickness_m: f64,
    pub conductivity_s_m: f64,
    pub density_kg_m3: f64,
    pub heat_capacity_j_kg_k: f64,
    pub thermal_conductivity_w_m_k: f64,
}

/// The whole cell.
#[derive(Debug, Clone, PartialEq)]
pub struct CellParams {
    pub name: &'static str,
    pub negative: ElectrodeParams,
    pub positive: ElectrodeParams,
    pub separator_thickness_m: f64,
    pub separator_porosity: f64,
    pub separator_tau: f64,
    pub separator_density_kg_m3: f64,
    pub separator_heat_capacity_j_kg_k: f64,
    pub separator_thermal_conductivity_w_m_k: f64,
    pub cc_negative: CollectorParams,
    pub cc_positive: CollectorParams,
    pub electrode_height_m: f64,
    pub electrode_width_m: f64,
    pub electrodes_in_parallel: f64,
    pub cell_volume_m3: f64,
    pub cooling_area_m2: f64,
    pub heat_transfer_w_m2_k: f64,
    pub initial_electrolyte: f64,
    pub transference: f64,
    pub thermodynamic_factor: f64,
    pub reference_temperature_k: f64,
    pub lower_cutoff_v: f64,
    pub upper_cutoff_v: f64,
    pub nominal_capacity_ah: f64,
}

impl CellParams {
    /// Chen2020 with the Bruggeman-equivalent tortuosity factors of its own
    /// coefficients (electrolyte b = 1.5: τ = ε^(1−b); electrode b = 0: τ = 1 − ε).
    pub fn chen2020() -> CellParams {
        let bruggeman = |eps: f64, b: f64| eps.powf(1.0 - b);
        CellParams {
            name: "Chen2020",
            negative: ElectrodeParams {
                thickness_m: 8.52e-5,
                porosity: 0.25,
                active_fraction: 0.75,
                particle_radius_m: 5.86e-6,
                max_concentration: 33133.0,
                initial_concentration: 29866.0,
                diffusivity_m2_s: 3.3e-14,
                conductivity_s_m: 215.0,
                tau_electrolyte: bruggeman(0.25, 1.5),
                tau_electrode: bruggeman(0.75, 0.0),
                j0_ref: 6.48e-7,
                j0_activation_j_mol: 35000.0,
                density_kg_m3: 1657.0,
                heat_capacity_j_kg_k: 700.0,
                thermal_conductivity_w_m_k: 1.7,
                entropic_v_k: 0.0,
            },
            positive: ElectrodeParams {
                thickness_m: 7.56e-5,
                porosity: 0.335,
                active_fraction: 0.665,
                particle_radius_m: 5.22e-6,
                max_concentration: 63104.0,
                initial_concentration: 17038.0,
                diffusivity_m2_s: 4e-15,
                conductivity_s_m: 0.18,
                tau_electrolyte: bruggeman(0.335, 1.5),
                tau_electrode: bruggeman(0.665, 0.0),
                j0_ref: 3.42e-6,
                j0_activation_j_mol: 17800.0,
                density_kg_m3: 3262.0,
                heat_capacity_j_kg_k: 700.0,
                thermal_conductivity_w_m_k: 2.1,
                entropic_v_k: 0.0,
            },
            separator_thickness_m: 1.2e-5,
            separator_porosity: 0.47,
            separator_tau: bruggeman(0.47, 1.5),
            separator_density_kg_m3: 397.0,
            separator_heat_capacity_j_kg_k: 700.0,
            separator_thermal_conductivity_w_m_k: 0.16,
            cc_negative: CollectorParams {
                thickness_m: 1.2e-5,
                conductivity_s_m: 58411000.0,
                density_kg_m3: 8960.0,
                heat_capacity_j_kg_k: 385.0,
                thermal_conductivity_w_m_k: 401.0,
            },
            cc_positive: CollectorParams {
                thickness_m: 1.6e-5,
                conductivity_s_m: 36914000.0,
                density_kg_m3: 2700.0,
                heat_capacity_j_kg_k: 897.0,
                thermal_conductivity_w_m_k: 237.0,
            },
            electrode_height_m: 0.065,
            electrode_width_m: 1.58,
            electrodes_in_parallel: 1.0,
            cell_volume_m3: 2.42e-5,
            cooling_area_m2: 0.00531,
            heat_transfer_w_m2_k: 10.0,
            initial_electrolyte: 1000.0,
            transference: 0.2594,
            thermodynamic_factor: 1.0,
            reference_temperature_k: 298.15,
            lower_cutoff_v: 2.5,
            upper_cutoff_v: 4.2,
            nominal_capacity_ah: 5.0,
        }
    }

    /// The named set, or an error naming the sets the native engine has.
    pub fn by_name(name: &str) -> Result<CellParams> {
        match name {
            "Chen2020" => Ok(CellParams::chen2020()),
            other => Err(Error::Usage(format!(
                "cell.parameter_set: the native engine implements Chen2020 only (\"{other}\" given); \
                 use cell.engine = \"pybamm\" for other sets"
            ))),
        }
    }

    /// Set one scalar parameter by its PyBaMM name; `false` when the native
    /// model has no such parameter.
    pub fn set(&mut self, name: &str, v: f64) -> bool {
        let slot: &mut f64 = match name {
            "Negative electrode thickness [m]" => &mut self.negative.thickness_m,
            "Positive electrode thickness [m]" => &mut self.positive.thickness_m,
            "Separator thickness [m]" => &mut self.separator_thickness_m,
            "Negative electrode porosity" => &mut self.negative.porosity,
            "Positive electrode porosity" => &mut self.positive.porosity,
            "Separator porosity" => &mut self.separator_porosity,
            "Negative electrode active material volume fraction" => {
                &mut self.negative.active_fraction
            }
            "Positive electrode active material volume fraction" => {
                &mut self.positive.active_fraction
            }
            "Negative particle radius [m]" => &mut self.negative.particle_radius_m,
            "Positive particle radius [m]" => &mut self.positive.particle_radius_m,
            "Negative particle diffusivity [m2.s-1]" => &mut self.negative.diffusivity_m2_s,
            "Positive particle diffusivity [m2.s-1]" => &mut self.positive.diffusivity_m2_s,
            "Negative electrode conductivity [S.m-1]" => &mut self.negative.conductivity_s_m,
            "Positive electrode conductivity [S.m-1]" => &mut self.positive.conductivity_s_m,
            "Negative electrode tortuosity factor (electrolyte)" => {
                &mut self.negative.tau_electrolyte
            }
            "Positive electrode tortuosity factor (electrolyte)" => {
                &mut self.positive.tau_electrolyte
            }
            "Negative electrode tortuosity factor (electrode)" => &mut self.negative.tau_electrode,
            "Positive electrode tortuosity factor (electrode)" => &mut self.positive.tau_electrode,
            "Separator tortuosity factor (electrolyte)" => &mut self.separator_tau,
            "Initial concentration in negative electrode [mol.m-3]" => {
                &mut self.negative.initial_concentration
            }
            "Initial concentration in positive electrode [mol.m-3]" => {
                &mut self.positive.initial_concentration
            }
            "Initial concentration in electrolyte [mol.m-3]" => &mut self.initial_electrolyte,
            "Cation transference number" => &mut self.transference,
            "Total heat transfer coefficient [W.m-2.K-1]" => &mut self.heat_transfer_w_m2_k,
            "Cell volume [m3]" => &mut self.cell_volume_m3,
            "Cell cooling surface area [m2]" => &mut self.cooling_area_m2,
            "Electrode height [m]" => &mut self.electrode_height_m,
            "Electrode width [m]" => &mut self.electrode_width_m,
            "Number of electrodes connected in parallel to make a cell" => {
                &mut self.electrodes_in_parallel
            }
            "Lower voltage cut-off [V]" => &mut self.lower_cutoff_v,
            "Negative electrode thermal conductivity [W.m-1.K-1]" => {
                &mut self.negative.thermal_conductivity_w_m_k
            }
            "Positive electrode thermal conductivity [W.m-1.K-1]" => {
                &mut self.positive.thermal_conductivity_w_m_k
            }
            "Separator thermal conductivity [W.m-1.K-1]" => {
                &mut self.separator_thermal_conductivity_w_m_k
            }
            "Nominal cell capacity [A.h]" => &mut self.nominal_capacity_ah,
            _ => return false,
        };
        *slot = v;
        true
    }
}

/// Graphite OCP [V] of stoichiometry θ (Chen2020 fit).
pub fn ocp_negative(sto: f64) -> f64 {
    1.9793 * (-39.3631 * sto).exp() + 0.2482
        - 0.0909 * (29.8538 * (sto - 0.1234)).tanh()
        - 0.04478 * (14.9159 * (sto - 0.2769)).tanh()
        - 0.0205 * (30.4444 * (sto - 0.6103)).tanh()
}

/// NMC811 OCP [V] of stoichiometry θ (Chen2020 fit).
pub fn ocp_positive(sto: f64) -> f64 {
    -0.8090 * sto + 4.4875
        - 0.0428 * (18.5138 * (sto - 0.5542)).tanh()
        - 17.7326 * (15.7890 * (sto - 0.3117)).tanh()
        + 17.5842 * (15.9308 * (sto - 0.3120)).tanh()
}

/// Exchange-current density [A/m²]: m_ref e^{E/R (1/T_ref − 1/T)} c_e^½ c_s^½ (c_max − c_s)^½.
pub fn exchange_current(e: &ElectrodeParams, c_e: f64, c_s: f64, t_k: f64, t_ref: f64) -> f64 {
    let arrhenius = (e.j0_activation_j_mol / R_GAS * (1.0 / t_ref - 1.0 / t_k)).exp();
    e.j0_ref * arrhenius * (c_e * c_s * (e.max_concentration - c_s)).max(0.0).sqrt()
}

/// Electrolyte diffusivity [m²/s] of concentration [mol/m³] (Nyman et al. 2008).
pub fn electrolyte_diffusivity(c_e: f64) -> f64 {
    let c = c_e / 1000.0;
    8.794e-11 * c * c - 3.972e-10 * c + 4.862e-10
}

/// Electrolyte conductivity [S/m] of concentration [mol/m³] (Nyman et al. 2008).
pub fn electrolyte_conductivity(c_e: f64) -> f64 {
    let c = (c_e / 1000.0).max(0.0);
    0.1297 * c.powi(3) - 2.51 * c.powf(1.5) + 3.329 * c
}
