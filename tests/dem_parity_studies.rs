//! Studies of the native DEM against LIGGGHTS 3.8 on the 6c bed (docs/dem.md, "Parity 6c"):
//! research measurements, all `#[ignore]` and run by hand,
//! `cargo test --test dem_parity_studies NAME -- --ignored --nocapture` with the variables
//! each test's doc names. The parity checks CI runs are tests/dem_parity.rs.
//!
//! - [`multisphere_study`]: the native self-spread (time step ±1, ±2 ulp) and the effect
//!   of the start state on one LIGGGHTS bed.
//! - [`multisphere_trace`]: the native top-plate force step by step against LIGGGHTS'.
//! - [`multisphere_probe`]: body by body and step by step against a LIGGGHTS dump.
//! - [`multisphere_ensemble`]: the 30 % criteria decided on an ensemble of beds
//!   ([`decide`], with [`t975`] and [`mean_sd_se`]; `scripts/dem-parity-ensemble.sh`).
//! - [`multisphere_chaos_baseline`]: the native engine against itself on one bed, its
//!   time step changed: the ensemble's noise floor.
//!
//! Needs `liggghts` (except the chaos baseline; skips with a printed reason, fails under
//! CALSIM_REQUIRE_EXTERNAL=1).

mod common;

use calsim::engine::tools;
use calsim::io::liggghts_dump::read_dump;
use common::ellipsoid_bed::{
    bed_porosity, ellipsoid_case, ellipsoid_liggghts, ellipsoid_liggghts_run, kinetic_energies,
    periodic_distance, sci,
};

/// Volume of one clump of [`ellipsoid_case`] (the `ellipsoid-12um` layout: short axis
/// 12 µm, aspect 1.5, 9 spheres), for the bed porosity.
fn ellipsoid_clump_volume_m3() -> f64 {
    calsim::model::ClumpLayout::ellipsoid(12e-6, 1.5, 9)
        .unwrap()
        .clump_volume_m3
}

/// Exploration of 6c (ignored; `CALSIM_6C_DIR=DIR cargo test --test dem_parity_studies
/// multisphere_study -- --ignored --nocapture`): the native self-spread (time step
/// −2, −1, +1, +2 ulp) and the effect of the start state on the same LIGGGHTS bed.
#[test]
#[ignore]
fn multisphere_study() {
    let Some(_) = tools::require_or_skip("liggghts", "multisphere_study") else {
        return;
    };
    let root = std::path::PathBuf::from(std::env::var_os("CALSIM_6C_DIR").expect("CALSIM_6C_DIR"));
    std::fs::create_dir_all(&root).unwrap();
    let case = ellipsoid_case(None);
    let mut lp = ellipsoid_liggghts(&case);
    if let Ok(g) = std::env::var("CALSIM_6C_GSETTLE") {
        lp.settle_gravity_m_s2 = g.parse().unwrap();
    }
    if let Ok(n) = std::env::var("CALSIM_6C_SETTLE_STEPS") {
        lp.max_settle_steps = n.parse().unwrap();
    }
    let lig = ellipsoid_liggghts_run(&lp, &root);
    let settled = &lig.packings[0];
    let vb = ellipsoid_clump_volume_m3();
    let show = |label: &str, pks: &[calsim::model::Packing]| {
        let row: Vec<String> = pks
            .iter()
            .map(|p| {
                format!(
                    "{}%: eps {:.4} incl {:.2} p {:.4e}",
                    p.degree_pct,
                    bed_porosity(p, vb),
                    p.mean_inclination_deg().unwrap(),
                    p.top_pressure_pa
                )
            })
            .collect();
        eprintln!("{label}: {}", row.join(" | "));
    };
    show("liggghts", &lig.packings);
    let (ke_t, ke_r) = kinetic_energies(settled, &case);
    eprintln!("settled bed: translational KE {ke_t:.4e} J, rotational KE {ke_r:.4e} J");
    let native = calsim::dem::DemParams::from_case(&case);
    let dt = native.timestep_s.unwrap();
    let variants: Vec<String> = std::env::var("CALSIM_6C_VARIANTS")
        .unwrap_or_else(|_| "0,-2,-1,1,2,rest".into())
        .split(',')
        .map(String::from)
        .collect();
    for v in variants {
        let mut p = native.clone();
        let mut bed = settled.clone();
        if v == "rest" {
            for b in &mut bed.bodies {
                b.velocity_m_s = [0.0; 3];
                b.angular_velocity_rad_s = [0.0; 3];
            }
        } else if v == "nospin" {
            for b in &mut bed.bodies {
                b.angular_velocity_rad_s = [0.0; 3];
            }
        } else {
            let u: i64 = v.parse().unwrap();
            p.timestep_s = Some(f64::from_bits(dt.to_bits().wrapping_add_signed(u)));
        }
        let t0 = std::time::Instant::now();
        let out = calsim::dem::calender_from(&p, &bed, &mut |_| {}).unwrap();
        show(
            &format!("native {v} ({:.0} s)", t0.elapsed().as_secs_f64()),
            &out.packings,
        );
    }
}

