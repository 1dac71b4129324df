//! Native discrete-element engine: EEPA contacts, binder bonds,
//! multi-sphere clumps, plates, periodic x/y box.
//!
//! Entry points: [`run`] (insert, settle, form bonds, calender; one
//! [`crate::model::Packing`] per degree) and [`calender_from`] (calender a given
//! settled packing, e.g. one LIGGGHTS wrote, for cross-validation).
//!
//! Inside, one concept per file:
//! - [`params`]: [`DemParams`] (Table 1 materials, EEPA extras, bonds, particles, box, speed).
//! - [`from_case`]: [`DemParams::from_case`], the case file mapped onto the parameters.
//! - [`contact`]: the contact units (normal EEPA, tangential, rolling, bond), seed eq. 3–16.
//! - [`bodies`]: rigid bodies and their spheres (structure of arrays); [`bodies::Template`].
//! - [`neighbours`]: cell list → Verlet pair list with history.
//! - [`periodic`]: wrapping and minimum image in x/y.
//! - [`walls`]: the bottom (aluminium) and top (steel) plates.
//! - [`bonds`]: the bond set and bond formation.
//! - [`integrator`]: velocity Verlet with quaternion rotation.
//! - [`timestep`]: the time-step rule.
//! - [`system`]: [`system::System`], one simulation and its `step()`.
//! - [`settle`]: templates, insertion, settling.
//! - [`calender`]: plate motion, snapshots, pressure history, inertial number.
//! - [`pressure`]: the pressure at a degree (window mean, shared with the LIGGGHTS engine).
//! - [`output`]: [`DemOutput`], [`DemInfo`], [`DemProgress`], packing snapshots.
//! - [`vec3`]: vector and quaternion helpers.

pub mod bodies;
pub mod bonds;
pub mod calender;
pub mod contact;
pub mod from_case;
pub mod integrator;
pub mod neighbours;
pub mod output;
pub mod params;
pub mod periodic;
pub mod pressure;
pub mod settle;
pub mod system;
pub mod timestep;
pub mod vec3;
pub mod walls;

pub use output::{DemInfo, DemOutput, DemPhase, DemProgress, PressureSample};
pub use params::DemParams;

use bodies::Template;
use system::System;

use crate::model::{ClumpLayout, Packing};
use crate::{Error, Result};

/// The skin, time step and system for a set of templates (settling and the benchmark
/// start from it).
pub fn new_system(params: &DemParams, templates: &[Template]) -> System {
    let r_min = templates
        .iter()
        .flat_map(|t| t.spheres.iter().map(|s| s.1))
        .fold(f64::INFINITY, f64::min);
    let m_min = templates
        .iter()
        .map(|t| t.volume_m3 * params.effective_density_kg_m3())
        .fold(f64::INFINITY, f64::min);
    let clumps = templates.iter().any(|t| t.spheres.len() > 1);
    let dt = timestep::choose(params, r_min, m_min, clumps);
    let mut sys = System::new(params, dt, 1.0);
    sys.set_skin(params.skin_ratio * r_min);
    sys
}

fn flavour(params: &DemParams) -> String {
    if params.liggghts_compat {
        "liggghts_compat".into()
    } else {
        "seed".into()
    }
}

#[allow(clippy::too_many_arguments)]
fn finish(
    params: &DemParams,
    sys: &System,
    cal: calender::CalenderRun,
    settle_steps: u64,
    bonds_formed: u64,
    clump_volume_error: Option<f64>,
    mut warnings: Vec<String>,
    started: std::time::Instant,
) -> DemOutput {
    warnings.extend(cal.warnings);
    let wall_s = started.elapsed().as_secs_f64();
    let steps = settle_steps + cal.steps;
    let mut notes = vec![format!(
        "plate speed {:.3e} m/s = {} x the case speed; density x {}",
        params.effective_plate_speed_m_s(),
        params.speed_scale,
        params.density_scale
    )];
    if !params.bonds.enabled {
        notes.push("binder bonds disabled".into());
    }
    DemOutput {
        packings: cal.packings,
        pressure_history: cal.history,
        info: DemInfo {
            engine: "native".into(),
            steps,
            settle_steps,
            calender_steps: cal.steps,
            timestep_s: sys.dt,
            plate_speed_m_s: params.effective_plate_speed_m_s(),
            density_scale: params.density_scale,
            gravity_m_s2: params.gravity_m_s2,
            settle_gravity_scale: params.settle_gravity_scale,
            contact_flavour: flavour(params),
            bonds_formed,
            bonds_broken: cal.bonds_broken,
            inertial_number: cal.inertial_number,
            bed_height_m: cal.bed_height_m,
            settle_max_speed_m_s: None,
            clump_volume_error,
            neighbour_builds: sys.neighbours.builds,
            warnings,
            notes,
            wall_s,
            sphere_steps_per_s: steps as f64 * sys.bodies.n_atoms() as f64 / wall_s.max(1e-9),
        },
    }
}

fn form_bonds(params: &DemParams, sys: &mut System, progress: &mut dyn FnMut(DemProgress)) -> u64 {
    if !params.bonds.enabled {
        return 0;
    }
    progress(DemProgress {
        phase: DemPhase::Bond,
        degree_reached_pct: 0.0,
        fraction: 0.0,
        step: sys.steps,
    });
    let b = &sys.bodies;
    let mut set = bonds::BondSet::new(&params.bonds);
    set.form(&params.bonds, &b.apos, &b.arad, &b.abody, &sys.pbox);
    let n = set.pairs.len() as u64;
    sys.bonds = set;
    sys.invalidate();
    n
}

