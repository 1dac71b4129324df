//! `calsim crossval`: run the engine that has not run yet on the same inputs
//! and compare, and `calsim reproduce`: re-run an archive and compare.
//!
//! Cross-validation works in `RUNDIR/crossval/`, keeping the run itself untouched:
//! - `dem-native-compat/` and `dem-liggghts/`: both DEM engines calender the run's
//!   settled bed (its degree-0 packing) under the same model,
//!   [`like_for_like_case`] (bonds off, `liggghts_compat` contacts, one time step),
//!   then the pore stage voxelises those packings. A LIGGGHTS run is its own
//!   LIGGGHTS side. The run's own native DEM, when bonded or with seed contacts, is a
//!   different model and only printed (a `not compared:` line). The pressure at a
//!   degree is the same for both engines: the mean over the last 1 % strain before
//!   the snapshot (`dem::pressure::degree_pressure`). A second native run with the
//!   time step a few ulps off ([`SPREAD_ULPS`]) measure how reproducible the bed's
//!   pressure is at all (`dem-native-compat/dem/spread.json`, printed as a
//!   `not compared:` line): on a 30-sphere bed before jamming (~12 % strain) it is
//!   not, by up to ~100 % (docs/dem.md). Where that self-spread exceeds the pressure
//!   tolerance the row is shown but not judged (`CrossvalTable::mark_self_spread`).
//!   A bed of ellipsoids (clumps) goes the other way, because LIGGGHTS-PUBLIC's
//!   `read_data` cannot build `fix multisphere` bodies: LIGGGHTS settles and
//!   calenders (the run itself, or `dem-liggghts/` for a native run) and the native
//!   engine calenders LIGGGHTS' degree-0 packing (label
//!   [`NATIVE_COMPAT_CLUMP_LABEL`]); the table adds the mean inclination per degree;
//! - `flow-<other>/`: the run's own packings and pore voxels, solved with the
//!   other flow engine.
//!
//! Each is a run directory of its own (so `calsim status` and `collect` work
//! on it). The tables compare native against external for every quantity
//! both sides have (`report::crossval`).

use super::engines;
use super::manifest::{hash_json, read_json, Manifest, MANIFEST};
use super::run::{load_resolved, run, RunOptions};
use super::rundir::{format_degree, RunDir};
use super::Stage;
use crate::case::{Case, DemEngine, FlowEngine};
use crate::model::Packing;
use crate::report::crossval::{compare, CrossvalInputs, CrossvalTable, Tolerances};
use crate::{Error, Result};
use std::collections::BTreeMap;
use std::path::Path;

/// Tolerances of a case's `[crossval]` block.
pub fn tolerances(case: &Case) -> Tolerances {
    let x = &case.crossval;
    Tolerances {
        porosity_abs: x.porosity_abs,
        top_pressure_rel: x.pressure_rel,
        inclination_abs_deg: x.inclination_deg,
        permeability_rel: x.permeability_rel,
        tortuosity_streamline_rel: x.tortuosity_rel,
        ..Tolerances::default()
    }
}

fn copy_file(from: &Path, to: &Path) -> Result<()> {
    if let Some(p) = to.parent() {
        std::fs::create_dir_all(p).map_err(|e| Error::io(p, e))?;
    }
    std::fs::copy(from, to).map_err(|e| Error::io(from, e))?;
    Ok(())
}

/// Copy a directory tree (skipping nothing; used for dem/ and pore/).
fn copy_tree(from: &Path, to: &Path) -> Result<()> {
    std::fs::create_dir_all(to).map_err(|e| Error::io(to, e))?;
    for entry in std::fs::read_dir(from).map_err(|e| Error::io(from, e))? {
        let entry = entry.map_err(|e| Error::io(from, e))?;
        let p = entry.path();
        let target = to.join(entry.file_name());
        if p.is_dir() {
            copy_tree(&p, &target)?;
        } else {
            copy_file(&p, &target)?;
        }
    }
    Ok(())
}

