//! Native DEM engine: conservation, determinism, bonds, clumps, calendering snapshots.

use calsim::dem::bodies::Template;
use calsim::dem::params::Shape;
use calsim::dem::system::System;
use calsim::dem::vec3::{cross, dot, norm, qnormalize, rotate, rotate_inv};
use calsim::dem::{self, DemParams};
use calsim::model::ClumpLayout;

fn small_params() -> DemParams {
    let mut p = DemParams::default();
    p.particles.count = 16;
    p.box_side_m = 30e-6;
    p.degrees_pct = vec![0.0, 10.0, 20.0];
    p.speed_scale = 20.0;
    p
}

/// Elastic Hertz spheres (λ_p = 0, e = 1, no friction, no gravity) bouncing between
/// the plates in the periodic box: kinetic + contact energy drifts by < 1e-6 over 1e5 steps.
#[test]
fn energy_is_conserved_without_damping() {
    let mut p = DemParams::default();
    p.contact.plasticity_ratio = 0.0;
    p.contact.restitution = 1.0;
    p.contact.friction = 0.0;
    p.contact.rolling_friction = 0.0;
    let elastic = calsim::dem::params::Interaction {
        restitution: 1.0,
        friction: 0.0,
        rolling_friction: 0.0,
    };
    p.top_plate_interaction = elastic;
    p.bottom_plate_interaction = elastic;
    p.bonds.enabled = false;
    p.gravity_m_s2 = 0.0;
    p.box_side_m = 30e-6;
    let r = 5e-6;
    // A tenth of the default step: the Hertz force's δ^½ stiffness at contact onset
    // gives Verlet an O(Δt^2.5) energy error per collision (measured: 1.5e-4, 2.3e-6,
    // 3.5e-7 per two collisions at 1 m/s for 1, ½, ¼ of the default step).
    let dt = 0.1 * dem::timestep::choose(&p, r, 1.0, false);
    let mut sys = System::new(&p, dt, 26e-6);
    sys.gravity = 0.0;
    sys.set_skin(0.5e-6);
    let t = Template::sphere(2.0 * r);
    // Non-overlapping starts: a 2 × 2 column grid 15 µm apart plus one in the middle.
    let starts = [
        ([7.5e-6, 7.5e-6, 6e-6], [0.35, 0.1, -0.2]),
        ([22.5e-6, 7.5e-6, 19e-6], [-0.25, 0.15, 0.3]),
        ([7.5e-6, 22.5e-6, 19e-6], [0.1, -0.3, 0.25]),
        ([22.5e-6, 22.5e-6, 6e-6], [-0.15, -0.2, -0.35]),
        ([15e-6, 15e-6, 13e-6], [0.3, 0.25, 0.05]),
    ];
    for (x, v) in starts {
        sys.add_body(&t, x, [1.0, 0.0, 0.0, 0.0], v, [0.0; 3]);
    }
    sys.step();
    let e0 = sys.kinetic_energy() + sys.elastic_energy();
    let mut worst: f64 = 0.0;
    let mut touching_steps = 0;
    for _ in 0..100_000 {
        sys.step();
        if sys.elastic_energy() > 0.0 {
            touching_steps += 1;
        }
        let e = sys.kinetic_energy() + sys.elastic_energy();
        worst = worst.max((e - e0).abs() / e0);
    }
    let e1 = sys.kinetic_energy() + sys.elastic_energy();
    let drift = (e1 - e0).abs() / e0;
    eprintln!(
        "energy drift {drift:.3e}, worst excursion {worst:.3e}, steps in contact {touching_steps}"
    );
    assert!(touching_steps > 1000, "the spheres must actually collide");
    assert!(drift < 1e-6, "relative energy drift {drift}");
}

