//! Neighbour search: a cell list builds a Verlet pair list with a skin; the list is
//! rebuilt when any sphere has moved more than half the skin since the last build.
//!
//! Pairs are stored once (i < j), sorted, with their contact history; on a rebuild
//! the history of pairs that survive is carried over by a merge of the two sorted
//! lists. Each sphere has a fixed list of the pairs it belongs to (compressed rows),
//! so forces are *gathered* per sphere in a fixed order — the sum does not depend on
//! the number of threads. Spheres of the same rigid body never form pairs.

use super::contact::PairHistory;
use super::periodic::PeriodicBox;
use super::vec3::{dot, V3};

/// The pair list with its contact history.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct NeighbourList {
    pub pairs: Vec<[u32; 2]>,
    pub history: Vec<PairHistory>,
    /// Compressed rows: the pairs of sphere a are `entries[start[a]..start[a+1]]`,
    /// each `pair_index * 2 + side` (side 0: the sphere is i, 1: it is j).
    pub start: Vec<u32>,
    pub entries: Vec<u32>,
    /// Positions at the last build.
    reference: Vec<V3>,
    pub skin: f64,
    pub builds: u64,
}

impl NeighbourList {
    pub fn new(skin: f64) -> NeighbourList {
        NeighbourList {
            skin,
            ..NeighbourList::default()
        }
    }

    /// Has any sphere moved more than skin/2 since the last build?
    pub fn needs_rebuild(&self, pos: &[V3], pbox: &PeriodicBox) -> bool {
        if self.reference.len() != pos.len() {
            return true;
        }
        let lim = 0.25 * self.skin * self.skin;
        pos.iter().zip(&self.reference).any(|(p, r)| {
            let d = pbox.separation(*p, *r);
            dot(d, d) > lim
        })
    }

    /// Build the list from scratch with a cell list, keeping the history of surviving pairs.
    pub fn rebuild(&mut self, pos: &[V3], radius: &[f64], body: &[u32], pbox: &PeriodicBox) {
        let n = pos.len();
        self.builds += 1;
        self.reference = pos.to_vec();
        let mut new_pairs: Vec<[u32; 2]> = Vec::new();
        if n > 1 {
            let rmax = radius.iter().cloned().fold(0.0, f64::max);
            let cut = 2.0 * rmax + self.skin;
            let l = pbox.side;
            let ncx = ((l / cut).floor() as usize).max(1);
            let wxy = l / ncx as f64;
            let zmin = pos.iter().map(|p| p[2]).fold(f64::INFINITY, f64::min);
            let zmax = pos.iter().map(|p| p[2]).fold(f64::NEG_INFINITY, f64::max);
            // At most one z layer per sphere: a sphere flung far away (an unstable run)
            // must not make the cell grid huge; layers are then taller than `cut`.
            let span = if (zmax - zmin).is_finite() {
                zmax - zmin
            } else {
                0.0
            };
            let ncz = ((span / cut).floor().min(n as f64) as usize + 1).clamp(1, n);
            let wz = (span / ncz as f64).max(cut);
            let cell_of = |p: &V3| -> (usize, usize, usize) {
                let cx = ((p[0] / wxy) as usize).min(ncx - 1);
                let cy = ((p[1] / wxy) as usize).min(ncx - 1);
                let cz = (((p[2] - zmin) / wz) as usize).min(ncz - 1);
                (cx, cy, cz)
            };
            let ncell = ncx * ncx * ncz;
            let idx = |c: (usize, usize, usize)| (c.2 * ncx + c.1) * ncx + c.0;
            // Counting sort of spheres into cells (stable: deterministic order).
            let mut count = vec![0u32; ncell + 1];
            let cells: Vec<usize> = pos.iter().map(|p| idx(cell_of(p))).collect();
            for &c in &cells {
                count[c + 1] += 1;
            }
            for c in 0..ncell {
                count[c + 1] += count[c];
            }
            let mut fill = count.clone();
            let mut sorted = vec![0u32; n];
            for (a, &c) in cells.iter().enumerate() {
                sorted[fill[c] as usize] = a as u32;
                fill[c] += 1;
            }
            let wrap_range = |c: usize, nc: usize| -> Vec<usize> {
                let mut v: Vec<usize> = [nc - 1, 0, 1].iter().map(|d| (c + d) % nc).collect();
                v.sort_unstable();
                v.dedup();
                v
            };
            for a in 0..n {
                let (cx, cy, cz) = cell_of(&pos[a]);
                let zs: Vec<usize> = (cz.saturating_sub(1)..=(cz + 1).min(ncz - 1)).collect();
                for &z in &zs {
                    for &y in &wrap_range(cy, ncx) {
                        for &x in &wrap_range(cx, ncx) {
                            let c = idx((x, y, z));
                            for &b in &sorted[count[c] as usize..count[c + 1] as usize] {
                                let b = b as usize;
                                if b <= a || body[a] == body[b] {
                                    continue;
                                }
                                let d = pbox.separation(pos[a], pos[b]);
                                let rc = radius[a] + radius[b] + self.skin;
                                if dot(d, d) < rc * rc {
                                    new_pairs.push([a as u32, b as u32]);
                                }
                            }
                        }
                    }
                }
            }
            new_pairs.sort_unstable();
        }
        // Carry the history over (both lists sorted).
        let mut new_hist = vec![PairHistory::default(); new_pairs.len()];
        let mut k = 0;
        for (p, h) in new_pairs.iter().zip(new_hist.iter_mut()) {
            while k < self.pairs.len() && self.pairs[k] < *p {
                k += 1;
            }
            if k < self.pairs.len() && self.pairs[k] == *p {
                *h = self.history[k];
            }
        }
        self.pairs = new_pairs;
        self.history = new_hist;
        let (start, entries) = incidence(n, &self.pairs);
        self.start = start;
        self.entries = entries;
    }
}

