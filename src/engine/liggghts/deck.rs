//! Rendering the LIGGGHTS input: decks (tera templates in `templates/liggghts/`),
//! plate meshes (ASCII STL), a LIGGGHTS data file of a given packing, `Allrun`.
//!
//! Files written into the case directory:
//! - `materials.in`: materials (seed Table 1) and the `edinburgh` contact model (eq. 3–10);
//! - `in.settle`: insertion + settling, then `include in.calender`;
//! - `in.calender`: the top plate on the bed, moving down, a snapshot per degree;
//! - `in.calender_from` + `settled.data`: calendering of a given settled packing;
//! - `bottom.stl`, `top.stl`: the plates (two triangles each, spanning the periodic box);
//! - `Allrun`; `post/` receives the dumps and `pressure.txt`.

use super::params::{AdhesionModel, LiggghtsParams, ParticleShape};
use crate::model::Packing;
use crate::{Error, Result};
use std::fmt::Write as _;
use std::path::Path;

const HEADER: &str = include_str!("../../../templates/liggghts/header.in.tera");
const MATERIALS: &str = include_str!("../../../templates/liggghts/materials.in.tera");
const SETTLE: &str = include_str!("../../../templates/liggghts/settle.in.tera");
const CALENDER: &str = include_str!("../../../templates/liggghts/calender.in.tera");
const CALENDER_FROM: &str = include_str!("../../../templates/liggghts/calender_from.in.tera");
const ALLRUN: &str = include_str!("../../../templates/liggghts/Allrun.tera");
const GOLDEN: &str = include_str!("../../../templates/liggghts/golden.in.tera");

/// The deck LIGGGHTS is started with for a full run.
pub const SETTLE_DECK: &str = "in.settle";
/// The deck for calendering a given packing.
pub const CALENDER_FROM_DECK: &str = "in.calender_from";

/// The contact model words of every `pair_style gran` and `fix wall/gran` line (the
/// `edinburgh` switches follow them). Rolling: `epsd2`, a rolling spring k_t R*² limited
/// to μ_r |F_n| R* (`rolling_model_epsd2.h`); not `cdt`, whose limit μ_r k_n δ R* uses
/// `edinburgh`'s k_n in N/m^1.5 and is therefore μ_r |F_n| R* / √δ (docs/liggghts.md).
pub const CONTACT_MODEL: &str = "model edinburgh tangential history rolling_friction epsd2";

fn tera() -> Result<tera::Tera> {
    let mut t = tera::Tera::default();
    t.autoescape_on(vec![]);
    t.add_raw_templates(vec![
        ("header", HEADER),
        ("materials", MATERIALS),
        ("settle", SETTLE),
        ("calender", CALENDER),
        ("calender_from", CALENDER_FROM),
        ("allrun", ALLRUN),
        ("golden", GOLDEN),
    ])
    .map_err(|e| Error::stage("dem", format!("LIGGGHTS templates: {e}")))?;
    Ok(t)
}

fn render(t: &tera::Tera, name: &str, ctx: &tera::Context) -> Result<String> {
    t.render(name, ctx).map_err(|e| {
        let mut msg = format!("rendering LIGGGHTS template {name}: {e}");
        let mut src = std::error::Error::source(&e);
        while let Some(s) = src {
            let _ = write!(msg, ": {s}");
            src = s.source();
        }
        Error::stage("dem", msg)
    })
}

fn write(dir: &Path, name: &str, text: &str) -> Result<()> {
    let p = dir.join(name);
    std::fs::write(&p, text).map_err(|e| Error::io(&p, e))
}

/// Shortest text that reads back as the same f64.
pub fn num(x: f64) -> String {
    format!("{x:e}")
}

/// Degree as written in file names (`10`, `12.5`).
pub fn degree_label(d: f64) -> String {
    crate::model::format_degree(d)
}

/// A 3×3 per-type-pair matrix for types 1 (particle), 2 (bottom), 3 (top).
fn pair_matrix(pp: f64, bottom: f64, top: f64) -> String {
    let m = [[pp, bottom, top], [bottom, pp, pp], [top, pp, pp]];
    m.iter()
        .flatten()
        .map(|v| num(*v))
        .collect::<Vec<_>>()
        .join(" ")
}

