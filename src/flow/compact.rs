//! Compact storage of a masked grid vector: [`Packed`] keeps only the entries of the nodes
//! that carry an unknown (open faces, fluid cells) and moves values between that compact
//! form and the full structured grid the stencil kernels work on.
//!
//! Why: the Stokes unknowns on closed faces and solid cells are identically zero (identity
//! rows with a zero right-hand side, see `stokes`), yet a Krylov vector over the full grid
//! stores them. At 50 % porosity only about half of the faces and cells are open (48.5 % at
//! 256³), so keeping the MINRES work vectors compact cuts their memory ≈ 2× — the largest
//! item at 256³ (seven vectors of 67 M unknowns). The kernels stay structured: a vector is scattered into a full
//! scratch buffer before a stencil product and gathered back after it.
//!
//! Layout: the kept nodes in increasing full index (x fastest), grouped by z-plane; each node
//! stores its `u32` offset inside its plane, so an image of any depth is addressable as long as
//! one plane has fewer than 2³² nodes. Gather and scatter run in parallel over planes and move
//! each value once, so they are exact and independent of the thread count.

use super::real::Real;
use rayon::prelude::*;

/// The kept nodes of one structured grid.
#[derive(Debug, Clone)]
pub struct Packed {
    shape: [usize; 3],
    /// Offset of each kept node inside its z-plane.
    local: Vec<u32>,
    /// `plane_start[k]..plane_start[k + 1]`: the kept nodes of plane k (length nz + 1).
    plane_start: Vec<usize>,
}

impl Packed {
    /// The nodes of `shape` (x fastest) for which `keep(full_index)` holds.
    pub fn new(shape: [usize; 3], keep: impl Fn(usize) -> bool) -> Self {
        let plane = shape[0] * shape[1];
        let mut local = Vec::new();
        let mut plane_start = Vec::with_capacity(shape[2] + 1);
        plane_start.push(0);
        for k in 0..shape[2] {
            for l in 0..plane {
                if keep(k * plane + l) {
                    // A plane of ≥ 2³² nodes would be a > 64 GB image slice; not reachable.
                    local.push(l as u32);
                }
            }
            plane_start.push(local.len());
        }
        Packed {
            shape,
            local,
            plane_start,
        }
    }

    /// Number of kept nodes (the compact length).
    pub fn len(&self) -> usize {
        self.local.len()
    }

    /// True when no node is kept.
    pub fn is_empty(&self) -> bool {
        self.local.is_empty()
    }

    /// Number of nodes of the full grid.
    pub fn full_len(&self) -> usize {
        self.shape.iter().product()
    }

    fn plane(&self) -> usize {
        self.shape[0] * self.shape[1]
    }

