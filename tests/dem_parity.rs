//! Parity of the native contact units with LIGGGHTS 3.8 (docs/dem.md, parity 6a).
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
        .args(["-in", "in.golden"])
        .envs(tools::liggghts_env());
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

/// The 6c case: the `ellipsoid-12um` preset (55 9-sphere ellipsoids, short axis 12 µm,
/// aspect 1.5, 50 µm box, about four particles across) under the like-for-like model,
/// plate at 2 m/s (speed_scale 200, as 6b), the plate force recorded every 200 steps.
/// `seed` is the case's insertion seed (`case.seed`, which `LiggghtsParams::from_case`
/// turns into LIGGGHTS' insertion primes); `None` keeps the preset's (1): the CI bed.
fn ellipsoid_case(seed: Option<u64>) -> calsim::case::Case {
    let mut case = calsim::case::presets::preset_case("ellipsoid-12um").unwrap();
    if let Some(s) = seed {
        case.seed = s;
    }
    case.dem.speed_scale = 200.0;
    case.dem.output_every = 200;
    calsim::workflow::crossval::like_for_like_case(&case).unwrap()
}

/// Volume of one clump of [`ellipsoid_case`] (the `ellipsoid-12um` layout: short axis
/// 12 µm, aspect 1.5, 9 spheres), for the bed porosity.
fn ellipsoid_clump_volume_m3() -> f64 {
    calsim::model::ClumpLayout::ellipsoid(12e-6, 1.5, 9)
        .unwrap()
        .clump_volume_m3
}

/// LIGGGHTS parameters of [`ellipsoid_case`] with test-speed settling: a fast fall
/// from a dense column (as tests/liggghts_bed.rs), settling capped.
fn ellipsoid_liggghts(case: &calsim::case::Case) -> LiggghtsParams {
    let mut lp = LiggghtsParams::from_case(case).unwrap();
    lp.settle_gravity_m_s2 = 4e6;
    lp.insertion_solid_fraction = 0.3;
    lp.insertion_speed_m_s = 3.0;
    // Settles by the kinetic-energy criterion after 480 001 steps (cap not reached).
    lp.max_settle_steps = 1_200_000;
    lp
}

/// Run LIGGGHTS (settle + calender) on [`ellipsoid_case`] in `root`, or, when
/// `root/liggghts.json` exists (written by an earlier call), read that run back.
fn ellipsoid_liggghts_run(
    lp: &LiggghtsParams,
    root: &std::path::Path,
) -> calsim::engine::liggghts::LiggghtsOutput {
    let cached = root.join("liggghts.json");
    if let Ok(text) = std::fs::read_to_string(&cached) {
        let mut out: calsim::engine::liggghts::LiggghtsOutput =
            serde_json::from_str(&text).unwrap();
        // Re-parse the snapshots with the current dump reader.
        for pk in out.packings.iter_mut() {
            let label = calsim::engine::liggghts::deck::degree_label(pk.degree_pct);
            let dump = root.join(format!("liggghts/post/snap_{label}.dump"));
            let p = calsim::engine::liggghts::output::packing_from_dump(
                lp,
                &dump,
                pk.degree_pct,
                pk.top_z_m,
                pk.top_force_n,
            )
            .unwrap();
            *pk = calsim::model::Packing {
                top_pressure_pa: pk.top_pressure_pa,
                ..p
            };
        }
        return out;
    }
    let t0 = std::time::Instant::now();
    let out = calsim::engine::liggghts::run(lp, &root.join("liggghts"), root, &mut |_, _| {})
        .unwrap_or_else(|e| panic!("{e}"));
    eprintln!(
        "LIGGGHTS: {} steps in {:.1} s wall, dt {:e} s",
        out.steps,
        t0.elapsed().as_secs_f64(),
        lp.timestep_s
    );
    for n in &out.notes {
        eprintln!("  note: {n}");
    }
    std::fs::write(&cached, serde_json::to_string(&out).unwrap()).unwrap();
    out
}

/// Solid volume over the box cross-section times the plate gap (1 − V/(A·h)).
fn bed_porosity(pk: &calsim::model::Packing, body_volume_m3: f64) -> f64 {
    let vs: f64 = pk.bodies.len() as f64 * body_volume_m3
        + pk.spheres
            .iter()
            .filter(|s| s.body.is_none())
            .map(|s| 4.0 / 3.0 * std::f64::consts::PI * s.radius_m.powi(3))
            .sum::<f64>();
    1.0 - vs / (pk.box_m[0] * pk.box_m[1] * pk.bed_height_m())
}

/// Translational and rotational kinetic energy of a packing's clumps (density and
/// layout of `case`): how much motion the degree-0 snapshot carries.
fn kinetic_energies(pk: &calsim::model::Packing, case: &calsim::case::Case) -> (f64, f64) {
    let p = &case.particles;
    let d = calsim::dem::DemParams::from_case(case).max_diameter_m();
    let layout =
        calsim::model::ClumpLayout::ellipsoid(d, p.aspect_ratio, p.spheres_per_particle).unwrap();
    let rho = case.materials.particle.density_kg_m3 * case.dem.density_scale;
    let m = rho * layout.clump_volume_m3;
    let [i_ax, i_tr, _] = layout.inertia_per_density_m5.map(|i| i * rho);
    let (mut t, mut r) = (0.0, 0.0);
    for b in &pk.bodies {
        let v = b.velocity_m_s;
        let w = b.angular_velocity_rad_s;
        let a = b.long_axis();
        let wa = w[0] * a[0] + w[1] * a[1] + w[2] * a[2];
        let w2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
        t += 0.5 * m * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        // ½ ωᵀ I ω for an axisymmetric body: I_tr ω² + (I_ax − I_tr)(ω·a)².
        r += 0.5 * (i_tr * w2 + (i_ax - i_tr) * wa * wa);
    }
    (t, r)
}

/// Exploration of 6c (ignored; `CALSIM_6C_DIR=DIR cargo test --test dem_parity
/// multisphere_study -- --ignored --nocapture`): the native self-spread (time step
/// −2, −1, +1, +2 ulp) and the effect of the start state on the same LIGGGHTS bed.
#[test]
#[ignore]
fn multisphere_study() {
    let Some(_) = tools::require_or_skip("liggghts", "multisphere_study") else {
        return;
    };
    let root = std::path::PathBuf::from(std::env::var_os("CALSIM_6C_DIR").expect("CALSIM_6C_DIR"));
    std::fs::create_dir_all(&root).unwrap();
    let case = ellipsoid_case(None);
    let mut lp = ellipsoid_liggghts(&case);
    if let Ok(g) = std::env::var("CALSIM_6C_GSETTLE") {
        lp.settle_gravity_m_s2 = g.parse().unwrap();
    }
    if let Ok(n) = std::env::var("CALSIM_6C_SETTLE_STEPS") {
        lp.max_settle_steps = n.parse().unwrap();
    }
    let lig = ellipsoid_liggghts_run(&lp, &root);
    let settled = &lig.packings[0];
    let vb = ellipsoid_clump_volume_m3();
    let show = |label: &str, pks: &[calsim::model::Packing]| {
        let row: Vec<String> = pks
            .iter()
            .map(|p| {
                format!(
                    "{}%: eps {:.4} incl {:.2} p {:.4e}",
                    p.degree_pct,
                    bed_porosity(p, vb),
                    p.mean_inclination_deg().unwrap(),
                    p.top_pressure_pa
                )
            })
            .collect();
        eprintln!("{label}: {}", row.join(" | "));
    };
    show("liggghts", &lig.packings);
    let (ke_t, ke_r) = kinetic_energies(settled, &case);
    eprintln!("settled bed: translational KE {ke_t:.4e} J, rotational KE {ke_r:.4e} J");
    let native = calsim::dem::DemParams::from_case(&case);
    let dt = native.timestep_s.unwrap();
    let variants: Vec<String> = std::env::var("CALSIM_6C_VARIANTS")
        .unwrap_or_else(|_| "0,-2,-1,1,2,rest".into())
        .split(',')
        .map(String::from)
        .collect();
    for v in variants {
        let mut p = native.clone();
        let mut bed = settled.clone();
        if v == "rest" {
            for b in &mut bed.bodies {
                b.velocity_m_s = [0.0; 3];
                b.angular_velocity_rad_s = [0.0; 3];
            }
        } else if v == "nospin" {
            for b in &mut bed.bodies {
                b.angular_velocity_rad_s = [0.0; 3];
            }
        } else {
            let u: i64 = v.parse().unwrap();
            p.timestep_s = Some(f64::from_bits(dt.to_bits().wrapping_add_signed(u)));
        }
        let t0 = std::time::Instant::now();
        let out = calsim::dem::calender_from(&p, &bed, &mut |_| {}).unwrap();
        show(
            &format!("native {v} ({:.0} s)", t0.elapsed().as_secs_f64()),
            &out.packings,
        );
    }
}

