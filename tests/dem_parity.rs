//! Parity of the native contact units with LIGGGHTS 3.8 (issue 4, item 6a).
//!
//! Two 10 µm NMC spheres, sphere 2 driven into sphere 1 at 0.01 m/s and pulled back
//! (the LIGGGHTS engine's golden deck, `deck::write_golden`). For every dumped frame
//! the native `EepaNormal` in `liggghts_compat` mode is evaluated on the same overlap
//! and approach rate, in order (so its history follows the same path), and must give
//! LIGGGHTS' force within 1e-6 of the peak force. Needs `liggghts` (skips with a
//! printed reason, fails under CALSIM_REQUIRE_EXTERNAL=1).

use calsim::dem::contact::{
    ContactKinematics, ContactModel, EepaNormal, PairForces, PairHistory, PairMaterial,
};
use calsim::dem::params::{ContactParams, Material};
use calsim::engine::liggghts::deck::{self, GoldenParams};
use calsim::engine::liggghts::{AdhesionModel, LiggghtsParams};
use calsim::engine::runner::{self, ExternalCommand};
use calsim::engine::tools;
use calsim::io::liggghts_dump::read_dump;

/// Worst |native − LIGGGHTS| / peak over the curve, and the number of contact frames.
fn parity(name: &str, p: &LiggghtsParams, kadh_ratio: f64) -> Option<(f64, usize, f64)> {
    let exe = tools::require_or_skip("liggghts", name)?;
    let dir = tempfile::tempdir().unwrap();
    let d = 10e-6;
    let g = GoldenParams {
        diameter_1_m: d,
        diameter_2_m: d,
        gap_m: 1e-9,
        speed_m_s: 0.01,
        load_steps: 41_000,
        unload_steps: 45_000,
        dump_every: 50,
    };
    deck::write_golden(p, &g, dir.path()).unwrap();
    let cmd = ExternalCommand::new(exe, dir.path(), dir.path().join("log.txt"))
        .args(["-in", "in.golden"]);
    runner::run(&cmd, &mut |_| {}).unwrap();
    let frames = read_dump(&dir.path().join("golden.dump")).unwrap();

    let mp = &p.particle;
    let mat = Material {
        density_kg_m3: mp.density_kg_m3,
        youngs_modulus_pa: mp.youngs_modulus_pa,
        poisson_ratio: mp.poisson_ratio,
    };
    let c = ContactParams {
        restitution: mp.restitution,
        friction: mp.friction,
        rolling_friction: mp.rolling_friction,
        exponent: p.eepa.overlap_exponent,
        adhesion_exponent: p.eepa.adhesion_exponent,
        plasticity_ratio: p.eepa.plasticity_ratio,
        f0_n: p.eepa.pull_off_force_n,
        adhesion_stiffness_ratio: kadh_ratio,
        ..ContactParams::default()
    };
    let m = PairMaterial::new(&mat, &mat, &c, true);
    let mass = mp.density_kg_m3 * std::f64::consts::PI / 6.0 * d * d * d;
    let mut h = PairHistory::default();
    let (mut worst, mut peak, mut n) = (0.0f64, 0.0f64, 0usize);
    let mut rows = Vec::new();
    for f in &frames {
        let (id, x, vx, fx, r) = (
            f.column("id").unwrap(),
            f.column("x").unwrap(),
            f.column("vx").unwrap(),
            f.column("fx").unwrap(),
            f.column("radius").unwrap(),
        );
        let (a, b) = if f.get(0, id) == 1.0 { (0, 1) } else { (1, 0) };
        let overlap = f.get(a, r) + f.get(b, r) - (f.get(b, x) - f.get(a, x)).abs();
        if overlap <= 0.0 {
            h = PairHistory::default();
            continue;
        }
        // i = sphere 2 (+x side), j = sphere 1: n = +x, v_rel·n = v2 − v1.
        let k = ContactKinematics {
            overlap,
            normal: [1.0, 0.0, 0.0],
            r_eff: 0.25 * d,
            m_eff: 0.5 * mass,
            lever_i: 0.5 * d - 0.5 * overlap,
            lever_j: 0.5 * d - 0.5 * overlap,
            v_rel: [f.get(b, vx) - f.get(a, vx), 0.0, 0.0],
            omega_rel: [0.0; 3],
            dt: p.timestep_s,
        };
        let mut out = PairForces::default();
        EepaNormal.apply(&m, &k, &mut h, &mut out);
        let lig = f.get(b, fx);
        peak = peak.max(lig.abs());
        rows.push((overlap, lig, out.normal_force));
        n += 1;
    }
    for (overlap, lig, nat) in rows {
        let dev = (lig - nat).abs() / peak;
        assert!(
            dev < 1e-6,
            "overlap {overlap:e}: LIGGGHTS {lig:e} N, native {nat:e} N (dev {dev:e} of peak)"
        );
        worst = worst.max(dev);
    }
    Some((worst, n, peak))
}

#[test]
fn native_compat_matches_liggghts_constant_adhesive_stiffness() {
    let mut p = LiggghtsParams::defaults();
    p.eepa.plasticity_ratio = 0.4;
    p.eepa.pull_off_force_n = -2e-6;
    p.eepa.adhesion = AdhesionModel::ConstantStiffness { ratio: 0.3 };
    let Some((worst, n, peak)) = parity(
        "native_compat_matches_liggghts_constant_adhesive_stiffness",
        &p,
        0.3,
    ) else {
        return;
    };
    eprintln!("fixKc on: {n} frames, peak {peak:e} N, worst deviation {worst:e} of peak");
    assert!(n > 100);
}

