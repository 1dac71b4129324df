//! Faults and hostile input through the binary: each ends in a clear error (exit 2, naming
//! the file, the field and the fix) before any big allocation, never in a panic, an abort
//! or a hang. Every command runs under a time limit, so a hang fails the test instead of
//! blocking it.

mod common;

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Exit code (None when killed by a signal), stdout, stderr.
struct Outcome {
    code: Option<i32>,
    stdout: String,
    stderr: String,
}

/// Run `calsim ARGS` in `cwd`, killing it after `limit` (a hang fails the caller's check).
fn calsim_within(args: &[&str], cwd: &Path, limit: Duration) -> Outcome {
    let mut child = Command::new(env!("CARGO_BIN_EXE_calsim"))
        .current_dir(cwd)
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break Some(s);
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let mut stdout = String::new();
    let mut stderr = String::new();
    let _ = child.stdout.take().unwrap().read_to_string(&mut stdout);
    let _ = child.stderr.take().unwrap().read_to_string(&mut stderr);
    assert!(
        status.is_some(),
        "calsim {args:?} did not finish within {limit:?}; stderr so far: {stderr}"
    );
    Outcome {
        code: status.and_then(|s| s.code()),
        stdout,
        stderr,
    }
}

fn calsim(args: &[&str], cwd: &Path) -> Outcome {
    calsim_within(args, cwd, Duration::from_secs(60))
}

