//! The LIGGGHTS engine: calendering with LIGGGHTS-PUBLIC 3.8 (`calsim run --dem liggghts`).
//!
//! - [`params`]: [`LiggghtsParams`] (every value the decks need) and `from_case`.
//! - [`deck`]: tera templates (`templates/liggghts/`) → decks, plate STLs, `Allrun`,
//!   the data file of a given packing, the golden two-particle deck.
//! - [`output`]: `CALSIM_*`/thermo/ERROR lines, `post/pressure.txt`, dumps → [`Packing`]s.
//! - [`eepa`]: the analytic EEPA normal force (seed eq. 3–6) for the golden test.
//!
//! Entry points: [`prepare`] writes the case directory; [`run`] runs it and
//! returns the packings; [`calender_from`] calenders a given settled packing
//! (e.g. the native engine's, for cross-validation; spheres only: LIGGGHTS-PUBLIC's
//! `read_data` builds no `fix multisphere` bodies, so a clump bed goes the other way,
//! `dem::calender_from` on LIGGGHTS' settled packing).
//!
//! How LIGGGHTS' model differs from the seed's, said in [`LiggghtsOutput::notes`]
//! ([`LiggghtsParams::notes`]): no binder bonds, cohesion on or off, ξ = 1, its eq. 5
//! damping ~80× over-damped, tangential damping off, the rolling spring's lever.

pub mod deck;
pub mod eepa;
pub mod output;
pub mod params;

pub use deck::GoldenParams;
pub use params::{
    AdhesionModel, EepaParams, LiggghtsParams, MaterialProps, ParticleShape, SizeClass,
};

use crate::engine::runner::{self, ExternalCommand};
use crate::engine::tools;
use crate::model::Packing;
use crate::{Error, Result};
use output::RunLog;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::Duration;

/// What a LIGGGHTS run produced.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LiggghtsOutput {
    /// One packing per degree (engine "liggghts"), in `degrees_pct` order.
    pub packings: Vec<Packing>,
    /// Top plate during calendering: (time_s, strain, top_z_m, top_force_n, top_pressure_pa).
    pub pressure_history: Vec<(f64, f64, f64, f64, f64)>,
    /// E.g. "LIGGGHTS-PUBLIC 3.8.0".
    pub version: String,
    /// Departures from the seed's model and other facts for `dem.json`.
    pub notes: Vec<String>,
    pub wall_s: f64,
    /// Time steps run (settling + calendering).
    pub steps: u64,
    /// Clump volume error of the 9-sphere layout (per size class), if ellipsoids.
    pub clump_volume_errors: Vec<f64>,
    /// The command that was run.
    pub command: String,
}

/// Render decks, STL plates and `Allrun` into `dir` (`RUNDIR/dem/liggghts/`).
pub fn prepare(params: &LiggghtsParams, dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    deck::write_case(params, dir)
}

/// Run the prepared case in `dir` (rendering it first if absent); logs go to `log_dir`.
pub fn run(
    params: &LiggghtsParams,
    dir: &Path,
    log_dir: &Path,
    progress: &mut dyn FnMut(f64, &str),
) -> Result<LiggghtsOutput> {
    if !dir.join(deck::SETTLE_DECK).is_file() {
        prepare(params, dir)?;
    }
    run_deck(params, dir, log_dir, deck::SETTLE_DECK, progress)
}

/// Calender a given settled packing (spheres only) with LIGGGHTS: writes
/// `settled.data` + `in.calender_from` into `dir` and runs them. The returned
/// packings start with the given bed (degree 0) as LIGGGHTS sees it.
pub fn calender_from(
    params: &LiggghtsParams,
    settled: &Packing,
    dir: &Path,
    log_dir: &Path,
    progress: &mut dyn FnMut(f64, &str),
) -> Result<LiggghtsOutput> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    deck::write_calender_from(params, settled, dir)?;
    let mut out = run_deck(params, dir, log_dir, deck::CALENDER_FROM_DECK, progress)?;
    out.notes.push(format!(
        "calendered a given settled packing ({} engine, {} spheres) read with read_data",
        settled.engine,
        settled.spheres.len()
    ));
    Ok(out)
}

