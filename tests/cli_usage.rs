//! Bad command-line usage through the binary: each mistake exits 2 (DESIGN.md's exit codes)
//! with a message that names the path or option and what to do, and writes nothing.

use std::path::Path;
use std::process::Output;

mod common;

/// `calsim ARGS` (the paths are absolute, so the working directory does not matter).
fn calsim(args: &[&str]) -> Output {
    common::calsim(args, Path::new("."))
}

/// Exit code 2 and a stderr containing every one of `needles`.
fn assert_usage_error(out: &Output, needles: &[&str]) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "stderr: {stderr}");
    for n in needles {
        assert!(stderr.contains(n), "{n:?} missing from: {stderr}");
    }
    assert!(!stderr.contains("panicked"), "{stderr}");
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn missing_inputs_are_usage_errors_naming_the_path() {
    let t = tempfile::tempdir().unwrap();
    let image = t.path().join("no-such-image.npy");
    let out = calsim(&["transport", s(&image), "--voxel-size", "1e-6"]);
    assert_usage_error(&out, &["no-such-image.npy", "does not exist"]);

    let archive = t.path().join("no-such-case.tar.zst");
    for cmd in ["verify", "reproduce"] {
        let out = calsim(&[cmd, s(&archive)]);
        assert_usage_error(&out, &["no-such-case.tar.zst", "does not exist"]);
    }
    let out = calsim(&["verify", s(t.path())]);
    assert_usage_error(&out, &["is a directory"]);
}

#[test]
fn init_onto_a_file_and_raw_options_on_an_npy_are_refused() {
    let t = tempfile::tempdir().unwrap();
    let file = t.path().join("notes.txt");
    std::fs::write(&file, "keep me").unwrap();
    let out = calsim(&["init", s(&file)]);
    assert_usage_error(&out, &["notes.txt", "is a file, not a directory"]);
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "keep me");

    // --shape / --dtype only describe headerless .raw files; on an .npy they would be ignored.
    let image = t.path().join("image.npy");
    let out = calsim(&[
        "transport",
        s(&image),
        "--voxel-size",
        "1e-6",
        "--shape",
        "4,4,4",
    ]);
    assert_usage_error(&out, &["--shape and --dtype describe a .raw file"]);
}

#[test]
fn collect_in_a_directory_that_is_no_run_refuses_and_writes_nothing() {
    let t = tempfile::tempdir().unwrap();
    let out = calsim(&["collect", s(t.path())]);
    assert_usage_error(&out, &["is not a run directory", "calsim prepare"]);
    assert!(!t.path().join("results").exists());
}

#[test]
fn every_command_on_a_run_says_the_same_when_the_directory_is_no_run() {
    let t = tempfile::tempdir().unwrap();
    let archive = t.path().join("a.tar.zst");
    let commands: [&[&str]; 4] = [
        &["run", s(t.path())],
        &["status", s(t.path())],
        &["crossval", s(t.path())],
        &["archive", s(t.path()), "-o", s(&archive)],
    ];
    for args in commands {
        let out = calsim(args);
        assert_usage_error(
            &out,
            &["is not a run directory", "calsim prepare CASE.toml -o"],
        );
    }
    // Nothing was written: no archive, no stage directory, no lock left behind.
    let left: Vec<_> = std::fs::read_dir(t.path()).unwrap().collect();
    assert!(left.is_empty(), "{left:?}");
    // A path that does not exist gets the same message, saying so.
    let missing = t.path().join("no-such-run");
    let out = calsim(&["collect", s(&missing)]);
    assert_usage_error(
        &out,
        &[
            "no-such-run is not a run directory (does not exist)",
            "calsim prepare",
        ],
    );
    assert!(!missing.exists());
}

#[test]
fn zero_jobs_is_refused_with_the_fix() {
    let t = tempfile::tempdir().unwrap();
    let out = calsim(&["run", s(t.path()), "--jobs", "0"]);
    assert_usage_error(&out, &["--jobs", "must be at least 1"]);
    let image = t.path().join("image.npy");
    let out = calsim(&["transport", s(&image), "--voxel-size", "1e-6", "-j", "0"]);
    assert_usage_error(&out, &["--jobs", "must be at least 1"]);
}

#[test]
fn an_image_over_max_memory_is_refused_with_the_estimate() {
    let t = tempfile::tempdir().unwrap();
    let image = t.path().join("image.npy");
    let mut grid = calsim::model::VoxelGrid {
        shape: [16, 16, 16],
        voxel_size_m: 1e-6,
        origin_m: [0.0; 3],
        solid: vec![false; 16 * 16 * 16],
    };
    grid.solid[..2048].iter_mut().for_each(|v| *v = true);
    calsim::io::image::write_npy_mask(&grid, &image).unwrap();
    let out = calsim(&[
        "transport",
        s(&image),
        "--voxel-size",
        "1e-6",
        "--max-memory",
        "1M",
    ]);
    assert_usage_error(
        &out,
        &[
            s(&image),
            "16x16x16 image (porosity 0.500) needs about",
            "(estimate), more than --max-memory 1 MiB",
        ],
    );
    assert!(out.stdout.is_empty());
    let out = calsim(&[
        "transport",
        s(&image),
        "--voxel-size",
        "1e-6",
        "--max-memory",
        "lots",
    ]);
    assert_usage_error(&out, &["--max-memory", "is not a size"]);
}
