//! `calsim crossval`: run the engine that has not run yet on the same inputs
//! and compare, and `calsim reproduce`: re-run an archive and compare.
//!
//! Cross-validation works in `RUNDIR/crossval/`, keeping the run itself untouched:
//! - `dem-<other>/`: the other DEM engine calenders the run's settled bed (its
//!   degree-0 packing), then the pore stage voxelises those packings;
//! - `flow-<other>/`: the run's own packings and pore voxels, solved with the
//!   other flow engine.
//!
//! Each is a run directory of its own (so `calsim status` and `collect` work
//! on it). The tables compare native against external for every quantity
//! both sides have (`report::crossval`).

use super::engines;
use super::manifest::{hash_json, read_json, Manifest, MANIFEST};
use super::run::{load_resolved, run, RunOptions};
use super::rundir::RunDir;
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
    };
    let label = |dem: DemEngine, flow: Option<FlowEngine>| match flow {
        None => engines::dem_engine_name(dem).to_string(),
        Some(f) => format!(
            "{}+{}",
            engines::dem_engine_name(dem),
            engines::flow_engine_name(f)
        ),
    };

    // DEM: the other engine calenders the same settled bed.
    let other_dem = match dem_engine {
        DemEngine::Native => DemEngine::Liggghts,
        DemEngine::Liggghts => DemEngine::Native,
    };
    let first = case.calendering.degrees_pct.first().copied().unwrap_or(0.0);
    let dem_rd = RunDir::new(
        run_dir
            .crossval()
            .join(format!("dem-{}", engines::dem_engine_name(other_dem))),
    );
    let dem_part = (|| -> Result<CrossvalTable> {
        copy_file(&run_dir.resolved_case(), &dem_rd.resolved_case())?;
        copy_file(&run_dir.plan(), &dem_rd.plan())?;
        let settled: Packing = read_json(&run_dir.packing(first))?;
        let inputs: BTreeMap<String, String> = [
            ("settled".to_string(), hash_json(&settled)),
            ("case".to_string(), hash_json(&case)),
        ]
        .into();
        let current = Manifest::read(&dem_rd.dem()).is_some_and(|m| m.inputs == inputs);
        if !current {
            let _ = std::fs::remove_file(dem_rd.dem().join(MANIFEST));
            let out = engines::calender_dem_from(
                other_dem,
                &case,
                &settled,
                &dem_rd.liggghts_dir(),
                &dem_rd.logs(),
                &mut |_, _| {},
            )?;
            super::run::write_dem_outputs(&dem_rd, &out)?;
            let mut m = Manifest::new(
                "dem",
                "",
                engines::dem_engine_name(other_dem),
                &out.engine_version,
                inputs,
            );
            m.notes = out.notes;
            m.write(&dem_rd.dem())?;
        }
        // Voxelise the other engine's packings (the DEM stage is skipped: its
        // manifest is replaced by one with the run's own DEM inputs).
        let opts = RunOptions {
            dem: Some(other_dem),
            stop_after: Some(Stage::Pore),
            quiet,
            ..RunOptions::default()
        };
        pore_only(&dem_rd, &case, other_dem, &opts)?;
        let mut primary = CrossvalInputs::from_run_dir(&label(dem_engine, None), &run_dir.root)?;
        let mut secondary = CrossvalInputs::from_run_dir(&label(other_dem, None), &dem_rd.root)?;
        // Only DEM quantities belong to this part (flow is compared on the same voxels below).
        for d in primary
            .degrees
            .iter_mut()
            .chain(secondary.degrees.iter_mut())
        {
            d.permeability_m2.clear();
            d.tortuosity_streamline.clear();
        }
        Ok(order(
            primary,
            secondary,
            dem_engine == DemEngine::Native,
            &tol,
        ))
    })();
    match dem_part {
        Ok(t) => outcome.tables.push(("dem".into(), t)),
        Err(e) => outcome.skipped.push(format!(
            "dem ({} vs {}): {e}",
            engines::dem_engine_name(dem_engine),
            engines::dem_engine_name(other_dem)
        )),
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
            let flow_rd = RunDir::new(
                run_dir
                    .crossval()
                    .join(format!("flow-{}", engines::flow_engine_name(other))),
            );
            let part = (|| -> Result<CrossvalTable> {
                copy_file(&run_dir.resolved_case(), &flow_rd.resolved_case())?;
                copy_file(&run_dir.plan(), &flow_rd.plan())?;
                copy_tree(&run_dir.dem(), &flow_rd.dem())?;
                copy_tree(&run_dir.root.join("pore"), &flow_rd.root.join("pore"))?;
                let opts = RunOptions {
                    dem: Some(dem_engine),
                    flow: Some(other),
                    stop_after: Some(Stage::Flow),
                    quiet,
                    ..RunOptions::default()
                };
                run(&flow_rd, &opts)?;
                let primary =
                    CrossvalInputs::from_run_dir(&label(dem_engine, Some(flow)), &run_dir.root)?
                        .flow_only();
                let secondary =
                    CrossvalInputs::from_run_dir(&label(dem_engine, Some(other)), &flow_rd.root)?
                        .flow_only();
                Ok(order(primary, secondary, flow == FlowEngine::Native, &tol))
            })();
            match part {
                Ok(t) => outcome.tables.push(("flow".into(), t)),
                Err(e) => outcome.skipped.push(format!("flow: {e}")),
            }
        }
        None => outcome
            .skipped
            .push("flow: the flow stage has not finished for any item".into()),
    }
    Ok(outcome)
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
