//! Studies through the Slurm executor on a real (one-node) Slurm, and `calsim status` of them.
//!
//! - The demo × 2 realisations with the native engines (degrees 0 and 30, flow along z, to
//!   keep it to seconds): `results.csv` is byte-identical to the local executor's, a failed
//!   item cancels its member's later stages (exit 1, `failure.json` naming why), and killing
//!   calsim mid-study and running it again reconnects to the submitted job arrays instead of
//!   submitting them again.
//! - `status` names each item's job array task and its squeue state: held and
//!   dependency-pending arrays, then completed ones; and, with a stand-in squeue (no Slurm
//!   needed), failed tasks, tasks that left the queue, no squeue on PATH and a failing squeue.
//! - A task of two CPUs with `--flow openfoam`: two MPI ranks per solve, the serial numbers.
//! - A task of more CPUs than any node has: refused before submitting when `sinfo` says so
//!   (exit 2), else cancelled once Slurm shows it `PENDING(PartitionConfig)` (exit 1,
//!   `failure.json` naming the reason and the fix); and, with a stand-in squeue, a task
//!   pending with `BadConstraints` cancelled with its member's later task.
//! - A task longer than the partition's time limit: refused before submitting when `sinfo`
//!   says so (exit 2), else cancelled once Slurm shows it `PENDING(PartitionTimeLimit)`.
//!
//! Needs `sbatch` and a running cluster (`scripts/start-slurm.sh`; `.ci/run` starts
//! one), and OpenFOAM with `mpirun` for the MPI test: each skips with a reason when its
//! tools are missing, and fails instead under `CALSIM_REQUIRE_EXTERNAL=1`.

mod common;
use common::*;

use calsim::engine::tools::require_or_skip;
use calsim::study::slurm_queue::NEVER_STARTS;
use calsim::study::slurm_time::{parse_slurm_time, SlurmTime};
use std::path::Path;
use std::time::{Duration, Instant};

const STUDY: &str = r#"[study]
name = "slurm-demo"
realisations = 2
engines = { dem = "native", flow = "native", cell = "none" }
overrides.calendering.degrees_pct = [0, 30]
overrides.flow.directions = ["z"]
# Coarser than the default voxel: this test is about the executor, not the numbers.
overrides.pore.voxel_size_um = 1.0

[[case]]
preset = "demo"

[slurm]
cpus_per_task = 1
"#;

