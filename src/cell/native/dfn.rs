//! The native Doyle–Fuller–Newman model (pseudo-two-dimensional porous
//! electrode model): M. Doyle, T. F. Fuller, J. Newman, J. Electrochem. Soc.
//! 140 (1993) 1526, in the form PyBaMM 26.10 solves (Marquis et al. 2019;
//! Sulzer et al., J. Open Res. Softw. 9 (2021) 14), with the same lumped
//! thermal balance ([`super::thermal`]) as the SPMe.
//!
//! Equations (x across the cell, r in the particles; j > 0 = lithium leaving the particle):
//!
//! - particles: ∂c_s/∂t = r⁻² ∂_r(r² D_s ∂_r c_s), −D_s ∂_r c_s|_R = j/F (at every x node);
//! - electrolyte salt: ε ∂c_e/∂t = ∂_x(B D_e(c_e) ∂_x c_e) + (1 − t₊) a j / F, no flux at x = 0, L;
//! - electrolyte current: i_e = κ(c_e) B (χ RT/(F c_e) ∂_x c_e − ∂_x φ_e), ∂_x i_e = a j, i_e = 0 at x = 0, L;
//! - solid current: i_s = −σ_eff ∂_x φ_s, ∂_x i_s = −a j; φ_s = 0 at x = 0, i_s = 0 at the
//!   separator, i_s = i at x = L;
//! - Butler–Volmer: j = 2 j₀ sinh(F η / (2RT)), η = φ_s − φ_e − U(c_s,surf), j₀ as [`p::exchange_current`];
//! - V = φ_s(L) (linear extrapolation of the last two nodes, PyBaMM's boundary value);
//! - heat per electrode-pair area: −∫ i_s ∂_x φ_s − ∫ i_e ∂_x φ_e + ∫ a j η (+ reversible, zero here),
//!   edge values averaged to nodes as PyBaMM's finite volumes do.
//!
//! B = ε/τ_e, σ_eff = σ (1 − ε)/τ_s (seed eq. 23–25), a = 3 ε_am / R, χ = 2(1 − t₊) × thermodynamic factor.
//!
//! Discretisation: finite volumes as PyBaMM's default (uniform cells per domain;
//! at an edge, diffusion coefficients B D and χRT/(Fc) by the width-weighted
//! harmonic mean, κB by the width-weighted arithmetic mean — the means PyBaMM
//! picks for a gradient and for a non-gradient factor), particles as
//! [`super::particle`]. Backward Euler in time for all unknowns together (the
//! algebraic equations hold at the new time). Each particle is linear in its
//! flux, so its new surface concentration is s₀ + β j exactly (one
//! back-substitution per particle per step); the remaining 10 N + 1 unknowns per
//! step (c_e, φ_e, φ_s, j, T) are solved by Newton's method with a finite-difference
//! Jacobian that is reused across steps while it converges (chord iterations).
//!
//! Step control: the step is dt = 1/(1200 C) h; a step whose Newton iterations
//! fail, that leaves the physical range or that crosses the voltage cut-off is
//! retried with half the step (down to dt/256) and the step grows back after
//! accepted steps, so the final voltage collapse is followed and the cut-off
//! is located within the smallest step (linear interpolation inside it), as an
//! adaptive solver's event detection does.

use super::super::params::{self as p, CellParams, F, R_GAS};
use super::electrolyte::Electrolyte;
use super::particle::Particle;
use super::thermal::Lumped;
use super::{Discharge, SolveParams};
use crate::{Error, Result};
use nalgebra::{DMatrix, DVector, Dyn, LU};