fn clear_outputs(dir: &Path) -> Result<()> {
    let post = dir.join("post");
    std::fs::create_dir_all(&post).map_err(|e| Error::io(&post, e))?;
    for entry in std::fs::read_dir(&post).map_err(|e| Error::io(&post, e))? {
        let entry = entry.map_err(|e| Error::io(&post, e))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        if name.ends_with(".dump") || name == "pressure.txt" {
            std::fs::remove_file(entry.path()).map_err(|e| Error::io(entry.path(), e))?;
        }
    }
    Ok(())
}

fn run_deck(
    params: &LiggghtsParams,
    dir: &Path,
    log_dir: &Path,
    deck_name: &str,
    progress: &mut dyn FnMut(f64, &str),
) -> Result<LiggghtsOutput> {
    let exe = tools::liggghts().ok_or_else(|| Error::ToolMissing {
        tool: "liggghts".into(),
        hint: tools::INSTALL_HINT.into(),
    })?;
    clear_outputs(dir)?;
    let log = log_dir.join(format!("dem-{}.log", deck_name.trim_start_matches("in.")));
    let mut cmd = ExternalCommand::new(&exe, dir, &log)
        .args(["-in", deck_name, "-log", "log.liggghts"])
        .envs(tools::liggghts_env());
    if let Some(t) = params.timeout_s {
        cmd = cmd.timeout(Duration::from_secs_f64(t));
    }
    let command = cmd.display();
    let mut runlog = RunLog::default();
    let (tx, rx) = std::sync::mpsc::channel::<String>();
    let outcome = std::thread::scope(|scope| {
        let handle = scope.spawn(move || {
            runner::run(&cmd, &mut |line: &str| {
                let _ = tx.send(line.to_string());
            })
        });
        for line in rx {
            if let Some(f) = runlog.line(&line) {
                let msg = match (&runlog.calender, runlog.last_step) {
                    (Some(_), Some(s)) => format!("calendering, step {s}"),
                    (None, Some(s)) => format!("settling, step {s}"),
                    _ => "starting".to_string(),
                };
                progress(f, &msg);
            }
            if line.starts_with("CALSIM_SNAPSHOT") {
                if let Some(s) = runlog.snapshots.last() {
                    progress(
                        progress_of(&runlog),
                        &format!("snapshot at {} %", s.degree_label),
                    );
                }
            }
        }
        handle.join()
    });
    let outcome = match outcome {
        Ok(r) => r,
        Err(_) => return Err(Error::stage("dem", "the LIGGGHTS runner thread panicked")),
    };
    let outcome = match outcome {
        Ok(o) => o,
        Err(e) => {
            if !runlog.errors.is_empty() {
                return Err(Error::stage(
                    "dem",
                    format!(
                        "LIGGGHTS stopped with: {}\n(command: {command}; log: {})",
                        runlog.errors.join("\n"),
                        log.display()
                    ),
                ));
            }
            return Err(e);
        }
    };
    if !runlog.errors.is_empty() {
        return Err(Error::stage(
            "dem",
            format!(
                "LIGGGHTS reported: {} (log: {})",
                runlog.errors.join("\n"),
                log.display()
            ),
        ));
    }
    collect(params, dir, &log, runlog, outcome.wall_s, command)
}

fn progress_of(r: &RunLog) -> f64 {
    match (r.calender, r.last_step) {
        (Some((start, n, _)), Some(s)) if n > 0 => {
            0.3 + 0.7 * ((s.saturating_sub(start)) as f64 / n as f64).min(1.0)
        }
        _ => 0.3,
    }
}

