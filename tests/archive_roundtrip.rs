//! Archive → verify → unpack → compare round trip on the committed small run
//! directory; a flipped byte, a missing file, a truncated archive, a foreign
//! file and another schema each give the documented error.

use calsim::report::archive::{self, ArchiveManifest, HASHES_FILE};
use calsim::report::crossval::Tolerances;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

mod common;
use common::{copy_dir, small_run};

/// A collected copy of the fixture.
fn run(tmp: &Path) -> PathBuf {
    let d = tmp.join("run");
    copy_dir(&small_run(), &d);
    calsim::report::collect(std::slice::from_ref(&d), None).unwrap();
    d
}

/// All entries of an archive as (path, bytes).
fn entries(archive: &Path) -> Vec<(String, Vec<u8>)> {
    let dec = zstd::stream::read::Decoder::new(std::fs::File::open(archive).unwrap()).unwrap();
    let mut tar = tar::Archive::new(dec);
    tar.entries()
        .unwrap()
        .map(|e| {
            let mut e = e.unwrap();
            let p = e.path().unwrap().to_string_lossy().into_owned();
            let mut b = Vec::new();
            e.read_to_end(&mut b).unwrap();
            (p, b)
        })
        .collect()
}

/// Write entries back as a .tar.zst (as a tampering user would).
fn repack(entries: &[(String, Vec<u8>)], out: &Path) {
    let enc = zstd::stream::write::Encoder::new(std::fs::File::create(out).unwrap(), 3).unwrap();
    let mut b = tar::Builder::new(enc);
    for (p, data) in entries {
        let mut h = tar::Header::new_gnu();
        h.set_size(data.len() as u64);
        h.set_mode(0o644);
        b.append_data(&mut h, p, &data[..]).unwrap();
    }
    let enc = b.into_inner().unwrap();
    enc.finish().unwrap().flush().unwrap();
}

#[test]
fn archive_verify_unpack_reproduce_round_trip() {
    let t = tempfile::tempdir().unwrap();
    let run = run(t.path());
    let out = t.path().join("case.tar.zst");
    let info = archive::create(&run, &out, false).unwrap();
    let m = &info.manifest;
    assert_eq!(m.case, "rundir-small");
    assert_eq!(m.case_schema, Some(1));
    assert_eq!(m.calsim_version, calsim::VERSION);
    assert!(!m.engines.is_empty() && m.engines.iter().all(|e| e.engine == "native"));
    // Fields left out without with_fields, and listed as omitted.
    assert_eq!(m.omitted, ["flow/0/x/field.json", "flow/10/x/field.json"]);
    assert!(m.files.iter().all(|f| !f.path.ends_with("field.json")));
    for must in [
        "case.resolved.toml",
        "dem/manifest.json",
        "dem/packing-20.json",
        "pore/0/solid.npy",
        "results/results.csv",
        "results/porosity.png",
        "logs/flow-30-y.log",
    ] {
        assert!(
            m.files.iter().any(|f| f.path == must),
            "{must} not archived"
        );
    }
    // Hashes are the files' blake3.
    let case = m
        .files
        .iter()
        .find(|f| f.path == "case.resolved.toml")
        .unwrap();
    let bytes = std::fs::read(run.join("case.resolved.toml")).unwrap();
    assert_eq!(case.blake3, blake3::hash(&bytes).to_hex().to_string());
    assert_eq!(case.size, bytes.len() as u64);
    assert!(info.bytes_out > 0 && info.bytes_out < info.bytes_in);

    // The b3sum list is in the archive, right after hashes.json.
    let e = entries(&out);
    assert_eq!(e[0].0, HASHES_FILE);
    assert_eq!(e[1].0, "MANIFEST.blake3");
    assert_eq!(String::from_utf8(e[1].1.clone()).unwrap(), m.b3sums());

    let report = archive::verify(&out).unwrap();
    assert_eq!(report.files_ok, m.files.len());

    // The same run dir gives the same archive bytes.
    let out2 = t.path().join("again.tar.zst");
    archive::create(&run, &out2, false).unwrap();
    assert_eq!(std::fs::read(&out).unwrap(), std::fs::read(&out2).unwrap());

    // Unpack and compare: everything here is native → bit-identical.
    let dir = t.path().join("unpacked");
    archive::unpack(&out, &dir).unwrap();
    let rep = archive::compare_results(&run, &dir, &Tolerances::default()).unwrap();
    assert!(rep.pass(), "{rep}");
    assert!(rep
        .items
        .iter()
        .any(|i| i.what == "packing" && i.rule == "bit-identical"));
    assert!(rep.check().is_ok());
    // A non-empty target is refused.
    assert_eq!(archive::unpack(&out, &dir).unwrap_err().exit_code(), 2);

    // with_fields stores the fields.
    let full = t.path().join("full.tar.zst");
    let info = archive::create(&run, &full, true).unwrap();
    assert!(info.manifest.omitted.is_empty());
    assert!(info
        .manifest
        .files
        .iter()
        .any(|f| f.path == "flow/0/x/field.json"));
    archive::verify(&full).unwrap();
}

