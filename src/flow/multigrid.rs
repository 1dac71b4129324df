//! Geometric-aggregation multigrid for [`Stencil`] operators, used as a preconditioner.
//!
//! Coarsening merges 2×2×2 blocks of nodes (an axis of length 1 stays 1); only active nodes
//! join an aggregate. The prolongation is piecewise constant, the restriction its transpose
//! and the coarse operator the Galerkin product Pᵀ A P, which for a 7-point operator is again
//! a 7-point operator with integer weights (non-integer diagonals with sub-voxel walls, summed
//! in `f64` and rounded to `f32`; the coarse levels only precondition) — so complicated pore
//! geometry needs no
//! re-discretisation: the coarse levels inherit it exactly. Smoothing is damped Jacobi (the
//! same number of sweeps before and after; on large grids in fused pairs, two sweeps per pass
//! over memory, [`super::jacobi_pair`]), with one damping factor for every sweep or, with
//! [`MultigridParams::chebyshev_fraction`], the Chebyshev factors of [`sweep_weights`]
//! (the Stokes cycles' default; post-smoothing runs them in reverse order), the coarsest
//! level is solved by dense Cholesky,
//! and the cycle (V or W) is therefore a fixed, symmetric positive-definite linear operator —
//! what CG and MINRES need from a preconditioner. Every kernel is deterministic in parallel.
//!
//! The cycle runs on `f64` or, with [`MultigridParams::f32_work`], `f32` work vectors (the
//! coarsest solve is `f64` either way); its work buffers ([`CycleScratch`]) are reused from
//! one application to the next and shared between hierarchies. The fine residual is never
//! stored: it is computed row by row where it is restricted. Its input and output may be
//! compact vectors ([`CycleInput`], [`CycleOutput`], [`Multigrid::precondition_between`]),
//! moved straight into and out of the `f32` work vectors. The fine level may smooth more
//! than the coarse ones on deep hierarchies ([`MultigridParams::fine_sweeps_grow_above_depth`]).

use super::compact::Packed;
use super::operators::{RowScratch, Stencil};
use super::params::MultigridParams;
use super::real::Real;
use super::simd::with_avx2;
use rayon::prelude::*;

/// One coarse level: its operator and the map from the finer level.
#[derive(Debug, Clone)]
struct Level {
    op: Stencil,
}

/// Dense Cholesky factor of the coarsest operator restricted to its active nodes.
#[derive(Debug, Clone)]
struct CoarseSolver {
    nodes: Vec<usize>,
    /// Transpose Lᵀ of the lower-triangular Cholesky factor, row-major n×n: both
    /// substitutions then read contiguous rows (of Lᵀ) instead of columns strided by n, with
    /// the same operations in the same order; `None` when the factorisation failed (then
    /// Jacobi sweeps are used).
    factor: Option<Vec<f64>>,
}

/// Work buffers of the multigrid cycle, reused from one cycle to the next and shared by
/// every hierarchy that is cycled with them (one per Stokes system: the three velocity
/// components and the pressure Poisson operator take turns), so that a cycle neither
/// allocates, page-faults nor zero-fills its temporaries. Per level: the fine-level sweep
/// buffer and the coarse right-hand side and solution. Every buffer is fully written before
/// it is read, so what a previous hierarchy left in it does not matter.
#[derive(Debug, Default)]
pub struct CycleScratch {
    levels: Vec<LevelScratch<f64>>,
    levels32: Vec<LevelScratch<f32>>,
    /// The right-hand side and the result of an `f32` cycle.
    b32: Vec<f32>,
    x32: Vec<f32>,
    /// Full-grid copies of compact vectors on the general (`f64` or repeated-cycle) path.
    r64: Vec<f64>,
    z64: Vec<f64>,
}

impl CycleScratch {
    /// The cycle's `f32` right-hand-side and solution buffers, lent out between cycles (their
    /// contents do not matter to the next cycle): BFBt's middle product runs in them.
    pub fn f32_pair(&mut self) -> (&mut Vec<f32>, &mut Vec<f32>) {
        (&mut self.b32, &mut self.x32)
    }

    /// The full-grid `f64` buffers of the general path, lent out in the same way.
    pub fn f64_pair(&mut self) -> (&mut Vec<f64>, &mut Vec<f64>) {
        (&mut self.r64, &mut self.z64)
    }
}

/// The right-hand side of a preconditioner application: a full-grid vector, or a compact
/// one ([`Packed`]) of the fine operator's grid whose missing entries are zero.
#[derive(Clone, Copy)]
pub enum CycleInput<'a> {
    Full(&'a [f64]),
    Packed(&'a Packed, &'a [f64]),
}

/// Where the result of a preconditioner application goes: a full-grid vector, or the kept
/// nodes of a compact one ([`Packed`]).
pub enum CycleOutput<'a> {
    Full(&'a mut [f64]),
    Packed(&'a Packed, &'a mut [f64]),
}

#[derive(Debug, Default)]
struct LevelScratch<T> {
    t: Vec<T>,
    rc: Vec<T>,
    xc: Vec<T>,
}

/// A multigrid hierarchy built once for one operator.
#[derive(Debug, Clone)]
pub struct Multigrid {
    /// levels[0] is the fine operator.
    levels: Vec<Level>,
    coarse: CoarseSolver,
    params: MultigridParams,
    /// Sweeps before and after the coarse correction on the fine level (see
    /// [`MultigridParams::fine_sweeps_grow_above_depth`]); the coarse levels use
    /// `params.smoothing_sweeps`.
    fine_sweeps: usize,
    /// Damping factor of each pre-smoothing sweep, in order, on the fine and on the coarse
    /// levels ([`sweep_weights`]); post-smoothing runs them in reverse order, which makes it
    /// the adjoint of the pre-smoothing and the cycle symmetric.
    fine_weights: Vec<f64>,
    coarse_weights: Vec<f64>,
}

