//! Golden two-particle test: LIGGGHTS' `edinburgh` force–overlap curve against
//! the analytic EEPA curve (seed eq. 3–6) of `engine::liggghts::eepa`.
//!
//! Two 10 µm NMC spheres; sphere 2 is driven into sphere 1 at constant speed
//! (prescribed kinematics, `fix move`), then pulled back until they separate.
//! Loading, unloading and the adhesive branch are all crossed (the surface
//! energy is set high on purpose so the adhesive branch is long). The dump has
//! 17 significant digits, so the comparison is limited by double precision,
//! not by output: the tolerance is 1e-6 of the peak force.

use calsim::engine::liggghts::deck::{self, GoldenParams};
use calsim::engine::liggghts::eepa::{Branch, EepaPair, EepaState};
use calsim::engine::liggghts::{AdhesionModel, LiggghtsParams};
use calsim::engine::runner::{self, ExternalCommand};
use calsim::engine::tools;
use calsim::io::liggghts_dump::read_dump;

struct Curve {
    max_rel_dev: f64,
    peak: f64,
    branches: [usize; 3],
    points: usize,
}

fn golden(name: &str, p: &LiggghtsParams) -> Option<Curve> {
    let exe = tools::require_or_skip("liggghts", name)?;
    let dir = tempfile::tempdir().unwrap();
    let d = 10e-6;
    let v = 0.01;
    let g = GoldenParams {
        diameter_1_m: d,
        diameter_2_m: d,
        gap_m: 1e-9,
        speed_m_s: v,
        // 41000 steps of 1e-10 s at 0.01 m/s: 1 nm gap + 40 nm peak overlap.
        load_steps: 41_000,
        unload_steps: 45_000,
        dump_every: 50,
    };
    deck::write_golden(p, &g, dir.path()).unwrap();
    let cmd = ExternalCommand::new(exe, dir.path(), dir.path().join("log.txt"))
        .args(["-in", "in.golden"])
        .envs(tools::liggghts_env());
    runner::run(&cmd, &mut |_| {}).unwrap();
    let frames = read_dump(&dir.path().join("golden.dump")).unwrap();
    let pair = EepaPair::new(
        0.5 * d,
        0.5 * d,
        &p.particle,
        &p.eepa,
        deck::switches(p).contains("limitForce on"),
    );
    let mut state = EepaState::default();
    let mut worst: f64 = 0.0;
    let mut peak: f64 = 0.0;
    let mut branches = [0; 3];
    let mut rows = Vec::new();
    for f in &frames {
        let (id, x, vx, fx, r) = (
            f.column("id").unwrap(),
            f.column("x").unwrap(),
            f.column("vx").unwrap(),
            f.column("fx").unwrap(),
            f.column("radius").unwrap(),
        );
        let (a, b) = if f.get(0, id) == 1.0 { (0, 1) } else { (1, 0) };
        let overlap = f.get(a, r) + f.get(b, r) - (f.get(b, x) - f.get(a, x)).abs();
        // Approach rate dδ/dt = −(v2 − v1) for sphere 2 on the +x side.
        let rate = -(f.get(b, vx) - f.get(a, vx));
        let lig = f.get(b, fx);
        if overlap <= 0.0 {
            assert_eq!(lig, 0.0, "force without contact at step {}", f.timestep);
            continue;
        }
        let (ana, br) = pair.force(&mut state, overlap, rate);
        branches[match br {
            Branch::Loading => 0,
            Branch::Unloading => 1,
            Branch::Adhesive => 2,
        }] += 1;
        peak = peak.max(lig.abs());
        rows.push((f.timestep, overlap, lig, ana));
    }
    for (step, overlap, lig, ana) in &rows {
        let dev = (lig - ana).abs() / peak;
        assert!(
            dev < 1e-6,
            "step {step}: overlap {overlap:e} m, LIGGGHTS {lig:e} N, analytic {ana:e} N (dev {dev:e} of peak)"
        );
        worst = worst.max(dev);
    }
    Some(Curve {
        max_rel_dev: worst,
        peak,
        branches,
        points: rows.len(),
    })
}

fn params() -> LiggghtsParams {
    let mut p = LiggghtsParams::defaults();
    p.eepa.plasticity_ratio = 0.4;
    p.eepa.pull_off_force_n = -2e-6;
    p
}

#[test]
fn golden_two_particle_surface_energy_eepa() {
    let mut p = params();
    // Not a physical value: large enough that the adhesive branch is long.
    p.eepa.surface_energy_j_m2 = 50.0;
    p.eepa.adhesion = AdhesionModel::SurfaceEnergy;
    let Some(c) = golden("golden_two_particle_surface_energy_eepa", &p) else {
        return;
    };
    eprintln!(
        "surface-energy EEPA: {} points, peak {:e} N, branches (load, unload, adhesive) {:?}, max deviation {:e} of peak",
        c.points, c.peak, c.branches, c.max_rel_dev
    );
    assert!(c.branches.iter().all(|&n| n > 20), "{:?}", c.branches);
}

#[test]
fn golden_two_particle_constant_adhesive_stiffness_eepa() {
    let mut p = params();
    p.eepa.adhesion = AdhesionModel::ConstantStiffness { ratio: 0.3 };
    let Some(c) = golden("golden_two_particle_constant_adhesive_stiffness_eepa", &p) else {
        return;
    };
    eprintln!(
        "constant-k_adh EEPA: {} points, peak {:e} N, branches (load, unload, adhesive) {:?}, max deviation {:e} of peak",
        c.points, c.peak, c.branches, c.max_rel_dev
    );
    assert!(c.branches.iter().all(|&n| n > 20), "{:?}", c.branches);
}
