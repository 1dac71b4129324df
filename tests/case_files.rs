//! Every bad case file in tests/cases/bad/ makes `calsim prepare` exit 2 with
//! the error its first line names (`# error: <text>`), and no panic; every
//! good file in tests/cases/good/ prepares (exit 0).

use std::path::{Path, PathBuf};
use std::process::Command;

fn calsim() -> Command {
    Command::new(env!("CARGO_BIN_EXE_calsim"))
}

fn files(dir: &str) -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join(dir);
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    v.sort();
    v
}

#[test]
fn bad_case_files_fail_with_their_stated_error() {
    let bad = files("tests/cases/bad");
    assert!(bad.len() >= 20, "only {} bad case files", bad.len());
    let tmp = tempfile::tempdir().unwrap();
    let mut failures = Vec::new();
    for path in &bad {
        let text = std::fs::read_to_string(path).unwrap();
        let expected = text
            .lines()
            .next()
            .and_then(|l| l.strip_prefix("# error: "))
            .unwrap_or_else(|| panic!("{}: first line must be `# error: <text>`", path.display()))
            .trim()
            .to_string();
        // Run on a copy named bad.toml so messages are stable.
        let copy = tmp.path().join("bad.toml");
        std::fs::write(&copy, &text).unwrap();
        let out = calsim()
            .current_dir(tmp.path())
            .args(["prepare", "bad.toml", "-o"])
            .arg(tmp.path().join("run"))
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        let name = path.file_name().unwrap().to_string_lossy();
        if out.status.code() != Some(2) {
            failures.push(format!(
                "{name}: exit {:?}, stderr: {stderr}",
                out.status.code()
            ));
        } else if !stderr.contains(&expected) {
            failures.push(format!("{name}: expected {expected:?} in: {stderr}"));
        } else if stderr.contains("panicked") {
            failures.push(format!("{name}: panicked: {stderr}"));
        }
        assert!(
            !tmp.path().join("run").exists(),
            "{name}: a bad case must not create the run directory"
        );
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn good_case_files_prepare() {
    let good = files("tests/cases/good");
    assert!(!good.is_empty());
    for path in good {
        let tmp = tempfile::tempdir().unwrap();
        let out = calsim()
            .args(["prepare"])
            .arg(&path)
            .arg("-o")
            .arg(tmp.path().join("run"))
            .output()
            .unwrap();
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}: {}",
            path.display(),
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(tmp.path().join("run/case.resolved.toml").is_file());
        assert!(tmp.path().join("run/plan.json").is_file());
    }
}

/// `calsim prepare CASE -o RUN`, which must succeed; its stderr (the warnings).
fn prepare_ok(case: &Path, run: &Path) -> String {
    let out = calsim()
        .args(["prepare"])
        .arg(case)
        .arg("-o")
        .arg(run)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(0), "{}: {stderr}", case.display());
    stderr
}

/// A voxel size whose grid cannot fit in this machine's memory prepares (the case is valid)
/// but warns with the estimate and the voxel size that would fit; the demo's own does not.
#[test]
fn a_voxel_size_too_fine_for_the_memory_warns_at_prepare() {
    let tmp = tempfile::tempdir().unwrap();
    let out = calsim()
        .args(["init"])
        .arg(tmp.path().join("c"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let text = std::fs::read_to_string(tmp.path().join("c/case.toml")).unwrap();
    // The demo's default voxel: its 10 µm spheres over 16.
    assert!(text.contains("voxel_size_um = 0.625"), "{text}");
    for (voxel, warns) in [("0.01", true), ("0.625", false)] {
        let case = tmp.path().join(format!("voxel-{voxel}.toml"));
        std::fs::write(
            &case,
            text.replace("voxel_size_um = 0.625", &format!("voxel_size_um = {voxel}")),
        )
        .unwrap();
        let stderr = prepare_ok(&case, &tmp.path().join(format!("run-{voxel}")));
        let warned = stderr.contains("pore.voxel_size_um") && stderr.contains("GiB");
        assert_eq!(warned, warns, "voxel {voxel}: {stderr}");
        if warns {
            assert!(stderr.contains("use voxel_size_um ≥"), "{stderr}");
        }
    }
}

/// A size table whose volume fractions do not sum to 1 prepares (they are normalised) but
/// warns with the sum; the poly preset's own table (sum 1) does not.
#[test]
fn volume_fractions_not_summing_to_one_warn_at_prepare() {
    let preset = Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/poly-6-12um.toml");
    let text = std::fs::read_to_string(&preset).unwrap();
    let table = "[[6.0, 0.08], [7.0, 0.14], [8.0, 0.20], [9.0, 0.22], [10.0, 0.17], [11.0, 0.11], [12.0, 0.08]]";
    assert!(text.contains(table), "the preset's size table changed");
    let tmp = tempfile::tempdir().unwrap();
    for (name, sizes, warns) in [
        ("as-preset", table, false),
        ("typo", "[[6.0, 0.5], [12.0, 0.6]]", true),
    ] {
        let case = tmp.path().join(format!("{name}.toml"));
        std::fs::write(&case, text.replace(table, sizes)).unwrap();
        let stderr = prepare_ok(&case, &tmp.path().join(format!("run-{name}")));
        let warned = stderr.contains("particles.diameter_um") && stderr.contains("sum to 1.1");
        assert_eq!(warned, warns, "{name}: {stderr}");
    }
}
