//! The matrix-free 7-point operator every solve here is built from.
//!
//! [`Stencil`] is a symmetric M-matrix on a structured 3D grid (x fastest): a diagonal and one
//! coupling weight per node and axis to the `+axis` neighbour (wrapping on periodic axes). It
//! represents, on the fine level,
//!
//! - one component of the MAC vector Laplacian −∇²u (unknowns on the faces normal to that
//!   component; no-slip walls add to the diagonal, see `stokes`), and
//! - the cell-centred Laplacian of the diffusion problem (see `diffusion`),
//!
//! and on coarse levels the Galerkin aggregates of those (see `multigrid`). Weights and
//! diagonals are stored as `f32`: on every level they are small integers (sums of the fine
//! ones), exact in `f32`, except the diagonals of sub-voxel walls (`subvoxel`, 1/θ terms),
//! rounded to `f32` once at assembly — the operator solved is that rounded, still symmetric
//! one, and coarse levels (a preconditioner only) round their f64 sums again; arithmetic is
//! `f64`. Inactive nodes (closed faces, solid cells) carry
//! an identity row and zero couplings, so they stay at zero.
//!
//! All kernels parallelise over z-planes; each output value is computed by one thread in a
//! fixed order, so results are bit-identical for any thread count.

use rayon::prelude::*;

/// A symmetric 7-point operator `y = diag·x − Σ w·x_neighbour` on a structured grid.
#[derive(Debug, Clone)]
pub struct Stencil {
    pub shape: [usize; 3],
    pub periodic: [bool; 3],
    pub active: Vec<bool>,
    pub diag: Vec<f32>,
    /// `w[a][c]`: coupling between node `c` and its `+a` neighbour (0 at a closed end).
    pub w: [Vec<f32>; 3],
}

impl Stencil {
    /// All-inactive operator of a shape (identity); builders then fill it.
    pub fn identity(shape: [usize; 3], periodic: [bool; 3]) -> Self {
        let n = shape[0] * shape[1] * shape[2];
        Stencil {
            shape,
            periodic,
            active: vec![false; n],
            diag: vec![1.0; n],
            w: [vec![0.0; n], vec![0.0; n], vec![0.0; n]],
        }
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.active.len()
    }

    /// True for an empty grid.
    pub fn is_empty(&self) -> bool {
        self.active.is_empty()
    }

    /// Linear index of (i, j, k).
    #[inline]
    pub fn index(&self, i: usize, j: usize, k: usize) -> usize {
        i + self.shape[0] * (j + self.shape[1] * k)
    }

    /// Index of the neighbour of `(i,j,k)` one step along `axis` in direction `up`
    /// (wrapping on a periodic axis), or `None` beyond a closed end.
    #[inline]
    pub fn neighbour(&self, ijk: [usize; 3], axis: usize, up: bool) -> Option<[usize; 3]> {
        let n = self.shape[axis];
        let mut q = ijk;
        if up {
            if ijk[axis] + 1 < n {
                q[axis] += 1;
            } else if self.periodic[axis] {
                q[axis] = 0;
            } else {
                return None;
            }
        } else if ijk[axis] > 0 {
            q[axis] -= 1;
        } else if self.periodic[axis] {
            q[axis] = n - 1;
        } else {
            return None;
        }
        Some(q)
    }

    /// Start of row (j, k) of the grid.
    #[inline]
    fn row_start(&self, j: usize, k: usize) -> usize {
        self.shape[0] * (j + self.shape[1] * k)
    }

    /// `out[i] = Σ_neighbours w · x_neighbour` for the row (j, k).
    fn offdiag_row(&self, x: &[f64], j: usize, k: usize, out: &mut [f64]) {
        let [nx, ny, nz] = self.shape;
        let base = self.row_start(j, k);
        out.iter_mut().for_each(|v| *v = 0.0);
        let w0 = &self.w[0][base..base + nx];
        let xr = &x[base..base + nx];
        for i in 0..nx.saturating_sub(1) {
            let wv = w0[i] as f64;
            out[i] += wv * xr[i + 1];
            out[i + 1] += wv * xr[i];
        }
        if self.periodic[0] && nx > 1 {
            let wv = w0[nx - 1] as f64;
            out[nx - 1] += wv * xr[0];
            out[0] += wv * xr[nx - 1];
        }
        // y and z: a coupling to the +neighbour row is stored here, to the −neighbour there.
        let rows = [(1usize, j, ny, &self.w[1]), (2usize, k, nz, &self.w[2])];
        for (axis, pos, n, wa) in rows {
            if n == 1 {
                continue;
            }
            let up = if pos + 1 < n {
                Some(pos + 1)
            } else if self.periodic[axis] {
                Some(0)
            } else {
                None
            };
            let down = if pos > 0 {
                Some(pos - 1)
            } else if self.periodic[axis] {
                Some(n - 1)
            } else {
                None
            };
            let start = |p: usize| {
                if axis == 1 {
                    self.row_start(p, k)
                } else {
                    self.row_start(j, p)
                }
            };
            if let Some(p) = up {
                let nb = start(p);
                let wr = &wa[base..base + nx];
                let xn = &x[nb..nb + nx];
                for i in 0..nx {
                    out[i] += wr[i] as f64 * xn[i];
                }
            }
            if let Some(p) = down {
                let nb = start(p);
                let wr = &wa[nb..nb + nx];
                let xn = &x[nb..nb + nx];
                for i in 0..nx {
                    out[i] += wr[i] as f64 * xn[i];
                }
            }
        }
    }

