//! `calsim run`: the stages of a prepared run directory, in order, skipping
//! every item whose manifest matches its inputs.
//!
//! dem (one item) → pore (one item per degree) → flow (degree × direction) →
//! cell (per degree, optional). Each item writes its outputs, then its
//! manifest; a failed item writes `failure.json`, the others still run, and
//! the run ends with an error listing the failures (exit 1). Pore and flow
//! items run on `--jobs` workers; each worker's native solver gets its share
//! of the cores, so the machine is not oversubscribed.

use super::engines::{self, CellEngine};
use super::flow_item::{self, FlowItem};
use super::lock::RunLock;
use super::manifest::{
    hash_file, hash_json, is_current, read_json, write_atomic, write_failure, write_json_atomic,
    Manifest,
};
use super::plan::Stage;
use super::progress::StageBar;
use super::rundir::{format_degree, RunDir};
use crate::case::{parse_case, Case, DemEngine, FlowEngine};
use crate::model::{Axis, Packing, PoreSummary};
use crate::{Error, Result};
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

/// Options of `calsim run` (engine flags override the case file).
#[derive(Debug, Clone)]
pub struct RunOptions {
    pub dem: Option<DemEngine>,
    pub flow: Option<FlowEngine>,
    pub cell: Option<CellEngine>,
    pub jobs: usize,
    pub stop_after: Option<Stage>,
    pub force: bool,
    pub quiet: bool,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            dem: None,
            flow: None,
            cell: None,
            jobs: 1,
            stop_after: None,
            force: false,
            quiet: true,
        }
    }
}

/// What a run did, per stage: items run and items skipped as current.
#[derive(Debug, Clone, Default)]
pub struct RunReport {
    pub ran: BTreeMap<String, usize>,
    pub skipped: BTreeMap<String, usize>,
    pub notes: Vec<String>,
}

/// Load the resolved case of a run directory.
pub fn load_resolved(run_dir: &RunDir) -> Result<Case> {
    let path = run_dir.resolved_case();
    if !path.is_file() {
        return Err(Error::not_a_run_dir(&run_dir.root, "no case.resolved.toml"));
    }
    let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
    Ok(parse_case(&text, &path)?.case)
}

/// The parts of the case the DEM stage depends on (its manifest input).
pub fn dem_inputs(case: &Case) -> BTreeMap<String, String> {
    let mut m = BTreeMap::new();
    m.insert(
        "case.dem".to_string(),
        hash_json(&(
            case.seed,
            &case.particles,
            &case.domain,
            &case.calendering,
            &case.materials,
            &case.contact,
            &case.bonds,
            {
                let mut d = case.dem.clone();
                d.engine = DemEngine::Native; // the engine is recorded separately
                d
            },
        )),
    );
    m
}

/// Run every stage of `run_dir` (up to `stop_after`).
pub fn run(run_dir: &RunDir, opts: &RunOptions) -> Result<RunReport> {
    let case = load_resolved(run_dir)?;
    preflight(run_dir, &case, opts)?;
    let _lock = RunLock::acquire(&run_dir.lock())?;
    super::manifest::remove_stale_temps(&run_dir.root);
    let mut report = RunReport::default();
    let dem_engine = opts.dem.unwrap_or(case.dem.engine);
    let flow_engine = opts.flow.unwrap_or(case.flow.engine);

    run_dem_stage(run_dir, &case, dem_engine, opts, &mut report)?;
    stop_if_interrupted()?;
    if opts.stop_after == Some(Stage::Dem) {
        return Ok(report);
    }
    let mut failures = Vec::new();
    run_pore_stage(run_dir, &case, opts, &mut report, &mut failures)?;
    stop_if_interrupted()?;
    if opts.stop_after == Some(Stage::Pore) {
        return finish(report, failures);
    }
    run_flow_stage(
        run_dir,
        &case,
        flow_engine,
        opts,
        &mut report,
        &mut failures,
    )?;
    stop_if_interrupted()?;
    if opts.stop_after == Some(Stage::Flow) {
        return finish(report, failures);
    }
    let cell = opts.cell.unwrap_or(case.cell.engine);
    if cell != CellEngine::None {
        run_cell_stage(run_dir, &case, cell, opts, &mut report, &mut failures)?;
        stop_if_interrupted()?;
    }
    finish(report, failures)
}

