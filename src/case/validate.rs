//! Range and physics checks on a parsed case: errors (impossible) and warnings (doubtful).
//!
//! Errors: values out of their allowed range, particles that cannot fit the
//! box, degrees ≥ 100 %, ellipsoid aspect < 1, a bad case name. Warnings: a
//! timestep above the measured stability fraction of the Rayleigh time, a voxel
//! coarser than 1/8 of the smallest particle, a Reynolds number beyond creeping
//! flow. Each finding names the dotted field, the value and the allowed range.

use super::schema::{Case, DiameterSpec, Material, Shape};
use crate::model::memory::{
    check_grid_voxels, physical_memory_bytes, GridTooLarge, FLOW_BYTES_PER_VOXEL, MAX_GRID_VOXELS,
};
use crate::model::Axis;

/// Whether a finding stops the case.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Severity {
    Error,
    Warning,
}

/// One finding about one field.
#[derive(Debug, Clone, PartialEq)]
pub struct Finding {
    pub severity: Severity,
    /// Dotted path, e.g. `particles.count` or `calendering.degrees_pct[2]`.
    pub field: String,
    /// The value as the user would write it.
    pub value: String,
    pub message: String,
}

/// Largest solid fraction a random packing reaches (random close packing of spheres).
pub const RANDOM_CLOSE_PACKING: f64 = 0.64;

/// A timestep above this fraction of the Rayleigh time is doubtful: the stable
/// step measured with LIGGGHTS 3.8 for NMC622 (E = 75 GPa) is 1e-10 s at 10 µm
/// and 5e-11 s at 6 µm, i.e. 1.2–1.5 % of the Rayleigh time.
pub const RAYLEIGH_FRACTION: f64 = 0.015;

struct Checker {
    findings: Vec<Finding>,
}

impl Checker {
    fn push(
        &mut self,
        severity: Severity,
        field: &str,
        value: impl ToString,
        message: impl Into<String>,
    ) {
        self.findings.push(Finding {
            severity,
            field: field.to_string(),
            value: value.to_string(),
            message: message.into(),
        });
    }

    fn error(&mut self, field: &str, value: impl ToString, message: impl Into<String>) {
        self.push(Severity::Error, field, value, message);
    }

    fn warn(&mut self, field: &str, value: impl ToString, message: impl Into<String>) {
        self.push(Severity::Warning, field, value, message);
    }

    /// `lo < v ≤ hi` (or `lo ≤ v` with `inclusive_lo`), finite.
    fn range(&mut self, field: &str, v: f64, lo: f64, hi: f64, inclusive_lo: bool, unit: &str) {
        let ok_lo = if inclusive_lo { v >= lo } else { v > lo };
        if !v.is_finite() || !ok_lo || v > hi {
            let open = if inclusive_lo { "[" } else { "(" };
            self.error(
                field,
                fmt_num(v),
                format!("must be in {open}{}, {}]{unit}", fmt_num(lo), fmt_num(hi)),
            );
        }
    }

    fn positive(&mut self, field: &str, v: f64, hi: f64, unit: &str) {
        self.range(field, v, 0.0, hi, false, unit);
    }

    fn material(&mut self, prefix: &str, m: &Material) {
        self.positive(
            &format!("{prefix}.density_kg_m3"),
            m.density_kg_m3,
            1e5,
            " kg/m³",
        );
        self.positive(
            &format!("{prefix}.youngs_modulus_pa"),
            m.youngs_modulus_pa,
            1e13,
            " Pa",
        );
        let nu = m.poisson_ratio;
        if !(0.0..0.5).contains(&nu) {
            self.error(
                &format!("{prefix}.poisson_ratio"),
                fmt_num(nu),
                "must be in [0, 0.5)",
            );
        }
        self.range(
            &format!("{prefix}.restitution"),
            m.restitution,
            0.0,
            1.0,
            false,
            "",
        );
        self.range(
            &format!("{prefix}.friction"),
            m.friction,
            0.0,
            10.0,
            true,
            "",
        );
        self.range(
            &format!("{prefix}.rolling_friction"),
            m.rolling_friction,
            0.0,
            10.0,
            true,
            "",
        );
    }
}