/// Settle, form bonds, calender: a packing per degree (engine = "native").
pub fn run(params: &DemParams, progress: &mut dyn FnMut(DemProgress)) -> Result<DemOutput> {
    params.validate()?;
    let started = std::time::Instant::now();
    let (templates, counts, vol_err) = settle::templates(params)?;
    let mut sys = new_system(params, &templates);
    progress(DemProgress {
        phase: DemPhase::Insert,
        degree_reached_pct: 0.0,
        fraction: 0.0,
        step: 0,
    });
    let column = settle::insert(&mut sys, params, &templates, &counts)?;
    let (settle_steps, warn, fastest) = settle::settle(&mut sys, params, column, progress);
    check_finite(&sys)?;
    let mut out = bond_and_calender(
        params,
        &mut sys,
        progress,
        settle_steps,
        vol_err,
        warn.into_iter().collect(),
        started,
    )?;
    out.info.settle_max_speed_m_s = Some(fastest);
    Ok(out)
}

/// What [`run`] and [`calender_from`] do once the bed is settled: form the bonds,
/// calender, check the state is finite, and assemble the output.
fn bond_and_calender(
    params: &DemParams,
    sys: &mut System,
    progress: &mut dyn FnMut(DemProgress),
    settle_steps: u64,
    clump_volume_error: Option<f64>,
    warnings: Vec<String>,
    started: std::time::Instant,
) -> Result<DemOutput> {
    let formed = form_bonds(params, sys, progress);
    let cal = calender::calender(sys, params, progress);
    check_finite(sys)?;
    Ok(finish(
        params,
        sys,
        cal,
        settle_steps,
        formed,
        clump_volume_error,
        warnings,
        started,
    ))
}

/// Calender a given settled packing (both engines calender the same bed).
///
/// Spheres without a body become sphere particles; the spheres of each body become a
/// clump rebuilt with [`ClumpLayout::ellipsoid`] from the body's semi-axes and its
/// sphere count, placed at the body's centre and orientation. Bonds (if enabled) are
/// formed on this packing. Velocities are taken from the packing, and so are the
/// bodies' spins ([`crate::model::Body::angular_velocity_rad_s`]); sphere particles
/// start without spin (a `Sphere` records none).
pub fn calender_from(
    params: &DemParams,
    settled: &Packing,
    progress: &mut dyn FnMut(DemProgress),
) -> Result<DemOutput> {
    let started = std::time::Instant::now();
    let (mut sys, vol_err) = system_from(params, settled)?;
    bond_and_calender(params, &mut sys, progress, 0, vol_err, Vec::new(), started)
}

/// The system [`calender_from`] calenders: the bodies of `settled` placed as described
/// there (bottom plate at z = 0, no bonds formed yet), with the clump layouts' volume
/// error (`None` without clumps). For studies that step a LIGGGHTS bed by hand.
pub fn system_from(params: &DemParams, settled: &Packing) -> Result<(System, Option<f64>)> {
    params.validate()?;
    let bad = |m: String| Error::input("settled packing", m);
    if settled.spheres.is_empty() {
        return Err(bad("the packing has no spheres".into()));
    }
    if (settled.box_m[0] - params.box_side_m).abs() > 1e-9 * params.box_side_m
        || (settled.box_m[1] - params.box_side_m).abs() > 1e-9 * params.box_side_m
    {
        return Err(bad(format!(
            "box {:?} m differs from the case's box side {} m",
            &settled.box_m[..2],
            params.box_side_m
        )));
    }
    // (shape, position, orientation, velocity, spin) of each body to add.
    type Placed = (Template, [f64; 3], [f64; 4], [f64; 3], [f64; 3]);
    let mut templates: Vec<Placed> = Vec::new();
    let mut per_body: Vec<usize> = vec![0; settled.bodies.len()];
    let mut vol_err = None;
    for s in &settled.spheres {
        match s.body {
            None => {
                if s.radius_m.is_nan() || s.radius_m <= 0.0 {
                    return Err(bad(format!("sphere {} has radius {}", s.id, s.radius_m)));
                }
                templates.push((
                    Template::sphere(2.0 * s.radius_m),
                    s.position_m,
                    [1.0, 0.0, 0.0, 0.0],
                    s.velocity_m_s,
                    [0.0; 3],
                ))
            }
            Some(k) if k < per_body.len() => per_body[k] += 1,
            Some(k) => {
                return Err(bad(format!(
                    "sphere {} names body {k} which does not exist",
                    s.id
                )))
            }
        }
    }
    for (k, body) in settled.bodies.iter().enumerate() {
        let [a, b, _] = body.semi_axes_m;
        let layout = ClumpLayout::ellipsoid(2.0 * b, a / b, per_body[k].max(1))
            .map_err(|e| bad(format!("body {}: {e}", body.id)))?;
        vol_err = Some(layout.volume_error);
        templates.push((
            Template::clump(&layout),
            body.centre_m,
            vec3::qnormalize(body.quaternion),
            body.velocity_m_s,
            body.angular_velocity_rad_s,
        ));
    }
    let ts: Vec<Template> = templates.iter().map(|t| t.0.clone()).collect();
    let mut sys = new_system(params, &ts);
    for (t, pos, q, v, w) in &templates {
        sys.add_body(t, [pos[0], pos[1], pos[2] - settled.bottom_z_m], *q, *v, *w);
    }
    Ok((sys, vol_err))
}

/// Non-convergence is data, but NaN positions mean the run is meaningless.
fn check_finite(sys: &System) -> Result<()> {
    if sys.bodies.pos.iter().flatten().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(Error::stage(
            "dem",
            format!(
                "positions became non-finite after {} steps (time step {:.3e} s too large?)",
                sys.steps, sys.dt
            ),
        ))
    }
}
