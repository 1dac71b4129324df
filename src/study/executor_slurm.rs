//! The Slurm executor: a study's members as one job array per stage,
//! submitted with `sbatch --parsable`, watched with `squeue`, on any Slurm cluster.
//!
//! - Stage k's array has one task per member (task i = member i of `study.json`);
//!   each task runs `calsim run MEMBER --stop-after STAGE` (the items the member has
//!   already finished are skipped as current). Task i of a stage depends on task i
//!   of the stage before with `--dependency=aftercorr:<array>` (the per-task form of
//!   `afterok`), so a failed member stops only its own later stages.
//! - State comes from `squeue -r -t all` ([`super::slurm_queue`]; one line per array task,
//!   finished ones included while `MinJobAge` keeps them): `sacct` says nothing without
//!   accounting, and `sbatch --wait` polls coarsely.
//! - A task whose dependency failed stays PENDING with reason
//!   `DependencyNeverSatisfied` forever (Slurm 22.05): it is cancelled with `scancel`
//!   and its member's items of that stage get a `failure.json` saying why.
//! - So does a task Slurm will never start as submitted (pending with a reason of
//!   [`super::slurm_queue::NEVER_STARTS`], e.g. `PartitionConfig` for more CPUs than a node
//!   has): it and its member's later tasks are cancelled, and their items' `failure.json`
//!   name the reason and what to change. Before submitting, [`super::slurm_fit`] refuses
//!   (exit 2) a `cpus_per_task` larger than any node of the partition, and a `time` longer
//!   than the partition's limit, when `sinfo` says so.
//! - The job ids go to `STUDYDIR/slurm/jobs.json` ([`super::slurm_jobs`]) as soon as each array is submitted:
//!   a re-run (after calsim was interrupted, or to wait for the same jobs) reconnects
//!   to arrays still queued or running and to finished ones, and submits again only
//!   the stages whose array failed, was cancelled or is unknown to Slurm.
//! - Job output: `STUDYDIR/slurm/<stage>-<task>.out`; the scripts: `STUDYDIR/slurm/<stage>.sh`.

use super::index::{Member, SlurmSettings, StudyDir, StudyIndex};
use super::slurm_fit::{check_cpus_fit, check_time_fits, extra_option, partition};
use super::slurm_jobs::{ArrayRecord, JobsFile};
use super::slurm_queue::query_array;
use crate::case::{Case, FlowEngine};
use crate::engine::tools::which;
use crate::workflow::lock::RunLock;
use crate::workflow::manifest::{write_atomic, write_failure, write_json_atomic, Manifest};
use crate::workflow::run::{load_resolved, RunOptions};
use crate::workflow::{format_degree, RunDir, Stage};
use crate::{Error, Result};
use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;
use std::process::Command;
use std::time::Duration;

/// How often the queue is polled.
const POLL: Duration = Duration::from_millis(1000);

/// What the executor needs from the environment: the Slurm commands.
fn require_tools() -> Result<()> {
    for tool in ["sbatch", "squeue", "scancel"] {
        if which(tool).is_none() {
            return Err(Error::Usage(format!(
                "{tool} not found on PATH: --executor slurm needs the Slurm client commands (sbatch, squeue, scancel) of a running cluster; on Debian `apt-get install slurm-client`, or for a one-node cluster here `scripts/start-slurm.sh`; or use --executor local"
            )));
        }
    }
    Ok(())
}

fn run_cmd(cmd: &mut Command, what: &str) -> Result<String> {
    let out = cmd
        .output()
        .map_err(|e| Error::stage("slurm", format!("cannot run {what}: {e}")))?;
    if !out.status.success() {
        return Err(Error::Solver {
            command: what.into(),
            status: format!("{}", out.status),
            log: PathBuf::from("-"),
            tail: format!(
                "{}{}",
                String::from_utf8_lossy(&out.stdout),
                String::from_utf8_lossy(&out.stderr)
            ),
        });
    }
    Ok(String::from_utf8_lossy(&out.stdout).into_owned())
}

