//! The commands on study directories and study files: `prepare --realisations`,
//! `prepare STUDY.toml`, and `run`, `status`, `collect`, `archive`, `reproduce`
//! given a study directory (`study.json`). Anything else goes back to
//! [`super::commands::execute`] unchanged.

use super::{Command, ExecutorArg};
use crate::study::executor_local::{run_local, MemberOutcome};
use crate::study::executor_slurm::run_slurm;
use crate::study::{archive, collect, prepare, status, StudyDir};
use crate::workflow::run::{RunOptions, RunReport};
use crate::{Error, Result};
use std::io::Write;
use std::path::{Path, PathBuf};

fn w(out: &mut dyn Write, s: impl AsRef<str>) -> Result<()> {
    out.write_all(s.as_ref().as_bytes())
        .map_err(|e| Error::io("<stdout>", e))
}

/// One line per member: what ran and what was current.
pub fn report_line(dir: &str, report: &RunReport) -> String {
    let mut line = format!("{dir}:");
    for stage in ["dem", "pore", "flow", "cell"] {
        let ran = report.ran.get(stage).copied().unwrap_or(0);
        let skipped = report.skipped.get(stage).copied().unwrap_or(0);
        if ran + skipped > 0 {
            line.push_str(&format!(" {stage} {ran} run, {skipped} current;"));
        }
    }
    line.trim_end_matches(';').to_string()
}

fn outcome_line(o: &MemberOutcome) -> String {
    match &o.result {
        Ok(r) => report_line(&o.member.dir, r),
        Err(e) => format!(
            "{}: failed: {}",
            o.member.dir,
            e.to_string().lines().next().unwrap_or("")
        ),
    }
}

/// The one study directory among `dirs`, if any (several directories with a study among them are refused).
fn single_study(dirs: &[PathBuf]) -> Result<Option<StudyDir>> {
    let studies = dirs.iter().filter(|d| StudyDir::is_study(d)).count();
    match (studies, dirs.len()) {
        (0, _) => Ok(None),
        (1, 1) => Ok(Some(StudyDir::new(&dirs[0]))),
        _ => Err(Error::Usage(
            "give a study directory on its own (it already names all its members)".into(),
        )),
    }
}