/// Exploration of 6c (ignored; `CALSIM_6C_DIR=DIR cargo test --test dem_parity
/// multisphere_trace -- --ignored --nocapture`): the top-plate force trace of the
/// native engine step by step against LIGGGHTS' `post/pressure.txt` (of the cached run
/// in DIR, or of `CALSIM_6C_PRESSURE=FILE`, a LIGGGHTS run of the same deck with a
/// variation), up to `CALSIM_6C_MAXDEG` % (default 10), for the native variants
/// `CALSIM_6C_VARIANTS` (time step offsets in ulps, default "0,-1,1"; prefixed `R`, `W`
/// or `P`: see below), snapshots every 10 % as the decks' `run`s. Prints the forces at LIGGGHTS' sample steps early on, the
/// mean force per 0.5 % strain and the degree pressures of both.
#[test]
#[ignore]
fn multisphere_trace() {
    let Some(_) = tools::require_or_skip("liggghts", "multisphere_trace") else {
        return;
    };
    let root = std::path::PathBuf::from(std::env::var_os("CALSIM_6C_DIR").expect("CALSIM_6C_DIR"));
    std::fs::create_dir_all(&root).unwrap();
    let case = ellipsoid_case(None);
    let lp = ellipsoid_liggghts(&case);
    let lig = ellipsoid_liggghts_run(&lp, &root);
    let settled = &lig.packings[0];
    let file = std::env::var_os("CALSIM_6C_PRESSURE")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| root.join("liggghts/post/pressure.txt"));
    let hist = calsim::engine::liggghts::output::read_history(&file).unwrap();
    let max_deg: f64 = std::env::var("CALSIM_6C_MAXDEG")
        .map(|v| v.parse().unwrap())
        .unwrap_or(10.0);
    let native = calsim::dem::DemParams::from_case(&case);
    let dt = native.timestep_s.unwrap();
    let h0 = settled.bed_height_m();
    let variants: Vec<String> = std::env::var("CALSIM_6C_VARIANTS")
        .unwrap_or_else(|_| "0,-1,1".into())
        .split(',')
        .map(String::from)
        .collect();
    // LIGGGHTS rows: (steps since the plate started, force). zplate = z0 − v·n·dt.
    let v_plate = 2.0;
    let top0 = settled.top_z_m;
    let lrows: Vec<(u64, f64)> = hist
        .iter()
        .map(|&(_, z, f)| {
            let n = ((top0 - z) / (v_plate * dt)).round() as u64;
            (n, f)
        })
        .filter(|(n, _)| (*n as f64) * v_plate * dt <= max_deg / 100.0 * h0 * (1.0 + 1e-9))
        .collect();
    let mut traces: Vec<Vec<f64>> = Vec::new();
    for name in &variants {
        // "R…": stepped here, LIGGGHTS' start of a `run` (`System::liggghts_run_start`)
        // at every degree, not only the first; "W…" also drops the plate contacts'
        // histories there, "P…" the particle contacts' too; "H…" only drops the particle
        // contacts' histories there (no other change to the forces).
        let (every_run, ulps) = match name.strip_prefix(['R', 'W', 'P', 'H']) {
            Some(u) => (true, u.parse::<i64>().unwrap()),
            None => (false, name.parse::<i64>().unwrap()),
        };
        let mut p = native.clone();
        p.timestep_s = Some(f64::from_bits(dt.to_bits().wrapping_add_signed(ulps)));
        p.degrees_pct = (0..=(max_deg / 10.0).round() as usize)
            .map(|k| 10.0 * k as f64)
            .collect();
        p.pressure_samples = 100_000_000;
        let t0 = std::time::Instant::now();
        let trace: Vec<f64> = if every_run {
            let (mut sys, _) = calsim::dem::system_from(&p, settled).unwrap();
            let bottom = sys.plates.bottom_z;
            let h = sys.bed_top() - bottom;
            let v = p.effective_plate_speed_m_s();
            sys.gravity = p.gravity_m_s2;
            sys.plates.top_z = bottom + h;
            sys.plates.top_vz = -v;
            sys.invalidate();
            sys.liggghts_run_start();
            let mut out = Vec::new();
            for (i, deg) in p.degrees_pct.iter().skip(1).enumerate() {
                if i > 0 && name.starts_with('H') {
                    for h in sys.neighbours.history.iter_mut() {
                        *h = Default::default();
                    }
                    sys.invalidate();
                    sys.ensure_forces();
                } else if i > 0 {
                    if !name.starts_with('R') {
                        sys.reset_plate_history();
                    }
                    if name.starts_with('P') {
                        // and the particle contacts' histories
                        for h in sys.neighbours.history.iter_mut() {
                            *h = Default::default();
                        }
                        sys.invalidate();
                    }
                    sys.liggghts_run_start();
                }
                let target = bottom + (1.0 - deg / 100.0) * h;
                while sys.plates.top_z > target {
                    sys.plates.top_z = (sys.plates.top_z - v * sys.dt).max(target);
                    sys.step();
                    out.push(sys.top_force);
                }
            }
            out
        } else {
            let out = calsim::dem::calender_from(&p, settled, &mut |_| {}).unwrap();
            out.pressure_history.iter().map(|s| s.top_force_n).collect()
        };
        eprintln!(
            "native {name}: {} samples in {:.0} s",
            trace.len(),
            t0.elapsed().as_secs_f64()
        );
        traces.push(trace);
    }
    let at = |t: &Vec<f64>, n: u64| t.get(n as usize - 1).copied().unwrap_or(f64::NAN);
    eprintln!("step n | LIGGGHTS F (N) | native F per variant");
    for &(n, f) in lrows.iter().take(60) {
        let row: Vec<String> = traces.iter().map(|t| format!("{:.6e}", at(t, n))).collect();
        eprintln!("{n:7} | {f:.6e} | {}", row.join(" "));
    }
    let width = 0.005 * h0 / (v_plate * dt);
    let nwin = (max_deg / 0.5).round() as usize;
    eprintln!("strain window | mean F LIGGGHTS | native per variant | ratios");
    for w in 0..nwin {
        let (lo, hi) = (w as f64 * width, (w + 1) as f64 * width);
        let inw = |n: u64| (n as f64) > lo && (n as f64) <= hi;
        let ls: Vec<f64> = lrows.iter().filter(|r| inw(r.0)).map(|r| r.1).collect();
        let lm = ls.iter().sum::<f64>() / ls.len() as f64;
        let nm: Vec<f64> = traces
            .iter()
            .map(|t| {
                // the native mean at the same steps as LIGGGHTS' samples
                let v: Vec<f64> = lrows
                    .iter()
                    .filter(|r| inw(r.0))
                    .map(|r| at(t, r.0))
                    .collect();
                v.iter().sum::<f64>() / v.len() as f64
            })
            .collect();
        eprintln!(
            "{:.1}-{:.1} % | {lm:.4e} | {} | {}",
            w as f64 * 0.5,
            (w + 1) as f64 * 0.5,
            sci(&nm),
            nm.iter()
                .map(|x| format!("{:.3}", x / lm))
                .collect::<Vec<_>>()
                .join(" ")
        );
    }
    // The degree pressures (window mean, `dem::pressure::degree_pressure`) at LIGGGHTS'
    // sample steps, both engines.
    let area = settled.box_m[0] * settled.box_m[1];
    let strain = |n: u64| n as f64 * v_plate * dt / h0;
    let mut deg = 10.0;
    while deg <= max_deg + 1e-9 {
        let pl = calsim::dem::pressure::degree_pressure(
            lrows.iter().map(|r| (strain(r.0), r.1 / area)),
            deg,
        )
        .unwrap();
        let pn: Vec<f64> = traces
            .iter()
            .map(|t| {
                calsim::dem::pressure::degree_pressure(
                    lrows.iter().map(|r| (strain(r.0), at(t, r.0) / area)),
                    deg,
                )
                .unwrap()
            })
            .collect();
        eprintln!(
            "degree {deg}: pressure LIGGGHTS {pl:.4e} Pa, native {} ({})",
            sci(&pn),
            pn.iter()
                .map(|x| format!("{:+.1} %", (x / pl - 1.0) * 100.0))
                .collect::<Vec<_>>()
                .join(", ")
        );
        deg += 10.0;
    }
}