/// A free clump (no contacts, no gravity) keeps its angular momentum exactly and its
/// rotational energy to < 1e-6 while its angular velocity precesses.
#[test]
fn free_clump_rotation_preserves_angular_momentum() {
    let mut p = DemParams {
        gravity_m_s2: 0.0,
        ..DemParams::default()
    };
    p.bonds.enabled = false;
    let layout = ClumpLayout::ellipsoid(10e-6, 1.5, 9).unwrap();
    let t = Template::clump(&layout);
    let mut sys = System::new(&p, 2e-6, 1.0);
    sys.gravity = 0.0;
    let q = qnormalize([0.9, 0.2, -0.3, 0.1]);
    sys.add_body(&t, [25e-6, 25e-6, 0.5], q, [0.0; 3], [300.0, -120.0, 80.0]);
    sys.step();
    let l0 = sys.bodies.angmom[0];
    let e0 = sys.kinetic_energy();
    let w0 = sys.bodies.omega[0];
    let mut max_turn: f64 = 0.0;
    for _ in 0..100_000 {
        sys.step();
        let w = sys.bodies.omega[0];
        max_turn = max_turn.max((dot(w, w0) / (norm(w) * norm(w0))).clamp(-1.0, 1.0).acos());
    }
    let l = sys.bodies.angmom[0];
    assert!(norm([l[0] - l0[0], l[1] - l0[1], l[2] - l0[2]]) <= 1e-14 * norm(l0));
    // Energy from the state (L, q) itself: ½ Σ L_b,k² / I_k.
    let lb = rotate_inv(sys.bodies.quat[0], l);
    let i = sys.bodies.inertia[0];
    let e = 0.5 * (lb[0] * lb[0] / i[0] + lb[1] * lb[1] / i[1] + lb[2] * lb[2] / i[2]);
    let drift = (e - e0).abs() / e0;
    eprintln!("rotational energy drift {drift:.3e}, max turn of ω {max_turn:.3}");
    assert!(drift < 1e-6, "{drift}");
    assert!(
        max_turn > 0.1,
        "ω should precess for an asymmetric spin: {max_turn}"
    );
    // The sub-spheres stay rigidly attached: their distances to the centre are the layout's.
    let (s, n) = sys.bodies.atoms[0];
    for a in s..s + n {
        let arm = sys.bodies.aarm[a as usize];
        let off = layout.spheres[(a - s) as usize].offset_m;
        assert!((norm(arm) - norm(off)).abs() < 1e-15);
        let back = rotate(sys.bodies.quat[0], off);
        assert!(norm(cross(back, arm)) < 1e-20);
    }
}

/// Two bonded spheres flying apart: the bond breaks when its normal stress reaches
/// σ_n,st, i.e. at |F| = σ_n,st·A (to one step's force increment).
#[test]
fn bond_breaks_at_the_analytic_force() {
    let p = DemParams {
        gravity_m_s2: 0.0,
        ..DemParams::default()
    };
    let r = 5e-6;
    let mut sys = System::new(&p, 1e-10, 1.0);
    sys.gravity = 0.0;
    sys.set_skin(0.5e-6);
    let t = Template::sphere(2.0 * r);
    let v = 25.0;
    sys.add_body(
        &t,
        [10e-6, 20e-6, 0.5],
        [1.0, 0.0, 0.0, 0.0],
        [-v, 0.0, 0.0],
        [0.0; 3],
    );
    sys.add_body(
        &t,
        [20.2e-6, 20e-6, 0.5],
        [1.0, 0.0, 0.0, 0.0],
        [v, 0.0, 0.0],
        [0.0; 3],
    );
    let rb = 0.5 * r;
    sys.bonds.add(2, 0, 1, rb);
    let area = std::f64::consts::PI * rb * rb;
    let f_break = 1e8 * area;
    let mut last = 0.0;
    let mut steps = 0;
    while sys.bonds.broken() == 0 {
        last = sys.bonds.state[0].normal_force.abs();
        sys.step();
        steps += 1;
        assert!(steps < 100_000, "bond never broke; force {last}");
    }
    let increment = 1e14 * area * 2.0 * v * 1e-10;
    eprintln!("bond broke after {steps} steps at |F| {last:.6e} N; analytic {f_break:.6e} N");
    assert!(
        last <= f_break && f_break - last <= 1.01 * increment,
        "{last} vs {f_break}"
    );
    // After breaking the spheres fly apart freely.
    let v_after = sys.bodies.vel[1][0];
    for _ in 0..100 {
        sys.step();
    }
    assert_eq!(sys.bodies.vel[1][0], v_after);
}