/// The damping factors of `sweeps` smoothing sweeps: `jacobi_omega` each (weighted Jacobi),
/// or, with [`MultigridParams::chebyshev_fraction`] f > 0, the reciprocals of the roots of
/// the degree-`sweeps` Chebyshev polynomial on [2f, 2]: the sweeps then apply
/// p(D⁻¹A) = Π (1 − ω_k D⁻¹A), the polynomial of that degree with p(0) = 1 that is smallest
/// in magnitude on [2f, 2] (Saad, *Iterative Methods for Sparse Linear Systems*, §12.3).
/// 2 bounds the spectrum of D⁻¹A for every operator here (Gershgorin: a diagonal at least
/// the sum of the magnitudes of its row's couplings), so |p| < 1 on (0, 2]: the smoother
/// converges in the energy norm and the cycle stays positive definite. The factors commute,
/// so their order only matters for rounding; largest root (smallest ω) first.
fn sweep_weights(params: &MultigridParams, sweeps: usize) -> Vec<f64> {
    let f = params.chebyshev_fraction;
    if f <= 0.0 {
        return vec![params.jacobi_omega; sweeps];
    }
    let (lo, hi) = (2.0 * f, 2.0);
    let (centre, half) = (0.5 * (hi + lo), 0.5 * (hi - lo));
    (1..=sweeps)
        .map(|k| {
            let angle = std::f64::consts::PI * (2 * k - 1) as f64 / (2 * sweeps) as f64;
            1.0 / (centre + half * angle.cos())
        })
        .collect()
}

fn coarse_shape(shape: [usize; 3]) -> [usize; 3] {
    shape.map(|n| n.div_ceil(2))
}

/// Galerkin coarse operator of 2×2×2 aggregation. Parallel over coarse z-planes: each
/// coarse node sums its children's entries in the order z, y, x ascending whatever the
/// thread count.
fn coarsen(fine: &Stencil) -> Stencil {
    let cs = coarse_shape(fine.shape);
    let [nx, ny, nz] = fine.shape;
    let [cx, cy, _] = cs;
    let cplane = cx * cy;
    // Per coarse plane: active flags, f64 diagonal sums and f64 coupling sums.
    type PlaneSums = (Vec<bool>, Vec<f64>, [Vec<f64>; 3]);
    let planes: Vec<PlaneSums> = (0..cs[2])
        .into_par_iter()
        .map(|kc| {
            let mut active = vec![false; cplane];
            let mut diag = vec![0.0f64; cplane];
            let mut w = [
                vec![0.0f64; cplane],
                vec![0.0f64; cplane],
                vec![0.0f64; cplane],
            ];
            let offset = kc * cplane;
            for k in (2 * kc)..(2 * kc + 2).min(nz) {
                for j in 0..ny {
                    for i in 0..nx {
                        let f = fine.index(i, j, k);
                        if !fine.active[f] {
                            continue;
                        }
                        let ci = i / 2 + cx * (j / 2);
                        active[ci] = true;
                        diag[ci] += fine.diag[f] as f64;
                        for (a, wa) in w.iter_mut().enumerate() {
                            let wv = fine.weight(a, [i, j, k]) as f64;
                            if wv == 0.0 {
                                continue;
                            }
                            let Some(q) = fine.neighbour([i, j, k], a, true) else {
                                continue;
                            };
                            let cj = (q[0] / 2) + cx * ((q[1] / 2) + cy * (q[2] / 2));
                            if cj == ci + offset {
                                diag[ci] -= 2.0 * wv;
                            } else {
                                wa[ci] += wv;
                            }
                        }
                    }
                }
            }
            (active, diag, w)
        })
        .collect();
    let mut c = Stencil::identity(cs, fine.periodic);
    for (kc, (active, diag, w)) in planes.into_iter().enumerate() {
        let offset = kc * cplane;
        for l in 0..cplane {
            let ci = offset + l;
            if active[l] && diag[l] > 1e-9 {
                c.active[ci] = true;
                c.diag[ci] = diag[l] as f32;
                for (cw, wa) in c.w.iter_mut().zip(&w) {
                    cw[ci] = wa[l] as f32;
                }
            }
        }
    }
    // A coupling into a node made inactive above must vanish too (keeps symmetry).
    let [cx, cy, cz] = cs;
    for k in 0..cz {
        for j in 0..cy {
            for i in 0..cx {
                let ci = c.index(i, j, k);
                for a in 0..3 {
                    if c.w[a][ci] == 0.0 {
                        continue;
                    }
                    let q = c.neighbour([i, j, k], a, true);
                    let ok = c.active[ci] && q.is_some_and(|q| c.active[c.index(q[0], q[1], q[2])]);
                    if !ok {
                        c.w[a][ci] = 0.0;
                    }
                }
            }
        }
    }
    c
}

/// Restriction rc = Pᵀ r (sums over the active children of each coarse node).
#[cfg(test)]
fn restrict(fine: &Stencil, coarse: &Stencil, r: &[f64], rc: &mut [f64]) {
    let [nx, ny, nz] = fine.shape;
    let [cx, cy, _] = coarse.shape;
    rc.par_chunks_mut(cx * cy)
        .enumerate()
        .for_each(|(kc, plane)| {
            plane.iter_mut().for_each(|v| *v = 0.0);
            for k in (2 * kc)..(2 * kc + 2).min(nz) {
                for j in 0..ny {
                    for i in 0..nx {
                        let f = i + nx * (j + ny * k);
                        if fine.active[f] {
                            plane[i / 2 + cx * (j / 2)] += r[f];
                        }
                    }
                }
            }
        });
}