/// Exploration of 6c (ignored; `CALSIM_6C_DIR=DIR CALSIM_6C_PROBE=FILE cargo test --test
/// dem_parity multisphere_probe -- --ignored --nocapture`): body by body and step by step,
/// the native engine against a LIGGGHTS dump written every step from the start of
/// calendering (FILE: `id mol x y z vx vy vz fx fy fz tqx tqy tqz omegax omegay omegaz`, the
/// cached run's deck with a `dump … 1` and a short `run` before the calendering runs).
/// Prints, per dumped step, the worst body: its centre velocity, spin and contact force
/// (Σ sub-sphere f; the native body force less gravity) against LIGGGHTS'. The native
/// start: `CALSIM_6C_PROBE_START=liggghts` LIGGGHTS' (`System::liggghts_run_start`),
/// else F(t0) with the plates at t0 (velocity Verlet).
#[test]
#[ignore]
#[allow(clippy::needless_range_loop)] // body k and axis a index several arrays at once
fn multisphere_probe() {
    let Some(_) = tools::require_or_skip("liggghts", "multisphere_probe") else {
        return;
    };
    let root = std::path::PathBuf::from(std::env::var_os("CALSIM_6C_DIR").expect("CALSIM_6C_DIR"));
    let probe =
        std::path::PathBuf::from(std::env::var_os("CALSIM_6C_PROBE").expect("CALSIM_6C_PROBE"));
    let case = ellipsoid_case(None);
    let lp = ellipsoid_liggghts(&case);
    let lig = ellipsoid_liggghts_run(&lp, &root);
    // CALSIM_6C_PROBE_SNAPSHOT=k: start from LIGGGHTS' k-th snapshot (0: degree 0), its
    // plate where LIGGGHTS had it.
    let snap: usize = std::env::var("CALSIM_6C_PROBE_SNAPSHOT")
        .map(|v| v.parse().unwrap())
        .unwrap_or(0);
    let settled = &lig.packings[snap];
    let frames = read_dump(&probe).unwrap();
    let params = calsim::dem::DemParams::from_case(&case);
    let (mut sys, _) = calsim::dem::system_from(&params, settled).unwrap();
    let l = settled.box_m[0];
    // The calendering set-up of `dem::calender::calender`.
    let bottom = sys.plates.bottom_z;
    let h0 = if snap == 0 {
        sys.bed_top() - bottom
    } else {
        settled.top_z_m - settled.bottom_z_m
    };
    let v = params.effective_plate_speed_m_s();
    sys.gravity = params.gravity_m_s2;
    sys.plates.top_z = bottom + h0;
    sys.plates.top_vz = -v;
    sys.invalidate();
    // CALSIM_6C_PROBE_START=liggghts: the first half kick without plate forces, as
    // LIGGGHTS' (its `fix multisphere` sums the body forces in `setup` before the wall
    // fix's `setup` adds the plate forces). Else the native calendering's start: F(t0)
    // with the plates at t0.
    if std::env::var("CALSIM_6C_PROBE_START").as_deref() == Ok("liggghts") {
        sys.liggghts_run_start();
    } else {
        sys.ensure_forces();
    }
    // LIGGGHTS body of each native body: the mol of the atom nearest its first sub-sphere.
    let f0 = &frames[0];
    let c = |n: &str| f0.column(n).unwrap();
    let (cx, cmol) = (c("x"), c("mol"));
    let nb = sys.bodies.n_bodies();
    let mol_of: Vec<f64> = (0..nb)
        .map(|k| {
            let a = sys.bodies.atoms[k].0 as usize;
            let p = sys.bodies.apos[a];
            let r = (0..f0.n_atoms())
                .min_by(|&i, &j| {
                    let pi = [f0.get(i, cx), f0.get(i, cx + 1), f0.get(i, cx + 2)];
                    let pj = [f0.get(j, cx), f0.get(j, cx + 1), f0.get(j, cx + 2)];
                    periodic_distance(pi, p, l).total_cmp(&periodic_distance(pj, p, l))
                })
                .unwrap();
            f0.get(r, cmol)
        })
        .collect();
    // Per LIGGGHTS frame: per body (mean sub-sphere v = centre v for the symmetric
    // layout, ω, Σ f).
    let body_state = |f: &calsim::io::liggghts_dump::DumpFrame, mol: f64| {
        let cc = |n: &str| f.column(n).unwrap();
        let (cv, cf, cw, cm) = (cc("vx"), cc("fx"), cc("omegax"), cc("mol"));
        let rows: Vec<usize> = (0..f.n_atoms()).filter(|&r| f.get(r, cm) == mol).collect();
        let n = rows.len() as f64;
        let mut out = [[0.0; 3]; 3];
        for &r in &rows {
            for a in 0..3 {
                out[0][a] += f.get(r, cv + a) / n;
                out[2][a] += f.get(r, cf + a);
            }
        }
        out[1] = [0, 1, 2].map(|a| f.get(rows[0], cw + a));
        out
    };
    let norm = |a: [f64; 3]| (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    let diff = |a: [f64; 3], b: [f64; 3]| norm([a[0] - b[0], a[1] - b[1], a[2] - b[2]]);
    let every: usize = std::env::var("CALSIM_6C_PROBE_EVERY")
        .map(|v| v.parse().unwrap())
        .unwrap_or(10);
    // Later LIGGGHTS `run` starts (steps since calendering began) to give the same start.
    let run_starts: Vec<usize> = std::env::var("CALSIM_6C_PROBE_RUNS")
        .map(|v| {
            v.split(',')
                .filter(|x| !x.is_empty())
                .map(|x| x.parse().unwrap())
                .collect()
        })
        .unwrap_or_default();
    for (s, f) in frames.iter().enumerate() {
        if s > 0 {
            if run_starts.contains(&(s - 1)) {
                if std::env::var_os("CALSIM_6C_PROBE_RESET_WALL").is_some() {
                    sys.reset_plate_history();
                }
                sys.liggghts_run_start();
            }
            sys.plates.top_z -= v * sys.dt;
            sys.step();
        }
        if s % every != 0 {
            continue;
        }
        // Worst body by relative force difference (bodies carrying force), and worst in v, ω.
        let (mut wf, mut wv, mut ww) = ((0.0, 0), (0.0, 0), (0.0, 0));
        let mut fmax = 0.0f64;
        for k in 0..nb {
            let [lv, lw, lf] = body_state(f, mol_of[k]);
            let g = sys.bodies.mass[k] * sys.gravity;
            let nf = sys.bodies.force[k];
            let nf = [nf[0], nf[1], nf[2] + g];
            fmax = fmax.max(norm(lf));
            let ef = diff(nf, lf) / norm(lf).max(1e-300);
            if s > 0 && ef > wf.0 && norm(lf) > 1e-6 {
                wf = (ef, k);
            }
            let ev = diff(sys.bodies.vel[k], lv);
            if ev > wv.0 {
                wv = (ev, k);
            }
            let ew = diff(sys.bodies.omega[k], lw);
            if ew > ww.0 {
                ww = (ew, k);
            }
        }
        if s > 0 && s <= 2 {
            // The worst-ω body in detail: ω and the torque on it, both engines.
            let k = ww.1;
            let cc = |n: &str| f.column(n).unwrap();
            let (cx, cf, ct, cm) = (cc("x"), cc("fx"), cc("tqx"), cc("mol"));
            let rows: Vec<usize> = (0..f.n_atoms())
                .filter(|&r| f.get(r, cm) == mol_of[k])
                .collect();
            let c = sys.bodies.pos[k];
            let mut tq = [0.0; 3];
            let mut tq_arm = [0.0; 3];
            for &r in &rows {
                let mut d = [0.0; 3];
                for a in 0..3 {
                    d[a] = f.get(r, cx + a) - c[a];
                    if a < 2 {
                        d[a] -= l * (d[a] / l).round();
                    }
                }
                let fa = [f.get(r, cf), f.get(r, cf + 1), f.get(r, cf + 2)];
                let cr = [
                    d[1] * fa[2] - d[2] * fa[1],
                    d[2] * fa[0] - d[0] * fa[2],
                    d[0] * fa[1] - d[1] * fa[0],
                ];
                for a in 0..3 {
                    tq_arm[a] += cr[a];
                    tq[a] += cr[a] + f.get(r, ct + a);
                }
            }
            let [_, lw, lf] = body_state(f, mol_of[k]);
            eprintln!(
                "  body {k}: ω native {:?} LIGGGHTS {lw:?}\n  torque native {:?} LIGGGHTS {tq:?} (arm part {tq_arm:?})\n  force native {:?} LIGGGHTS {lf:?}\n  z {:e}, inertia {:?}",
                sys.bodies.omega[k],
                sys.bodies.torque[k],
                sys.bodies.force[k],
                c[2],
                sys.bodies.inertia[k]
            );
        }
        eprintln!(
            "step {s:4}: top force native {:.6e} N | worst rel. body force diff {:.2e} (body {}) | worst |Δv| {:.2e} m/s (body {}, |v| {:.2e}) | worst |Δω| {:.2e} rad/s (body {}, |ω| {:.2e})",
            sys.top_force,
            wf.0,
            wf.1,
            wv.0,
            wv.1,
            norm(sys.bodies.vel[wv.1]),
            ww.0,
            ww.1,
            norm(sys.bodies.omega[ww.1]),
        );
    }
}

/// Minimum-image distance between two points of a packing periodic in x and y.
fn periodic_distance(a: [f64; 3], b: [f64; 3], l: f64) -> f64 {
    let mut s = 0.0;
    for k in 0..3 {
        let mut d = a[k] - b[k];
        if k < 2 {
            d -= l * (d / l).round();
        }
        s += d * d;
    }
    s.sqrt()
}

/// How far the native engine's start state is from LIGGGHTS' degree-0 snapshot:
/// (max sub-sphere position error / smallest sub-sphere radius, max sub-sphere
/// velocity error / largest sub-sphere speed, |ΔH0| / H0). The native degree-0 packing
/// is taken before its first step, so its sub-spheres are the clumps rebuilt from
/// (centre, quaternion) with `ClumpLayout` and moved with (v, ω).
fn start_state_error(
    native: &calsim::model::Packing,
    liggghts: &calsim::model::Packing,
) -> (f64, f64, f64) {
    let l = liggghts.box_m[0];
    assert_eq!(native.bodies.len(), liggghts.bodies.len());
    assert_eq!(native.spheres.len(), liggghts.spheres.len());
    let r_min = liggghts
        .spheres
        .iter()
        .map(|s| s.radius_m)
        .fold(f64::INFINITY, f64::min);
    let v_max = liggghts
        .spheres
        .iter()
        .map(|s| s.velocity_m_s.iter().map(|v| v * v).sum::<f64>().sqrt())
        .fold(0.0, f64::max);
    let (mut dx, mut dv) = (0.0f64, 0.0f64);
    for k in 0..liggghts.bodies.len() {
        let lig: Vec<&calsim::model::Sphere> = liggghts
            .spheres
            .iter()
            .filter(|s| s.body == Some(k))
            .collect();
        let nat: Vec<&calsim::model::Sphere> = native
            .spheres
            .iter()
            .filter(|s| s.body == Some(k))
            .collect();
        assert_eq!(lig.len(), nat.len(), "body {k}");
        // The native rebuilds body k from LIGGGHTS' body k; match sub-spheres by position.
        for s in &nat {
            let t =
                lig.iter()
                    .min_by(|a, b| {
                        periodic_distance(a.position_m, s.position_m, l)
                            .total_cmp(&periodic_distance(b.position_m, s.position_m, l))
                    })
                    .unwrap();
            assert_eq!(t.radius_m, s.radius_m, "body {k}: sub-sphere radius");
            dx = dx.max(periodic_distance(t.position_m, s.position_m, l));
            let e: f64 = (0..3)
                .map(|a| (t.velocity_m_s[a] - s.velocity_m_s[a]).powi(2))
                .sum::<f64>()
                .sqrt();
            dv = dv.max(e);
        }
    }
    let dh = (native.bed_height_m() - liggghts.bed_height_m()).abs() / liggghts.bed_height_m();
    (dx / r_min, dv / v_max.max(f64::MIN_POSITIVE), dh)
}

/// Values as `a / b / …` in scientific notation.
fn sci(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:.5e}"))
        .collect::<Vec<_>>()
        .join(" / ")
}

