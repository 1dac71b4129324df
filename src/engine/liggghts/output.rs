//! Parsing what a LIGGGHTS run leaves: the `CALSIM_*` lines the decks print,
//! thermo lines (progress), ERROR lines, `post/pressure.txt`, and the snapshot
//! dumps → [`Packing`]s.
//!
//! Multi-sphere bodies: the dump carries each sub-sphere's body id (`mol`).
//! The body's centre is the mean of its sub-sphere centres (the layout is
//! symmetric about the centre of mass) and its long axis is the direction
//! between its two farthest sub-spheres; the quaternion is the shortest-arc
//! rotation taking body x onto that axis (the roll about the symmetry axis is
//! not recoverable from sphere positions and does not matter for an
//! axisymmetric clump). Its velocity is the mean sub-sphere velocity and its
//! spin the sub-spheres' `omegax omegay omegaz` (every sub-sphere of a
//! `fix multisphere` body carries the body's ω), zero in older dumps without them.

use super::params::LiggghtsParams;
use crate::io::liggghts_dump::{read_dump, DumpFrame};
use crate::model::{Body, Packing, Sphere};
use crate::{Error, Result};
use std::collections::BTreeMap;
use std::path::Path;

/// A `CALSIM_SNAPSHOT` line.
#[derive(Debug, Clone, PartialEq)]
pub struct SnapshotLine {
    pub degree_label: String,
    pub step: u64,
    pub plate_z_m: f64,
    pub force_z_n: f64,
}

/// What the output stream told us.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RunLog {
    pub version: Option<String>,
    pub errors: Vec<String>,
    pub warnings: Vec<String>,
    pub settle_max_steps: Option<u64>,
    /// (step, kinetic energy, bed top z in LIGGGHTS coordinates)
    pub settled: Option<(u64, f64, f64)>,
    /// (first calendering step, calendering steps, settled bed height)
    pub calender: Option<(u64, u64, f64)>,
    pub snapshots: Vec<SnapshotLine>,
    pub done_step: Option<u64>,
    pub last_step: Option<u64>,
}

fn field<T: std::str::FromStr>(words: &[&str], key: &str) -> Option<T> {
    words
        .iter()
        .position(|w| *w == key)
        .and_then(|i| words.get(i + 1))
        .and_then(|w| w.parse().ok())
}

impl RunLog {
    /// Feed one output line; returns a progress fraction in [0, 1] when the line moves it.
    pub fn line(&mut self, line: &str) -> Option<f64> {
        let t = line.trim();
        if t.starts_with("LIGGGHTS (Version") {
            self.version = Some(
                t.trim_start_matches("LIGGGHTS (Version ")
                    .split(',')
                    .next()
                    .unwrap_or(t)
                    .to_string(),
            );
            return None;
        }
        if t.starts_with("ERROR") {
            self.errors.push(t.to_string());
            return None;
        }
        if t.starts_with("WARNING: ") && t.len() > 10 {
            if self.warnings.len() < 20 && !self.warnings.iter().any(|w| w == t) {
                self.warnings.push(t.to_string());
            }
            return None;
        }
        let words: Vec<&str> = t.split_whitespace().collect();
        match words.first().copied() {
            Some("CALSIM_PHASE") if words.get(1) == Some(&"settle") => {
                self.settle_max_steps = field(&words, "max_steps");
                Some(0.0)
            }
            Some("CALSIM_SETTLED") => {
                let step = field(&words, "step").unwrap_or(0);
                self.settled = Some((
                    step,
                    field(&words, "ke").unwrap_or(f64::NAN),
                    field(&words, "bed_top").unwrap_or(f64::NAN),
                ));
                Some(SETTLE_SHARE)
            }
            Some("CALSIM_PHASE") if words.get(1) == Some(&"calender") => {
                self.calender = Some((
                    field(&words, "start").unwrap_or(0),
                    field(&words, "steps").unwrap_or(0),
                    field(&words, "bed_height").unwrap_or(f64::NAN),
                ));
                Some(SETTLE_SHARE)
            }
            Some("CALSIM_SNAPSHOT") => {
                let s = SnapshotLine {
                    degree_label: words.get(2).map(|w| w.to_string()).unwrap_or_default(),
                    step: field(&words, "step").unwrap_or(0),
                    plate_z_m: field(&words, "plate_z").unwrap_or(f64::NAN),
                    force_z_n: field(&words, "force_z").unwrap_or(f64::NAN),
                };
                self.last_step = Some(s.step);
                self.snapshots.push(s);
                None
            }
            Some("CALSIM_DONE") => {
                self.done_step = field(&words, "step");
                Some(1.0)
            }
            Some(w) if w.bytes().all(|b| b.is_ascii_digit()) && words.len() >= 4 => {
                // A thermo line: step first.
                let step: u64 = w.parse().ok()?;
                if words[1..].iter().any(|x| x.parse::<f64>().is_err()) {
                    return None;
                }
                self.last_step = Some(step);
                match (self.calender, self.settle_max_steps) {
                    (Some((start, n, _)), _) if n > 0 => Some(
                        SETTLE_SHARE
                            + (1.0 - SETTLE_SHARE)
                                * ((step.saturating_sub(start)) as f64 / n as f64).min(1.0),
                    ),
                    (None, Some(max)) if max > 0 => {
                        Some(SETTLE_SHARE * (step as f64 / max as f64).min(1.0))
                    }
                    _ => None,
                }
            }
            _ => None,
        }
    }
}