fn ok(o: &std::process::Output) -> String {
    assert!(
        o.status.success(),
        "exit {:?}\n{}",
        o.status.code(),
        text(o)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn prepare(d: &Path, name: &str) {
    std::fs::write(d.join("s.toml"), STUDY).unwrap();
    ok(&calsim(&["prepare", "s.toml", "-o", name], d));
}

fn jobs(d: &Path, name: &str) -> serde_json::Value {
    let p = d.join(name).join("slurm/jobs.json");
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

/// `jobs.json` of study `name` once it lists `n` arrays (a calsim run submitting them).
fn wait_for_arrays(d: &Path, name: &str, n: usize) -> serde_json::Value {
    let start = Instant::now();
    loop {
        let p = d.join(name).join("slurm/jobs.json");
        if let Ok(t) = std::fs::read_to_string(&p) {
            let v: serde_json::Value = serde_json::from_str(&t).unwrap_or_default();
            if v["arrays"].as_array().is_some_and(|a| a.len() == n) {
                return v;
            }
        }
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "arrays not submitted"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

#[test]
fn slurm_executor_matches_local_cancels_dependents_and_reconnects() {
    let test = "slurm_executor_matches_local_cancels_dependents_and_reconnects";
    if require_or_skip("sbatch", test).is_none() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();

    // The local executor's results, then the same study through Slurm.
    prepare(d, "local");
    ok(&calsim(&["run", "local", "--quiet"], d));
    ok(&calsim(&["collect", "local"], d));
    prepare(d, "slurm");
    let out = ok(&calsim(&["run", "slurm", "--executor", "slurm"], d));
    assert!(out.contains("demo/r02: done (slurm)"), "{out}");
    ok(&calsim(&["collect", "slurm"], d));
    let a = std::fs::read(d.join("local/results/results.csv")).unwrap();
    let b = std::fs::read(d.join("slurm/results/results.csv")).unwrap();
    assert_eq!(String::from_utf8_lossy(&a), String::from_utf8_lossy(&b));
    let arrays = jobs(d, "slurm")["arrays"].as_array().unwrap().len();
    assert_eq!(arrays, 3, "one array per stage: dem, pore, flow");

    // A second run reconnects to the finished arrays: nothing is submitted again.
    let again = calsim(&["run", "slurm", "--executor", "slurm"], d);
    assert!(text(&again).contains("reconnected"), "{}", text(&again));
    assert_eq!(jobs(d, "slurm")["history"].as_array().unwrap().len(), 0);

    // A failed item cancels its member's later stages; the other member finishes.
    prepare(d, "fail");
    ok(&calsim(
        &["run", "fail", "--stop-after", "dem", "--quiet"],
        d,
    ));
    rewrite_output(&d.join("fail/demo/r02/dem"), "packing-0.json", b"{}");
    let o = calsim(&["run", "fail", "--executor", "slurm"], d);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(text(&o).contains("demo/r02"), "{}", text(&o));
    let pore_fail = d.join("fail/demo/r02/pore/0/failure.json");
    assert!(pore_fail.is_file(), "{}", text(&o));
    let cancelled = std::fs::read_to_string(d.join("fail/demo/r02/flow/0/z/failure.json")).unwrap();
    assert!(
        cancelled.contains("cancelled") && cancelled.contains("pore job"),
        "{cancelled}"
    );
    assert!(d.join("fail/demo/r01/flow/30/z/manifest.json").is_file());
    let status = ok(&calsim(&["status", "fail"], d));
    assert!(status.contains("failed"), "{status}");

    // Kill calsim once every array is submitted; the re-run reconnects and finishes.
    prepare(d, "kill");
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_calsim"))
        .current_dir(d)
        .args(["run", "kill", "--executor", "slurm", "--quiet"])
        .spawn()
        .unwrap();
    let submitted = wait_for_arrays(d, "kill", 3);
    child.kill().unwrap();
    let _ = child.wait();
    let o = calsim(&["run", "kill", "--executor", "slurm"], d);
    ok(&o);
    assert!(!text(&o).contains("submitted"), "{}", text(&o));
    let after = jobs(d, "kill");
    assert_eq!(after["arrays"], submitted["arrays"], "the same job ids");
    ok(&calsim(&["collect", "kill"], d));
    let c = std::fs::read(d.join("kill/results/results.csv")).unwrap();
    assert_eq!(String::from_utf8_lossy(&a), String::from_utf8_lossy(&c));
}

/// `calsim status DIR` (with `--json` when asked) under the search path `path`: exit code,
/// stdout, stderr.
fn status_with_path(
    d: &Path,
    name: &str,
    json: bool,
    path: &Path,
) -> (Option<i32>, String, String) {
    let mut args = vec!["status", name];
    if json {
        args.push("--json");
    }
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_calsim"))
        .current_dir(d)
        .args(&args)
        .env("PATH", path)
        .output()
        .unwrap();
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn status_json(d: &Path, name: &str) -> serde_json::Value {
    serde_json::from_str(&ok(&calsim(&["status", name, "--json"], d))).unwrap()
}

/// Every item of `status --json`: (member, stage, item, its `slurm` value).
fn slurm_of_items(status: &serde_json::Value) -> Vec<(String, String, String, serde_json::Value)> {
    let mut out = Vec::new();
    for m in status.as_array().unwrap() {
        for i in m["items"].as_array().unwrap() {
            out.push((
                m["member"].as_str().unwrap().to_string(),
                i["stage"].as_str().unwrap().to_string(),
                i["state"].as_str().unwrap().to_string(),
                i.get("slurm").cloned().unwrap_or_default(),
            ));
        }
    }
    out
}

fn write_script(path: &Path, body: &str) {
    use std::os::unix::fs::PermissionsExt;
    std::fs::write(path, format!("#!/bin/sh\n{body}")).unwrap();
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o755)).unwrap();
}

/// No Slurm needed: a study with a hand-written `jobs.json` and a stand-in `squeue` on PATH
/// that answers for two arrays and does not know the third; then no squeue at all, and
/// one that fails. Status always exits 0 with every item, and says once why states are missing.
#[test]
fn status_shows_squeue_states_and_copes_without_squeue() {
    use calsim::study::slurm_jobs::{ArrayRecord, JobsFile};
    use calsim::workflow::Stage;
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    prepare(d, "st");
    let members = vec!["demo/r01".to_string(), "demo/r02".to_string()];
    let array = |stage, job: &str| ArrayRecord {
        stage,
        job_id: job.into(),
        members: members.clone(),
        after: None,
        command: vec![],
    };
    let jobs = JobsFile {
        arrays: vec![
            array(Stage::Dem, "101"),
            array(Stage::Pore, "102"),
            array(Stage::Flow, "103"),
        ],
        history: vec![],
    };
    std::fs::create_dir_all(d.join("st/slurm")).unwrap();
    std::fs::write(
        d.join("st/slurm/jobs.json"),
        serde_json::to_string(&jobs).unwrap(),
    )
    .unwrap();

    // calsim asks `squeue -h -r -t all -j ID -o FORMAT`: the id is the sixth argument.
    let fake = d.join("fake-squeue");
    std::fs::create_dir_all(&fake).unwrap();
    write_script(
        &fake.join("squeue"),
        r#"case "$6" in
  101) printf '101|0|COMPLETED|None\n101|1|FAILED|NonZeroExitCode\n' ;;
  102) printf '102|0|RUNNING|None\n' ;;
  *) echo 'slurm_load_jobs error: Invalid job id specified' >&2; exit 1 ;;
esac
"#,
    );
    let (code, out, err) = status_with_path(d, "st", true, &fake);
    assert_eq!(code, Some(0), "{out}{err}");
    let items = slurm_of_items(&serde_json::from_str(&out).unwrap());
    let find = |member: &str, stage: &str| {
        items
            .iter()
            .find(|(m, s, _, _)| m == member && s == stage)
            .map(|(_, _, _, v)| v.clone())
            .unwrap()
    };
    let dem1 = find("demo/r01", "dem");
    assert_eq!(
        dem1,
        serde_json::json!({"job": "101", "task": 0, "in_queue": true, "state": "COMPLETED"})
    );
    assert_eq!(find("demo/r02", "dem")["reason"], "NonZeroExitCode");
    assert_eq!(find("demo/r01", "pore")["state"], "RUNNING");
    // Slurm no longer lists r02's pore task, nor the flow array: no state is made up.
    assert_eq!(
        find("demo/r02", "pore"),
        serde_json::json!({"job": "102", "task": 1, "in_queue": false})
    );
    assert_eq!(find("demo/r02", "flow")["in_queue"], false);
    assert_eq!(find("demo/r02", "flow")["task"], 1);
    assert!(err.is_empty(), "{err}");
    let (code, table, _) = status_with_path(d, "st", false, &fake);
    assert_eq!(code, Some(0));
    assert!(table.lines().next().unwrap().contains("slurm"), "{table}");
    for cell in [
        "101_0 COMPLETED",
        "101_1 FAILED(NonZeroExitCode)",
        "102_0 RUNNING",
        "102_1 not in queue",
        "103_0 not in queue",
    ] {
        assert!(table.contains(cell), "{cell} missing:\n{table}");
    }

    // No squeue on PATH: the files' state, no slurm fields, and one line saying why.
    let empty = d.join("no-tools");
    std::fs::create_dir_all(&empty).unwrap();
    let (code, out, err) = status_with_path(d, "st", true, &empty);
    assert_eq!(code, Some(0), "{out}{err}");
    let items = slurm_of_items(&serde_json::from_str(&out).unwrap());
    assert_eq!(items.len(), 2 * 5, "dem, pore ×2 and flow ×2 per member");
    assert!(items
        .iter()
        .all(|(_, _, st, v)| st == "pending" && v.is_null()));
    assert_eq!(err.matches("squeue is not on PATH").count(), 1, "{err}");
    let (code, table, err) = status_with_path(d, "st", false, &empty);
    assert_eq!(code, Some(0));
    assert!(table.contains("10 pending"), "{table}");
    assert_eq!(err.lines().count(), 1, "{err}");

    // A squeue that fails (no controller): the same, naming squeue's error.
    let broken = d.join("broken-squeue");
    std::fs::create_dir_all(&broken).unwrap();
    write_script(
        &broken.join("squeue"),
        "echo 'slurm_load_jobs error: Unable to contact slurm controller (connect failure)' >&2\nexit 1\n",
    );
    let (code, table, err) = status_with_path(d, "st", false, &broken);
    assert_eq!(code, Some(0), "{table}{err}");
    assert!(
        table.contains("10 pending") && !table.contains("_0 "),
        "{table}"
    );
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("Unable to contact slurm controller"), "{err}");
}

