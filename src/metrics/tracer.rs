//! Streamline (geometric) tortuosity τ = L_g / L_0 (seed eq. 21) by Pollock's
//! semi-analytic particle tracer on the face velocities of a [`FlowField`].
//!
//! Inside a voxel each velocity component varies linearly between its two face
//! values (the MAC interpolation), so `ds_b/dt = v1_b + A_b·s_b` integrates in
//! closed form: the time to reach each face is logarithmic, the exit face is the
//! one reached first, and every coordinate follows
//! `s_b(t) = s_b + v_b(s)·expm1(A_b t)/A_b` (Pollock 1988, the scheme of MODPATH).
//! This is exact for this velocity discretisation; the arc length inside a cell
//! is the sum of chords over [`TracerParams::samples_per_cell`] sub-steps of the
//! exact trajectory (exact for straight trajectories).
//!
//! Seeds sit on a regular sub-grid of every inflow face of the plane normal to
//! the flow at the start of the porous region; each seed is weighted by its
//! face's velocity, so the weighted mean is the flux-weighted mean streamline
//! length. Particles cross periodic boundaries (tracked with an unwrapped face
//! counter along the flow axis) and stop after travelling the porous length
//! `L_0` along the flow axis. A particle that stagnates, leaves through a
//! non-periodic side or exceeds [`TracerParams::max_cell_visits`] has stalled;
//! stalled seeds are excluded from the mean and counted in
//! [`TracerInfo::stalled_fraction`].
//!
//! [`trace_streamlines`] returns the traced paths themselves (points, speed,
//! length, tortuosity: [`Streamline`]) for a flux-weighted subset of the same seeds,
//! for visualisation (`crate::io::vtk::write_streamlines_vtp`).

use super::hydraulic::porous_layers;
use crate::model::FlowField;
/// The traced path type lives with the other shared data (the VTK writer reads it).
pub use crate::model::Streamline;
use rayon::prelude::*;

/// Tracer settings.
#[derive(Debug, Clone, PartialEq)]
pub struct TracerParams {
    /// At least this many seeds (more when inflow faces × sub-grid round up).
    pub min_seeds: usize,
    /// Chord sub-steps per cell for the arc length.
    pub samples_per_cell: usize,
    /// Cells a particle may visit before it counts as stalled; `None` = 50·(nx+ny+nz).
    pub max_cell_visits: Option<usize>,
}

impl Default for TracerParams {
    fn default() -> Self {
        TracerParams {
            min_seeds: 1000,
            samples_per_cell: 8,
            max_cell_visits: None,
        }
    }
}

/// Flux-weighted streamline tortuosity statistics.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TracerInfo {
    /// Flux-weighted mean of L_g / L_0 over seeds that arrived (NaN when none did).
    pub mean: f64,
    /// Flux-weighted standard deviation of L_g / L_0.
    pub std: f64,
    /// Seeds launched.
    pub seeds: usize,
    /// Fraction of seeds (by count) that stalled before travelling L_0.
    pub stalled_fraction: f64,
}

/// One launched particle: start cell, start local coordinate, weight.
struct Seed {
    cell: [usize; 3],
    s: [f64; 3],
    weight: f64,
}

/// The seeds of [`streamline_tortuosity`] and the tracer that follows them; with a z `window`
/// (see [`streamline_tortuosity_in`]) only streamlines of that window.
fn seeds_and_tracer<'a>(
    field: &'a FlowField,
    params: &TracerParams,
    window: Option<std::ops::Range<usize>>,
) -> Option<(Vec<Seed>, Tracer<'a>, usize)> {
    let a = field.direction.index();
    let layers = match &window {
        Some(w) if a == 2 => w.start.min(field.shape[2])..w.end.min(field.shape[2]),
        _ => porous_layers(field),
    };
    let in_window = |z: usize| window.as_ref().is_none_or(|w| a == 2 || w.contains(&z));
    let (b, c) = ((a + 1) % 3, (a + 2) % 3);
    let start = layers.start;
    let porous_len = layers.end - layers.start;
    let n = field.shape;

    // Inflow faces on the start plane.
    let mut faces = Vec::new();
    for q in 0..n[c] {
        for p in 0..n[b] {
            let mut idx = [0usize; 3];
            idx[a] = start;
            idx[b] = p;
            idx[c] = q;
            let u = field.face_velocity_m_s[a]
                [field.face_index(field.direction, idx[0], idx[1], idx[2])];
            if u > 0.0 && in_window(idx[2]) && field.fluid[field.cell_index(idx[0], idx[1], idx[2])]
            {
                faces.push((idx, u));
            }
        }
    }
    if faces.is_empty() || porous_len == 0 {
        return None;
    }
    let m = ((params.min_seeds.max(1) as f64 / faces.len() as f64)
        .sqrt()
        .ceil() as usize)
        .max(1);
    let mut seeds = Vec::with_capacity(faces.len() * m * m);
    for (cell, u) in &faces {
        for qq in 0..m {
            for pp in 0..m {
                let mut s = [0.0; 3];
                s[b] = (pp as f64 + 0.5) / m as f64;
                s[c] = (qq as f64 + 0.5) / m as f64;
                seeds.push(Seed {
                    cell: *cell,
                    s,
                    weight: *u,
                });
            }
        }
    }
    let max_visits = params.max_cell_visits.unwrap_or(50 * (n[0] + n[1] + n[2]));
    let tracer = Tracer {
        field,
        axis: a,
        target_face: start + porous_len,
        samples: params.samples_per_cell.max(1),
        max_visits,
    };
    Some((seeds, tracer, porous_len))
}