/// Exploration of 6c (ignored; `CALSIM_6C_DIR=DIR cargo test --test dem_parity_studies
/// multisphere_trace -- --ignored --nocapture`): the top-plate force trace of the
/// native engine step by step against LIGGGHTS' `post/pressure.txt` (of the cached run
/// in DIR, or of `CALSIM_6C_PRESSURE=FILE`, a LIGGGHTS run of the same deck with a
/// variation), up to `CALSIM_6C_MAXDEG` % (default 10), for the native variants
/// `CALSIM_6C_VARIANTS` (time step offsets in ulps, default "0,-1,1"; prefixed `R`, `W`
/// or `P`: see below), snapshots every 10 % as the decks' `run`s. Prints the forces at LIGGGHTS' sample steps early on, the
/// mean force per 0.5 % strain and the degree pressures of both.
#[test]
#[ignore]
fn multisphere_trace() {
    let Some(_) = tools::require_or_skip("liggghts", "multisphere_trace") else {
        return;
    };
    let root = std::path::PathBuf::from(std::env::var_os("CALSIM_6C_DIR").expect("CALSIM_6C_DIR"));
    std::fs::create_dir_all(&root).unwrap();
    let case = ellipsoid_case(None);
    let lp = ellipsoid_liggghts(&case);
    let lig = ellipsoid_liggghts_run(&lp, &root);
    let settled = &lig.packings[0];
    let file = std::env::var_os("CALSIM_6C_PRESSURE")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| root.join("liggghts/post/pressure.txt"));
    let hist = calsim::engine::liggghts::output::read_history(&file).unwrap();
    let max_deg: f64 = std::env::var("CALSIM_6C_MAXDEG")
        .map(|v| v.parse().unwrap())
        .unwrap_or(10.0);
    let native = calsim::dem::DemParams::from_case(&case);
    let dt = native.timestep_s.unwrap();
    let h0 = settled.bed_height_m();
    let variants: Vec<String> = std::env::var("CALSIM_6C_VARIANTS")
        .unwrap_or_else(|_| "0,-1,1".into())
        .split(',')
        .map(String::from)
        .collect();
    // LIGGGHTS rows: (steps since the plate started, force). zplate = z0 − v·n·dt.
    let v_plate = 2.0;
    let top0 = settled.top_z_m;
    let lrows: Vec<(u64, f64)> = hist
        .iter()
        .map(|&(_, z, f)| {
            let n = ((top0 - z) / (v_plate * dt)).round() as u64;
            (n, f)
        })
        .filter(|(n, _)| (*n as f64) * v_plate * dt <= max_deg / 100.0 * h0 * (1.0 + 1e-9))
        .collect();
    let mut traces: Vec<Vec<f64>> = Vec::new();
    for name in &variants {
        // "R…": stepped here, LIGGGHTS' start of a `run` (`System::liggghts_run_start`)
        // at every degree, not only the first; "W…" also drops the plate contacts'
        // histories there, "P…" the particle contacts' too; "H…" only drops the particle
        // contacts' histories there (no other change to the forces).
        let (every_run, ulps) = match name.strip_prefix(['R', 'W', 'P', 'H']) {
            Some(u) => (true, u.parse::<i64>().unwrap()),
            None => (false, name.parse::<i64>().unwrap()),
        };
        let mut p = native.clone();
        p.timestep_s = Some(f64::from_bits(dt.to_bits().wrapping_add_signed(ulps)));
        p.degrees_pct = (0..=(max_deg / 10.0).round() as usize)
            .map(|k| 10.0 * k as f64)
            .collect();
        p.pressure_samples = 100_000_000;
        let t0 = std::time::Instant::now();
        let trace: Vec<f64> = if every_run {
            let (mut sys, _) = calsim::dem::system_from(&p, settled).unwrap();
            let bottom = sys.plates.bottom_z;
            let h = sys.bed_top() - bottom;
            let v = p.effective_plate_speed_m_s();
            sys.gravity = p.gravity_m_s2;
            sys.plates.top_z = bottom + h;
            sys.plates.top_vz = -v;
            sys.invalidate();
            sys.liggghts_run_start();
            let mut out = Vec::new();
            for (i, deg) in p.degrees_pct.iter().skip(1).enumerate() {
                if i > 0 && name.starts_with('H') {
                    for h in sys.neighbours.history.iter_mut() {
                        *h = Default::default();
                    }
                    sys.invalidate();
                    sys.ensure_forces();
                } else if i > 0 {
                    if !name.starts_with('R') {
                        sys.reset_plate_history();
                    }
                    if name.starts_with('P') {
                        // and the particle contacts' histories
                        for h in sys.neighbours.history.iter_mut() {
                            *h = Default::default();
                        }
                        sys.invalidate();
                    }
                    sys.liggghts_run_start();
                }
                let target = bottom + (1.0 - deg / 100.0) * h;
                while sys.plates.top_z > target {
                    sys.plates.top_z = (sys.plates.top_z - v * sys.dt).max(target);
                    sys.step();
                    out.push(sys.top_force);
                }
            }
            out
        } else {
            let out = calsim::dem::calender_from(&p, settled, &mut |_| {}).unwrap();
            out.pressure_history.iter().map(|s| s.top_force_n).collect()
        };
        eprintln!(
            "native {name}: {} samples in {:.0} s",
            trace.len(),
            t0.elapsed().as_secs_f64()
        );
        traces.push(trace);
    }
    let at = |t: &Vec<f64>, n: u64| t.get(n as usize - 1).copied().unwrap_or(f64::NAN);
    eprintln!("step n | LIGGGHTS F (N) | native F per variant");
    for &(n, f) in lrows.iter().take(60) {
        let row: Vec<String> = traces.iter().map(|t| format!("{:.6e}", at(t, n))).collect();
        eprintln!("{n:7} | {f:.6e} | {}", row.join(" "));
    }
    let width = 0.005 * h0 / (v_plate * dt);
    let nwin = (max_deg / 0.5).round() as usize;
    eprintln!("strain window | mean F LIGGGHTS | native per variant | ratios");
    for w in 0..nwin {
        let (lo, hi) = (w as f64 * width, (w + 1) as f64 * width);
        let inw = |n: u64| (n as f64) > lo && (n as f64) <= hi;
        let ls: Vec<f64> = lrows.iter().filter(|r| inw(r.0)).map(|r| r.1).collect();
        let lm = ls.iter().sum::<f64>() / ls.len() as f64;
        let nm: Vec<f64> = traces
            .iter()
            .map(|t| {
                // the native mean at the same steps as LIGGGHTS' samples
                let v: Vec<f64> = lrows
                    .iter()
                    .filter(|r| inw(r.0))
                    .map(|r| at(t, r.0))
                    .collect();
                v.iter().sum::<f64>() / v.len() as f64
            })
            .collect();
        eprintln!(
            "{:.1}-{:.1} % | {lm:.4e} | {} | {}",
            w as f64 * 0.5,
            (w + 1) as f64 * 0.5,
            sci(&nm),
            nm.iter()
                .map(|x| format!("{:.3}", x / lm))
                .collect::<Vec<_>>()
                .join(" ")
        );
    }
    // The degree pressures (window mean, `dem::pressure::degree_pressure`) at LIGGGHTS'
    // sample steps, both engines.
    let area = settled.box_m[0] * settled.box_m[1];
    let strain = |n: u64| n as f64 * v_plate * dt / h0;
    let mut deg = 10.0;
    while deg <= max_deg + 1e-9 {
        let pl = calsim::dem::pressure::degree_pressure(
            lrows.iter().map(|r| (strain(r.0), r.1 / area)),
            deg,
        )
        .unwrap();
        let pn: Vec<f64> = traces
            .iter()
            .map(|t| {
                calsim::dem::pressure::degree_pressure(
                    lrows.iter().map(|r| (strain(r.0), at(t, r.0) / area)),
                    deg,
                )
                .unwrap()
            })
            .collect();
        eprintln!(
            "degree {deg}: pressure LIGGGHTS {pl:.4e} Pa, native {} ({})",
            sci(&pn),
            pn.iter()
                .map(|x| format!("{:+.1} %", (x / pl - 1.0) * 100.0))
                .collect::<Vec<_>>()
                .join(", ")
        );
        deg += 10.0;
    }
}

