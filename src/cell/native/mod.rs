//! The native cell models, solved without Python: the DFN ([`dfn`], the
//! default) and the SPMe (single particle model with electrolyte, Marquis et
//! al. 2019), both with the lumped thermal balance of [`thermal`] (the mean
//! temperature of the two-node model of [`crate::cell::pouch`]).
//!
//! - [`dfn`]: the Doyle–Fuller–Newman model ([`dfn::solve`]).
//! - [`particle`]: radial diffusion in a spherical particle (both models).
//! - [`electrolyte`]: electrolyte concentration across the cell.
//! - [`spme`]: terminal voltage and heat from the state.
//! - [`thermal`]: the lumped energy balance.
//! - [`run`]: one constant-current discharge for one degree with `cell.model`
//!   ([`solve`]: the SPMe for given parameters).
//!
//! SPMe time stepping: our own backward-Euler finite-volume stepper on nalgebra
//! matrices (dt = 1/(1200 C) h, i.e. 1 s at 3C). At constant current the SPMe
//! is semi-linear: the particle equations are linear with a constant matrix
//! (factored once), the electrolyte is linear up to D(c) (Picard iterations)
//! and the temperature is one scalar (fixed point), so a general stiff ODE
//! crate (diffsol: ~3 min and ~1 GB to build, hand-written Jacobian-vector
//! products) buys nothing here. The voltage cut-off time is found by linear
//! interpolation inside the last step.

pub mod dfn;
pub mod electrolyte;
pub mod particle;
pub mod spme;
pub mod thermal;

use super::inputs::{couple, CathodeBase, CellInputs};
use super::params::CellParams;
use crate::case::cell::{CellCase, CellModelKind};
use crate::model::{CathodeUsed, CellResult, ThermalUsed};
use crate::{Error, Result};
use electrolyte::Electrolyte;
use particle::Particle;

/// Numerical and operating settings of one native discharge.
#[derive(Debug, Clone, PartialEq)]
pub struct SolveParams {
    pub c_rate: f64,
    pub ambient_c: f64,
    /// Finite-volume cells per domain across the cell.
    pub mesh_points_x: usize,
    /// Finite-volume cells per particle radius.
    pub mesh_points_r: usize,
    /// Time steps per hour of discharge at 1C (dt = 3600 / (steps × C) s).
    pub steps_per_c_hour: usize,
    pub output_points: usize,
}

impl SolveParams {
    pub fn from_case(case: &CellCase) -> SolveParams {
        SolveParams {
            c_rate: case.c_rate,
            ambient_c: case.ambient_c,
            mesh_points_x: case.mesh_points_x,
            mesh_points_r: case.mesh_points_r,
            steps_per_c_hour: 1200,
            output_points: case.output_points,
        }
    }
}

/// A native discharge before it is labelled with a degree.
#[derive(Debug, Clone, PartialEq)]
pub struct Discharge {
    pub current_a: f64,
    pub capacity_ah: f64,
    pub energy_wh: f64,
    pub t_max_c: f64,
    pub termination: String,
    pub time_s: Vec<f64>,
    pub discharged_ah: Vec<f64>,
    pub voltage_v: Vec<f64>,
    pub temperature_c: Vec<f64>,
    pub steps: usize,
    /// A remark of the solver for the result's notes.
    pub note: Option<String>,
}

