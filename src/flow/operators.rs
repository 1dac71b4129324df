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
//! that of the vectors ([`super::real::Real`]: `f64`, or `f32` inside the multigrid cycles of
//! the Stokes preconditioner). Inactive nodes (closed faces, solid cells) carry
//! an identity row and zero couplings, so they stay at zero. An operator whose couplings are
//! all 1 between active neighbours (the fine MAC velocity operators) may drop them and derive
//! them from the active mask ([`Stencil::use_unit_weights`]: 12 bytes less per node, the same
//! products bit for bit).
//!
//! All kernels parallelise over z-planes; each output value is computed by one thread in a
//! fixed order, so results are bit-identical for any thread count.

use super::real::Real;
use super::simd::with_avx2;
use rayon::prelude::*;

/// A symmetric 7-point operator `y = diag·x − Σ w·x_neighbour` on a structured grid.
#[derive(Debug, Clone)]
pub struct Stencil {
    pub shape: [usize; 3],
    pub periodic: [bool; 3],
    pub active: Vec<bool>,
    pub diag: Vec<f32>,
    /// `w[a][c]`: coupling between node `c` and its `+a` neighbour (0 at a closed end).
    /// Empty when [`Stencil::unit_weights`] is set.
    pub w: [Vec<f32>; 3],
    /// The couplings are not stored: every two distinct active neighbours are coupled with
    /// weight 1, every other pair with 0 (the fine MAC velocity operators, see
    /// [`Stencil::use_unit_weights`]). Saves 12 bytes per node; the products are bit-identical.
    pub unit_weights: bool,
}

/// The neighbour of node `ijk` of a grid of `shape` one step along `axis` in direction `up`
/// (wrapping on a `periodic` axis), or `None` beyond a closed end: [`Stencil::neighbour`]
/// without a stencil, for code that assembles one.
#[inline]
pub fn grid_neighbour(
    shape: [usize; 3],
    periodic: [bool; 3],
    ijk: [usize; 3],
    axis: usize,
    up: bool,
) -> Option<[usize; 3]> {
    let n = shape[axis];
    let mut q = ijk;
    if up {
        if ijk[axis] + 1 < n {
            q[axis] += 1;
        } else if periodic[axis] {
            q[axis] = 0;
        } else {
            return None;
        }
    } else if ijk[axis] > 0 {
        q[axis] -= 1;
    } else if periodic[axis] {
        q[axis] = n - 1;
    } else {
        return None;
    }
    Some(q)
}

/// Per-thread row buffers of the stencil kernels: the off-diagonal sums of one row and a
/// row of zeros standing in for a missing neighbour row. Reusable for any row of the same
/// length: the sums are rewritten whole for each row and the zero rows are never written.
pub(super) struct RowScratch<T> {
    off: Vec<T>,
    zx: Vec<T>,
    zw: Vec<f32>,
}

impl<T: Real> RowScratch<T> {
    pub(super) fn new(nx: usize) -> Self {
        RowScratch {
            off: vec![T::ZERO; nx],
            zx: vec![T::ZERO; nx],
            zw: vec![0.0; nx],
        }
    }
}

