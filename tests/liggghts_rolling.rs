//! Two-body rolling test: a 10 µm NMC sphere pressed on the aluminium bottom plate at a
//! fixed overlap δ and spun at a constant ω about a horizontal axis. Once the rolling
//! spring is at its limit the torque must be the seed's μ_r |F_n| R (after eq. 10),
//! F_n = k1 δ^1.5 on the virgin loading branch (eq. 4), R the sphere's radius, within
//! 5 %, at δ = 10 nm and 100 nm: in LIGGGHTS (the decks' `rolling_friction epsd2`) and in
//! both native flavours (seed; `liggghts_compat`).
//!
//! Sliding friction is set to 0 so that the tangential force adds no torque; the centre
//! does not move (LIGGGHTS: no integration fix; native: the plate contact evaluated at
//! the fixed state every step). The same LIGGGHTS deck with `rolling_friction cdt` (the
//! model the decks used before) is run too and must give μ_r k1 δ R, i.e. μ_r |F_n| R/√δ:
//! that is the model difference this test guards against. Needs `liggghts` (skips with a
//! printed reason, fails under CALSIM_REQUIRE_EXTERNAL=1).

use calsim::dem::contact::{PairConstants, PairHistory, PairMaterial};
use calsim::dem::params::DemParams;
use calsim::dem::walls::{Plate, Plates};
use calsim::engine::liggghts::deck::{self, GoldenParams};
use calsim::engine::liggghts::LiggghtsParams;
use calsim::engine::runner::{self, ExternalCommand};
use calsim::engine::tools;
use calsim::io::liggghts_dump::read_dump;

const RADIUS: f64 = 5e-6;
const DT: f64 = 1e-10;
const STEPS: u64 = 20_000;

/// μ_r |F_n| R with F_n = k1 δ^1.5, k1 = 4/3 E* √R (sphere on a flat plate: R* = R).
fn seed_torque(e1: f64, nu1: f64, e2: f64, nu2: f64, mu_r: f64, delta: f64) -> f64 {
    let e_star = 1.0 / ((1.0 - nu1 * nu1) / e1 + (1.0 - nu2 * nu2) / e2);
    let k1 = 4.0 / 3.0 * e_star * RADIUS.sqrt();
    mu_r * k1 * delta.powf(1.5) * RADIUS
}

/// LIGGGHTS' torque on the sphere (|tq|, N m) at the last step and at 3/4 of the run.
fn liggghts_torque(
    exe: &std::path::Path,
    lp: &LiggghtsParams,
    rolling: &str,
    delta: f64,
    omega: f64,
) -> (f64, f64) {
    let dir = tempfile::tempdir().unwrap();
    // materials.in (the decks' materials and switches) comes with the golden deck.
    let g = GoldenParams {
        diameter_1_m: 2.0 * RADIUS,
        diameter_2_m: 2.0 * RADIUS,
        gap_m: 1e-9,
        speed_m_s: 0.01,
        load_steps: 1,
        unload_steps: 1,
        dump_every: 1,
    };
    deck::write_golden(lp, &g, dir.path()).unwrap();
    std::fs::write(
        dir.path().join("bottom.stl"),
        deck::plate_stl("bottom", 0.0, 0.0, 2e-4, 0.0),
    )
    .unwrap();
    let model = deck::CONTACT_MODEL.replace("rolling_friction epsd2", rolling);
    let every = STEPS / 4;
    let text = format!(
        "atom_style granular\natom_modify map array\nboundary p p f\nnewton off\n\
         communicate single vel yes\nunits si\nhard_particles yes\n\
         region domain block 0 2e-4 0 2e-4 -1e-5 1e-4 units box\ncreate_box 3 domain\n\
         neighbor 5e-7 bin\nneigh_modify delay 0\ninclude materials.in\ntimestep {DT:e}\n\
         fix bottom all mesh/surface file bottom.stl type 2\n\
         fix wall all wall/gran {model} mesh n_meshes 1 meshes bottom {sw}\n\
         create_atoms 1 single 1e-4 1e-4 {z:e} units box\n\
         set atom 1 diameter {d:e} density {rho:e}\n\
         set atom 1 omegay {omega:e}\n\
         dump d all custom {every} rolling.dump id z omegay tqx tqy tqz fz\n\
         dump_modify d format \"%d %.17g %.17g %.17g %.17g %.17g %.17g\"\n\
         run {STEPS}\n",
        sw = deck::switches(lp),
        z = RADIUS - delta,
        d = 2.0 * RADIUS,
        rho = lp.particle.density_kg_m3,
    );
    std::fs::write(dir.path().join("in.rolling"), text).unwrap();
    let cmd = ExternalCommand::new(exe, dir.path(), dir.path().join("log.txt"))
        .args(["-in", "in.rolling"])
        .envs(tools::liggghts_env());
    runner::run(&cmd, &mut |_| {}).unwrap();
    let frames = read_dump(&dir.path().join("rolling.dump")).unwrap();
    let tq = |k: usize| {
        let f = &frames[k];
        let (z, w) = (f.column("z").unwrap(), f.column("omegay").unwrap());
        assert_eq!(f.get(0, z), RADIUS - delta, "the sphere must not move");
        assert_eq!(f.get(0, w), omega, "the spin must not change");
        let t: Vec<f64> = ["tqx", "tqy", "tqz"]
            .iter()
            .map(|c| f.get(0, f.column(c).unwrap()))
            .collect();
        // Opposes the spin (about y only).
        assert!(t[1] < 0.0 && t[0].abs() < 1e-6 * t[1].abs() && t[2].abs() < 1e-6 * t[1].abs());
        t[1].abs()
    };
    let last = frames.len() - 1;
    (tq(last), tq(last - 1))
}