/// Handle `command` when it concerns a study; `Ok(Err(command))` hands it back.
pub fn execute(
    command: Command,
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> Result<std::result::Result<i32, Command>> {
    match command {
        Command::Prepare {
            case,
            out: dir,
            force,
            realisations,
        } => {
            let p = if prepare::is_study_file(&case) {
                if realisations.is_some() {
                    return Err(Error::Usage(format!(
                        "{} is a study file: set `realisations` in its [study] table or per [[case]] instead of --realisations",
                        case.display()
                    )));
                }
                prepare::prepare_study_file(&case, dir.as_deref(), force)?
            } else if let Some(n) = realisations {
                prepare::prepare_realisations(&case, n, dir.as_deref(), force)?
            } else {
                return Ok(Err(Command::Prepare {
                    case,
                    out: dir,
                    force,
                    realisations,
                }));
            };
            for warning in &p.warnings {
                w(err, format!("{warning}\n"))?;
            }
            let root = p.dir.root.display();
            w(
                out,
                format!(
                    "prepared study {}: {} member run(s) in {root} ({} unchanged) — next: calsim run {root}\n",
                    p.index.name,
                    p.index.members.len(),
                    p.unchanged
                ),
            )?;
            Ok(Ok(0))
        }
        Command::Run {
            run_dirs,
            dem,
            flow,
            cell,
            jobs,
            stop_after,
            force,
            quiet,
            executor,
            slurm_args,
        } => {
            let Some(study) = single_study(&run_dirs)? else {
                if executor == ExecutorArg::Slurm {
                    return Err(Error::Usage(
                        "--executor slurm runs a study directory (`calsim prepare CASE.toml --realisations N -o DIR` or `calsim prepare STUDY.toml -o DIR` writes one)".into(),
                    ));
                }
                return Ok(Err(Command::Run {
                    run_dirs,
                    dem,
                    flow,
                    cell,
                    jobs,
                    stop_after,
                    force,
                    quiet,
                    executor,
                    slurm_args,
                }));
            };
            let index = study.load()?;
            let opts = RunOptions {
                dem: dem.map(Into::into),
                flow: flow.map(Into::into),
                cell: cell.map(Into::into),
                jobs: 1,
                stop_after: stop_after.map(Into::into),
                force,
                quiet,
            };
            let jobs = jobs.unwrap_or_else(|| {
                std::thread::available_parallelism()
                    .map(|n| n.get())
                    .unwrap_or(1)
            });
            let outcomes = match executor {
                ExecutorArg::Local => {
                    let progress = |o: &MemberOutcome| {
                        if !quiet {
                            eprintln!("{}", outcome_line(o));
                        }
                    };
                    run_local(&study, &index, &opts, jobs, &progress)?
                }
                ExecutorArg::Slurm => {
                    let event = |e: &str| {
                        if !quiet {
                            eprintln!("{e}");
                        }
                    };
                    let ended = run_slurm(&study, &index, &opts, slurm_args.as_deref(), &event)?;
                    let mut failed = Vec::new();
                    for o in &ended {
                        match &o.failure {
                            None => w(out, format!("{}: done (slurm)\n", o.member))?,
                            Some(f) => {
                                w(out, format!("{}: failed: {f}\n", o.member))?;
                                failed.push((o.member.clone(), 1, f.clone()));
                            }
                        }
                    }
                    return finish_run(&study.root, ended.len(), failed);
                }
            };
            let mut failed = Vec::new();
            for o in &outcomes {
                w(out, format!("{}\n", outcome_line(o)))?;
                if let Ok(r) = &o.result {
                    for n in &r.notes {
                        w(out, format!("  note: {n}\n"))?;
                    }
                }
                if let Err(e) = &o.result {
                    failed.push((o.member.dir.clone(), e.exit_code(), e.to_string()));
                }
            }
            finish_run(&study.root, outcomes.len(), failed)
        }
        Command::Status { run_dir, json } if StudyDir::is_study(&run_dir) => {
            let st = status::study_status(&StudyDir::new(&run_dir))?;
            if json {
                let s = serde_json::to_string_pretty(&st.members)
                    .map_err(|e| Error::stage("status", e.to_string()))?;
                w(out, format!("{s}\n"))?;
            } else {
                w(out, status::format_study_table(&st))?;
            }
            // On stderr, so that `--json` stays one document; the files' state is shown regardless.
            if let Some(note) = &st.slurm_note {
                w(err, format!("{note}\n"))?;
            }
            Ok(Ok(0))
        }
        Command::Collect { run_dirs, out: dir } => {
            let Some(study) = single_study(&run_dirs)? else {
                return Ok(Err(Command::Collect { run_dirs, out: dir }));
            };
            if dir.is_some() {
                return Err(Error::Usage(format!(
                    "a study's results go to {}: drop -o",
                    study.results().display()
                )));
            }
            let c = collect::collect_study(&study)?;
            w(
                out,
                format!(
                    "results: {} ({} rows; summary.csv, summary.md)\n",
                    c.out_dir.display(),
                    c.rows
                ),
            )?;
            w(out, collect::terminal_table(&c.summary))?;
            if let Some(first) = c.figures.first().and_then(|p| p.parent()) {
                w(
                    out,
                    format!("figures: {} ({} files)\n", first.display(), c.figures.len()),
                )?;
            }
            for (dir, missing) in &c.missing {
                if !missing.is_empty() {
                    w(
                        out,
                        format!("{dir}: not finished: {}\n", missing.join(", ")),
                    )?;
                }
            }
            Ok(Ok(0))
        }
        Command::Archive {
            run_dir,
            out: file,
            with_fields,
        } if StudyDir::is_study(&run_dir) => {
            let file = file.unwrap_or_else(|| default_archive(&run_dir));
            let info = archive::create_study_archive(&run_dir, &file, with_fields)?;
            w(out, format!("{info}\n"))?;
            Ok(Ok(0))
        }
        Command::Reproduce {
            archive: file,
            out: dir,
        } => {
            let is_study = crate::report::archive::inspect(&file)
                .is_ok_and(|r| archive::is_study_archive(&r.manifest));
            if !is_study {
                return Ok(Err(Command::Reproduce {
                    archive: file,
                    out: dir,
                }));
            }
            let dir = dir.unwrap_or_else(|| PathBuf::from("runs/reproduce"));
            let report = archive::reproduce_study_archive(&file, &dir)?;
            w(out, format!("{report}"))?;
            report.check()?;
            Ok(Ok(0))
        }
        other => Ok(Err(other)),
    }
}

fn default_archive(dir: &Path) -> PathBuf {
    let name = dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "study".into());
    dir.parent()
        .unwrap_or(Path::new("."))
        .join(format!("{name}.tar.zst"))
}

/// Exit 0 when every member finished; else an error naming the failed members
/// (a stage failure: exit 1; a member that is bad input alone: exit 2).
fn finish_run(
    root: &Path,
    members: usize,
    failed: Vec<(String, i32, String)>,
) -> Result<std::result::Result<i32, Command>> {
    if failed.is_empty() {
        return Ok(Ok(0));
    }
    let list: Vec<String> = failed
        .iter()
        .map(|(d, _, e)| format!("{d}: {}", e.lines().next().unwrap_or("")))
        .collect();
    let message = format!(
        "{} of {members} member(s) of {} failed; finished items are kept (see `calsim status {}`):\n  {}",
        failed.len(),
        root.display(),
        root.display(),
        list.join("\n  ")
    );
    if failed.iter().all(|(_, code, _)| *code == 2) {
        Err(Error::Usage(message))
    } else {
        Err(Error::stage("run", message))
    }
}
