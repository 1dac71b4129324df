//! Geometric porosity of the continuum packing between the plates (seed eq. 20),
//! overlapping particles counted once.
//!
//! Method: column integration. For a column at (x, y) the solid along z is the
//! union of the chords of every sphere (and its periodic images in x, y) through
//! that column, clipped to the plates — computed exactly. The mean over columns
//! uses the midpoint rule on an M×M grid in x-y, with M doubled from 64 (or 4 columns
//! per smallest radius, if finer) until two
//! successive estimates differ by less than [`TOLERANCE`] (absolute porosity), up
//! to M = 4096. The returned description names the final M and the last change.

use crate::model::Packing;
use rayon::prelude::*;

/// Target absolute accuracy of the porosity.
pub const TOLERANCE: f64 = 1e-4;

/// Porosity between the plates and a description of how it was obtained.
pub fn geometric_porosity(packing: &Packing) -> (f64, String) {
    // Start with at least 4 columns across the smallest sphere radius.
    let r_min = packing
        .spheres
        .iter()
        .map(|s| s.radius_m)
        .filter(|r| *r > 0.0)
        .fold(f64::INFINITY, f64::min);
    let side = packing.box_m[0].max(packing.box_m[1]);
    let want = if r_min.is_finite() {
        4.0 * side / r_min
    } else {
        64.0
    };
    let mut m = (want.min(2048.0).ceil() as usize)
        .next_power_of_two()
        .max(64);
    let mut prev = solid_fraction(packing, m);
    loop {
        let next_m = 2 * m;
        let next = solid_fraction(packing, next_m);
        let change = (next - prev).abs();
        m = next_m;
        prev = next;
        if change < TOLERANCE || m >= 4096 {
            let method = format!(
                "column integration: exact union of sphere chords along z, midpoint rule on a \
                 {m}x{m} x-y grid (change from {}x{}: {change:.1e}, target {TOLERANCE:.0e} absolute)",
                m / 2,
                m / 2
            );
            return (1.0 - next, method);
        }
    }
}

/// Solid volume fraction of the bed on an m×m column grid.
fn solid_fraction(packing: &Packing, m: usize) -> f64 {
    let (lx, ly) = (packing.box_m[0], packing.box_m[1]);
    let (z0, z1) = (packing.bottom_z_m, packing.top_z_m);
    let height = z1 - z0;
    if height <= 0.0 || lx <= 0.0 || ly <= 0.0 {
        return 1.0;
    }
    let (hx, hy) = (lx / m as f64, ly / m as f64);
    // Sphere images (x, y, z, r) that touch the bed, binned by the rows they cover.
    let mut rows: Vec<Vec<[f64; 4]>> = vec![Vec::new(); m];
    for sp in &packing.spheres {
        let [cx, cy, cz] = sp.position_m;
        let r = sp.radius_m;
        if cz + r <= z0 || cz - r >= z1 || r <= 0.0 {
            continue;
        }
        for dy in [-ly, 0.0, ly] {
            for dx in [-lx, 0.0, lx] {
                let (x, y) = (cx + dx, cy + dy);
                if x + r < 0.0 || x - r > lx || y + r < 0.0 || y - r > ly {
                    continue;
                }
                let j0 = (((y - r) / hy - 0.5).ceil().max(0.0)) as usize;
                let j1 = ((y + r) / hy - 0.5).floor();
                if j1 < 0.0 {
                    continue;
                }
                let j1 = (j1 as usize).min(m - 1);
                for row in rows.iter_mut().take(j1 + 1).skip(j0) {
                    row.push([x, y, cz, r]);
                }
            }
        }
    }
    // Row sums in parallel, then added in row order: the result does not depend
    // on how rayon splits the work (native results are bit-identical run to run).
    let row_sums: Vec<f64> = rows
        .par_iter()
        .enumerate()
        .map(|(j, row)| {
            let yc = (j as f64 + 0.5) * hy;
            let mut cols: Vec<Vec<(f64, f64)>> = vec![Vec::new(); m];
            for &[x, y, z, r] in row {
                let d2 = r * r - (yc - y) * (yc - y);
                if d2 <= 0.0 {
                    continue;
                }
                let half_x = d2.sqrt();
                let i0 = (((x - half_x) / hx - 0.5).ceil().max(0.0)) as usize;
                let i1 = ((x + half_x) / hx - 0.5).floor();
                if i1 < 0.0 {
                    continue;
                }
                let i1 = (i1 as usize).min(m - 1);
                for (i, col) in cols.iter_mut().enumerate().take(i1 + 1).skip(i0) {
                    let xc = (i as f64 + 0.5) * hx;
                    let c2 = d2 - (xc - x) * (xc - x);
                    if c2 > 0.0 {
                        let c = c2.sqrt();
                        let lo = (z - c).max(z0);
                        let hi = (z + c).min(z1);
                        if hi > lo {
                            col.push((lo, hi));
                        }
                    }
                }
            }
            cols.iter_mut().map(|c| union_length(c)).sum::<f64>()
        })
        .collect();
    let total: f64 = row_sums.iter().sum();
    total / (m * m) as f64 / height
}