/// The x values the row kernels of one z-plane read: that plane and the planes above and
/// below it (wrapped on a periodic axis; `None` beyond a closed end or on an axis one node
/// long). Usually slices of one grid vector ([`Stencil::planes_of`]); the fused Jacobi pair
/// passes planes from its own buffers.
#[derive(Clone, Copy)]
pub(super) struct Planes<'a, T> {
    pub cur: &'a [T],
    pub up: Option<&'a [T]>,
    pub down: Option<&'a [T]>,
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
            unit_weights: false,
        }
    }

    /// Coupling weight between node `ijk` and its `+axis` neighbour, stored or derived.
    pub fn weight(&self, axis: usize, ijk: [usize; 3]) -> f32 {
        let c = self.index(ijk[0], ijk[1], ijk[2]);
        if !self.unit_weights {
            return self.w[axis][c];
        }
        self.derived_weight(axis, ijk, c)
    }

    /// Linear index of the `+axis` neighbour of node `c` at `ijk` (wrapping on a periodic
    /// axis), `None` beyond a closed end or when the wrap returns to `c` (an axis one node long).
    #[inline]
    pub fn up_neighbour(&self, axis: usize, ijk: [usize; 3], c: usize) -> Option<usize> {
        let n = self.shape[axis];
        let stride = match axis {
            0 => 1,
            1 => self.shape[0],
            _ => self.shape[0] * self.shape[1],
        };
        if ijk[axis] + 1 < n {
            Some(c + stride)
        } else if self.periodic[axis] && n > 1 {
            Some(c - (n - 1) * stride)
        } else {
            None
        }
    }

    /// The unit weight of [`Stencil::use_unit_weights`]: 1 between two distinct active
    /// neighbours, 0 otherwise.
    #[inline]
    fn derived_weight(&self, axis: usize, ijk: [usize; 3], c: usize) -> f32 {
        match self.up_neighbour(axis, ijk, c) {
            Some(q) if self.active[c] && self.active[q] => 1.0,
            _ => 0.0,
        }
    }

    /// Drop the stored couplings when every one of them is the unit weight between two
    /// distinct active neighbours (and zero otherwise), so that [`Stencil::weight`] derives
    /// them from the active mask. Returns whether it did; an operator with any other weight
    /// keeps them. Its kernels then require the input vector to be zero on inactive nodes
    /// (true of every vector the Stokes solver and the multigrid cycle pass in).
    pub fn use_unit_weights(&mut self) -> bool {
        if self.unit_weights {
            return true;
        }
        let [nx, ny, nz] = self.shape;
        let same = (0..nz).into_par_iter().all(|k| {
            (0..ny).all(|j| {
                (0..nx).all(|i| {
                    let c = self.index(i, j, k);
                    (0..3).all(|a| self.w[a][c] == self.derived_weight(a, [i, j, k], c))
                })
            })
        });
        if same {
            self.unit_weights = true;
            self.w = Default::default();
        }
        same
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
        grid_neighbour(self.shape, self.periodic, ijk, axis, up)
    }

    /// Start of row (j, k) of the grid.
    #[inline(always)]
    fn row_start(&self, j: usize, k: usize) -> usize {
        self.shape[0] * (j + self.shape[1] * k)
    }

    /// The rows above and below position `pos` of `n` along `axis` (y or z): wrapped on a
    /// periodic axis, `None` beyond a closed end.
    #[inline(always)]
    pub(super) fn neighbour_planes(
        &self,
        axis: usize,
        pos: usize,
        n: usize,
    ) -> (Option<usize>, Option<usize>) {
        let periodic = self.periodic[axis];
        let up = if pos + 1 < n {
            Some(pos + 1)
        } else {
            periodic.then_some(0)
        };
        let down = if pos > 0 {
            Some(pos - 1)
        } else {
            periodic.then_some(n - 1)
        };
        (up, down)
    }

    /// The z-planes of `x` a row kernel of plane k reads (see [`Planes`]).
    #[inline(always)]
    pub(super) fn planes_of<'a, T>(&self, x: &'a [T], k: usize) -> Planes<'a, T> {
        let [nx, ny, nz] = self.shape;
        let plane = nx * ny;
        let at = |p: usize| &x[p * plane..(p + 1) * plane];
        if nz == 1 {
            return Planes {
                cur: at(k),
                up: None,
                down: None,
            };
        }
        let (up, down) = self.neighbour_planes(2, k, nz);
        Planes {
            cur: at(k),
            up: up.map(at),
            down: down.map(at),
        }
    }

    /// The y/z neighbour rows of row (j, k) in the order their terms are summed (y up,
    /// y down, z up, z down): the x values of the row that enters (from `planes`), and the
    /// start of the row whose stored weight is the coupling (this row's own for an `up`
    /// neighbour, the neighbour's for a `down` one); `None` for a missing neighbour (closed
    /// end, or an axis one node long).
    #[inline(always)]
    fn yz_neighbours<'a, T>(
        &self,
        planes: Planes<'a, T>,
        j: usize,
        k: usize,
    ) -> [Option<(&'a [T], usize)>; 4] {
        let [nx, ny, nz] = self.shape;
        let base = self.row_start(j, k);
        let row = |p: &'a [T], jj: usize| &p[nx * jj..nx * (jj + 1)];
        let mut rows = [None; 4];
        if ny > 1 {
            let (up, down) = self.neighbour_planes(1, j, ny);
            rows[0] = up.map(|jj| (row(planes.cur, jj), base));
            rows[1] = down.map(|jj| (row(planes.cur, jj), self.row_start(jj, k)));
        }
        if nz > 1 {
            let (_, down) = self.neighbour_planes(2, k, nz);
            rows[2] = planes.up.map(|p| (row(p, j), base));
            rows[3] = planes
                .down
                .zip(down)
                .map(|(p, kk)| (row(p, j), self.row_start(j, kk)));
        }
        rows
    }

    /// `out[i] = Σ_neighbours w · x_neighbour` for the row (j, k), in one pass over the row.
    ///
    /// Each value is summed in the order of a term-by-term accumulation from 0.0 (x below,
    /// x above, the periodic x wrap, y up, y down, z up, z down), so the sums are the same
    /// bit for bit; a missing neighbour adds a row of zeros (`RowScratch::zx`/`zw`), which
    /// can only turn a −0.0 sum into +0.0.
    #[inline(always)]
    fn offdiag_row<T: Real>(
        &self,
        planes: Planes<'_, T>,
        j: usize,
        k: usize,
        rs: &mut RowScratch<T>,
    ) {
        if self.unit_weights {
            self.offdiag_row_unit(planes, j, k, rs);
            return;
        }
        let nx = self.shape[0];
        let rows = self.yz_neighbours(planes, j, k);
        let RowScratch { off, zx, zw } = rs;
        let nb = |slot: usize| -> (&[T], &[f32]) {
            match rows[slot] {
                Some((xr, ws)) => (xr, &self.w[1 + slot / 2][ws..ws + nx]),
                None => (&zx[..nx], &zw[..nx]),
            }
        };
        let (x1, w1) = nb(0);
        let (x2, w2) = nb(1);
        let (x3, w3) = nb(2);
        let (x4, w4) = nb(3);
        let base = self.row_start(j, k);
        let out = &mut off[..nx];
        let xr = &planes.cur[nx * j..nx * (j + 1)];
        let w0 = &self.w[0][base..base + nx];
        // A macro, not a closure: the closure was not inlined, which kept the loop scalar.
        macro_rules! yz {
            ($i:expr, $s:expr) => {{
                let i = $i;
                $s + T::from_f32(w1[i]) * x1[i]
                    + T::from_f32(w2[i]) * x2[i]
                    + T::from_f32(w3[i]) * x3[i]
                    + T::from_f32(w4[i]) * x4[i]
            }};
        }
        if nx == 1 {
            out[0] = yz!(0, T::ZERO);
            return;
        }
        let periodic = self.periodic[0];
        let wrap = T::from_f32(w0[nx - 1]);
        let mut s0 = T::ZERO + T::from_f32(w0[0]) * xr[1];
        if periodic {
            s0 += wrap * xr[nx - 1];
        }
        out[0] = yz!(0, s0);
        for i in 1..nx - 1 {
            let s = T::ZERO + T::from_f32(w0[i - 1]) * xr[i - 1] + T::from_f32(w0[i]) * xr[i + 1];
            out[i] = yz!(i, s);
        }
        let mut sl = T::ZERO + T::from_f32(w0[nx - 2]) * xr[nx - 2];
        if periodic {
            sl += wrap * xr[0];
        }
        out[nx - 1] = yz!(nx - 1, sl);
    }

    /// [`Stencil::offdiag_row`] with the unit weights of [`Stencil::unit_weights`], for an `x`
    /// that is zero on every inactive node (the invariant of every caller: inactive entries
    /// enter as zero and every kernel keeps them zero). Then a coupling to an inactive
    /// neighbour adds that neighbour's zero, as its stored weight 0 would, and only the rows
    /// of inactive nodes need masking: the same sums in the same order, bit for bit (a sum
    /// started from 0.0 does not see the sign of a zero term).
    #[inline(always)]
    fn offdiag_row_unit<T: Real>(
        &self,
        planes: Planes<'_, T>,
        j: usize,
        k: usize,
        rs: &mut RowScratch<T>,
    ) {
        let nx = self.shape[0];
        let base = self.row_start(j, k);
        let rows = self.yz_neighbours(planes, j, k);
        let RowScratch { off, zx, .. } = rs;
        let nb = |slot: usize| -> &[T] {
            match rows[slot] {
                Some((xr, _)) => xr,
                None => &zx[..nx],
            }
        };
        let (x1, x2, x3, x4) = (nb(0), nb(1), nb(2), nb(3));
        let out = &mut off[..nx];
        let act = &self.active[base..base + nx];
        let xr = &planes.cur[nx * j..nx * (j + 1)];
        debug_assert!(xr.iter().zip(act).all(|(v, &a)| a || *v == T::ZERO));
        // A macro, not a closure: the closure was not inlined, which kept the loop scalar.
        macro_rules! yz {
            ($i:expr, $s:expr) => {{
                let i = $i;
                let s = $s + x1[i] + x2[i] + x3[i] + x4[i];
                if act[i] {
                    s
                } else {
                    T::ZERO
                }
            }};
        }
        if nx == 1 {
            out[0] = yz!(0, T::ZERO);
            return;
        }
        let periodic = self.periodic[0];
        let mut s0 = T::ZERO + xr[1];
        if periodic {
            s0 += xr[nx - 1];
        }
        out[0] = yz!(0, s0);
        for i in 1..nx - 1 {
            out[i] = yz!(i, T::ZERO + xr[i - 1] + xr[i + 1]);
        }
        let mut sl = T::ZERO + xr[nx - 2];
        if periodic {
            sl += xr[0];
        }
        out[nx - 1] = yz!(nx - 1, sl);
    }

    /// Run `f(row_base, offdiag_row, out_row)` for every row in parallel over z-planes.
    fn for_rows<T: Real, F>(&self, x: &[T], out: &mut [T], f: F)
    where
        F: Fn(usize, &[T], &mut [T]) + Sync,
    {
        let [nx, ny, _] = self.shape;
        // One row scratch per rayon job, not per plane: on the coarse levels a plane is a
        // few rows, and allocating per plane cost ≈ 1 % of a Stokes solve.
        out.par_chunks_mut(nx * ny).enumerate().for_each_init(
            || RowScratch::new(nx),
            |rs, (k, plane)| {
                let planes = self.planes_of(x, k);
                with_avx2(
                    #[inline(always)]
                    || {
                        for j in 0..ny {
                            self.offdiag_row(planes, j, k, rs);
                            let base = self.row_start(j, k);
                            f(base, &rs.off, &mut plane[j * nx..(j + 1) * nx]);
                        }
                    },
                );
            },
        );
    }

    /// y = A x.
    pub fn apply<T: Real>(&self, x: &[T], y: &mut [T]) {
        self.for_rows(x, y, |base, off, yr| {
            let n = yr.len();
            let (d, xr) = (&self.diag[base..base + n], &x[base..base + n]);
            for (i, yi) in yr.iter_mut().enumerate() {
                *yi = T::from_f32(d[i]) * xr[i] - off[i];
            }
        });
    }

    /// r = b − A x.
    pub fn residual<T: Real>(&self, x: &[T], b: &[T], r: &mut [T]) {
        self.for_rows(x, r, |base, off, rr| {
            let n = rr.len();
            let (d, xr, br) = (
                &self.diag[base..base + n],
                &x[base..base + n],
                &b[base..base + n],
            );
            for (i, ri) in rr.iter_mut().enumerate() {
                *ri = br[i] - T::from_f32(d[i]) * xr[i] + off[i];
            }
        });
    }

    /// The product `A x` of row (j, k) into `out` (length nx): the row kernel of
    /// [`Stencil::apply`] (the same values bit for bit), for fused kernels (the Stokes
    /// operator product, which adds the pressure gradient and compacts in the same pass).
    #[inline(always)]
    pub(super) fn apply_row<T: Real>(
        &self,
        x: &[T],
        j: usize,
        k: usize,
        rs: &mut RowScratch<T>,
        out: &mut [T],
    ) {
        self.offdiag_row(self.planes_of(x, k), j, k, rs);
        let base = self.row_start(j, k);
        let n = out.len();
        let (d, xr, off) = (&self.diag[base..base + n], &x[base..base + n], &rs.off[..n]);
        for (i, yi) in out.iter_mut().enumerate() {
            *yi = T::from_f32(d[i]) * xr[i] - off[i];
        }
    }

    /// The residual `b − A x` of row (j, k) into `out` (length nx): the row kernel of
    /// [`Stencil::residual`], for fused kernels (the multigrid's residual + restriction).
    #[inline(always)]
    pub(super) fn residual_row<T: Real>(
        &self,
        x: &[T],
        b: &[T],
        j: usize,
        k: usize,
        rs: &mut RowScratch<T>,
        out: &mut [T],
    ) {
        self.offdiag_row(self.planes_of(x, k), j, k, rs);
        let base = self.row_start(j, k);
        let n = out.len();
        let (d, xr, br, off) = (
            &self.diag[base..base + n],
            &x[base..base + n],
            &b[base..base + n],
            &rs.off[..n],
        );
        for (i, ri) in out.iter_mut().enumerate() {
            *ri = br[i] - T::from_f32(d[i]) * xr[i] + off[i];
        }
    }

    /// One damped-Jacobi sweep: `x_new = x + ω D⁻¹ (b − A x)` (inactive nodes keep `b`).
    pub fn jacobi<T: Real>(&self, omega: f64, x: &[T], b: &[T], x_new: &mut [T]) {
        let omega = T::from_f64(omega);
        let [nx, ny, _] = self.shape;
        x_new[..self.len()]
            .par_chunks_mut(nx * ny)
            .enumerate()
            .for_each_init(
                || RowScratch::new(nx),
                |rs, (k, out)| {
                    with_avx2(
                        #[inline(always)]
                        || self.jacobi_plane(omega, self.planes_of(x, k), k, b, out, rs),
                    );
                },
            );
    }

    /// The Jacobi sweep of z-plane k into `out` (one plane), reading x from `planes`: the
    /// kernel of [`Stencil::jacobi`] and of the fused pair (`super::jacobi_pair`), so both
    /// give the same values bit for bit.
    #[inline(always)]
    pub(super) fn jacobi_plane<T: Real>(
        &self,
        omega: T,
        planes: Planes<'_, T>,
        k: usize,
        b: &[T],
        out: &mut [T],
        rs: &mut RowScratch<T>,
    ) {
        let [nx, ny, _] = self.shape;
        for j in 0..ny {
            self.offdiag_row(planes, j, k, rs);
            let base = self.row_start(j, k);
            let (dr, xo, br, act) = (
                &self.diag[base..base + nx],
                &planes.cur[nx * j..nx * (j + 1)],
                &b[base..base + nx],
                &self.active[base..base + nx],
            );
            let off = &rs.off[..nx];
            for (i, xi) in out[nx * j..nx * (j + 1)].iter_mut().enumerate() {
                let d = T::from_f32(dr[i]);
                let v = xo[i] + omega * (br[i] - d * xo[i] + off[i]) / d;
                *xi = if act[i] { v } else { br[i] };
            }
        }
    }

    /// The first damped-Jacobi sweep from x = 0, `x_new = ω D⁻¹ b` (inactive nodes take `b`),
    /// without the stencil pass; the same floating-point result as [`Stencil::jacobi`] on 0.
    pub fn jacobi_from_zero<T: Real>(&self, omega: f64, b: &[T], x_new: &mut [T]) {
        let omega = T::from_f64(omega);
        let plane = self.shape[0] * self.shape[1];
        x_new[..self.len()]
            .par_chunks_mut(plane)
            .enumerate()
            .for_each(|(k, xp)| {
                with_avx2(
                    #[inline(always)]
                    || self.jacobi_from_zero_plane(omega, k, b, xp),
                );
            });
    }

    /// The sweep from zero of z-plane k into `out` (one plane): the kernel of
    /// [`Stencil::jacobi_from_zero`] and of the fused pair from zero (`super::jacobi_pair`).
    /// Plane slices and an index loop rather than zipped parallel iterators: the loop
    /// vectorises.
    #[inline(always)]
    pub(super) fn jacobi_from_zero_plane<T: Real>(
        &self,
        omega: T,
        k: usize,
        b: &[T],
        out: &mut [T],
    ) {
        let plane = self.shape[0] * self.shape[1];
        let range = k * plane..(k + 1) * plane;
        let (bp, dp, ap) = (
            &b[range.clone()],
            &self.diag[range.clone()],
            &self.active[range],
        );
        for i in 0..plane {
            let v = omega * bp[i] / T::from_f32(dp[i]);
            out[i] = if ap[i] { v } else { bp[i] };
        }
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

    /// Unit weights derived from the mask give bit-identical products to stored ones, and an
    /// operator with any other weight keeps its stored weights.
    #[test]
    fn unit_weights_match_stored_ones_bit_for_bit() {
        for (shape, periodic) in [
            ([6usize, 4, 3], [true, true, true]),
            ([5, 2, 4], [false, true, false]),
            ([1, 3, 2], [true, false, true]),
        ] {
            let mut s = Stencil::identity(shape, periodic);
            let n = s.len();
            for c in 0..n {
                s.active[c] = (c * 5 + 3) % 7 > 1;
                s.diag[c] = 6.5;
            }
            for k in 0..shape[2] {
                for j in 0..shape[1] {
                    for i in 0..shape[0] {
                        let c = s.index(i, j, k);
                        for a in 0..3 {
                            if let Some(q) = s.neighbour([i, j, k], a, true) {
                                let d = s.index(q[0], q[1], q[2]);
                                if d != c && s.active[c] && s.active[d] {
                                    s.couple(a, c, 1.0);
                                }
                            }
                        }
                    }
                }
            }
            let mut u = s.clone();
            assert!(u.use_unit_weights() && u.w[0].is_empty());
            // Zero on inactive nodes, the unit-weight kernels' precondition.
            let x: Vec<f64> = (0..n)
                .map(|c| {
                    if s.active[c] {
                        ((c * 37) % 11) as f64 - 4.3
                    } else {
                        0.0
                    }
                })
                .collect();
            let b: Vec<f64> = (0..n).map(|c| ((c * 13) % 5) as f64 + 0.7).collect();
            let (mut y1, mut y2) = (vec![0.0; n], vec![0.0; n]);
            s.apply(&x, &mut y1);
            u.apply(&x, &mut y2);
            assert_eq!(y1, y2);
            s.residual(&x, &b, &mut y1);
            u.residual(&x, &b, &mut y2);
            assert_eq!(y1, y2);
            s.jacobi(0.7, &x, &b, &mut y1);
            u.jacobi(0.7, &x, &b, &mut y2);
            assert_eq!(y1, y2);
            if let Some(c) = (0..n).find(|&c| s.w[0][c] == 1.0) {
                let mut t = s.clone();
                t.w[0][c] = 2.0;
                assert!(!t.use_unit_weights() && t.w[0][c] == 2.0 && !t.unit_weights);
            }
        }
    }
}
