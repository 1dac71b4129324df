//! Building the bed: particle templates from the case, random insertion without
//! initial overlaps, gravity-driven settling, then bond formation.
//!
//! Insertion: bodies are placed one by one at uniformly random positions (and, for
//! clumps, uniformly random orientations) in a column above the bottom plate whose
//! height gives a bounding-sphere volume fraction of 0.2; a position whose bounding
//! sphere overlaps an earlier one is redrawn (the column grows by 20 % after 2000
//! failed draws). Settling: the top plate is parked above the column, gravity is
//! `gravity × settle_gravity_scale`, and the bed has settled when the mean kinetic
//! energy per body is below `settle_energy_ratio × m g d` after at least the free-fall
//! time of the column.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::bodies::Template;
use super::output::{DemPhase, DemProgress};
use super::params::{DemParams, Shape};
use super::system::System;
use super::vec3::{dot, qnormalize, Quat, V3};
use crate::model::ClumpLayout;
use crate::{Error, Result};

/// One template per size class, the number of bodies of each, and the clump volume error.
pub fn templates(params: &DemParams) -> Result<(Vec<Template>, Vec<usize>, Option<f64>)> {
    let p = &params.particles;
    let mut ts = Vec::new();
    let mut err = None;
    for &(d, _) in &p.sizes {
        ts.push(match p.shape {
            Shape::Sphere => Template::sphere(d),
            Shape::Ellipsoid {
                aspect_ratio,
                spheres,
            } => {
                let l = ClumpLayout::ellipsoid(d, aspect_ratio, spheres)
                    .map_err(|e| Error::stage("dem", format!("particles: {e}")))?;
                err = Some(l.volume_error);
                Template::clump(&l)
            }
        });
    }
    Ok((ts, class_counts(&p.sizes, p.count), err))
}

/// Number of bodies per size class: largest-remainder rounding of fraction × count.
pub fn class_counts(sizes: &[(f64, f64)], count: usize) -> Vec<usize> {
    let total: f64 = sizes.iter().map(|s| s.1).sum();
    let exact: Vec<f64> = sizes.iter().map(|s| s.1 / total * count as f64).collect();
    let mut n: Vec<usize> = exact.iter().map(|x| x.floor() as usize).collect();
    let mut rest: Vec<(usize, f64)> = exact
        .iter()
        .enumerate()
        .map(|(i, x)| (i, x - x.floor()))
        .collect();
    rest.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
    let mut missing = count - n.iter().sum::<usize>();
    for (i, _) in rest {
        if missing == 0 {
            break;
        }
        n[i] += 1;
        missing -= 1;
    }
    n
}

/// Uniform random unit quaternion (Shoemake).
fn random_quat(rng: &mut ChaCha8Rng) -> Quat {
    let (u1, u2, u3): (f64, f64, f64) = (rng.random(), rng.random(), rng.random());
    let tau = std::f64::consts::TAU;
    let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
    qnormalize([
        a * (tau * u2).sin(),
        a * (tau * u2).cos(),
        b * (tau * u3).sin(),
        b * (tau * u3).cos(),
    ])
}