/// The `edinburgh` switches (they must end the pair_style / wall line).
pub fn switches(p: &LiggghtsParams) -> String {
    let td = if p.tangential_damping { "on" } else { "off" };
    match p.eepa.adhesion {
        // fixKc on + limitForce on zeroes the adhesion (LIGGGHTS' limit check sees
        // the outer k_adh = 0), so the constant-stiffness form needs limitForce off.
        AdhesionModel::ConstantStiffness { .. } => {
            format!("fixKc on limitForce off tangential_damping {td}")
        }
        AdhesionModel::SurfaceEnergy => format!("limitForce on tangential_damping {td}"),
    }
}

fn base_context(p: &LiggghtsParams) -> tera::Context {
    let mut c = tera::Context::new();
    c.insert("version", crate::VERSION);
    c.insert("name", &p.name);
    c.insert("switches", &switches(p));
    c.insert("contact_model", CONTACT_MODEL);
    c.insert("dt", &num(p.timestep_s));
    c.insert("output_every", &p.output_every);
    c
}

/// `materials.in`.
pub fn materials_in(p: &LiggghtsParams) -> Result<String> {
    let (a, b, t) = (&p.particle, &p.bottom_plate, &p.top_plate);
    let e = &p.eepa;
    let mut c = base_context(p);
    c.insert("E1", &num(a.youngs_modulus_pa));
    c.insert("E2", &num(b.youngs_modulus_pa));
    c.insert("E3", &num(t.youngs_modulus_pa));
    c.insert("nu1", &num(a.poisson_ratio));
    c.insert("nu2", &num(b.poisson_ratio));
    c.insert("nu3", &num(t.poisson_ratio));
    c.insert(
        "e_matrix",
        &pair_matrix(a.restitution, b.restitution, t.restitution),
    );
    c.insert(
        "mu_matrix",
        &pair_matrix(a.friction, b.friction, t.friction),
    );
    c.insert(
        "mur_matrix",
        &pair_matrix(a.rolling_friction, b.rolling_friction, t.rolling_friction),
    );
    let k2k1 = 1.0 / (1.0 - e.plasticity_ratio);
    c.insert("plasticity_ratio", &num(e.plasticity_ratio));
    c.insert("k2k1_matrix", &pair_matrix(k2k1, k2k1, k2k1));
    let kadh = match e.adhesion {
        AdhesionModel::ConstantStiffness { ratio } => ratio,
        AdhesionModel::SurfaceEnergy => 0.0,
    };
    c.insert("kadh_matrix", &pair_matrix(kadh, kadh, kadh));
    c.insert("n", &num(e.overlap_exponent));
    c.insert("x", &num(e.adhesion_exponent));
    let f0 = e.pull_off_force_n;
    c.insert("f0_matrix", &pair_matrix(f0, f0, f0));
    let g = e.surface_energy_j_m2;
    c.insert("gamma_matrix", &pair_matrix(g, g, g));
    render(&tera()?, "materials", &c)
}

/// ASCII STL of a horizontal plate at height `z` covering `[x0, x0+l] × [y0, y0+l]`.
pub fn plate_stl(name: &str, x0: f64, y0: f64, l: f64, z: f64) -> String {
    let v = [
        [x0, y0, z],
        [x0 + l, y0, z],
        [x0 + l, y0 + l, z],
        [x0, y0 + l, z],
    ];
    let mut s = format!("solid {name}\n");
    for tri in [[0, 1, 2], [0, 2, 3]] {
        s.push_str(" facet normal 0 0 1\n  outer loop\n");
        for i in tri {
            // LIGGGHTS' STL reader misreads exponent notation: plain decimals
            // (Rust's `{}` is the shortest round-trip decimal, never exponent).
            let _ = writeln!(s, "   vertex {} {} {}", v[i][0], v[i][1], v[i][2]);
        }
        s.push_str("  endloop\n endfacet\n");
    }
    let _ = writeln!(s, "endsolid {name}");
    s
}