/// The engine recorded in a stage manifest.
fn engine_of(dir: &Path) -> Option<String> {
    Manifest::read(dir).map(|m| m.engine)
}

/// What crossval compared, per part.
#[derive(Debug, Clone)]
pub struct CrossvalOutcome {
    pub tables: Vec<(String, CrossvalTable)>,
    /// Parts that could not be compared, with the reason.
    pub skipped: Vec<String>,
    /// What a failing comparison needs to become meaningful (printed under the tables).
    pub notes: Vec<String>,
}

/// Run the missing engines for `run_dir` and compare.
pub fn crossval(run_dir: &RunDir, quiet: bool) -> Result<CrossvalOutcome> {
    let case = load_resolved(run_dir)?;
    let tol = tolerances(&case);
    let dem_engine = match engine_of(&run_dir.dem()).as_deref() {
        Some("native") => DemEngine::Native,
        Some("liggghts") => DemEngine::Liggghts,
        _ => {
            return Err(Error::Usage(format!(
                "{}: the DEM stage has not finished; run `calsim run {}` first",
                run_dir.root.display(),
                run_dir.root.display()
            )))
        }
    };
    let mut outcome = CrossvalOutcome {
        tables: Vec::new(),
        skipped: Vec::new(),
        notes: Vec::new(),
    };
    let label = |dem: DemEngine, flow: Option<FlowEngine>| match flow {
        None => engines::dem_engine_name(dem).to_string(),
        Some(f) => format!(
            "{}+{}",
            engines::dem_engine_name(dem),
            engines::flow_engine_name(f)
        ),
    };

    // DEM: both engines calender the run's settled bed under the same model.
    match dem_like_for_like(run_dir, &case, dem_engine, &tol, quiet) {
        Ok((t, info)) => {
            outcome.tables.push(("dem".into(), t));
            outcome.skipped.extend(info);
            // Both columns run LIGGGHTS' model: say how it differs from the seed's.
            if let Ok(p) = crate::engine::liggghts::LiggghtsParams::from_case(&case) {
                outcome.notes.push(format!(
                    "dem: both engines run LIGGGHTS' contact model, not the seed's: {}",
                    p.notes().join("; ")
                ));
            }
        }
        Err(e) => outcome
            .skipped
            .push(format!("dem (native compat vs liggghts): {e}")),
    }

    // Flow: the other engine on the same pore voxels.
    let flow_engine = case
        .calendering
        .degrees_pct
        .iter()
        .flat_map(|d| case.flow.directions.iter().map(move |a| (*d, *a)))
        .find_map(|(d, a)| engine_of(&run_dir.flow(d, a)));
    match flow_engine.as_deref() {
        Some(name) => {
            let flow = if name == "openfoam" {
                FlowEngine::Openfoam
            } else {
                FlowEngine::Native
            };
            let other = if flow == FlowEngine::Native {
                FlowEngine::Openfoam
            } else {
                FlowEngine::Native
            };
            // Sub-voxel walls are a native-only discretisation: on the same
            // voxels OpenFOAM can only have staircase walls, so the comparison is
            // staircase against staircase. A run whose native flow used sub-voxel
            // walls gets a staircase native re-run next to the OpenFOAM one.
            let staircase_rerun = flow == FlowEngine::Native && case.flow.subvoxel;
            let part = (|| -> Result<CrossvalTable> {
                let other_rd = flow_side(run_dir, &case, dem_engine, other, quiet)?;
                let secondary =
                    CrossvalInputs::from_run_dir(&label(dem_engine, Some(other)), &other_rd.root)?
                        .flow_only();
                let primary_root = if staircase_rerun {
                    flow_side(run_dir, &case, dem_engine, flow, quiet)?.root
                } else {
                    run_dir.root.clone()
                };
                let primary =
                    CrossvalInputs::from_run_dir(&label(dem_engine, Some(flow)), &primary_root)?
                        .flow_only();
                Ok(order(primary, secondary, flow == FlowEngine::Native, &tol))
            })();
            if staircase_rerun {
                outcome.notes.push(
                    "the run's native flow used sub-voxel walls ([flow] subvoxel = true); OpenFOAM \
                     meshes the staircase voxels, so the flow part compares a staircase native \
                     re-run (crossval/flow-native) with OpenFOAM"
                        .into(),
                );
            }
            match part {
                Ok(t) => outcome.tables.push(("flow".into(), t)),
                Err(e) => outcome.skipped.push(format!("flow: {e}")),
            }
        }
        None => outcome
            .skipped
            .push("flow: the flow stage has not finished for any item".into()),
    }
    outcome
        .notes
        .extend(permeability_resolution_note(&case, &outcome.tables));
    Ok(outcome)
}