/// Total length of a union of intervals (sorts in place).
fn union_length(iv: &mut [(f64, f64)]) -> f64 {
    if iv.is_empty() {
        return 0.0;
    }
    iv.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut total = 0.0;
    let (mut lo, mut hi) = iv[0];
    for &(a, b) in iv.iter().skip(1) {
        if a > hi {
            total += hi - lo;
            lo = a;
            hi = b;
        } else if b > hi {
            hi = b;
        }
    }
    total + hi - lo
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Sphere;
    use std::f64::consts::PI;

    fn packing(spheres: &[([f64; 3], f64)], side: f64, height: f64) -> Packing {
        let spheres = spheres.iter().enumerate();
        let spheres = spheres
            .map(|(i, &(p, r))| Sphere::free(i as u64, p, r))
            .collect();
        Packing::of_spheres("test", [side, side, height], height, spheres)
    }

    #[test]
    fn union_of_intervals() {
        let mut v = vec![(0.0, 1.0), (0.5, 2.0), (3.0, 4.0)];
        assert!((union_length(&mut v) - 3.0).abs() < 1e-15);
    }

    #[test]
    fn single_sphere_matches_its_volume() {
        let r = 3e-6;
        let p = packing(&[([5e-6, 5e-6, 5e-6], r)], 10e-6, 10e-6);
        let (eps, how) = geometric_porosity(&p);
        let want = 1.0 - 4.0 / 3.0 * PI * r.powi(3) / 1e-15;
        assert!((eps - want).abs() < 1e-4, "{eps} vs {want}: {how}");
    }

    #[test]
    fn overlapping_pair_is_counted_once_and_wraps() {
        // Two spheres overlapping across the periodic x seam: lens counted once.
        let (r, d) = (2e-6, 3e-6);
        let p = packing(
            &[([0.5e-6, 5e-6, 5e-6], r), ([10e-6 - 2.5e-6, 5e-6, 5e-6], r)],
            10e-6,
            10e-6,
        );
        let (eps, _) = geometric_porosity(&p);
        // Lens volume of two equal spheres at distance d.
        let lens = PI * (2.0 * r - d).powi(2) * (d * d + 4.0 * d * r) / (12.0 * d);
        let solid = 2.0 * 4.0 / 3.0 * PI * r.powi(3) - lens;
        let want = 1.0 - solid / 1e-15;
        assert!((eps - want).abs() < 1e-4, "{eps} vs {want}");
    }

    #[test]
    fn plates_clip_spheres() {
        // A sphere centred on the bottom plate: half of it is in the bed.
        let r = 3e-6;
        let p = packing(&[([5e-6, 5e-6, 0.0], r)], 10e-6, 10e-6);
        let (eps, _) = geometric_porosity(&p);
        let want = 1.0 - 0.5 * 4.0 / 3.0 * PI * r.powi(3) / 1e-15;
        assert!((eps - want).abs() < 1e-4, "{eps} vs {want}");
    }
}