/// Format a number the way a user would write it in TOML, rounded to 12 significant
/// digits so that arithmetic noise does not show (30, not 29.999999999999996).
pub fn fmt_num(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let v = if v.is_finite() {
        format!("{v:.11e}").parse::<f64>().unwrap_or(v)
    } else {
        v
    };
    let a = v.abs();
    if (1e-3..1e6).contains(&a) {
        let s = format!("{v}");
        s
    } else {
        format!("{v:e}")
    }
}

/// Is `name` safe as a run-directory name (no path separators, no `..`)?
pub fn valid_name(name: &str) -> bool {
    !name.is_empty()
        && name.len() <= 100
        && !name.starts_with('.')
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'))
}

/// Rayleigh time of the smallest particle, s: π R √(ρ/G) / (0.1631 ν + 0.8766).
pub fn rayleigh_time_s(case: &Case) -> f64 {
    let m = &case.materials.particle;
    let r = 0.5 * case.particles.min_diameter_m();
    let g = m.youngs_modulus_pa / (2.0 * (1.0 + m.poisson_ratio));
    std::f64::consts::PI * r * (m.density_kg_m3 / g).sqrt() / (0.1631 * m.poisson_ratio + 0.8766)
}

/// Voxels of the degree-0 pore grid: side/h across, the settled bed height over h along z,
/// the height estimated from the particles' solid volume at 45 % porosity (a loose random
/// packing; the demo's 30 spheres give 31.7 µm for a measured ≈ 30 µm). `None` when the
/// inputs are not valid numbers (their own errors say so).
fn estimated_voxels(case: &Case) -> Option<f64> {
    let h = case.pore.voxel_size_um * 1e-6;
    let side = case.domain.side_um * 1e-6;
    let solid = case.particles.total_volume_m3(case.seed);
    // At least one layer of the largest particle: a few particles in a wide box still
    // make a bed one particle tall.
    let layer = case.particles.max_diameter_m() * case.particles.aspect_ratio.max(1.0);
    let height = (solid / (0.55 * side * side)).max(layer);
    let voxels = (side / h).powi(2) * (height / h);
    (voxels.is_finite() && voxels > 0.0).then_some(voxels)
}

/// Estimated peak memory of one native flow solve of `case`, bytes (the estimate
/// behind the memory warning above); `None` when the case's numbers do not allow one.
pub fn estimated_flow_memory_bytes(case: &Case) -> Option<f64> {
    estimated_voxels(case).map(|v| v * FLOW_BYTES_PER_VOXEL)
}

/// The degree-0 grid of `case` checked against this machine's memory: `None` when it fits,
/// when the inputs are not valid numbers, or when the memory cannot be read.
/// `calsim run` refuses a case that fails this before its first stage.
pub fn grid_exceeds_this_machine(case: &Case) -> Option<GridTooLarge> {
    let voxels = estimated_voxels(case)?;
    let total = physical_memory_bytes()? as f64;
    check_grid_voxels(voxels, case.pore.voxel_size_um, total).err()
}

/// Why `engine` cannot run on `case`'s cell direction: the cell model reads the tortuosity
/// of `cell.direction`, which only a direction in `flow.directions` has. `None` when fine
/// (or when no cell model runs). `calsim run --cell` asks this again for its engine.
pub fn cell_direction_problem(
    case: &Case,
    engine: crate::case::cell::CellEngine,
) -> Option<String> {
    let d = case.cell.direction;
    (engine != crate::case::cell::CellEngine::None && !case.flow.directions.contains(&d)).then(|| {
        format!(
            "is not among flow.directions ({}): the cell model needs that direction's tortuosity; add \"{d}\" to flow.directions or set cell.direction to one of them",
            case.flow
                .directions
                .iter()
                .map(|a| format!("\"{a}\""))
                .collect::<Vec<_>>()
                .join(", ")
        )
    })
}