/// Bit-identical packings with 1 and 2 threads (the parallel loops on for every size).
#[test]
fn packings_are_identical_for_one_and_two_threads() {
    let mut p = small_params();
    p.parallel_min_atoms = 0;
    p.degrees_pct = vec![0.0, 10.0];
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| dem::run(&p, &mut |_| {}).unwrap())
    };
    let a = run(1);
    let b = run(2);
    assert_eq!(a.packings.len(), 2);
    for (x, y) in a.packings.iter().zip(&b.packings) {
        let bits = |pk: &calsim::model::Packing| -> Vec<u64> {
            pk.spheres
                .iter()
                .flat_map(|s| {
                    s.position_m
                        .iter()
                        .chain(&s.velocity_m_s)
                        .map(|v| v.to_bits())
                })
                .chain([pk.top_force_n.to_bits(), pk.top_z_m.to_bits()])
                .collect()
        };
        assert_eq!(bits(x), bits(y));
    }
    assert_eq!(a.info.steps, b.info.steps);
}

/// Settle + calender a small sphere bed: snapshots at exactly the target plate
/// heights, porosity falls with the degree, pressure rises, I reported per snapshot.
#[test]
fn sphere_bed_calenders_to_the_targets() {
    let mut p = small_params();
    p.particles.count = 30;
    let out = dem::run(&p, &mut |_| {}).unwrap();
    let h0 = out.info.bed_height_m;
    assert_eq!(out.packings.len(), 3);
    let mut last_por = 1.0;
    for pk in &out.packings {
        let target = (1.0 - pk.degree_pct / 100.0) * h0;
        assert_eq!(pk.top_z_m, target, "degree {}", pk.degree_pct);
        let vs: f64 = pk
            .spheres
            .iter()
            .map(|s| 4.0 / 3.0 * std::f64::consts::PI * s.radius_m.powi(3))
            .sum();
        let por = 1.0 - vs / (pk.box_m[0] * pk.box_m[1] * pk.bed_height_m());
        assert!(
            por < last_por && por > 0.2,
            "porosity {por} at {}",
            pk.degree_pct
        );
        last_por = por;
        for s in &pk.spheres {
            assert!(
                s.position_m[2] > -0.1 * s.radius_m
                    && s.position_m[2] < pk.top_z_m + 0.1 * s.radius_m
            );
            assert!(s.position_m[0] >= 0.0 && s.position_m[0] < pk.box_m[0]);
        }
    }
    // The instantaneous plate force of a 16-sphere bed is noisy; its mean over the
    // last fifth of the travel is positive.
    let h = &out.pressure_history;
    let tail = &h[h.len() * 4 / 5..];
    let mean = tail.iter().map(|s| s.top_pressure_pa).sum::<f64>() / tail.len() as f64;
    assert!(mean > 0.0, "mean top pressure {mean}");
    assert_eq!(out.info.inertial_number.len(), 3);
    assert!(out.info.inertial_number[0].is_none());
    assert!(out.info.inertial_number[2].unwrap() > 0.0);
    assert!(out.info.bonds_formed > 0);
    assert!(!out.pressure_history.is_empty());
    // The settled bed calendered again from its degree-0 packing follows the same targets.
    let again = dem::calender_from(&p, &out.packings[0], &mut |_| {}).unwrap();
    assert_eq!(again.packings.len(), 3);
    assert!((again.info.bed_height_m - h0).abs() < 1e-12);
}

/// Nine-sphere ellipsoids settle and calender; bodies are reported with their orientation.
#[test]
fn ellipsoid_clumps_settle_and_calender() {
    let mut p = small_params();
    p.particles.count = 8;
    p.particles.shape = Shape::Ellipsoid {
        aspect_ratio: 1.5,
        spheres: 9,
    };
    p.box_side_m = 36e-6;
    p.degrees_pct = vec![0.0, 10.0];
    let out = dem::run(&p, &mut |_| {}).unwrap();
    let pk = &out.packings[1];
    assert_eq!(pk.bodies.len(), 8);
    assert_eq!(pk.spheres.len(), 72);
    assert!(pk.spheres.iter().all(|s| s.body.is_some()));
    let inc = pk.mean_inclination_deg().unwrap();
    assert!((0.0..=90.0).contains(&inc));
    assert!(out.info.clump_volume_error.unwrap().abs() < 1e-6);
    for b in &pk.bodies {
        assert!(b.centre_m.iter().all(|x| x.is_finite()));
    }
}