/// Run the flow stage with `engine` on a copy of the run's DEM and pore stages in
/// `RUN/crossval/flow-<engine>/`, with staircase walls (`[flow] subvoxel = false`),
/// and return that run directory.
fn flow_side(
    run_dir: &RunDir,
    case: &Case,
    dem_engine: DemEngine,
    engine: FlowEngine,
    quiet: bool,
) -> Result<RunDir> {
    let rd = RunDir::new(
        run_dir
            .crossval()
            .join(format!("flow-{}", engines::flow_engine_name(engine))),
    );
    let mut staircase = case.clone();
    staircase.flow.subvoxel = false;
    // The engines are compared on the same voxels; the coarse companion of the resolution
    // estimate would only double the external engine's work.
    staircase.flow.resolution_check = false;
    start_side(&rd, &staircase, &run_dir.plan())?;
    copy_tree(&run_dir.dem(), &rd.dem())?;
    copy_tree(&run_dir.root.join("pore"), &rd.root.join("pore"))?;
    let opts = RunOptions {
        dem: Some(dem_engine),
        flow: Some(engine),
        stop_after: Some(Stage::Flow),
        quiet,
        ..RunOptions::default()
    };
    run(&rd, &opts)?;
    Ok(rd)
}

/// When permeability rows of the flow part fail, say how well the pore voxels
/// resolve the particles: on the same voxels the native MAC scheme and
/// OpenFOAM's collocated scheme differ at throats one or two voxels wide, and
/// the gap falls at first order with the voxel (the measurements the note
/// quotes are in `docs/validation-openfoam.md`, "Down to 0.25 µm, one bed" and
/// "At the defaults"). The verdict stays a failure: this only tells the user
/// what to change to make the check meaningful.
fn permeability_resolution_note(case: &Case, tables: &[(String, CrossvalTable)]) -> Option<String> {
    let k_failed = tables.iter().any(|(part, t)| {
        part == "flow" && t.failures().iter().any(|r| r.quantity == "permeability_m2")
    });
    if !k_failed {
        return None;
    }
    let d_m = case.particles.sauter_mean_diameter_m(case.seed);
    let h_m = case.pore.voxel_size_um * 1e-6;
    Some(format!(
        "note: permeability is compared on {:.1} voxels per particle diameter (d32 {:.2} µm, voxel {} µm). \
         At that resolution the pore throats are 1–2 voxels wide, where the two flow schemes differ \
         (measured on the demo's bulk at its default 16 voxels per diameter: native above OpenFOAM \
         by 4.5–8.8 % along x and y and 7.0–17.7 % along z, the most at 30 %; on its whole bed along \
         z: 13 / 5.9 / 2.6 % at 0 % and 16 / 9.4 / 4.2 % at 30 % for 10 / 20 / 40 voxels per \
         diameter). The gap halves with the voxel: the 2 % agreement needs about 50–80 voxels per diameter \
         (pore.voxel_size_um = {}–{}). See docs/validation-openfoam.md.",
        d_m / h_m,
        d_m * 1e6,
        case.pore.voxel_size_um,
        round_to_thousandths(d_m * 1e6 / 50.0),
        round_to_thousandths(d_m * 1e6 / 80.0)
    ))
}

/// A voxel size in µm as a user would type it (0.125, not 0.12 or 0.12500).
fn round_to_thousandths(um: f64) -> f64 {
    (um * 1000.0).round() / 1000.0
}