/// The traced paths of at most `max_lines` seeds of [`streamline_tortuosity`],
/// drawn flux-weighted: seed `i` is taken where the cumulative seed flux first
/// passes `(j + ½)/max_lines` of the total, j = 0, 1, … (systematic sampling, so
/// fast channels get proportionally more lines, as in the flux-weighted mean).
/// Deterministic; empty when nothing flows into the porous region.
pub fn trace_streamlines(
    field: &FlowField,
    params: &TracerParams,
    max_lines: usize,
) -> Vec<Streamline> {
    let Some((seeds, tracer, porous_len)) = seeds_and_tracer(field, params, None) else {
        return Vec::new();
    };
    if max_lines == 0 {
        return Vec::new();
    }
    let total: f64 = seeds.iter().map(|s| s.weight).sum();
    let mut chosen = Vec::with_capacity(max_lines.min(seeds.len()));
    let mut cum = 0.0;
    let mut j = 0usize;
    for (i, seed) in seeds.iter().enumerate() {
        cum += seed.weight;
        let mut take = false;
        while j < max_lines && cum >= (j as f64 + 0.5) / max_lines as f64 * total {
            take = true;
            j += 1;
        }
        if take {
            chosen.push(i);
        }
    }
    let h = field.voxel_size_m;
    let l0 = porous_len as f64;
    chosen
        .par_iter()
        .map(|&i| {
            let seed = &seeds[i];
            let mut path = Path::default();
            let len = tracer.trace_path(seed, Some(&mut path));
            let (length, stalled) = match len {
                Some(l) => (l, false),
                None => (path.length, true),
            };
            Streamline {
                points_m: path.points.iter().map(|p| p.map(|q| q * h)).collect(),
                speed_m_s: path.speed,
                weight: seed.weight,
                length_m: length * h,
                tortuosity: if stalled { f64::NAN } else { length / l0 },
                stalled,
            }
        })
        .collect()
}

/// Flux-weighted streamline tortuosity of `field` along its flow direction.
pub fn streamline_tortuosity(field: &FlowField, params: &TracerParams) -> TracerInfo {
    streamline_tortuosity_in(field, params, None)
}

/// [`streamline_tortuosity`] of the streamlines of the z layers `window` of the field's grid
/// (None: the whole porous region). Along z the streamlines start on the window's low plane
/// and end on its high plane (L_0 = the window's thickness); along x or y they start in the
/// window's part of the inflow plane and run the full length.
pub fn streamline_tortuosity_in(
    field: &FlowField,
    params: &TracerParams,
    window: Option<std::ops::Range<usize>>,
) -> TracerInfo {
    let Some((seeds, tracer, porous_len)) = seeds_and_tracer(field, params, window) else {
        return TracerInfo {
            mean: f64::NAN,
            std: f64::NAN,
            seeds: 0,
            stalled_fraction: 1.0,
        };
    };
    let lengths: Vec<Option<f64>> = seeds.par_iter().map(|s| tracer.trace(s)).collect();

    let l0 = porous_len as f64;
    let (mut w_sum, mut wt_sum, mut stalled) = (0.0, 0.0, 0usize);
    for (seed, len) in seeds.iter().zip(&lengths) {
        match len {
            Some(l) => {
                w_sum += seed.weight;
                wt_sum += seed.weight * l / l0;
            }
            None => stalled += 1,
        }
    }
    let mean = if w_sum > 0.0 {
        wt_sum / w_sum
    } else {
        f64::NAN
    };
    let mut var = 0.0;
    for (seed, len) in seeds.iter().zip(&lengths) {
        if let Some(l) = len {
            var += seed.weight * (l / l0 - mean).powi(2);
        }
    }
    let std = if w_sum > 0.0 {
        (var / w_sum).sqrt()
    } else {
        f64::NAN
    };
    TracerInfo {
        mean,
        std,
        seeds: seeds.len(),
        stalled_fraction: stalled as f64 / seeds.len() as f64,
    }
}