/// One compared quantity at one degree: the native base run, its re-runs with the
/// time step an ulp off, LIGGGHTS, and the tolerance (relative to LIGGGHTS when
/// `relative`, else absolute). The self-spread s is the largest change of the native
/// value between its re-runs and the base run: the bed's chaotic sensitivity. Both
/// engines calender the same chaotic bed, and LIGGGHTS is at least as sensitive
/// (docs/dem.md: dropping its contact history, or restarting its run at a snapshot,
/// moved its 30 % pressure by 16–50 %), so the difference of the two carries up to 2s
/// of chaos. Where 2s is within the tolerance the quantity is judged,
/// |native − LIGGGHTS| ≤ tolerance; where it exceeds it the bed cannot resolve an
/// engine difference of the tolerance's size, and the check is only
/// |native − LIGGGHTS| ≤ tolerance + 2s. (`calsim crossval` marks a row "n/a" on the
/// one-sided s > tolerance.) Returns (difference, self-spread).
fn judge(
    what: &str,
    degree: f64,
    base: f64,
    reruns: &[f64],
    liggghts: f64,
    tol: f64,
    relative: bool,
) -> (f64, f64) {
    let (scale, own) = if relative {
        (liggghts.abs(), base.abs())
    } else {
        (1.0, 1.0)
    };
    let diff = (base - liggghts) / scale;
    let spread = reruns
        .iter()
        .map(|r| (r - base).abs() / own)
        .fold(0.0, f64::max);
    let judged = 2.0 * spread <= tol;
    let bound = if judged { tol } else { tol + 2.0 * spread };
    eprintln!(
        "  {what} at {degree} %: native {base:.5e} (re-runs {}), liggghts {liggghts:.5e}: difference {diff:+.4}, native self-spread {spread:.4}{} → {}",
        sci(reruns),
        if relative { " (relative)" } else { "" },
        if judged {
            format!("judged, bound {tol}")
        } else {
            format!("not judged (twice the self-spread above the tolerance), bound tolerance + 2 x self-spread = {bound:.4}")
        }
    );
    assert!(
        diff.abs() <= bound,
        "{what} at {degree} %: native {base} vs LIGGGHTS {liggghts}: |difference| {} above {bound}",
        diff.abs()
    );
    (diff, spread)
}

