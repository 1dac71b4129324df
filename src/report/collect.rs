//! `calsim collect`: results table, figures and VTK from one or more run directories.
//!
//! One run without `out_dir` writes into `RUNDIR/results/`; with `out_dir`
//! (required for several runs) everything goes there, the figures overlay the
//! runs and the CSV holds every run's rows. Works on a partly finished run:
//! what is missing is listed in [`CollectInfo::missing`], in `summary.md` and
//! in `results.json`, and the corresponding cells are blank.

use super::plots::{self, PlotRun};
use super::results::{self, ResultRow};
use super::rundir::RunData;
use crate::io::vtk::{self, PvdEntry};
use crate::model::{Axis, FlowField};
use crate::{Error, Result};
use std::path::{Path, PathBuf};

/// What `collect` wrote.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CollectInfo {
    pub out_dir: PathBuf,
    pub results_csv: PathBuf,
    pub results_json: PathBuf,
    pub summary_md: PathBuf,
    /// `cell.csv` (one run) or `cell-<case>.csv` (several), when the cell stage ran.
    pub cell_csv: Vec<PathBuf>,
    /// PNG and SVG of every figure that had data.
    pub plots: Vec<PathBuf>,
    /// Every VTK file, `.pvd` collections included.
    pub vtk: Vec<PathBuf>,
    /// Stages / degrees / directions not finished, prefixed by the case name
    /// when several runs are collected.
    pub missing: Vec<String>,
    pub rows: Vec<ResultRow>,
}

/// Collect `run_dirs` (see the module doc).
pub fn collect(run_dirs: &[PathBuf], out_dir: Option<&Path>) -> Result<CollectInfo> {
    collect_current(run_dirs, out_dir, &|_| Ok(Vec::new()))
}

/// The stale items of a run directory (item directory, reason): finished items whose
/// inputs changed since they ran. The workflow knows what an item's inputs are; the
/// report is told.
pub type StaleItems<'a> = &'a dyn Fn(&Path) -> Result<Vec<(PathBuf, String)>>;