struct Tracer<'a> {
    field: &'a FlowField,
    axis: usize,
    /// Unwrapped face index along the flow axis where the porous region ends.
    target_face: usize,
    samples: usize,
    max_visits: usize,
}

/// A trajectory being recorded (voxel units).
#[derive(Default)]
struct Path {
    points: Vec<[f64; 3]>,
    speed: Vec<f64>,
    length: f64,
}

impl Path {
    fn push(&mut self, p: [f64; 3], speed: f64) {
        self.points.push(p);
        self.speed.push(speed);
    }
}

/// Below this relative change across a cell, a component is treated as uniform.
const UNIFORM_TOL: f64 = 1e-9;

impl Tracer<'_> {
    /// Position (voxel units, unwrapped by `shift`) of local coordinate `s` in `cell`.
    fn point(&self, cell: [usize; 3], s: [f64; 3], shift: [f64; 3]) -> [f64; 3] {
        [0, 1, 2].map(|b| cell[b] as f64 + s[b] + shift[b])
    }

    /// |u| of the MAC interpolation (each component linear between its faces) at `s`.
    fn speed(&self, cell: [usize; 3], s: [f64; 3]) -> f64 {
        let mut sq = 0.0;
        for (b, &sb) in s.iter().enumerate() {
            let lo = self.face_u(b, cell, false);
            let hi = self.face_u(b, cell, true);
            let v = lo + (hi - lo) * sb;
            sq += v * v;
        }
        sq.sqrt()
    }

    fn face_u(&self, b: usize, cell: [usize; 3], high: bool) -> f64 {
        let mut idx = cell;
        if high {
            idx[b] += 1;
        }
        let f = self.field;
        let axis = crate::model::Axis::ALL[b];
        f.face_velocity_m_s[b][f.face_index(axis, idx[0], idx[1], idx[2])]
    }

    /// Path length (in voxel units) from `seed` until it has advanced the porous
    /// length along the flow axis; `None` when it stalls.
    fn trace(&self, seed: &Seed) -> Option<f64> {
        self.trace_path(seed, None)
    }

    /// [`Self::trace`], recording the trajectory into `path` when given.
    fn trace_path(&self, seed: &Seed, mut path: Option<&mut Path>) -> Option<f64> {
        let f = self.field;
        let n = f.shape;
        let a = self.axis;
        let mut cell = seed.cell;
        let mut s = seed.s;
        let mut wraps: usize = 0; // times the particle crossed the high periodic end of the flow axis
        let mut back_wraps: usize = 0;
        let mut length = 0.0;
        // Unwrapped cell offset (periodic crossings) of the recorded path, voxel units.
        let mut shift = [0.0f64; 3];
        if let Some(p) = path.as_deref_mut() {
            p.push(self.point(cell, s, shift), self.speed(cell, s));
        }
        for _ in 0..self.max_visits {
            if !f.fluid[f.cell_index(cell[0], cell[1], cell[2])] {
                return None;
            }
            // Per-axis linear velocity inside the cell and time to exit.
            let mut v1 = [0.0; 3];
            let mut slope = [0.0; 3];
            let mut vp = [0.0; 3];
            let mut t_exit = f64::INFINITY;
            let mut exit = None;
            for b in 0..3 {
                let lo = self.face_u(b, cell, false);
                let hi = self.face_u(b, cell, true);
                v1[b] = lo;
                slope[b] = hi - lo;
                vp[b] = lo + slope[b] * s[b];
                let scale = lo.abs().max(hi.abs());
                if scale == 0.0 {
                    continue;
                }
                let tiny = 1e-12 * scale;
                let uniform = slope[b].abs() <= UNIFORM_TOL * scale;
                let t = if vp[b] > tiny && hi > 0.0 {
                    if uniform {
                        (1.0 - s[b]) / vp[b]
                    } else {
                        (hi / vp[b]).ln() / slope[b]
                    }
                } else if vp[b] < -tiny && lo < 0.0 {
                    if uniform {
                        s[b] / -vp[b]
                    } else {
                        (lo / vp[b]).ln() / slope[b]
                    }
                } else {
                    f64::INFINITY
                };
                if t < t_exit {
                    t_exit = t;
                    exit = Some((b, vp[b] > 0.0));
                }
            }
            let (eb, up) = exit?;
            if !t_exit.is_finite() || t_exit < 0.0 {
                return None;
            }
            // Arc length along the exact trajectory by chords.
            let pos = |t: f64| -> [f64; 3] {
                let mut p = [0.0; 3];
                for b in 0..3 {
                    let scale = v1[b].abs().max((v1[b] + slope[b]).abs());
                    p[b] = if slope[b].abs() <= UNIFORM_TOL * scale {
                        s[b] + vp[b] * t
                    } else {
                        s[b] + vp[b] * (slope[b] * t).exp_m1() / slope[b]
                    };
                }
                p
            };
            let mut prev = s;
            for q in 1..=self.samples {
                let mut p = pos(t_exit * q as f64 / self.samples as f64);
                if q == self.samples {
                    p[eb] = if up { 1.0 } else { 0.0 };
                }
                let d = [p[0] - prev[0], p[1] - prev[1], p[2] - prev[2]];
                length += (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                prev = p;
                if let Some(rec) = path.as_deref_mut() {
                    let pc = p.map(|v| v.clamp(0.0, 1.0));
                    rec.push(self.point(cell, pc, shift), self.speed(cell, pc));
                    rec.length = length;
                }
            }
            s = prev;
            for v in s.iter_mut() {
                *v = v.clamp(0.0, 1.0);
            }
            // Move into the neighbour across the exit face.
            if up {
                if cell[eb] + 1 == n[eb] {
                    if !f.periodic[eb] {
                        // Leaving through the far end of a non-periodic flow axis counts
                        // as arrival only if that is the target; otherwise stalled.
                        return (eb == a
                            && cell[eb] + 1 + wraps * n[a]
                                == self.target_face + back_wraps * n[a])
                            .then_some(length);
                    }
                    cell[eb] = 0;
                    shift[eb] += n[eb] as f64;
                    if eb == a {
                        wraps += 1;
                    }
                } else {
                    cell[eb] += 1;
                }
                s[eb] = 0.0;
                if eb == a && cell[a] + wraps * n[a] == self.target_face + back_wraps * n[a] {
                    return Some(length);
                }
            } else {
                if cell[eb] == 0 {
                    if !f.periodic[eb] {
                        return None;
                    }
                    cell[eb] = n[eb] - 1;
                    shift[eb] -= n[eb] as f64;
                    if eb == a {
                        back_wraps += 1;
                    }
                } else {
                    cell[eb] -= 1;
                }
                s[eb] = 1.0;
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Axis, FlowBoundary};

    /// A field with constant velocity `u` on every face of an all-fluid periodic box.
    fn uniform(shape: [usize; 3], u: [f64; 3], direction: Axis) -> FlowField {
        let boundary = FlowBoundary::Periodic {
            pressure_gradient_pa_m: 1.0,
        };
        FlowField::uniform(shape, u, direction, boundary)
    }

    #[test]
    fn uniform_flow_has_unit_tortuosity() {
        let f = uniform([8, 6, 5], [0.0, 0.0, 1e-3], Axis::Z);
        let t = streamline_tortuosity(&f, &TracerParams::default());
        assert!(t.seeds >= 1000, "{t:?}");
        assert!((t.mean - 1.0).abs() < 1e-12, "{t:?}");
        assert!(t.std < 1e-12 && t.stalled_fraction == 0.0, "{t:?}");
    }

    #[test]
    fn inclined_uniform_flow_gives_one_over_cos() {
        // Flow at θ to x in the x-z plane, across periodic z boundaries.
        for theta_deg in [10.0f64, 30.0, 45.0, 60.0] {
            let th = theta_deg.to_radians();
            let f = uniform([16, 4, 7], [th.cos(), 0.0, th.sin()], Axis::X);
            let t = streamline_tortuosity(&f, &TracerParams::default());
            let want = 1.0 / th.cos();
            assert!(
                (t.mean - want).abs() < 1e-9 * want,
                "θ={theta_deg}: {t:?} vs {want}"
            );
            assert_eq!(t.stalled_fraction, 0.0);
        }
    }

    #[test]
    fn traced_paths_of_inclined_flow_are_straight_unwrapped_lines() {
        // Flow at 30° to x in the x-z plane on a 16×4×7 periodic box: every line
        // advances 16 cells along x and tan 30°·16 along z, crossing the z seam.
        let th = 30f64.to_radians();
        let f = uniform([16, 4, 7], [th.cos(), 0.0, th.sin()], Axis::X);
        let p = TracerParams::default();
        let lines = trace_streamlines(&f, &p, 50);
        assert_eq!(lines.len(), 50);
        let h = f.voxel_size_m;
        for l in &lines {
            assert!(!l.stalled);
            assert!((l.tortuosity - 1.0 / th.cos()).abs() < 1e-9, "{l:?}");
            assert!((l.length_m - 16.0 * h / th.cos()).abs() < 1e-9 * h);
            let (a, b) = (l.points_m[0], *l.points_m.last().unwrap());
            assert!((b[0] - a[0] - 16.0 * h).abs() < 1e-9 * h);
            assert!(
                (b[2] - a[2] - 16.0 * h * th.tan()).abs() < 1e-9 * h,
                "{a:?} {b:?}"
            );
            assert_eq!(l.points_m.len(), l.speed_m_s.len());
            assert!(l.speed_m_s.iter().all(|v| (v - 1.0).abs() < 1e-12));
        }
        // Deterministic, and no more lines than seeds.
        assert_eq!(trace_streamlines(&f, &p, 50), lines);
        let all = trace_streamlines(&f, &p, 1_000_000);
        assert_eq!(all.len(), streamline_tortuosity(&f, &p).seeds);
        assert!(trace_streamlines(&f, &p, 0).is_empty());
    }

    #[test]
    fn stagnant_field_stalls_every_seed() {
        let mut f = uniform([4, 4, 4], [1.0, 0.0, 0.0], Axis::X);
        // Block the x faces of layer 2: every particle stops there.
        let s = f.face_shape(Axis::X);
        for k in 0..s[2] {
            for j in 0..s[1] {
                let idx = f.face_index(Axis::X, 2, j, k);
                f.face_velocity_m_s[0][idx] = 0.0;
            }
        }
        let t = streamline_tortuosity(&f, &TracerParams::default());
        assert_eq!(t.stalled_fraction, 1.0, "{t:?}");
        assert!(t.mean.is_nan());
    }

    #[test]
    fn linear_shear_in_a_cell_is_integrated_exactly() {
        // u_x grows linearly along x inside each cell while u_y is constant:
        // the exit point is analytic, x(t) = (v1 e^{At} - v1)/A.
        let mut f = uniform([1, 1, 1], [1.0, 0.0, 0.0], Axis::X);
        f.periodic = [true, true, true];
        // Face velocities along x: low 1, high 2 would violate periodicity on a
        // 1-cell box; use 2 cells with faces 1, 2, 1 instead.
        f.shape = [2, 1, 1];
        f.fluid = vec![true; 2];
        f.pressure_pa = vec![0.0; 2];
        f.face_velocity_m_s = [vec![1.0, 2.0, 1.0], vec![0.5; 4], vec![0.0; 4]];
        let t = streamline_tortuosity(
            &f,
            &TracerParams {
                min_seeds: 1,
                samples_per_cell: 2000,
                max_cell_visits: None,
            },
        );
        // Cell 0: dx/dt = 1 + x, exit at t = ln 2; cell 1: dx/dt = 2 - x, exit at t = ln 2.
        // dy = 0.5 per unit time; path length = ∫ sqrt(u_x² + 0.25) dt over both cells.
        let mut want = 0.0;
        let steps = 200_000;
        let dt = 2f64.ln() / steps as f64;
        for q in 0..steps {
            let tm = (q as f64 + 0.5) * dt;
            let ux = (tm).exp(); // cell 0: x = e^t − 1, u = e^t
            want += 2.0 * (ux * ux + 0.25).sqrt() * dt; // cell 1 mirrors cell 0
        }
        assert!(
            (t.mean * 2.0 - want).abs() < 1e-6,
            "{} vs {want}",
            t.mean * 2.0
        );
    }
}