/// Exit 2, no panic, and every one of `needles` in stderr.
fn assert_bad_input(o: &Outcome, needles: &[&str]) {
    assert_eq!(o.code, Some(2), "stderr: {}", o.stderr);
    assert!(!o.stderr.contains("panicked"), "{}", o.stderr);
    for n in needles {
        assert!(o.stderr.contains(n), "{n:?} missing from: {}", o.stderr);
    }
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The demo case with `edits` (pairs of text to replace) written to `dir/name`.
fn demo_case(dir: &Path, name: &str, edits: &[(&str, &str)]) -> PathBuf {
    let init = dir.join(format!("init-{name}"));
    let o = calsim(&["init", s(&init)], dir);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    let mut text = std::fs::read_to_string(init.join("case.toml")).unwrap();
    for (from, to) in edits {
        assert!(text.contains(from), "the demo case has no {from:?}");
        text = text.replace(from, to);
    }
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn a_case_file_that_is_a_device_a_fifo_or_huge_is_refused() {
    let t = tempfile::tempdir().unwrap();
    let zero = t.path().join("zero.toml");
    std::os::unix::fs::symlink("/dev/zero", &zero).unwrap();
    let fifo = t.path().join("fifo.toml");
    let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
    // SAFETY: mkfifo reads the NUL-terminated path only.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o644) }, 0);
    for path in [&zero, &fifo] {
        let o = calsim_within(
            &["prepare", s(path), "-o", s(&t.path().join("run"))],
            t.path(),
            Duration::from_secs(20),
        );
        assert_bad_input(&o, &[s(path), "is not a regular file"]);
    }
    let big = t.path().join("big.toml");
    std::fs::write(&big, "# padding\n".repeat(200_000)).unwrap();
    let o = calsim(
        &["prepare", s(&big), "-o", s(&t.path().join("run"))],
        t.path(),
    );
    assert_bad_input(&o, &["big.toml", "larger than 1024 KiB"]);
    assert!(!t.path().join("run").exists());
}

#[test]
fn an_image_whose_header_claims_more_than_the_file_holds_is_refused() {
    let t = tempfile::tempdir().unwrap();
    let npy = t.path().join("huge.npy");
    let mut header =
        "{'descr': '|u1', 'fortran_order': False, 'shape': (100000, 100000, 100000), }".to_string();
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
    bytes.extend((header.len() as u16).to_le_bytes());
    bytes.extend(header.as_bytes());
    bytes.extend([1u8; 4096]);
    std::fs::write(&npy, bytes).unwrap();
    let o = calsim(&["transport", s(&npy), "--voxel-size", "1e-6"], t.path());
    assert_bad_input(
        &o,
        &[
            "huge.npy",
            "shape [100000, 100000, 100000]",
            "holds 4096 bytes",
        ],
    );

    let raw = t.path().join("small.raw");
    std::fs::write(&raw, [0u8; 4096]).unwrap();
    let o = calsim(
        &[
            "transport",
            s(&raw),
            "--voxel-size",
            "1e-6",
            "--shape",
            "1000000000,1000000000,1000000000",
            "--dtype",
            "u8",
        ],
        t.path(),
    );
    assert_bad_input(&o, &["small.raw", "file has 4096 bytes", "more than 2^64"]);
}

#[test]
fn transport_jobs_beyond_the_cap_are_refused() {
    let t = tempfile::tempdir().unwrap();
    let o = calsim(
        &["transport", "x.npy", "--voxel-size", "1e-6", "-j", "100000"],
        t.path(),
    );
    assert_bad_input(&o, &["--jobs", "more than 1024"]);
}

/// A voxel size whose grid cannot fit this machine: prepare warns (the run may go to a
/// bigger machine), run refuses before the DEM with the size that would fit, and nothing
/// but the prepared directory exists afterwards.
#[test]
fn a_grid_beyond_this_machine_is_refused_before_the_first_stage() {
    let t = tempfile::tempdir().unwrap();
    let case = demo_case(
        t.path(),
        "fine.toml",
        &[("voxel_size_um = 0.625", "voxel_size_um = 0.01")],
    );
    let run = t.path().join("run");
    let o = calsim(&["prepare", s(&case), "-o", s(&run)], t.path());
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    assert!(
        o.stderr.contains("warning:") && o.stderr.contains("GiB"),
        "{}",
        o.stderr
    );
    let o = calsim(&["run", s(&run), "-q"], t.path());
    assert_bad_input(
        &o,
        &[
            "case.resolved.toml",
            "pore.voxel_size_um = 0.01",
            "more than this machine's",
            "use voxel_size_um ≥",
            "calsim prepare --force",
        ],
    );
    assert!(
        !run.join("dem/manifest.json").exists() && !run.join("dem/failure.json").exists(),
        "the DEM ran before the refusal"
    );
}

/// A million particles in the demo box: prepare warns about the bed height (a column) and
/// the DEM's steps and time.
#[test]
fn a_huge_count_warns_about_the_bed_height_and_the_dem_time() {
    let t = tempfile::tempdir().unwrap();
    let case = demo_case(t.path(), "many.toml", &[("count = 90", "count = 1000000")]);
    let o = calsim(
        &["prepare", s(&case), "-o", s(&t.path().join("run"))],
        t.path(),
    );
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    for needle in [
        "particles.count = 1000000: the settled bed would be about",
        "a column, not a bed",
        "the native DEM would take about",
        "steps of",
    ] {
        assert!(
            o.stderr.contains(needle),
            "{needle:?} missing: {}",
            o.stderr
        );
    }
    let _ = o.stdout;
}

/// A small demo (10 spheres) prepared in `dir/name`: its DEM takes a few seconds.
fn tiny_run(dir: &Path, name: &str) -> PathBuf {
    let case = demo_case(
        dir,
        &format!("{name}.toml"),
        &[("count = 90", "count = 10")],
    );
    let run = dir.join(name);
    let o = calsim(&["prepare", s(&case), "-o", s(&run)], dir);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    run
}

/// [`tiny_run`] run through its pore stage.
fn tiny_run_through_pore(dir: &Path, name: &str) -> PathBuf {
    let run = tiny_run(dir, name);
    let o = calsim(&["run", s(&run), "-q", "--stop-after", "pore"], dir);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    run
}

/// `calsim status RUN --json`, parsed (exit 0 required).
fn status_json(run: &Path, cwd: &Path) -> serde_json::Value {
    let o = calsim(&["status", s(run), "--json"], cwd);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    serde_json::from_str(&o.stdout).unwrap()
}

fn spawn_calsim(args: &[&str], cwd: &Path) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_calsim"))
        .current_dir(cwd)
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Wait for `child` at most `limit`; kill it and fail when it does not end.
fn wait_within(mut child: std::process::Child, limit: Duration, what: &str) -> Outcome {
    let start = Instant::now();
    let status = loop {
        if let Some(st) = child.try_wait().unwrap() {
            break st;
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{what}: calsim did not end within {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let mut stdout = String::new();
    let mut stderr = String::new();
    let _ = child.stdout.take().unwrap().read_to_string(&mut stdout);
    let _ = child.stderr.take().unwrap().read_to_string(&mut stderr);
    use std::os::unix::process::ExitStatusExt;
    Outcome {
        code: status.code().or(status.signal().map(|sig| 128 + sig)),
        stdout,
        stderr,
    }
}

/// Two `run`s started at the same instant on one directory: one takes the lock and runs
/// the DEM, the other is refused (exit 2, naming the holder) or, started after the first
/// finished, finds the DEM current. The DEM never runs twice.
#[test]
fn simultaneous_runs_never_both_run_the_dem() {
    let t = tempfile::tempdir().unwrap();
    for trial in 0..3 {
        let run = tiny_run(t.path(), &format!("twin-{trial}"));
        let args = ["run", s(&run), "--stop-after", "dem", "-q"];
        let a = spawn_calsim(&args, t.path());
        let b = spawn_calsim(&args, t.path());
        let outs = [
            wait_within(a, Duration::from_secs(120), "first run"),
            wait_within(b, Duration::from_secs(120), "second run"),
        ];
        let dem_runs = outs
            .iter()
            .filter(|o| o.code == Some(0) && o.stdout.contains("dem 1 run"))
            .count();
        for o in &outs {
            assert!(
                o.code == Some(0) || o.stderr.contains("is in use by another calsim (pid"),
                "trial {trial}: {:?} {}",
                o.code,
                o.stderr
            );
        }
        assert_eq!(
            dem_runs, 1,
            "trial {trial}: {} / {}",
            outs[0].stdout, outs[1].stdout
        );
        assert!(
            !run.join(".calsim.lock").exists(),
            "the lock was left behind"
        );
    }
}

/// `prepare --force` with a changed case does not replace the case under a running run.
#[test]
fn prepare_force_refuses_while_a_run_holds_the_lock() {
    let t = tempfile::tempdir().unwrap();
    let run = tiny_run(t.path(), "held");
    // A live process of this host stands in for the running calsim.
    let mut holder = Command::new("sleep").arg("30").spawn().unwrap();
    let host = std::fs::read_to_string("/proc/sys/kernel/hostname").unwrap();
    std::fs::write(
        run.join(".calsim.lock"),
        format!("{} {}\n", holder.id(), host.trim()),
    )
    .unwrap();
    let before = std::fs::read_to_string(run.join("case.resolved.toml")).unwrap();
    let changed = demo_case(
        t.path(),
        "changed.toml",
        &[("count = 90", "count = 10"), ("seed = 1", "seed = 2")],
    );
    let o = calsim(
        &["prepare", s(&changed), "-o", s(&run), "--force"],
        t.path(),
    );
    let _ = holder.kill();
    let _ = holder.wait();
    assert_bad_input(
        &o,
        &[
            "is in use by another calsim",
            &format!("pid {}", holder.id()),
        ],
    );
    let after = std::fs::read_to_string(run.join("case.resolved.toml")).unwrap();
    assert_eq!(
        before, after,
        "prepare --force replaced the case under the run"
    );
}

/// Ctrl-C during native work ends calsim at once; every finished item is kept, and the next
/// `run` resumes (the DEM is current).
#[test]
fn ctrl_c_during_a_native_run_stops_it_and_keeps_finished_items() {
    let t = tempfile::tempdir().unwrap();
    let run = tiny_run(t.path(), "sigint");
    let child = spawn_calsim(&["run", s(&run), "-q"], t.path());
    let pid = child.id() as i32;
    let manifest = run.join("dem/manifest.json");
    let start = Instant::now();
    while !manifest.is_file() && start.elapsed() < Duration::from_secs(120) {
        std::thread::sleep(Duration::from_millis(20));
    }
    assert!(manifest.is_file(), "the DEM did not finish");
    // SAFETY: signals the child this test started.
    unsafe {
        libc::kill(pid, libc::SIGINT);
    }
    let o = wait_within(child, Duration::from_secs(10), "after SIGINT");
    // Either killed by the signal (native work) or stopped between items (exit 1).
    assert!(
        o.code == Some(128 + libc::SIGINT)
            || (o.code == Some(1) && o.stderr.contains("interrupted")),
        "{:?} {}",
        o.code,
        o.stderr
    );
    let o = calsim(&["run", s(&run), "-q", "--stop-after", "dem"], t.path());
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    assert!(o.stdout.contains("0 run, 1 current"), "{}", o.stdout);
}

/// Processes whose working directory lies under `dir` (a solver calsim started there).
fn processes_under(dir: &Path) -> Vec<i32> {
    let mut out = Vec::new();
    for e in std::fs::read_dir("/proc").unwrap().flatten() {
        let Ok(pid) = e.file_name().to_string_lossy().parse::<i32>() else {
            continue;
        };
        if let Ok(cwd) = std::fs::read_link(e.path().join("cwd")) {
            if cwd.starts_with(dir) {
                out.push(pid);
            }
        }
    }
    out
}

/// SIGINT and SIGTERM during an external solver (LIGGGHTS) stop the solver's process group
/// and the whole run (exit 1, "interrupted"), leaving no solver behind; a later signal is
/// not swallowed.
#[test]
fn a_signal_during_an_external_solver_stops_it_and_the_run() {
    let test = "a_signal_during_an_external_solver_stops_it_and_the_run";
    if calsim::engine::tools::require_or_skip("liggghts", test).is_none() {
        return;
    }
    let t = tempfile::tempdir().unwrap();
    for (name, sig) in [("int", libc::SIGINT), ("term", libc::SIGTERM)] {
        let run = tiny_run(t.path(), name);
        let child = spawn_calsim(&["run", s(&run), "-q", "--dem", "liggghts"], t.path());
        let pid = child.id() as i32;
        let start = Instant::now();
        while processes_under(&run).is_empty() && start.elapsed() < Duration::from_secs(60) {
            std::thread::sleep(Duration::from_millis(20));
        }
        assert!(!processes_under(&run).is_empty(), "LIGGGHTS did not start");
        // SAFETY: signals the child this test started.
        unsafe {
            libc::kill(pid, sig);
        }
        let o = wait_within(child, Duration::from_secs(20), name);
        assert_eq!(o.code, Some(1), "{name}: {}", o.stderr);
        assert!(o.stderr.contains("interrupted"), "{name}: {}", o.stderr);
        std::thread::sleep(Duration::from_millis(200));
        assert!(
            processes_under(&run).is_empty(),
            "{name}: a solver outlived calsim: {:?}",
            processes_under(&run)
        );
        assert!(
            !run.join("pore").exists(),
            "{name}: the run went on to the pore stage"
        );
    }
}

/// An 8³ .npy image (u8, 1 = solid) with a solid slab across z at k = 0 and open pores
/// above: it percolates along x and y.
fn small_npy(dir: &Path) -> PathBuf {
    let mut header = "{'descr': '|u1', 'fortran_order': False, 'shape': (8, 8, 8), }".to_string();
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
    bytes.extend((header.len() as u16).to_le_bytes());
    bytes.extend(header.as_bytes());
    // C order, index (i, j, k) at (i * 8 + j) * 8 + k.
    for i in 0..8 {
        for j in 0..8 {
            for k in 0..8 {
                bytes.push(u8::from(k < 2 || (i == 3 && j == 3)));
            }
        }
    }
    let path = dir.join("small.npy");
    std::fs::write(&path, bytes).unwrap();
    path
}

/// A voxel size, viscosity or density whose SI scaling would over- or underflow is refused
/// before the image is read (exit 2, naming the option and its range); physical values on the
/// same image give a finite, positive permeability.
#[test]
fn transport_refuses_scales_whose_results_would_not_be_finite() {
    let t = tempfile::tempdir().unwrap();
    let npy = small_npy(t.path());
    for (option, value, range) in [
        ("--voxel-size", "1e300", "[1e-10, 1] m"),
        ("--voxel-size", "1e-300", "[1e-10, 1] m"),
        ("--density", "1e300", "[0.001, 1e5] kg/m³"),
        ("--viscosity", "1e-300", "[1e-8, 1000] Pa·s"),
    ] {
        let mut args = vec!["transport", s(&npy), "--axes", "x", "--json"];
        if option != "--voxel-size" {
            args.extend(["--voxel-size", "1e-6"]);
        }
        args.extend([option, value]);
        let o = calsim(&args, t.path());
        assert_bad_input(&o, &[option, "is outside", range, "stay finite"]);
        assert!(o.stdout.is_empty(), "{option} {value}: {}", o.stdout);
    }
    let o = calsim(
        &[
            "transport",
            s(&npy),
            "--axes",
            "x",
            "--json",
            "--voxel-size",
            "1e-6",
        ],
        t.path(),
    );
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    let v: serde_json::Value = serde_json::from_str(&o.stdout).unwrap();
    let k = v["directions"]["x"]["permeability_m2"].as_f64();
    assert!(k.is_some_and(|k| k.is_finite() && k > 0.0), "{}", o.stdout);
}

/// Output paths of the wrong kind, or under a file, are refused before any work (exit 2,
/// naming the path and the fix): nothing is solved, unpacked or written first.
#[test]
fn output_paths_of_the_wrong_kind_are_refused_before_any_work() {
    let t = tempfile::tempdir().unwrap();
    let npy = small_npy(t.path());
    let file = t.path().join("a-file");
    std::fs::write(&file, "x").unwrap();
    let under_file = file.join("sub");
    let run = tiny_run(t.path(), "out");
    let cases: Vec<(Vec<&str>, Vec<&str>)> = vec![
        (
            vec![
                "transport",
                s(&npy),
                "--voxel-size",
                "1e-6",
                "--vtk",
                s(&file),
            ],
            vec!["--vtk", "exists and is not a directory"],
        ),
        (
            vec![
                "transport",
                s(&npy),
                "--voxel-size",
                "1e-6",
                "--vtk",
                s(&under_file),
            ],
            vec!["--vtk", "a-file is not a directory"],
        ),
        (
            vec!["prepare", "out.toml", "-o", s(&under_file)],
            vec!["run directory", "a-file is not a directory"],
        ),
        (
            vec!["collect", s(&run), "-o", s(&file)],
            vec!["results directory", "exists and is not a directory"],
        ),
        (
            vec!["archive", s(&run), "-o", t.path().to_str().unwrap()],
            vec!["archive", "is a directory; give a file name"],
        ),
        (
            vec!["archive", s(&run), "-o", s(&under_file)],
            vec!["archive", "a-file is not a directory"],
        ),
        (
            vec!["reproduce", "missing.tar.zst", "-o", s(&file)],
            vec!["reproduce directory", "exists and is not a directory"],
        ),
        (
            vec!["demo", "-o", s(&file)],
            vec!["demo directory", "exists and is not a directory"],
        ),
    ];
    for (args, needles) in &cases {
        let o = calsim(args, t.path());
        assert_bad_input(&o, needles);
        assert!(o.stdout.is_empty(), "{args:?} did work first: {}", o.stdout);
    }
    assert!(!run.join("results").exists(), "collect wrote results");

    // A directory this user cannot write in (the superuser writes anywhere: not checked).
    // SAFETY: geteuid has no preconditions.
    if unsafe { libc::geteuid() } == 0 {
        eprintln!("skipping the unwritable-directory check: running as root");
        return;
    }
    use std::os::unix::fs::PermissionsExt;
    let locked = t.path().join("locked");
    std::fs::create_dir(&locked).unwrap();
    std::fs::set_permissions(&locked, std::fs::Permissions::from_mode(0o555)).unwrap();
    let o = calsim(
        &["collect", s(&run), "-o", s(&locked.join("results"))],
        t.path(),
    );
    std::fs::set_permissions(&locked, std::fs::Permissions::from_mode(0o755)).unwrap();
    assert_bad_input(
        &o,
        &[
            "results directory",
            "cannot write in",
            "choose a writable directory",
        ],
    );
}

/// `prepare --force` with a changed seed on a finished run: `status` calls the old items
/// stale (with the changed input), `collect` shows none of their numbers and says why, and
/// after `run` both agree with it again (status and run compute the same inputs).
#[test]
fn status_and_collect_call_results_of_other_inputs_stale() {
    let t = tempfile::tempdir().unwrap();
    let run = tiny_run_through_pore(t.path(), "stale");
    let state = |stage: &str| -> Vec<String> {
        status_json(&run, t.path())
            .as_array()
            .unwrap()
            .iter()
            .filter(|i| i["stage"] == stage)
            .map(|i| i["state"].as_str().unwrap().to_string())
            .collect()
    };
    // The porosity column of collect's row at 0 % ("–" when not shown), and its output.
    let porosity_at_0 = || {
        let o = calsim(&["collect", s(&run)], t.path());
        assert_eq!(o.code, Some(0), "{}", o.stderr);
        let cell = o
            .stdout
            .lines()
            .find(|l| l.trim_start().starts_with("0 "))
            .and_then(|l| l.split_whitespace().nth(1))
            .unwrap_or_default()
            .to_string();
        (cell, o.stdout)
    };
    assert_eq!(state("dem"), ["done"]);
    assert!(state("pore").iter().all(|s| s == "done"));
    let (cell, out) = porosity_at_0();
    assert!(cell.parse::<f64>().is_ok_and(|p| p > 0.0), "{out}");

    let changed = demo_case(
        t.path(),
        "reseeded.toml",
        &[("count = 90", "count = 10"), ("seed = 1", "seed = 2")],
    );
    let o = calsim(
        &["prepare", s(&changed), "-o", s(&run), "--force"],
        t.path(),
    );
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    assert_eq!(state("dem"), ["stale"]);
    assert!(
        state("pore").iter().all(|s| s == "stale"),
        "{:?}",
        state("pore")
    );
    let o = calsim(&["status", s(&run)], t.path());
    assert!(
        o.stdout
            .contains("its inputs changed since it ran (case.dem)"),
        "{}",
        o.stdout
    );
    let (cell, out) = porosity_at_0();
    assert_eq!(cell, "–", "collect still shows the old porosity: {out}");
    assert!(out.contains("dem: stale"), "{out}");

    let o = calsim(&["run", s(&run), "-q", "--stop-after", "pore"], t.path());
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    assert_eq!(state("dem"), ["done"]);
    assert!(
        state("pore").iter().all(|s| s == "done"),
        "{:?}",
        state("pore")
    );
}

/// Damaged outputs under an intact manifest: a truncated pore image and a deleted pore
/// summary make their items stale in `status` (naming the file), `collect` shows none of
/// their numbers, and `run` redoes exactly those items, to the same bytes.
#[test]
fn damaged_outputs_of_finished_items_are_stale_and_run_redoes_them() {
    let t = tempfile::tempdir().unwrap();
    let run = tiny_run_through_pore(t.path(), "damaged");
    let solid = run.join("pore/0/solid.npy");
    let original = std::fs::read(&solid).unwrap();
    std::fs::write(&solid, &original[..original.len() / 2]).unwrap();
    std::fs::remove_file(run.join("pore/10/pore.json")).unwrap();

    let v = status_json(&run, t.path());
    let item = |stage: &str, item: &str| {
        v.as_array()
            .unwrap()
            .iter()
            .find(|i| i["stage"] == stage && i["item"] == item)
            .unwrap_or_else(|| panic!("no {stage} {item} in {v}"))
            .clone()
    };
    assert_eq!(item("dem", "")["state"], "done", "{v}");
    for (degree, why) in [
        ("0", "its output solid.npy changed after it was written"),
        ("10", "its output pore.json is missing"),
    ] {
        let pore = item("pore", degree);
        assert_eq!(pore["state"], "stale", "{v}");
        assert!(pore["detail"].as_str().unwrap().contains(why), "{pore}");
    }
    assert_eq!(item("pore", "20")["state"], "done", "{v}");

    let o = calsim(&["collect", s(&run)], t.path());
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    assert!(o.stdout.contains("pore 0: stale"), "{}", o.stdout);

    let o = calsim(&["run", s(&run), "-q", "--stop-after", "pore"], t.path());
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    assert_eq!(std::fs::read(&solid).unwrap(), original);
    assert!(run.join("pore/10/pore.json").is_file());
    let v = status_json(&run, t.path());
    let states: Vec<&str> = v
        .as_array()
        .unwrap()
        .iter()
        .filter(|i| i["stage"] == "dem" || i["stage"] == "pore")
        .map(|i| i["state"].as_str().unwrap())
        .collect();
    assert!(states.iter().all(|s| *s == "done"), "{v}");
}

/// `calsim verify` on an archive with members added after it was written — a symbolic
/// link out of the tree, a hard link, a FIFO, a file not in the hash list — names each and
/// exits 3; a directory member is fine; the untouched archive verifies.
#[test]
fn verify_rejects_members_that_are_not_listed_files() {
    let t = tempfile::tempdir().unwrap();
    let run = tiny_run(t.path(), "arch");
    let good = t.path().join("good.tar.zst");
    let o = calsim(&["archive", s(&run), "-o", s(&good)], t.path());
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    let o = calsim(&["verify", s(&good)], t.path());
    assert_eq!(o.code, Some(0), "{} {}", o.stdout, o.stderr);

    // Copy every member, then add the foreign ones.
    let bad = t.path().join("bad.tar.zst");
    let dec = zstd::stream::read::Decoder::new(std::fs::File::open(&good).unwrap()).unwrap();
    let mut src = tar::Archive::new(dec);
    let enc = zstd::stream::write::Encoder::new(std::fs::File::create(&bad).unwrap(), 3).unwrap();
    let mut b = tar::Builder::new(enc);
    for e in src.entries().unwrap() {
        let mut e = e.unwrap();
        let mut h = e.header().clone();
        let p = e.path().unwrap().into_owned();
        let mut data = Vec::new();
        e.read_to_end(&mut data).unwrap();
        b.append_data(&mut h, p, &data[..]).unwrap();
    }
    let mut add = |kind: tar::EntryType, path: &str, link: Option<&str>, data: &[u8]| {
        let mut h = tar::Header::new_gnu();
        h.set_entry_type(kind);
        h.set_size(data.len() as u64);
        h.set_mode(0o644);
        if let Some(l) = link {
            h.set_link_name(l).unwrap();
        }
        b.append_data(&mut h, path, data).unwrap();
    };
    add(tar::EntryType::Directory, "extra-dir/", None, b"");
    add(
        tar::EntryType::Symlink,
        "dem/passwd",
        Some("../../../etc/passwd"),
        b"",
    );
    add(
        tar::EntryType::Link,
        "dem/hard",
        Some("case.resolved.toml"),
        b"",
    );
    add(tar::EntryType::Fifo, "dem/pipe", None, b"");
    add(
        tar::EntryType::Regular,
        "dem/extra.txt",
        None,
        b"not listed",
    );
    b.into_inner().unwrap().finish().unwrap();

    let o = calsim(&["verify", s(&bad)], t.path());
    assert_eq!(o.code, Some(3), "{} {}", o.stdout, o.stderr);
    let all = format!("{}{}", o.stdout, o.stderr);
    for needle in [
        "dem/passwd: a symbolic link to ../../../etc/passwd, not a regular file or directory",
        "dem/hard: a hard link to case.resolved.toml",
        "dem/pipe: a FIFO",
        "dem/extra.txt: not listed in hashes.json",
    ] {
        assert!(all.contains(needle), "{needle:?} missing: {all}");
    }
    assert!(
        !all.contains("extra-dir"),
        "a directory member is not a problem: {all}"
    );
    // reproduce verifies first: nothing is unpacked.
    let out = t.path().join("repro");
    let o = calsim(&["reproduce", s(&bad), "-o", s(&out)], t.path());
    assert_eq!(o.code, Some(3), "{}", o.stderr);
    assert!(!out.join("archived/dem/passwd").exists());
}

/// OpenFOAM cannot take a case path with a space: `run --flow openfoam` on a run directory
/// whose path holds one, and `transport --flow openfoam --workdir` with one, are refused
/// with the reason before any stage (no OpenFOAM needed to check it); without OpenFOAM
/// the same run directory runs.
#[test]
fn openfoam_refuses_a_path_with_a_space_before_any_work() {
    let t = tempfile::tempdir().unwrap();
    let spaced = t.path().join("with space");
    std::fs::create_dir(&spaced).unwrap();
    let run = tiny_run(&spaced, "run");
    let o = calsim(&["run", s(&run), "-q", "--flow", "openfoam"], t.path());
    assert_bad_input(
        &o,
        &[
            "with space",
            "the run directory's path holds a space",
            "move or link the run directory to a path without spaces",
        ],
    );
    assert!(
        !run.join("dem/manifest.json").exists(),
        "the DEM ran before the refusal"
    );
    let npy = small_npy(t.path());
    let o = calsim(
        &[
            "transport",
            s(&npy),
            "--voxel-size",
            "1e-6",
            "--flow",
            "openfoam",
            "--workdir",
            s(&spaced.join("of")),
        ],
        t.path(),
    );
    assert_bad_input(
        &o,
        &["holds a space", "give --workdir a path without spaces"],
    );
    assert!(!spaced.join("of").exists(), "the OpenFOAM case was written");
    let o = calsim(&["run", s(&run), "-q", "--stop-after", "dem"], t.path());
    assert_eq!(o.code, Some(0), "{}", o.stderr);
}

/// An archive of a run stopped after the DEM reproduces as far as it got: the DEM is
/// re-run and compared (exit 0), no pore or flow stage runs.
#[test]
fn reproduce_compares_only_the_stages_the_archive_finished() {
    let t = tempfile::tempdir().unwrap();
    let run = tiny_run(t.path(), "demonly");
    let o = calsim(&["run", s(&run), "-q", "--stop-after", "dem"], t.path());
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    let archive = t.path().join("demonly.tar.zst");
    let o = calsim(&["archive", s(&run), "-o", s(&archive)], t.path());
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    let out = t.path().join("repro");
    let o = calsim(&["reproduce", s(&archive), "-o", s(&out)], t.path());
    assert_eq!(o.code, Some(0), "{} {}", o.stdout, o.stderr);
    assert!(o.stdout.contains("values reproduced"), "{}", o.stdout);
    assert!(o.stdout.contains("packing"), "{}", o.stdout);
    assert!(
        !out.join("rerun/pore").exists(),
        "the re-run went past the DEM"
    );
}

/// A pore image that is all solid (a fully compacted bed) does not stop `collect`: the
/// results, the summary and the image's VTK file are written (exit 0).
#[test]
fn collect_goes_on_past_an_all_solid_pore_image() {
    let t = tempfile::tempdir().unwrap();
    let run = tiny_run_through_pore(t.path(), "solid");
    let mut header = "{'descr': '|u1', 'fortran_order': False, 'shape': (4, 4, 4), }".to_string();
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
    bytes.extend((header.len() as u16).to_le_bytes());
    bytes.extend(header.as_bytes());
    bytes.extend([1u8; 64]);
    common::rewrite_output(&run.join("pore/0"), "solid.npy", &bytes);
    let o = calsim(&["collect", s(&run)], t.path());
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    assert!(run.join("results/summary.md").is_file());
    assert!(run.join("results/vtk/pore-0.vti").is_file());
}