/// Exploration of 6c (ignored; `CALSIM_6C_DIR=DIR CALSIM_6C_PROBE=FILE cargo test --test
/// dem_parity_studies multisphere_probe -- --ignored --nocapture`): body by body and step by step,
/// the native engine against a LIGGGHTS dump written every step from the start of
/// calendering (FILE: `id mol x y z vx vy vz fx fy fz tqx tqy tqz omegax omegay omegaz`, the
/// cached run's deck with a `dump … 1` and a short `run` before the calendering runs).
/// Prints, per dumped step, the worst body: its centre velocity, spin and contact force
/// (Σ sub-sphere f; the native body force less gravity) against LIGGGHTS'. The native
/// start: `CALSIM_6C_PROBE_START=liggghts` LIGGGHTS' (`System::liggghts_run_start`),
/// else F(t0) with the plates at t0 (velocity Verlet).
#[test]
#[ignore]
#[allow(clippy::needless_range_loop)] // body k and axis a index several arrays at once
fn multisphere_probe() {
    let Some(_) = tools::require_or_skip("liggghts", "multisphere_probe") else {
        return;
    };
    let root = std::path::PathBuf::from(std::env::var_os("CALSIM_6C_DIR").expect("CALSIM_6C_DIR"));
    let probe =
        std::path::PathBuf::from(std::env::var_os("CALSIM_6C_PROBE").expect("CALSIM_6C_PROBE"));
    let case = ellipsoid_case(None);
    let lp = ellipsoid_liggghts(&case);
    let lig = ellipsoid_liggghts_run(&lp, &root);
    // CALSIM_6C_PROBE_SNAPSHOT=k: start from LIGGGHTS' k-th snapshot (0: degree 0), its
    // plate where LIGGGHTS had it.
    let snap: usize = std::env::var("CALSIM_6C_PROBE_SNAPSHOT")
        .map(|v| v.parse().unwrap())
        .unwrap_or(0);
    let settled = &lig.packings[snap];
    let frames = read_dump(&probe).unwrap();
    let params = calsim::dem::DemParams::from_case(&case);
    let (mut sys, _) = calsim::dem::system_from(&params, settled).unwrap();
    let l = settled.box_m[0];
    // The calendering set-up of `dem::calender::calender`.
    let bottom = sys.plates.bottom_z;
    let h0 = if snap == 0 {
        sys.bed_top() - bottom
    } else {
        settled.top_z_m - settled.bottom_z_m
    };
    let v = params.effective_plate_speed_m_s();
    sys.gravity = params.gravity_m_s2;
    sys.plates.top_z = bottom + h0;
    sys.plates.top_vz = -v;
    sys.invalidate();
    // CALSIM_6C_PROBE_START=liggghts: the first half kick without plate forces, as
    // LIGGGHTS' (its `fix multisphere` sums the body forces in `setup` before the wall
    // fix's `setup` adds the plate forces). Else the native calendering's start: F(t0)
    // with the plates at t0.
    if std::env::var("CALSIM_6C_PROBE_START").as_deref() == Ok("liggghts") {
        sys.liggghts_run_start();
    } else {
        sys.ensure_forces();
    }
    // LIGGGHTS body of each native body: the mol of the atom nearest its first sub-sphere.
    let f0 = &frames[0];
    let c = |n: &str| f0.column(n).unwrap();
    let (cx, cmol) = (c("x"), c("mol"));
    let nb = sys.bodies.n_bodies();
    let mol_of: Vec<f64> = (0..nb)
        .map(|k| {
            let a = sys.bodies.atoms[k].0 as usize;
            let p = sys.bodies.apos[a];
            let r = (0..f0.n_atoms())
                .min_by(|&i, &j| {
                    let pi = [f0.get(i, cx), f0.get(i, cx + 1), f0.get(i, cx + 2)];
                    let pj = [f0.get(j, cx), f0.get(j, cx + 1), f0.get(j, cx + 2)];
                    periodic_distance(pi, p, l).total_cmp(&periodic_distance(pj, p, l))
                })
                .unwrap();
            f0.get(r, cmol)
        })
        .collect();
    // Per LIGGGHTS frame: per body (mean sub-sphere v = centre v for the symmetric
    // layout, ω, Σ f).
    let body_state = |f: &calsim::io::liggghts_dump::DumpFrame, mol: f64| {
        let cc = |n: &str| f.column(n).unwrap();
        let (cv, cf, cw, cm) = (cc("vx"), cc("fx"), cc("omegax"), cc("mol"));
        let rows: Vec<usize> = (0..f.n_atoms()).filter(|&r| f.get(r, cm) == mol).collect();
        let n = rows.len() as f64;
        let mut out = [[0.0; 3]; 3];
        for &r in &rows {
            for a in 0..3 {
                out[0][a] += f.get(r, cv + a) / n;
                out[2][a] += f.get(r, cf + a);
            }
        }
        out[1] = [0, 1, 2].map(|a| f.get(rows[0], cw + a));
        out
    };
    let norm = |a: [f64; 3]| (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    let diff = |a: [f64; 3], b: [f64; 3]| norm([a[0] - b[0], a[1] - b[1], a[2] - b[2]]);
    let every: usize = std::env::var("CALSIM_6C_PROBE_EVERY")
        .map(|v| v.parse().unwrap())
        .unwrap_or(10);
    // Later LIGGGHTS `run` starts (steps since calendering began) to give the same start.
    let run_starts: Vec<usize> = std::env::var("CALSIM_6C_PROBE_RUNS")
        .map(|v| {
            v.split(',')
                .filter(|x| !x.is_empty())
                .map(|x| x.parse().unwrap())
                .collect()
        })
        .unwrap_or_default();
    for (s, f) in frames.iter().enumerate() {
        if s > 0 {
            if run_starts.contains(&(s - 1)) {
                if std::env::var_os("CALSIM_6C_PROBE_RESET_WALL").is_some() {
                    sys.reset_plate_history();
                }
                sys.liggghts_run_start();
            }
            sys.plates.top_z -= v * sys.dt;
            sys.step();
        }
        if s % every != 0 {
            continue;
        }
        // Worst body by relative force difference (bodies carrying force), and worst in v, ω.
        let (mut wf, mut wv, mut ww) = ((0.0, 0), (0.0, 0), (0.0, 0));
        let mut fmax = 0.0f64;
        for k in 0..nb {
            let [lv, lw, lf] = body_state(f, mol_of[k]);
            let g = sys.bodies.mass[k] * sys.gravity;
            let nf = sys.bodies.force[k];
            let nf = [nf[0], nf[1], nf[2] + g];
            fmax = fmax.max(norm(lf));
            let ef = diff(nf, lf) / norm(lf).max(1e-300);
            if s > 0 && ef > wf.0 && norm(lf) > 1e-6 {
                wf = (ef, k);
            }
            let ev = diff(sys.bodies.vel[k], lv);
            if ev > wv.0 {
                wv = (ev, k);
            }
            let ew = diff(sys.bodies.omega[k], lw);
            if ew > ww.0 {
                ww = (ew, k);
            }
        }
        if s > 0 && s <= 2 {
            // The worst-ω body in detail: ω and the torque on it, both engines.
            let k = ww.1;
            let cc = |n: &str| f.column(n).unwrap();
            let (cx, cf, ct, cm) = (cc("x"), cc("fx"), cc("tqx"), cc("mol"));
            let rows: Vec<usize> = (0..f.n_atoms())
                .filter(|&r| f.get(r, cm) == mol_of[k])
                .collect();
            let c = sys.bodies.pos[k];
            let mut tq = [0.0; 3];
            let mut tq_arm = [0.0; 3];
            for &r in &rows {
                let mut d = [0.0; 3];
                for a in 0..3 {
                    d[a] = f.get(r, cx + a) - c[a];
                    if a < 2 {
                        d[a] -= l * (d[a] / l).round();
                    }
                }
                let fa = [f.get(r, cf), f.get(r, cf + 1), f.get(r, cf + 2)];
                let cr = [
                    d[1] * fa[2] - d[2] * fa[1],
                    d[2] * fa[0] - d[0] * fa[2],
                    d[0] * fa[1] - d[1] * fa[0],
                ];
                for a in 0..3 {
                    tq_arm[a] += cr[a];
                    tq[a] += cr[a] + f.get(r, ct + a);
                }
            }
            let [_, lw, lf] = body_state(f, mol_of[k]);
            eprintln!(
                "  body {k}: ω native {:?} LIGGGHTS {lw:?}\n  torque native {:?} LIGGGHTS {tq:?} (arm part {tq_arm:?})\n  force native {:?} LIGGGHTS {lf:?}\n  z {:e}, inertia {:?}",
                sys.bodies.omega[k],
                sys.bodies.torque[k],
                sys.bodies.force[k],
                c[2],
                sys.bodies.inertia[k]
            );
        }
        eprintln!(
            "step {s:4}: top force native {:.6e} N | worst rel. body force diff {:.2e} (body {}) | worst |Δv| {:.2e} m/s (body {}, |v| {:.2e}) | worst |Δω| {:.2e} rad/s (body {}, |ω| {:.2e})",
            sys.top_force,
            wf.0,
            wf.1,
            wv.0,
            wv.1,
            norm(sys.bodies.vel[wv.1]),
            ww.0,
            ww.1,
            norm(sys.bodies.omega[ww.1]),
        );
    }
}

/// Two-sided 95 % Student-t quantile t(0.975, df): the half-width of a 95 % interval of
/// a mean from K = df + 1 paired differences is t · SE. Table values; for df > 30 the
/// df = 30 value (2.042, larger than the true 2.021 … 1.960: conservative).
fn t975(df: usize) -> f64 {
    const T: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
        2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
        2.052, 2.048, 2.045, 2.042,
    ];
    T[df.clamp(1, 30) - 1]
}

