//! Native vs LIGGGHTS throughput on the same decks (docs/performance.md): ignored by
//! default (about two minutes of CPU), run by `scripts/bench-dem.sh`, which pins the
//! native engine to one thread (`RAYON_NUM_THREADS=1`; LIGGGHTS runs serial), so the
//! printed sphere-steps per second are per core.
//!
//! - sphere deck: the `sphere-10um` preset's bed (137 spheres, settled natively)
//!   calendered to 30 % by both engines from the same packing, under the same model
//!   and time step (`workflow::crossval::like_for_like_case`), plate at 2 m/s; the
//!   fastest of 3 native and 2 LIGGGHTS runs (one run is 3–15 s, which load moves by
//!   ±30 %);
//! - multi-sphere deck: the `ellipsoid-12um` preset (55 nine-sphere ellipsoids, 495
//!   spheres) inserted, settled (at most 2e-5 s) and calendered to 10 % by each
//!   engine, same model and time step (LIGGGHTS cannot read clumps back, so each
//!   engine settles its own bed: the same deck, not the same packing).
//!
//! Sphere-steps = time steps × spheres (sub-spheres for clumps). LIGGGHTS' wall time
//! includes its start-up and file output, the native one its snapshot output.

use calsim::case::presets::preset_case;
use calsim::engine::liggghts::{self, LiggghtsParams};
use calsim::engine::tools;
use calsim::workflow::crossval::like_for_like_case;

fn report(deck: &str, native: (u64, usize, f64), lig: (u64, usize, f64)) -> f64 {
    let rate = |(steps, n, wall): (u64, usize, f64)| steps as f64 * n as f64 / wall;
    let (rn, rl) = (rate(native), rate(lig));
    println!(
        "{deck}: native {} steps x {} spheres in {:.1} s = {rn:.3e} sphere-steps/s; LIGGGHTS {} steps x {} spheres in {:.1} s = {rl:.3e} sphere-steps/s; ratio native/LIGGGHTS {:.2}",
        native.0, native.1, native.2, lig.0, lig.1, lig.2, rn / rl
    );
    rn / rl
}

#[test]
#[ignore = "benchmark: run scripts/bench-dem.sh"]
fn native_vs_liggghts_throughput() {
    let Some(_) = tools::require_or_skip("liggghts", "native_vs_liggghts_throughput") else {
        return;
    };
    let threads = std::env::var("RAYON_NUM_THREADS").unwrap_or_else(|_| "all".into());
    println!("native threads: {threads}; LIGGGHTS: serial");
    let tmp = tempfile::tempdir().unwrap();

    // Sphere deck: one settled bed, both engines calender it.
    let mut case = preset_case("sphere-10um").unwrap();
    let mut settle = calsim::dem::DemParams::from_case(&case);
    settle.degrees_pct = vec![0.0];
    let settled = calsim::dem::run(&settle, &mut |_| {})
        .unwrap()
        .packings
        .remove(0);
    case.dem.speed_scale = 200.0;
    let case = like_for_like_case(&case).unwrap();
    let np = calsim::dem::DemParams::from_case(&case);
    // One 3–15 s run moves by ±30 % on the shared machine: the fastest of 3 native and 2
    // LIGGGHTS runs of the same deck (every time printed).
    let nats: Vec<_> = (0..3)
        .map(|_| calsim::dem::calender_from(&np, &settled, &mut |_| {}).unwrap())
        .collect();
    let lp = LiggghtsParams::from_case(&case).unwrap();
    let ligs: Vec<_> = (0..2)
        .map(|k| {
            liggghts::calender_from(
                &lp,
                &settled,
                &tmp.path().join(format!("spheres{k}")),
                tmp.path(),
                &mut |_, _| {},
            )
            .unwrap()
        })
        .collect();
    let walls = |w: Vec<f64>| w.iter().map(|t| format!("{t:.2}")).collect::<Vec<_>>();
    println!(
        "sphere deck runs: native {:?} s, LIGGGHTS {:?} s",
        walls(nats.iter().map(|o| o.info.wall_s).collect()),
        walls(ligs.iter().map(|o| o.wall_s).collect())
    );
    let nat = nats
        .iter()
        .min_by(|a, b| a.info.wall_s.total_cmp(&b.info.wall_s))
        .unwrap();
    let lig = ligs
        .iter()
        .min_by(|a, b| a.wall_s.total_cmp(&b.wall_s))
        .unwrap();
    let n = settled.spheres.len();
    println!(
        "sphere deck: dt {:e} s both; pressure at 30 % native {:.4e} Pa, LIGGGHTS {:.4e} Pa",
        nat.info.timestep_s, nat.packings[3].top_pressure_pa, lig.packings[3].top_pressure_pa
    );
    let r1 = report(
        "sphere deck (sphere-10um bed to 30 %)",
        (nat.info.steps, n, nat.info.wall_s),
        (lig.steps, n, lig.wall_s),
    );

    // Multi-sphere deck: the same case run end to end by each engine.
    let case = multisphere_deck_case();
    let np = calsim::dem::DemParams::from_case(&case);
    let nat = calsim::dem::run(&np, &mut |_| {}).unwrap();
    let lp = LiggghtsParams::from_case(&case).unwrap();
    let dir = tmp.path().join("clumps");
    liggghts::prepare(&lp, &dir).unwrap();
    let lig = liggghts::run(&lp, &dir, tmp.path(), &mut |_, _| {}).unwrap();
    let atoms = nat.packings[0].spheres.len();
    assert_eq!(atoms, lig.packings[0].spheres.len());
    println!(
        "multi-sphere deck: dt {:e} s native, {:e} s LIGGGHTS",
        nat.info.timestep_s, lp.timestep_s
    );
    let r2 = report(
        "multi-sphere deck (ellipsoid-12um, settle + 10 %)",
        (nat.info.steps, atoms, nat.info.wall_s),
        (lig.steps, atoms, lig.wall_s),
    );
    assert!(r1 > 0.0 && r2 > 0.0);
}