/// rc = Pᵀ (b − A x): the residual of each fine row computed where it is restricted, so
/// that the fine residual is never stored. Each coarse value sums its active children in
/// the order of [`restrict`] (z, y, x ascending): the same result bit for bit.
fn residual_restrict<T: Real>(fine: &Stencil, coarse: &Stencil, x: &[T], b: &[T], rc: &mut [T]) {
    let [nx, ny, nz] = fine.shape;
    let [cx, cy, _] = coarse.shape;
    rc.par_chunks_mut(cx * cy)
        .enumerate()
        // Row buffers per rayon job, not per plane (see `Stencil::for_rows`).
        .for_each_init(
            || (RowScratch::new(nx), vec![T::ZERO; nx]),
            |(rs, row), (kc, plane)| {
                with_avx2(
                    #[inline(always)]
                    || {
                        plane.iter_mut().for_each(|v| *v = T::ZERO);
                        for k in (2 * kc)..(2 * kc + 2).min(nz) {
                            for j in 0..ny {
                                fine.residual_row(x, b, j, k, rs, row);
                                let act = &fine.active[nx * (j + ny * k)..nx * (j + ny * k + 1)];
                                let out = &mut plane[cx * (j / 2)..cx * (j / 2 + 1)];
                                // Children 2i and 2i + 1 in turn; an inactive child adds
                                // +0.0, which changes nothing (a sum started from +0.0 is
                                // never −0.0), so the select gives the branch's values and
                                // lets the loop vectorise.
                                let keep = |r: T, a: bool| if a { r } else { T::ZERO };
                                let pairs = row.chunks_exact(2).zip(act.chunks_exact(2));
                                for (o, (r, a)) in out.iter_mut().zip(pairs) {
                                    *o = *o + keep(r[0], a[0]) + keep(r[1], a[1]);
                                }
                                if nx % 2 == 1 {
                                    out[nx / 2] += keep(row[nx - 1], act[nx - 1]);
                                }
                            }
                        }
                    },
                )
            },
        );
}

/// x += s · P xc (row by row, the coarse row read once per fine row; a select instead of a
/// branch so the loop vectorises, the same values bit for bit).
fn prolong_add<T: Real>(fine: &Stencil, coarse: &Stencil, s: f64, xc: &[T], x: &mut [T]) {
    let [nx, ny, _] = fine.shape;
    let [cx, cy, _] = coarse.shape;
    let s = T::from_f64(s);
    x.par_chunks_mut(nx * ny)
        .enumerate()
        .for_each(|(k, plane)| {
            with_avx2(
                #[inline(always)]
                || {
                    for j in 0..ny {
                        let c0 = cx * (j / 2 + cy * (k / 2));
                        let xrow = &xc[c0..c0 + cx];
                        let f0 = nx * (j + ny * k);
                        let act = &fine.active[f0..f0 + nx];
                        let out = &mut plane[nx * j..nx * (j + 1)];
                        // Pairs of children share their coarse value (the same products as per child).
                        let pairs = out.chunks_exact_mut(2).zip(act.chunks_exact(2));
                        for (c, (o, a)) in xrow.iter().zip(pairs) {
                            let v = s * *c;
                            o[0] = if a[0] { o[0] + v } else { o[0] };
                            o[1] = if a[1] { o[1] + v } else { o[1] };
                        }
                        if nx % 2 == 1 {
                            let v = out[nx - 1] + s * xrow[nx / 2];
                            out[nx - 1] = if act[nx - 1] { v } else { out[nx - 1] };
                        }
                    }
                },
            )
        });
}

impl CoarseSolver {
    fn new(op: &Stencil) -> Self {
        let nodes: Vec<usize> = (0..op.len()).filter(|&c| op.active[c]).collect();
        let n = nodes.len();
        let mut pos = vec![usize::MAX; op.len()];
        for (p, &c) in nodes.iter().enumerate() {
            pos[c] = p;
        }
        let mut a = vec![0.0f64; n * n];
        for (p, &c) in nodes.iter().enumerate() {
            a[p * n + p] += op.diag[c] as f64;
            let ijk = [
                c % op.shape[0],
                (c / op.shape[0]) % op.shape[1],
                c / (op.shape[0] * op.shape[1]),
            ];
            for ax in 0..3 {
                let wv = op.weight(ax, ijk) as f64;
                if wv == 0.0 {
                    continue;
                }
                if let Some(q) = op.neighbour(ijk, ax, true) {
                    let d = pos[op.index(q[0], q[1], q[2])];
                    if d != usize::MAX {
                        a[p * n + d] -= wv;
                        a[d * n + p] -= wv;
                    }
                }
            }
        }
        // In-place Cholesky (lower triangle).
        let mut ok = true;
        'outer: for j in 0..n {
            let mut s = a[j * n + j];
            for k in 0..j {
                s -= a[j * n + k] * a[j * n + k];
            }
            if s <= 1e-12 * a[j * n + j].abs().max(1e-300) {
                ok = false;
                break 'outer;
            }
            let d = s.sqrt();
            a[j * n + j] = d;
            for i in (j + 1)..n {
                let mut s = a[i * n + j];
                for k in 0..j {
                    s -= a[i * n + k] * a[j * n + k];
                }
                a[i * n + j] = s / d;
            }
        }
        let factor = ok.then(|| {
            let mut lt = vec![0.0f64; n * n];
            for i in 0..n {
                for k in 0..=i {
                    lt[k * n + i] = a[i * n + k];
                }
            }
            lt
        });
        CoarseSolver { nodes, factor }
    }

    /// x = A_c⁻¹ b on the active nodes (0 elsewhere), in `f64` whatever the vectors' type.
    fn solve<T: Real>(&self, op: &Stencil, b: &[T], x: &mut [T]) {
        x.iter_mut().for_each(|v| *v = T::ZERO);
        let n = self.nodes.len();
        match &self.factor {
            Some(lt) => {
                let mut y: Vec<f64> = self.nodes.iter().map(|&c| b[c].to_f64()).collect();
                // Forward substitution column by column: y[i] still receives its terms
                // l_ik·y_k in ascending k, as in the row-wise form, but the inner loop runs
                // over independent i (vectorisable) along a row of Lᵀ.
                for k in 0..n {
                    let yk = y[k] / lt[k * n + k];
                    y[k] = yk;
                    let col = &lt[k * n + k + 1..(k + 1) * n];
                    for (yi, lik) in y[k + 1..].iter_mut().zip(col) {
                        *yi -= lik * yk;
                    }
                }
                for i in (0..n).rev() {
                    let mut s = y[i];
                    let row = &lt[i * n..(i + 1) * n];
                    for k in (i + 1)..n {
                        s -= row[k] * y[k];
                    }
                    y[i] = s / lt[i * n + i];
                }
                for (p, &c) in self.nodes.iter().enumerate() {
                    x[c] = T::from_f64(y[p]);
                }
            }
            None => {
                let mut t = vec![T::ZERO; x.len()];
                for _ in 0..50 {
                    op.jacobi(0.8, x, b, &mut t);
                    x.copy_from_slice(&t);
                }
            }
        }
    }
}