/// Mean, sample standard deviation (K − 1) and standard error sd/√K of `v`.
fn mean_sd_se(v: &[f64]) -> (f64, f64, f64) {
    let k = v.len() as f64;
    let m = v.iter().sum::<f64>() / k;
    let sd = if v.len() > 1 {
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (k - 1.0)).sqrt()
    } else {
        f64::NAN
    };
    (m, sd, sd / k.sqrt())
}

/// Outcome of the ensemble decision rule for one criterion.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Verdict {
    /// The 95 % interval of the mean paired difference lies inside ±tolerance.
    Met,
    /// The 95 % interval lies entirely outside ±tolerance.
    Failed,
    /// The interval straddles a tolerance edge; `beds` is how many beds would decide it
    /// if the mean and sd stayed as measured (None: never, the mean sits on the edge).
    Undecided { beds: Option<usize> },
}

/// The decision rule of [`multisphere_ensemble`] on the paired differences `d` (one per
/// bed) against a tolerance `tol` on their mean: with m the mean, SE = sd/√K and
/// h = t(0.975, K − 1) · SE, met when |m| + h ≤ tol, failed when |m| − h > tol,
/// undecided otherwise.
fn decide(d: &[f64], tol: f64) -> Verdict {
    let (m, sd, se) = mean_sd_se(d);
    let h = t975(d.len() - 1) * se;
    if m.abs() + h <= tol {
        return Verdict::Met;
    }
    if m.abs() - h > tol {
        return Verdict::Failed;
    }
    let gap = (tol - m.abs()).abs();
    let beds = (d.len()..=100_000)
        .find(|&k| t975(k - 1) * sd / (k as f64).sqrt() < gap)
        .filter(|_| gap > 0.0);
    Verdict::Undecided { beds }
}