/// [`collect`], leaving out what `stale` names for each run directory: those items count as
/// not finished (with the reason) instead of showing numbers of other inputs.
pub fn collect_current(
    run_dirs: &[PathBuf],
    out_dir: Option<&Path>,
    stale: StaleItems<'_>,
) -> Result<CollectInfo> {
    if run_dirs.is_empty() {
        return Err(Error::Usage(
            "collect needs at least one run directory".into(),
        ));
    }
    let out = match (out_dir, run_dirs.len()) {
        (Some(d), _) => d.to_path_buf(),
        (None, 1) => run_dirs[0].join("results"),
        (None, _) => {
            return Err(Error::Usage(
                "collecting several run directories needs `-o DIR` for the combined results".into(),
            ))
        }
    };
    let runs: Vec<RunData> = run_dirs
        .iter()
        .map(|d| {
            let mut run = RunData::load(d)?;
            run.drop_stale(&stale(d)?);
            Ok(run)
        })
        .collect::<Result<_>>()?;
    crate::io::output_path::check_dir("results directory", &out)?;
    std::fs::create_dir_all(&out).map_err(|e| Error::io(&out, e))?;

    let mut rows = Vec::new();
    let mut missing = Vec::new();
    for run in &runs {
        rows.extend(results::rows_for_run(run));
        for m in &run.missing {
            if runs.len() > 1 {
                missing.push(format!("{}: {m}", run.case_name));
            } else {
                missing.push(m.clone());
            }
        }
    }

    let results_csv = out.join("results.csv");
    results::write_csv(&results_csv, &rows)?;
    let results_json = out.join("results.json");
    results::write_json(&results_json, &runs, &rows)?;

    // Figures.
    let plot_runs: Vec<PlotRun<'_>> = runs
        .iter()
        .map(|run| PlotRun {
            case: &run.case_name,
            rows: rows.iter().filter(|r| r.case == run.case_name).collect(),
            run,
        })
        .collect();
    let mut figures = plots::figures(&plot_runs);
    figures.extend(super::profile::profile_figure(&runs));
    super::profile::write_profile_csv(&runs, &out.join("porosity_profile.csv"))?;
    let plot_paths = plots::draw_all(&figures, &out)?;

    // VTK, one folder per run when several.
    let mut vtk_paths = Vec::new();
    let mut used: Vec<String> = Vec::new();
    for run in &runs {
        let mut name = sanitize(&run.case_name);
        let base = name.clone();
        let mut i = 2;
        while used.contains(&name) {
            name = format!("{base}-{i}");
            i += 1;
        }
        used.push(name.clone());
        let dir = if runs.len() > 1 {
            out.join("vtk").join(&name)
        } else {
            out.join("vtk")
        };
        vtk_paths.extend(write_vtk(run, &dir, &name)?);
    }

    // Cell-model results: the cell module's table and figures.
    let mut cell_csv = Vec::new();
    let mut cell_runs = Vec::new();
    for (run, name) in runs.iter().zip(&used) {
        let cells: Vec<crate::model::CellResult> =
            run.degrees.iter().filter_map(|d| d.cell.clone()).collect();
        if cells.is_empty() {
            continue;
        }
        cell_runs.push(crate::cell::CellRun {
            label: run.case_name.clone(),
            results: cells.clone(),
        });
        let p = if runs.len() > 1 {
            out.join(format!("cell-{name}.csv"))
        } else {
            out.join("cell.csv")
        };
        crate::cell::write_cell_csv(&cells, &p)?;
        cell_csv.push(p);
    }
    let mut plot_paths = plot_paths;
    if !cell_runs.is_empty() {
        plot_paths.extend(crate::cell::draw_cell_figures(&cell_runs, &out)?);
    }

    let summary_md = out.join("summary.md");
    let plot_names: Vec<String> = plot_paths
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "png"))
        .filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
        .collect();
    let summary = results::summary_markdown(&runs, &rows, &plot_names);
    std::fs::write(&summary_md, summary).map_err(|e| Error::io(&summary_md, e))?;

    Ok(CollectInfo {
        out_dir: out,
        results_csv,
        results_json,
        summary_md,
        cell_csv,
        plots: plot_paths,
        vtk: vtk_paths,
        missing,
        rows,
    })
}

fn sanitize(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' || c == '.' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if s.is_empty() {
        "run".into()
    } else {
        s
    }
}

/// Part indices in the `.pvd`.
const PART_PARTICLES: usize = 0;
const PART_PLATES: usize = 1;
const PART_PORE: usize = 2;
const PART_FLOW_X: usize = 3;
/// Streamlines of the x, y, z flow: parts 6, 7, 8.
const PART_STREAMLINES_X: usize = 6;
/// Streamlines per flow field written for ParaView: a flux-weighted subset of
/// the seeds the streamline tortuosity averages over (enough to see the paths,
/// small enough that the `.vtp` stays a few hundred kB).
pub const STREAMLINES_PER_FIELD: usize = 200;

/// Trace at most `max_lines` flux-weighted streamlines of `field`
/// ([`crate::metrics::tracer::trace_streamlines`], default tracer settings) and write
/// them with [`vtk::write_streamlines_vtp`]; returns the number of lines written.
/// This is the one call a caller with a solved field needs (e.g.
/// [`STREAMLINES_PER_FIELD`] lines per direction next to `flow-<deg>-<dir>.vti`).
/// It lives here, above both the tracer and the VTK writer, so that neither
/// of those needs the other.
pub fn write_field_streamlines(field: &FlowField, max_lines: usize, path: &Path) -> Result<usize> {
    use crate::metrics::tracer::{trace_streamlines, TracerParams};
    let lines = trace_streamlines(field, &TracerParams::default(), max_lines);
    vtk::write_streamlines_vtp(&lines, path)?;
    Ok(lines.len())
}

/// The files [`write_vtk`] has written so far and their `.pvd` entries.
struct VtkFiles<'a> {
    dir: &'a Path,
    paths: Vec<PathBuf>,
    entries: Vec<PvdEntry>,
}