/// Concentrations below this [mol/m³] are floored inside the transport
/// functions (never in the stored state).
const C_FLOOR: f64 = 1e-3;
/// The exchange current sees c_e through a smooth positive part,
/// ½ (c + √(c² + C_SMOOTH²)) (equal to c within 0.03 % above 30 mol/m³): j₀ ∝ √c_e
/// then switches the reaction off where the electrolyte empties, keeping
/// c_e ≥ 0 as in the continuous model, with derivatives Newton can follow.
const C_SMOOTH: f64 = 1.0;
/// The smallest step is dt / 2^MAX_HALVINGS (3.9 ms at 3C): the charge it
/// carries is 1/(1200 × 256) = 3.3e-6 of the nominal capacity at any C-rate,
/// so locating the cut-off (or the last convergent state) to within it is far
/// below the mesh error, and a difficult point costs at most 8 rejected steps.
const MAX_HALVINGS: u32 = 8;
/// Accepted steps at a reduced step before it doubles again.
const GROW_AFTER: usize = 4;
/// Fresh Jacobians one time step may use before it is rejected.
const MAX_REFRESHES: usize = 4;
/// A state with c_e below −C_NEGATIVE [mol/m³] somewhere (backward Euler may
/// undershoot zero by round-off-sized amounts) ends the discharge as "electrolyte depleted".
const C_NEGATIVE: f64 = 1.0;

/// The fixed part of the model: mesh, effective properties, current.
struct Model<'a> {
    params: &'a CellParams,
    n: usize,
    mesh: Electrolyte,
    a_n: f64,
    a_p: f64,
    sigma_n: f64,
    sigma_p: f64,
    /// Current density per electrode pair [A/m²].
    i: f64,
    chi: f64,
    lumped: Lumped,
    t_amb: f64,
}

/// What one step starts from.
struct StepData<'a> {
    c_old: &'a [f64],
    t_old: f64,
    /// None: solve the algebraic equations only (consistent initial state).
    dt: Option<f64>,
    /// Surface concentration after the step with zero flux, and its sensitivity
    /// to the flux: c_surf = s0 + beta j (negative nodes, then positive nodes).
    s0: &'a [f64],
    beta: &'a [f64],
}