/// Check a parsed case. Findings are in file order of their sections.
pub fn validate(case: &Case) -> Vec<Finding> {
    let mut c = Checker {
        findings: Vec::new(),
    };

    if !valid_name(&case.name) {
        c.error(
            "name",
            format!("{:?}", case.name),
            "must be 1–100 characters of letters, digits, '-', '_' or '.', not starting with '.' (it names the run directory)",
        );
    }

    // [particles]
    let p = &case.particles;
    match &p.diameter_um {
        DiameterSpec::Mono(d) => c.positive("particles.diameter_um", *d, 1000.0, " µm"),
        DiameterSpec::Range { min, max } => {
            c.positive("particles.diameter_um.min", *min, 1000.0, " µm");
            c.positive("particles.diameter_um.max", *max, 1000.0, " µm");
            if min >= max {
                c.error(
                    "particles.diameter_um",
                    format!("{{ min = {}, max = {} }}", fmt_num(*min), fmt_num(*max)),
                    "min must be smaller than max (use a single number for one size)",
                );
            }
        }
        DiameterSpec::Table(t) => {
            if t.is_empty() {
                c.error(
                    "particles.diameter_um",
                    "[]",
                    "the size table is empty: give [diameter_um, volume_fraction] pairs",
                );
            }
            for (i, (d, f)) in t.iter().enumerate() {
                c.positive(&format!("particles.diameter_um[{i}]"), *d, 1000.0, " µm");
                c.range(
                    &format!("particles.diameter_um[{i}]"),
                    *f,
                    0.0,
                    1.0,
                    true,
                    " (volume fraction)",
                );
            }
            let sum: f64 = t.iter().map(|x| x.1).sum();
            if !t.is_empty() && sum <= 0.0 {
                c.error(
                    "particles.diameter_um",
                    "table",
                    "volume fractions must not all be zero",
                );
            } else if !t.is_empty() && (sum - 1.0).abs() > 0.01 {
                // Normalised on use, but a sum far from 1 is more often a typo
                // than an intended relative weighting: say what will be used.
                c.warn(
                    "particles.diameter_um",
                    "table",
                    format!(
                        "the volume fractions sum to {}, not 1; they are used divided by that sum",
                        fmt_num(sum)
                    ),
                );
            }
        }
    }
    match p.shape {
        Shape::Sphere => {
            if p.aspect_ratio != 1.0 {
                c.error(
                    "particles.aspect_ratio",
                    fmt_num(p.aspect_ratio),
                    "applies to ellipsoids only: set shape = \"ellipsoid\" or use 1 for spheres",
                );
            }
            if p.spheres_per_particle != 1 {
                c.error(
                    "particles.spheres_per_particle",
                    p.spheres_per_particle,
                    "must be 1 for spheres (multi-sphere clumps are for shape = \"ellipsoid\")",
                );
            }
        }
        Shape::Ellipsoid => {
            if p.aspect_ratio.is_nan() || p.aspect_ratio < 1.0 || p.aspect_ratio > 10.0 {
                c.error(
                    "particles.aspect_ratio",
                    fmt_num(p.aspect_ratio),
                    "must be in [1, 10] (long axis / short axis; the seed uses 1.5)",
                );
            }
            if !(2..=50).contains(&p.spheres_per_particle) {
                c.error(
                    "particles.spheres_per_particle",
                    p.spheres_per_particle,
                    "must be in [2, 50] for an ellipsoid: one sphere cannot carry an aspect ratio (the seed's ellipsoids use 9; use shape = \"sphere\" for spheres)",
                );
            }
        }
    }
    if !(1..=1_000_000).contains(&p.count) {
        c.error(
            "particles.count",
            p.count,
            "must be a positive integer (at most 1000000)",
        );
    }

    // [box]
    let side_m = case.domain.side_um * 1e-6;
    c.range(
        "box.side_um",
        case.domain.side_um,
        0.0,
        10_000.0,
        false,
        " µm",
    );
    let dmax = p.max_diameter_m() * p.aspect_ratio.max(1.0);
    if side_m > 0.0 && dmax >= side_m {
        c.error(
            "box.side_um",
            fmt_num(case.domain.side_um),
            format!(
                "must exceed the largest particle dimension ({} µm)",
                fmt_num(dmax * 1e6)
            ),
        );
    }
    // The native DEM's neighbour search needs the box to hold two of the longest particle
    // plus its skin, or a particle meets its own periodic image (LIGGGHTS needs two).
    let periodic_min = 2.0 * dmax * (1.0 + crate::dem::DemParams::default().skin_ratio);
    if side_m > dmax && side_m < periodic_min {
        c.error(
            "box.side_um",
            fmt_num(case.domain.side_um),
            format!(
                "must be at least {} µm: twice the largest particle dimension ({} µm) plus the {} % neighbour skin, so that no particle touches its own periodic image; raise box.side_um or use smaller particles",
                fmt_num((periodic_min * 1e6 * 1000.0).ceil() / 1000.0),
                fmt_num(dmax * 1e6),
                fmt_num(crate::dem::DemParams::default().skin_ratio * 100.0)
            ),
        );
    }
    c.range(
        "box.height_um",
        case.domain.height_um,
        0.0,
        100_000.0,
        true,
        " µm (0 = automatic)",
    );
    if case.domain.height_um > 0.0 && side_m > 0.0 && p.count >= 1 {
        let solid = p.total_volume_m3(case.seed);
        let room = side_m * side_m * case.domain.height_um * 1e-6;
        let fraction = solid / room;
        if fraction > RANDOM_CLOSE_PACKING {
            c.error(
                "particles.count",
                p.count,
                format!(
                    "particles cannot fit the box: their volume is {:.0} % of the {}×{}×{} µm domain, above random close packing (64 %); lower the count or raise box.height_um (0 = automatic)",
                    fraction * 100.0,
                    fmt_num(case.domain.side_um),
                    fmt_num(case.domain.side_um),
                    fmt_num(case.domain.height_um)
                ),
            );
        }
    }

    // [calendering]
    let degrees = &case.calendering.degrees_pct;
    if degrees.is_empty() {
        c.error(
            "calendering.degrees_pct",
            "[]",
            "needs at least one degree (e.g. [0, 10, 20, 30])",
        );
    }
    for (i, d) in degrees.iter().enumerate() {
        if !d.is_finite() || *d < 0.0 || *d >= 100.0 {
            c.error(
                &format!("calendering.degrees_pct[{i}]"),
                fmt_num(*d),
                "must be in [0, 100) % of the settled bed height",
            );
        } else if *d > 80.0 {
            c.warn(
                &format!("calendering.degrees_pct[{i}]"),
                fmt_num(*d),
                "compression beyond 80 % is far outside calendering practice (seed: up to 30 %)",
            );
        }
        if i > 0 && *d <= degrees[i - 1] {
            c.error(
                &format!("calendering.degrees_pct[{i}]"),
                fmt_num(*d),
                "degrees must be strictly ascending",
            );
        }
    }
    c.positive(
        "calendering.plate_speed_m_s",
        case.calendering.plate_speed_m_s,
        100.0,
        " m/s",
    );

    // [materials]
    c.material("materials.particle", &case.materials.particle);
    c.material("materials.top_plate", &case.materials.top_plate);
    c.material("materials.bottom_plate", &case.materials.bottom_plate);

    // [contact]
    let k = &case.contact;
    if !(0.0..1.0).contains(&k.plasticity_ratio) {
        c.error(
            "contact.plasticity_ratio",
            fmt_num(k.plasticity_ratio),
            "must be in [0, 1) (λp = 1 − k1/k2)",
        );
    }
    c.range(
        "contact.overlap_exponent",
        k.overlap_exponent,
        1.0,
        2.0,
        true,
        "",
    );
    c.range(
        "contact.adhesion_exponent",
        k.adhesion_exponent,
        1.0,
        2.0,
        true,
        "",
    );
    if k.pull_off_force_n.is_nan() || k.pull_off_force_n > 0.0 || k.pull_off_force_n < -1.0 {
        c.error(
            "contact.pull_off_force_n",
            fmt_num(k.pull_off_force_n),
            "must be in [-1, 0] N (negative = attractive)",
        );
    }
    c.range(
        "contact.surface_energy_j_m2",
        k.surface_energy_j_m2,
        0.0,
        100.0,
        true,
        " J/m²",
    );
    c.positive(
        "contact.tangential_stiffness_multiplier",
        k.tangential_stiffness_multiplier,
        2.0,
        "",
    );

    // [bonds]
    let b = &case.bonds;
    c.positive(
        "bonds.normal_stiffness_n_m3",
        b.normal_stiffness_n_m3,
        1e20,
        " N/m³",
    );
    c.positive(
        "bonds.shear_stiffness_n_m3",
        b.shear_stiffness_n_m3,
        1e20,
        " N/m³",
    );
    c.positive(
        "bonds.normal_strength_pa",
        b.normal_strength_pa,
        1e12,
        " Pa",
    );
    c.positive("bonds.shear_strength_pa", b.shear_strength_pa, 1e12, " Pa");
    c.positive("bonds.radius_ratio", b.radius_ratio, 1.0, "");
    c.range(
        "bonds.formation_gap_um",
        b.formation_gap_um,
        0.0,
        100.0,
        true,
        " µm",
    );

    // [dem]
    let d = &case.dem;
    c.range(
        "dem.timestep_s",
        d.timestep_s,
        0.0,
        1e-6,
        true,
        " s (0 = automatic)",
    );
    c.range("dem.speed_scale", d.speed_scale, 0.0, 1e5, false, "");
    c.range("dem.density_scale", d.density_scale, 0.0, 1e6, false, "");
    c.range("dem.gravity_m_s2", d.gravity_m_s2, 0.0, 1e6, true, " m/s²");
    c.range(
        "dem.settle_energy_ratio",
        d.settle_energy_ratio,
        0.0,
        1.0,
        false,
        "",
    );
    c.range(
        "dem.max_settle_time_s",
        d.max_settle_time_s,
        0.0,
        10.0,
        false,
        " s",
    );
    if d.output_every == 0 {
        c.error("dem.output_every", 0, "must be a positive number of steps");
    }
    if d.timestep_s > 0.0 && p.min_diameter_m() > 0.0 {
        let tr = rayleigh_time_s(case);
        if d.timestep_s > RAYLEIGH_FRACTION * tr {
            c.warn(
                "dem.timestep_s",
                fmt_num(d.timestep_s),
                format!(
                    "above {:.1} % of the Rayleigh time ({} s) of the smallest particle: LIGGGHTS `edinburgh` runs (and native ones with `liggghts_compat`) were measured unstable there; use ≤ {} s, or 0 for each engine's automatic step",
                    RAYLEIGH_FRACTION * 100.0,
                    fmt_num(tr),
                    fmt_num(RAYLEIGH_FRACTION * tr)
                ),
            );
        }
    }

    // [pore]
    let v = case.pore.voxel_size_um;
    c.range(
        "pore.voxel_size_um",
        v,
        0.0,
        case.domain.side_um.max(0.0) / 4.0,
        false,
        " µm (at most a quarter of box.side_um)",
    );
    let dmin_um = p.min_diameter_m() * 1e6;
    if v > 0.0 && dmin_um > 0.0 && v > dmin_um / 8.0 {
        c.warn(
            "pore.voxel_size_um",
            fmt_num(v),
            format!(
                "coarser than 1/8 of the smallest particle diameter ({} µm): porosity and permeability will be under-resolved",
                fmt_num(dmin_um / 8.0)
            ),
        );
    }

    c.range(
        "pore.bulk_margin_diameters",
        case.pore.bulk_margin_diameters,
        0.0,
        5.0,
        true,
        " particle diameters",
    );
    c.range(
        "pore.bulk_min_thickness_diameters",
        case.pore.bulk_min_thickness_diameters,
        0.5,
        20.0,
        true,
        " particle diameters",
    );
    if let Some(w) = super::resolution::voxel_warning(case) {
        c.warn("pore.voxel_size_um", fmt_num(v), w);
    }

    // Only on an otherwise valid case: the estimate samples the particle set. Beyond any
    // machine's memory is an error; beyond this one's a warning (the run may go elsewhere;
    // `calsim run` refuses it on a machine it does not fit).
    let valid_so_far = !c.findings.iter().any(|f| f.severity == Severity::Error);
    if let Some(voxels) = valid_so_far.then(|| estimated_voxels(case)).flatten() {
        let any_machine = MAX_GRID_VOXELS * FLOW_BYTES_PER_VOXEL;
        if let Err(e) = check_grid_voxels(voxels, v, any_machine) {
            c.error(
                "pore.voxel_size_um",
                fmt_num(v),
                e.describe("the largest grid calsim accepts,"),
            );
        } else if let Some(e) = grid_exceeds_this_machine(case) {
            c.warn(
                "pore.voxel_size_um",
                fmt_num(v),
                e.describe("this machine's"),
            );
        }
    }

    // [flow]
    let f = &case.flow;
    if f.directions.is_empty() {
        c.error(
            "flow.directions",
            "[]",
            "needs at least one of \"x\", \"y\", \"z\"",
        );
    }
    for (i, a) in f.directions.iter().enumerate() {
        if f.directions[..i].contains(a) {
            c.error(
                &format!("flow.directions[{i}]"),
                format!("\"{a}\""),
                "is listed twice",
            );
        }
    }
    // Beyond these the SI scaling of the flow solve over- or underflows.
    use crate::model::physical_range::{DENSITY_KG_M3, REYNOLDS, VISCOSITY_PA_S};
    for (field, v, r) in [
        ("flow.viscosity_pa_s", f.viscosity_pa_s, VISCOSITY_PA_S),
        ("flow.density_kg_m3", f.density_kg_m3, DENSITY_KG_M3),
        ("flow.reynolds", f.reynolds, REYNOLDS),
    ] {
        c.range(field, v, r.lo, r.hi, true, r.unit);
    }
    if f.reynolds > 0.1 && f.reynolds <= 10.0 {
        c.warn("flow.reynolds", fmt_num(f.reynolds), "above 0.1 the flow is no longer creeping; Darcy permeability assumes Stokes flow (seed: 0.001)");
    }
    c.range(
        "flow.reservoir_voxels",
        f.reservoir_voxels as f64,
        1.0,
        64.0,
        true,
        "",
    );
    c.positive("flow.target_rel_error", f.target_rel_error, 1.0, "");
    let _ = Axis::ALL;

    // [crossval]
    let x = &case.crossval;
    c.positive("crossval.porosity_abs", x.porosity_abs, 1.0, "");
    c.positive("crossval.pressure_rel", x.pressure_rel, 10.0, "");
    c.positive("crossval.inclination_deg", x.inclination_deg, 90.0, " °");
    c.positive("crossval.permeability_rel", x.permeability_rel, 10.0, "");
    c.positive("crossval.tortuosity_rel", x.tortuosity_rel, 10.0, "");

    // [cell]
    for (field, message) in case.cell.validate() {
        c.error(&field, "", message);
    }
    if let Some(message) = cell_direction_problem(case, case.cell.engine) {
        c.error(
            "cell.direction",
            format!("\"{}\"", case.cell.direction),
            message,
        );
    }

    c.findings
}
