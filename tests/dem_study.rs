//! Long DEM runs for scripts (ignored by default): `cargo test --test dem_study -- --ignored --nocapture`.
//! Parameters come from environment variables so `scripts/dem-*.sh` can sweep them.

use calsim::dem::{self, DemParams};

fn env_f(name: &str, default: f64) -> f64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

#[test]
#[ignore]
fn dem_study_run() {
    let case = std::env::var("DEM_PRESET")
        .ok()
        .map(|name| calsim::case::presets::preset_case(&name).expect("preset"));
    let mut p = match &case {
        Some(c) => DemParams::from_case(c),
        None => DemParams::default(),
    };
    if let Some(c) = &case {
        p.speed_scale = env_f("DEM_SPEED_SCALE", p.speed_scale);
        p.seed = env_f("DEM_SEED", p.seed as f64) as u64;
        p.settle_gravity_scale = env_f("DEM_SETTLE_G", p.settle_gravity_scale);
        // The pore stage's view of each packing, at the preset's voxel size.
        return report(p, Some(c.pore.voxel_size_um * 1e-6));
    }
    p.particles.count = env_f("DEM_COUNT", 50.0) as usize;
    p.particles.sizes = vec![(env_f("DEM_D_UM", 10.0) * 1e-6, 1.0)];
    p.box_side_m = env_f("DEM_BOX_UM", 50.0) * 1e-6;
    p.speed_scale = env_f("DEM_SPEED_SCALE", p.speed_scale);
    p.settle_gravity_scale = env_f("DEM_SETTLE_G", p.settle_gravity_scale);
    p.seed = env_f("DEM_SEED", 1.0) as u64;
    if let Ok(a) = std::env::var("DEM_ASPECT") {
        p.particles.shape = dem::params::Shape::Ellipsoid {
            aspect_ratio: a.parse().unwrap(),
            spheres: 9,
        };
    }
    report(p, None);
}

/// Run `p` and print one line per degree; with `voxel_m`, also the pore stage's voxel
/// porosity and geometric porosity (`pore::summarise`, overlaps counted once) of the
/// packing.
fn report(p: DemParams, voxel_m: Option<f64>) {
    let out = dem::run(&p, &mut |_| {}).expect("run");
    let i = &out.info;
    eprintln!(
        "count {} speed {:.3e} m/s dt {:.3e} settle_g {:e} settle_steps {} settle_max_speed {:.3e} m/s calender_steps {} wall {:.2}s sphere-steps/s {:.3e} H0 {:.3e} bonds {} builds {}",
        p.particles.count, i.plate_speed_m_s, i.timestep_s, p.settle_gravity_scale, i.settle_steps,
        i.settle_max_speed_m_s.unwrap_or(f64::NAN), i.calender_steps, i.wall_s, i.sphere_steps_per_s,
        i.bed_height_m, i.bonds_formed, i.neighbour_builds
    );
    for (k, pk) in out.packings.iter().enumerate() {
        let vs: f64 = pk
            .spheres
            .iter()
            .map(|s| 4.0 / 3.0 * std::f64::consts::PI * s.radius_m.powi(3))
            .sum();
        let vbox = pk.box_m[0] * pk.box_m[1] * pk.bed_height_m();
        let pore = voxel_m.map_or(String::new(), |v| {
            let (s, _) = calsim::pore::summarise(pk, v).unwrap();
            format!(
                " voxel_porosity {:.5} geometric_porosity {:.5} voxel_um {}",
                s.porosity_voxel,
                s.porosity,
                v * 1e6
            )
        });
        eprintln!(
            "deg {:5.1} top {:.3e} P {:.3e} Pa porosity~ {:.4} I {:?} broken {}{pore}",
            pk.degree_pct,
            pk.top_z_m,
            pk.top_pressure_pa,
            1.0 - vs / vbox,
            i.inertial_number[k],
            i.bonds_broken[k]
        );
    }
    for w in &i.warnings {
        eprintln!("warning: {w}");
    }
}
