//! Energy of a closed bed of frictionless elastic clumps at the sphere time-step rule.
//!
//! Eight 9-sphere ellipsoids (10 µm, aspect 1.5) with random velocities and spins between
//! the two plates of a periodic box; e = 1, λ_p = 0, μ = μ_r = 0, no bonds, no gravity: the
//! kinetic + contact energy is conserved by the equations. Run at the step the sphere rule
//! gives for the sub-spheres (`timestep::choose` without the clump factor) and at a
//! quarter of it, over the same simulated time. The energy must stay bounded: its largest excursion stays at the level
//! of the Hertz onset error (1.5e-4 per two collisions at the rule's step for spheres,
//! docs/dem.md), and it shrinks with the step. `CALSIM_CLUMP_ENERGY_STEPS` overrides the
//! number of steps (study).

use calsim::dem::bodies::Template;
use calsim::dem::params::Interaction;
use calsim::dem::system::System;
use calsim::dem::vec3::qnormalize;
use calsim::dem::{self, DemParams};
use calsim::model::ClumpLayout;

/// (largest |E − E0|/E0, final (E − E0)/E0, steps in contact) at `factor` × the sphere rule.
fn run(factor: f64, steps: usize, restitution: f64) -> (f64, f64, usize) {
    let mut p = DemParams::default();
    p.contact.plasticity_ratio = 0.0;
    p.contact.restitution = restitution;
    p.contact.friction = 0.0;
    p.contact.rolling_friction = 0.0;
    let plate = Interaction {
        restitution,
        friction: 0.0,
        rolling_friction: 0.0,
    };
    p.top_plate_interaction = plate;
    p.bottom_plate_interaction = plate;
    p.bonds.enabled = false;
    p.gravity_m_s2 = 0.0;
    p.box_side_m = 40e-6;
    let layout = ClumpLayout::ellipsoid(10e-6, 1.5, 9).unwrap();
    let r_min = layout.min_radius_m();
    let dt = factor * dem::timestep::choose(&p, r_min, 1.0, false);
    let mut sys = System::new(&p, dt, 40e-6);
    sys.gravity = 0.0;
    sys.set_skin(0.3 * r_min);
    let t = Template::clump(&layout);
    // Two layers of four, 20 µm apart in x, y (bounding length 15 µm: no overlaps).
    let mut k = 0u32;
    for (z, dz) in [(11e-6, 1.0), (29e-6, -1.0)] {
        for (x, y) in [
            (10e-6, 10e-6),
            (30e-6, 10e-6),
            (10e-6, 30e-6),
            (30e-6, 30e-6),
        ] {
            k += 1;
            let f = k as f64;
            let q = qnormalize([1.0, 0.3 * f.sin(), 0.2 * f.cos(), 0.1 * f]);
            let v = [0.4 * (1.3 * f).sin(), 0.4 * (0.7 * f).cos(), 0.6 * dz];
            let w = [2e4 * (0.9 * f).cos(), 3e4 * (1.7 * f).sin(), 1e4 * f.cos()];
            sys.add_body(&t, [x, y, z], q, v, w);
        }
    }
    sys.step();
    let e0 = sys.kinetic_energy() + sys.elastic_energy();
    let (mut worst, mut touching) = (0.0f64, 0);
    for _ in 0..steps {
        sys.step();
        let el = sys.elastic_energy();
        if el > 0.0 {
            touching += 1;
        }
        let e = sys.kinetic_energy() + el;
        worst = worst.max((e - e0).abs() / e0);
    }
    let e1 = sys.kinetic_energy() + sys.elastic_energy();
    (worst, (e1 - e0) / e0, touching)
}

#[test]
fn frictionless_elastic_clumps_keep_their_energy_at_the_sphere_rule() {
    let steps = std::env::var("CALSIM_CLUMP_ENERGY_STEPS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(60_000usize);
    let mut worst = Vec::new();
    for factor in [1.0, 0.25] {
        // The same simulated time at both steps.
        let n = (steps as f64 / factor) as usize;
        let (w, last, touching) = run(factor, n, 1.0);
        eprintln!(
            "factor {factor}: {n} steps, in contact {touching}: largest |dE|/E0 {w:.3e}, final dE/E0 {last:+.3e}"
        );
        assert!(touching > 1000, "the clumps must collide: {touching}");
        worst.push(w);
    }
    assert!(
        worst[0] < 1e-2,
        "energy not bounded at the sphere rule: {:e}",
        worst[0]
    );
    assert!(
        worst[1] < worst[0],
        "the error must shrink with the step: {worst:?}"
    );
}