/// One bed of [`multisphere_ensemble`]: its insertion seed and both engines' [`ensemble_rows`].
struct EnsembleBed {
    seed: u64,
    liggghts: Vec<[f64; 6]>,
    native: Vec<[f64; 6]>,
}

/// One engine's snapshots of one bed, per degree:
/// [degree %, porosity, mean inclination °, top pressure Pa, bodies, sub-spheres].
fn ensemble_rows(pks: &[calsim::model::Packing], body_volume_m3: f64) -> Vec<[f64; 6]> {
    pks.iter()
        .map(|p| {
            [
                p.degree_pct,
                bed_porosity(p, body_volume_m3),
                p.mean_inclination_deg().unwrap(),
                p.top_pressure_pa,
                p.bodies.len() as f64,
                p.spheres.len() as f64,
            ]
        })
        .collect()
}

/// Item 6c at 30 % decided on an ensemble (ignored; `scripts/dem-parity-ensemble.sh`,
/// i.e. `CALSIM_ENSEMBLE_BEDS=K CALSIM_TEST_KEEP=DIR cargo test --test dem_parity_studies
/// multisphere_ensemble -- --ignored --nocapture`). K independent 6c beds (insertion
/// seeds `CALSIM_ENSEMBLE_FIRST_SEED` (default 1, the CI bed) … +K−1, default K = 8),
/// each settled and calendered by LIGGGHTS and its degree-0 packing calendered by the
/// native engine, exactly as `multisphere_bed_from_liggghts_calendered_by_both_engines`
/// (its base run; on one rayon thread, result independent of the thread count). With
/// `CALSIM_TEST_KEEP=DIR` both engines' results of a bed are kept in
/// `DIR/multisphere_ensemble/seed_S/` (`liggghts.json`, `native.json`) and reused (delete
/// them after changing either engine). `CALSIM_ENSEMBLE_FRESH=1` has LIGGGHTS drop its
/// settling contact histories before calendering
/// (`LiggghtsParams::drop_settling_contact_history`), so both engines calender the bed
/// from fresh contacts (use its own cache directory).
///
/// A single 55-clump bed cannot decide the 30 % criteria (its ±1 ulp self-spread is
/// about the tolerance), but the chaos is independent from bed to bed, so the mean of
/// the paired per-bed differences can. Decision rule (`decide`), on
/// d = ln(P_native / P_LIGGGHTS) at 30 % with tolerance ln(1.10) (pressure within 10 %),
/// and on d = inclination_native − inclination_LIGGGHTS with tolerance 2° (at every
/// degree): with m the mean of d over the K beds, SE = sd/√K and h = t(0.975, K − 1) · SE
/// (the half-width of the 95 % interval of m), the criterion is **met** when |m| + h ≤ tol,
/// **failed** when |m| − h > tol, **undecided** otherwise (then the number of beds that
/// would decide it at the measured mean and sd is printed).
///
/// Asserted: no body lost and the porosity within 0.01 on every bed at every degree,
/// LIGGGHTS' 30 % pressure above 1e8 Pa on every bed (the bed carries load), and no
/// criterion *failed*. An undecided outcome is printed, not asserted. The 10 and 20 %
/// pressure statistics are printed as data (not 6c criteria).
///
/// Measured (docs/dem.md, "both engines from fresh contacts"): seeds 1–72 with
/// `CALSIM_ENSEMBLE_FRESH=1`, run in five batches and pooled: 30 % pressure ratio 1.014
/// (95 % interval 0.950 … 1.083), met; inclination +0.01° ± 0.37°, met.
#[test]
#[ignore]
fn multisphere_ensemble() {
    let name = "multisphere_ensemble";
    let Some(_) = tools::require_or_skip("liggghts", name) else {
        return;
    };
    let env = |k: &str, d: u64| -> u64 {
        std::env::var(k)
            .map(|v| {
                v.parse()
                    .unwrap_or_else(|_| panic!("{k}={v}: not a number"))
            })
            .unwrap_or(d)
    };
    let beds = env("CALSIM_ENSEMBLE_BEDS", 8);
    let first = env("CALSIM_ENSEMBLE_FIRST_SEED", 1);
    // CALSIM_ENSEMBLE_FRESH=1: LIGGGHTS drops its settling contact histories before
    // calendering, as the native engine (which starts the handed-over bed fresh).
    let fresh = env("CALSIM_ENSEMBLE_FRESH", 0) == 1;
    assert!(beds >= 2, "CALSIM_ENSEMBLE_BEDS: at least 2 beds");
    let tmp = tempfile::tempdir().unwrap();
    let base = std::env::var_os("CALSIM_TEST_KEEP")
        .map(|d| std::path::PathBuf::from(d).join(name))
        .unwrap_or_else(|| tmp.path().to_path_buf());
    let vb = ellipsoid_clump_volume_m3();
    let mut all: Vec<EnsembleBed> = Vec::new();
    let t_all = std::time::Instant::now();
    for seed in first..first + beds {
        let case = ellipsoid_case(Some(seed));
        let mut lp = ellipsoid_liggghts(&case);
        lp.drop_settling_contact_history = fresh;
        assert_eq!(lp.seed, seed);
        let root = base.join(format!("seed_{seed}"));
        std::fs::create_dir_all(&root).unwrap();
        let cached = root.join("liggghts.json").exists() && root.join("native.json").exists();
        let t0 = std::time::Instant::now();
        let lig = ellipsoid_liggghts_run(&lp, &root);
        let t_lig = t0.elapsed().as_secs_f64();
        let native_json = root.join("native.json");
        let t1 = std::time::Instant::now();
        let nat: Vec<calsim::model::Packing> = match std::fs::read_to_string(&native_json) {
            Ok(text) => serde_json::from_str(&text).unwrap(),
            Err(_) => {
                let native = calsim::dem::DemParams::from_case(&case);
                assert_eq!(native.timestep_s, Some(lp.timestep_s), "one time step");
                let out = rayon::ThreadPoolBuilder::new()
                    .num_threads(1)
                    .build()
                    .unwrap()
                    .install(|| calsim::dem::calender_from(&native, &lig.packings[0], &mut |_| {}))
                    .unwrap_or_else(|e| panic!("seed {seed}: native: {e}"));
                std::fs::write(&native_json, serde_json::to_string(&out.packings).unwrap())
                    .unwrap();
                out.packings
            }
        };
        eprintln!(
            "seed {seed}: LIGGGHTS {} steps ({t_lig:.0} s), native ({:.0} s){}",
            lig.steps,
            t1.elapsed().as_secs_f64(),
            if cached { " [cached]" } else { "" }
        );
        let (rl, rn) = (ensemble_rows(&lig.packings, vb), ensemble_rows(&nat, vb));
        assert_eq!(rl.len(), 4, "seed {seed}: LIGGGHTS degrees");
        assert_eq!(rn.len(), 4, "seed {seed}: native degrees");
        all.push(EnsembleBed {
            seed,
            liggghts: rl,
            native: rn,
        });
    }
    eprintln!("{beds} beds in {:.0} s wall", t_all.elapsed().as_secs_f64());

    let count = ellipsoid_case(None).particles.count as f64;
    let mut failed = Vec::new();
    for k in 0..4 {
        let deg = all[0].liggghts[k][0];
        eprintln!("\n=== degree {deg} % ===");
        eprintln!("seed | P native | P LIGGGHTS | ratio | incl native | incl LIGGGHTS | porosity native | porosity LIGGGHTS | bodies n/l");
        let (mut dlp, mut dinc, mut deps, mut pn, mut pl) =
            (vec![], vec![], vec![], vec![], vec![]);
        for bed in &all {
            let (seed, l, n) = (bed.seed, bed.liggghts[k], bed.native[k]);
            assert_eq!(n[0], deg);
            assert_eq!(l[0], deg);
            eprintln!(
                "{seed} | {:.4e} | {:.4e} | {:.4} | {:.2} | {:.2} | {:.5} | {:.5} | {}/{}",
                n[3],
                l[3],
                n[3] / l[3],
                n[2],
                l[2],
                n[1],
                l[1],
                n[4],
                l[4]
            );
            // No body (or sub-sphere) lost by either engine.
            assert_eq!(n[4], count, "seed {seed} at {deg} %: native bodies");
            assert_eq!(l[4], count, "seed {seed} at {deg} %: LIGGGHTS bodies");
            assert_eq!(n[5], 9.0 * count, "seed {seed} at {deg} %: native spheres");
            assert_eq!(
                l[5],
                9.0 * count,
                "seed {seed} at {deg} %: LIGGGHTS spheres"
            );
            assert!(
                (n[1] - l[1]).abs() < 0.01,
                "seed {seed} at {deg} %: porosity native {} vs LIGGGHTS {}",
                n[1],
                l[1]
            );
            if deg == 30.0 {
                assert!(
                    l[3] > 1e8,
                    "seed {seed}: LIGGGHTS pressure {} Pa at 30 %: the bed carries no load",
                    l[3]
                );
            }
            dinc.push(n[2] - l[2]);
            deps.push(n[1] - l[1]);
            if deg > 0.0 {
                dlp.push((n[3] / l[3]).ln());
                pn.push(n[3]);
                pl.push(l[3]);
            }
        }
        let (m, sd, se) = mean_sd_se(&deps);
        eprintln!("porosity difference native − LIGGGHTS: mean {m:+.2e} ± {se:.1e} (sd {sd:.1e})");
        let (m, sd, se) = mean_sd_se(&dinc);
        let v = decide(&dinc, 2.0);
        eprintln!(
            "inclination difference native − LIGGGHTS: mean {m:+.3}° ± {se:.3}° (sd {sd:.3}°, 95 % interval ±{:.3}°): criterion 2° {v:?}",
            t975(dinc.len() - 1) * se
        );
        if v == Verdict::Failed {
            failed.push(format!("inclination at {deg} %"));
        }
        if deg > 0.0 {
            let (m, sd, se) = mean_sd_se(&dlp);
            let h = t975(dlp.len() - 1) * se;
            let (mn, _, sen) = mean_sd_se(&pn);
            let (ml, _, sel) = mean_sd_se(&pl);
            eprintln!(
                "pressure: native mean {mn:.4e} ± {sen:.2e} Pa, LIGGGHTS mean {ml:.4e} ± {sel:.2e} Pa; ln(P_native/P_LIGGGHTS) mean {m:+.4} ± {se:.4} (sd {sd:.4}; ratio {:.4}, 95 % interval {:.4} … {:.4})",
                m.exp(),
                (m - h).exp(),
                (m + h).exp()
            );
            if deg == 30.0 {
                let v = decide(&dlp, 1.10f64.ln());
                eprintln!("pressure criterion at 30 % (|ln ratio| ≤ ln 1.10): {v:?}");
                if v == Verdict::Failed {
                    failed.push("pressure at 30 %".into());
                }
            }
        }
    }
    assert!(
        failed.is_empty(),
        "criteria failed on the ensemble: {failed:?}"
    );
}

