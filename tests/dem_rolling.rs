//! Native rolling resistance near rest: a 10 µm sphere resting on the bottom plate under
//! a load (gravity raised so that m·g = 10 mN, the contact force of a bed under ~1 GPa),
//! in the engine (`System`), seed contacts and `liggghts_compat`, at the rule's time step.
//!
//! 1. Rest stays rest: started at the static overlap at rest, it stays at rest exactly.
//! 2. A tiny spin (ωR = 1e-8 m/s, rolling without slip) does not grow: the largest |ωR|
//!    over 20 000 steps stays at the perturbation, and the RMS over the second half is far
//!    below the default plate speed. A constant directional torque (the seed's literal
//!    η = −μ_r |f_hys| s ω̂, the engine's rolling model before the spring) would kick ωR by
//!    μ_r F R² Δt / I every step, reversing ω each time: the test prints that kick and
//!    requires the largest |ωR| to stay below a hundredth of it.

use calsim::dem::bodies::Template;
use calsim::dem::system::System;
use calsim::dem::{self, DemParams};

const R: f64 = 5e-6;
const LOAD_N: f64 = 0.01;

/// (max |ωR|, RMS |ωR| over the second half, final horizontal displacement) of the
/// sphere started at rest at the static overlap with spin `omega_y` (rolling without slip).
fn run(compat: bool, omega_y: f64) -> (f64, f64, f64, f64) {
    let mut p = DemParams {
        liggghts_compat: compat,
        ..DemParams::default()
    };
    p.bonds.enabled = false;
    let mass = p.effective_density_kg_m3() * 4.0 / 3.0 * std::f64::consts::PI * R.powi(3);
    let dt = dem::timestep::choose(&p, R, mass, false);
    let mut sys = System::new(&p, dt, 1.0);
    sys.gravity = LOAD_N / mass;
    // Static overlap of the loading branch: k1 δ^1.5 = m g (k1 = 4/3 E* √R on a plate).
    let k1 = sys.plates.bottom_material.k1(R);
    let delta = (LOAD_N / k1).powf(2.0 / 3.0);
    let x0 = [25e-6, 25e-6, R - delta];
    sys.add_body(
        &Template::sphere(2.0 * R),
        x0,
        [1.0, 0.0, 0.0, 0.0],
        [omega_y * R, 0.0, 0.0],
        [0.0, omega_y, 0.0],
    );
    let steps = 20_000;
    let (mut max, mut sum2, mut n) = (0.0f64, 0.0, 0);
    for s in 0..steps {
        sys.step();
        let w = sys.bodies.omega[0];
        let wr = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt() * R;
        max = max.max(wr);
        if s >= steps / 2 {
            sum2 += wr * wr;
            n += 1;
        }
    }
    let x = sys.bodies.pos[0];
    let drift = ((x[0] - x0[0]).powi(2) + (x[1] - x0[1]).powi(2)).sqrt();
    // The constant torque's kick on ωR per step: μ_r F R · Δt / (0.4 m R²) · R.
    let mu_r = p.bottom_plate_interaction.rolling_friction;
    let kick = mu_r * LOAD_N * R * dt / (0.4 * mass * R * R) * R;
    (max, (sum2 / n as f64).sqrt(), drift, kick)
}

#[test]
fn a_loaded_sphere_at_rest_stays_at_rest_and_a_small_spin_does_not_chatter() {
    let p = DemParams::default();
    let plate_speed = p.plate_speed_m_s * p.speed_scale;
    for compat in [false, true] {
        let (max, _, drift, _) = run(compat, 0.0);
        eprintln!("compat {compat}, at rest: max |wR| {max:e} m/s, drift {drift:e} m");
        assert_eq!((max, drift), (0.0, 0.0), "rest must stay rest");
        let w0r = 1e-8;
        let (max, rms, drift, kick) = run(compat, w0r / R);
        eprintln!(
            "compat {compat}, spun at wR = {w0r:e} m/s: max |wR| {max:.3e}, RMS (2nd half) {rms:.3e} m/s \
             (plate speed {plate_speed} m/s), horizontal drift {drift:.3e} m; a constant torque \
             would kick wR by {kick:.3e} m/s per step"
        );
        assert!(max <= 1.01 * w0r, "|wR| grew to {max:e} m/s from {w0r:e}");
        assert!(
            max < 1e-2 * kick,
            "max |wR| {max:e} against the constant torque's {kick:e}"
        );
        assert!(rms < 1e-6 * plate_speed, "RMS |wR| {rms:e} m/s");
        assert!(drift < 1e-12, "the sphere rolled away: {drift:e} m");
    }
}