/// Item 6c: a bed of 9-sphere ellipsoids settled by LIGGGHTS (LIGGGHTS-PUBLIC's
/// `read_data` cannot build `fix multisphere` bodies, so 6b's direction is closed),
/// then calendered by LIGGGHTS (its own bed, continuing) and by the native engine
/// (`dem::calender_from` on LIGGGHTS' degree-0 packing) under one model
/// (`workflow::crossval::like_for_like_case`, one time step).
///
/// Checks: the native start state is LIGGGHTS' (sub-spheres rebuilt from centre +
/// quaternion against the dump's own positions, their velocities with the body
/// spins, bed height H0, clump volume); porosity within 0.01 at every degree; mean
/// inclination within 2° at every degree and top pressure at 30 % within 10 %, each
/// judged where twice the native self-spread (its change when the time step moves by
/// ±1 ulp) is within that tolerance, else bounded by tolerance + 2 × self-spread (`judge`).
/// Measured on this bed (docs/dem.md, "Parity 6c", "The 10–20 % pressure gap"), with the
/// LIGGGHTS deck continuing its calendering run (`run … pre no`): porosity equal to 1e-5;
/// inclination within 0.1° up to 20 %; pressure +3.8 % at 10 % and −4.5 % at 20 %
/// (shown, not criteria); at 30 % pressure +16.4 % with a native self-spread of 8.3 %
/// and inclination +1.1° with a self-spread of 2.0°, so both are bounded (26.6 %, 6.0°),
/// not judged: 55 clumps jam chaotically (LIGGGHTS' own 30 % pressure moves by 23 % when
/// its contact history is dropped before calendering). The 30 % criteria are decided on
/// an ensemble of beds instead: [`multisphere_ensemble`].
#[test]
fn multisphere_bed_from_liggghts_calendered_by_both_engines() {
    let name = "multisphere_bed_from_liggghts_calendered_by_both_engines";
    let Some(_) = tools::require_or_skip("liggghts", name) else {
        return;
    };
    let case = ellipsoid_case(None);
    let lp = ellipsoid_liggghts(&case);
    let tmp = tempfile::tempdir().unwrap();
    // CALSIM_TEST_KEEP=DIR keeps the LIGGGHTS run for inspection.
    let root = std::env::var_os("CALSIM_TEST_KEEP")
        .map(|d| std::path::PathBuf::from(d).join(name))
        .unwrap_or_else(|| tmp.path().to_path_buf());
    std::fs::create_dir_all(&root).unwrap();
    let lig = ellipsoid_liggghts_run(&lp, &root);
    let settled = &lig.packings[0];
    let native = calsim::dem::DemParams::from_case(&case);
    let dt = native.timestep_s.unwrap();
    assert_eq!(lp.timestep_s, dt, "one time step for both");
    // The base run and the native engine against itself (time step 1 ulp smaller and
    // larger), concurrently on one thread each (results do not depend on the thread count).
    let t0 = std::time::Instant::now();
    let mut runs: Vec<calsim::dem::DemOutput> = std::thread::scope(|scope| {
        let handles: Vec<_> = [0i64, -1, 1]
            .iter()
            .map(|u| {
                let mut q = native.clone();
                q.timestep_s = Some(f64::from_bits(dt.to_bits().wrapping_add_signed(*u)));
                scope.spawn(move || {
                    rayon::ThreadPoolBuilder::new()
                        .num_threads(1)
                        .build()
                        .unwrap()
                        .install(|| calsim::dem::calender_from(&q, settled, &mut |_| {}).unwrap())
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    let nat = runs.remove(0);
    let reruns = runs;
    eprintln!(
        "native: 3 x {} steps in {:.1} s wall",
        nat.info.steps,
        t0.elapsed().as_secs_f64()
    );

    // The start state: LIGGGHTS' bed, rebuilt.
    let p = &case.particles;
    let layout = calsim::model::ClumpLayout::ellipsoid(
        native.max_diameter_m(),
        p.aspect_ratio,
        p.spheres_per_particle,
    )
    .unwrap();
    assert!(layout.volume_error.abs() < 1e-9, "{}", layout.volume_error);
    assert_eq!(settled.bodies.len(), p.count);
    assert_eq!(settled.spheres.len(), p.count * p.spheres_per_particle);
    let (dx, dv, dh) = start_state_error(&nat.packings[0], settled);
    let (ke_t, ke_r) = kinetic_energies(settled, &case);
    eprintln!(
        "start state: sub-sphere position error {dx:.2e} of the smallest radius, velocity error {dv:.2e} of the fastest sub-sphere, H0 {:.6e} m (relative difference {dh:.1e}); clump volume error {:.1e}; LIGGGHTS' bed: translational KE {ke_t:.3e} J, rotational {ke_r:.3e} J",
        settled.bed_height_m(),
        layout.volume_error
    );
    assert!(dx < 1e-10, "sub-sphere positions differ by {dx:e} radii");
    assert!(dv < 1e-10, "sub-sphere velocities differ by {dv:e}");
    assert!(dh < 1e-12, "bed height differs by {dh:e}");

    assert_eq!(nat.packings.len(), 4);
    assert_eq!(nat.packings.len(), lig.packings.len());
    for (k, (a, b)) in nat.packings.iter().zip(&lig.packings).enumerate() {
        let deg = a.degree_pct;
        assert_eq!(deg, b.degree_pct);
        let (ea, eb) = (
            bed_porosity(a, layout.clump_volume_m3),
            bed_porosity(b, layout.clump_volume_m3),
        );
        eprintln!(
            "degree {deg}: porosity native {ea:.5} liggghts {eb:.5} (difference {:+.1e})",
            ea - eb
        );
        assert!((ea - eb).abs() < 0.01, "degree {deg}: porosity");
        let incl = |pk: &calsim::model::Packing| pk.mean_inclination_deg().unwrap();
        let again: Vec<f64> = reruns.iter().map(|r| incl(&r.packings[k])).collect();
        judge(
            "mean inclination (deg)",
            deg,
            incl(a),
            &again,
            incl(b),
            2.0,
            false,
        );
        if deg > 0.0 {
            let again: Vec<f64> = reruns
                .iter()
                .map(|r| r.packings[k].top_pressure_pa)
                .collect();
            let (pn, pl) = (a.top_pressure_pa, b.top_pressure_pa);
            if deg == 30.0 {
                assert!(
                    pl > 1e8,
                    "LIGGGHTS pressure {pl} Pa: the bed carries no load"
                );
                judge("top pressure (Pa)", deg, pn, &again, pl, 0.10, true);
            } else {
                eprintln!(
                    "  top pressure at {deg} % (shown, not a 6c criterion): native {pn:.4e} (re-runs {}), liggghts {pl:.4e} Pa, ratio {:.4}",
                    sci(&again),
                    pn / pl
                );
            }
        }
    }
}

/// Two-sided 95 % Student-t quantile t(0.975, df): the half-width of a 95 % interval of
/// a mean from K = df + 1 paired differences is t · SE. Table values; for df > 30 the
/// df = 30 value (2.042, larger than the true 2.021 … 1.960: conservative).
fn t975(df: usize) -> f64 {
    const T: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
        2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
        2.052, 2.048, 2.045, 2.042,
    ];
    T[df.clamp(1, 30) - 1]
}

/// Mean, sample standard deviation (K − 1) and standard error sd/√K of `v`.
fn mean_sd_se(v: &[f64]) -> (f64, f64, f64) {
    let k = v.len() as f64;
    let m = v.iter().sum::<f64>() / k;
    let sd = if v.len() > 1 {
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (k - 1.0)).sqrt()
    } else {
        f64::NAN
    };
    (m, sd, sd / k.sqrt())
}

/// Outcome of the ensemble decision rule for one criterion.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Verdict {
    /// The 95 % interval of the mean paired difference lies inside ±tolerance.
    Met,
    /// The 95 % interval lies entirely outside ±tolerance.
    Failed,
    /// The interval straddles a tolerance edge; `beds` is how many beds would decide it
    /// if the mean and sd stayed as measured (None: never, the mean sits on the edge).
    Undecided { beds: Option<usize> },
}

/// The decision rule of [`multisphere_ensemble`] on the paired differences `d` (one per
/// bed) against a tolerance `tol` on their mean: with m the mean, SE = sd/√K and
/// h = t(0.975, K − 1) · SE, met when |m| + h ≤ tol, failed when |m| − h > tol,
/// undecided otherwise.
fn decide(d: &[f64], tol: f64) -> Verdict {
    let (m, sd, se) = mean_sd_se(d);
    let h = t975(d.len() - 1) * se;
    if m.abs() + h <= tol {
        return Verdict::Met;
    }
    if m.abs() - h > tol {
        return Verdict::Failed;
    }
    let gap = (tol - m.abs()).abs();
    let beds = (d.len()..=100_000)
        .find(|&k| t975(k - 1) * sd / (k as f64).sqrt() < gap)
        .filter(|_| gap > 0.0);
    Verdict::Undecided { beds }
}

/// One bed of [`multisphere_ensemble`]: its insertion seed and both engines' [`ensemble_rows`].
struct EnsembleBed {
    seed: u64,
    liggghts: Vec<[f64; 6]>,
    native: Vec<[f64; 6]>,
}

/// One engine's snapshots of one bed, per degree:
/// [degree %, porosity, mean inclination °, top pressure Pa, bodies, sub-spheres].
fn ensemble_rows(pks: &[calsim::model::Packing], body_volume_m3: f64) -> Vec<[f64; 6]> {
    pks.iter()
        .map(|p| {
            [
                p.degree_pct,
                bed_porosity(p, body_volume_m3),
                p.mean_inclination_deg().unwrap(),
                p.top_pressure_pa,
                p.bodies.len() as f64,
                p.spheres.len() as f64,
            ]
        })
        .collect()
}

/// Item 6c at 30 % decided on an ensemble (ignored; `scripts/dem-parity-ensemble.sh`,
/// i.e. `CALSIM_ENSEMBLE_BEDS=K CALSIM_TEST_KEEP=DIR cargo test --test dem_parity
/// multisphere_ensemble -- --ignored --nocapture`). K independent 6c beds (insertion
/// seeds `CALSIM_ENSEMBLE_FIRST_SEED` (default 1, the CI bed) … +K−1, default K = 8),
/// each settled and calendered by LIGGGHTS and its degree-0 packing calendered by the
/// native engine, exactly as [`multisphere_bed_from_liggghts_calendered_by_both_engines`]
/// (its base run; on one rayon thread, result independent of the thread count). With
/// `CALSIM_TEST_KEEP=DIR` both engines' results of a bed are kept in
/// `DIR/multisphere_ensemble/seed_S/` (`liggghts.json`, `native.json`) and reused (delete
/// them after changing either engine). `CALSIM_ENSEMBLE_FRESH=1` has LIGGGHTS drop its
/// settling contact histories before calendering
/// (`LiggghtsParams::drop_settling_contact_history`), so both engines calender the bed
/// from fresh contacts (use its own cache directory).
///
/// A single 55-clump bed cannot decide the 30 % criteria (its ±1 ulp self-spread is
/// about the tolerance), but the chaos is independent from bed to bed, so the mean of
/// the paired per-bed differences can. Decision rule (`decide`), on
/// d = ln(P_native / P_LIGGGHTS) at 30 % with tolerance ln(1.10) (pressure within 10 %),
/// and on d = inclination_native − inclination_LIGGGHTS with tolerance 2° (at every
/// degree): with m the mean of d over the K beds, SE = sd/√K and h = t(0.975, K − 1) · SE
/// (the half-width of the 95 % interval of m), the criterion is **met** when |m| + h ≤ tol,
/// **failed** when |m| − h > tol, **undecided** otherwise (then the number of beds that
/// would decide it at the measured mean and sd is printed).
///
/// Asserted: no body lost and the porosity within 0.01 on every bed at every degree,
/// LIGGGHTS' 30 % pressure above 1e8 Pa on every bed (the bed carries load), and no
/// criterion *failed*. An undecided outcome is printed, not asserted. The 10 and 20 %
/// pressure statistics are printed as data (not 6c criteria).
///
/// Measured (docs/dem.md, "both engines from fresh contacts"): seeds 1–72 with
/// `CALSIM_ENSEMBLE_FRESH=1`, run in five batches and pooled: 30 % pressure ratio 1.014
/// (95 % interval 0.950 … 1.083), met; inclination +0.01° ± 0.37°, met.
#[test]
#[ignore]
fn multisphere_ensemble() {
    let name = "multisphere_ensemble";
    let Some(_) = tools::require_or_skip("liggghts", name) else {
        return;
    };
    let env = |k: &str, d: u64| -> u64 {
        std::env::var(k)
            .map(|v| {
                v.parse()
                    .unwrap_or_else(|_| panic!("{k}={v}: not a number"))
            })
            .unwrap_or(d)
    };
    let beds = env("CALSIM_ENSEMBLE_BEDS", 8);
    let first = env("CALSIM_ENSEMBLE_FIRST_SEED", 1);
    // CALSIM_ENSEMBLE_FRESH=1: LIGGGHTS drops its settling contact histories before
    // calendering, as the native engine (which starts the handed-over bed fresh).
    let fresh = env("CALSIM_ENSEMBLE_FRESH", 0) == 1;
    assert!(beds >= 2, "CALSIM_ENSEMBLE_BEDS: at least 2 beds");
    let tmp = tempfile::tempdir().unwrap();
    let base = std::env::var_os("CALSIM_TEST_KEEP")
        .map(|d| std::path::PathBuf::from(d).join(name))
        .unwrap_or_else(|| tmp.path().to_path_buf());
    let vb = ellipsoid_clump_volume_m3();
    let mut all: Vec<EnsembleBed> = Vec::new();
    let t_all = std::time::Instant::now();
    for seed in first..first + beds {
        let case = ellipsoid_case(Some(seed));
        let mut lp = ellipsoid_liggghts(&case);
        lp.drop_settling_contact_history = fresh;
        assert_eq!(lp.seed, seed);
        let root = base.join(format!("seed_{seed}"));
        std::fs::create_dir_all(&root).unwrap();
        let cached = root.join("liggghts.json").exists() && root.join("native.json").exists();
        let t0 = std::time::Instant::now();
        let lig = ellipsoid_liggghts_run(&lp, &root);
        let t_lig = t0.elapsed().as_secs_f64();
        let native_json = root.join("native.json");
        let t1 = std::time::Instant::now();
        let nat: Vec<calsim::model::Packing> = match std::fs::read_to_string(&native_json) {
            Ok(text) => serde_json::from_str(&text).unwrap(),
            Err(_) => {
                let native = calsim::dem::DemParams::from_case(&case);
                assert_eq!(native.timestep_s, Some(lp.timestep_s), "one time step");
                let out = rayon::ThreadPoolBuilder::new()
                    .num_threads(1)
                    .build()
                    .unwrap()
                    .install(|| calsim::dem::calender_from(&native, &lig.packings[0], &mut |_| {}))
                    .unwrap_or_else(|e| panic!("seed {seed}: native: {e}"));
                std::fs::write(&native_json, serde_json::to_string(&out.packings).unwrap())
                    .unwrap();
                out.packings
            }
        };
        eprintln!(
            "seed {seed}: LIGGGHTS {} steps ({t_lig:.0} s), native ({:.0} s){}",
            lig.steps,
            t1.elapsed().as_secs_f64(),
            if cached { " [cached]" } else { "" }
        );
        let (rl, rn) = (ensemble_rows(&lig.packings, vb), ensemble_rows(&nat, vb));
        assert_eq!(rl.len(), 4, "seed {seed}: LIGGGHTS degrees");
        assert_eq!(rn.len(), 4, "seed {seed}: native degrees");
        all.push(EnsembleBed {
            seed,
            liggghts: rl,
            native: rn,
        });
    }
    eprintln!("{beds} beds in {:.0} s wall", t_all.elapsed().as_secs_f64());

    let count = ellipsoid_case(None).particles.count as f64;
    let mut failed = Vec::new();
    for k in 0..4 {
        let deg = all[0].liggghts[k][0];
        eprintln!("\n=== degree {deg} % ===");
        eprintln!("seed | P native | P LIGGGHTS | ratio | incl native | incl LIGGGHTS | porosity native | porosity LIGGGHTS | bodies n/l");
        let (mut dlp, mut dinc, mut deps, mut pn, mut pl) =
            (vec![], vec![], vec![], vec![], vec![]);
        for bed in &all {
            let (seed, l, n) = (bed.seed, bed.liggghts[k], bed.native[k]);
            assert_eq!(n[0], deg);
            assert_eq!(l[0], deg);
            eprintln!(
                "{seed} | {:.4e} | {:.4e} | {:.4} | {:.2} | {:.2} | {:.5} | {:.5} | {}/{}",
                n[3],
                l[3],
                n[3] / l[3],
                n[2],
                l[2],
                n[1],
                l[1],
                n[4],
                l[4]
            );
            // No body (or sub-sphere) lost by either engine.
            assert_eq!(n[4], count, "seed {seed} at {deg} %: native bodies");
            assert_eq!(l[4], count, "seed {seed} at {deg} %: LIGGGHTS bodies");
            assert_eq!(n[5], 9.0 * count, "seed {seed} at {deg} %: native spheres");
            assert_eq!(
                l[5],
                9.0 * count,
                "seed {seed} at {deg} %: LIGGGHTS spheres"
            );
            assert!(
                (n[1] - l[1]).abs() < 0.01,
                "seed {seed} at {deg} %: porosity native {} vs LIGGGHTS {}",
                n[1],
                l[1]
            );
            if deg == 30.0 {
                assert!(
                    l[3] > 1e8,
                    "seed {seed}: LIGGGHTS pressure {} Pa at 30 %: the bed carries no load",
                    l[3]
                );
            }
            dinc.push(n[2] - l[2]);
            deps.push(n[1] - l[1]);
            if deg > 0.0 {
                dlp.push((n[3] / l[3]).ln());
                pn.push(n[3]);
                pl.push(l[3]);
            }
        }
        let (m, sd, se) = mean_sd_se(&deps);
        eprintln!("porosity difference native − LIGGGHTS: mean {m:+.2e} ± {se:.1e} (sd {sd:.1e})");
        let (m, sd, se) = mean_sd_se(&dinc);
        let v = decide(&dinc, 2.0);
        eprintln!(
            "inclination difference native − LIGGGHTS: mean {m:+.3}° ± {se:.3}° (sd {sd:.3}°, 95 % interval ±{:.3}°): criterion 2° {v:?}",
            t975(dinc.len() - 1) * se
        );
        if v == Verdict::Failed {
            failed.push(format!("inclination at {deg} %"));
        }
        if deg > 0.0 {
            let (m, sd, se) = mean_sd_se(&dlp);
            let h = t975(dlp.len() - 1) * se;
            let (mn, _, sen) = mean_sd_se(&pn);
            let (ml, _, sel) = mean_sd_se(&pl);
            eprintln!(
                "pressure: native mean {mn:.4e} ± {sen:.2e} Pa, LIGGGHTS mean {ml:.4e} ± {sel:.2e} Pa; ln(P_native/P_LIGGGHTS) mean {m:+.4} ± {se:.4} (sd {sd:.4}; ratio {:.4}, 95 % interval {:.4} … {:.4})",
                m.exp(),
                (m - h).exp(),
                (m + h).exp()
            );
            if deg == 30.0 {
                let v = decide(&dlp, 1.10f64.ln());
                eprintln!("pressure criterion at 30 % (|ln ratio| ≤ ln 1.10): {v:?}");
                if v == Verdict::Failed {
                    failed.push("pressure at 30 %".into());
                }
            }
        }
    }
    assert!(
        failed.is_empty(),
        "criteria failed on the ensemble: {failed:?}"
    );
}

/// The noise floor of [`multisphere_ensemble`] (ignored; `RAYON_NUM_THREADS=1 cargo test
/// --release --test dem_parity multisphere_chaos_baseline -- --ignored --nocapture`): how far
/// the native engine differs from *itself* on one 6c bed when only its time step changes by
/// a physically irrelevant fraction. The native engine settles the bed of insertion seed
/// `CALSIM_CHAOS_SEED` (default 1; settling gravity 4e6 m/s² and at most 1.2e6 steps, as
/// [`ellipsoid_liggghts`]; no LIGGGHTS needed), then calenders its degree-0 packing from
/// fresh contacts, as the ensemble calenders LIGGGHTS' bed, once per time-step factor in
/// `CALSIM_CHAOS_DT_FACTORS` (comma separated, default 1, 0.995, …, 0.965). Printed per degree: the sd of ln P and of
/// the mean inclination over the runs. If the sd of ln P matches the engines' paired sd over
/// the ensemble (0.29–0.37), the engines differ on a bed by no more than the bed's chaos
/// does, and only the ensemble mean says anything about the engines. Asserted: no body lost,
/// the porosity equal within 1e-6 in every run (the plate positions do not depend on dt).
#[test]
#[ignore]
fn multisphere_chaos_baseline() {
    let seed: u64 = std::env::var("CALSIM_CHAOS_SEED")
        .map(|v| v.parse().expect("CALSIM_CHAOS_SEED: a number"))
        .unwrap_or(1);
    let factors: Vec<f64> = std::env::var("CALSIM_CHAOS_DT_FACTORS")
        .unwrap_or_else(|_| "1,0.995,0.99,0.985,0.98,0.975,0.97,0.965".into())
        .split(',')
        .map(|v| v.trim().parse().expect("CALSIM_CHAOS_DT_FACTORS: numbers"))
        .collect();
    assert!(factors.len() >= 2, "at least two time-step factors");
    let vb = ellipsoid_clump_volume_m3();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let case = ellipsoid_case(Some(seed));
    let count = case.particles.count as f64;
    let base = calsim::dem::DemParams::from_case(&case);
    let dt = base
        .timestep_s
        .expect("the like-for-like case fixes the time step");
    // Settle only (the 0 % snapshot is the settled bed), fast as the LIGGGHTS deck does.
    let mut settle = base.clone();
    settle.degrees_pct = vec![0.0];
    settle.settle_gravity_scale = 4e6 / settle.gravity_m_s2;
    // Capped at LIGGGHTS' 1.2e6 steps: the native energy criterion is not reached at this
    // step within the default time limit (2e-3 s, 6e7 steps, measured: over 17 minutes).
    settle.settle_max_time_s = 1.2e6 * dt;
    let t0 = std::time::Instant::now();
    let settled = pool
        .install(|| calsim::dem::run(&settle, &mut |_| {}))
        .unwrap_or_else(|e| panic!("seed {seed}: native settling: {e}"));
    let bed = &settled.packings[0];
    eprintln!(
        "seed {seed}: settled natively in {:.0} s ({} steps)",
        t0.elapsed().as_secs_f64(),
        settled.info.settle_steps
    );
    let mut runs: Vec<Vec<[f64; 6]>> = Vec::new();
    for f in &factors {
        let mut p = base.clone();
        p.timestep_s = Some(dt * f);
        let t1 = std::time::Instant::now();
        let pks = pool
            .install(|| calsim::dem::calender_from(&p, bed, &mut |_| {}))
            .unwrap_or_else(|e| panic!("dt × {f}: native calendering: {e}"))
            .packings;
        let rows = ensemble_rows(&pks, vb);
        assert_eq!(rows.len(), 4, "dt × {f}: degrees");
        eprintln!(
            "dt × {f}: {:.0} s; P at 10 / 20 / 30 %: {:.4e} / {:.4e} / {:.4e} Pa; inclination at 30 %: {:.2}°",
            t1.elapsed().as_secs_f64(),
            rows[1][3],
            rows[2][3],
            rows[3][3],
            rows[3][2]
        );
        for (r, r0) in rows.iter().zip(runs.first().unwrap_or(&rows)) {
            assert_eq!(r[4], count, "dt × {f} at {} %: bodies", r[0]);
            assert!(
                (r[1] - r0[1]).abs() < 1e-6,
                "dt × {f} at {} %: porosity {} vs {}",
                r[0],
                r[1],
                r0[1]
            );
        }
        runs.push(rows);
    }
    for k in 1..4 {
        let lp: Vec<f64> = runs.iter().map(|r| r[k][3].ln()).collect();
        let inc: Vec<f64> = runs.iter().map(|r| r[k][2]).collect();
        let (m, sd, _) = mean_sd_se(&lp);
        let (mi, sdi, _) = mean_sd_se(&inc);
        eprintln!(
            "{} %: {} runs; ln P mean {m:.4} sd {sd:.4} (P {:.4e} Pa, spread × {:.3}); inclination mean {mi:.2}° sd {sdi:.3}°",
            runs[0][k][0],
            lp.len(),
            m.exp(),
            sd.exp()
        );
    }
}

/// The 2-sphere body of the ghost-mass check: spheres of radius 5 µm at x = ∓4 µm.
const GHOST_R: f64 = 5e-6;
const GHOST_C: f64 = 4e-6;

/// Volume and principal moments per unit density (x = symmetry axis) of the union of
/// the two spheres, by slices along x (1e5 discs: πρ² dx, Ixx += ½ρ² dV, Iyy += (¼ρ² + x²) dV).
fn ghost_union_volume_inertia() -> (f64, [f64; 3]) {
    let (n, lo) = (100_000, -(GHOST_C + GHOST_R));
    let dx = -2.0 * lo / n as f64;
    let (mut v, mut ixx, mut iyy) = (0.0, 0.0, 0.0);
    for k in 0..n {
        let x = lo + (k as f64 + 0.5) * dx;
        let d = (x.abs() - GHOST_C).abs().min(x.abs() + GHOST_C);
        let rho2 = (GHOST_R * GHOST_R - d * d).max(0.0);
        let dv = std::f64::consts::PI * rho2 * dx;
        v += dv;
        ixx += 0.5 * rho2 * dv;
        iyy += (0.25 * rho2 + x * x) * dv;
    }
    (v, [ixx, iyy, iyy])
}

/// Sub-sphere rows (id, x, y, z, vx, vy, vz, mass) of a dump frame, sorted by id.
fn ghost_rows(f: &calsim::io::liggghts_dump::DumpFrame) -> Vec<[f64; 8]> {
    let cols: Vec<usize> = ["id", "x", "y", "z", "vx", "vy", "vz", "mass"]
        .iter()
        .map(|c| f.column(c).unwrap())
        .collect();
    let mut rows: Vec<[f64; 8]> = (0..f.n_atoms())
        .map(|r| std::array::from_fn(|k| f.get(r, cols[k])))
        .collect();
    rows.sort_by(|a, b| a[0].total_cmp(&b[0]));
    rows
}

/// One LIGGGHTS run of the ghost-mass check: two 2-sphere `fix multisphere` bodies
/// (mass and inertia given: the union's), body 1 driven at 5 m/s along x into body 2 at
/// rest, body centres at `x1_um`, `x2_um` in a 100 µm periodic box, 150 000 steps of
/// 2e-11 s after the insertion step. Returns the sub-spheres after insertion and at the end.
fn two_clump_collision(
    exe: &std::path::Path,
    lp: &LiggghtsParams,
    x1_um: f64,
    x2_um: f64,
) -> (Vec<[f64; 8]>, Vec<[f64; 8]>) {
    // Insertion regions 10 µm either side of each centre; the seeds are the same in every
    // run, so the random offsets are too and the runs differ by a translation only.
    let region = |x: f64| {
        format!(
            "{:e} {:e} 40e-6 60e-6 40e-6 60e-6",
            (x - 10.0) * 1e-6,
            (x + 10.0) * 1e-6
        )
    };
    let insertion = format!(
        "region r1 block {} units box volume_limit 1e-30\n\
         region r2 block {} units box volume_limit 1e-30\n\
         fix ins1 all insert/pack seed 32452843 distributiontemplate pdd insert_every once \
         overlapcheck yes all_in yes vel constant 5 0 0 particles_in_region 1 region r1\n\
         fix ins2 all insert/pack seed 49979687 distributiontemplate pdd insert_every once \
         overlapcheck yes all_in yes vel constant 0 0 0 particles_in_region 1 region r2\n",
        region(x1_um),
        region(x2_um),
    );
    two_sphere_body_run(exe, lp, "0 1e-4 0 1e-4 0 1e-4", "", &insertion, &[])
}

/// Run LIGGGHTS on a deck of 2-sphere `fix multisphere` bodies (mass and inertia given:
/// the union's) with the decks' `edinburgh` materials (from the golden deck), in the
/// periodic box `domain` ("xlo xhi ylo yhi zlo zhi", m), with the `walls` lines, the
/// `insertion` lines (template `pdd`) and `files` written next to the deck: one insertion
/// step, then 150 000 steps of 2e-11 s. Returns the sub-spheres after insertion and at
/// the end.
fn two_sphere_body_run(
    exe: &std::path::Path,
    lp: &LiggghtsParams,
    domain: &str,
    walls: &str,
    insertion: &str,
    files: &[(&str, String)],
) -> (Vec<[f64; 8]>, Vec<[f64; 8]>) {
    let dir = tempfile::tempdir().unwrap();
    // materials.in (the decks' `edinburgh` contacts and switches) comes with the golden deck.
    let g = GoldenParams {
        diameter_1_m: 10e-6,
        diameter_2_m: 10e-6,
        gap_m: 1e-9,
        speed_m_s: 0.01,
        load_steps: 1,
        unload_steps: 1,
        dump_every: 1,
    };
    deck::write_golden(lp, &g, dir.path()).unwrap();
    for (name, text) in files {
        std::fs::write(dir.path().join(name), text).unwrap();
    }
    let rho = lp.particle.density_kg_m3;
    let (v, i) = ghost_union_volume_inertia();
    let dump = |file: &str| {
        format!(
            "write_dump all custom {file} id x y z vx vy vz mass modify format \
             \"%d %.17g %.17g %.17g %.17g %.17g %.17g %.17g\"\n"
        )
    };
    let deck = format!(
        "atom_style granular\natom_modify map array\nboundary p p f\nnewton off\n\
         communicate single vel yes\nunits si\nhard_particles yes\n\
         region domain block {domain} units box\ncreate_box 3 domain\n\
         neighbor 5e-7 bin\nneigh_modify delay 0\ninclude materials.in\ntimestep 2e-11\n\
         {walls}\
         fix pts1 all particletemplate/multisphere 89303 atom_type 1 density constant {rho:e} \
         volume_limit 1e-20 nspheres 2 ntry 1000000 spheres -{c:e} 0 0 {r:e} {c:e} 0 0 {r:e} \
         type 1 mass {m:e} inertia_tensor {ixx:e} 0 0 {iyy:e} 0 {iyy:e} use_density\n\
         fix pdd all particledistribution/discrete/numberbased 15485863 1 pts1 1.0\n\
         fix ms all multisphere\n\
         {insertion}\
         run 1\n{}run 150000\n{}",
        dump("start.dump"),
        dump("end.dump"),
        c = GHOST_C,
        r = GHOST_R,
        m = rho * v,
        ixx = rho * i[0],
        iyy = rho * i[1],
    );
    std::fs::write(dir.path().join("in.deck"), deck).unwrap();
    let cmd = ExternalCommand::new(exe, dir.path(), dir.path().join("log.txt"))
        .args(["-in", "in.deck"])
        .envs(tools::liggghts_env());
    runner::run(&cmd, &mut |_| {}).unwrap();
    let read = |f: &str| ghost_rows(&read_dump(&dir.path().join(f)).unwrap().pop().unwrap());
    (read("start.dump"), read("end.dump"))
}

/// The native template of the 2-sphere body of the ghost-mass and plate checks.
fn two_sphere_body_template() -> calsim::dem::bodies::Template {
    let (v, i) = ghost_union_volume_inertia();
    calsim::dem::bodies::Template {
        spheres: vec![
            ([-GHOST_C, 0.0, 0.0], GHOST_R),
            ([GHOST_C, 0.0, 0.0], GHOST_R),
        ],
        volume_m3: v,
        inertia_per_density_m5: i,
        semi_axes_m: [GHOST_C + GHOST_R, GHOST_R, GHOST_R],
        bounding_radius_m: GHOST_C + GHOST_R,
        clump: true,
    }
}

/// The native compat engine on the same collision, from LIGGGHTS' state after insertion
/// (`start`: body centre = mean of its two sub-spheres, no spin), 150 000 steps.
/// Returns each sub-sphere's velocity at the end.
fn native_two_clump_collision(case: &calsim::case::Case, start: &[[f64; 8]]) -> Vec<[f64; 3]> {
    use calsim::dem::system::System;
    let mut p = calsim::dem::DemParams::from_case(case);
    p.gravity_m_s2 = 0.0;
    p.box_side_m = 100e-6;
    assert!(p.liggghts_compat && !p.bonds.enabled);
    let t = two_sphere_body_template();
    let mut sys = System::new(&p, 2e-11, 1e-4);
    sys.gravity = 0.0;
    sys.set_skin(5e-7);
    for b in start.chunks(2) {
        let mid = |k: usize| 0.5 * (b[0][k] + b[1][k]);
        // Sub-sphere 2 may sit across the boundary from sub-sphere 1: unwrap it first.
        let dx = b[1][1] - b[0][1];
        let x = b[0][1] + 0.5 * (dx - 1e-4 * (dx / 1e-4).round());
        sys.add_body(
            &t,
            [x, mid(2), mid(3)],
            [1.0, 0.0, 0.0, 0.0],
            [mid(4), mid(5), mid(6)],
            [0.0; 3],
        );
    }
    for _ in 0..150_000 {
        sys.step();
    }
    sys.bodies.avel.clone()
}

/// Parity 6c: LIGGGHTS 3.8 damps a clump contact across the periodic x boundary (through
/// a ghost image) exactly as one inside the box, every `fix multisphere` sub-sphere
/// carries its body's mass as `rmass`, and the native compat engine gives the same
/// collision. So `pair_gran`'s int cast of the ghost `mass_rigid` (`src/pair_gran.cpp`,
/// `unpack_comm`) plays no part: that array is filled only under a `fix rigid`, which the
/// decks do not use, and the fallback `rmass` is the body mass anyway. The native compat
/// m* = M_i M_j / (M_i + M_j) is what LIGGGHTS uses on both sides of such a contact.
#[test]
fn liggghts_clump_contact_across_periodic_boundary_matches_interior() {
    let name = "liggghts_clump_contact_across_periodic_boundary_matches_interior";
    let Some(exe) = tools::require_or_skip("liggghts", name) else {
        return;
    };
    let case = ellipsoid_case(None);
    let lp = LiggghtsParams::from_case(&case).unwrap();
    // Interior: the touching sub-spheres meet near x = 42.5 µm. Across the boundary:
    // body 1 at 87.5 µm, body 2 at 12.5 µm; they meet at x = 100 µm ≡ 0 through ghosts.
    let (start_in, inside) = two_clump_collision(&exe, &lp, 30.0, 55.0);
    let (start_across, across) = two_clump_collision(&exe, &lp, 87.5, 12.5);
    assert_eq!(inside.len(), 4);
    let rho = lp.particle.density_kg_m3;
    let body_mass = rho * ghost_union_volume_inertia().0;
    let sphere_mass = rho * 4.0 / 3.0 * std::f64::consts::PI * GHOST_R.powi(3);
    let mut dv = 0.0f64;
    for (a, b) in inside.iter().zip(&across) {
        assert_eq!(a[0], b[0]);
        assert!(
            (a[7] / body_mass - 1.0).abs() < 1e-12,
            "rmass {} vs body {body_mass}",
            a[7]
        );
        dv = (4..7).map(|k| (a[k] - b[k]).abs()).fold(dv, f64::max);
    }
    let sum = |v: &[[f64; 8]]| v.iter().map(|r| r[4]).sum::<f64>();
    let native_in = native_two_clump_collision(&case, &start_in);
    let native_across = native_two_clump_collision(&case, &start_across);
    // Largest velocity-component difference (x: the impact; y, z: the tangential and
    // rolling response to the oblique offsets of the insertion).
    let dn = |n: &[[f64; 3]], l: &[[f64; 8]]| {
        n.iter()
            .zip(l)
            .flat_map(|(a, b)| (0..3).map(move |k| (a[k] - b[4 + k]).abs()))
            .fold(0.0f64, f64::max)
    };
    let (dn_in, dn_across) = (dn(&native_in, &inside), dn(&native_across, &across));
    eprintln!(
        "rmass {:.6e} kg (body {body_mass:.6e}, one sphere {sphere_mass:.6e}); LIGGGHTS \
         max |v inside − v across| (any component) = {dv:.3e} m/s, Σvx {:.12} / {:.12} m/s; \
         native − LIGGGHTS max |Δv| (any component) {dn_in:.3e} (inside) / {dn_across:.3e} (across) m/s\n\
         v LIGGGHTS inside {:?}\nv native inside {native_in:?}",
        inside[0][7],
        sum(&inside),
        sum(&across),
        inside.iter().map(|r| [r[4], r[5], r[6]]).collect::<Vec<_>>(),
    );
    // The bodies collided (body 2 = ids 3, 4 moves).
    assert!(inside[2][4] > 1.0 && inside[0][4] > 1.0, "{inside:?}");
    // Momentum conserved in both runs (equal masses, symmetric bodies: Σvx = 2·5 m/s), and
    // the two runs agree. A damping m*(M, m_sub) on one side would give the two bodies
    // unequal damping impulses (γ_n ∝ √m*: 18 % apart), far outside both bounds.
    assert!((sum(&inside) - 10.0).abs() < 1e-6 && (sum(&across) - 10.0).abs() < 1e-6);
    assert!(dv < 1e-6 * 5.0, "inside {inside:?} across {across:?}");
    // The native compat engine, same start state: 1e-6 of the impact speed.
    assert!(
        dn_in.max(dn_across) < 1e-6 * 5.0,
        "native {native_in:?} / {native_across:?}"
    );
}

/// LIGGGHTS run of the wall check: one 2-sphere body (as the ghost-mass check) dropped
/// at (1, 0, −5) m/s onto the fixed bottom mesh plate (aluminium, type 2) in a
/// 200 µm periodic box, 150 000 steps of 2e-11 s. Sub-spheres after insertion and at the end.
fn clump_on_plate(exe: &std::path::Path, lp: &LiggghtsParams) -> (Vec<[f64; 8]>, Vec<[f64; 8]>) {
    let walls = format!(
        "fix bottom all mesh/surface file bottom.stl type 2\n\
         fix wall all wall/gran {} mesh n_meshes 1 meshes bottom {}\n",
        deck::CONTACT_MODEL,
        deck::switches(lp)
    );
    let insertion =
        "region r1 block 90e-6 110e-6 90e-6 110e-6 -3e-6 21e-6 units box volume_limit 1e-30\n\
         fix ins1 all insert/pack seed 32452843 distributiontemplate pdd insert_every once \
         overlapcheck yes all_in yes vel constant 1 0 -5 particles_in_region 1 region r1\n";
    let stl = deck::plate_stl("bottom", 0.0, 0.0, 2e-4, 0.0);
    two_sphere_body_run(
        exe,
        lp,
        "0 2e-4 0 2e-4 -1e-5 1e-4",
        &walls,
        insertion,
        &[("bottom.stl", stl)],
    )
}

/// Parity 6c, the plate side of a clump: the body of the ghost-mass check dropped onto
/// LIGGGHTS' bottom mesh plate and onto the native bottom plate from the same start state.
/// Both damp with the body mass (`fix_wall_gran_base.h`: `rmass`, no `fix rigid`), so the
/// rebound (heavily over-damped: vz ≈ 2.3e-3 m/s after an impact at 5 m/s) must agree.
#[test]
fn clump_on_plate_native_matches_liggghts() {
    let Some(exe) = tools::require_or_skip("liggghts", "clump_on_plate_native_matches_liggghts")
    else {
        return;
    };
    let case = ellipsoid_case(None);
    let lp = LiggghtsParams::from_case(&case).unwrap();
    let (start, end) = clump_on_plate(&exe, &lp);
    use calsim::dem::system::System;
    let mut p = calsim::dem::DemParams::from_case(&case);
    p.gravity_m_s2 = 0.0;
    p.box_side_m = 200e-6;
    let t = two_sphere_body_template();
    let mut sys = System::new(&p, 2e-11, 1.0);
    sys.gravity = 0.0;
    sys.set_skin(5e-7);
    let mid = |k: usize| 0.5 * (start[0][k] + start[1][k]);
    sys.add_body(
        &t,
        [mid(1), mid(2), mid(3)],
        [1.0, 0.0, 0.0, 0.0],
        [mid(4), mid(5), mid(6)],
        [0.0; 3],
    );
    for _ in 0..150_000 {
        sys.step();
    }
    let mut d = 0.0f64;
    for (a, b) in sys.bodies.avel.iter().zip(&end) {
        for k in 0..3 {
            d = d.max((a[k] - b[4 + k]).abs());
        }
    }
    eprintln!(
        "start z {:e}; LIGGGHTS end v {:?}\nnative end v {:?}\nmax |Δv| {d:e} m/s",
        mid(3),
        end.iter().map(|r| [r[4], r[5], r[6]]).collect::<Vec<_>>(),
        sys.bodies.avel
    );
    assert!(end[0][6] > 0.0, "the body bounced: {end:?}");
    // 1e-6 of the impact speed: 0.2 % of the rebound speed (a wrong m* changes it by O(1)).
    assert!(d < 1e-6 * 5.0, "max |Δv| {d:e} m/s");
}