/// The stages a run goes through, in order (cell only when some member runs it).
fn stages(study: &StudyDir, index: &StudyIndex, opts: &RunOptions) -> Result<Vec<Stage>> {
    let mut out = Vec::new();
    let mut cell = false;
    for m in &index.members {
        let case = load_resolved(&study.member(m))?;
        cell |= opts.cell.unwrap_or(case.cell.engine) != crate::case::cell::CellEngine::None;
    }
    for s in Stage::ALL {
        if s == Stage::Cell && !cell {
            break;
        }
        out.push(s);
        if opts.stop_after == Some(s) {
            break;
        }
    }
    Ok(out)
}

/// The item directories of `stage` of a member (where `failure.json` goes).
fn stage_item_dirs(rd: &RunDir, stage: Stage) -> Result<Vec<(String, PathBuf)>> {
    let case = load_resolved(rd)?;
    let degrees = &case.calendering.degrees_pct;
    Ok(match stage {
        Stage::Dem => vec![(String::new(), rd.dem())],
        Stage::Pore => degrees
            .iter()
            .map(|d| (format_degree(*d), rd.pore(*d)))
            .collect(),
        Stage::Flow => degrees
            .iter()
            .flat_map(|d| {
                case.flow
                    .directions
                    .iter()
                    .map(move |a| (format!("{}/{a}", format_degree(*d)), rd.flow(*d, *a)))
            })
            .collect(),
        Stage::Cell => degrees
            .iter()
            .map(|d| (format_degree(*d), rd.cell(*d)))
            .collect(),
    })
}

/// Cancel task `i` of the array (`k`-th of the study's arrays), remember it in `cancelled`
/// and record `why` as the failure of its member's items of that stage.
fn cancel_task(
    cancelled: &mut BTreeSet<(usize, usize)>,
    (k, array): (usize, &ArrayRecord),
    i: usize,
    rd: &RunDir,
    why: &str,
) -> Result<()> {
    // Best effort: a task that ended meanwhile cannot be cancelled, and is reported anyway.
    let _ = run_cmd(
        Command::new("scancel").arg(format!("{}_{i}", array.job_id)),
        "scancel",
    );
    cancelled.insert((k, i));
    fail_items(rd, array.stage, why)
}

/// Record `why` as the failure of every item of `stage` of a member that has not finished.
fn fail_items(rd: &RunDir, stage: Stage, why: &str) -> Result<()> {
    for (item, dir) in stage_item_dirs(rd, stage)? {
        if Manifest::read(&dir).is_some() || dir.join(crate::workflow::manifest::FAILURE).is_file()
        {
            continue;
        }
        std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
        write_failure(
            &dir,
            stage.name(),
            &item,
            "slurm",
            &Error::stage(stage.name(), why),
        )?;
    }
    Ok(())
}

/// Whether a member's flow items run one at a time in its task. Native engines run as many
/// items at once as the task has CPUs, each on its share. OpenFOAM's flow items run one at a
/// time instead, each on all of them as MPI ranks (`decomposePar`, `mpirun -np CPUS simpleFoam
/// -parallel`: the ranks of a worker are its share of the cores); with the task's CPUs as
/// workers each solve would get one rank and run serially, side by side, and Slurm's memory
/// request would have to hold that many solves. LIGGGHTS stays one process (its one item gets
/// no ranks from `--jobs`): on the small beds of a study, two ranks ran each step several
/// times slower, and a packing then depends on the rank count (docs/studies.md).
fn flow_one_at_a_time(case: &Case, opts: &RunOptions) -> bool {
    opts.flow.unwrap_or(case.flow.engine) != FlowEngine::Native
}