impl VtkFiles<'_> {
    /// Writes `file` in the directory with `write` and lists it as `part` at `time`.
    fn add(
        &mut self,
        time: f64,
        part: usize,
        file: String,
        write: impl FnOnce(&Path) -> Result<()>,
    ) -> Result<()> {
        std::fs::create_dir_all(self.dir).map_err(|e| Error::io(self.dir, e))?;
        let path = self.dir.join(&file);
        write(&path)?;
        self.paths.push(path);
        self.entries.push(PvdEntry { time, part, file });
        Ok(())
    }
}

/// Write the VTK files of one run into `dir`; returns their paths (the `.pvd` last).
pub fn write_vtk(run: &RunData, dir: &Path, name: &str) -> Result<Vec<PathBuf>> {
    let mut out = VtkFiles {
        dir,
        paths: Vec::new(),
        entries: Vec::new(),
    };
    for d in &run.degrees {
        let (t, label) = (d.degree_pct, &d.label);
        if let Some(p) = &d.packing {
            out.add(t, PART_PARTICLES, format!("particles-{label}.vtp"), |f| {
                vtk::write_particles_vtp(p, f)
            })?;
            out.add(t, PART_PLATES, format!("plates-{label}.vtp"), |f| {
                vtk::write_plates_vtp(p, f)
            })?;
        }
        if let (Some(npy), Some(ps)) = (&d.solid_npy, &d.pore) {
            // The mask's own voxel size is not in the .npy; the pore summary holds it.
            // Read as it is: an all-solid image (a fully compacted bed) is a valid mask.
            let (shape, solid) = crate::io::image::read_npy_mask(npy)?;
            let mask: Vec<u8> = solid.iter().map(|&b| u8::from(b)).collect();
            // The pore image covers the bed from the bottom plate upwards.
            let origin = [
                0.0,
                0.0,
                d.packing.as_ref().map(|p| p.bottom_z_m).unwrap_or(0.0),
            ];
            out.add(t, PART_PORE, format!("pore-{label}.vti"), |f| {
                vtk::write_mask_vti(shape, ps.voxel_size_m, origin, "solid", mask, f)
            })?;
        }
        for (axis, dd) in &d.flow {
            let Some(fp) = &dd.field_path else { continue };
            let field: FlowField = read_field(fp)?;
            let a = axis.name();
            out.add(
                t,
                PART_FLOW_X + axis.index(),
                format!("flow-{label}-{a}.vti"),
                |f| vtk::write_flow_vti(&field, f),
            )?;
            out.add(
                t,
                PART_STREAMLINES_X + axis.index(),
                format!("streamlines-{label}-{a}.vtp"),
                |f| write_field_streamlines(&field, STREAMLINES_PER_FIELD, f).map(|_| ()),
            )?;
        }
    }
    let mut paths = out.paths;
    if !out.entries.is_empty() {
        let pvd = dir.join(format!("{name}.pvd"));
        vtk::write_pvd(&out.entries, &pvd)?;
        paths.push(pvd);
    }
    Ok(paths)
}

fn read_field(path: &Path) -> Result<FlowField> {
    let f = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    serde_json::from_reader(std::io::BufReader::new(f))
        .map_err(|e| Error::input(path, format!("cannot parse as FlowField: {e}")))
}

/// Axis for a `.pvd` part index (for readers of the collection).
pub fn part_axis(part: usize) -> Option<Axis> {
    match part {
        PART_FLOW_X..PART_STREAMLINES_X => Axis::from_index(part - PART_FLOW_X),
        PART_STREAMLINES_X.. => Axis::from_index(part - PART_STREAMLINES_X),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn several_runs_need_an_output_dir() {
        let e = collect(&[PathBuf::from("a"), PathBuf::from("b")], None).unwrap_err();
        assert_eq!(e.exit_code(), 2);
    }

    #[test]
    fn names_are_file_safe() {
        assert_eq!(sanitize("demo case/1"), "demo_case_1");
        assert_eq!(sanitize(""), "run");
        assert_eq!(part_axis(PART_FLOW_X + 2), Some(Axis::Z));
        assert_eq!(part_axis(PART_PORE), None);
        assert_eq!(part_axis(PART_STREAMLINES_X + 1), Some(Axis::Y));
        assert_eq!(part_axis(PART_STREAMLINES_X + 3), None);
    }
}