/// Dump columns and the matching `dump_modify format` string.
fn dump_columns(p: &LiggghtsParams) -> (String, String) {
    let clump = matches!(p.shape, ParticleShape::Ellipsoid { .. });
    let mut cols = "id type radius x y z vx vy vz".to_string();
    let mut fmt = "%d %d %.17g %.17g %.17g %.17g %.17g %.17g %.17g".to_string();
    if clump {
        // Body id, and the spin (LIGGGHTS gives every sub-sphere its body's ω):
        // a settled bed handed to the native engine carries it along.
        cols.push_str(" mol omegax omegay omegaz");
        fmt.push_str(" %d %.17g %.17g %.17g");
    }
    (cols, fmt)
}

/// The calendering part shared by both entry decks.
fn calender_in(p: &LiggghtsParams, t: &tera::Tera) -> Result<String> {
    let mut c = base_context(p);
    let (cols, fmt) = dump_columns(p);
    c.insert("dump_columns", &cols);
    c.insert("dump_format", &fmt);
    c.insert("v", &num(p.plate_speed_m_s));
    c.insert("g", &num(p.gravity_m_s2));
    c.insert("z_bottom", &num(0.0));
    c.insert("z0_expr", "${zt}");
    c.insert("history_every", &p.history_every);
    c.insert("deg0", &degree_label(p.degrees_pct[0]));
    let degrees: Vec<serde_json::Value> = p.degrees_pct[1..]
        .iter()
        .map(|d| serde_json::json!({ "label": degree_label(*d), "frac": num(d / 100.0) }))
        .collect();
    let last = p.degrees_pct.last().copied().unwrap_or(0.0) / 100.0;
    c.insert("last_frac", &num(last));
    c.insert("degrees", &degrees);
    c.insert("drop_history", &p.drop_settling_contact_history);
    render(t, "calender", &c)
}

/// Geometry of the domain: (z_lo, z_hi, insertion z_lo, insertion z_hi).
pub fn domain_heights(p: &LiggghtsParams) -> Result<(f64, f64, f64, f64)> {
    let l = p.box_side_m;
    let mut v_bound = 0.0;
    let mut r_max: f64 = 0.0;
    for s in &p.sizes {
        let r = p.bounding_radius_m(s.diameter_m)?;
        r_max = r_max.max(r);
        v_bound += s.count as f64 * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    }
    // Insertion region holding the bounding spheres at `insertion_solid_fraction`.
    let ins_lo = 0.5 * r_max;
    let ins_h = (v_bound / (l * l * p.insertion_solid_fraction)).max(4.0 * r_max);
    let ins_hi = ins_lo + ins_h;
    let zhi = if p.domain_height_m > 0.0 {
        if p.domain_height_m < ins_hi + r_max {
            return Err(Error::Usage(format!(
                "box height {} m is too small for {} particles: needs at least {} m (set box.height_um = 0 for automatic)",
                p.domain_height_m,
                p.count(),
                ins_hi + r_max
            )));
        }
        p.domain_height_m
    } else {
        ins_hi + 2.0 * r_max
    };
    Ok((-2.0 * r_max, zhi, ins_lo, ins_hi))
}

/// LIGGGHTS seeds must be primes above 10000: the n-th prime after 10007 + seed·97.
fn prime_seed(seed: u64, k: u64) -> u64 {
    let mut n = 10_007 + (seed.wrapping_mul(97).wrapping_add(k * 7919)) % 1_000_000_000;
    loop {
        if is_prime(n) {
            return n;
        }
        n += 1;
    }
}

fn is_prime(n: u64) -> bool {
    if n < 2 {
        return false;
    }
    let mut i = 2;
    while i * i <= n {
        if n % i == 0 {
            return false;
        }
        i += 1;
    }
    true
}