/// `--jobs` of a member's task, as the script's words: the task's CPUs, or 1 for a flow
/// stage ([`flow_one_at_a_time`]). `flow_case`: the member's case in the flow stage's
/// script, `None` in the other stages', whose items run as many at once as the task has CPUs
/// whatever the case.
fn task_jobs(flow_case: Option<&Case>, opts: &RunOptions) -> String {
    if flow_case.is_some_and(|c| flow_one_at_a_time(c, opts)) {
        "1".into()
    } else {
        "\"${SLURM_CPUS_PER_TASK:-1}\"".into()
    }
}

/// How many flow solves a member's flow task of `cpus` CPUs runs at once: one per CPU for
/// the native solver, as many as it has items (degree × direction) at most, since `calsim
/// run --jobs` gives each item its own worker and each solve its own grid and fields; one
/// for OpenFOAM ([`flow_one_at_a_time`]).
fn flow_solves_at_once(case: &Case, opts: &RunOptions, cpus: u32) -> usize {
    if flow_one_at_a_time(case, opts) {
        return 1;
    }
    let items = case.calendering.degrees_pct.len() * case.flow.directions.len();
    (cpus as usize).min(items).max(1)
}

/// The memory a flow task needs, bytes: the largest over the members of one solve's
/// estimate (`flow_memory_bytes`) times the solves that member's task runs at once
/// (`cases[i]` is member i's case). 0 when no member has an estimate.
fn flow_task_memory_bytes(members: &[Member], cases: &[Case], opts: &RunOptions, cpus: u32) -> f64 {
    members
        .iter()
        .zip(cases)
        .filter_map(|(m, c)| Some(m.flow_memory_bytes? * flow_solves_at_once(c, opts, cpus) as f64))
        .fold(0.0, f64::max)
}

/// The CPUs of each task: `--cpus-per-task` / `-c` of `--slurm-args` (sbatch takes it last,
/// and the task's `SLURM_CPUS_PER_TASK` follows it), else `[slurm] cpus_per_task`, else 1.
fn task_cpus(settings: &SlurmSettings, extra: Option<&str>) -> u32 {
    extra_option(extra, "cpus-per-task", 'c')
        .and_then(|v| v.parse::<u32>().ok())
        .or(settings.cpus_per_task)
        .unwrap_or(1)
        .max(1)
}

/// The batch script of one stage: task i runs member i. `flow_cases`: the members' cases,
/// for the flow stage only (see [`task_jobs`]).
fn write_script(
    study: &StudyDir,
    index: &StudyIndex,
    stage: Stage,
    flow_cases: Option<&[Case]>,
    opts: &RunOptions,
) -> Result<PathBuf> {
    let exe = std::env::current_exe()
        .map_err(|e| Error::stage("slurm", format!("cannot find the calsim binary: {e}")))?;
    let root = std::fs::canonicalize(&study.root).map_err(|e| Error::io(&study.root, e))?;
    let q = |s: &str| format!("'{}'", s.replace('\'', r"'\''"));
    let members: Vec<String> = index.members.iter().map(|m| q(&m.dir)).collect();
    let jobs: Vec<String> = match flow_cases {
        Some(cases) => cases.iter().map(|c| task_jobs(Some(c), opts)).collect(),
        None => vec![task_jobs(None, opts); index.members.len()],
    };
    let mut args = vec![
        "run".to_string(),
        "\"${members[$SLURM_ARRAY_TASK_ID]}\"".to_string(),
        "--quiet".into(),
        "--stop-after".into(),
        stage.name().into(),
        "--jobs".into(),
        "\"${jobs[$SLURM_ARRAY_TASK_ID]}\"".into(),
    ];
    let engine =
        |flag: &str, v: Option<String>| v.map(|v| vec![flag.to_string(), v]).unwrap_or_default();
    args.extend(engine(
        "--dem",
        opts.dem
            .map(|e| crate::workflow::engines::dem_engine_name(e).to_string()),
    ));
    args.extend(engine(
        "--flow",
        opts.flow
            .map(|e| crate::workflow::engines::flow_engine_name(e).to_string()),
    ));
    args.extend(engine("--cell", opts.cell.map(|e| e.name().to_string())));
    if opts.force {
        args.push("--force".into());
    }
    let script = format!(
        "#!/bin/bash\n# calsim study {name}: stage {stage}, array task i = member i. Written by `calsim run --executor slurm`.\nset -euo pipefail\nmembers=({members})\n# Items run at once per member: the task's CPUs, or 1 where an external engine takes them all as MPI ranks.\njobs=({jobs})\ncd {root}\n# Native engines use the cores Slurm gave the task; so do the MPI ranks of external ones.\nexport RAYON_NUM_THREADS=\"${{SLURM_CPUS_PER_TASK:-1}}\"\nexec {exe} {args}\n",
        name = index.name,
        stage = stage.name(),
        members = members.join(" "),
        jobs = jobs.join(" "),
        root = q(&root.display().to_string()),
        exe = q(&exe.display().to_string()),
        args = args.join(" "),
    );
    let path = study.slurm_dir().join(format!("{}.sh", stage.name()));
    write_atomic(&path, script.as_bytes())?;
    Ok(path)
}