#[test]
fn a_changed_native_value_fails_reproduce() {
    let t = tempfile::tempdir().unwrap();
    let run = run(t.path());
    let other = t.path().join("rerun");
    copy_dir(&run, &other);
    let p = other.join("flow/20/z/transport.json");
    let mut v: serde_json::Value = serde_json::from_slice(&std::fs::read(&p).unwrap()).unwrap();
    // The pinned column is the bulk value.
    let k = v["bulk"]["permeability_m2"].as_f64().unwrap();
    // One ulp: native stages must be bit-identical.
    v["bulk"]["permeability_m2"] = serde_json::json!(f64::from_bits(k.to_bits() + 1));
    std::fs::write(&p, serde_json::to_vec(&v).unwrap()).unwrap();
    let rep = archive::compare_results(&run, &other, &Tolerances::default()).unwrap();
    let bad: Vec<_> = rep.items.iter().filter(|i| !i.pass).collect();
    // The value itself and the isotropy ratio computed from it.
    let names: Vec<&str> = bad.iter().map(|i| i.what.as_str()).collect();
    assert_eq!(
        names,
        ["permeability_zz_m2", "permeability_zz_over_xy"],
        "{rep}"
    );
    assert_eq!(rep.check().unwrap_err().exit_code(), 3);
}

#[test]
fn a_flipped_byte_names_the_file() {
    let t = tempfile::tempdir().unwrap();
    let run = run(t.path());
    let out = t.path().join("case.tar.zst");
    archive::create(&run, &out, false).unwrap();
    let mut e = entries(&out);
    let victim = "pore/10/pore.json";
    let i = e.iter().position(|(p, _)| p == victim).unwrap();
    e[i].1[20] ^= 0x01;
    let bad = t.path().join("bad.tar.zst");
    repack(&e, &bad);
    let err = archive::verify(&bad).unwrap_err();
    assert_eq!(err.exit_code(), 3, "{err}");
    let msg = err.to_string();
    assert!(msg.contains(victim) && msg.contains("differs"), "{msg}");
    // Only that file.
    let rep = archive::inspect(&bad).unwrap();
    assert_eq!(rep.problems.len(), 1);
    assert_eq!(rep.problems[0].path, victim);

    // A removed file is named as missing; an added one as not listed.
    let mut e2 = entries(&out);
    e2.retain(|(p, _)| p != "dem/packing-0.json");
    e2.push(("extra.txt".into(), b"hello".to_vec()));
    repack(&e2, &bad);
    let msg = archive::verify(&bad).unwrap_err().to_string();
    assert!(msg.contains("dem/packing-0.json: missing"), "{msg}");
    assert!(msg.contains("extra.txt: not listed"), "{msg}");

    // A byte flipped in the compressed stream itself never verifies.
    let mut raw = std::fs::read(&out).unwrap();
    let mid = raw.len() / 2;
    raw[mid] ^= 0x40;
    std::fs::write(&bad, &raw).unwrap();
    let err = archive::verify(&bad).unwrap_err();
    assert!(matches!(err.exit_code(), 2 | 3), "{err}");
}