/// Template fix lines for each size class, and their number weights.
fn particle_templates(p: &LiggghtsParams) -> Result<(Vec<String>, Vec<String>)> {
    let rho = p.particle.density_kg_m3;
    let total = p.count() as f64;
    let mut lines = Vec::new();
    let mut weights = Vec::new();
    for (i, s) in p.sizes.iter().enumerate() {
        let id = format!("pts{}", i + 1);
        let seed = prime_seed(p.seed, 10 + i as u64);
        match p.clump(s.diameter_m)? {
            None => lines.push(format!(
                "fix {id} all particletemplate/sphere {seed} atom_type 1 density constant {} radius constant {} volume_limit 1e-20",
                num(rho),
                num(0.5 * s.diameter_m)
            )),
            Some(c) => {
                let spheres: Vec<String> = c
                    .spheres
                    .iter()
                    .map(|q| {
                        format!(
                            "{} {} {} {}",
                            num(q.offset_m[0]),
                            num(q.offset_m[1]),
                            num(q.offset_m[2]),
                            num(q.radius_m)
                        )
                    })
                    .collect();
                let inertia = c.inertia_per_density_m5.map(|v| v * rho);
                lines.push(format!(
                    "# ellipsoid d = {} m, aspect {}: {} spheres (calsim ClumpLayout, volume error {:.3e}); mass and principal inertia from the clump's union, long axis = body x\nfix {id} all particletemplate/multisphere {seed} atom_type 1 density constant {} volume_limit 1e-20 nspheres {} ntry 1000000 spheres {} type {} mass {} inertia_tensor {} 0 0 {} 0 {} use_density",
                    num(s.diameter_m),
                    num(c.semi_axes_m[0] / c.semi_axes_m[1]),
                    c.spheres.len(),
                    c.volume_error,
                    num(rho),
                    c.spheres.len(),
                    spheres.join(" "),
                    i + 1,
                    num(rho * c.clump_volume_m3),
                    num(inertia[0]),
                    num(inertia[1]),
                    num(inertia[2])
                ));
            }
        }
        weights.push(id);
        weights.push(num(s.count as f64 / total));
    }
    Ok((lines, weights))
}

/// Kinetic-energy threshold ending the settling (J): ratio · N · m̄ · g_settle · d̄.
pub fn settle_ke_limit(p: &LiggghtsParams) -> Result<f64> {
    let n = p.count() as f64;
    let mut m_sum = 0.0;
    let mut d_sum = 0.0;
    for s in &p.sizes {
        m_sum += s.count as f64 * p.particle.density_kg_m3 * p.particle_volume_m3(s.diameter_m)?;
        d_sum += s.count as f64 * s.diameter_m;
    }
    Ok(p.settle_energy_ratio * n * (m_sum / n) * p.settle_gravity_m_s2 * (d_sum / n))
}

fn write_common(p: &LiggghtsParams, dir: &Path, deck: &str) -> Result<tera::Tera> {
    std::fs::create_dir_all(dir.join("post")).map_err(|e| Error::io(dir.join("post"), e))?;
    let t = tera()?;
    write(dir, "materials.in", &materials_in(p)?)?;
    let o = p.origin_xy_m();
    write(
        dir,
        "bottom.stl",
        &plate_stl("bottom", o, o, p.box_side_m, 0.0),
    )?;
    // Written at z = 0; the calender deck moves it onto the bed top.
    write(dir, "top.stl", &plate_stl("top", o, o, p.box_side_m, 0.0))?;
    write(dir, "in.calender", &calender_in(p, &t)?)?;
    let mut c = base_context(p);
    c.insert("deck", deck);
    let allrun = render(&t, "allrun", &c)?;
    write(dir, "Allrun", &allrun)?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let path = dir.join("Allrun");
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755))
            .map_err(|e| Error::io(&path, e))?;
    }
    Ok(t)
}