/// Cancels the given jobs when dropped, so a failing test leaves no held job behind.
struct CancelOnDrop(Vec<String>);

impl Drop for CancelOnDrop {
    fn drop(&mut self) {
        if !self.0.is_empty() {
            let _ = std::process::Command::new("scancel").args(&self.0).status();
        }
    }
}

fn scontrol_release(job: &str) {
    let s = std::process::Command::new("scontrol")
        .args(["release", job])
        .status()
        .unwrap();
    assert!(s.success(), "scontrol release {job}");
}

/// On the real cluster: every array submitted held (`--slurm-args=--hold`); the later two
/// released, so they wait on the DEM array. `status` names each item's job and task with
/// PENDING(JobHeldUser) and PENDING(Dependency); once the DEM array is released and the
/// study has run, COMPLETED.
#[test]
fn status_shows_each_items_slurm_task_pending_then_completed() {
    let test = "status_shows_each_items_slurm_task_pending_then_completed";
    if require_or_skip("sbatch", test).is_none() || require_or_skip("scontrol", test).is_none() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    prepare(d, "held");
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_calsim"))
        .current_dir(d)
        .args([
            "run",
            "held",
            "--executor",
            "slurm",
            "--quiet",
            "--slurm-args=--hold",
        ])
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let jobs = wait_for_arrays(d, "held", 3);
    let id = |stage: &str| {
        jobs["arrays"]
            .as_array()
            .unwrap()
            .iter()
            .find(|a| a["stage"] == stage)
            .unwrap()["job_id"]
            .as_str()
            .unwrap()
            .to_string()
    };
    let (dem, pore, flow) = (id("dem"), id("pore"), id("flow"));
    let _cancel = CancelOnDrop(vec![dem.clone(), pore.clone(), flow.clone()]);
    scontrol_release(&pore);
    scontrol_release(&flow);

    let start = Instant::now();
    let pending = loop {
        let st = status_json(d, "held");
        let items = slurm_of_items(&st);
        // Both released stages, not only the flow: right after `scontrol release` the pore
        // tasks may show no reason until slurmctld's next scheduling pass sets Dependency.
        let released_wait = items
            .iter()
            .filter(|(_, s, _, _)| s != "dem")
            .all(|(_, _, _, v)| v["reason"] == "Dependency");
        if released_wait {
            break items;
        }
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "released tasks never showed PENDING(Dependency): {st:#}"
        );
        std::thread::sleep(Duration::from_millis(200));
    };
    for (member, stage, state, slurm) in &pending {
        let task = if member == "demo/r01" { 0 } else { 1 };
        let want_job = match stage.as_str() {
            "dem" => &dem,
            "pore" => &pore,
            _ => &flow,
        };
        let reason = if stage == "dem" {
            "JobHeldUser"
        } else {
            "Dependency"
        };
        assert_eq!(state, "pending", "{member} {stage}");
        assert_eq!(
            slurm,
            &serde_json::json!({"job": want_job, "task": task, "in_queue": true, "state": "PENDING", "reason": reason}),
            "{member} {stage}"
        );
    }
    let table = ok(&calsim(&["status", "held"], d));
    assert!(
        table.contains(&format!("{dem}_1 PENDING(JobHeldUser)")),
        "{table}"
    );
    assert!(
        table.contains(&format!("{pore}_0 PENDING(Dependency)")),
        "{table}"
    );

    scontrol_release(&dem);
    let start = Instant::now();
    let ended = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed() > Duration::from_secs(120) {
            let _ = child.kill();
            panic!("the study did not finish within 120 s of the release");
        }
        std::thread::sleep(Duration::from_millis(200));
    };
    assert!(ended.success(), "calsim run ended {ended:?}");
    let done = slurm_of_items(&status_json(d, "held"));
    assert_eq!(done.len(), 2 * 5, "dem, pore ×2 and flow ×2 per member");
    for (member, stage, state, slurm) in &done {
        assert_eq!(state, "done", "{member} {stage}");
        assert_eq!(slurm["state"], "COMPLETED", "{member} {stage}: {slurm}");
        assert!(slurm.get("reason").is_none(), "{member} {stage}: {slurm}");
    }
}

