//! Small beds (≤ 40 particles) settled and calendered by LIGGGHTS through
//! `engine::liggghts::{prepare, run}`: spheres and 9-sphere ellipsoids.
//! Checks: a packing at every degree, bed height within one particle radius
//! of the target, no atoms lost, the top plate pushed, bodies reconstructed.

use calsim::engine::liggghts::{self, LiggghtsParams, ParticleShape, SizeClass};
use calsim::engine::tools;

fn check(name: &str, p: &LiggghtsParams) {
    let Some(_) = tools::require_or_skip("liggghts", name) else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    // CALSIM_TEST_KEEP=DIR keeps the run directory for inspection.
    let root = std::env::var_os("CALSIM_TEST_KEEP")
        .map(|d| std::path::PathBuf::from(d).join(name))
        .unwrap_or_else(|| tmp.path().to_path_buf());
    let case = root.join("dem/liggghts");
    liggghts::prepare(p, &case).unwrap();
    assert!(case.join("Allrun").is_file());
    let mut last = 0.0;
    let out = liggghts::run(p, &case, &root.join("logs"), &mut |f, _| {
        assert!((0.0..=1.0).contains(&f));
        last = f;
    })
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(last, 1.0);
    assert_eq!(out.packings.len(), p.degrees_pct.len());
    let h0 = out.packings[0].bed_height_m();
    let r = 0.5 * p.sizes[0].diameter_m;
    for (pk, d) in out.packings.iter().zip(&p.degrees_pct) {
        let target = h0 * (1.0 - d / 100.0);
        // The plate stops where the deck computed (one step of travel).
        assert!(
            (pk.bed_height_m() - target).abs() < 1e-3 * r,
            "{d} %: plate gap {} m, target {target} m",
            pk.bed_height_m()
        );
        assert_eq!(pk.engine, "liggghts");
        // The bed measured on the particles (highest sphere top) is within one
        // radius of the target: nothing passed through the plate.
        let top = pk
            .spheres
            .iter()
            .map(|s| s.position_m[2] + s.radius_m)
            .fold(0.0, f64::max);
        assert!(
            (top - target).abs() < r,
            "{d} %: sphere top {top} m, target {target} m"
        );
        for s in &pk.spheres {
            assert!(s.position_m[0] >= 0.0 && s.position_m[0] < p.box_side_m);
            assert!(
                s.position_m[2] - s.radius_m > -0.5 * r,
                "sphere through the bottom plate"
            );
        }
    }
    let last = out.packings.last().unwrap();
    assert!(
        last.top_force_n > 0.0,
        "compressed bed must push the plate up: {}",
        last.top_force_n
    );
    assert!(out.pressure_history.len() > 5);
    eprintln!(
        "{name}: {} steps, wall {:.1} s, {} spheres → {:.3e} sphere-steps/s; h0 {:.3e} m; pressure at {} %: {:.3e} Pa",
        out.steps,
        out.wall_s,
        last.spheres.len(),
        out.steps as f64 * last.spheres.len() as f64 / out.wall_s,
        h0,
        p.degrees_pct.last().unwrap(),
        last.top_pressure_pa
    );
    for n in &out.notes {
        eprintln!("  note: {n}");
    }
    if let ParticleShape::Ellipsoid { .. } = p.shape {
        assert_eq!(last.bodies.len(), p.count());
        for b in &last.bodies {
            let n: f64 = b.quaternion.iter().map(|q| q * q).sum();
            assert!((n - 1.0).abs() < 1e-9);
        }
        eprintln!(
            "  mean inclination at {} %: {:.1}°",
            p.degrees_pct.last().unwrap(),
            last.mean_inclination_deg().unwrap()
        );
    }
}

/// Test-speed settling: faster fall, plate at 1 m/s.
fn fast(p: &mut LiggghtsParams) {
    p.settle_gravity_m_s2 = 1e6;
    p.insertion_speed_m_s = 1.0;
    p.plate_speed_m_s = 1.0;
    p.max_settle_steps = 600_000;
}

#[test]
fn liggghts_sphere_bed_calenders() {
    let mut p = LiggghtsParams::defaults();
    p.name = "sphere-bed".into();
    p.sizes = vec![SizeClass {
        diameter_m: 10e-6,
        count: 30,
    }];
    p.box_side_m = 25e-6;
    fast(&mut p);
    check("liggghts_sphere_bed_calenders", &p);
}

#[test]
fn liggghts_ellipsoid_bed_calenders() {
    let mut p = LiggghtsParams::defaults();
    p.name = "ellipsoid-bed".into();
    p.shape = ParticleShape::Ellipsoid {
        aspect_ratio: 1.5,
        spheres_per_particle: 9,
    };
    p.sizes = vec![SizeClass {
        diameter_m: 8e-6,
        count: 8,
    }];
    p.box_side_m = 16e-6;
    // As `from_case` does: half the auto step of the smallest sub-sphere
    // (2.7 µm radius → 2.1e-11 s). At the full sub-sphere step (4.1e-11 s) this
    // bed lost atoms between 20 and 30 % (docs/liggghts.md).
    p.timestep_s = p.auto_timestep_s().unwrap();
    assert_eq!(
        p.timestep_s,
        liggghts::params::clump_timestep(2.0 * p.min_sphere_radius_m().unwrap())
    );
    fast(&mut p);
    // Bounding spheres hold 2.25x the ellipsoid volume: insert them denser.
    p.insertion_solid_fraction = 0.3;
    p.insertion_speed_m_s = 3.0;
    // Half the step needs twice the settling steps (400 000 left the bed loose).
    p.max_settle_steps = 800_000;
    p.degrees_pct = vec![0.0, 10.0, 20.0, 30.0];
    check("liggghts_ellipsoid_bed_calenders", &p);
}