/// The noise floor of [`multisphere_ensemble`] (ignored; `RAYON_NUM_THREADS=1 cargo test
/// --release --test dem_parity_studies multisphere_chaos_baseline -- --ignored --nocapture`):
/// how far the native engine differs from *itself* on one 6c bed when only its time step
/// changes by a physically irrelevant fraction. The native engine settles the bed of insertion seed
/// `CALSIM_CHAOS_SEED` (default 1; settling gravity 4e6 m/s² and at most 1.2e6 steps, as
/// [`ellipsoid_liggghts`]; no LIGGGHTS needed), then calenders its degree-0 packing from
/// fresh contacts, as the ensemble calenders LIGGGHTS' bed, once per time-step factor in
/// `CALSIM_CHAOS_DT_FACTORS` (comma separated, default 1, 0.995, …, 0.965). Printed per degree: the sd of ln P and of
/// the mean inclination over the runs. If the sd of ln P matches the engines' paired sd over
/// the ensemble (0.29–0.37), the engines differ on a bed by no more than the bed's chaos
/// does, and only the ensemble mean says anything about the engines. Asserted: no body lost,
/// the porosity equal within 1e-6 in every run (the plate positions do not depend on dt).
#[test]
#[ignore]
fn multisphere_chaos_baseline() {
    let seed: u64 = std::env::var("CALSIM_CHAOS_SEED")
        .map(|v| v.parse().expect("CALSIM_CHAOS_SEED: a number"))
        .unwrap_or(1);
    let factors: Vec<f64> = std::env::var("CALSIM_CHAOS_DT_FACTORS")
        .unwrap_or_else(|_| "1,0.995,0.99,0.985,0.98,0.975,0.97,0.965".into())
        .split(',')
        .map(|v| v.trim().parse().expect("CALSIM_CHAOS_DT_FACTORS: numbers"))
        .collect();
    assert!(factors.len() >= 2, "at least two time-step factors");
    let vb = ellipsoid_clump_volume_m3();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let case = ellipsoid_case(Some(seed));
    let count = case.particles.count as f64;
    let base = calsim::dem::DemParams::from_case(&case);
    let dt = base
        .timestep_s
        .expect("the like-for-like case fixes the time step");
    // Settle only (the 0 % snapshot is the settled bed), fast as the LIGGGHTS deck does.
    let mut settle = base.clone();
    settle.degrees_pct = vec![0.0];
    settle.settle_gravity_scale = 4e6 / settle.gravity_m_s2;
    // Capped at LIGGGHTS' 1.2e6 steps: the native energy criterion is not reached at this
    // step within the default time limit (2e-3 s, 6e7 steps, measured: over 17 minutes).
    settle.settle_max_time_s = 1.2e6 * dt;
    let t0 = std::time::Instant::now();
    let settled = pool
        .install(|| calsim::dem::run(&settle, &mut |_| {}))
        .unwrap_or_else(|e| panic!("seed {seed}: native settling: {e}"));
    let bed = &settled.packings[0];
    eprintln!(
        "seed {seed}: settled natively in {:.0} s ({} steps)",
        t0.elapsed().as_secs_f64(),
        settled.info.settle_steps
    );
    let mut runs: Vec<Vec<[f64; 6]>> = Vec::new();
    for f in &factors {
        let mut p = base.clone();
        p.timestep_s = Some(dt * f);
        let t1 = std::time::Instant::now();
        let pks = pool
            .install(|| calsim::dem::calender_from(&p, bed, &mut |_| {}))
            .unwrap_or_else(|e| panic!("dt × {f}: native calendering: {e}"))
            .packings;
        let rows = ensemble_rows(&pks, vb);
        assert_eq!(rows.len(), 4, "dt × {f}: degrees");
        eprintln!(
            "dt × {f}: {:.0} s; P at 10 / 20 / 30 %: {:.4e} / {:.4e} / {:.4e} Pa; inclination at 30 %: {:.2}°",
            t1.elapsed().as_secs_f64(),
            rows[1][3],
            rows[2][3],
            rows[3][3],
            rows[3][2]
        );
        for (r, r0) in rows.iter().zip(runs.first().unwrap_or(&rows)) {
            assert_eq!(r[4], count, "dt × {f} at {} %: bodies", r[0]);
            assert!(
                (r[1] - r0[1]).abs() < 1e-6,
                "dt × {f} at {} %: porosity {} vs {}",
                r[0],
                r[1],
                r0[1]
            );
        }
        runs.push(rows);
    }
    for k in 1..4 {
        let lp: Vec<f64> = runs.iter().map(|r| r[k][3].ln()).collect();
        let inc: Vec<f64> = runs.iter().map(|r| r[k][2]).collect();
        let (m, sd, _) = mean_sd_se(&lp);
        let (mi, sdi, _) = mean_sd_se(&inc);
        eprintln!(
            "{} %: {} runs; ln P mean {m:.4} sd {sd:.4} (P {:.4e} Pa, spread × {:.3}); inclination mean {mi:.2}° sd {sdi:.3}°",
            runs[0][k][0],
            lp.len(),
            m.exp(),
            sd.exp()
        );
    }
}