const MPI_STUDY: &str = r#"[study]
name = "slurm-mpi"
realisations = 1
engines = { dem = "native", flow = "openfoam", cell = "none" }
overrides.calendering.degrees_pct = [0]
# Two flow items, so that a task of two CPUs could also run them side by side, serially.
overrides.flow.directions = ["x", "z"]
# 1 µm voxels: 34 000 and 41 000 cells, above the 20 000 below which OpenFOAM runs serially.
overrides.pore.voxel_size_um = 1.0

[[case]]
preset = "demo"

[slurm]
cpus_per_task = 2
"#;

/// A member on a Slurm task of two CPUs with `--flow openfoam` (in the study file): each flow
/// item is decomposed and solved by `mpirun -np 2 simpleFoam -parallel` (the item's
/// `solver_ranks`, its decomposePar log, `nProcs : 2` in the simpleFoam log), and its numbers
/// match a serial run of the same member to within the solver's convergence (residual 1e-6).
#[test]
fn slurm_task_of_two_cpus_runs_openfoam_on_two_ranks_like_serial() {
    let test = "slurm_task_of_two_cpus_runs_openfoam_on_two_ranks_like_serial";
    if require_or_skip("sbatch", test).is_none()
        || require_or_skip("openfoam", test).is_none()
        || require_or_skip("mpirun", test).is_none()
    {
        return;
    }
    // A task of more CPUs than a node has is accepted and pends for ever (PartitionConfig).
    let sinfo = std::process::Command::new("sinfo")
        .args(["-h", "-o", "%c"])
        .output()
        .unwrap();
    let node_cpus = String::from_utf8_lossy(&sinfo.stdout)
        .lines()
        .filter_map(|l| l.trim().parse::<usize>().ok())
        .max()
        .unwrap_or(0);
    if node_cpus < 2 {
        let why = format!(
            "{test}: the cluster's nodes have {node_cpus} CPU(s), a task of 2 would never start"
        );
        assert!(!calsim::engine::tools::external_required(), "{why}");
        eprintln!("skipping {why}");
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    std::fs::write(d.join("m.toml"), MPI_STUDY).unwrap();
    ok(&calsim(&["prepare", "m.toml", "-o", "par"], d));
    ok(&calsim(&["prepare", "m.toml", "-o", "ser"], d));
    let out = ok(&calsim(&["run", "par", "--executor", "slurm"], d));
    assert!(out.contains("demo/r01: done (slurm)"), "{out}");
    let serial = std::process::Command::new(env!("CARGO_BIN_EXE_calsim"))
        .current_dir(d)
        .args(["run", "ser", "--quiet"])
        .env("RAYON_NUM_THREADS", "1")
        .output()
        .unwrap();
    ok(&serial);
    let read = |dir: &str, axis: &str| -> serde_json::Value {
        let p = d
            .join(dir)
            .join("demo/r01/flow/0")
            .join(axis)
            .join("transport.json");
        serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
    };
    let logs = d.join("par/demo/r01/logs");
    for axis in ["x", "z"] {
        let (p, s) = (read("par", axis), read("ser", axis));
        assert_eq!(p["solver_ranks"], 2, "{axis}: {p:#}");
        assert_eq!(s["solver_ranks"], 1, "{axis}: {s:#}");
        assert!(logs
            .join(format!("flow-0-{axis}-decomposePar.log"))
            .is_file());
        let log =
            std::fs::read_to_string(logs.join(format!("flow-0-{axis}-simpleFoam.log"))).unwrap();
        assert!(log.contains("nProcs : 2"), "{axis}: {log}");
        let rel = |k: &str| {
            let (a, b) = (p[k].as_f64().unwrap(), s[k].as_f64().unwrap());
            (a - b).abs() / b.abs()
        };
        // Measured: 1.2e-7 (permeability) and 1.9e-5 (streamline tortuosity, traced through
        // the solved field); the bounds leave room for another MPI or OpenFOAM build.
        assert!(rel("permeability_m2") < 1e-4, "{axis}: {p:#}\n{s:#}");
        assert!(rel("tortuosity_hydraulic") < 1e-4, "{axis}");
        assert!(rel("tortuosity_streamline") < 1e-3, "{axis}");
    }
}

/// `calsim ARGS` in `d` under the search path `path`, killed (and the test failed) when it
/// has not ended within `limit`: these tests are about calsim not waiting for ever.
fn run_bounded(
    d: &Path,
    args: &[&str],
    path: Option<&Path>,
    limit: Duration,
) -> std::process::Output {
    let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_calsim"));
    cmd.current_dir(d)
        .args(args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped());
    if let Some(p) = path {
        cmd.env("PATH", p);
    }
    let mut child = cmd.spawn().unwrap();
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > limit {
            let _ = child.kill();
            let o = child.wait_with_output().unwrap();
            panic!(
                "calsim {args:?} still running after {limit:?}:\n{}",
                text(&o)
            );
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    child.wait_with_output().unwrap()
}

/// The job ids in a study's `jobs.json`, if it has one.
fn job_ids(d: &Path, name: &str) -> Vec<String> {
    let p = d.join(name).join("slurm/jobs.json");
    let Ok(t) = std::fs::read_to_string(p) else {
        return Vec::new();
    };
    let v: serde_json::Value = serde_json::from_str(&t).unwrap_or_default();
    v["arrays"]
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(|a| a["job_id"].as_str().map(str::to_string))
        .collect()
}

/// On the real cluster, a study whose tasks ask for one CPU more than the largest node has:
/// with `sinfo` on PATH, `calsim run` refuses it before submitting (exit 2, naming the field
/// and the node's CPUs); with only sbatch, squeue and scancel on PATH, Slurm accepts the tasks
/// and shows them `PENDING(PartitionConfig)`, and the executor cancels them and their
/// member's later tasks (exit 1, `failure.json` naming the reason and the fix). Each within 60 s.
#[test]
fn slurm_task_larger_than_any_node_is_refused_or_cancelled() {
    let test = "slurm_task_larger_than_any_node_is_refused_or_cancelled";
    let Some(sbatch) = require_or_skip("sbatch", test) else {
        return;
    };
    let (Some(squeue), Some(scancel), Some(_)) = (
        require_or_skip("squeue", test),
        require_or_skip("scancel", test),
        require_or_skip("sinfo", test),
    ) else {
        return;
    };
    let sinfo = std::process::Command::new("sinfo")
        .args(["-h", "-o", "%P|%c"])
        .output()
        .unwrap();
    let node_cpus = String::from_utf8_lossy(&sinfo.stdout)
        .lines()
        .filter(|l| l.split('|').next().is_some_and(|p| p.ends_with('*')))
        .filter_map(|l| l.split('|').nth(1)?.trim().parse::<u32>().ok())
        .max()
        .expect("sinfo names the default partition and its nodes' CPUs");
    let too_many = node_cpus + 1;
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let study = STUDY.replace("cpus_per_task = 1", &format!("cpus_per_task = {too_many}"));
    std::fs::write(d.join("big.toml"), &study).unwrap();
    ok(&calsim(&["prepare", "big.toml", "-o", "big"], d));
    let limit = Duration::from_secs(60);

    // sinfo on PATH: refused before anything is submitted.
    let o = run_bounded(d, &["run", "big", "--executor", "slurm"], None, limit);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        err.contains(&format!("slurm.cpus_per_task = {too_many}"))
            && err.contains(&format!("has {node_cpus} CPUs"))
            && err.contains("big.toml"),
        "{err}"
    );
    assert!(job_ids(d, "big").is_empty(), "nothing submitted");

    // No sinfo: submitted, seen pending for ever, cancelled.
    let bin = d.join("slurm-bin");
    std::fs::create_dir_all(&bin).unwrap();
    for tool in [&sbatch, &squeue, &scancel] {
        std::os::unix::fs::symlink(tool, bin.join(tool.file_name().unwrap())).unwrap();
    }
    let start = Instant::now();
    let o = run_bounded(d, &["run", "big", "--executor", "slurm"], Some(&bin), limit);
    let _cancel = CancelOnDrop(job_ids(d, "big"));
    let took = start.elapsed();
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(text(&o).contains("PartitionConfig"), "{}", text(&o));
    let dem = std::fs::read_to_string(d.join("big/demo/r01/dem/failure.json")).unwrap();
    assert!(
        dem.contains("Slurm will never start the dem task")
            && dem.contains("PartitionConfig")
            && dem.contains("cpus_per_task"),
        "{dem}"
    );
    for later in ["pore/0", "pore/30", "flow/0/z", "flow/30/z"] {
        let f = std::fs::read_to_string(d.join("big/demo/r02").join(later).join("failure.json"))
            .unwrap();
        assert!(f.contains("never starts (PartitionConfig)"), "{later}: {f}");
    }
    // Nothing of the study is left in the queue but cancelled tasks.
    for id in job_ids(d, "big") {
        let q = std::process::Command::new("squeue")
            .args(["-h", "-r", "-t", "all", "-j", &id, "-o", "%T"])
            .output()
            .unwrap();
        let states = String::from_utf8_lossy(&q.stdout);
        assert!(
            states.lines().all(|l| l.trim() == "CANCELLED"),
            "{id}: {states}"
        );
    }
    eprintln!("{test}: cancelled {took:?} after submitting");
}

/// On the real cluster, a study whose tasks ask for a day more than the default partition's
/// time limit (`scripts/start-slurm.sh` gives it one): with `sinfo` on PATH, `calsim run`
/// refuses it before submitting (exit 2, naming the field, the time and the limit); with only
/// sbatch, squeue and scancel on PATH, Slurm accepts the tasks and shows them
/// `PENDING(PartitionTimeLimit)` (or `PartitionConfig`, see below), and the executor cancels
/// them (exit 1, `failure.json` naming the reason and the fix). Each within 60 s.
#[test]
fn slurm_task_longer_than_the_partition_limit_is_refused_or_cancelled() {
    let test = "slurm_task_longer_than_the_partition_limit_is_refused_or_cancelled";
    let Some(sbatch) = require_or_skip("sbatch", test) else {
        return;
    };
    let (Some(squeue), Some(scancel), Some(_)) = (
        require_or_skip("squeue", test),
        require_or_skip("scancel", test),
        require_or_skip("sinfo", test),
    ) else {
        return;
    };
    let sinfo = std::process::Command::new("sinfo")
        .args(["-h", "-o", "%P|%l"])
        .output()
        .unwrap();
    let sinfo = String::from_utf8_lossy(&sinfo.stdout);
    let limit = sinfo
        .lines()
        .filter(|l| l.split('|').next().is_some_and(|p| p.ends_with('*')))
        .find_map(|l| parse_slurm_time(l.split('|').nth(1)?))
        .expect("sinfo names the default partition and its time limit");
    let SlurmTime::Seconds(limit_s) = limit else {
        panic!("the default partition has no time limit ({sinfo}): scripts/start-slurm.sh sets MaxTime=1-00:00:00; restart the cluster with it");
    };
    let asked = SlurmTime::Seconds(limit_s + 86_400).to_string();
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let study = STUDY.replace(
        "cpus_per_task = 1",
        &format!("cpus_per_task = 1\ntime = \"{asked}\""),
    );
    std::fs::write(d.join("long.toml"), &study).unwrap();
    ok(&calsim(&["prepare", "long.toml", "-o", "long"], d));
    let bound = Duration::from_secs(60);

    // sinfo on PATH: refused before anything is submitted.
    let o = run_bounded(d, &["run", "long", "--executor", "slurm"], None, bound);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        err.contains(&format!("slurm.time = \"{asked}\""))
            && err.contains(&format!("allows at most {limit}"))
            && err.contains("long.toml"),
        "{err}"
    );
    assert!(job_ids(d, "long").is_empty(), "nothing submitted");

    // No sinfo: submitted, seen pending for ever, cancelled.
    let bin = d.join("slurm-bin");
    std::fs::create_dir_all(&bin).unwrap();
    for tool in [&sbatch, &squeue, &scancel] {
        std::os::unix::fs::symlink(tool, bin.join(tool.file_name().unwrap())).unwrap();
    }
    let o = run_bounded(
        d,
        &["run", "long", "--executor", "slurm"],
        Some(&bin),
        bound,
    );
    let _cancel = CancelOnDrop(job_ids(d, "long"));
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    // Slurm 22.05 shows PartitionTimeLimit, or PartitionConfig when its scheduler has tried
    // the task while other jobs ran (measured): both are final, both fixes name the time.
    let dem = std::fs::read_to_string(d.join("long/demo/r01/dem/failure.json")).unwrap();
    let dem: serde_json::Value = serde_json::from_str(&dem).unwrap();
    let dem = dem["error"].as_str().unwrap_or_default();
    let reason = ["PartitionTimeLimit", "PartitionConfig"]
        .into_iter()
        .find(|r| dem.contains(&format!("dem task {}_0: {r}", job_ids(d, "long")[0])));
    let fix = NEVER_STARTS
        .iter()
        .find(|(r, _)| Some(*r) == reason)
        .map(|(_, fix)| *fix)
        .unwrap_or_else(|| panic!("neither reason: {dem}"));
    assert!(
        dem.contains("Slurm will never start") && dem.contains(fix) && fix.contains("time"),
        "{dem}"
    );
    let flow = std::fs::read_to_string(d.join("long/demo/r02/flow/30/z/failure.json")).unwrap();
    assert!(
        flow.contains(&format!("never starts ({})", reason.unwrap_or_default())),
        "{flow}"
    );
}