/// Run only the pore stage in a crossval DEM directory whose DEM outputs were written directly.
fn pore_only(rd: &RunDir, case: &Case, engine: DemEngine, opts: &RunOptions) -> Result<()> {
    // Give the DEM manifest the inputs `run` expects so the DEM stage is current.
    if let Some(mut m) = Manifest::read(&rd.dem()) {
        let expected = super::run::dem_inputs(case);
        if m.inputs != expected {
            m.notes.push(format!(
                "crossval: calendered the settled bed of the main run ({:?})",
                m.inputs
            ));
            m.inputs = expected;
            m.engine = engines::dem_engine_name(engine).into();
            m.write(&rd.dem())?;
        }
    }
    run(rd, opts).map(|_| ())
}

/// Put the native side first.
fn order(
    primary: CrossvalInputs,
    secondary: CrossvalInputs,
    primary_is_native: bool,
    tol: &Tolerances,
) -> CrossvalTable {
    if primary_is_native {
        compare(&primary, &secondary, tol)
    } else {
        compare(&secondary, &primary, tol)
    }
}

/// Engine label of the native side of the DEM comparison: the native engine
/// under the model LIGGGHTS-PUBLIC runs (no binder bonds, `liggghts_compat` contacts).
pub const NATIVE_COMPAT_LABEL: &str = "native(compat, no bonds)";

/// The same for a bed of clumps, which LIGGGHTS settles and the native engine
/// calenders from LIGGGHTS' degree-0 packing (LIGGGHTS-PUBLIC's `read_data` cannot
/// build `fix multisphere` bodies, so the native settled bed cannot be handed over).
pub const NATIVE_COMPAT_CLUMP_LABEL: &str = "native(compat, no bonds, liggghts bed)";

/// The case both DEM engines calender in the crossval: the user's case with
/// binder bonds off, `contact.liggghts_compat = true` (LIGGGHTS-PUBLIC 3.8 has no
/// bond model and its `edinburgh` damping differs from eq. 5) and one time step for
/// both (the case's `dem.timestep_s`, or when that is automatic the LIGGGHTS
/// engine's, which the native compat contacts are stable at); plate speed, EEPA
/// parameters and materials are the user's.
pub fn like_for_like_case(case: &Case) -> Result<Case> {
    let mut c = case.clone();
    c.bonds.enabled = false;
    c.contact.liggghts_compat = true;
    if c.dem.timestep_s <= 0.0 {
        c.dem.timestep_s = crate::engine::liggghts::LiggghtsParams::from_case(case)?.timestep_s;
    }
    Ok(c)
}

/// Write `case` as the resolved case of the side run directory `rd` and copy the
/// main run's plan next to it.
fn start_side(rd: &RunDir, case: &Case, plan: &Path) -> Result<()> {
    let text = crate::case::resolved::to_resolved_toml(case)?;
    super::manifest::write_atomic(&rd.resolved_case(), text.as_bytes())?;
    copy_file(plan, &rd.plan())
}

