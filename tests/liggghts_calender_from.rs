//! `engine::liggghts::calender_from`: LIGGGHTS calenders a settled packing it
//! did not make (here a 3-layer body-centred stack of 12 spheres; in
//! `calsim crossval` the native engine's settled bed).

use calsim::engine::liggghts::{self, LiggghtsParams, SizeClass};
use calsim::engine::tools;
use calsim::model::{Packing, Sphere};

fn stack() -> Packing {
    let (d, l) = (10e-6, 20e-6);
    let r = 0.5 * d;
    let mut spheres = Vec::new();
    let layer_dz = d / std::f64::consts::SQRT_2;
    for k in 0..3 {
        let shift = if k % 2 == 1 { 0.5 * d } else { 0.0 };
        for i in 0..2 {
            for j in 0..2 {
                spheres.push(Sphere {
                    id: spheres.len() as u64 + 1,
                    body: None,
                    radius_m: r,
                    // x, y wrapped into [0, L) as the Packing contract says.
                    position_m: [
                        (0.25 * l + i as f64 * d + shift).rem_euclid(l),
                        (0.25 * l + j as f64 * d + shift).rem_euclid(l),
                        r + k as f64 * layer_dz,
                    ],
                    velocity_m_s: [0.0; 3],
                });
            }
        }
    }
    let top = r + 2.0 * layer_dz + r;
    Packing::of_spheres("native", [l, l, 2.0 * top], top, spheres)
}

#[test]
fn liggghts_calenders_a_given_packing() {
    let Some(_) = tools::require_or_skip("liggghts", "liggghts_calenders_a_given_packing") else {
        return;
    };
    let settled = stack();
    let mut p = LiggghtsParams::defaults();
    p.sizes = vec![SizeClass {
        diameter_m: 10e-6,
        count: 12,
    }];
    p.box_side_m = 20e-6;
    p.degrees_pct = vec![0.0, 5.0, 10.0];
    let dir = tempfile::tempdir().unwrap();
    let out = liggghts::calender_from(
        &p,
        &settled,
        &dir.path().join("dem/liggghts"),
        &dir.path().join("logs"),
        &mut |_, _| {},
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert!(dir.path().join("dem/liggghts/settled.data").is_file());
    assert_eq!(out.packings.len(), 3);
    // Degree 0 is the given bed, read back through LIGGGHTS (data file → dump).
    let p0 = &out.packings[0];
    assert!(
        (p0.top_z_m - settled.top_z_m).abs() < 1e-12,
        "{} vs {}",
        p0.top_z_m,
        settled.top_z_m
    );
    for a in &p0.spheres {
        let b = &settled.spheres[a.id as usize - 1];
        for k in 0..3 {
            assert!(
                (a.position_m[k] - b.position_m[k]).abs() < 1e-15,
                "{a:?} vs {b:?}"
            );
        }
    }
    let h0 = p0.bed_height_m();
    for (pk, d) in out.packings.iter().zip(&p.degrees_pct) {
        assert!((pk.bed_height_m() - h0 * (1.0 - d / 100.0)).abs() < 1e-9);
        assert_eq!(pk.spheres.len(), 12);
    }
    // The compressed stack pushes the plate up (the force is not monotonic: the
    // plate moves at 1 m/s and the stack yields and slides between snapshots).
    assert!(out.packings[1].top_force_n > 0.0);
    assert!(out.packings[2].top_force_n > 0.0);
    assert!(out
        .notes
        .iter()
        .any(|n| n.contains("given settled packing")));
    eprintln!(
        "calender_from: {} steps in {:.2} s; plate force at 5 / 10 %: {:.3e} / {:.3e} N",
        out.steps, out.wall_s, out.packings[1].top_force_n, out.packings[2].top_force_n
    );
}