/// No Slurm needed: stand-ins for sbatch, squeue and scancel. The DEM array completes; member
/// r01's pore task pends with `BadConstraints` (Slurm's "never expected to be runnable"), its
/// flow task on that dependency. calsim cancels both (and only those), writes their items'
/// `failure.json`, lets r02 finish, and exits 1. Without sinfo on PATH the CPU check is skipped.
#[test]
fn slurm_executor_cancels_a_task_slurm_never_starts() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    prepare(d, "bad");
    let bin = d.join("fake-slurm");
    let state = d.join("fake-state");
    std::fs::create_dir_all(&bin).unwrap();
    std::fs::create_dir_all(&state).unwrap();
    let s = state.display();
    // Shell builtins only: PATH holds nothing but these three.
    write_script(
        &bin.join("sbatch"),
        &format!(
            "n=200\n[ -f '{s}/next' ] && read n < '{s}/next'\necho $((n + 1)) > '{s}/next'\necho \"$n\"\n"
        ),
    );
    write_script(
        &bin.join("scancel"),
        &format!("for a in \"$@\"; do : > '{s}/cancelled-'\"$a\"; echo \"$a\" >> '{s}/scancel.log'; done\n"),
    );
    // `squeue -h -r -t all -j ID -o FORMAT`: the id is the sixth argument.
    write_script(
        &bin.join("squeue"),
        &format!(
            r#"task() {{ if [ -e '{s}/cancelled-'"$1_$2" ]; then echo "$1|$2|CANCELLED|$3"; else echo "$1|$2|PENDING|$3"; fi; }}
case "$6" in
  200) printf '200|0|COMPLETED|None\n200|1|COMPLETED|None\n' ;;
  201) task 201 0 BadConstraints; echo '201|1|COMPLETED|None' ;;
  202) task 202 0 Dependency; echo '202|1|COMPLETED|None' ;;
  *) echo 'slurm_load_jobs error: Invalid job id specified' >&2; exit 1 ;;