#[test]
fn native_compat_matches_liggghts_without_adhesion() {
    let mut p = LiggghtsParams::defaults();
    p.eepa.plasticity_ratio = 0.4;
    p.eepa.pull_off_force_n = 0.0;
    p.eepa.surface_energy_j_m2 = 0.0;
    p.eepa.adhesion = AdhesionModel::SurfaceEnergy;
    let Some((worst, n, peak)) = parity("native_compat_matches_liggghts_without_adhesion", &p, 0.0)
    else {
        return;
    };
    eprintln!(
        "fixKc off, k_adh = 0: {n} frames, peak {peak:e} N, worst deviation {worst:e} of peak"
    );
    assert!(n > 100);
}

/// Item 6b: the same settled sphere bed calendered by both engines under the same
/// model (`workflow::crossval::like_for_like_case`: bonds off — LIGGGHTS-PUBLIC has
/// none —, `liggghts_compat` contacts, LIGGGHTS' time step): porosity between the
/// plates within 0.01 at every degree, top pressure at 30 % within 10 % (both the
/// mean over the last 1 % strain, `dem::pressure::degree_pressure`).
///
/// The bed is the `sphere-10um` preset (137 spheres, 50 µm box), settled natively.
/// A bed of 30 spheres is too small for this check: its pressure at a degree depends
/// on round-off (a 1e-16 change of the time step moves it by up to ±15 % at 30 %,
/// docs/dem.md), so two engines cannot agree on it closer than the engine agrees with
/// itself. At 137 spheres that spread is ±1 % at 30 %. The plate moves at 2 m/s
/// (speed_scale 200) to keep LIGGGHTS' 9e-11 s steps affordable: like for like,
/// not quasi-static.
#[test]
fn same_settled_bed_calendered_by_both_engines() {
    let Some(_) = tools::require_or_skip("liggghts", "same_settled_bed_calendered_by_both_engines")
    else {
        return;
    };
    let mut case = calsim::case::presets::preset_case("sphere-10um").unwrap();
    // Settle with the case's own model (fast seed contacts); only the bed is kept.
    let mut settle = calsim::dem::DemParams::from_case(&case);
    settle.degrees_pct = vec![0.0];
    let settled = calsim::dem::run(&settle, &mut |_| {})
        .unwrap()
        .packings
        .remove(0);
    case.dem.speed_scale = 200.0;
    // LIGGGHTS records the plate force every `output_every` steps: ~15 samples per 1 % strain.
    case.dem.output_every = 200;
    let case = calsim::workflow::crossval::like_for_like_case(&case).unwrap();
    let native = calsim::dem::DemParams::from_case(&case);
    let nat = calsim::dem::calender_from(&native, &settled, &mut |_| {}).unwrap();
    let lp = LiggghtsParams::from_case(&case).unwrap();
    assert_eq!(
        Some(lp.timestep_s),
        native.timestep_s,
        "one time step for both"
    );
    let dir = tempfile::tempdir().unwrap();
    let lig = calsim::engine::liggghts::calender_from(
        &lp,
        &settled,
        &dir.path().join("liggghts"),
        dir.path(),
        &mut |_, _| {},
    )
    .unwrap();
    let porosity = |pk: &calsim::model::Packing| {
        let vs: f64 = pk
            .spheres
            .iter()
            .map(|s| 4.0 / 3.0 * std::f64::consts::PI * s.radius_m.powi(3))
            .sum();
        1.0 - vs / (pk.box_m[0] * pk.box_m[1] * pk.bed_height_m())
    };
    assert_eq!(nat.packings.len(), 4);
    assert_eq!(nat.packings.len(), lig.packings.len());
    for (a, b) in nat.packings.iter().zip(&lig.packings) {
        let (pa, pb) = (porosity(a), porosity(b));
        eprintln!(
            "degree {}: porosity native {pa:.4} liggghts {pb:.4}; pressure {:.4e} / {:.4e} Pa",
            a.degree_pct, a.top_pressure_pa, b.top_pressure_pa
        );
        assert_eq!(a.degree_pct, b.degree_pct);
        assert!((pa - pb).abs() < 0.01, "degree {}", a.degree_pct);
    }
    // The packings' pressure is the shared window mean; recompute it from both histories.
    let pn = calsim::dem::pressure::degree_pressure(
        nat.pressure_history
            .iter()
            .map(|s| (s.strain, s.top_pressure_pa)),
        30.0,
    )
    .unwrap();
    let pl = calsim::dem::pressure::degree_pressure(
        lig.pressure_history.iter().map(|s| (s.1, s.4)),
        30.0,
    )
    .unwrap();
    assert_eq!(pn, nat.packings[3].top_pressure_pa);
    assert_eq!(pl, lig.packings[3].top_pressure_pa);
    eprintln!(
        "pressure at 30 %: native {pn:.4e} Pa, liggghts {pl:.4e} Pa, ratio {:.4}",
        pn / pl
    );
    // A bed that carries no load would pass a ratio test trivially.
    assert!(
        pl > 1e8,
        "LIGGGHTS pressure {pl} Pa: the bed carries no load"
    );
    assert!((pn / pl - 1.0).abs() < 0.10, "native {pn} vs LIGGGHTS {pl}");
}