/// Compressed rows of the pairs each sphere belongs to, in pair order.
pub fn incidence(n: usize, pairs: &[[u32; 2]]) -> (Vec<u32>, Vec<u32>) {
    let mut start = vec![0u32; n + 1];
    for p in pairs {
        start[p[0] as usize + 1] += 1;
        start[p[1] as usize + 1] += 1;
    }
    for a in 0..n {
        start[a + 1] += start[a];
    }
    let mut fill = start.clone();
    let mut entries = vec![0u32; 2 * pairs.len()];
    for (k, p) in pairs.iter().enumerate() {
        for (side, &a) in p.iter().enumerate() {
            let a = a as usize;
            entries[fill[a] as usize] = (k * 2 + side) as u32;
            fill[a] += 1;
        }
    }
    (start, entries)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sphere flung very far (an unstable run, before the finiteness check stops it)
    /// must not overflow the z-layer count: the pair of neighbours is still found.
    #[test]
    fn a_sphere_far_away_does_not_overflow_the_layers() {
        let pbox = PeriodicBox { side: 30e-6 };
        let pos = vec![[5e-6, 5e-6, 5e-6], [5e-6, 5e-6, 12e-6], [5e-6, 5e-6, 1e300]];
        let mut nl = NeighbourList::new(0.5e-6);
        nl.rebuild(&pos, &[4e-6; 3], &[0, 1, 2], &pbox);
        assert_eq!(nl.pairs, vec![[0u32, 1]]);
    }

    /// The cell list finds exactly the pairs a brute-force search finds, across the
    /// periodic boundary and with few cells per side.
    #[test]
    fn cell_list_matches_brute_force() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for side in [30e-6, 50e-6, 100e-6] {
            let pbox = PeriodicBox { side };
            let n = 200;
            let pos: Vec<V3> = (0..n)
                .map(|_| {
                    [
                        rng.random::<f64>() * side,
                        rng.random::<f64>() * side,
                        rng.random::<f64>() * 60e-6,
                    ]
                })
                .collect();
            let rad: Vec<f64> = (0..n).map(|_| 3e-6 + 2e-6 * rng.random::<f64>()).collect();
            let body: Vec<u32> = (0..n as u32).map(|i| i / 2).collect();
            let mut nl = NeighbourList::new(0.5e-6);
            nl.rebuild(&pos, &rad, &body, &pbox);
            let mut brute = Vec::new();
            for a in 0..n {
                for b in a + 1..n {
                    if body[a] == body[b] {
                        continue;
                    }
                    let d = pbox.separation(pos[a], pos[b]);
                    let rc = rad[a] + rad[b] + 0.5e-6;
                    if dot(d, d) < rc * rc {
                        brute.push([a as u32, b as u32]);
                    }
                }
            }
            assert_eq!(nl.pairs, brute, "side {side}");
            assert!(!nl.pairs.is_empty());
        }
    }
}