/// Run the DEM stage of a side run directory `rd` with `engine` under `case`:
/// calender `settled` (the main run's bed), or, when `settled` is `None`, settle and
/// calender the engine's own bed (the LIGGGHTS side of a clump bed, whose degree-0
/// packing the native side then calenders). Skipped when its manifest already
/// records these inputs; then voxelise.
fn dem_side(
    rd: &RunDir,
    case: &Case,
    engine: DemEngine,
    settled: Option<&Packing>,
    plan: &Path,
    quiet: bool,
) -> Result<()> {
    start_side(rd, case, plan)?;
    let settled_input = match settled {
        Some(p) => hash_json(p),
        None => format!("settled by {}", engines::dem_engine_name(engine)),
    };
    let inputs: BTreeMap<String, String> = [
        ("settled".to_string(), settled_input),
        ("case".to_string(), hash_json(case)),
    ]
    .into();
    let current = Manifest::read(&rd.dem()).is_some_and(|m| {
        m.inputs == inputs || m.notes.iter().any(|n| n.contains(&hash_json(&inputs)))
    });
    if !current {
        let _ = std::fs::remove_file(rd.dem().join(MANIFEST));
        let out = match settled {
            Some(p) => engines::calender_dem_from(
                engine,
                case,
                p,
                &rd.liggghts_dir(),
                &rd.logs(),
                &mut |_, _| {},
            )?,
            None => engines::run_dem(engine, case, rd, &mut |_, _| {})?,
        };
        let written = super::run::write_dem_outputs(rd, &out)?;
        let mut m = Manifest::new(
            "dem",
            "",
            engines::dem_engine_name(engine),
            &out.engine_version,
            inputs.clone(),
        );
        m.record_outputs(&rd.dem(), &written)?;
        m.notes = out.notes;
        let what = match settled {
            Some(_) => "calendered the settled bed of the main run".to_string(),
            None => format!(
                "settled and calendered a bed of the main run's case with {} for the other engine to calender",
                engines::dem_engine_name(engine)
            ),
        };
        m.notes
            .push(format!("crossval: {what} (inputs {})", hash_json(&inputs)));
        m.write(&rd.dem())?;
    }
    let opts = RunOptions {
        dem: Some(engine),
        stop_after: Some(Stage::Pore),
        quiet,
        ..RunOptions::default()
    };
    pore_only(rd, case, engine, &opts)
}

/// The DEM table: the run's settled bed (its first-degree packing) calendered by
/// the native engine and by LIGGGHTS under [`like_for_like_case`] (a LIGGGHTS run
/// is its own LIGGGHTS side). A bed of clumps goes the other way
/// ([`dem_clumps_like_for_like`]). Returns the table and info lines (the run's own
/// DEM when it used another model: shown, never compared).
fn dem_like_for_like(
    run_dir: &RunDir,
    case: &Case,
    dem_engine: DemEngine,
    tol: &Tolerances,
    quiet: bool,
) -> Result<(CrossvalTable, Vec<String>)> {
    if case.particles.shape == crate::case::schema::Shape::Ellipsoid {
        return dem_clumps_like_for_like(run_dir, case, dem_engine, tol, quiet);
    }
    let ll = like_for_like_case(case)?;
    let first = case.calendering.degrees_pct.first().copied().unwrap_or(0.0);
    let settled: Packing = read_json(&run_dir.packing(first))?;
    let lig_root = match dem_engine {
        DemEngine::Liggghts => run_dir.root.clone(),
        DemEngine::Native => {
            let rd = RunDir::new(run_dir.crossval().join("dem-liggghts"));
            dem_side(
                &rd,
                &ll,
                DemEngine::Liggghts,
                Some(&settled),
                &run_dir.plan(),
                quiet,
            )?;
            rd.root
        }
    };
    let (table, spread_line) = native_compat_against_liggghts(
        run_dir,
        &ll,
        &settled,
        NATIVE_COMPAT_LABEL,
        &lig_root,
        tol,
        quiet,
    )?;
    let mut info = vec![spread_line];
    if dem_engine == DemEngine::Native && (case.bonds.enabled || !case.contact.liggghts_compat) {
        info.push(format!(
            "dem: the run's own native DEM ({}) is a different model from LIGGGHTS' and is shown only: top pressure {}",
            own_model(case),
            own_pressures(run_dir)?
        ));
    }
    Ok((table, info))
}