/// The native plate contact (the engine's `Plates::contact_with`) at the fixed state,
/// `STEPS` times; the torque on the sphere at the last step.
fn native_torque(p: &DemParams, compat: bool, delta: f64, omega: f64) -> f64 {
    let c = p.contact.with(&p.bottom_plate_interaction);
    let mut particle = p.particle;
    particle.density_kg_m3 = p.effective_density_kg_m3();
    let mat = PairMaterial::new(&particle, &p.bottom_plate, &c, compat);
    let mass = particle.density_kg_m3 * 4.0 / 3.0 * std::f64::consts::PI * RADIUS.powi(3);
    let plates = Plates {
        bottom_z: 0.0,
        top_z: 1.0,
        top_vz: 0.0,
        bottom_material: mat,
        top_material: mat,
    };
    let consts = PairConstants::new(&mat, RADIUS, mass);
    let mut h = PairHistory::default();
    let mut torque = [0.0; 3];
    for _ in 0..STEPS {
        let f = plates
            .contact_with(
                Plate::Bottom,
                [0.0, 0.0, RADIUS - delta],
                RADIUS,
                [0.0; 3],
                [0.0, omega, 0.0],
                DT,
                &consts,
                &mut h,
            )
            .expect("touching");
        torque = f.torque_i;
    }
    assert!(torque[1] < 0.0 && torque[0] == 0.0 && torque[2] == 0.0);
    -torque[1]
}

#[test]
fn rolling_torque_is_mu_r_fn_r_in_liggghts_and_both_native_flavours() {
    let exe = tools::require_or_skip(
        "liggghts",
        "rolling_torque_is_mu_r_fn_r_in_liggghts_and_both_native_flavours",
    );
    let mut lp = LiggghtsParams::defaults();
    lp.bottom_plate.friction = 0.0;
    let mut p = DemParams::default();
    p.bottom_plate_interaction.friction = 0.0;
    let mu_r = p.bottom_plate_interaction.rolling_friction;
    assert_eq!(mu_r, lp.bottom_plate.rolling_friction);
    assert!(mu_r > 0.0);
    for (delta, omega) in [(10e-9, 300.0), (100e-9, 3000.0)] {
        let (a, b) = (&lp.particle, &lp.bottom_plate);
        let expect = seed_torque(
            a.youngs_modulus_pa,
            a.poisson_ratio,
            b.youngs_modulus_pa,
            b.poisson_ratio,
            mu_r,
            delta,
        );
        let seed = native_torque(&p, false, delta, omega) / expect;
        let compat = native_torque(&p, true, delta, omega) / expect;
        eprintln!(
            "delta {delta:e} m: mu_r|F_n|R = {expect:.5e} N m; native seed / compat = {seed:.5} / {compat:.5}"
        );
        let Some(exe) = exe.as_deref() else {
            assert!((seed - 1.0).abs() < 0.05 && (compat - 1.0).abs() < 0.05);
            continue;
        };
        let (lig, lig_before) = liggghts_torque(exe, &lp, "rolling_friction epsd2", delta, omega);
        let (cdt, _) = liggghts_torque(exe, &lp, "rolling_friction cdt", delta, omega);
        eprintln!(
            "  LIGGGHTS epsd2 {:.5} (3/4 of the run: {:.5}), cdt {:.4e} = {:.4} / sqrt(delta)",
            lig / expect,
            lig_before / expect,
            cdt / expect,
            cdt / expect * delta.sqrt()
        );
        assert!((lig - lig_before).abs() < 1e-9 * lig, "not saturated");
        for (name, r) in [
            ("native seed", seed),
            ("native compat", compat),
            ("LIGGGHTS", lig / expect),
        ] {
            assert!(
                (r - 1.0).abs() < 0.05,
                "{name}: torque / (mu_r|F_n|R) = {r} at delta {delta}"
            );
        }
        // LIGGGHTS and the compat flavour compute the same expressions.
        assert!(
            (compat - lig / expect).abs() < 1e-9,
            "compat {compat} vs LIGGGHTS {}",
            lig / expect
        );
        // cdt: μ_r k1 δ R, the model the decks no longer use.
        assert!((cdt / expect * delta.sqrt() - 1.0).abs() < 1e-6);
    }
}
