//! What each command does, given its parsed arguments: [`execute`] dispatches to one
//! function per command (`presets_command`, `init`, `prepare_command`, `run_one`,
//! `status_command`, `doctor`, `demo`, `transport_command`, `crossval_command`,
//! `archive`, `verify`; collect and reproduce are two calls each). Output goes to the
//! writers passed in (stdout for results, stderr for warnings); errors are returned for
//! `main` to print and map to exit codes.

use super::{CellEngineArg, Command, DemEngineArg, FlowEngineArg, StageArg};
use crate::case::{presets, DemEngine, FlowEngine};
use crate::workflow::engines::CellEngine;
use crate::workflow::prepare::prepare;
use crate::workflow::run::{run, RunOptions};
use crate::workflow::{status, RunDir, Stage};
use crate::{Error, Result};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Exit status of a command that did not fail.
pub type ExitStatus = i32;

fn w(out: &mut dyn Write, s: impl AsRef<str>) -> Result<()> {
    out.write_all(s.as_ref().as_bytes())
        .map_err(|e| Error::io("<stdout>", e))
}

impl From<DemEngineArg> for DemEngine {
    fn from(a: DemEngineArg) -> Self {
        match a {
            DemEngineArg::Native => DemEngine::Native,
            DemEngineArg::Liggghts => DemEngine::Liggghts,
        }
    }
}

impl From<FlowEngineArg> for FlowEngine {
    fn from(a: FlowEngineArg) -> Self {
        match a {
            FlowEngineArg::Native => FlowEngine::Native,
            FlowEngineArg::Openfoam => FlowEngine::Openfoam,
        }
    }
}

impl From<CellEngineArg> for CellEngine {
    fn from(a: CellEngineArg) -> Self {
        match a {
            CellEngineArg::None => CellEngine::None,
            CellEngineArg::Native => CellEngine::Native,
            CellEngineArg::Pybamm => CellEngine::Pybamm,
        }
    }
}

impl From<StageArg> for Stage {
    fn from(a: StageArg) -> Self {
        match a {
            StageArg::Dem => Stage::Dem,
            StageArg::Pore => Stage::Pore,
            StageArg::Flow => Stage::Flow,
            StageArg::Cell => Stage::Cell,
        }
    }
}

/// Run one command: one function per command below, each with the arguments it takes.
pub fn execute(command: Command, out: &mut dyn Write, err: &mut dyn Write) -> Result<ExitStatus> {
    // Study directories and study files have their own paths (`cli::study`).
    let command = match super::study::execute(command, out, err)? {
        Ok(code) => return Ok(code),
        Err(command) => command,
    };
    match command {
        Command::Presets => presets_command(out),
        Command::Init { dir, preset, force } => init(&dir, &preset, force, out),
        Command::Prepare {
            case,
            out: dir,
            force,
            ..
        } => prepare_command(&case, dir.as_deref(), force, out, err),
        Command::Run {
            run_dirs,
            dem,
            flow,
            cell,
            jobs,
            stop_after,
            force,
            quiet,
            ..
        } => {
            let opts = RunOptions {
                dem: dem.map(Into::into),
                flow: flow.map(Into::into),
                cell: cell.map(Into::into),
                jobs: jobs.unwrap_or(1),
                stop_after: stop_after.map(Into::into),
                force,
                quiet,
            };
            for d in &run_dirs {
                run_one(d, &opts, out)?;
            }
            Ok(0)
        }
        Command::Status { run_dir, json } => status_command(&run_dir, json, out),
        Command::Doctor => doctor(out),
        Command::Demo { out: dir, quiet } => demo(dir, quiet, out),
        Command::Collect { run_dirs, out: dir } => {
            let info =
                crate::report::collect::collect_current(&run_dirs, dir.as_deref(), &stale_items)?;
            print_collect(&info, out)?;
            Ok(0)
        }
        Command::Transport {
            image,
            voxel_size,
            axes,
            flow,
            invert,
            json,
            vtk,
            shape,
            dtype,
            boundary,
            viscosity,
            density,
            workdir,
            jobs,
            max_memory,
        } => {
            let args = super::transport::TransportArgs {
                image,
                voxel_size,
                axes,
                flow: flow.into(),
                invert,
                vtk,
                shape,
                dtype: dtype.map(|d| format!("{d:?}").to_lowercase()),
                boundary: match boundary {
                    super::BoundaryArg::Periodic => crate::model::BoundaryKind::Periodic,
                    super::BoundaryArg::InletOutlet => crate::model::BoundaryKind::InletOutlet,
                },
                viscosity,
                density,
                workdir,
                jobs,
                max_memory,
            };
            transport_command(&args, json, out)
        }
        Command::Crossval { run_dir, json } => crossval_command(&run_dir, json, out),
        Command::Archive {
            run_dir,
            out: file,
            with_fields,
        } => archive(&run_dir, file, with_fields, out),
        Command::Verify { archive } => verify(&archive, out),
        Command::Reproduce { archive, out: dir } => {
            let dir = dir.unwrap_or_else(|| PathBuf::from("runs/reproduce"));
            let report = crate::workflow::reproduce::reproduce(&archive, &dir)?;
            w(out, format!("{report}"))?;
            report.check()?;
            Ok(0)
        }
    }
}

