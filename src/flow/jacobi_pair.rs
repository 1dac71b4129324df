//! Two damped-Jacobi sweeps in one pass over memory (temporal blocking of the smoother).
//!
//! The multigrid smoother runs its sweeps back to back, and on the fine levels of a large
//! image each sweep streams x, b, the diagonal and the mask from memory and writes a new x:
//! the sweeps are bandwidth-bound (≈ 19 ms per fine sweep at 256³ on 2 threads, against
//! 7–8 ms for a vector triad). [`Stencil::jacobi_pair_in_place`] computes the second sweep of
//! plane k − 1 right after the first sweep of plane k, while the planes it reads are still in
//! cache, so two sweeps cost about one pass over memory. The values are those of two
//! [`Stencil::jacobi`] calls bit for bit: both run the same plane kernel
//! (`Stencil::jacobi_plane`) on the same inputs.
//!
//! How: the z-planes are cut into slabs, one parallel task each. A slab computes the first
//! sweep t of its planes and of one plane on each side (the halo) into a ring of three plane
//! buffers, and writes the second sweep over x in place, one plane behind (x of plane k − 1
//! is not read again once t of plane k exists). The old x of the two planes on each side of a
//! slab, which the neighbouring slabs overwrite meanwhile, is copied before the pass. Small
//! grids (cache-resident, nothing to gain) and thin ones keep the plain sweeps
//! ([`Stencil::can_fuse_jacobi_pair`]).

use super::operators::{Planes, RowScratch, Stencil};
use super::real::Real;
use super::simd::with_avx2;
use rayon::prelude::*;

/// Fuse only grids with at least this many nodes: smaller ones stay in cache between sweeps.
const MIN_NODES: usize = 1 << 20;
/// Planes per slab at least (each slab computes two halo planes of the first sweep extra).
const MIN_SLAB_PLANES: usize = 16;
/// At most this many slabs (enough for load balance on a few threads).
const MAX_SLABS: usize = 8;

impl Stencil {
    /// Whether [`Stencil::jacobi_pair_in_place`] serves this grid (large enough to stream from
    /// memory, and at least two slabs deep).
    pub fn can_fuse_jacobi_pair(&self) -> bool {
        self.len() >= MIN_NODES && self.shape[2] >= 2 * MIN_SLAB_PLANES
    }

    /// Two damped-Jacobi sweeps in place, `x ← J₂(J₁(x))` with `Jᵢ(x) = x + ωᵢ D⁻¹ (b − A x)`
    /// (inactive nodes take `b`; `omega` = [ω₁, ω₂]): bit for bit [`Stencil::jacobi`] twice,
    /// for any number of threads. Only for grids where [`Stencil::can_fuse_jacobi_pair`] holds.
    pub fn jacobi_pair_in_place<T: Real>(&self, omega: [f64; 2], x: &mut [T], b: &[T]) {
        self.jacobi_pair(omega, x, b, false);
    }

    /// The first two sweeps from x = 0 into `x` (whose contents do not matter): bit for bit
    /// [`Stencil::jacobi_from_zero`], then [`Stencil::jacobi`]. The first sweep is pointwise,
    /// so no plane of old x is read at all.
    pub fn jacobi_pair_from_zero<T: Real>(&self, omega: [f64; 2], b: &[T], x: &mut [T]) {
        self.jacobi_pair(omega, x, b, true);
    }

    fn jacobi_pair<T: Real>(&self, omega: [f64; 2], x: &mut [T], b: &[T], from_zero: bool) {
        assert!(
            self.can_fuse_jacobi_pair(),
            "grid too small or thin to fuse"
        );
        let [nx, ny, nz] = self.shape;
        let plane = nx * ny;
        let slabs = (nz / MIN_SLAB_PLANES).clamp(2, MAX_SLABS);
        let bounds: Vec<usize> = (0..=slabs).map(|s| s * nz / slabs).collect();
        // Old x of the planes each slab reads but does not own, before anyone writes (none
        // from zero).
        let halos: Vec<Vec<(usize, Vec<T>)>> = (0..slabs)
            .into_par_iter()
            .map(|s| {
                if from_zero {
                    return Vec::new();
                }
                self.foreign_planes(bounds[s], bounds[s + 1])
                    .into_iter()
                    .map(|p| (p, x[p * plane..(p + 1) * plane].to_vec()))
                    .collect()
            })
            .collect();
        let mut parts = Vec::with_capacity(slabs);
        let mut rest = &mut x[..nz * plane];
        for s in 0..slabs {
            let (head, tail) = rest.split_at_mut((bounds[s + 1] - bounds[s]) * plane);
            parts.push(head);
            rest = tail;
        }
        let omega = omega.map(T::from_f64);
        parts
            .into_par_iter()
            .zip(halos)
            .enumerate()
            .for_each(|(s, (own, halo))| {
                let slab = [bounds[s], bounds[s + 1]];
                with_avx2(
                    #[inline(always)]
                    || self.jacobi_pair_slab(omega, slab, own, &halo, b, from_zero),
                );
            });
    }