    /// The compact vector `c` cut into its z-planes.
    fn planes_mut<'a>(&self, c: &'a mut [f64]) -> Vec<&'a mut [f64]> {
        let mut out = Vec::with_capacity(self.shape[2]);
        let mut rest = c;
        for k in 0..self.shape[2] {
            let (head, tail) = rest.split_at_mut(self.plane_start[k + 1] - self.plane_start[k]);
            out.push(head);
            rest = tail;
        }
        out
    }

    /// `c[m] = full[node m]` (widened exactly when `full` is `f32`).
    pub fn gather<T: Real>(&self, full: &[T], c: &mut [f64]) {
        let plane = self.plane();
        self.planes_mut(c)
            .into_par_iter()
            .zip(full.par_chunks(plane))
            .enumerate()
            .for_each(|(k, (cp, fp))| {
                let loc = &self.local[self.plane_start[k]..self.plane_start[k + 1]];
                for (v, &l) in cp.iter_mut().zip(loc) {
                    *v = fp[l as usize].to_f64();
                }
            });
    }

    /// `full[node m] = c[m]` (rounded to nearest when `full` is `f32`: the same values as
    /// scattering into `f64` and rounding the whole grid), every other entry of `full` set
    /// to zero.
    pub fn scatter<T: Real>(&self, c: &[f64], full: &mut [T]) {
        let plane = self.plane();
        full[..self.full_len()]
            .par_chunks_mut(plane)
            .enumerate()
            .for_each(|(k, fp)| {
                fp.iter_mut().for_each(|v| *v = T::ZERO);
                let range = self.plane_start[k]..self.plane_start[k + 1];
                for (&v, &l) in c[range.clone()].iter().zip(&self.local[range]) {
                    fp[l as usize] = T::from_f64(v);
                }
            });
    }

    /// Run `f(k, values)` for every z-plane k in parallel, with `values` the part of the
    /// compact vector `c` that holds plane k's kept nodes (in increasing full index).
    pub fn par_planes_mut(&self, c: &mut [f64], f: impl Fn(usize, &mut [f64]) + Sync) {
        self.planes_mut(c)
            .into_par_iter()
            .enumerate()
            .for_each(|(k, cp)| f(k, cp));
    }

    /// Run `f(j, k, offsets, values)` for every grid row (j, k) in parallel over z-planes:
    /// `offsets` are the in-plane offsets (`i + nx·j`) of the row's kept nodes, increasing,
    /// and `values` their entries of the compact vector `c`. Row kernels then know j and k
    /// without dividing a full index per node.
    pub fn par_rows_mut(&self, c: &mut [f64], f: impl Fn(usize, usize, &[u32], &mut [f64]) + Sync) {
        let [nx, ny, _] = self.shape;
        self.planes_mut(c)
            .into_par_iter()
            .enumerate()
            .for_each(|(k, cp)| {
                let loc = &self.local[self.plane_start[k]..self.plane_start[k + 1]];
                let mut start = 0;
                for j in 0..ny {
                    let row_end = (nx * (j + 1)) as u64;
                    let len = loc[start..].partition_point(|&l| (l as u64) < row_end);
                    let end = start + len;
                    f(j, k, &loc[start..end], &mut cp[start..end]);
                    start = end;
                }
            });
    }

    /// Run `f(m, full_index)` for every kept node in order (sequential).
    pub fn for_each(&self, mut f: impl FnMut(usize, usize)) {
        let plane = self.plane();
        for k in 0..self.shape[2] {
            for m in self.plane_start[k]..self.plane_start[k + 1] {
                f(m, k * plane + self.local[m] as usize);
            }
        }
    }

    /// Run `f(m, full_index, value)` for every kept node in parallel over planes, writing
    /// `c[m] = f(...)`; each entry is computed by one thread.
    pub fn map_into(&self, c: &mut [f64], f: impl Fn(usize, f64) -> f64 + Sync) {
        let plane = self.plane();
        self.planes_mut(c)
            .into_par_iter()
            .enumerate()
            .for_each(|(k, cp)| {
                let loc = &self.local[self.plane_start[k]..self.plane_start[k + 1]];
                for (v, &l) in cp.iter_mut().zip(loc) {
                    *v = f(k * plane + l as usize, *v);
                }
            });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scatter_then_gather_is_the_identity_and_zeroes_the_rest() {
        let shape = [5, 3, 4];
        let n: usize = shape.iter().product();
        let keep = |i: usize| (i * 7) % 3 != 0;
        let p = Packed::new(shape, keep);
        assert_eq!(p.len(), (0..n).filter(|&i| keep(i)).count());
        let c: Vec<f64> = (0..p.len()).map(|m| m as f64 + 0.5).collect();
        let mut full = vec![9.0; n];
        p.scatter(&c, &mut full);
        for (i, v) in full.iter().enumerate() {
            if !keep(i) {
                assert_eq!(*v, 0.0);
            }
        }
        let mut back = vec![0.0; p.len()];
        p.gather(&full, &mut back);
        assert_eq!(back, c);
        let mut seen = Vec::new();
        p.for_each(|m, i| {
            assert_eq!(full[i], c[m]);
            seen.push(i);
        });
        assert_eq!(seen, (0..n).filter(|&i| keep(i)).collect::<Vec<_>>());
        let mut d = c.clone();
        p.map_into(&mut d, |i, v| v + i as f64);
        p.for_each(|m, i| assert_eq!(d[m], c[m] + i as f64));
        let mut e = c.clone();
        p.par_rows_mut(&mut e, |j, k, offsets, values| {
            for (v, &l) in values.iter_mut().zip(offsets) {
                let i = l as usize - shape[0] * j;
                assert!(i < shape[0], "the offset lies in its row");
                *v += (i + shape[0] * (j + shape[1] * k)) as f64;
            }
        });
        assert_eq!(e, d, "every kept node visited once, in its own row");
    }

    #[test]
    fn an_f32_scatter_rounds_like_a_rounded_f64_scatter_and_gather_widens_exactly() {
        let shape = [4, 3, 5];
        let n: usize = shape.iter().product();
        let p = Packed::new(shape, |i| i % 4 != 1);
        let c: Vec<f64> = (0..p.len()).map(|m| 0.1 + m as f64 / 3.0).collect();
        let mut full64 = vec![7.0f64; n];
        p.scatter(&c, &mut full64);
        let mut full32 = vec![7.0f32; n];
        p.scatter(&c, &mut full32);
        for (a, b) in full64.iter().zip(&full32) {
            assert_eq!((*a as f32).to_bits(), b.to_bits());
        }
        let mut back = vec![0.0f64; p.len()];
        p.gather(&full32, &mut back);
        p.for_each(|m, i| assert_eq!(back[m], full32[i] as f64));
    }
}