#[test]
fn truncated_or_foreign_archives_are_input_errors() {
    let t = tempfile::tempdir().unwrap();
    let run = run(t.path());
    let out = t.path().join("case.tar.zst");
    archive::create(&run, &out, false).unwrap();
    let raw = std::fs::read(&out).unwrap();
    let cut = t.path().join("cut.tar.zst");
    for keep in [raw.len() / 2, raw.len() - 10, 100] {
        std::fs::write(&cut, &raw[..keep]).unwrap();
        let err = archive::verify(&cut).unwrap_err();
        assert_eq!(err.exit_code(), 2, "keep {keep}: {err}");
        assert!(
            err.to_string()
                .contains("truncated or not a calsim archive"),
            "{err}"
        );
        assert!(err.to_string().contains("cut.tar.zst"), "{err}");
    }
    // Not zstd at all.
    let junk = t.path().join("junk.tar.zst");
    std::fs::write(&junk, b"this is not an archive").unwrap();
    assert_eq!(archive::verify(&junk).unwrap_err().exit_code(), 2);
    // Empty file.
    std::fs::write(&junk, b"").unwrap();
    assert_eq!(archive::verify(&junk).unwrap_err().exit_code(), 2);
    // A tar.zst without hashes.json.
    repack(&[("a.txt".into(), b"x".to_vec())], &junk);
    let err = archive::verify(&junk).unwrap_err();
    assert_eq!(err.exit_code(), 2);
    assert!(err.to_string().contains("hashes.json"), "{err}");
    // A missing file is bad usage too (exit 2, as for a missing case file), and says so.
    let err = archive::verify(&t.path().join("nope.tar.zst")).unwrap_err();
    assert_eq!(err.exit_code(), 2, "{err}");
    assert!(
        err.to_string().contains("nope.tar.zst") && err.to_string().contains("does not exist"),
        "{err}"
    );
    let err = archive::verify(t.path()).unwrap_err();
    assert_eq!(err.exit_code(), 2, "{err}");
    assert!(err.to_string().contains("is a directory"), "{err}");
}

#[test]
fn another_schema_is_refused_clearly() {
    let t = tempfile::tempdir().unwrap();
    let run = run(t.path());
    let out = t.path().join("case.tar.zst");
    archive::create(&run, &out, false).unwrap();
    let mut e = entries(&out);
    let mut m: ArchiveManifest = serde_json::from_slice(&e[0].1).unwrap();
    m.archive_schema = 2;
    m.calsim_version = "0.9.0".into();
    e[0].1 = serde_json::to_vec(&m).unwrap();
    let other = t.path().join("other.tar.zst");
    repack(&e, &other);
    let err = archive::verify(&other).unwrap_err();
    assert_eq!(err.exit_code(), 2);
    let msg = err.to_string();
    assert!(
        msg.contains("archive schema 2") && msg.contains("calsim 0.9.0"),
        "{msg}"
    );
    assert_eq!(
        archive::unpack(&other, &t.path().join("x"))
            .unwrap_err()
            .exit_code(),
        2
    );
}

#[test]
fn archiving_into_the_run_dir_skips_the_archive() {
    let t = tempfile::tempdir().unwrap();
    let run = run(t.path());
    let out = run.join("self.tar.zst");
    archive::create(&run, &out, false).unwrap();
    // A second archive into the same place must not contain the first.
    let info = archive::create(&run, &out, false).unwrap();
    assert!(info
        .manifest
        .files
        .iter()
        .all(|f| !f.path.ends_with(".tar.zst")));
    archive::verify(&out).unwrap();
    // `-o` into a directory that does not exist yet creates it.
    let nested = t.path().join("archives/2026/case.tar.zst");
    archive::create(&run, &nested, false).unwrap();
    archive::verify(&nested).unwrap();
    // Not a run directory.
    let empty = t.path().join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    assert_eq!(
        archive::create(&empty, &t.path().join("e.tar.zst"), false)
            .unwrap_err()
            .exit_code(),
        2
    );
}