/// Place all bodies without overlaps; returns the column top.
pub fn insert(
    sys: &mut System,
    params: &DemParams,
    templates: &[Template],
    counts: &[usize],
) -> Result<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(params.seed);
    let sizes = &params.particles.sizes;
    let order: Vec<usize> = if !params.particles.diameters.is_empty() {
        // The case's own list (same for both engines): map each diameter to its class.
        params
            .particles
            .diameters
            .iter()
            .map(|d| {
                (0..sizes.len())
                    .min_by(|&a, &b| (sizes[a].0 - d).abs().total_cmp(&(sizes[b].0 - d).abs()))
                    .unwrap_or(0)
            })
            .collect()
    } else {
        let mut order: Vec<usize> = counts
            .iter()
            .enumerate()
            .flat_map(|(i, &n)| std::iter::repeat_n(i, n))
            .collect();
        // Fisher–Yates with the case seed: size classes are mixed through the column.
        for i in (1..order.len()).rev() {
            let j = rng.random_range(0..=i);
            order.swap(i, j);
        }
        order
    };
    let l = params.box_side_m;
    let vol: f64 = order
        .iter()
        .map(|&t| 4.0 / 3.0 * std::f64::consts::PI * templates[t].bounding_radius_m.powi(3))
        .sum();
    let auto = (vol / (0.2 * l * l)).max(
        2.0 * templates
            .iter()
            .map(|t| t.bounding_radius_m)
            .fold(0.0, f64::max),
    );
    let mut height = params.insert_height_m.unwrap_or(auto);
    let mut placed: Vec<(V3, f64)> = Vec::with_capacity(order.len());
    for &t in &order {
        let rb = templates[t].bounding_radius_m;
        let mut tries = 0;
        let pos = loop {
            let p = [
                rng.random::<f64>() * l,
                rng.random::<f64>() * l,
                rb + rng.random::<f64>() * (height - 2.0 * rb).max(0.0),
            ];
            let free = placed.iter().all(|(q, rq)| {
                let d = sys.pbox.separation(p, *q);
                dot(d, d) >= (rb + rq) * (rb + rq)
            });
            if free {
                break p;
            }
            tries += 1;
            if tries % 2000 == 0 {
                height *= 1.2;
            }
            if tries > 200_000 {
                return Err(Error::stage(
                    "dem",
                    "could not insert the particles without overlaps (box too small for the count?)",
                ));
            }
        };
        let q = if templates[t].clump {
            random_quat(&mut rng)
        } else {
            [1.0, 0.0, 0.0, 0.0]
        };
        placed.push((pos, rb));
        sys.add_body(&templates[t], pos, q, [0.0; 3], [0.0; 3]);
    }
    Ok(height)
}

/// Settle under (scaled) gravity; returns the number of steps, a warning if the
/// bed did not come to rest within `settle_max_time_s`, and the largest body speed seen
/// (sampled every 200 steps: the impact speed of the fall, ≈ √(2 g h)).
pub fn settle(
    sys: &mut System,
    params: &DemParams,
    column_top: f64,
    progress: &mut dyn FnMut(DemProgress),
) -> (u64, Option<String>, f64) {
    let g = params.gravity_m_s2 * params.settle_gravity_scale;
    sys.gravity = g;
    sys.plates.top_z = column_top + 10.0 * params.max_diameter_m();
    sys.plates.top_vz = 0.0;
    sys.invalidate();
    let t_fall = (2.0 * column_top / g).sqrt();
    let start = sys.steps;
    let check = 200;
    let mut fastest: f64 = 0.0;
    loop {
        for _ in 0..check {
            sys.step();
        }
        let t = sys.time;
        let speed = sys.max_speed();
        if !speed.is_finite() {
            return (
                sys.steps - start,
                Some(
                    "settling diverged (non-finite velocities): the time step is too large".into(),
                ),
                fastest,
            );
        }
        fastest = fastest.max(speed);
        progress(DemProgress {
            phase: DemPhase::Settle,
            degree_reached_pct: 0.0,
            fraction: (t / (3.0 * t_fall)).min(0.99),
            step: sys.steps,
        });
        let b = &sys.bodies;
        let n = b.n_bodies().max(1) as f64;
        let ke_mean = b.kinetic_energy() / n;
        let scale: f64 = (0..b.n_bodies())
            .map(|k| b.mass[k] * g * 2.0 * b.semi_axes[k][1])
            .sum::<f64>()
            / n;
        if t > t_fall && ke_mean < params.settle_energy_ratio * scale {
            return (sys.steps - start, None, fastest);
        }
        if t > params.settle_max_time_s {
            return (
                sys.steps - start,
                Some(format!(
                    "settling stopped at the time limit {:.3e} s with bodies still moving at up to {:.3e} m/s",
                    params.settle_max_time_s,
                    speed,
                )),
                fastest,
            );
        }
    }
}