    /// The plane index of virtual plane `v` (−1 … nz): wrapped on a periodic z axis, `None`
    /// outside a closed one.
    #[inline(always)]
    fn actual_plane(&self, v: isize) -> Option<usize> {
        let nz = self.shape[2] as isize;
        if self.periodic[2] {
            Some(v.rem_euclid(nz) as usize)
        } else {
            (0..nz).contains(&v).then_some(v as usize)
        }
    }

    /// The planes outside `k0..k1` whose x the first sweep of the slab's planes and halo
    /// planes (virtual k0 − 1 … k1) reads.
    fn foreign_planes(&self, k0: usize, k1: usize) -> Vec<usize> {
        let nz = self.shape[2];
        let mut out = Vec::new();
        for v in (k0 as isize - 1)..=(k1 as isize) {
            let Some(a) = self.actual_plane(v) else {
                continue;
            };
            let (up, down) = self.neighbour_planes(2, a, nz);
            for p in [Some(a), up, down].into_iter().flatten() {
                if !(k0..k1).contains(&p) && !out.contains(&p) {
                    out.push(p);
                }
            }
        }
        out
    }

    /// One slab `[k0, k1)` of the fused pair: `own` is x of its planes (overwritten with the
    /// result), `halo` the old x of the foreign planes it reads; from zero, the first sweep
    /// reads no x.
    #[inline(always)]
    fn jacobi_pair_slab<T: Real>(
        &self,
        [omega1, omega2]: [T; 2],
        [k0, k1]: [usize; 2],
        own: &mut [T],
        halo: &[(usize, Vec<T>)],
        b: &[T],
        from_zero: bool,
    ) {
        let [nx, ny, nz] = self.shape;
        let plane = nx * ny;
        let mut ring: [Vec<T>; 3] = std::array::from_fn(|_| vec![T::ZERO; plane]);
        let slot = |v: isize| (v + 3) as usize % 3;
        let mut rs = RowScratch::new(nx);
        for v in (k0 as isize - 1)..=(k1 as isize) {
            // First sweep of plane v into the ring.
            if let Some(a) = self.actual_plane(v) {
                if from_zero {
                    self.jacobi_from_zero_plane(omega1, a, b, &mut ring[slot(v)]);
                } else {
                    let own_x: &[T] = own;
                    let x_plane = |p: usize| -> &[T] {
                        if (k0..k1).contains(&p) {
                            &own_x[(p - k0) * plane..(p - k0 + 1) * plane]
                        } else {
                            let (_, copy) = halo
                                .iter()
                                .find(|(q, _)| *q == p)
                                .expect("every foreign plane was copied");
                            copy
                        }
                    };
                    let (up, down) = self.neighbour_planes(2, a, nz);
                    let planes = Planes {
                        cur: x_plane(a),
                        up: up.map(x_plane),
                        down: down.map(x_plane),
                    };
                    self.jacobi_plane(omega1, planes, a, b, &mut ring[slot(v)], &mut rs);
                }
            }
            // Second sweep of plane u = v − 1 (own planes only), from the ring, over x.
            let u = v - 1;
            if u < k0 as isize || u >= k1 as isize {
                continue;
            }
            let au = u as usize;
            let (up, down) = self.neighbour_planes(2, au, nz);
            let planes = Planes {
                cur: &ring[slot(u)],
                up: up.map(|_| &ring[slot(u + 1)][..]),
                down: down.map(|_| &ring[slot(u - 1)][..]),
            };
            let out = &mut own[(au - k0) * plane..(au - k0 + 1) * plane];
            self.jacobi_plane(omega2, planes, au, b, out, &mut rs);
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A reproducible value in [−0.5, 0.5) per index.
    fn value(i: usize, seed: u64) -> f64 {
        let h = (i as u64 ^ seed)
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (h >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }

    /// A random 7-point operator: about a third of the nodes inactive, stored weights 1 or
    /// 2 between active neighbours (or unit weights derived from the mask), diagonals 6–9.
    pub(crate) fn random_operator(shape: [usize; 3], periodic: [bool; 3], unit: bool) -> Stencil {
        let mut s = Stencil::identity(shape, periodic);
        for c in 0..s.len() {
            s.active[c] = value(c, 1) < 0.2;
            s.diag[c] = 6.0 + (3.0 * (value(c, 2) + 0.5)).floor() as f32;
        }
        for k in 0..shape[2] {
            for j in 0..shape[1] {
                for i in 0..shape[0] {
                    let c = s.index(i, j, k);
                    for a in 0..3 {
                        if let Some(q) = s.up_neighbour(a, [i, j, k], c) {
                            if s.active[c] && s.active[q] {
                                let w = if unit || value(c + a, 3) < 0.0 {
                                    1.0
                                } else {
                                    2.0
                                };
                                s.couple(a, c, w);
                            }
                        }
                    }
                }
            }
        }
        if unit {
            assert!(s.use_unit_weights());
        }
        s
    }

    /// A reproducible vector that is zero on the inactive nodes of `op` (the unit-weight
    /// kernels' precondition).
    pub(crate) fn masked<T: Real>(op: &Stencil, seed: u64) -> Vec<T> {
        (0..op.len())
            .map(|c| T::from_f64(if op.active[c] { value(c, seed) } else { 0.0 }))
            .collect()
    }

    fn check<T: Real>(shape: [usize; 3], periodic: [bool; 3], unit: bool) {
        let op = random_operator(shape, periodic, unit);
        let n = op.len();
        let (x, b): (Vec<T>, Vec<T>) = (masked(&op, 4), masked(&op, 5));
        let (mut t, mut twice) = (vec![T::ZERO; n], vec![T::ZERO; n]);
        // Two different weights: the pair must apply the first one first.
        let w = [0.6, 1.3];
        op.jacobi(w[0], &x, &b, &mut t);
        op.jacobi(w[1], &t, &b, &mut twice);
        let mut fused = x.clone();
        op.jacobi_pair_in_place(w, &mut fused, &b);
        let bits = |v: &[T]| v.iter().map(|x| x.to_f64().to_bits()).collect::<Vec<_>>();
        assert!(
            bits(&fused) == bits(&twice),
            "{shape:?} {periodic:?} unit {unit}: in place"
        );
        op.jacobi_from_zero(w[0], &b, &mut t);
        op.jacobi(w[1], &t, &b, &mut twice);
        // Whatever x held before does not matter from zero.
        let mut fused = vec![T::from_f64(7.0); n];
        op.jacobi_pair_from_zero(w, &b, &mut fused);
        assert!(
            bits(&fused) == bits(&twice),
            "{shape:?} {periodic:?} unit {unit}: from zero"
        );
    }

    /// The fused pair equals two sweeps bit for bit: periodic and closed z (slab edges at the
    /// wrap and at the ends), stored and unit weights, both precisions, plane counts that do
    /// not divide evenly into slabs.
    #[test]
    fn the_fused_pair_equals_two_sweeps_bit_for_bit() {
        for (shape, periodic) in [
            ([64, 128, 133], [true, true, true]),
            ([128, 64, 130], [false, true, false]),
            ([33, 1000, 32], [true, false, true]),
        ] {
            check::<f32>(shape, periodic, true);
            check::<f32>(shape, periodic, false);
            check::<f64>(shape, periodic, true);
        }
    }

    /// A measurement, not a test (it asserts nothing): per-sweep time of two plain sweeps
    /// and of the fused pair on a 256³ random unit-weight operator, and a serial
    /// copy-and-scale for scale. `cargo test --release --lib flow::jacobi_pair::tests::bench_pair
    /// -- --ignored --nocapture`; numbers in docs/performance.md.
    #[test]
    #[ignore]
    fn bench_pair() {
        let shape = [256, 256, 256];
        let op = random_operator(shape, [true; 3], true);
        let n = op.len();
        let (x, b): (Vec<f32>, Vec<f32>) = (masked(&op, 4), masked(&op, 5));
        let mut t = vec![0.0f32; n];
        let mut y = x.clone();
        for rep in 0..3 {
            let t0 = std::time::Instant::now();
            for _ in 0..5 {
                op.jacobi(0.8, &y, &b, &mut t);
                op.jacobi(0.8, &t, &b, &mut y);
            }
            let plain = t0.elapsed().as_secs_f64() / 10.0;
            let t0 = std::time::Instant::now();
            for _ in 0..5 {
                op.jacobi_pair_in_place([0.8, 0.8], &mut y, &b);
            }
            let fused = t0.elapsed().as_secs_f64() / 10.0;
            let t0 = std::time::Instant::now();
            for _ in 0..10 {
                t.iter_mut().zip(&y).for_each(|(a, b)| *a = 0.5 * *b + 1.0);
            }
            let triad = t0.elapsed().as_secs_f64() / 10.0;
            eprintln!(
                "rep {rep}: per sweep plain {:.1} ms, fused {:.1} ms, serial copy-scale {:.1} ms",
                plain * 1e3,
                fused * 1e3,
                triad * 1e3
            );
        }
    }

    #[test]
    fn small_or_thin_grids_are_not_fused() {
        let small = Stencil::identity([64, 64, 64], [true; 3]);
        assert!(!small.can_fuse_jacobi_pair());
        let thin = Stencil::identity([512, 512, 20], [true; 3]);
        assert!(!thin.can_fuse_jacobi_pair());
        let big = Stencil::identity([128, 128, 64], [true; 3]);
        assert!(big.can_fuse_jacobi_pair());
    }
}