/// Write the full settle + calender case into `dir`.
pub fn write_case(p: &LiggghtsParams, dir: &Path) -> Result<()> {
    p.validate()?;
    let t = write_common(p, dir, SETTLE_DECK)?;
    let (zlo, zhi, ins_lo, ins_hi) = domain_heights(p)?;
    let o = p.origin_xy_m();
    let l = p.box_side_m;
    let mut c = base_context(p);
    let (cols, fmt) = dump_columns(p);
    c.insert("dump_columns", &cols);
    c.insert("dump_format", &fmt);
    c.insert("offset", &num(p.xy_offset_m));
    c.insert("x0", &num(o));
    c.insert("x1", &num(o + l));
    c.insert("y0", &num(o));
    c.insert("y1", &num(o + l));
    c.insert("zlo", &num(zlo));
    c.insert("zhi", &num(zhi));
    c.insert("ins_lo", &num(ins_lo));
    c.insert("ins_hi", &num(ins_hi));
    c.insert("skin", &num(skin(p)?));
    c.insert("g_settle", &num(p.settle_gravity_m_s2));
    let (templates, weights) = particle_templates(p)?;
    c.insert("n_templates", &p.sizes.len());
    c.insert("templates", &templates);
    c.insert("weights", &weights);
    c.insert("seed_dist", &prime_seed(p.seed, 1));
    c.insert("seed_ins", &prime_seed(p.seed, 2));
    c.insert("clump", &matches!(p.shape, ParticleShape::Ellipsoid { .. }));
    c.insert("v_ins", &num(p.insertion_speed_m_s));
    c.insert("count", &p.count());
    c.insert("ke_limit", &num(settle_ke_limit(p)?));
    c.insert("settle_energy_ratio", &num(p.settle_energy_ratio));
    c.insert("settle_check_every", &p.settle_check_every);
    c.insert("max_settle_steps", &p.max_settle_steps);
    c.insert(
        "max_checks",
        &(p.max_settle_steps / p.settle_check_every).max(1),
    );
    write(dir, SETTLE_DECK, &render(&t, "settle", &c)?)
}

/// Neighbour skin: 10 % of the smallest sphere diameter.
fn skin(p: &LiggghtsParams) -> Result<f64> {
    Ok(0.2 * p.min_sphere_radius_m()?)
}

/// Write a case that calenders the given settled packing (spheres only).
pub fn write_calender_from(p: &LiggghtsParams, settled: &Packing, dir: &Path) -> Result<()> {
    p.validate()?;
    if !settled.bodies.is_empty() {
        return Err(Error::NotBuilt {
            what: "calendering a given packing of multi-sphere bodies with LIGGGHTS (read_data cannot create fix multisphere bodies)".into(),
            hint: "calender multi-sphere packings with the native engine (--dem native)".into(),
        });
    }
    let t = write_common(p, dir, CALENDER_FROM_DECK)?;
    let o = p.origin_xy_m();
    let l = p.box_side_m;
    if (settled.box_m[0] - l).abs() > 1e-9 * l || (settled.box_m[1] - l).abs() > 1e-9 * l {
        return Err(Error::Usage(format!(
            "settled packing box {:?} m does not match the case box side {l} m",
            settled.box_m
        )));
    }
    let r_max = settled
        .spheres
        .iter()
        .map(|s| s.radius_m)
        .fold(0.0, f64::max);
    let z_top = settled
        .spheres
        .iter()
        .map(|s| s.position_m[2] + s.radius_m)
        .fold(0.0, f64::max);
    let zhi = z_top + 4.0 * r_max;
    let mut data = format!(
        "LIGGGHTS data file written by calsim {}: settled packing ({} engine, {} spheres)\n\n{} atoms\n3 atom types\n\n{} {} xlo xhi\n{} {} ylo yhi\n{} {} zlo zhi\n\nAtoms\n\n",
        crate::VERSION,
        settled.engine,
        settled.spheres.len(),
        settled.spheres.len(),
        num(o),
        num(o + l),
        num(o),
        num(o + l),
        num(-2.0 * r_max),
        num(zhi)
    );
    for (i, s) in settled.spheres.iter().enumerate() {
        let wrap = |x: f64| x.rem_euclid(l) + o;
        // atom-ID atom-type diameter density x y z (atom_style granular)
        let _ = writeln!(
            data,
            "{} 1 {} {} {} {} {}",
            i + 1,
            num(2.0 * s.radius_m),
            num(p.particle.density_kg_m3),
            num(wrap(s.position_m[0])),
            num(wrap(s.position_m[1])),
            num(s.position_m[2])
        );
    }
    // The packing's velocities (spins zero), as the native engine's `calender_from`
    // starts from them: without this section LIGGGHTS would start the bed at rest.
    data.push_str("\nVelocities\n\n");
    for (i, s) in settled.spheres.iter().enumerate() {
        // atom-ID vx vy vz wx wy wz (atom_style granular)
        let v = s.velocity_m_s;
        let _ = writeln!(
            data,
            "{} {} {} {} 0 0 0",
            i + 1,
            num(v[0]),
            num(v[1]),
            num(v[2])
        );
    }
    write(dir, "settled.data", &data)?;
    let mut c = base_context(p);
    let (cols, fmt) = dump_columns(p);
    c.insert("dump_columns", &cols);
    c.insert("dump_format", &fmt);
    c.insert("skin", &num(skin(p)?));
    c.insert("g", &num(p.gravity_m_s2));
    write(dir, CALENDER_FROM_DECK, &render(&t, "calender_from", &c)?)
}