/// `calsim presets`: the built-in cases, one line each.
fn presets_command(out: &mut dyn Write) -> Result<ExitStatus> {
    w(
        out,
        format!(
            "{:<16} {:<10} {:>6}  {}\n",
            "name", "shape", "count", "description"
        ),
    )?;
    for p in presets::PRESETS {
        let c = presets::preset_case(p.name)?;
        let shape = match c.particles.shape {
            crate::case::Shape::Sphere => "sphere",
            crate::case::Shape::Ellipsoid => "ellipsoid",
        };
        w(
            out,
            format!(
                "{:<16} {:<10} {:>6}  {}\n",
                p.name, shape, c.particles.count, p.summary
            ),
        )?;
    }
    Ok(0)
}

/// `calsim init DIR`: the preset's case file, every key commented, as `DIR/case.toml`.
fn init(dir: &Path, preset: &str, force: bool, out: &mut dyn Write) -> Result<ExitStatus> {
    let case = presets::preset_case(preset)?;
    let text = presets::render_commented(&case, preset)?;
    if dir.exists() && !dir.is_dir() {
        return Err(Error::Usage(format!(
            "{} is a file, not a directory: `calsim init DIR` writes DIR/case.toml; \
             give a new or existing directory",
            dir.display()
        )));
    }
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let path = dir.join("case.toml");
    if path.exists() && !force {
        return Err(Error::Usage(format!(
            "{} exists; use --force to overwrite it",
            path.display()
        )));
    }
    std::fs::write(&path, text).map_err(|e| Error::io(&path, e))?;
    w(
        out,
        format!(
            "wrote {} (preset {preset}); next: calsim prepare {}\n",
            path.display(),
            path.display()
        ),
    )?;
    Ok(0)
}

/// `calsim prepare CASE`: the run directory, its warnings on `err`.
fn prepare_command(
    case: &Path,
    dir: Option<&Path>,
    force: bool,
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> Result<ExitStatus> {
    let p = prepare(case, dir, force)?;
    for warning in &p.warnings {
        w(err, format!("{warning}\n"))?;
    }
    let what = if p.unchanged { "unchanged" } else { "prepared" };
    w(
        out,
        format!(
            "{what}: {} — next: calsim run {}\n",
            p.run_dir.root.display(),
            p.run_dir.root.display()
        ),
    )?;
    for r in &p.rendered {
        w(out, format!("  rendered {}\n", r.display()))?;
    }
    Ok(0)
}

/// `calsim status RUN`: every item's state, as a table or JSON.
fn status_command(run_dir: &Path, json: bool, out: &mut dyn Write) -> Result<ExitStatus> {
    let items = status::status(&RunDir::new(run_dir))?;
    if json {
        let s = serde_json::to_string_pretty(&items)
            .map_err(|e| Error::stage("status", e.to_string()))?;
        w(out, format!("{s}\n"))?;
    } else {
        w(out, status::format_table(&items))?;
    }
    Ok(0)
}

/// `calsim doctor`: each external tool, found (with its version) or missing (with a hint).
fn doctor(out: &mut dyn Write) -> Result<ExitStatus> {
    for t in crate::engine::tool_versions::installed_tools() {
        let name = t.name;
        match (&t.path, &t.version) {
            (Some(p), Some(v)) => w(out, format!("{name:<28} found    {v}  ({})\n", p.display()))?,
            (Some(p), None) => w(
                out,
                format!("{name:<28} found    version unknown  ({})\n", p.display()),
            )?,
            (None, _) => w(out, format!("{name:<28} missing  ({})\n", t.hint))?,
        }
    }
    Ok(0)
}

/// `calsim demo`: the demo case prepared, run and collected in one directory.
fn demo(dir: Option<PathBuf>, quiet: bool, out: &mut dyn Write) -> Result<ExitStatus> {
    let root = dir.unwrap_or_else(|| PathBuf::from("runs/demo"));
    crate::io::output_path::check_dir("demo directory", &root)?;
    let case_path = write_demo_case(&root)?;
    let p = prepare(&case_path, Some(&root.join("run")), true)?;
    let opts = RunOptions {
        quiet,
        jobs: 1,
        ..RunOptions::default()
    };
    run_one(&p.run_dir.root, &opts, out)?;
    let dirs = vec![p.run_dir.root.clone()];
    let info = crate::report::collect(&dirs, None)?;
    print_collect(&info, out)?;
    Ok(0)
}

/// `calsim transport IMAGE`: the transport table of any image, or its JSON.
fn transport_command(
    args: &super::transport::TransportArgs,
    json: bool,
    out: &mut dyn Write,
) -> Result<ExitStatus> {
    let report = super::transport::transport(args)?;
    if json {
        let s = serde_json::to_string_pretty(&report)
            .map_err(|e| Error::stage("transport", e.to_string()))?;
        w(out, format!("{s}\n"))?;
    } else {
        w(out, super::tables::format_transport(&report))?;
    }
    Ok(0)
}

/// `calsim crossval RUN`: the engines side by side; a failing comparison is an error
/// (exit 3) after the tables are printed.
fn crossval_command(run_dir: &Path, json: bool, out: &mut dyn Write) -> Result<ExitStatus> {
    let outcome = crate::workflow::crossval::crossval(&RunDir::new(run_dir), false)?;
    if json {
        let v = serde_json::json!({
            "tables": outcome.tables.iter().map(|(part, t)| serde_json::json!({"part": part, "table": t, "pass": t.pass()})).collect::<Vec<_>>(),
            "skipped": outcome.skipped,
            "notes": outcome.notes,
        });
        w(
            out,
            format!(
                "{}\n",
                serde_json::to_string_pretty(&v)
                    .map_err(|e| Error::stage("crossval", e.to_string()))?
            ),
        )?;
    } else {
        for (part, t) in &outcome.tables {
            w(out, format!("== {part}\n{t}\n"))?;
        }
        for s in &outcome.skipped {
            w(out, format!("not compared: {s}\n"))?;
        }
        for note in &outcome.notes {
            w(out, format!("{note}\n"))?;
        }
    }
    crate::report::crossval::check_all(&outcome.tables)?;
    if outcome.tables.is_empty() {
        return Err(Error::stage(
            "crossval",
            format!("nothing could be compared: {}", outcome.skipped.join("; ")),
        ));
    }
    Ok(0)
}

/// `calsim archive RUN`: the run as one hash-listed `.tar.zst` (beside it by default).
fn archive(
    run_dir: &Path,
    file: Option<PathBuf>,
    with_fields: bool,
    out: &mut dyn Write,
) -> Result<ExitStatus> {
    let file = file.unwrap_or_else(|| {
        let name = run_dir
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "run".into());
        run_dir
            .parent()
            .unwrap_or(Path::new("."))
            .join(format!("{name}.tar.zst"))
    });
    let info = crate::report::archive::create(run_dir, &file, with_fields)?;
    w(out, format!("{info}\n"))?;
    Ok(0)
}

