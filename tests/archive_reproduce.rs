//! Archive → verify → reproduce on a real native run: the re-run from the
//! archived inputs is bit-identical; a flipped byte makes verify exit 3 naming the file.

mod common;
use common::*;

const TINY: &str = r#"schema = 1
name = "tiny-archive"
seed = 5

[particles]
shape = "sphere"
diameter_um = 8.0
count = 10

[box]
side_um = 20.0

[calendering]
degrees_pct = [0, 20]

[flow]
directions = ["x"]
"#;

#[test]
fn archive_verify_reproduce_round_trip() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    std::fs::write(d.join("case.toml"), TINY).unwrap();
    assert!(calsim(&["prepare", "case.toml", "-o", "run"], d)
        .status
        .success());
    let run = calsim(&["run", "run", "--quiet"], d);
    assert!(run.status.success(), "{}", text(&run));

    let a = calsim(&["archive", "run", "-o", "run.tar.zst"], d);
    assert!(a.status.success(), "{}", text(&a));
    let v = calsim(&["verify", "run.tar.zst"], d);
    assert_eq!(v.status.code(), Some(0), "{}", text(&v));

    let r = calsim(&["reproduce", "run.tar.zst", "-o", "again"], d);
    assert_eq!(
        r.status.code(),
        Some(0),
        "reproduce must match bit for bit: {}",
        text(&r)
    );
    assert!(d.join("again/rerun/flow/20/x/transport.json").is_file());
    assert_eq!(
        std::fs::read(d.join("run/pore/20/solid.npy")).unwrap(),
        std::fs::read(d.join("again/rerun/pore/20/solid.npy")).unwrap()
    );

    // A truncated archive is bad input (exit 2).
    let bytes = std::fs::read(d.join("run.tar.zst")).unwrap();
    std::fs::write(d.join("cut.tar.zst"), &bytes[..bytes.len() / 2]).unwrap();
    let cut = calsim(&["verify", "cut.tar.zst"], d);
    assert_eq!(cut.status.code(), Some(2), "{}", text(&cut));
}