/// Parameters of the golden two-particle deck.
#[derive(Debug, Clone, PartialEq)]
pub struct GoldenParams {
    pub diameter_1_m: f64,
    pub diameter_2_m: f64,
    /// Initial surface gap, m.
    pub gap_m: f64,
    /// Driving speed of sphere 2, m/s.
    pub speed_m_s: f64,
    /// Steps pressing in, then steps pulling out.
    pub load_steps: u64,
    pub unload_steps: u64,
    pub dump_every: u64,
}

/// Write the golden two-particle deck (`in.golden`, `materials.in`) for `p`'s
/// particle material and EEPA parameters.
pub fn write_golden(p: &LiggghtsParams, g: &GoldenParams, dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let t = tera()?;
    write(dir, "materials.in", &materials_in(p)?)?;
    let mut c = base_context(p);
    c.insert("skin", &num(0.1 * g.diameter_1_m.min(g.diameter_2_m)));
    c.insert("d1", &num(g.diameter_1_m));
    c.insert("d2", &num(g.diameter_2_m));
    c.insert(
        "x2",
        &num(0.5 * (g.diameter_1_m + g.diameter_2_m) + g.gap_m),
    );
    c.insert("rho", &num(p.particle.density_kg_m3));
    c.insert("v", &num(g.speed_m_s));
    c.insert("n_load", &g.load_steps);
    c.insert("n_unload", &g.unload_steps);
    c.insert("every", &g.dump_every);
    write(dir, "in.golden", &render(&t, "golden", &c)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decks_render() {
        let d = tempfile::tempdir().unwrap();
        let p = LiggghtsParams::defaults();
        write_case(&p, d.path()).unwrap();
        let settle = std::fs::read_to_string(d.path().join("in.settle")).unwrap();
        assert!(settle.contains("hard_particles yes"));
        assert!(settle.contains("particles_in_region 30"));
        let cal = std::fs::read_to_string(d.path().join("in.calender")).unwrap();
        assert!(cal.contains("post/snap_30.dump"), "{cal}");
        let mat = std::fs::read_to_string(d.path().join("materials.in")).unwrap();
        assert!(
            mat.contains("limitForce on tangential_damping off\n"),
            "{mat}"
        );
    }

    #[test]
    fn dropping_the_settling_history_reissues_the_pair_style_before_calendering() {
        let d = tempfile::tempdir().unwrap();
        let mut p = LiggghtsParams::defaults();
        write_case(&p, d.path()).unwrap();
        let kept = std::fs::read_to_string(d.path().join("in.calender")).unwrap();
        assert!(!kept.contains("pair_style"), "{kept}");
        p.drop_settling_contact_history = true;
        write_case(&p, d.path()).unwrap();
        let cal = std::fs::read_to_string(d.path().join("in.calender")).unwrap();
        let pair = format!(
            "pair_style gran {CONTACT_MODEL} {}\npair_coeff * *\n",
            switches(&p)
        );
        let (at, wall) = (cal.find(&pair), cal.find("fix wall all wall/gran"));
        assert!(at.is_some() && at < wall, "{cal}");
    }

    #[test]
    fn primes() {
        let s = prime_seed(1, 0);
        assert!(s > 10_000 && is_prime(s));
    }
}
