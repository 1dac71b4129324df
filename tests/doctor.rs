//! `calsim doctor` names every external tool with its path and the version the tool
//! itself reports; a tool that is missing is named with the install hint (and, with
//! `CALSIM_REQUIRE_EXTERNAL=1`, fails the test, as every external-tool test does).

mod common;
use common::*;

#[test]
fn doctor_prints_the_version_of_every_tool_it_finds() {
    let tmp = tempfile::tempdir().unwrap();
    let out = calsim(&["doctor"], tmp.path());
    let t = text(&out);
    assert!(out.status.success(), "{t}");
    let expect = [
        ("liggghts", "LIGGGHTS-PUBLIC "),
        ("openfoam (WM_PROJECT_DIR)", "v"),
        ("pybamm python", "PyBaMM "),
        ("mpirun", "(Open MPI) "),
    ];
    let required = calsim::engine::tools::external_required();
    for (name, version) in expect {
        let line = t
            .lines()
            .find(|l| l.starts_with(name))
            .unwrap_or_else(|| panic!("no line for {name}:\n{t}"));
        if line.contains(" missing ") {
            assert!(!required, "{name} is missing: {line}");
            println!("skipped {name}: not installed ({line})");
            continue;
        }
        let found = line[name.len()..].trim_start();
        let found = found.strip_prefix("found").unwrap_or("").trim_start();
        assert!(found.starts_with(version), "{name}: {line}");
        assert!(!found.contains("version unknown"), "{line}");
    }
}