impl Model<'_> {
    fn size(&self) -> usize {
        10 * self.n + 1
    }
    // Unknown layout: c_e (3N) | φ_e (3N) | φ_s,n (N) | φ_s,p (N) | j_n (N) | j_p (N) | T.
    fn phi_e(&self) -> usize {
        3 * self.n
    }
    fn phi_n(&self) -> usize {
        6 * self.n
    }
    fn phi_p(&self) -> usize {
        7 * self.n
    }
    fn j_n(&self) -> usize {
        8 * self.n
    }
    fn j_p(&self) -> usize {
        9 * self.n
    }
    fn temp(&self) -> usize {
        10 * self.n
    }

    /// a j [A/m³] in electrolyte cell k.
    fn aj(&self, u: &[f64], k: usize) -> f64 {
        let n = self.n;
        match self.mesh.domain[k] {
            0 => self.a_n * u[self.j_n() + k],
            1 => 0.0,
            _ => self.a_p * u[self.j_p() + k - 2 * n],
        }
    }

    /// Terminal voltage of state `u`.
    fn voltage(&self, u: &[f64]) -> f64 {
        let q = self.phi_p() + self.n - 1;
        1.5 * u[q] - 0.5 * u[q - 1]
    }

    /// Heat per electrode-pair area [W/m²] and the residual of every equation.
    fn residual(&self, u: &[f64], st: &StepData, r: &mut [f64]) -> f64 {
        let (n, m) = (self.n, 3 * self.n);
        let pr = self.params;
        let e = &self.mesh;
        let t_k = u[self.temp()];
        let rt_f = R_GAS * t_k / F;
        let c = |k: usize| u[k].max(C_FLOOR);
        // Edge quantities of the electrolyte (interior edges 0..m-1, edge k between cells k, k+1).
        let mut salt_flux = vec![0.0; m + 1];
        let mut i_e = vec![0.0; m + 1];
        let mut heat_e_edge = vec![0.0; m + 1];
        for k in 0..m - 1 {
            let (h1, h2) = (e.dx[k], e.dx[k + 1]);
            let w = h1 / (h1 + h2);
            let harmonic = |a: f64, b: f64| 1.0 / (w / a + (1.0 - w) / b);
            let dxc = e.x[k + 1] - e.x[k];
            let (c1, c2) = (c(k), c(k + 1));
            let bd = harmonic(
                e.efficiency[k] * p::electrolyte_diffusivity(c1),
                e.efficiency[k + 1] * p::electrolyte_diffusivity(c2),
            );
            let kb = (1.0 - w) * e.efficiency[k] * p::electrolyte_conductivity(c1)
                + w * e.efficiency[k + 1] * p::electrolyte_conductivity(c2);
            let chi_c = harmonic(self.chi * rt_f / c1, self.chi * rt_f / c2);
            let dc = (u[k + 1] - u[k]) / dxc;
            let dphi = (u[self.phi_e() + k + 1] - u[self.phi_e() + k]) / dxc;
            salt_flux[k + 1] = -bd * dc;
            i_e[k + 1] = kb * (chi_c * dc - dphi);
            heat_e_edge[k + 1] = -i_e[k + 1] * dphi;
        }
        let mut heat = 0.0;
        for k in 0..m {
            let h = e.dx[k];
            let aj = self.aj(u, k);
            r[k] = match st.dt {
                Some(dt) => {
                    e.porosity[k] * h * (u[k] - st.c_old[k]) / dt
                        + (salt_flux[k + 1] - salt_flux[k])
                        - (1.0 - pr.transference) * aj * h / F
                }
                None => u[k] - st.c_old[k],
            };
            r[m + k] = i_e[k + 1] - i_e[k] - aj * h;
            heat += 0.5 * (heat_e_edge[k] + heat_e_edge[k + 1]) * h;
        }
        // Solid phases: edges 0..=n of each electrode.
        let tref = pr.reference_temperature_k;
        for (side, first, sigma, a, el, cell0) in [
            (0, self.phi_n(), self.sigma_n, self.a_n, &pr.negative, 0),
            (1, self.phi_p(), self.sigma_p, self.a_p, &pr.positive, 2 * n),
        ] {
            let h = e.dx[cell0];
            let phi = |q: usize| u[first + q];
            let mut i_s = vec![0.0; n + 1];
            let mut heat_edge = vec![0.0; n + 1];
            if side == 0 {
                // φ_s = 0 at x = 0 (ghost node, as PyBaMM's Dirichlet condition).
                let g = phi(0) / (0.5 * h);
                i_s[0] = -sigma * g;
                heat_edge[0] = sigma * g * g;
            } else {
                i_s[n] = self.i;
                heat_edge[n] = self.i * self.i / sigma;
            }
            for q in 0..n - 1 {
                let g = (phi(q + 1) - phi(q)) / h;
                i_s[q + 1] = -sigma * g;
                heat_edge[q + 1] = sigma * g * g;
            }
            let j_first = if side == 0 { self.j_n() } else { self.j_p() };
            let row_phi = first;
            let ocp: fn(f64) -> f64 = if side == 0 {
                p::ocp_negative
            } else {
                p::ocp_positive
            };
            for q in 0..n {
                let j = u[j_first + q];
                r[row_phi + q] = i_s[q + 1] - i_s[q] + a * j * h;
                heat += 0.5 * (heat_edge[q] + heat_edge[q + 1]) * h;
                let node = side * n + q;
                let cs = st.s0[node] + st.beta[node] * j;
                let k = cell0 + q;
                let c_pos = 0.5 * (u[k] + (u[k] * u[k] + C_SMOOTH * C_SMOOTH).sqrt());
                let j0 = p::exchange_current(el, c_pos, cs, t_k, tref);
                let eta = phi(q) - u[self.phi_e() + k] - ocp(cs / el.max_concentration);
                r[j_first + q] = j - 2.0 * j0 * (eta / (2.0 * rt_f)).sinh();
                heat += a * j * eta * h + a * j * t_k * el.entropic_v_k * h;
            }
        }
        let it = self.temp();
        r[it] = match st.dt {
            Some(dt) => {
                let l = &self.lumped;
                (l.heat_capacity * (t_k - st.t_old) / dt - heat * l.area_per_volume
                    + l.cooling * (t_k - self.t_amb))
                    / l.heat_capacity
            }
            None => t_k - st.t_old,
        };
        heat
    }

    /// Typical magnitudes of the unknowns (finite-difference steps, convergence test).
    fn scales(&self) -> Vec<f64> {
        let n = self.n;
        let mut s = vec![self.params.initial_electrolyte; 3 * n];
        s.extend(std::iter::repeat_n(1.0, 7 * n));
        s.push(1.0);
        s
    }

    fn jacobian(&self, u: &DVector<f64>, st: &StepData, scales: &[f64]) -> DMatrix<f64> {
        let size = self.size();
        let mut base = vec![0.0; size];
        self.residual(u.as_slice(), st, &mut base);
        let mut jac = DMatrix::<f64>::zeros(size, size);
        let mut up = u.as_slice().to_vec();
        let mut rp = vec![0.0; size];
        for col in 0..size {
            let h = 1e-7 * u[col].abs().max(scales[col]);
            let keep = up[col];
            up[col] = keep + h;
            self.residual(&up, st, &mut rp);
            up[col] = keep;
            for row in 0..size {
                jac[(row, col)] = (rp[row] - base[row]) / h;
            }
        }
        jac
    }

    /// Newton's method from `u` (chord iterations on `lu`, refreshed when they stall).
    /// Returns the heat at the solution.
    fn solve_step(
        &self,
        u: &mut DVector<f64>,
        st: &StepData,
        lu: &mut Option<LU<f64, Dyn, Dyn>>,
        scales: &[f64],
    ) -> Option<f64> {
        let size = self.size();
        let mut r = vec![0.0; size];
        let mut fresh = false;
        let mut prev = f64::INFINITY;
        let mut refreshes = 0;
        for _ in 0..120 {
            if lu.is_none() {
                // A time step that needs more fresh Jacobians than this is
                // too long for Newton from the old state: fail early, the
                // caller halves the step (each refresh costs 10 N + 1 residuals
                // and an LU).
                if st.dt.is_some() && refreshes == MAX_REFRESHES {
                    return None;
                }
                *lu = Some(self.jacobian(u, st, scales).lu());
                fresh = true;
                refreshes += 1;
            }
            self.residual(u.as_slice(), st, &mut r);
            let du = lu.as_ref()?.solve(&DVector::from_column_slice(&r))?;
            if du.iter().any(|d| !d.is_finite()) {
                if fresh {
                    return None;
                }
                *lu = None;
                continue;
            }
            // Damping: at most 50 mV of potential change per iteration (the
            // Butler–Volmer exponential makes a full step from far away overshoot).
            let (lo, hi) = (self.phi_e(), self.j_n());
            let dphi = du.as_slice()[lo..hi]
                .iter()
                .fold(0.0f64, |a, b| a.max(b.abs()));
            let du = if dphi > 0.05 { du * (0.05 / dphi) } else { du };
            let step = du
                .iter()
                .zip(scales)
                .map(|(d, s)| (d / s).abs())
                .fold(0.0, f64::max);
            if !step.is_finite() {
                if fresh {
                    return None;
                }
                *lu = None;
                continue;
            }
            *u -= du;
            if step < 1e-10 {
                return Some(self.residual(u.as_slice(), st, &mut r));
            }
            // Chord iterations converge linearly; refresh the Jacobian when they slow down.
            if step > 0.2 * prev && !fresh {
                *lu = None;
            }
            fresh = false;
            prev = step;
        }
        None
    }
}