/// After Ctrl-C or SIGTERM the run stops: no further stage or item starts, and every
/// finished item is kept (it wrote its manifest).
fn stop_if_interrupted() -> Result<()> {
    match crate::engine::interrupt::requested() {
        Some(_) => Err(Error::Interrupted),
        None => Ok(()),
    }
}

/// Refusals that depend on this machine or on the run's engine flags, before any stage
/// starts (exit 2): a pore grid beyond this machine's memory, a cell model (from `--cell`)
/// whose direction is not solved.
fn preflight(run_dir: &RunDir, case: &Case, opts: &RunOptions) -> Result<()> {
    let case_error = |field: &str, value: String, message: String| Error::Case {
        file: run_dir.resolved_case(),
        line: None,
        field: field.to_string(),
        value: Some(value),
        message,
    };
    let stops_before_pore = opts.stop_after == Some(Stage::Dem);
    if let (false, Some(e)) = (
        stops_before_pore,
        crate::case::validate::grid_exceeds_this_machine(case),
    ) {
        return Err(case_error(
            "pore.voxel_size_um",
            crate::case::validate::fmt_num(case.pore.voxel_size_um),
            format!(
                "{}; change it in the case file and run `calsim prepare --force`",
                e.describe("this machine's")
            ),
        ));
    }
    let flow = opts.flow.unwrap_or(case.flow.engine);
    let absolute = std::path::absolute(&run_dir.root).unwrap_or_else(|_| run_dir.root.clone());
    if flow == FlowEngine::Openfoam
        && !stops_before_pore
        && absolute.to_string_lossy().chars().any(char::is_whitespace)
    {
        return Err(Error::Usage(format!(
            "{}: the run directory's path holds a space, which OpenFOAM's tools (checkMesh, simpleFoam) cannot take in a case path; move or link the run directory to a path without spaces",
            absolute.display()
        )));
    }
    let cell = opts.cell.unwrap_or(case.cell.engine);
    if let Some(message) = crate::case::validate::cell_direction_problem(case, cell) {
        return Err(case_error(
            "cell.direction",
            format!("\"{}\"", case.cell.direction),
            message,
        ));
    }
    Ok(())
}

fn finish(report: RunReport, failures: Vec<String>) -> Result<RunReport> {
    if failures.is_empty() {
        Ok(report)
    } else {
        Err(Error::stage(
            "run",
            format!(
                "{} item(s) failed; finished items are kept (see `calsim status`):\n  {}",
                failures.len(),
                failures.join("\n  ")
            ),
        ))
    }
}

fn run_dem_stage(
    run_dir: &RunDir,
    case: &Case,
    engine: DemEngine,
    opts: &RunOptions,
    report: &mut RunReport,
) -> Result<()> {
    let dir = run_dir.dem();
    let name = engines::dem_engine_name(engine);
    let inputs = dem_inputs(case);
    let all_packings = case
        .calendering
        .degrees_pct
        .iter()
        .all(|d| run_dir.packing(*d).is_file());
    if !opts.force && all_packings && is_current(&dir, name, &inputs) {
        *report.skipped.entry("dem".into()).or_default() += 1;
        return Ok(());
    }
    std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
    let _ = std::fs::remove_file(dir.join(super::manifest::MANIFEST));
    let bar = StageBar::new(opts.quiet, &format!("dem ({name})"), 1000);
    let start = Instant::now();
    let result = engines::run_dem(engine, case, run_dir, &mut |f, msg| {
        bar.set_fraction(f, msg)
    });
    bar.finish();
    let out = match result {
        Ok(o) => o,
        Err(e) => {
            let _ = write_failure(&dir, "dem", "", name, &e);
            return Err(e);
        }
    };
    let written = write_dem_outputs(run_dir, &out)?;
    let mut m = Manifest::new("dem", "", name, &out.engine_version, inputs);
    m.record_outputs(&dir, &written)?;
    m.wall_s = start.elapsed().as_secs_f64();
    m.notes = out.notes.clone();
    m.write(&dir)?;
    report.notes.extend(out.notes);
    *report.ran.entry("dem".into()).or_default() += 1;
    Ok(())
}