/// Discharge `params` at constant current until the lower cut-off (or 1.5 h/C).
pub fn solve(params: &CellParams, s: &SolveParams) -> Result<Discharge> {
    let current = s.c_rate * params.nominal_capacity_ah;
    let dt = 3600.0 / (s.steps_per_c_hour as f64 * s.c_rate);
    let t_end = 1.5 * 3600.0 / s.c_rate;
    let t_amb = s.ambient_c + 273.15;
    let (n, pp) = (&params.negative, &params.positive);
    let g = spme::Geometry::new(params, current);
    let lumped = thermal::Lumped::new(params);
    let mut part_n = Particle::new(
        s.mesh_points_r,
        n.particle_radius_m,
        n.diffusivity_m2_s,
        dt,
        n.initial_concentration,
    );
    let mut part_p = Particle::new(
        s.mesh_points_r,
        pp.particle_radius_m,
        pp.diffusivity_m2_s,
        dt,
        pp.initial_concentration,
    );
    let mut elec = Electrolyte::new(
        s.mesh_points_x,
        [n.thickness_m, params.separator_thickness_m, pp.thickness_m],
        [n.porosity, params.separator_porosity, pp.porosity],
        [n.tau_electrolyte, params.separator_tau, pp.tau_electrolyte],
        params.initial_electrolyte,
    );
    // (1 − t₊) a j / F per cell: a j = i/L_n, 0, −i/L_p.
    let source: Vec<f64> = elec
        .domain
        .iter()
        .map(|&d| {
            let aj = match d {
                0 => g.i / n.thickness_m,
                1 => 0.0,
                _ => -g.i / pp.thickness_m,
            };
            (1.0 - params.transference) * aj / super::params::F
        })
        .collect();

    let first = spme::evaluate(params, &g, part_n.surface(), part_p.surface(), &elec, t_amb);
    let mut time = vec![0.0];
    let mut volt = vec![first.voltage_v];
    let mut temp = vec![t_amb];
    let mut t_k = t_amb;
    let mut termination = "time limit".to_string();
    let mut step = 0usize;
    let mut c_min_prev = params.initial_electrolyte;
    while (step as f64) * dt < t_end - 1e-9 {
        step += 1;
        part_n.step(g.j_n);
        part_p.step(g.j_p);
        let d_e = super::params::electrolyte_diffusivity;
        if !elec.step(dt, &source, d_e) {
            return Err(Error::stage(
                "cell",
                format!(
                    "native SPMe: electrolyte iterations did not converge at t = {} s",
                    step as f64 * dt
                ),
            ));
        }
        let (cs_n, cs_p) = (part_n.surface(), part_p.surface());
        let t_new = lumped.step(t_k, t_amb, dt, |t| {
            spme::evaluate(params, &g, cs_n, cs_p, &elec, t).heat_w_m2
        });
        let ev = spme::evaluate(params, &g, cs_n, cs_p, &elec, t_new);
        let t_now = step as f64 * dt;
        let c_min = elec.c.min();
        if c_min <= 0.0 {
            // The SPMe is no longer valid once the electrolyte is depleted
            // somewhere (PyBaMM's SPMe carries on with negative concentrations):
            // end where the minimum crossed zero.
            let frac = (c_min_prev / (c_min_prev - c_min)).clamp(0.0, 1.0);
            let (v0, t0, tk0) = (
                *volt.last().unwrap(),
                *time.last().unwrap(),
                *temp.last().unwrap(),
            );
            if frac > 0.0 {
                time.push(t0 + frac * (t_now - t0));
                volt.push(v0);
                temp.push(tk0 + frac * (t_new - tk0));
            }
            termination = "electrolyte depleted".to_string();
            break;
        }
        c_min_prev = c_min;
        if !ev.physical || ev.voltage_v <= params.lower_cutoff_v {
            // Cut-off inside this step: interpolate linearly (a surface
            // stoichiometry outside (0, 1) means the voltage has collapsed).
            let (v0, t0) = (*volt.last().unwrap(), *time.last().unwrap());
            let frac = if ev.physical && v0 > ev.voltage_v {
                ((v0 - params.lower_cutoff_v) / (v0 - ev.voltage_v)).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let tk0 = *temp.last().unwrap();
            if frac > 0.0 {
                time.push(t0 + frac * (t_now - t0));
                volt.push(params.lower_cutoff_v);
                temp.push(tk0 + frac * (t_new - tk0));
            }
            termination = "voltage cut-off".to_string();
            break;
        }
        time.push(t_now);
        volt.push(ev.voltage_v);
        temp.push(t_new);
        t_k = t_new;
    }
    if !volt[0].is_finite() {
        return Err(Error::stage("cell", "native SPMe: the initial state is outside the OCP range (check the initial concentrations)"));
    }
    Ok(finish(
        current,
        time,
        volt,
        temp,
        termination,
        step,
        s.output_points,
    ))
}

/// The [`Discharge`] of a finished time series (temperatures in K): energy by
/// the trapezoidal rule, `output_points` samples of the curve, both ends kept.
pub(crate) fn finish(
    current: f64,
    time: Vec<f64>,
    volt: Vec<f64>,
    temp: Vec<f64>,
    termination: String,
    steps: usize,
    output_points: usize,
) -> Discharge {
    let energy_wh = current
        * time
            .windows(2)
            .zip(volt.windows(2))
            .map(|(t, v)| 0.5 * (v[0] + v[1]) * (t[1] - t[0]))
            .sum::<f64>()
        / 3600.0;
    let t_max = temp.iter().cloned().fold(f64::MIN, f64::max) - 273.15;
    let capacity = current * time.last().unwrap() / 3600.0;
    let m = time.len();
    let k = output_points.min(m).max(2);
    let idx: Vec<usize> = (0..k)
        .map(|q| ((q as f64) * (m - 1) as f64 / (k - 1) as f64).round() as usize)
        .collect();
    Discharge {
        current_a: current,
        capacity_ah: capacity,
        energy_wh,
        t_max_c: t_max,
        termination,
        time_s: idx.iter().map(|&q| time[q]).collect(),
        discharged_ah: idx.iter().map(|&q| current * time[q] / 3600.0).collect(),
        voltage_v: idx.iter().map(|&q| volt[q]).collect(),
        temperature_c: idx.iter().map(|&q| temp[q] - 273.15).collect(),
        steps,
        note: None,
    }
}

/// The parameters of `case` coupled to `inputs` and built into `case.format`
/// (as the pybamm engine does), overrides applied last.
pub fn coupled_params(
    case: &CellCase,
    inputs: &CellInputs,
) -> Result<(CellParams, CathodeUsed, Vec<String>)> {
    coupled_params_with_format(case, inputs).map(|(p, c, _, n)| (p, c, n))
}

/// [`coupled_params`] and the cell format / thermal model used.
pub fn coupled_params_with_format(
    case: &CellCase,
    inputs: &CellInputs,
) -> Result<(CellParams, CathodeUsed, ThermalUsed, Vec<String>)> {
    let mut params = CellParams::by_name(&case.parameter_set)?;
    let base = CathodeBase {
        porosity: params.positive.porosity,
        active_fraction: params.positive.active_fraction,
        thickness_m: params.positive.thickness_m,
    };
    let (used, notes) = couple(case, inputs, &base)?;
    let pp = &mut params.positive;
    pp.porosity = used.porosity;
    pp.tau_electrolyte = used.tortuosity_electrolyte;
    pp.tau_electrode = used.tortuosity_electrode;
    pp.thickness_m = used.thickness_m;
    pp.active_fraction = used.active_fraction;
    pp.particle_radius_m = used.particle_radius_m;
    let thermal = super::pouch::apply_format(case, &mut params);
    for (k, v) in &case.overrides {
        if !params.set(k, *v) {
            return Err(Error::Usage(format!(
                "cell.overrides.\"{k}\": the native engine has no parameter of that name \
                 (it knows the scalar parameters listed in docs/cell.md); use cell.engine = \"pybamm\""
            )));
        }
    }
    let pp = &params.positive;
    let used = CathodeUsed {
        porosity: pp.porosity,
        tortuosity_electrolyte: pp.tau_electrolyte,
        tortuosity_electrode: pp.tau_electrode,
        thickness_m: pp.thickness_m,
        active_fraction: pp.active_fraction,
        particle_radius_m: pp.particle_radius_m,
    };
    Ok((params, used, thermal, notes))
}

/// One native discharge for one degree.
pub fn run(case: &CellCase, inputs: &CellInputs) -> Result<CellResult> {
    let start = std::time::Instant::now();
    let (params, cathode, thermal, mut notes) = coupled_params_with_format(case, inputs)?;
    let (model, d) = match case.model {
        CellModelKind::Spme => ("SPMe", solve(&params, &SolveParams::from_case(case))?),
        CellModelKind::Dfn => ("DFN", dfn::solve(&params, &SolveParams::from_case(case))?),
        CellModelKind::Spm => {
            return Err(Error::Usage(
                "cell.model = \"SPM\": the native engine solves \"DFN\" or \"SPMe\"; use cell.engine = \"pybamm\" for the SPM".into(),
            ))
        }
    };
    if d.termination == "electrolyte depleted" && model == "SPMe" {
        notes.push(format!(
            "the electrolyte was depleted at t = {:.0} s: the SPMe (uniform reaction) is not valid beyond; \
             the DFN (cell.model = \"DFN\") moves the reaction towards the separator and discharges further",
            d.time_s.last().copied().unwrap_or(0.0)
        ));
    }
    if let Some(n) = &d.note {
        notes.push(n.clone());
    }
    if d.termination == "electrolyte depleted" && model == "DFN" {
        notes.push(format!(
            "the electrolyte was depleted somewhere in the cell at t = {:.0} s: the discharge ends there",
            d.time_s.last().copied().unwrap_or(0.0)
        ));
    }
    Ok(CellResult {
        degree_pct: inputs.degree_pct,
        engine: "native".into(),
        engine_version: crate::VERSION.into(),
        model: model.into(),
        parameter_set: params.name.into(),
        current_a: d.current_a,
        nominal_capacity_ah: params.nominal_capacity_ah,
        capacity_ah: d.capacity_ah,
        dod: d.capacity_ah / params.nominal_capacity_ah,
        energy_wh: d.energy_wh,
        t_mean_max_c: d.t_max_c,
        t_max_c: super::pouch::core_temperature(d.t_max_c, case.ambient_c, thermal.biot),
        t_surface_max_c: Some(super::pouch::surface_temperature(
            d.t_max_c,
            case.ambient_c,
            thermal.biot,
        )),
        surface_temperature_c: d
            .temperature_c
            .iter()
            .map(|&t| super::pouch::surface_temperature(t, case.ambient_c, thermal.biot))
            .collect(),
        thermal: Some(thermal),
        termination: d.termination,
        time_s: d.time_s,
        discharged_ah: d.discharged_ah,
        voltage_v: d.voltage_v,
        temperature_c: d.temperature_c,
        cathode,
        wall_s: start.elapsed().as_secs_f64(),
        notes,
    })
}