impl Multigrid {
    /// Build the hierarchy of `fine` (the fine operator is copied into level 0).
    pub fn new(fine: Stencil, params: &MultigridParams) -> Self {
        let mut levels = vec![Level { op: fine }];
        loop {
            let last = &levels[levels.len() - 1].op;
            if last.len() <= params.coarsest_nodes.max(8) || last.shape.iter().all(|&n| n <= 1) {
                break;
            }
            let c = coarsen(last);
            levels.push(Level { op: c });
        }
        let coarse = CoarseSolver::new(&levels[levels.len() - 1].op);
        let grow_above = params.fine_sweeps_grow_above_depth;
        let fine_sweeps = if grow_above > 0 {
            params.smoothing_sweeps + levels.len().saturating_sub(grow_above)
        } else {
            params.smoothing_sweeps
        };
        Multigrid {
            levels,
            coarse,
            params: params.clone(),
            fine_sweeps,
            fine_weights: sweep_weights(params, fine_sweeps),
            coarse_weights: sweep_weights(params, params.smoothing_sweeps),
        }
    }

    /// The fine operator.
    pub fn fine(&self) -> &Stencil {
        &self.levels[0].op
    }

    /// Number of levels including the fine one.
    pub fn depth(&self) -> usize {
        self.levels.len()
    }

    /// Sweeps before and after the coarse correction on the fine level.
    pub fn fine_sweeps(&self) -> usize {
        self.fine_sweeps
    }

    /// z = M⁻¹ r: one cycle from a zero initial guess (with temporary work buffers).
    pub fn precondition(&self, r: &[f64], z: &mut [f64]) {
        self.precondition_with(r, z, &mut CycleScratch::default());
    }

    /// [`Multigrid::precondition`] with reusable work buffers (the same result bit for bit).
    ///
    /// With [`MultigridParams::f32_work`] the cycle runs on `f32` copies of `r` and `z`
    /// (rounded once on the way in, widened exactly on the way out; the coarsest solve stays
    /// `f64`): a fixed linear operator up to `f32` rounding (relative 6e-8), far below what
    /// a preconditioner needs, at half the memory traffic and twice the SIMD width.
    pub fn precondition_with(&self, r: &[f64], z: &mut [f64], scratch: &mut CycleScratch) {
        self.precondition_between(CycleInput::Full(r), CycleOutput::Full(z), scratch);
    }

    /// z = M⁻¹ r for vectors in any of the two layouts ([`CycleInput`], [`CycleOutput`]); the
    /// same values bit for bit as scattering a compact `r` into a full grid, calling
    /// [`Multigrid::precondition_with`] and gathering `z`. With `f32` work vectors and one
    /// cycle a compact `r` is scattered straight into the cycle's right-hand side and a
    /// compact `z` gathered straight from its solution: two full-grid `f64` passes fewer
    /// each way.
    pub fn precondition_between(
        &self,
        r: CycleInput<'_>,
        z: CycleOutput<'_>,
        scratch: &mut CycleScratch,
    ) {
        let len = self.fine().len();
        if self.params.f32_work && self.params.cycles <= 1 {
            self.cycle_f32(r, z, scratch);
            return;
        }
        // The general path works on full-grid f64 vectors.
        let mut rf = std::mem::take(&mut scratch.r64);
        let mut zf = std::mem::take(&mut scratch.z64);
        let r_full: &[f64] = match r {
            CycleInput::Full(r) => r,
            CycleInput::Packed(p, c) => {
                rf.resize(len, 0.0);
                p.scatter(c, &mut rf);
                &rf
            }
        };
        match z {
            CycleOutput::Full(z) => self.precondition_full(r_full, z, scratch),
            CycleOutput::Packed(p, c) => {
                zf.resize(len, 0.0);
                self.precondition_full(r_full, &mut zf, scratch);
                p.gather(&zf, c);
            }
        }
        scratch.r64 = rf;
        scratch.z64 = zf;
    }

    /// [`Multigrid::precondition_with`] on full-grid vectors, any precision and cycle count.
    fn precondition_full(&self, r: &[f64], z: &mut [f64], scratch: &mut CycleScratch) {
        if !self.params.f32_work {
            Self::size_levels(&self.levels, &mut scratch.levels);
        }
        self.cycle_once(r, z, scratch);
        if self.params.cycles > 1 {
            let op = &self.levels[0].op;
            let mut res = vec![0.0; r.len()];
            let mut dz = vec![0.0; r.len()];
            for _ in 1..self.params.cycles {
                op.residual(z, r, &mut res);
                self.cycle_once(&res, &mut dz, scratch);
                z.iter_mut().zip(&dz).for_each(|(a, b)| *a += b);
            }
        }
    }