/// Write a DEM stage's outputs (packings, `pressure.csv`, `dem.json`) into `run_dir` and
/// return their paths; the caller records them in the manifest it writes after them.
pub fn write_dem_outputs(
    run_dir: &RunDir,
    out: &engines::DemStageOutput,
) -> Result<Vec<std::path::PathBuf>> {
    let mut written = Vec::new();
    for p in &out.packings {
        let path = run_dir.packing(p.degree_pct);
        write_json_atomic(&path, p)?;
        written.push(path);
    }
    let mut csv = String::from("time_s,strain,top_z_m,top_force_n,top_pressure_pa\n");
    for r in &out.pressure_history {
        csv.push_str(&format!(
            "{:e},{:e},{:e},{:e},{:e}\n",
            r[0], r[1], r[2], r[3], r[4]
        ));
    }
    write_atomic(&run_dir.pressure_csv(), csv.as_bytes())?;
    write_json_atomic(&run_dir.dem_info(), &out.info)?;
    written.extend([run_dir.pressure_csv(), run_dir.dem_info()]);
    Ok(written)
}

/// Run `work` over `items` on `jobs` workers; each worker gets a rayon pool
/// with its share of the cores of the pool the run is in (the global pool, or a
/// study member's share when several members run at once). Results come back in
/// item order.
fn for_each_item<T: Sync, R: Send>(
    items: &[T],
    jobs: usize,
    work: impl Fn(&T, usize) -> R + Sync,
) -> Vec<R> {
    let cores = rayon::current_num_threads().max(1);
    let jobs = jobs.clamp(1, items.len().max(1));
    let threads = (cores / jobs).max(1);
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<R>>> = Mutex::new((0..items.len()).map(|_| None).collect());
    std::thread::scope(|s| {
        for _ in 0..jobs {
            s.spawn(|| {
                let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build();
                loop {
                    let i = next.fetch_add(1, Ordering::SeqCst);
                    // After Ctrl-C no new item starts.
                    if i >= items.len() || crate::engine::interrupt::requested().is_some() {
                        break;
                    }
                    let r = match &pool {
                        Ok(p) => p.install(|| work(&items[i], threads)),
                        Err(_) => work(&items[i], threads),
                    };
                    if let Ok(mut v) = results.lock() {
                        v[i] = Some(r);
                    }
                }
            });
        }
    });
    results
        .into_inner()
        .unwrap_or_default()
        .into_iter()
        .flatten()
        .collect()
}

/// The inputs of a pore item (its manifest's `inputs` when current).
pub(crate) fn pore_inputs(
    run_dir: &RunDir,
    case: &Case,
    degree: f64,
) -> Result<BTreeMap<String, String>> {
    let mut m = BTreeMap::new();
    m.insert("packing".into(), hash_file(&run_dir.packing(degree))?);
    m.insert(
        "case.pore".into(),
        hash_json(&(
            &case.pore,
            &case.flow.directions,
            case.flow.boundary_xy,
            case.flow.boundary_z,
        )),
    );
    Ok(m)
}

fn run_pore_stage(
    run_dir: &RunDir,
    case: &Case,
    opts: &RunOptions,
    report: &mut RunReport,
    failures: &mut Vec<String>,
) -> Result<()> {
    let degrees = case.calendering.degrees_pct.clone();
    let bar = StageBar::new(opts.quiet, "pore", degrees.len() as u64);
    let outcomes = for_each_item(&degrees, opts.jobs, |&deg, _threads| -> Result<bool> {
        let dir = run_dir.pore(deg);
        let item = format_degree(deg);
        let inputs = pore_inputs(run_dir, case, deg)?;
        if !opts.force && is_current(&dir, "native", &inputs) && dir.join("solid.npy").is_file() {
            bar.inc(&item);
            return Ok(false);
        }
        std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
        let start = Instant::now();
        let packing: Packing = read_json(&run_dir.packing(deg))?;
        let result = engines::run_pore(case, &packing).and_then(|(summary, grid)| {
            write_json_atomic(&dir.join("pore.json"), &summary)?;
            engines::write_solid_npy(&grid, &dir.join("solid.npy"))?;
            let mut m = Manifest::new(
                "pore",
                &item,
                "native",
                &format!("calsim {}", crate::VERSION),
                inputs,
            );
            m.record_outputs(&dir, &["pore.json", "solid.npy"])?;
            m.wall_s = start.elapsed().as_secs_f64();
            m.write(&dir)
        });
        bar.inc(&item);
        record_outcome(result, &dir, "pore", &item, "native")
    });
    bar.finish();
    tally("pore", &degree_items(&degrees), outcomes, report, failures);
    Ok(())
}