/// `sbatch` arguments from the `[slurm]` table, the flow task's memory estimate
/// (`flow_task_bytes`, [`flow_task_memory_bytes`]; `None` for the other stages) and
/// `--slurm-args`.
fn sbatch_args(
    settings: &SlurmSettings,
    flow_task_bytes: Option<f64>,
    extra: Option<&str>,
) -> Result<Vec<String>> {
    let mut a = Vec::new();
    if let Some(p) = &settings.partition {
        a.push(format!("--partition={p}"));
    }
    if let Some(t) = &settings.time {
        a.push(format!("--time={t}"));
    }
    if let Some(acc) = &settings.account {
        a.push(format!("--account={acc}"));
    }
    let cpus = settings.cpus_per_task.unwrap_or(1).max(1);
    a.push(format!("--cpus-per-task={cpus}"));
    match &settings.mem {
        Some(m) => a.push(format!("--mem={m}")),
        None => {
            // The estimate of the solves the task runs at once (with a quarter and 1 GiB to
            // spare), so that a cluster's default memory per CPU does not kill it.
            let peak = flow_task_bytes.unwrap_or(0.0);
            if peak > 0.0 {
                let mib = (peak * 1.25 / (1u64 << 20) as f64).ceil() as u64 + 1024;
                a.push(format!("--mem={mib}M"));
            }
        }
    }
    if let Some(extra) = extra {
        a.extend(extra.split_whitespace().map(str::to_string));
    }
    Ok(a)
}

fn submit(
    study: &StudyDir,
    index: &StudyIndex,
    stage: Stage,
    after: Option<&str>,
    opts: &RunOptions,
    extra: Option<&str>,
) -> Result<ArrayRecord> {
    // Only the flow stage's script and memory depend on the members' cases.
    let flow_cases = if stage == Stage::Flow {
        let cases = index
            .members
            .iter()
            .map(|m| load_resolved(&study.member(m)))
            .collect::<Result<Vec<Case>>>()?;
        Some(cases)
    } else {
        None
    };
    let script = write_script(study, index, stage, flow_cases.as_deref(), opts)?;
    let out_pattern = study.slurm_dir().join(format!("{}-%a.out", stage.name()));
    let mut args = vec![
        "--parsable".to_string(),
        format!("--array=0-{}", index.members.len().saturating_sub(1)),
        format!("--job-name=calsim-{}-{}", index.name, stage.name()),
        format!("--output={}", out_pattern.display()),
    ];
    if let Some(a) = after {
        args.push(format!("--dependency=aftercorr:{a}"));
    }
    let flow_task_bytes = flow_cases.as_deref().map(|cases| {
        flow_task_memory_bytes(&index.members, cases, opts, task_cpus(&index.slurm, extra))
    });
    args.extend(sbatch_args(&index.slurm, flow_task_bytes, extra)?);
    args.push(script.display().to_string());
    let text = run_cmd(Command::new("sbatch").args(&args), "sbatch")?;
    let job_id = text
        .trim()
        .split(';')
        .next()
        .unwrap_or("")
        .trim()
        .to_string();
    if job_id.is_empty() || !job_id.chars().all(|c| c.is_ascii_digit()) {
        return Err(Error::stage(
            "slurm",
            format!("sbatch --parsable printed {text:?}, not a job id"),
        ));
    }
    let mut command = vec!["sbatch".to_string()];
    command.extend(args);
    Ok(ArrayRecord {
        stage,
        job_id,
        members: index.members.iter().map(|m| m.dir.clone()).collect(),
        after: after.map(str::to_string),
        command,
    })
}