    /// One cycle z = M⁻¹ r in the configured precision (no repetition).
    fn cycle_once(&self, r: &[f64], z: &mut [f64], scratch: &mut CycleScratch) {
        if self.params.f32_work {
            self.cycle_f32(CycleInput::Full(r), CycleOutput::Full(z), scratch);
        } else {
            self.cycle(0, r, z, true, &mut scratch.levels);
        }
    }

    /// One cycle on the `f32` work vectors: `r` rounded into the right-hand side, the
    /// solution widened into `z`, in either layout (a compact vector moves straight in/out).
    fn cycle_f32(&self, r: CycleInput<'_>, z: CycleOutput<'_>, scratch: &mut CycleScratch) {
        let len = self.fine().len();
        Self::size_levels(&self.levels, &mut scratch.levels32);
        let CycleScratch {
            levels32, b32, x32, ..
        } = scratch;
        b32.resize(len, 0.0);
        x32.resize(len, 0.0);
        match r {
            CycleInput::Full(r) => b32
                .par_iter_mut()
                .zip(r.par_iter())
                .for_each(|(b, r)| *b = *r as f32),
            CycleInput::Packed(p, c) => p.scatter(c, b32),
        }
        self.cycle(0, b32, x32, true, levels32);
        match z {
            CycleOutput::Full(z) => z
                .par_iter_mut()
                .zip(x32.par_iter())
                .for_each(|(z, x)| *z = *x as f64),
            CycleOutput::Packed(p, c) => p.gather(x32, c),
        }
    }

    /// Give `levels` one entry per non-coarsest level of `hierarchy` with buffers of its
    /// sizes (capacity only grows; their contents are not cleared).
    fn size_levels<T: Real>(hierarchy: &[Level], levels: &mut Vec<LevelScratch<T>>) {
        let depth = hierarchy.len();
        if levels.len() < depth {
            levels.resize_with(depth, || LevelScratch {
                t: Vec::new(),
                rc: Vec::new(),
                xc: Vec::new(),
            });
        }
        for (l, s) in levels.iter_mut().enumerate().take(depth - 1) {
            let n = hierarchy[l].op.len();
            let nc = hierarchy[l + 1].op.len();
            s.t.resize(n, T::ZERO);
            s.rc.resize(nc, T::ZERO);
            s.xc.resize(nc, T::ZERO);
        }
    }

    /// Sweeps `x ← x + ω_k D⁻¹ (b − A x)`, one per entry of `weights` in that order,
    /// alternating between `x` and `t` (no copies); the result ends in `x` (one copy when the
    /// count is odd). With `from_zero` the first sweep starts from x = 0 (then `x` need not be
    /// initialised).
    fn smooth<T: Real>(
        op: &Stencil,
        mut weights: impl ExactSizeIterator<Item = f64>,
        from_zero: bool,
        b: &[T],
        x: &mut [T],
        t: &mut [T],
    ) {
        let sweeps = weights.len();
        if sweeps == 0 {
            if from_zero {
                x.iter_mut().for_each(|v| *v = T::ZERO);
            }
            return;
        }
        if op.can_fuse_jacobi_pair() {
            Self::smooth_fused(op, weights, from_zero, b, x, t);
            return;
        }
        let mut next = || weights.next().expect("one weight per sweep");
        // in_x: whether the current iterate is in x.
        let mut in_x;
        let mut rest = sweeps;
        if from_zero {
            // Land the first sweep so that the last one ends in x.
            if sweeps % 2 == 1 {
                op.jacobi_from_zero(next(), b, x);
                in_x = true;
            } else {
                op.jacobi_from_zero(next(), b, t);
                in_x = false;
            }
            rest -= 1;
        } else {
            in_x = true;
        }
        for _ in 0..rest {
            if in_x {
                op.jacobi(next(), x, b, t);
            } else {
                op.jacobi(next(), t, b, x);
            }
            in_x = !in_x;
        }
        if !in_x {
            x.copy_from_slice(t);
        }
    }

    /// [`Multigrid::smooth`] on a grid large enough to stream from memory: the sweeps run in
    /// fused pairs in place ([`Stencil::jacobi_pair_in_place`], two sweeps per pass over
    /// memory; the sweep from zero pairs with the next one); an odd one runs plainly, first
    /// (the sweep from zero alone, or one sweep copied back into `x`). The same sweeps in the
    /// same order, so the same values bit for bit.
    fn smooth_fused<T: Real>(
        op: &Stencil,
        mut weights: impl ExactSizeIterator<Item = f64>,
        from_zero: bool,
        b: &[T],
        x: &mut [T],
        t: &mut [T],
    ) {
        let sweeps = weights.len();
        let mut next = || weights.next().expect("one weight per sweep");
        let mut rest = sweeps;
        if from_zero {
            if sweeps % 2 == 0 {
                op.jacobi_pair_from_zero([next(), next()], b, x);
                rest -= 2;
            } else {
                op.jacobi_from_zero(next(), b, x);
                rest -= 1;
            }
        } else if sweeps % 2 == 1 {
            op.jacobi(next(), x, b, t);
            x.copy_from_slice(t);
            rest -= 1;
        }
        while rest >= 2 {
            op.jacobi_pair_in_place([next(), next()], x, b);
            rest -= 2;
        }
    }