fn collect(
    params: &LiggghtsParams,
    dir: &Path,
    log: &Path,
    runlog: RunLog,
    wall_s: f64,
    command: String,
) -> Result<LiggghtsOutput> {
    let fail = |msg: String| Error::stage("dem", format!("{msg} (log: {})", log.display()));
    if runlog.done_step.is_none() {
        return Err(fail(
            "LIGGGHTS ended without finishing the calendering deck (no CALSIM_DONE line)".into(),
        ));
    }
    if runlog
        .warnings
        .iter()
        .any(|w| w.contains("Less insertions than requested"))
    {
        return Err(fail(format!(
            "LIGGGHTS inserted fewer than the {} particles requested: lower insertion_solid_fraction ({}) or give the domain more height (box.height_um)",
            params.count(),
            params.insertion_solid_fraction
        )));
    }
    let (calender_start, _, h0) = runlog
        .calender
        .ok_or_else(|| fail("no calendering phase in the LIGGGHTS output".into()))?;
    let mut notes = params.notes();
    if let Some((step, ke, _)) = runlog.settled {
        let limit = deck::settle_ke_limit(params)?;
        if ke.is_finite() && ke >= limit {
            notes.push(format!(
                "settling stopped at the step limit ({step} steps) with kinetic energy {ke:e} J above the threshold {limit:e} J"
            ));
        } else {
            notes.push(format!(
                "settled after {step} steps (kinetic energy {ke:e} J < {limit:e} J)"
            ));
        }
    }
    let expected_atoms: usize = params
        .sizes
        .iter()
        .map(|s| -> Result<usize> {
            Ok(s.count
                * params
                    .clump(s.diameter_m)?
                    .map(|c| c.spheres.len())
                    .unwrap_or(1))
        })
        .sum::<Result<usize>>()?;
    let mut packings = Vec::new();
    for &deg in &params.degrees_pct {
        let label = deck::degree_label(deg);
        let snap = runlog
            .snapshots
            .iter()
            .find(|s| s.degree_label == label)
            .ok_or_else(|| fail(format!("no snapshot line for degree {label} %")))?;
        let path = dir.join("post").join(format!("snap_{label}.dump"));
        let packing =
            output::packing_from_dump(params, &path, deg, snap.plate_z_m, snap.force_z_n)?;
        if packing.spheres.len() != expected_atoms {
            return Err(fail(format!(
                "snapshot at {label} % has {} spheres, expected {expected_atoms} (insertion incomplete or atoms lost; enlarge box.height_um or check the log)",
                packing.spheres.len()
            )));
        }
        packings.push(packing);
    }
    let l2 = params.box_side_m * params.box_side_m;
    let z0 = packings.first().map(|p| p.top_z_m).unwrap_or(f64::NAN);
    let history: Vec<(f64, f64, f64, f64, f64)> =
        output::read_history(&dir.join("post/pressure.txt"))?
            .into_iter()
            // The first record of a run can carry a doubled mesh force (LIGGGHTS 3.8).
            .filter(|(s, _, _)| *s > calender_start)
            .map(|(s, z, f)| (s as f64 * params.timestep_s, (z0 - z) / h0, z, f, f / l2))
            .collect();
    // The pressure at a degree: the same window mean as the native engine's.
    for pk in packings.iter_mut() {
        if let Some(p) =
            crate::dem::pressure::degree_pressure(history.iter().map(|h| (h.1, h.4)), pk.degree_pct)
        {
            pk.top_pressure_pa = p;
        }
    }
    let clump_volume_errors = params
        .sizes
        .iter()
        .filter_map(|s| {
            params
                .clump(s.diameter_m)
                .ok()
                .flatten()
                .map(|c| c.volume_error)
        })
        .collect::<Vec<_>>();
    if let Some(e) = clump_volume_errors.iter().map(|e| e.abs()).reduce(f64::max) {
        notes.push(format!("9-sphere clump volume error {e:.2e} (calsim ClumpLayout, radii scaled to the ellipsoid volume)"));
    }
    for w in &runlog.warnings {
        // Benign in these decks: the contact-model whitelist, re-set thermo styles,
        // the mesh-outside-box notice for plates that span the periodic box exactly.
        let benign = [
            "whitelist",
            "thermo_style",
            "Not all nodes of fix mesh inside",
        ];
        if !benign.iter().any(|b| w.contains(b)) && w.len() > 12 {
            notes.push(format!("LIGGGHTS {w}"));
        }
    }
    Ok(LiggghtsOutput {
        packings,
        pressure_history: history,
        version: runlog
            .version
            .unwrap_or_else(|| "LIGGGHTS (unknown version)".into()),
        notes,
        wall_s,
        steps: runlog.done_step.unwrap_or(0),
        clump_volume_errors,
        command,
    })
}

/// Where `run` writes its log for a deck, for the workflow's manifests.
pub fn log_file(log_dir: &Path, deck_name: &str) -> PathBuf {
    log_dir.join(format!("dem-{}.log", deck_name.trim_start_matches("in.")))
}