/// The native side of the sphere deck alone (for profiling with `perf record` and for
/// checking that a speed-up leaves the trajectory bit-identical): prints the rate and a
/// fingerprint of the 30 % packing (the bits of every sphere centre, folded).
/// `RAYON_NUM_THREADS=1 cargo test --test dem_bench native_sphere_deck -- --ignored --nocapture`
#[test]
#[ignore = "benchmark: native sphere deck only"]
fn native_sphere_deck() {
    let mut case = preset_case("sphere-10um").unwrap();
    let mut settle = calsim::dem::DemParams::from_case(&case);
    settle.degrees_pct = vec![0.0];
    if let Ok(v) = std::env::var("DEM_SKIN") {
        settle.skin_ratio = v.parse().unwrap();
    }
    let settled = calsim::dem::run(&settle, &mut |_| {})
        .unwrap()
        .packings
        .remove(0);
    case.dem.speed_scale = 200.0;
    let case = like_for_like_case(&case).unwrap();
    let mut np = calsim::dem::DemParams::from_case(&case);
    if let Ok(v) = std::env::var("DEM_SKIN") {
        np.skin_ratio = v.parse().unwrap();
    }
    // The shared machine moves a run's time by ±20 %: the fastest of a few repetitions.
    let reps: usize = std::env::var("DEM_BENCH_REPEAT")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(3);
    let mut cpu = f64::INFINITY;
    let mut nat = None;
    for _ in 0..reps.max(1) {
        let cpu0 = thread_cpu_s();
        let out = calsim::dem::calender_from(&np, &settled, &mut |_| {}).unwrap();
        cpu = cpu.min(thread_cpu_s() - cpu0);
        if nat
            .as_ref()
            .is_none_or(|n: &calsim::dem::DemOutput| out.info.wall_s < n.info.wall_s)
        {
            nat = Some(out);
        }
    }
    let nat = nat.unwrap();
    let n = settled.spheres.len();
    let fp = fingerprint(&nat.packings[3]);
    println!(
        "native sphere deck: {} steps x {n} spheres in {:.2} s wall ({:.3e} sphere-steps/s), {cpu:.2} s CPU (fastest of {reps}) ({:.3e} sphere-steps per CPU-s); P30 {:e} Pa; fingerprint {fp:016x}",
        nat.info.steps,
        nat.info.wall_s,
        nat.info.steps as f64 * n as f64 / nat.info.wall_s,
        nat.info.steps as f64 * n as f64 / cpu,
        nat.packings[3].top_pressure_pa
    );
}

/// Every sphere centre of a packing folded into one number: equal fingerprints mean
/// bit-identical positions (for checking that a speed-up changed no result).
fn fingerprint(p: &calsim::model::Packing) -> u64 {
    p.spheres
        .iter()
        .flat_map(|s| s.position_m)
        .fold(0u64, |h, x| h.rotate_left(7) ^ x.to_bits())
}

/// CPU time of the calling thread (Linux `/proc/thread-self/schedstat`, first field in
/// ns); the one-thread native engine runs on the calling thread. NaN elsewhere.
fn thread_cpu_s() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .map_or(f64::NAN, |ns| ns * 1e-9)
}

/// The native side of the multi-sphere deck alone (for profiling): the
/// `ellipsoid-12um` deck of `native_vs_liggghts_throughput`, with a fingerprint of the
/// 10 % packing.
/// `RAYON_NUM_THREADS=1 cargo test --test dem_bench native_multisphere_deck -- --ignored --nocapture`
/// The multi-sphere deck: `ellipsoid-12um` settled (≤ 2e-5 s) and calendered to 10 % at
/// 200 × the case speed, like for like.
fn multisphere_deck_case() -> calsim::case::Case {
    let mut case = preset_case("ellipsoid-12um").unwrap();
    case.calendering.degrees_pct = vec![0.0, 10.0];
    case.dem.speed_scale = 200.0;
    case.dem.max_settle_time_s = 2e-5;
    like_for_like_case(&case).unwrap()
}

#[test]
#[ignore = "benchmark: native multi-sphere deck only"]
fn native_multisphere_deck() {
    let case = multisphere_deck_case();
    let np = calsim::dem::DemParams::from_case(&case);
    let cpu0 = thread_cpu_s();
    let nat = calsim::dem::run(&np, &mut |_| {}).unwrap();
    let cpu = thread_cpu_s() - cpu0;
    let atoms = nat.packings[1].spheres.len();
    let fp = fingerprint(&nat.packings[1]);
    println!(
        "native multi-sphere deck: {} steps x {atoms} spheres in {:.2} s wall ({:.3e} sphere-steps/s), {cpu:.2} s CPU; fingerprint {fp:016x}",
        nat.info.steps,
        nat.info.wall_s,
        nat.info.steps as f64 * atoms as f64 / nat.info.wall_s,
    );
}