/// How one member ended under Slurm.
#[derive(Debug, Clone, PartialEq)]
pub struct SlurmOutcome {
    pub member: String,
    /// `None` when every stage completed; else what failed.
    pub failure: Option<String>,
}

/// Submit (or reconnect to) the arrays of the study and watch them until every task has ended.
pub fn run_slurm(
    study: &StudyDir,
    index: &StudyIndex,
    opts: &RunOptions,
    extra: Option<&str>,
    on_event: &dyn Fn(&str),
) -> Result<Vec<SlurmOutcome>> {
    require_tools()?;
    if index.members.is_empty() {
        return Ok(Vec::new());
    }
    check_cpus_fit(study, index, extra)?;
    check_time_fits(study, index, extra)?;
    let _lock = RunLock::acquire(&study.lock())?;
    let dir = study.slurm_dir();
    std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
    let jobs_path = JobsFile::path(study);
    let mut jobs = JobsFile::load(study)?.unwrap_or_default();
    let members: Vec<String> = index.members.iter().map(|m| m.dir.clone()).collect();
    let stages = stages(study, index, opts)?;

    // Reconnect or submit, stage by stage; a stage submitted anew invalidates the later ones.
    let mut prev: Option<String> = None;
    let mut resubmitted = false;
    for &stage in &stages {
        let existing = jobs.arrays.iter().position(|a| a.stage == stage);
        let reuse = match existing.map(|i| &jobs.arrays[i]) {
            Some(a) if !resubmitted && !opts.force && a.members == members => {
                match query_array(&a.job_id)? {
                    // Every task in flight or completed: reconnect.
                    Some(t) => {
                        t.len() == members.len() && t.values().all(|s| !s.finished() || s.ok())
                    }
                    None => false,
                }
            }
            _ => false,
        };
        if reuse {
            let a = &jobs.arrays[existing.unwrap_or(0)];
            on_event(&format!("{} array {}: reconnected", stage.name(), a.job_id));
            prev = Some(a.job_id.clone());
            continue;
        }
        if let Some(i) = existing {
            let old = jobs.arrays.remove(i);
            jobs.history.push(old);
        }
        resubmitted = true;
        let rec = submit(study, index, stage, prev.as_deref(), opts, extra)?;
        on_event(&format!(
            "{} array {}: submitted ({} tasks)",
            stage.name(),
            rec.job_id,
            members.len()
        ));
        prev = Some(rec.job_id.clone());
        jobs.arrays.push(rec);
        // Kept at once: an interrupted calsim finds the job ids on its next run.
        write_json_atomic(&jobs_path, &jobs)?;
    }
    write_json_atomic(&jobs_path, &jobs)?;

    // Watch until every task of every stage has ended.
    let arrays: Vec<ArrayRecord> = stages
        .iter()
        .filter_map(|s| jobs.arrays.iter().find(|a| a.stage == *s).cloned())
        .collect();
    let mut failures: BTreeMap<usize, String> = BTreeMap::new();
    // Tasks (array index, task index) already cancelled: squeue may list one as pending
    // for a moment after scancel, and it is cancelled and reported once.
    let mut cancelled: BTreeSet<(usize, usize)> = BTreeSet::new();
    // A job submitted to several partitions may show the reason of one while another could
    // still run it: only a single partition's reason is taken as final.
    let one_partition = !partition(&index.slurm, extra).is_some_and(|p| p.contains(','));
    loop {
        let mut all_done = true;
        for (k, a) in arrays.iter().enumerate() {
            let Some(tasks) = query_array(&a.job_id)? else {
                for (i, m) in members.iter().enumerate() {
                    failures.entry(i).or_insert_with(|| {
                        format!("{} array {} is unknown to Slurm", a.stage.name(), a.job_id)
                    });
                    let _ = m;
                }
                continue;
            };
            for (i, m) in members.iter().enumerate() {
                let Some(t) = tasks.get(&i) else { continue };
                let rd = RunDir::new(study.root.join(m));
                if cancelled.contains(&(k, i)) {
                    continue;
                }
                if t.dependency_never_satisfied() {
                    let before = k.checked_sub(1).map(|j| &arrays[j]);
                    let why = match before {
                        Some(b) => format!("cancelled: the {} job {}_{i} of this member did not complete (see {}), so this stage never starts", b.stage.name(), b.job_id, study.slurm_dir().join(format!("{}-{i}.out", b.stage.name())).display()),
                        None => "cancelled: its dependency never completes".into(),
                    };
                    cancel_task(&mut cancelled, (k, a), i, &rd, &why)?;
                    on_event(&format!("{} {}_{i} ({m}): {why}", a.stage.name(), a.job_id));
                    failures.entry(i).or_insert(why);
                    continue;
                }
                if let Some((reason, fix)) = t.never_starts().filter(|_| one_partition) {
                    let why = format!(
                        "Slurm will never start the {} task {}_{i}: {reason} ({fix})",
                        a.stage.name(),
                        a.job_id
                    );
                    cancel_task(&mut cancelled, (k, a), i, &rd, &why)?;
                    on_event(&format!("{m}: {why}; cancelled"));
                    // Its member's later tasks wait on it: cancelled now, rather than left
                    // for Slurm to mark them DependencyNeverSatisfied.
                    for (j, later) in arrays.iter().enumerate().skip(k + 1) {
                        let after = format!(
                            "cancelled: the {} task {}_{i} of this member never starts ({reason}), so this stage never starts",
                            a.stage.name(),
                            a.job_id
                        );
                        cancel_task(&mut cancelled, (j, later), i, &rd, &after)?;
                    }
                    failures.entry(i).or_insert(why);
                    continue;
                }
                if !t.finished() {
                    all_done = false;
                    continue;
                }
                if !t.ok() && !failures.contains_key(&i) {
                    let log = study
                        .slurm_dir()
                        .join(format!("{}-{i}.out", a.stage.name()));
                    let why = format!(
                        "{} job {}_{i} ended {} ({}); log {}",
                        a.stage.name(),
                        a.job_id,
                        t.state,
                        t.reason,
                        log.display()
                    );
                    fail_items(&rd, a.stage, &why)?;
                    on_event(&format!("{m}: {why}"));
                    failures.insert(i, why);
                }
            }
        }
        if all_done {
            break;
        }
        std::thread::sleep(POLL);
    }
    Ok(members
        .iter()
        .enumerate()
        .map(|(i, m)| SlurmOutcome {
            member: m.clone(),
            failure: failures.get(&i).cloned(),
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_and_extra_arguments_reach_sbatch() {
        let s = SlurmSettings {
            partition: Some("short".into()),
            time: Some("01:00:00".into()),
            mem: None,
            cpus_per_task: Some(4),
            account: Some("bat".into()),
        };
        let a = sbatch_args(
            &s,
            Some(2.0 * (1u64 << 30) as f64),
            Some("--qos=x  --nice=5"),
        )
        .unwrap();
        assert_eq!(
            a,
            [
                "--partition=short",
                "--time=01:00:00",
                "--account=bat",
                "--cpus-per-task=4",
                "--mem=3584M",
                "--qos=x",
                "--nice=5"
            ]
        );
        let a = sbatch_args(&s, None, None).unwrap();
        assert!(!a.iter().any(|x| x.starts_with("--mem")), "{a:?}");
        let own = SlurmSettings {
            mem: Some("8G".into()),
            ..s
        };
        let a = sbatch_args(&own, Some(1e12), None).unwrap();
        assert!(a.contains(&"--mem=8G".to_string()), "{a:?}");
    }

    /// A member with `degrees` × `directions` flow items and a one-solve estimate of `gib`.
    fn member_case(degrees: &[f64], directions: usize, gib: f64) -> (Member, Case) {
        let mut case = crate::case::presets::preset_case("demo").unwrap();
        case.calendering.degrees_pct = degrees.to_vec();
        case.flow.directions = crate::model::Axis::ALL[..directions].to_vec();
        case.flow.engine = FlowEngine::Native;
        let m = Member {
            dir: "r01".into(),
            case: "c".into(),
            realisation: 1,
            seed: 1,
            flow_memory_bytes: Some(gib * (1u64 << 30) as f64),
        };
        (m, case)
    }

    #[test]
    fn flow_memory_covers_the_solves_a_task_runs_at_once() {
        let opts = RunOptions::default();
        let gib = (1u64 << 30) as f64;
        // Native: one solve per CPU, at most one per item (2 degrees × 1 direction here).
        let (m, c) = member_case(&[0.0, 30.0], 1, 2.0);
        assert_eq!(flow_solves_at_once(&c, &opts, 1), 1);
        assert_eq!(flow_solves_at_once(&c, &opts, 2), 2);
        assert_eq!(
            flow_solves_at_once(&c, &opts, 8),
            2,
            "no more than its items"
        );
        let one =
            flow_task_memory_bytes(std::slice::from_ref(&m), std::slice::from_ref(&c), &opts, 1);
        let four =
            flow_task_memory_bytes(std::slice::from_ref(&m), std::slice::from_ref(&c), &opts, 4);
        assert_eq!(one, 2.0 * gib);
        assert_eq!(four, 2.0 * one, "both items at once");
        // The largest member's task decides; OpenFOAM runs one solve at a time.
        let (big, big_case) = member_case(&[0.0, 10.0, 20.0, 30.0], 3, 1.0);
        let both = [m.clone(), big.clone()];
        assert_eq!(
            flow_task_memory_bytes(&both, &[c.clone(), big_case.clone()], &opts, 8),
            8.0 * gib,
            "8 of its 12 items at once, 1 GiB each, above the other's 2 × 2 GiB"
        );
        let foam = RunOptions {
            flow: Some(FlowEngine::Openfoam),
            ..RunOptions::default()
        };
        assert_eq!(flow_solves_at_once(&big_case, &foam, 8), 1);
        assert_eq!(task_jobs(Some(&big_case), &foam), "1");
        assert_eq!(
            task_jobs(Some(&big_case), &opts),
            "\"${SLURM_CPUS_PER_TASK:-1}\""
        );
        assert_eq!(task_jobs(None, &foam), "\"${SLURM_CPUS_PER_TASK:-1}\"");
        // The task's CPUs: --slurm-args wins over the table.
        let s = SlurmSettings {
            cpus_per_task: Some(4),
            ..Default::default()
        };
        assert_eq!(task_cpus(&s, None), 4);
        assert_eq!(task_cpus(&s, Some("-c 2")), 2);
        assert_eq!(task_cpus(&SlurmSettings::default(), None), 1);
    }
}