esac
"#
        ),
    );
    let o = run_bounded(
        d,
        &["run", "bad", "--executor", "slurm"],
        Some(&bin),
        Duration::from_secs(60),
    );
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("demo/r02: done (slurm)"), "{out}");
    assert!(
        out.contains(
            "demo/r01: failed: Slurm will never start the pore task 201_0: BadConstraints"
        ),
        "{out}"
    );
    let scancels = std::fs::read_to_string(state.join("scancel.log")).unwrap();
    assert_eq!(scancels, "201_0\n202_0\n", "each once, only r01's");
    let r01 = d.join("bad/demo/r01");
    for item in ["pore/0", "pore/30"] {
        let f = std::fs::read_to_string(r01.join(item).join("failure.json")).unwrap();
        assert!(
            f.contains("BadConstraints") && f.contains("no node can ever satisfy"),
            "{item}: {f}"
        );
    }
    let flow = std::fs::read_to_string(r01.join("flow/30/z/failure.json")).unwrap();
    assert!(
        flow.contains("the pore task 201_0 of this member never starts (BadConstraints)"),
        "{flow}"
    );
    assert!(
        !r01.join("dem/failure.json").exists(),
        "the DEM task completed"
    );
    assert!(!d.join("bad/demo/r02/pore/0/failure.json").exists());
}