/// Discharge `params` at constant current with the DFN until the lower cut-off (or 1.5 h/C).
pub fn solve(params: &CellParams, s: &SolveParams) -> Result<Discharge> {
    let current = s.c_rate * params.nominal_capacity_ah;
    let dt = 3600.0 / (s.steps_per_c_hour as f64 * s.c_rate);
    let t_end = 1.5 * 3600.0 / s.c_rate;
    let t_amb = s.ambient_c + 273.15;
    let (neg, pos) = (&params.negative, &params.positive);
    let n = s.mesh_points_x;
    let area = params.electrode_height_m * params.electrode_width_m * params.electrodes_in_parallel;
    let model = Model {
        params,
        n,
        mesh: Electrolyte::new(
            n,
            [
                neg.thickness_m,
                params.separator_thickness_m,
                pos.thickness_m,
            ],
            [neg.porosity, params.separator_porosity, pos.porosity],
            [
                neg.tau_electrolyte,
                params.separator_tau,
                pos.tau_electrolyte,
            ],
            params.initial_electrolyte,
        ),
        a_n: 3.0 * neg.active_fraction / neg.particle_radius_m,
        a_p: 3.0 * pos.active_fraction / pos.particle_radius_m,
        sigma_n: neg.conductivity_s_m * (1.0 - neg.porosity) / neg.tau_electrode,
        sigma_p: pos.conductivity_s_m * (1.0 - pos.porosity) / pos.tau_electrode,
        i: current / area,
        chi: 2.0 * (1.0 - params.transference) * params.thermodynamic_factor,
        lumped: Lumped::new(params),
        t_amb,
    };
    let mut particles: Vec<Particle> = (0..2 * n)
        .map(|q| {
            let el = if q < n { neg } else { pos };
            Particle::new(
                s.mesh_points_r,
                el.particle_radius_m,
                el.diffusivity_m2_s,
                dt,
                el.initial_concentration,
            )
        })
        .collect();
    let mut beta: Vec<f64> = particles.iter().map(|p| p.surface_per_flux()).collect();
    let scales = model.scales();

    // Initial guess: uniform reaction, each electrode's overpotential from
    // Butler–Volmer at that rate (so Newton starts near the exponential's
    // solution); then the consistent algebraic state.
    let size = model.size();
    let mut u = DVector::<f64>::zeros(size);
    let rt_f = R_GAS * t_amb / F;
    let (c0, tref) = (params.initial_electrolyte, params.reference_temperature_k);
    let j_n = model.i / (model.a_n * neg.thickness_m);
    let j_p = -model.i / (model.a_p * pos.thickness_m);
    let eta = |el: &p::ElectrodeParams, j: f64| {
        let j0 = p::exchange_current(el, c0, el.initial_concentration, t_amb, tref);
        2.0 * rt_f * (j / (2.0 * j0)).asinh()
    };
    let u_n0 = p::ocp_negative(neg.initial_concentration / neg.max_concentration);
    let u_p0 = p::ocp_positive(pos.initial_concentration / pos.max_concentration);
    let phi_e0 = -u_n0 - eta(neg, j_n);
    for k in 0..3 * n {
        u[k] = c0;
        u[model.phi_e() + k] = phi_e0;
    }
    for q in 0..n {
        u[model.phi_p() + q] = phi_e0 + u_p0 + eta(pos, j_p);
        u[model.j_n() + q] = j_n;
        u[model.j_p() + q] = j_p;
    }
    u[model.temp()] = t_amb;
    let mut c_old: Vec<f64> = u.as_slice()[..3 * n].to_vec();
    let surfaces: Vec<f64> = particles.iter().map(|p| p.surface()).collect();
    let zeros = vec![0.0; 2 * n];
    let mut lu = None;
    let init = StepData {
        c_old: &c_old,
        t_old: t_amb,
        dt: None,
        s0: &surfaces,
        beta: &zeros,
    };
    if model.solve_step(&mut u, &init, &mut lu, &scales).is_none() {
        return Err(Error::stage(
            "cell",
            "native DFN: no consistent initial state (check the initial concentrations)",
        ));
    }
    lu = None;

    let physical = |u: &DVector<f64>, surf: &[f64]| {
        u.as_slice()[..3 * n].iter().all(|&c| c > -C_NEGATIVE)
            && surf.iter().enumerate().all(|(q, &cs)| {
                let cmax = if q < n {
                    neg.max_concentration
                } else {
                    pos.max_concentration
                };
                cs > 0.0 && cs < cmax
            })
    };
    let mut time = vec![0.0];
    let mut volt = vec![model.voltage(u.as_slice())];
    let mut temp = vec![t_amb];
    let mut termination = "time limit".to_string();
    let mut note = None;
    // Step control. The normal step is dt; a step whose Newton iterations do
    // not converge, that leaves the physical range or that crosses the
    // cut-off is rejected and retried from the same state with half the step
    // (the Jacobian refreshed, since it depends on the step), down to
    // dt / 2^MAX_HALVINGS; after GROW_AFTER accepted steps the step doubles
    // again, up to dt. Where everything converges and stays above the cut-off
    // the steps are exactly the fixed dt, so only the end of a discharge is
    // resolved more finely.
    let dt_min = dt / f64::from(1u32 << MAX_HALVINGS);
    let mut h = dt;
    let mut h_now = dt;
    let mut accepted_since = 0usize;
    let mut t = 0.0;
    let mut step = 0usize;
    while t < t_end - 1e-9 {
        let h_try = h.min(t_end - t);
        if h_try != h_now {
            for part in &mut particles {
                part.set_step(h_try);
            }
            beta = particles.iter().map(|p| p.surface_per_flux()).collect();
            lu = None;
            h_now = h_try;
        }
        let s0: Vec<f64> = particles
            .iter()
            .map(|p| p.surface_after_step(0.0))
            .collect();
        let t_old = u[model.temp()];
        let st = StepData {
            c_old: &c_old,
            t_old,
            dt: Some(h_try),
            s0: &s0,
            beta: &beta,
        };
        let mut next = u.clone();
        let converged = model.solve_step(&mut next, &st, &mut lu, &scales).is_some();
        let t_now = t + h_try;
        let surf: Vec<f64> = (0..2 * n)
            .map(|q| {
                let j = next[if q < n {
                    model.j_n() + q
                } else {
                    model.j_p() + q - n
                }];
                s0[q] + beta[q] * j
            })
            .collect();
        let ok = converged && physical(&next, &surf);
        let v_new = model.voltage(next.as_slice());
        let crossed = ok && v_new <= params.lower_cutoff_v;
        if (!ok || crossed) && h_try > 1.5 * dt_min {
            h = 0.5 * h_try;
            accepted_since = 0;
            continue;
        }
        if !ok || crossed {
            // The smallest step crosses the cut-off: interpolate linearly
            // inside it. A smallest step that does not converge or leaves the
            // physical range ends the discharge where the last good step was.
            let (v0, t0, tk0) = (
                *volt.last().unwrap(),
                *time.last().unwrap(),
                *temp.last().unwrap(),
            );
            if ok && v0 > v_new {
                let frac = ((v0 - params.lower_cutoff_v) / (v0 - v_new)).clamp(0.0, 1.0);
                if frac > 0.0 {
                    time.push(t0 + frac * (t_now - t0));
                    volt.push(params.lower_cutoff_v);
                    temp.push(tk0 + frac * (next[model.temp()] - tk0));
                }
                termination = "voltage cut-off".to_string();
            } else if !converged {
                // Far above the cut-off a failure is a solver failure, not the
                // end of the discharge.
                if v0 > params.lower_cutoff_v + 0.5 {
                    return Err(Error::stage(
                        "cell",
                        format!("native DFN: Newton's method did not converge at t = {t_now} s (V = {v0:.3} V) even with a step of {dt_min:.2e} s"),
                    ));
                }
                termination = "voltage cut-off".to_string();
                note = Some(format!(
                    "the DFN's Newton iterations stopped converging at t = {t0:.1} s, V = {v0:.3} V \
                     (the voltage collapsing towards the cut-off), even with a step of {dt_min:.2e} s: \
                     the discharge ends there"
                ));
            } else {
                termination = if next.as_slice()[..3 * n].iter().any(|&c| c <= -C_NEGATIVE) {
                    "electrolyte depleted".to_string()
                } else {
                    "voltage cut-off".to_string()
                };
            }
            break;
        }
        for (q, part) in particles.iter_mut().enumerate() {
            let j = next[if q < n {
                model.j_n() + q
            } else {
                model.j_p() + q - n
            }];
            part.step(j);
        }
        u = next;
        c_old.copy_from_slice(&u.as_slice()[..3 * n]);
        t = t_now;
        step += 1;
        time.push(t_now);
        volt.push(v_new);
        temp.push(u[model.temp()]);
        if h < dt {
            accepted_since += 1;
            if accepted_since >= GROW_AFTER {
                h = (2.0 * h).min(dt);
                accepted_since = 0;
            }
        }
    }
    let mut d = super::finish(
        current,
        time,
        volt,
        temp,
        termination,
        step,
        s.output_points,
    );
    d.note = note;
    Ok(d)
}