/// `calsim verify ARCHIVE`: every member against the hash list; a problem is exit 3, with
/// every problem named in the error (`report::verify`).
fn verify(archive: &Path, out: &mut dyn Write) -> Result<ExitStatus> {
    let report = crate::report::archive::verify(archive)?;
    w(out, format!("{report}"))?;
    Ok(0)
}

/// The stale items of a run directory as `calsim status` finds them (none without a
/// resolved case: the report then collects what is there and says the case is missing).
pub(crate) fn stale_items(dir: &Path) -> Result<Vec<(PathBuf, String)>> {
    let rd = RunDir::new(dir);
    if !rd.resolved_case().is_file() {
        return Ok(Vec::new());
    }
    status::stale_dirs(&rd)
}

/// Write the demo preset as `DIR/case.toml` (fully commented).
fn write_demo_case(root: &Path) -> Result<PathBuf> {
    std::fs::create_dir_all(root).map_err(|e| Error::io(root, e))?;
    let case = presets::preset_case("demo")?;
    let path = root.join("case.toml");
    std::fs::write(&path, presets::render_commented(&case, "demo")?)
        .map_err(|e| Error::io(&path, e))?;
    Ok(path)
}

fn print_collect(info: &crate::report::CollectInfo, out: &mut dyn Write) -> Result<()> {
    w(out, format!("results: {}\n", info.out_dir.display()))?;
    w(out, crate::report::results::terminal_table(&info.rows))?;
    if !info.missing.is_empty() {
        w(out, format!("not finished: {}\n", info.missing.join(", ")))?;
    }
    Ok(())
}

fn run_one(dir: &Path, opts: &RunOptions, out: &mut dyn Write) -> Result<()> {
    let report = run(&RunDir::new(dir), opts)?;
    let mut line = format!("{}:", dir.display());
    for stage in ["dem", "pore", "flow", "cell"] {
        let ran = report.ran.get(stage).copied().unwrap_or(0);
        let skipped = report.skipped.get(stage).copied().unwrap_or(0);
        if ran + skipped > 0 {
            line.push_str(&format!(" {stage} {ran} run, {skipped} current;"));
        }
    }
    w(out, format!("{}\n", line.trim_end_matches(';')))?;
    for n in &report.notes {
        w(out, format!("  note: {n}\n"))?;
    }
    Ok(())
}