/// An item's result: `Ok(true)` when it ran; on failure its `failure.json` is written.
fn record_outcome(
    result: Result<()>,
    dir: &std::path::Path,
    stage: &str,
    item: &str,
    engine: &str,
) -> Result<bool> {
    match result {
        Ok(()) => Ok(true),
        Err(e) => {
            let _ = write_failure(dir, stage, item, engine, &e);
            Err(e)
        }
    }
}

/// Item names of a per-degree stage, as its directories are named.
fn degree_items(degrees: &[f64]) -> Vec<String> {
    degrees.iter().map(|d| format_degree(*d)).collect()
}

/// Count ran / skipped items per stage and collect the failures.
fn tally(
    stage: &str,
    items: &[String],
    outcomes: Vec<Result<bool>>,
    report: &mut RunReport,
    failures: &mut Vec<String>,
) {
    for (item, o) in items.iter().zip(outcomes) {
        match o {
            Ok(true) => *report.ran.entry(stage.into()).or_default() += 1,
            Ok(false) => *report.skipped.entry(stage.into()).or_default() += 1,
            Err(e) => failures.push(format!("{stage} {item}: {e}")),
        }
    }
}

/// The inputs of a flow item of degree `deg` (any direction): its manifest's `inputs`
/// when current.
pub(crate) fn flow_inputs(
    run_dir: &RunDir,
    case: &Case,
    deg: f64,
) -> Result<BTreeMap<String, String>> {
    let mut flow_case = case.flow.clone();
    flow_case.engine = FlowEngine::Native; // recorded separately
    let mut inputs = BTreeMap::new();
    inputs.insert(
        "solid".to_string(),
        hash_file(&run_dir.pore(deg).join("solid.npy"))?,
    );
    inputs.insert("case.flow".to_string(), hash_json(&flow_case));
    // The packing gives the bed's true height, the coarse companion grid and (with
    // sub-voxel walls) the surfaces: it is an input.
    inputs.insert("packing".to_string(), hash_file(&run_dir.packing(deg))?);
    Ok(inputs)
}

/// The inputs of the cell item of degree `deg` (its manifest's `inputs` when current).
pub(crate) fn cell_inputs(
    run_dir: &RunDir,
    case: &Case,
    deg: f64,
) -> Result<BTreeMap<String, String>> {
    let first = case.calendering.degrees_pct.first().copied().unwrap_or(deg);
    let radius = engines::cell_particle_radius_m(case);
    let mut inputs = BTreeMap::new();
    inputs.insert(
        "pore".to_string(),
        hash_file(&run_dir.pore(deg).join("pore.json"))?,
    );
    inputs.insert(
        "pore_uncalendered".to_string(),
        hash_file(&run_dir.pore(first).join("pore.json"))?,
    );
    inputs.insert(
        "transport".to_string(),
        hash_file(
            &run_dir
                .flow(deg, case.cell.direction)
                .join("transport.json"),
        )?,
    );
    inputs.insert("case.cell".to_string(), hash_json(&(&case.cell, radius)));
    Ok(inputs)
}