/// Share of the progress bar given to settling.
const SETTLE_SHARE: f64 = 0.3;

/// Read `post/pressure.txt`: (step, plate z, force z) rows.
pub fn read_history(path: &Path) -> Result<Vec<(u64, f64, f64)>> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(Error::io(path, e)),
    };
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let t = line.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        let w: Vec<&str> = t.split_whitespace().collect();
        let bad = || {
            Error::input(
                path,
                format!(
                    "line {}: expected `step plate_z force_z`, found `{t}`",
                    i + 1
                ),
            )
        };
        if w.len() != 3 {
            return Err(bad());
        }
        let step: u64 = w[0].parse().map_err(|_| bad())?;
        let z: f64 = w[1].parse().map_err(|_| bad())?;
        let f: f64 = w[2].parse().map_err(|_| bad())?;
        out.push((step, z, f));
    }
    Ok(out)
}

/// Turn one snapshot dump into a [`Packing`].
pub fn packing_from_dump(
    p: &LiggghtsParams,
    path: &Path,
    degree_pct: f64,
    plate_z_m: f64,
    force_z_n: f64,
) -> Result<Packing> {
    let frames = read_dump(path)?;
    let frame = frames
        .last()
        .ok_or_else(|| Error::input(path, "dump has no frame"))?;
    packing_from_frame(p, path, frame, degree_pct, plate_z_m, force_z_n)
}

/// Turn a dump frame into a [`Packing`] (positions shifted back by the x/y offset).
pub fn packing_from_frame(
    p: &LiggghtsParams,
    path: &Path,
    frame: &DumpFrame,
    degree_pct: f64,
    plate_z_m: f64,
    force_z_n: f64,
) -> Result<Packing> {
    let cols = frame.require_columns(path, &["id", "radius", "x", "y", "z", "vx", "vy", "vz"])?;
    let mol = frame.column("mol");
    // Spin of each sub-sphere (= its body's ω in fix multisphere); dumps written
    // before calsim recorded it have no such columns and give zero spins.
    let omega = match (
        frame.column("omegax"),
        frame.column("omegay"),
        frame.column("omegaz"),
    ) {
        (Some(x), Some(y), Some(z)) => Some([x, y, z]),
        _ => None,
    };
    let mut spins: Vec<[f64; 3]> = Vec::with_capacity(frame.n_atoms());
    let l = p.box_side_m;
    let o = p.origin_xy_m();
    let wrap = |x: f64| {
        let w = (x - o).rem_euclid(l);
        if w >= l {
            0.0
        } else {
            w
        }
    };
    let mut spheres = Vec::with_capacity(frame.n_atoms());
    let mut by_body: BTreeMap<u64, Vec<usize>> = BTreeMap::new();
    for i in 0..frame.n_atoms() {
        let r = frame.row(i);
        let id = r[cols[0]] as u64;
        if let Some(m) = mol {
            let b = r[m];
            if b >= 0.0 {
                by_body.entry(b as u64).or_default().push(spheres.len());
            }
        }
        spins.push(omega.map_or([0.0; 3], |c| [r[c[0]], r[c[1]], r[c[2]]]));
        spheres.push(Sphere {
            id,
            body: None,
            radius_m: r[cols[1]],
            position_m: [wrap(r[cols[2]]), wrap(r[cols[3]]), r[cols[4]]],
            velocity_m_s: [r[cols[5]], r[cols[6]], r[cols[7]]],
        });
    }
    let mut bodies = Vec::with_capacity(by_body.len());
    for (bid, members) in &by_body {
        let body_index = bodies.len();
        let base = spheres[members[0]].position_m;
        // Unwrap the members next to the first one (minimum image in x, y).
        let unwrapped: Vec<[f64; 3]> = members
            .iter()
            .map(|&k| {
                let q = spheres[k].position_m;
                let mut u = q;
                for a in 0..2 {
                    let d = q[a] - base[a];
                    u[a] = base[a] + d - l * (d / l).round();
                }
                u
            })
            .collect();
        let n = unwrapped.len() as f64;
        let mut c = [0.0; 3];
        let mut v = [0.0; 3];
        let mut w = [0.0; 3];
        for (k, u) in members.iter().zip(&unwrapped) {
            for a in 0..3 {
                c[a] += u[a] / n;
                // The layout is symmetric about the centre of mass, so the mean
                // sub-sphere velocity is the body's (the ω × arm terms cancel).
                v[a] += spheres[*k].velocity_m_s[a] / n;
                w[a] += spins[*k][a] / n;
            }
        }
        // Farthest pair of sub-spheres → long axis.
        let mut best = (0.0, [1.0, 0.0, 0.0]);
        for i in 0..unwrapped.len() {
            for j in i + 1..unwrapped.len() {
                let d = [
                    unwrapped[j][0] - unwrapped[i][0],
                    unwrapped[j][1] - unwrapped[i][1],
                    unwrapped[j][2] - unwrapped[i][2],
                ];
                let len2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                if len2 > best.0 {
                    best = (len2, d);
                }
            }
        }
        let d_short = 2.0
            * members
                .iter()
                .map(|&k| spheres[k].radius_m)
                .fold(0.0, f64::max);
        let semi = match p.clump_for_sphere_count(members.len(), d_short, best.0.sqrt())? {
            Some(s) => s,
            None => [0.5 * d_short; 3],
        };
        for &k in members {
            spheres[k].body = Some(body_index);
        }
        bodies.push(Body {
            id: *bid,
            centre_m: [c[0].rem_euclid(l), c[1].rem_euclid(l), c[2]],
            quaternion: shortest_arc_from_x(best.1),
            velocity_m_s: v,
            angular_velocity_rad_s: w,
            semi_axes_m: semi,
        });
    }
    let time_s = frame.timestep as f64 * p.timestep_s;
    Ok(Packing {
        degree_pct,
        engine: "liggghts".into(),
        box_m: [l, l, frame.box_bounds[2][1] - frame.box_bounds[2][0]],
        bottom_z_m: 0.0,
        top_z_m: plate_z_m,
        time_s,
        top_force_n: force_z_n,
        top_pressure_pa: force_z_n / (l * l),
        bonds_intact: None,
        bonds_broken: None,
        spheres,
        bodies,
    })
}

