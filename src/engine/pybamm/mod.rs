//! The PyBaMM cell-model engine: render one Python script per degree, run it
//! in the calsim venv, parse its JSON.
//!
//! - [`prepare`]: render `templates/pybamm/run_pybamm.py.tera` into the degree's
//!   `pybamm/` directory (runnable by hand, see the script header).
//! - [`run`]: run it with [`crate::engine::runner`] (`PYBAMM_DISABLE_TELEMETRY=true`)
//!   and parse the output into a [`CellResult`].
//! - [`parse`]: read a finished `cell_pybamm.json` (testable without Python).
//!
//! The model is PyBaMM's `cell.model` class (DFN by default) with options
//! `thermal = "lumped"` and `transport efficiency = "tortuosity factor"`,
//! the coupling of [`crate::cell::inputs`] applied to the chosen parameter set.

mod parse;

pub use parse::parse;

use crate::case::cell::CellCase;
use crate::cell::CellInputs;
use crate::engine::{runner, tools};
use crate::model::CellResult;
use crate::{Error, Result};
use serde_json::json;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// The template, compiled into the binary.
pub const TEMPLATE: &str = include_str!("../../../templates/pybamm/run_pybamm.py.tera");
/// The rendered script's file name.
pub const SCRIPT: &str = "run_pybamm.py";
/// The JSON the script writes.
pub const OUTPUT: &str = "cell_pybamm.json";

/// Degree as a directory / log name: "10", "12.5" (the run directory's own label).
pub fn degree_label(degree_pct: f64) -> String {
    crate::model::format_degree(degree_pct)
}

/// The configuration the script embeds (everything it needs, nothing else).
fn config(case: &CellCase, inputs: &CellInputs) -> Result<serde_json::Value> {
    inputs.check()?;
    let tau = inputs.tortuosity(case)?;
    Ok(json!({
        "degree_pct": inputs.degree_pct,
        "model": case.model.name(),
        "parameter_set": case.parameter_set,
        "c_rate": case.c_rate,
        "ambient_c": case.ambient_c,
        "format": match case.format {
            crate::case::cell::CellFormat::Pouch => "pouch",
            crate::case::cell::CellFormat::Set => "set",
        },
        "pouch_capacity_ah": case.pouch_capacity_ah,
        "pouch_height_m": case.pouch_height_m,
        "pouch_width_m": case.pouch_width_m,
        "heat_transfer_w_m2_k": case.heat_transfer_w_m2_k,
        "mesh_points_x": case.mesh_points_x,
        "mesh_points_r": case.mesh_points_r,
        "output_points": case.output_points,
        "overrides": case.overrides,
        "cathode": {
            "porosity": inputs.porosity,
            "tortuosity": tau,
            "thickness_scale": inputs.thickness_scale,
            "porosity_uncalendered": inputs.porosity_uncalendered,
            "particle_radius_m": inputs.particle_radius_m,
        },
        "output": OUTPUT,
    }))
}

/// Render the script into `dir` (created), e.g. `RUNDIR/cell/<deg>/pybamm/`.
pub fn prepare(case: &CellCase, inputs: &CellInputs, dir: &Path) -> Result<()> {
    if let Some((field, msg)) = case.validate().into_iter().next() {
        return Err(Error::Usage(format!("{field}: {msg}")));
    }
    let cfg = serde_json::to_string_pretty(&config(case, inputs)?)
        .map_err(|e| Error::stage("cell", format!("cannot encode the PyBaMM config: {e}")))?;
    let mut ctx = tera::Context::new();
    ctx.insert("config", &cfg);
    ctx.insert("calsim_version", crate::VERSION);
    ctx.insert("degree", &degree_label(inputs.degree_pct));
    ctx.insert("output", OUTPUT);
    let text = tera::Tera::one_off(TEMPLATE, &ctx, false)
        .map_err(|e| Error::stage("cell", format!("cannot render {SCRIPT}: {e:?}")))?;
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let path = dir.join(SCRIPT);
    std::fs::write(&path, text).map_err(|e| Error::io(&path, e))?;
    Ok(())
}

/// The log file of one degree: `log_dir/cell-<deg>.log` (as `runner::log_path`).
pub fn log_file(log_dir: &Path, degree_pct: f64) -> PathBuf {
    log_dir.join(format!("cell-{}.log", degree_label(degree_pct)))
}

/// Run the script in `dir` (rendering it first when absent) and parse its output.
pub fn run(case: &CellCase, inputs: &CellInputs, dir: &Path, log_dir: &Path) -> Result<CellResult> {
    let python = tools::pybamm_python().ok_or_else(|| Error::ToolMissing {
        tool: "PyBaMM (python with pybamm)".into(),
        hint: tools::INSTALL_HINT.into(),
    })?;
    if !dir.join(SCRIPT).is_file() {
        prepare(case, inputs, dir)?;
    }
    let out = dir.join(OUTPUT);
    if out.exists() {
        std::fs::remove_file(&out).map_err(|e| Error::io(&out, e))?;
    }
    let cmd = runner::ExternalCommand::new(python, dir, log_file(log_dir, inputs.degree_pct))
        .args([SCRIPT])
        .envs([("PYBAMM_DISABLE_TELEMETRY".to_string(), "true".to_string())])
        .timeout(Duration::from_secs_f64(case.timeout_s));
    runner::run(&cmd, &mut |_| {})?;
    parse(&out, inputs.degree_pct)
}