    /// Run `f(row_base, j, k, offdiag_row, out_row)` for every row in parallel over z-planes.
    fn for_rows<F>(&self, x: &[f64], out: &mut [f64], f: F)
    where
        F: Fn(usize, &[f64], &mut [f64]) + Sync,
    {
        let [nx, ny, _] = self.shape;
        out.par_chunks_mut(nx * ny)
            .enumerate()
            .for_each(|(k, plane)| {
                let mut off = vec![0.0; nx];
                for j in 0..ny {
                    self.offdiag_row(x, j, k, &mut off);
                    let base = self.row_start(j, k);
                    f(base, &off, &mut plane[j * nx..(j + 1) * nx]);
                }
            });
    }

    /// y = A x.
    pub fn apply(&self, x: &[f64], y: &mut [f64]) {
        self.for_rows(x, y, |base, off, yr| {
            for (i, yi) in yr.iter_mut().enumerate() {
                *yi = self.diag[base + i] as f64 * x[base + i] - off[i];
            }
        });
    }

    /// r = b − A x.
    pub fn residual(&self, x: &[f64], b: &[f64], r: &mut [f64]) {
        self.for_rows(x, r, |base, off, rr| {
            for (i, ri) in rr.iter_mut().enumerate() {
                let c = base + i;
                *ri = b[c] - self.diag[c] as f64 * x[c] + off[i];
            }
        });
    }

    /// One damped-Jacobi sweep: `x_new = x + ω D⁻¹ (b − A x)` (inactive nodes keep `b`).
    pub fn jacobi(&self, omega: f64, x: &[f64], b: &[f64], x_new: &mut [f64]) {
        self.for_rows(x, x_new, |base, off, xr| {
            for (i, xi) in xr.iter_mut().enumerate() {
                let c = base + i;
                let d = self.diag[c] as f64;
                if self.active[c] {
                    *xi = x[c] + omega * (b[c] - d * x[c] + off[i]) / d;
                } else {
                    *xi = b[c];
                }
            }
        });
    }

    /// The first damped-Jacobi sweep from x = 0, `x_new = ω D⁻¹ b` (inactive nodes take `b`),
    /// without the stencil pass; the same floating-point result as [`Stencil::jacobi`] on 0.
    pub fn jacobi_from_zero(&self, omega: f64, b: &[f64], x_new: &mut [f64]) {
        x_new
            .par_iter_mut()
            .zip(b.par_iter())
            .zip(self.diag.par_iter().zip(self.active.par_iter()))
            .for_each(|((xi, bi), (d, &act))| {
                *xi = if act { omega * *bi / *d as f64 } else { *bi };
            });
    }

    /// Set the coupling between node `c` and its `+axis` neighbour (both must be active).
    pub fn couple(&mut self, axis: usize, c: usize, weight: f32) {
        self.w[axis][c] = weight;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The operator is symmetric: <y, A x> = <x, A y> on a random pattern with wrapping axes.
    #[test]
    fn stencil_is_symmetric_and_matches_a_dense_product() {
        let shape = [5, 2, 3];
        let periodic = [true, true, false];
        let mut s = Stencil::identity(shape, periodic);
        let n = s.len();
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 33) as f64 / (1u64 << 31) as f64
        };
        for c in 0..n {
            s.active[c] = rnd() > 0.2;
        }
        for k in 0..shape[2] {
            for j in 0..shape[1] {
                for i in 0..shape[0] {
                    let c = s.index(i, j, k);
                    if !s.active[c] {
                        continue;
                    }
                    s.diag[c] = 7.0;
                    for a in 0..3 {
                        if let Some(q) = s.neighbour([i, j, k], a, true) {
                            let d = s.index(q[0], q[1], q[2]);
                            if s.active[d] && d != c {
                                s.couple(a, c, (1.0 + (rnd() * 3.0).floor()) as f32);
                            }
                        }
                    }
                }
            }
        }
        let x: Vec<f64> = (0..n).map(|_| rnd() - 0.5).collect();
        let y: Vec<f64> = (0..n).map(|_| rnd() - 0.5).collect();
        let mut ax = vec![0.0; n];
        let mut ay = vec![0.0; n];
        s.apply(&x, &mut ax);
        s.apply(&y, &mut ay);
        let l: f64 = y.iter().zip(&ax).map(|(a, b)| a * b).sum();
        let r: f64 = x.iter().zip(&ay).map(|(a, b)| a * b).sum();
        assert!((l - r).abs() < 1e-12, "{l} vs {r}");
        // Dense reference for one unit vector per node.
        for c in 0..n {
            let mut e = vec![0.0; n];
            e[c] = 1.0;
            let mut col = vec![0.0; n];
            s.apply(&e, &mut col);
            let [i, j, k] = [c % 5, (c / 5) % 2, c / 10];
            let mut expect = vec![0.0; n];
            expect[c] = s.diag[c] as f64;
            for a in 0..3 {
                for up in [true, false] {
                    if let Some(q) = s.neighbour([i, j, k], a, up) {
                        let d = s.index(q[0], q[1], q[2]);
                        let wv = if up { s.w[a][c] } else { s.w[a][d] };
                        expect[d] -= wv as f64;
                    }
                }
            }
            for d in 0..n {
                assert!((col[d] - expect[d]).abs() < 1e-12, "c={c} d={d}");
            }
        }
    }
}