fn run_flow_stage(
    run_dir: &RunDir,
    case: &Case,
    engine: FlowEngine,
    opts: &RunOptions,
    report: &mut RunReport,
    failures: &mut Vec<String>,
) -> Result<()> {
    let name = engines::flow_engine_name(engine);
    let items: Vec<(f64, Axis)> = case
        .calendering
        .degrees_pct
        .iter()
        .flat_map(|d| case.flow.directions.iter().map(move |a| (*d, *a)))
        .collect();
    let bar = StageBar::new(opts.quiet, &format!("flow ({name})"), items.len() as u64);
    let outcomes = for_each_item(&items, opts.jobs, |&(deg, axis), threads| -> Result<bool> {
        let dir = run_dir.flow(deg, axis);
        let item = format!("{}/{}", format_degree(deg), axis);
        let solid = run_dir.pore(deg).join("solid.npy");
        if !solid.is_file() {
            return Err(Error::stage(
                "flow",
                format!("{item}: the pore stage has not finished for this degree"),
            ));
        }
        let inputs = flow_inputs(run_dir, case, deg)?;
        let packing: Packing = read_json(&run_dir.packing(deg))?;
        if !opts.force && is_current(&dir, name, &inputs) && dir.join("transport.json").is_file() {
            bar.inc(&item);
            return Ok(false);
        }
        std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
        let start = Instant::now();
        let summary: PoreSummary = read_json(&run_dir.pore(deg).join("pore.json"))?;
        let result = engines::read_solid_npy(&solid, summary.voxel_size_m).and_then(|grid| {
            let fi = FlowItem {
                grid: &grid,
                axis,
                engine,
                dir: dir.clone(),
                log_dir: run_dir.logs(),
                threads,
                packing: Some(&packing),
                bulk: summary.bulk.as_ref(),
                diameter_m: engines::particle_diameter_m(case),
            };
            let (transport, field) = flow_item::run_flow(case, &fi)?;
            if let Some(f) = field {
                write_json_atomic(&dir.join("field.json"), &f)?;
            }
            write_json_atomic(&dir.join("transport.json"), &transport)?;
            let mut m = Manifest::new(
                "flow",
                &item,
                name,
                &engines::flow_engine_version(engine),
                inputs,
            );
            // Not field.json: archives leave it out unless asked, and no number comes from it.
            m.record_outputs(&dir, &["transport.json"])?;
            m.wall_s = start.elapsed().as_secs_f64();
            m.write(&dir)
        });
        bar.inc(&item);
        record_outcome(result, &dir, "flow", &item, name)
    });
    bar.finish();
    let names: Vec<String> = items
        .iter()
        .map(|(d, a)| format!("{}/{}", format_degree(*d), a))
        .collect();
    tally("flow", &names, outcomes, report, failures);
    Ok(())
}

fn run_cell_stage(
    run_dir: &RunDir,
    case: &Case,
    engine: CellEngine,
    opts: &RunOptions,
    report: &mut RunReport,
    failures: &mut Vec<String>,
) -> Result<()> {
    let name = engine.name();
    let degrees = case.calendering.degrees_pct.clone();
    let Some(&first) = degrees.first() else {
        return Ok(());
    };
    let axis = case.cell.direction;
    let radius = engines::cell_particle_radius_m(case);
    let bar = StageBar::new(opts.quiet, &format!("cell ({name})"), degrees.len() as u64);
    // PyBaMM runs are separate processes; native ones are cheap: one worker each.
    let outcomes = for_each_item(&degrees, opts.jobs, |&deg, _threads| -> Result<bool> {
        let dir = run_dir.cell(deg);
        let item = format_degree(deg);
        let pore_path = run_dir.pore(deg).join("pore.json");
        let base_path = run_dir.pore(first).join("pore.json");
        let flow_path = run_dir.flow(deg, axis).join("transport.json");
        for p in [&pore_path, &base_path, &flow_path] {
            if !p.is_file() {
                return Err(Error::stage(
                    "cell",
                    format!("{item}: {} is missing (the pore and flow stages must finish first; the cell model uses direction {axis})", run_dir.rel(p).display()),
                ));
            }
        }
        let inputs = cell_inputs(run_dir, case, deg)?;
        if !opts.force && is_current(&dir, name, &inputs) && dir.join("cell.json").is_file() {
            bar.inc(&item);
            return Ok(false);
        }
        std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
        let start = Instant::now();
        let result = (|| -> Result<()> {
            let pore: PoreSummary = read_json(&pore_path)?;
            let base: PoreSummary = read_json(&base_path)?;
            let transport: crate::model::DirectionTransport = read_json(&flow_path)?;
            let cell_inputs =
                crate::cell::CellInputs::from_stage_results(&pore, &base, &transport, radius);
            let cell_case = crate::case::cell::CellCase {
                engine,
                ..case.cell.clone()
            };
            // Writes cell.json (and, for PyBaMM, its script and output in pybamm/).
            engines::run_cell(&cell_case, &cell_inputs, &dir, &run_dir.logs())?;
            let version = match engine {
                CellEngine::Pybamm => "PyBaMM".to_string(),
                _ => format!("calsim {}", crate::VERSION),
            };
            let mut m = Manifest::new("cell", &item, name, &version, inputs);
            m.record_outputs(&dir, &["cell.json"])?;
            m.wall_s = start.elapsed().as_secs_f64();
            m.write(&dir)
        })();
        bar.inc(&item);
        record_outcome(result, &dir, "cell", &item, name)
    });
    bar.finish();
    tally("cell", &degree_items(&degrees), outcomes, report, failures);
    Ok(())
}