    /// One cycle on level `l` for `A_l x = b`, from x = 0 (`from_zero`) or from the given x.
    ///
    /// The textbook W-cycle: the residual is restricted once and the coarse level runs
    /// `cycle_index` cycles on it, each starting from the last, then one prolongation. With
    /// Galerkin coarse operators (A_c = Pᵀ A P, [`coarsen`]) that is the same linear operator
    /// as restricting the updated fine residual before each coarse cycle — R(b − A(x + P e))
    /// = R(b − A x) − A_c e — at one fine residual, restriction and prolongation per visit
    /// instead of `cycle_index` of each. The coarsest level is solved exactly, so it is
    /// solved once.
    fn cycle<T: Real>(
        &self,
        l: usize,
        b: &[T],
        x: &mut [T],
        from_zero: bool,
        scratch: &mut [LevelScratch<T>],
    ) {
        let op = &self.levels[l].op;
        if l + 1 == self.levels.len() {
            self.coarse.solve(op, b, x);
            return;
        }
        let p = &self.params;
        let (here, below) = scratch
            .split_first_mut()
            .expect("scratch sized for the depth");
        let LevelScratch { t, rc, xc } = here;
        let weights = if l == 0 {
            &self.fine_weights
        } else {
            &self.coarse_weights
        };
        // Pre-smoothing from zero: the first sweep is ω D⁻¹ b (no stencil pass needed).
        Self::smooth(op, weights.iter().copied(), from_zero, b, x, t);
        let cop = &self.levels[l + 1].op;
        residual_restrict(op, cop, x, b, rc);
        let coarse_cycles = if l + 2 == self.levels.len() {
            1
        } else {
            p.cycle_index.max(1)
        };
        for c in 0..coarse_cycles {
            self.cycle(l + 1, rc, xc, c == 0, below);
        }
        prolong_add(op, cop, p.coarse_scale, xc, x);
        Self::smooth(op, weights.iter().rev().copied(), false, b, x, t);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// (‖a − reference‖₂, ‖reference‖₂).
    fn difference_and_norm(a: &[f64], reference: &[f64]) -> (f64, f64) {
        let norm = reference.iter().map(|v| v * v).sum::<f64>().sqrt();
        let diff = a
            .iter()
            .zip(reference)
            .map(|(x, r)| (x - r) * (x - r))
            .sum::<f64>()
            .sqrt();
        (diff, norm)
    }

    /// CG on `s x = b` preconditioned by `mg`, to a relative residual of 1e-8 (200 at most).
    fn cg_to_1e8(s: &Stencil, mg: &Multigrid, b: &[f64]) -> crate::flow::linalg::KrylovInfo {
        let mut x = vec![0.0; b.len()];
        crate::flow::linalg::pcg(
            |x, y| s.apply(x, y),
            |r, z| mg.precondition(r, z),
            b,
            &mut x,
            200,
            |_, _, r| {
                if r < 1e-8 {
                    crate::flow::linalg::Control::Stop
                } else {
                    crate::flow::linalg::Control::Continue
                }
            },
        )
    }

    /// The cycle as it was before the textbook W-cycle: per visit the fine residual is
    /// restricted, corrected from a coarse cycle started at zero, `cycle_index` times.
    fn two_correction_cycle(mg: &Multigrid, l: usize, b: &[f64], x: &mut [f64]) {
        let op = &mg.levels[l].op;
        if l + 1 == mg.levels.len() {
            mg.coarse.solve(op, b, x);
            return;
        }
        let p = &mg.params;
        let cop = &mg.levels[l + 1].op;
        let mut t = vec![0.0; op.len()];
        let w = &mg.coarse_weights;
        Multigrid::smooth(op, w.iter().copied(), true, b, x, &mut t);
        for _ in 0..p.cycle_index.max(1) {
            let (mut rc, mut xc) = (vec![0.0; cop.len()], vec![0.0; cop.len()]);
            residual_restrict(op, cop, x, b, &mut rc);
            two_correction_cycle(mg, l + 1, &rc, &mut xc);
            prolong_add(op, cop, p.coarse_scale, &xc, x);
        }
        Multigrid::smooth(op, w.iter().rev().copied(), false, b, x, &mut t);
    }

    /// With Galerkin coarse operators (exact here: integer weights) the textbook W-cycle
    /// (restrict once, the coarse level cycles twice from its last iterate) is the same
    /// operator as restricting the updated fine residual before each coarse correction.
    #[test]
    fn textbook_w_cycle_equals_restricting_the_updated_residual() {
        let s = laplacian(24);
        let mg = Multigrid::new(s.clone(), &MultigridParams::default());
        assert!(mg.depth() >= 3 && mg.params.cycle_index == 2);
        let n = s.len();
        let b: Vec<f64> = (0..n).map(|i| ((i * 7919) % 13) as f64 - 6.0).collect();
        let (mut z, mut z_ref) = (vec![0.0; n], vec![0.0; n]);
        mg.precondition(&b, &mut z);
        two_correction_cycle(&mg, 0, &b, &mut z_ref);
        let (diff, norm) = difference_and_norm(&z, &z_ref);
        assert!(norm > 0.0 && diff < 1e-12 * norm, "{diff} vs {norm}");
    }

    /// Dirichlet Laplacian (wall at half spacing on x ends), periodic y, z.
    fn laplacian(n: usize) -> Stencil {
        let mut s = Stencil::identity([n, n, n], [false, true, true]);
        for k in 0..n {
            for j in 0..n {
                for i in 0..n {
                    let c = s.index(i, j, k);
                    s.active[c] = true;
                    s.diag[c] = 6.0 + if i == 0 || i == n - 1 { 1.0 } else { 0.0 };
                    for a in 0..3 {
                        if s.neighbour([i, j, k], a, true).is_some() {
                            s.w[a][c] = 1.0;
                        }
                    }
                }
            }
        }
        s
    }

    /// The fused residual + restriction equals the residual followed by the restriction bit
    /// for bit, and a cycle with shared, reused work buffers (left dirty by a hierarchy of
    /// another size) equals one with fresh buffers bit for bit.
    #[test]
    fn fused_residual_restriction_and_reused_scratch_are_bit_identical() {
        let s = laplacian(12);
        let c = coarsen(&s);
        let n = s.len();
        let x: Vec<f64> = (0..n).map(|i| ((i * 31) % 17) as f64 * 0.1 - 0.7).collect();
        let b: Vec<f64> = (0..n).map(|i| ((i * 7) % 5) as f64 - 2.0).collect();
        let mut r = vec![0.0; n];
        s.residual(&x, &b, &mut r);
        let (mut rc1, mut rc2) = (vec![0.0; c.len()], vec![1.0; c.len()]);
        restrict(&s, &c, &r, &mut rc1);
        residual_restrict(&s, &c, &x, &b, &mut rc2);
        assert_eq!(rc1, rc2);
        for sweeps in [1, 2, 3] {
            let params = MultigridParams {
                smoothing_sweeps: sweeps,
                ..Default::default()
            };
            let mg = Multigrid::new(s.clone(), &params);
            let other = Multigrid::new(laplacian(20), &params);
            let mut scratch = CycleScratch::default();
            let mut junk = vec![0.0; other.fine().len()];
            let rhs: Vec<f64> = (0..junk.len()).map(|i| (i % 9) as f64).collect();
            other.precondition_with(&rhs, &mut junk, &mut scratch);
            let (mut z1, mut z2) = (vec![0.0; n], vec![5.0; n]);
            mg.precondition(&b, &mut z1);
            mg.precondition_with(&b, &mut z2, &mut scratch);
            assert_eq!(z1, z2, "sweeps {sweeps}");
        }
    }

    /// The fine level gains one sweep per level beyond `fine_sweeps_grow_above_depth`, the
    /// cycle stays symmetric, and the extra sweep changes it (the knob is live).
    #[test]
    fn fine_sweeps_grow_with_the_depth_and_the_cycle_stays_symmetric() {
        let s = laplacian(24);
        let base = MultigridParams {
            coarsest_nodes: 8,
            ..Default::default()
        };
        let plain = Multigrid::new(s.clone(), &base);
        let depth = plain.depth();
        assert!(depth >= 4, "a real hierarchy: {depth} levels");
        assert_eq!(plain.fine_sweeps(), base.smoothing_sweeps);
        let grown = Multigrid::new(
            s.clone(),
            &MultigridParams {
                fine_sweeps_grow_above_depth: depth - 2,
                ..base.clone()
            },
        );
        assert_eq!(grown.fine_sweeps(), base.smoothing_sweeps + 2);
        let above = Multigrid::new(
            s.clone(),
            &MultigridParams {
                fine_sweeps_grow_above_depth: depth,
                ..base.clone()
            },
        );
        assert_eq!(above.fine_sweeps(), base.smoothing_sweeps);
        let (u, mu) = assert_symmetric_definite(&grown);
        let mut pu = vec![0.0; u.len()];
        plain.precondition(&u, &mut pu);
        assert_ne!(mu, pu);
    }

    /// Checks vᵀ M u = uᵀ M v and uᵀ M u > 0 for the cycle M of `mg` on two fixed vectors;
    /// returns u and M u.
    fn assert_symmetric_definite(mg: &Multigrid) -> (Vec<f64>, Vec<f64>) {
        let n = mg.fine().len();
        let u: Vec<f64> = (0..n).map(|i| ((i * 37) % 23) as f64 - 11.0).collect();
        let v: Vec<f64> = (0..n).map(|i| ((i * 11) % 7) as f64 * 0.5 - 1.0).collect();
        let (mut mu, mut mv) = (vec![0.0; n], vec![0.0; n]);
        mg.precondition(&u, &mut mu);
        mg.precondition(&v, &mut mv);
        let dot = crate::flow::linalg::dot;
        let (vmu, umv) = (dot(&v, &mu), dot(&u, &mv));
        assert!(
            (vmu - umv).abs() <= 1e-10 * vmu.abs().max(1.0),
            "{vmu} vs {umv}"
        );
        assert!(dot(&u, &mu) > 0.0);
        (u, mu)
    }

    /// Chebyshev weights: one sweep on [2f, 2] is Jacobi with ω = 1/(1 + f) (f = 0.25 gives
    /// the default 0.8 exactly); three are the reciprocals of the Chebyshev nodes, whose
    /// polynomial Π(1 − ω_k λ) stays within its equi-oscillation bound 1/T₃((1+f)/(1−f)) on
    /// [2f, 2] and below 1 on (0, 2f). The cycle with them is symmetric and definite, and
    /// preconditions CG on the Laplacian at least as well as the Jacobi cycle.
    #[test]
    fn chebyshev_weights_bound_the_smoothing_polynomial_and_keep_the_cycle_symmetric() {
        let one = MultigridParams {
            chebyshev_fraction: 0.25,
            ..Default::default()
        };
        assert_eq!(sweep_weights(&one, 1), vec![0.8]);
        assert_eq!(sweep_weights(&MultigridParams::default(), 3), vec![0.8; 3]);
        let f = 0.2;
        let cheb = MultigridParams {
            chebyshev_fraction: f,
            coarsest_nodes: 8,
            ..Default::default()
        };
        let w = sweep_weights(&cheb, 3);
        let p = |l: f64| w.iter().map(|o| 1.0 - o * l).product::<f64>();
        let x = (1.0 + f) / (1.0 - f);
        let bound = 1.0 / (4.0 * x * x * x - 3.0 * x);
        for i in 0..=1000 {
            let l = 2.0 * f + (2.0 - 2.0 * f) * i as f64 / 1000.0;
            assert!(p(l).abs() <= bound * (1.0 + 1e-9), "p({l}) = {}", p(l));
            let below = 2.0 * f * (i + 1) as f64 / 1001.0;
            assert!(
                p(below) > 0.0 && p(below) < 1.0,
                "p({below}) = {}",
                p(below)
            );
        }
        assert!(w.windows(2).all(|p| p[0] < p[1]), "smallest ω first: {w:?}");

        let s = laplacian(24);
        let mg = Multigrid::new(s.clone(), &cheb);
        assert_symmetric_definite(&mg);
        let n = s.len();
        let b: Vec<f64> = (0..n).map(|i| ((i * 7919) % 13) as f64 - 6.0).collect();
        let jacobi = MultigridParams {
            coarsest_nodes: 8,
            ..Default::default()
        };
        let with_jacobi = cg_to_1e8(&s, &Multigrid::new(s.clone(), &jacobi), &b);
        let with_chebyshev = cg_to_1e8(&s, &mg, &b);
        assert!(with_chebyshev.stopped, "{with_chebyshev:?}");
        assert!(
            with_chebyshev.iterations <= with_jacobi.iterations,
            "Chebyshev {} vs Jacobi {} CG iterations",
            with_chebyshev.iterations,
            with_jacobi.iterations
        );
    }

    /// A cycle on compact vectors (scattered into and gathered from the cycle's own work
    /// vectors) equals scatter, full-grid cycle, gather bit for bit, in both precisions and
    /// with repeated cycles (the general path).
    #[test]
    fn compact_vectors_give_the_full_grid_cycle_bit_for_bit() {
        let mut s = laplacian(12);
        // Deactivate a slab of nodes, as the closed faces of a packing are.
        for c in 0..s.len() {
            if (c / 12) % 12 == 5 {
                s.active[c] = false;
                s.diag[c] = 1.0;
                for w in s.w.iter_mut() {
                    w[c] = 0.0;
                }
            }
            for a in 0..3 {
                if let Some(q) = s.neighbour([c % 12, (c / 12) % 12, c / 144], a, true) {
                    if !s.active[s.index(q[0], q[1], q[2])] {
                        s.w[a][c] = 0.0;
                    }
                }
            }
        }
        let packed = Packed::new(s.shape, |c| s.active[c]);
        let r: Vec<f64> = (0..packed.len())
            .map(|m| ((m * 13) % 11) as f64 * 0.3 - 1.4)
            .collect();
        let mut r_full = vec![0.0; s.len()];
        packed.scatter(&r, &mut r_full);
        for (f32_work, cycles) in [(true, 1), (false, 1), (true, 2)] {
            let params = MultigridParams {
                f32_work,
                cycles,
                coarsest_nodes: 8,
                ..Default::default()
            };
            let mg = Multigrid::new(s.clone(), &params);
            let mut scratch = CycleScratch::default();
            let mut z_full = vec![0.0; s.len()];
            mg.precondition_with(&r_full, &mut z_full, &mut scratch);
            let mut expect = vec![0.0; packed.len()];
            packed.gather(&z_full, &mut expect);
            let mut z = vec![9.0; packed.len()];
            mg.precondition_between(
                CycleInput::Packed(&packed, &r),
                CycleOutput::Packed(&packed, &mut z),
                &mut scratch,
            );
            assert_eq!(z, expect, "f32 {f32_work}, cycles {cycles}");
            let mut z2 = vec![9.0; s.len()];
            mg.precondition_between(
                CycleInput::Packed(&packed, &r),
                CycleOutput::Full(&mut z2),
                &mut scratch,
            );
            assert_eq!(z2, z_full, "f32 {f32_work}, cycles {cycles}");
        }
    }

    /// An `f32` cycle is the `f64` cycle up to `f32` rounding (relative 1e-6 here), and as
    /// a CG preconditioner it needs the same number of iterations to 1e-8.
    #[test]
    fn f32_cycle_matches_the_f64_cycle_to_single_precision() {
        let s = laplacian(24);
        let n = s.len();
        let b: Vec<f64> = (0..n).map(|i| ((i * 7919) % 13) as f64 - 6.0).collect();
        let p64 = MultigridParams::default();
        let p32 = MultigridParams {
            f32_work: true,
            ..Default::default()
        };
        let (m64, m32) = (
            Multigrid::new(s.clone(), &p64),
            Multigrid::new(s.clone(), &p32),
        );
        let (mut z64, mut z32) = (vec![0.0; n], vec![0.0; n]);
        m64.precondition(&b, &mut z64);
        m32.precondition(&b, &mut z32);
        let (diff, norm) = difference_and_norm(&z32, &z64);
        assert!(diff > 0.0 && diff < 1e-6 * norm, "{diff} vs {norm}");
        let iterations = |mg: &Multigrid| {
            let info = cg_to_1e8(&s, mg, &b);
            assert!(info.stopped, "{info:?}");
            info.iterations
        };
        assert_eq!(iterations(&m64), iterations(&m32));
    }

    #[test]
    fn mg_preconditioned_cg_converges_fast_and_coarse_operator_is_galerkin() {
        let s = laplacian(24);
        let c = coarsen(&s);
        // Galerkin check: <P 1_I, A P 1_J> equals the coarse entry for a few pairs.
        let n = s.len();
        let nc = c.len();
        for (ci, cj) in [(0usize, 0usize), (0, 1), (5, 5), (0, 12), (0, 144)] {
            let mut ei = vec![0.0; nc];
            ei[ci] = 1.0;
            let mut ej = vec![0.0; nc];
            ej[cj] = 1.0;
            let mut pi = vec![0.0; n];
            let mut pj = vec![0.0; n];
            prolong_add(&s, &c, 1.0, &ei, &mut pi);
            prolong_add(&s, &c, 1.0, &ej, &mut pj);
            let mut apj = vec![0.0; n];
            s.apply(&pj, &mut apj);
            let fine: f64 = pi.iter().zip(&apj).map(|(a, b)| a * b).sum();
            let mut acj = vec![0.0; nc];
            c.apply(&ej, &mut acj);
            assert!(
                (fine - acj[ci]).abs() < 1e-9,
                "({ci},{cj}) {fine} vs {}",
                acj[ci]
            );
        }
        let mg = Multigrid::new(s.clone(), &MultigridParams::default());
        assert!(mg.depth() >= 3);
        let b: Vec<f64> = (0..n).map(|i| ((i * 7919) % 13) as f64 - 6.0).collect();
        let info = cg_to_1e8(&s, &mg, &b);
        assert!(info.stopped && info.iterations < 40, "{info:?}");
    }
}