impl LiggghtsParams {
    /// Semi-axes of the ellipsoid a clump of `n` spheres with largest sub-sphere
    /// diameter `d_sub` and end-to-end centre distance `span` represents: the
    /// size class whose layout matches best.
    fn clump_for_sphere_count(&self, n: usize, d_sub: f64, span: f64) -> Result<Option<[f64; 3]>> {
        let mut best: Option<(f64, [f64; 3])> = None;
        for s in &self.sizes {
            if let Some(c) = self.clump(s.diameter_m)? {
                if c.spheres.len() != n {
                    continue;
                }
                let r_big = c.spheres.iter().map(|q| q.radius_m).fold(0.0, f64::max);
                let x_end = c.spheres.iter().map(|q| q.offset_m[0]).fold(0.0, f64::max);
                let err = (2.0 * r_big - d_sub).abs() + (2.0 * x_end - span).abs();
                if best.is_none_or(|(e, _)| err < e) {
                    best = Some((err, c.semi_axes_m));
                }
            }
        }
        Ok(best.map(|b| b.1))
    }
}

/// Unit quaternion (w, x, y, z) rotating (1, 0, 0) onto `axis`.
pub fn shortest_arc_from_x(axis: [f64; 3]) -> [f64; 4] {
    let n = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
    if n == 0.0 {
        return [1.0, 0.0, 0.0, 0.0];
    }
    let a = [axis[0] / n, axis[1] / n, axis[2] / n];
    // q = (1 + x̂·a, x̂ × a) normalised; x̂ × a = (0, −a_z, a_y).
    let w = 1.0 + a[0];
    if w < 1e-12 {
        // Opposite to x: rotate 180° about z.
        return [0.0, 0.0, 0.0, 1.0];
    }
    let q = [w, 0.0, -a[2], a[1]];
    let qn = (q[0] * q[0] + q[2] * q[2] + q[3] * q[3]).sqrt();
    [q[0] / qn, 0.0, q[2] / qn, q[3] / qn]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quaternion_maps_x_onto_axis() {
        for axis in [
            [0.0, 0.0, 1.0],
            [0.3, -0.4, 0.5],
            [-1.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
        ] {
            let q = shortest_arc_from_x(axis);
            let b = Body {
                id: 0,
                centre_m: [0.0; 3],
                quaternion: q,
                velocity_m_s: [0.0; 3],
                angular_velocity_rad_s: [0.0; 3],
                semi_axes_m: [1.0; 3],
            };
            let got = b.long_axis();
            let n = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
            for k in 0..3 {
                assert!((got[k] - axis[k] / n).abs() < 1e-12, "{axis:?} → {got:?}");
            }
        }
    }

    /// One 9-sphere clump written as `fix multisphere` dumps it (sub-sphere velocities
    /// v + ω × r, every sub-sphere carrying the body's ω): the parsed body has the
    /// centre, long axis, velocity and spin it was built with.
    #[test]
    fn clump_body_state_from_its_sub_spheres() {
        let mut p = LiggghtsParams::defaults();
        p.shape = super::super::params::ParticleShape::Ellipsoid {
            aspect_ratio: 1.5,
            spheres_per_particle: 9,
        };
        p.sizes = vec![super::super::params::SizeClass {
            diameter_m: 12e-6,
            count: 1,
        }];
        p.box_side_m = 50e-6;
        let layout = p.clump(12e-6).unwrap().unwrap();
        let (c, v, w) = (
            [49e-6, 20e-6, 9e-6],
            [0.01, -0.02, 0.005],
            [300.0, -150.0, 80.0],
        );
        let axis = {
            let a: [f64; 3] = [0.6, 0.48, 0.64];
            let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
            [a[0] / n, a[1] / n, a[2] / n]
        };
        let o = p.origin_xy_m();
        let mut values = Vec::new();
        for (i, s) in layout.spheres.iter().enumerate() {
            let r = [0, 1, 2].map(|k| s.offset_m[0] * axis[k]);
            let cross = [
                w[1] * r[2] - w[2] * r[1],
                w[2] * r[0] - w[0] * r[2],
                w[0] * r[1] - w[1] * r[0],
            ];
            // Positions in LIGGGHTS' shifted box; the last sphere lies beyond x = L.
            let x = [0, 1, 2].map(|k| c[k] + r[k] + if k < 2 { o } else { 0.0 });
            values.extend([(i + 1) as f64, 1.0, s.radius_m, x[0], x[1], x[2]]);
            values.extend([0, 1, 2].map(|k| v[k] + cross[k]));
            values.push(7.0);
            values.extend(w);
        }
        let frame = DumpFrame {
            timestep: 0,
            box_bounds: [[o, o + 50e-6], [o, o + 50e-6], [-1e-5, 1e-4]],
            boundary: vec!["pp".into(), "pp".into(), "ff".into()],
            columns: "id type radius x y z vx vy vz mol omegax omegay omegaz"
                .split(' ')
                .map(String::from)
                .collect(),
            values,
        };
        let pk = packing_from_frame(&p, Path::new("x.dump"), &frame, 0.0, 3e-5, 0.0).unwrap();
        assert_eq!(pk.bodies.len(), 1);
        let b = &pk.bodies[0];
        assert_eq!(b.semi_axes_m, layout.semi_axes_m);
        for k in 0..3 {
            let dc = (b.centre_m[k] - c[k]).abs();
            assert!(dc < 1e-17, "centre {:?}", b.centre_m);
            assert!(
                (b.velocity_m_s[k] - v[k]).abs() < 1e-15,
                "{:?}",
                b.velocity_m_s
            );
            assert!((b.angular_velocity_rad_s[k] - w[k]).abs() < 1e-12 * w[k].abs());
            // The long axis up to its sign.
            let a = b.long_axis();
            let sign = a[0].signum() * axis[0].signum();
            assert!((a[k] * sign - axis[k]).abs() < 1e-12, "{a:?}");
        }
    }

    #[test]
    fn run_log_reads_markers_and_progress() {
        let mut r = RunLog::default();
        r.line("LIGGGHTS (Version LIGGGHTS-PUBLIC 3.8.0, compiled 2022)");
        assert_eq!(r.version.as_deref(), Some("LIGGGHTS-PUBLIC 3.8.0"));
        assert_eq!(
            r.line("CALSIM_PHASE settle max_steps 1000 check_every 10"),
            Some(0.0)
        );
        assert_eq!(r.line("     500       30  1e-12 3e-5 0.1"), Some(0.15));
        r.line("CALSIM_SETTLED step 700 ke 1e-20 bed_top 4e-5");
        r.line("CALSIM_PHASE calender start 700 steps 100 bed_height 4e-5");
        let f = r.line("     750       30  1e-12 3e-5 0.001 0.1").unwrap();
        assert!((f - 0.65).abs() < 1e-12);
        r.line("CALSIM_SNAPSHOT degree 10 step 733 plate_z 3.6e-5 force_z 1e-3");
        assert_eq!(r.snapshots[0].degree_label, "10");
        assert_eq!(r.snapshots[0].force_z_n, 1e-3);
        r.line("ERROR: Lost atoms: original 30 current 29");
        assert_eq!(r.errors.len(), 1);
    }
}
