//! The 6c bed shared by the DEM parity checks (tests/dem_parity.rs) and studies
//! (tests/dem_parity_studies.rs): the `ellipsoid-12um` preset under the like-for-like model
//! ([`ellipsoid_case`]), its LIGGGHTS parameters and cached LIGGGHTS run
//! ([`ellipsoid_liggghts`], [`ellipsoid_liggghts_run`]), the porosity and kinetic energies
//! of its packings ([`bed_porosity`], [`kinetic_energies`]), the minimum-image distance in
//! its periodic box ([`periodic_distance`]) and values in scientific notation ([`sci`]).

use calsim::engine::liggghts::LiggghtsParams;

/// The 6c case: the `ellipsoid-12um` preset (55 9-sphere ellipsoids, short axis 12 µm,
/// aspect 1.5, 50 µm box, about four particles across) under the like-for-like model,
/// plate at 2 m/s (speed_scale 200, as 6b), the plate force recorded every 200 steps.
/// `seed` is the case's insertion seed (`case.seed`, which `LiggghtsParams::from_case`
/// turns into LIGGGHTS' insertion primes); `None` keeps the preset's (1): the CI bed.
pub fn ellipsoid_case(seed: Option<u64>) -> calsim::case::Case {
    let mut case = calsim::case::presets::preset_case("ellipsoid-12um").unwrap();
    if let Some(s) = seed {
        case.seed = s;
    }
    case.dem.speed_scale = 200.0;
    case.dem.output_every = 200;
    calsim::workflow::crossval::like_for_like_case(&case).unwrap()
}

/// LIGGGHTS parameters of [`ellipsoid_case`] with test-speed settling: a fast fall
/// from a dense column (as tests/liggghts_bed.rs), settling capped.
pub fn ellipsoid_liggghts(case: &calsim::case::Case) -> LiggghtsParams {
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
pub fn ellipsoid_liggghts_run(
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
pub fn bed_porosity(pk: &calsim::model::Packing, body_volume_m3: f64) -> f64 {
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
pub fn kinetic_energies(pk: &calsim::model::Packing, case: &calsim::case::Case) -> (f64, f64) {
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

/// Minimum-image distance between two points of a packing periodic in x and y.
pub fn periodic_distance(a: [f64; 3], b: [f64; 3], l: f64) -> f64 {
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

/// Values as `a / b / …` in scientific notation.
pub fn sci(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:.5e}"))
        .collect::<Vec<_>>()
        .join(" / ")
}