/// The DEM table of a bed of clumps (parity 6c): LIGGGHTS settles and calenders
/// (a LIGGGHTS run is its own LIGGGHTS side; for a native run it runs in
/// `crossval/dem-liggghts/`), and the native engine calenders LIGGGHTS' degree-0
/// packing (`crossval/dem-native-compat/`), both under [`like_for_like_case`].
/// LIGGGHTS-PUBLIC cannot take the native settled bed: `read_data` cannot build
/// `fix multisphere` bodies. The table has porosity, top pressure and mean
/// inclination per degree; the native self-spread is measured on LIGGGHTS' bed. A
/// native run's own DEM settled another bed: shown, never compared.
fn dem_clumps_like_for_like(
    run_dir: &RunDir,
    case: &Case,
    dem_engine: DemEngine,
    tol: &Tolerances,
    quiet: bool,
) -> Result<(CrossvalTable, Vec<String>)> {
    let ll = like_for_like_case(case)?;
    let lig_root = match dem_engine {
        DemEngine::Liggghts => run_dir.root.clone(),
        DemEngine::Native => {
            let rd = RunDir::new(run_dir.crossval().join("dem-liggghts"));
            dem_side(&rd, &ll, DemEngine::Liggghts, None, &run_dir.plan(), quiet)?;
            rd.root
        }
    };
    let first = case.calendering.degrees_pct.first().copied().unwrap_or(0.0);
    let settled: Packing = read_json(&RunDir::new(lig_root.clone()).packing(first))?;
    let (table, spread_line) = native_compat_against_liggghts(
        run_dir,
        &ll,
        &settled,
        NATIVE_COMPAT_CLUMP_LABEL,
        &lig_root,
        tol,
        quiet,
    )?;
    let mut info = vec![
        format!(
            "dem: a bed of clumps: LIGGGHTS settled it ({} bodies) and both engines calendered LIGGGHTS' degree-0 packing (LIGGGHTS-PUBLIC's read_data cannot build fix multisphere bodies, so the native settled bed cannot be handed to it)",
            settled.bodies.len()
        ),
        spread_line,
    ];
    if dem_engine == DemEngine::Native {
        info.push(format!(
            "dem: the run's own native DEM settled a different bed (and ran {}): shown only, top pressure {}",
            own_model(case),
            own_pressures(run_dir)?
        ));
    }
    Ok((table, info))
}

/// The tail both DEM tables share: the native `liggghts_compat` engine calenders
/// `settled` in `crossval/dem-native-compat/` (labelled `native_label`), its
/// self-spread is measured on the same bed, and it is compared with the LIGGGHTS
/// run in `lig_root`, pressures marked where the spread exceeds the tolerance.
/// Returns the table and the self-spread line.
fn native_compat_against_liggghts(
    run_dir: &RunDir,
    ll: &Case,
    settled: &Packing,
    native_label: &str,
    lig_root: &Path,
    tol: &Tolerances,
    quiet: bool,
) -> Result<(CrossvalTable, String)> {
    let native_rd = RunDir::new(run_dir.crossval().join("dem-native-compat"));
    dem_side(
        &native_rd,
        ll,
        DemEngine::Native,
        Some(settled),
        &run_dir.plan(),
        quiet,
    )?;
    let native = dem_inputs_of(native_label, &native_rd.root)?;
    let liggghts = dem_inputs_of("liggghts", lig_root)?;
    let (spread_line, spread) = self_spread(&native_rd, ll, settled, &native)?;
    let mut table = compare(&native, &liggghts, tol);
    table.mark_self_spread("top_pressure_pa", &spread);
    Ok((table, spread_line))
}

/// The model the run's own native DEM used ("bonds on, seed contacts").
fn own_model(case: &Case) -> String {
    let bonds = if case.bonds.enabled { "on" } else { "off" };
    let contacts = if case.contact.liggghts_compat {
        "liggghts_compat"
    } else {
        "seed"
    };
    format!("bonds {bonds}, {contacts} contacts")
}

/// The run's own DEM top pressure per degree, for the "shown only" line.
fn own_pressures(run_dir: &RunDir) -> Result<String> {
    let own = dem_inputs_of("native", &run_dir.root)?;
    let p: Vec<String> = own
        .degrees
        .iter()
        .filter_map(|d| {
            d.top_pressure_pa
                .map(|p| format!("{} %: {p:.4e} Pa", format_degree(d.degree_pct)))
        })
        .collect();
    Ok(p.join(", "))
}

/// The DEM quantities of a run directory (porosity, top pressure, inclination).
fn dem_inputs_of(label: &str, root: &Path) -> Result<CrossvalInputs> {
    Ok(CrossvalInputs::from_run_dir(label, root)?.dem_only())
}

