//! Parity of the native DEM with LIGGGHTS 3.8 (docs/dem.md): the checks CI runs. The
//! research studies on the 6c bed are tests/dem_parity_studies.rs.
//!
//! - 6a, the contact units: [`native_compat_matches_liggghts_constant_adhesive_stiffness`],
//!   [`native_compat_matches_liggghts_without_adhesion`].
//! - 6b, one settled sphere bed calendered by both engines:
//!   [`same_settled_bed_calendered_by_both_engines`].
//! - 6c, multi-sphere clumps: a LIGGGHTS bed calendered by both engines
//!   ([`multisphere_bed_from_liggghts_calendered_by_both_engines`]), a clump contact across
//!   the periodic boundary ([`liggghts_clump_contact_across_periodic_boundary_matches_interior`])
//!   and a clump on the plate ([`clump_on_plate_native_matches_liggghts`]).
//!
//! 6a: two 10 µm NMC spheres, sphere 2 driven into sphere 1 at 0.01 m/s and pulled back
//! (the LIGGGHTS engine's golden deck, `deck::write_golden`). For every dumped frame
//! the native `EepaNormal` in `liggghts_compat` mode is evaluated on the same overlap
//! and approach rate, in order (so its history follows the same path), and must give
//! LIGGGHTS' force within 1e-6 of the peak force.
//!
//! Every check needs `liggghts` (skips with a printed reason, fails under
//! CALSIM_REQUIRE_EXTERNAL=1).

mod common;

use calsim::dem::contact::{
    ContactKinematics, ContactModel, EepaNormal, PairForces, PairHistory, PairMaterial,
};
use calsim::dem::params::{ContactParams, Material};
use calsim::engine::liggghts::deck::{self, GoldenParams};
use calsim::engine::liggghts::{AdhesionModel, LiggghtsParams};
use calsim::engine::runner::{self, ExternalCommand};
use calsim::engine::tools;
use calsim::io::liggghts_dump::read_dump;
use common::ellipsoid_bed::{
    bed_porosity, ellipsoid_case, ellipsoid_liggghts, ellipsoid_liggghts_run, kinetic_energies,
    periodic_distance, sci,
};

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
/// an ensemble of beds instead: `multisphere_ensemble` (tests/dem_parity_studies.rs).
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