/// What [`self_spread`] stores in `dem-native-compat/dem/spread.json`.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
struct Spread {
    inputs: String,
    /// The perturbed time steps, one re-run each.
    time_steps_s: Vec<f64>,
    /// Per re-run: (degree, pressure).
    pressure_pa: Vec<Vec<(f64, f64)>>,
}

/// Time-step perturbations of the self-spread re-runs, in ulps. One re-run is not
/// enough: whether a small bed jams one way or the other is a discrete outcome, and a
/// single perturbation may follow the unperturbed run by chance (measured on the demo:
/// 0.0 % at 20 % with −1 ulp, 56 % with −2 ulps; docs/dem.md).
const SPREAD_ULPS: [i64; 3] = [-1, -2, 1];

/// The native engine against itself: the same bed calendered again with the time
/// step a few ulps off ([`SPREAD_ULPS`]). The largest relative pressure difference per
/// degree is the bed's own chaotic sensitivity (docs/dem.md); an engine difference
/// below it is not resolvable on this bed. Cached in `spread.json` next to the native
/// packings. Returns the printed line and the relative spread per degree.
fn self_spread(
    rd: &RunDir,
    case: &Case,
    settled: &Packing,
    native: &CrossvalInputs,
) -> Result<(String, Vec<(f64, f64)>)> {
    let mut params = crate::dem::DemParams::from_case(case);
    let dt = params
        .timestep_s
        .ok_or_else(|| Error::stage("crossval", "like-for-like case without a time step"))?;
    let steps: Vec<f64> = SPREAD_ULPS
        .iter()
        .map(|u| f64::from_bits(dt.to_bits().wrapping_add_signed(*u)))
        .collect();
    let key = hash_json(&(settled, case, &steps));
    let path = rd.dem().join("spread.json");
    let spread = match read_json::<Spread>(&path) {
        Ok(s) if s.inputs == key => s,
        _ => {
            let mut runs = Vec::new();
            for dt in &steps {
                params.timestep_s = Some(*dt);
                let out = crate::dem::calender_from(&params, settled, &mut |_| {})?;
                runs.push(
                    out.packings
                        .iter()
                        .map(|p| (p.degree_pct, p.top_pressure_pa))
                        .collect(),
                );
            }
            let s = Spread {
                inputs: key,
                time_steps_s: steps.clone(),
                pressure_pa: runs,
            };
            super::manifest::write_json_atomic(&path, &s)?;
            s
        }
    };
    let mut by_degree: Vec<(f64, f64)> = Vec::new();
    let mut parts: Vec<String> = Vec::new();
    for d in &native.degrees {
        let Some(p1) = d.top_pressure_pa.filter(|p| *p != 0.0) else {
            continue;
        };
        let others: Vec<f64> = spread
            .pressure_pa
            .iter()
            .filter_map(|run| run.iter().find(|(deg, _)| *deg == d.degree_pct))
            .map(|(_, p)| *p)
            .collect();
        if others.is_empty() {
            continue;
        }
        let rel = others
            .iter()
            .map(|p2| (p2 - p1).abs() / p1.abs())
            .fold(0.0, f64::max);
        by_degree.push((d.degree_pct, rel));
        let vals: Vec<String> = others.iter().map(|p| format!("{p:.3e}")).collect();
        parts.push(format!(
            "{} %: {} Pa (up to {:.1} %)",
            format_degree(d.degree_pct),
            vals.join(" / "),
            rel * 100.0
        ));
    }
    let line = format!(
        "dem: native against itself with the time step {} ulp off ({} s), pressure {}: where this self-spread exceeds the tolerance the pressure row is not judged (n/a): the bed's chaotic sensitivity, not an engine difference (a small bed; see docs/dem.md)",
        SPREAD_ULPS.map(|u| format!("{u:+}")).join("/"),
        spread
            .time_steps_s
            .iter()
            .map(|t| format!("{t:e}"))
            .collect::<Vec<_>>()
            .join(", "),
        parts.join(", ")
    );
    Ok((line, by_degree))
}
