//! The BFBt (least-squares commutator) approximation of the Stokes pressure Schur complement.
//!
//! The MAC saddle-point system `[A G; Gᵀ 0]` (see [`super::stokes`]) has the Schur complement
//! `S = Gᵀ A⁻¹ G`. In open space S is the identity (A and G commute there), which is why the
//! identity is a good pressure preconditioner for dilute arrays. In narrow, tortuous pores it
//! is not: for a pressure mode of wavelength λ along a pore of width w, `S ≈ (w²/12)(2π/λ)²`
//! (Poiseuille), so S behaves like a Darcy operator at low frequencies and like the identity
//! at high ones, and MINRES with the identity needs ~ the square root of that spread
//! (≈ 200 iterations on a 64³ random packing against 45 on an SC array).
//!
//! BFBt (Elman 1999; the least-squares commutator of Elman, Howle, Shadid, Shuttleworth &
//! Tuminaro 2006, without the diagonal scaling) approximates
//!
//! `S⁻¹ ≈ P⁻¹ (Gᵀ A G) P⁻¹`, with `P = Gᵀ G`
//!
//! from the commutator `A G ≈ G A_p`. It is exact in open periodic space and follows the
//! Darcy-like scaling in pores, because the wall terms of A enter through `Gᵀ A G`. P is the
//! cell-centred pressure Laplacian on the fluid cells with zero flux through closed faces (an
//! integer-weight [`Stencil`]); P⁻¹ is one cycle of the aggregation multigrid of
//! [`super::multigrid`] (a fixed symmetric operator), so the whole approximation `M (Gᵀ A G) M` is
//! symmetric positive semi-definite — for *any* symmetric M, definite or not
//! (`xᵀ M C M x = (Mx)ᵀ C (Mx) ≥ 0` for C = GᵀAG positive semi-definite). So the Poisson cycle may
//! use Braess' over-correction of its coarse corrections
//! ([`super::MultigridParams::coarse_scale`], 1.2 by default), which could make the cycle itself
//! indefinite, without ever making the MINRES preconditioner indefinite; the velocity cycles,
//! which enter the preconditioner directly, keep the plain correction.
//!
//! The null space of `Gᵀ A G` is the constant pressure per connected pore cluster, which is also
//! the null space of the saddle system; a small multiple of the identity
//! ([`BfbtParams::identity_shift`]) is added to make the preconditioner definite, as MINRES needs.
//!
//! The pure-Neumann P is singular (constants per cluster); its diagonal is shifted by
//! [`POISSON_SHIFT`] (2⁻¹⁶, exact in `f32` next to the integer weights, far below the smallest
//! non-zero eigenvalue ≈ ε(2π/N)² of P for N ≤ 512) so that the coarsest-level Cholesky exists.
//!
//! Cost per application: two multigrid cycles on the cell grid (each ≈ 1.4 velocity-component
//! cycles with the default three sweeps) plus one gradient, one velocity-operator product and
//! one divergence, done one velocity component at a time in reused buffers ([`BfbtWork`]; the
//! face vectors live in the cycle's own `f32` buffers between the two cycles) — about as much
//! work again as the velocity block, so a MINRES iteration costs
//! ≈ 2× the identity-preconditioned one and pays off when it saves more than half the
//! iterations (random packings: 195 → 65 at 64³; dilute SC arrays: 45 → 80, a loss).
//! All kernels are rayon-parallel over z-planes with a fixed order per output value:
//! bit-identical for any thread count.

use super::compact::Packed;
use super::multigrid::{CycleInput, CycleOutput, CycleScratch, Multigrid};
use super::operators::Stencil;
use super::params::BfbtParams;
use super::real::Real;
use super::simd::with_avx2;
use rayon::prelude::*;

/// Diagonal shift of the pure-Neumann pressure Laplacian (see the module doc).
pub const POISSON_SHIFT: f32 = 1.0 / 65536.0;

/// [`PressurePreconditioner::Auto`](super::params::PressurePreconditioner::Auto) picks BFBt when
/// the largest extent of the domain exceeds this many hydraulic radii.
pub const AUTO_DOMAIN_HYDRAULIC_RADII: f64 = 20.0;

/// Domain extent in hydraulic radii, `max(n) / r_h` with `r_h = fluid cells / fluid–solid
/// faces` (voxel units, staircase surface). It measures how far apart the Darcy-like
/// low-frequency and the identity-like high-frequency parts of the Schur complement are:
/// ≈ 3 and 10 for the Zick & Homsy SC arrays (c = 0.216 and π/6, any N), where the identity
/// is the cheaper pressure preconditioner, and ≈ 60 for random sphere packings of radius N/20,
/// where BFBt saves two thirds of the MINRES iterations (docs/performance.md).
pub fn domain_hydraulic_radii(n: [usize; 3], periodic: [bool; 3], fluid: &[bool]) -> f64 {
    let idx = |c: [usize; 3]| c[0] + n[0] * (c[1] + n[1] * c[2]);
    let (mut fluid_cells, mut walls) = (0usize, 0usize);
    for k in 0..n[2] {
        for j in 0..n[1] {
            for i in 0..n[0] {
                let c = [i, j, k];
                let f = fluid[idx(c)];
                fluid_cells += f as usize;
                for a in 0..3 {
                    let mut q = c;
                    if q[a] + 1 < n[a] {
                        q[a] += 1;
                    } else if periodic[a] && n[a] > 1 {
                        q[a] = 0;
                    } else {
                        continue;
                    }
                    walls += (f != fluid[idx(q)]) as usize;
                }
            }
        }
    }
    if walls == 0 {
        return 0.0;
    }
    let r_h = fluid_cells as f64 / walls as f64;
    *n.iter().max().unwrap_or(&1) as f64 / r_h
}

/// The MAC index geometry the pressure operators need.
#[derive(Debug, Clone, Copy)]
struct Mac {
    /// Cell-grid shape.
    n: [usize; 3],
    /// Face-grid shape of each velocity component (n, or n + 1 along an open axis).
    comp_shape: [[usize; 3]; 3],
}

impl Mac {
    fn cell(&self, c: [usize; 3]) -> usize {
        c[0] + self.n[0] * (c[1] + self.n[1] * c[2])
    }

    /// Cell below face `f` of component `a` (wrapping on a periodic axis), as in the stokes
    /// gradient; only called for open faces, which never sit at face 0 of an open axis.
    fn low_cell(&self, a: usize, f: [usize; 3]) -> usize {
        let mut q = f;
        if q[a] == 0 {
            q[a] = self.n[a] - 1;
        } else {
            q[a] -= 1;
        }
        self.cell(q)
    }

    /// Cell above face `f` of component `a`, `None` for the outlet face of an open axis.
    fn high_cell(&self, a: usize, f: [usize; 3]) -> Option<usize> {
        (f[a] < self.n[a]).then(|| self.cell(f))
    }

    /// Face of component `a` above cell `c` (wrapping on a periodic axis); the cell-by-cell
    /// reference of the divergence's row kernel.
    #[cfg(test)]
    fn high_face(&self, a: usize, c: [usize; 3]) -> usize {
        let cs = self.comp_shape[a];
        let mut h = c;
        h[a] += 1;
        if h[a] == cs[a] {
            h[a] = 0;
        }
        h[0] + cs[0] * (h[1] + cs[1] * h[2])
    }

    fn face_index(&self, a: usize, f: [usize; 3]) -> usize {
        let cs = self.comp_shape[a];
        f[0] + cs[0] * (f[1] + cs[1] * f[2])
    }
}

/// `d[i] = p(high cell) − p(low cell)` for every face i of row (j, k) of the face grid of
/// component `a` (shape `cs`, cell grid `n`): the low cell wraps across face 0 (face 0 of an
/// open axis is closed, so its value is never used), and beyond the outlet face of an open
/// axis p = 0, so d = 0 − p(low). Closed faces get a value too; callers mask them. Whole
/// rows at a time, so the loops vectorise: the pressure gradient of the Stokes operator
/// product (`stokes`) and of BFBt's middle product ([`gradient`]).
#[inline(always)]
pub(super) fn pressure_difference_row(
    n: [usize; 3],
    cs: [usize; 3],
    a: usize,
    [j, k]: [usize; 2],
    p: &[f64],
    d: &mut [f64],
) {
    let nx = n[0];
    let cell_row = |j: usize, k: usize| nx * (j + n[1] * k);
    if a == 0 {
        // Face i lies between cells i − 1 (wrapping) and i (none beyond the last cell of an
        // open axis, whose row has n + 1 faces).
        let pr = &p[cell_row(j, k)..][..nx];
        d[0] = pr[0] - pr[nx - 1];
        for i in 1..nx {
            d[i] = pr[i] - pr[i - 1];
        }
        if cs[0] > nx {
            d[nx] = 0.0 - pr[nx - 1];
        }
        return;
    }
    // Faces of row `pos` along y or z lie between cell rows pos − 1 (wrapping) and pos (none
    // for the outlet row of an open axis).
    let (pos, na) = if a == 1 { (j, n[1]) } else { (k, n[2]) };
    let row = |q: usize| {
        if a == 1 {
            cell_row(q, k)
        } else {
            cell_row(j, q)
        }
    };
    let lo = &p[row(if pos == 0 { na - 1 } else { pos - 1 })..][..nx];
    let d = &mut d[..nx];
    if pos < na {
        let hi = &p[row(pos)..][..nx];
        for i in 0..nx {
            d[i] = hi[i] - lo[i];
        }
    } else {
        for i in 0..nx {
            d[i] = 0.0 - lo[i];
        }
    }
}

/// `u = G_a p` on the open faces of component `a` (0 on closed faces); the outlet face of an
/// open axis sees p = 0 beyond it, like the stokes gradient. Row by row
/// ([`pressure_difference_row`]; the same values bit for bit as the face-by-face
/// definition, `tests::gradient_face_by_face`).
fn gradient<T: Real>(mac: &Mac, a: usize, active: &[bool], p: &[f64], u: &mut [T]) {
    let cs = mac.comp_shape[a];
    u.par_chunks_mut(cs[0] * cs[1])
        .enumerate()
        .for_each(|(k, plane)| {
            with_avx2(
                #[inline(always)]
                || {
                    let mut d = vec![0.0; cs[0]];
                    for j in 0..cs[1] {
                        pressure_difference_row(mac.n, cs, a, [j, k], p, &mut d);
                        let f0 = cs[0] * (j + cs[1] * k);
                        let act = &active[f0..f0 + cs[0]];
                        let out = &mut plane[cs[0] * j..cs[0] * (j + 1)];
                        for i in 0..cs[0] {
                            out[i] = if act[i] { T::from_f64(d[i]) } else { T::ZERO };
                        }
                    }
                },
            )
        });
}

/// `out += G_aᵀ u` per cell (= −∂u_a/∂x_a), the transpose of [`gradient`]; row by row like
/// it (the same values bit for bit as `tests::add_divergence_cell_by_cell`).
fn add_divergence<T: Real>(mac: &Mac, a: usize, u: &[T], out: &mut [f64]) {
    let n = mac.n;
    let cs = mac.comp_shape[a];
    let nx = n[0];
    let face_row = |j: usize, k: usize| cs[0] * (j + cs[1] * k);
    out.par_chunks_mut(n[0] * n[1])
        .enumerate()
        .for_each(|(k, plane)| {
            with_avx2(
                #[inline(always)]
                || {
                    for j in 0..n[1] {
                        let o = &mut plane[nx * j..nx * (j + 1)];
                        if a == 0 {
                            // Cell i: low face i, high face i + 1 (face 0 again on a periodic axis).
                            let ur = &u[face_row(j, k)..][..cs[0]];
                            for i in 0..nx - 1 {
                                o[i] += (ur[i] - ur[i + 1]).to_f64();
                            }
                            let last = if cs[0] == nx { ur[0] } else { ur[nx] };
                            o[nx - 1] += (ur[nx - 1] - last).to_f64();
                            continue;
                        }
                        let (pos, ca) = if a == 1 { (j, cs[1]) } else { (k, cs[2]) };
                        let up = if pos + 1 == ca { 0 } else { pos + 1 };
                        let hi = if a == 1 {
                            face_row(up, k)
                        } else {
                            face_row(j, up)
                        };
                        let (lo, hi) = (&u[face_row(j, k)..][..nx], &u[hi..][..nx]);
                        for i in 0..nx {
                            o[i] += (lo[i] - hi[i]).to_f64();
                        }
                    }
                },
            )
        });
}

/// `u ← D⁻¹ u` with D the diagonal of the velocity operator (scaled BFBt).
fn scale_by_inverse_diagonal<T: Real>(op: &Stencil, u: &mut [T]) {
    u.par_iter_mut()
        .zip(op.diag.par_iter())
        .for_each(|(v, d)| *v = *v / T::from_f32(*d));
}

/// The pressure Laplacian `P = Gᵀ G` on the cells (see the module doc), built face by face
/// from the open faces so that it is exactly the product of the two operators above.
fn pressure_laplacian(
    mac: &Mac,
    periodic: [bool; 3],
    velocity: [&Stencil; 3],
    scaled: bool,
) -> Stencil {
    let mut p = Stencil::identity(mac.n, periodic);
    let mut diag = vec![0.0f64; p.len()];
    for (a, op) in velocity.iter().enumerate() {
        let cs = mac.comp_shape[a];
        for k in 0..cs[2] {
            for j in 0..cs[1] {
                for i in 0..cs[0] {
                    let f = [i, j, k];
                    let fi = mac.face_index(a, f);
                    if !op.active[fi] {
                        continue;
                    }
                    // Face weight 1 (GᵀG) or 1/A_ff rounded to f32 (GᵀD⁻¹G); the diagonal is
                    // the f64 sum of the rounded weights, so rows still sum to the shift.
                    let wv = if scaled { 1.0 / op.diag[fi] } else { 1.0 };
                    let lo = mac.low_cell(a, f);
                    match mac.high_cell(a, f) {
                        Some(hi) if hi == lo => {} // an axis one cell long: G p = 0 here
                        Some(hi) => {
                            diag[lo] += wv as f64;
                            diag[hi] += wv as f64;
                            // The face above `lo` along a: stored as lo's +a coupling.
                            p.w[a][lo] += wv;
                        }
                        None => diag[lo] += wv as f64, // outlet face: p = 0 beyond it
                    }
                }
            }
        }
    }
    for (c, d) in diag.iter().enumerate() {
        if *d > 0.0 {
            p.active[c] = true;
            p.diag[c] = (d + POISSON_SHIFT as f64) as f32;
        }
    }
    p
}

/// The BFBt pressure preconditioner of one Stokes system.
#[derive(Debug, Clone)]
pub struct Bfbt {
    mac: Mac,
    poisson: Multigrid,
    identity_shift: f64,
    scaled: bool,
    /// The middle product Gᵀ A G on `f32` face vectors ([`super::MultigridParams::f32_work`] of
    /// the Poisson cycle).
    f32_work: bool,
    /// Cells with at least one open face (the rest get the identity).
    active: Vec<bool>,
}

impl Bfbt {
    /// Build it from the cell-grid shape, its periodicity and the three fine velocity
    /// operators of the saddle system (their `active` masks are the open faces).
    pub fn new(
        n: [usize; 3],
        periodic: [bool; 3],
        velocity: [&Stencil; 3],
        params: &BfbtParams,
    ) -> Self {
        let comp_shape = [velocity[0].shape, velocity[1].shape, velocity[2].shape];
        let mac = Mac { n, comp_shape };
        let mut p = pressure_laplacian(&mac, periodic, velocity, params.scaled);
        // GᵀG couples every two fluid cells that share a face with weight 1 (an open face is
        // one between two fluid cells), so its couplings need not be stored: 12 bytes less
        // per cell on the fine level and the same products bit for bit on inputs that are
        // zero on inactive cells (which the applications below ensure). Kept when any weight
        // differs (the scaled variant's 1/A_ff, an axis one cell long).
        p.use_unit_weights();
        let active = p.active.clone();
        Bfbt {
            mac,
            poisson: Multigrid::new(p, &params.multigrid),
            identity_shift: params.identity_shift,
            scaled: params.scaled,
            f32_work: params.multigrid.f32_work,
            active,
        }
    }

    /// z += Σ_a G_aᵀ A_a G_a q with face vectors of type `T` (the gradient rounded to `T`),
    /// in the face buffers `u`, `au` (resized here; their contents do not matter).
    fn add_gt_a_g<T: Real>(
        &self,
        velocity: [&Stencil; 3],
        q: &[f64],
        z: &mut [f64],
        u: &mut Vec<T>,
        au: &mut Vec<T>,
    ) {
        for (a, op) in velocity.iter().enumerate() {
            u.resize(op.len(), T::ZERO);
            au.resize(op.len(), T::ZERO);
            gradient(&self.mac, a, &op.active, q, u);
            if self.scaled {
                scale_by_inverse_diagonal(op, u);
            }
            op.apply(u, au);
            if self.scaled {
                scale_by_inverse_diagonal(op, au);
            }
            add_divergence(&self.mac, a, au, z);
        }
    }

    /// z = Σ_a G_aᵀ A_a G_a q (z overwritten), on face vectors of the configured precision
    /// borrowed from the cycle's buffers (no multigrid cycle runs meanwhile).
    fn gt_a_g(&self, velocity: [&Stencil; 3], q: &[f64], z: &mut [f64], cycle: &mut CycleScratch) {
        // z is the only cell-sized output: one component at a time.
        z.par_iter_mut().for_each(|v| *v = 0.0);
        if self.f32_work {
            let (u, au) = cycle.f32_pair();
            self.add_gt_a_g(velocity, q, z, u, au);
        } else {
            let (u, au) = cycle.f64_pair();
            self.add_gt_a_g(velocity, q, z, u, au);
        }
    }

    /// Multigrid levels of the pressure Laplacian.
    pub fn depth(&self) -> usize {
        self.poisson.depth()
    }

    /// `z = (M (Gᵀ A G) M + α I) r` on cells with open faces, `z = r` elsewhere, for full-grid
    /// vectors; `velocity` are the fine velocity operators A_a (the same ones [`Bfbt::new`]
    /// saw). [`Bfbt::apply_packed`] with every cell kept and fresh work buffers.
    pub fn apply(&self, velocity: [&Stencil; 3], r: &[f64], z: &mut [f64]) {
        let cells = r.len();
        let every_cell = Packed::new(self.mac.n, |_| true);
        let (mut q, mut middle) = (vec![0.0; cells], vec![0.0; cells]);
        let work = BfbtWork {
            q: &mut q,
            middle: &mut middle,
            cycle: &mut CycleScratch::default(),
        };
        self.apply_packed(velocity, &every_cell, r, z, work);
    }

    /// The BFBt application on compact vectors `r`, `z` of the cells kept by `packed` (the
    /// fluid cells in the Stokes solve; `r` is zero on the others), with every temporary in
    /// `work`: `r` is scattered straight into the first Poisson cycle and `z` assembled while
    /// it is gathered, so nothing is allocated.
    pub fn apply_packed(
        &self,
        velocity: [&Stencil; 3],
        packed: &Packed,
        r: &[f64],
        z: &mut [f64],
        work: BfbtWork<'_>,
    ) {
        let BfbtWork { q, middle, cycle } = work;
        let cells = self.active.len();
        let (q, middle) = (&mut q[..cells], &mut middle[..cells]);
        // With unit couplings derived from the mask, an inactive neighbour's value enters an
        // active cell's sum, so the cycle's input must be zero on inactive cells: masked here
        // (kept cells without an open face: solid ones in a full-grid application, fluid
        // ones with all faces closed, e.g. covered sub-voxel faces; the scatter zeroes the
        // rest), in z until the result overwrites it.
        // (The middle product is zero on every inactive cell: it has no open face.)
        z.copy_from_slice(r);
        packed.map_into(z, |c, v| if self.active[c] { v } else { 0.0 });
        self.poisson.precondition_between(
            CycleInput::Packed(packed, z),
            CycleOutput::Full(q),
            cycle,
        );
        self.gt_a_g(velocity, q, middle, cycle);
        self.poisson.precondition_with(middle, q, cycle);
        let alpha = self.identity_shift;
        z.copy_from_slice(r);
        let q: &[f64] = q;
        packed.map_into(z, |c, rc| {
            if self.active[c] {
                q[c] + alpha * rc
            } else {
                rc
            }
        });
    }
}

/// The work buffers of [`Bfbt::apply_packed`]: two cell-sized full-grid vectors (at least as
/// long as the cell grid; their contents do not matter) and the multigrid cycle's buffers,
/// which between the two Poisson cycles also hold the face vectors of the middle product.
pub struct BfbtWork<'a> {
    pub q: &'a mut [f64],
    pub middle: &'a mut [f64],
    pub cycle: &'a mut CycleScratch,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The face-by-face definition of [`gradient`] (the reference its row kernel must equal).
    fn gradient_face_by_face<T: Real>(
        mac: &Mac,
        a: usize,
        active: &[bool],
        p: &[f64],
        u: &mut [T],
    ) {
        let cs = mac.comp_shape[a];
        u.par_chunks_mut(cs[0] * cs[1])
            .enumerate()
            .for_each(|(k, plane)| {
                for j in 0..cs[1] {
                    for i in 0..cs[0] {
                        let f = [i, j, k];
                        let out = &mut plane[i + cs[0] * j];
                        if !active[mac.face_index(a, f)] {
                            *out = T::ZERO;
                            continue;
                        }
                        let hi = mac.high_cell(a, f).map_or(0.0, |c| p[c]);
                        *out = T::from_f64(hi - p[mac.low_cell(a, f)]);
                    }
                }
            });
    }

    /// The cell-by-cell definition of [`add_divergence`] (the reference its row kernel must equal).
    fn add_divergence_cell_by_cell<T: Real>(mac: &Mac, a: usize, u: &[T], out: &mut [f64]) {
        let n = mac.n;
        out.par_chunks_mut(n[0] * n[1])
            .enumerate()
            .for_each(|(k, plane)| {
                for j in 0..n[1] {
                    for i in 0..n[0] {
                        let c = [i, j, k];
                        let lo = mac.face_index(a, c);
                        let hi = mac.high_face(a, c);
                        plane[i + n[0] * j] += (u[lo] - u[hi]).to_f64();
                    }
                }
            });
    }

    /// A reproducible stream of numbers uniform in [−0.5, 0.5) (64-bit LCG, top 53 bits).
    fn uniform_in_half(mut seed: u64) -> impl FnMut() -> f64 {
        move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        }
    }

    /// The row kernels of the middle product give the face-by-face and cell-by-cell
    /// definitions bit for bit, on periodic and open axes, in both precisions, with closed
    /// faces anywhere and axes one cell long.
    #[test]
    fn row_gradient_and_divergence_equal_their_definitions_bit_for_bit() {
        fn check<T: Real>(n: [usize; 3], periodic: [bool; 3], seed: u64) {
            let mut comp_shape = [n; 3];
            for a in 0..3 {
                if !periodic[a] {
                    comp_shape[a][a] += 1;
                }
            }
            let mac = Mac { n, comp_shape };
            let mut rnd = uniform_in_half(seed);
            let cells: usize = n.iter().product();
            let p: Vec<f64> = (0..cells).map(|_| rnd()).collect();
            for (a, cs) in comp_shape.iter().enumerate() {
                let faces: usize = cs.iter().product();
                let active: Vec<bool> = (0..faces).map(|_| rnd() < 0.3).collect();
                let u: Vec<T> = (0..faces).map(|_| T::from_f64(rnd())).collect();
                let (mut g_row, mut g_ref) = (vec![T::ZERO; faces], vec![T::ZERO; faces]);
                gradient(&mac, a, &active, &p, &mut g_row);
                gradient_face_by_face(&mac, a, &active, &p, &mut g_ref);
                let start: Vec<f64> = (0..cells).map(|_| rnd()).collect();
                let (mut d_row, mut d_ref) = (start.clone(), start);
                add_divergence(&mac, a, &u, &mut d_row);
                add_divergence_cell_by_cell(&mac, a, &u, &mut d_ref);
                for (x, y) in g_row.iter().zip(&g_ref) {
                    assert_eq!(
                        x.to_f64().to_bits(),
                        y.to_f64().to_bits(),
                        "gradient {n:?} {a}"
                    );
                }
                for (x, y) in d_row.iter().zip(&d_ref) {
                    assert_eq!(x.to_bits(), y.to_bits(), "divergence {n:?} {a}");
                }
            }
        }
        for (n, periodic) in [
            ([5, 4, 3], [true; 3]),
            ([5, 4, 3], [true, true, false]),
            ([4, 3, 5], [false, true, false]),
            ([1, 3, 4], [true, false, true]),
            ([6, 1, 2], [false, true, true]),
        ] {
            check::<f64>(n, periodic, 11);
            check::<f32>(n, periodic, 12);
        }
    }

    /// Fully open periodic box: G p and Gᵀ u are adjoint, P = Gᵀ G, and BFBt is the identity
    /// on mean-free pressures (the MAC Schur complement of open periodic space is I).
    #[test]
    fn gradient_divergence_are_adjoint_and_bfbt_is_exact_in_open_space() {
        let n = [8, 6, 4];
        let periodic = [true; 3];
        let cells: usize = n.iter().product();
        let mut ops = Vec::new();
        for _ in 0..3 {
            let mut s = Stencil::identity(n, periodic);
            for k in 0..n[2] {
                for j in 0..n[1] {
                    for i in 0..n[0] {
                        let c = s.index(i, j, k);
                        s.active[c] = true;
                        s.diag[c] = 6.0;
                        for a in 0..3 {
                            s.w[a][c] = 1.0;
                        }
                    }
                }
            }
            ops.push(s);
        }
        let vel = [&ops[0], &ops[1], &ops[2]];
        let mac = Mac {
            n,
            comp_shape: [n; 3],
        };
        let mut rnd = uniform_in_half(7);
        let p: Vec<f64> = (0..cells).map(|_| rnd()).collect();
        let u: Vec<f64> = (0..cells).map(|_| rnd()).collect();
        for (a, op) in ops.iter().enumerate() {
            let mut gp = vec![0.0; cells];
            gradient(&mac, a, &op.active, &p, &mut gp);
            let mut gtu = vec![0.0; cells];
            add_divergence(&mac, a, &u, &mut gtu);
            let l: f64 = gp.iter().zip(&u).map(|(x, y)| x * y).sum();
            let r: f64 = gtu.iter().zip(&p).map(|(x, y)| x * y).sum();
            assert!((l - r).abs() < 1e-12, "axis {a}: {l} vs {r}");
        }
        // P p equals Gᵀ G p.
        let lap = pressure_laplacian(&mac, periodic, vel, false);
        let mut pp = vec![0.0; cells];
        lap.apply(&p, &mut pp);
        let mut gtg = vec![0.0; cells];
        for (a, op) in ops.iter().enumerate() {
            let mut gp = vec![0.0; cells];
            gradient(&mac, a, &op.active, &p, &mut gp);
            add_divergence(&mac, a, &gp, &mut gtg);
        }
        for c in 0..cells {
            let expect = gtg[c] + POISSON_SHIFT as f64 * p[c];
            assert!((pp[c] - expect).abs() < 1e-12, "cell {c}");
        }
        // BFBt with exact-ish Poisson solves (many cycles) ≈ identity on a mean-free vector.
        let params = BfbtParams {
            identity_shift: 0.0,
            scaled: false,
            multigrid: crate::flow::MultigridParams {
                cycles: 60,
                ..Default::default()
            },
        };
        let b = Bfbt::new(n, periodic, vel, &params);
        let mean = p.iter().sum::<f64>() / cells as f64;
        let r: Vec<f64> = p.iter().map(|v| v - mean).collect();
        let mut z = vec![0.0; cells];
        b.apply(vel, &r, &mut z);
        let zmean = z.iter().sum::<f64>() / cells as f64;
        let err = r
            .iter()
            .zip(&z)
            .map(|(x, y)| (x - (y - zmean)).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e-3, "max |BFBt r − r| = {err}");
    }

    /// The BFBt block is `M C M + αI` with one symmetric Poisson cycle M on both sides, so it
    /// stays symmetric positive definite with any over-correction of that cycle (the default
    /// 1.2 and a strong 1.9): rᵀ z > 0 and xᵀ(B y) = yᵀ(B x) on random vectors.
    /// Whether cell (i, j, k) is fluid.
    type CellIsFluid = fn(usize, usize, usize) -> bool;

    /// An open periodic 8³ box with a solid slab across x (cells x = 3, z < 6), so P has
    /// walls: the fluid-cell predicate and the three velocity operators.
    fn slab_box() -> ([usize; 3], CellIsFluid, Vec<Stencil>) {
        let n = [8, 8, 8];
        let periodic = [true; 3];
        let fluid: CellIsFluid = |i, _j, k| !(i == 3 && k < 6);
        let mut ops = Vec::new();
        for a in 0..3 {
            let mut s = Stencil::identity(n, periodic);
            // Face between cell (i, j, k) and its +a neighbour (every axis is periodic).
            for k in 0..n[2] {
                for j in 0..n[1] {
                    for i in 0..n[0] {
                        let q = s.neighbour([i, j, k], a, true).expect("periodic");
                        if fluid(i, j, k) && fluid(q[0], q[1], q[2]) {
                            let c = s.index(i, j, k);
                            s.active[c] = true;
                            s.diag[c] = 6.0;
                        }
                    }
                }
            }
            // Unit couplings between open faces: diag 6 ≥ Σ w, strictly below it at the
            // slab, so A is positive definite (a MAC operator with no-slip walls is too).
            for k in 0..n[2] {
                for j in 0..n[1] {
                    for i in 0..n[0] {
                        let c = s.index(i, j, k);
                        for b in 0..3 {
                            let q = s.neighbour([i, j, k], b, true).expect("periodic");
                            if s.active[c] && s.active[s.index(q[0], q[1], q[2])] {
                                s.couple(b, c, 1.0);
                            }
                        }
                    }
                }
            }
            ops.push(s);
        }
        (n, fluid, ops)
    }

    #[test]
    fn bfbt_stays_symmetric_positive_definite_with_over_correction() {
        let (n, _, ops) = slab_box();
        let periodic = [true; 3];
        let vel = [&ops[0], &ops[1], &ops[2]];
        let cells: usize = n.iter().product();
        let mut rnd = uniform_in_half(11);
        let dot = crate::flow::linalg::dot;
        for scale in [1.2, 1.9] {
            let params = BfbtParams {
                multigrid: crate::flow::MultigridParams {
                    smoothing_sweeps: 3,
                    coarse_scale: scale,
                    coarsest_nodes: 8,
                    ..Default::default()
                },
                ..Default::default()
            };
            let b = Bfbt::new(n, periodic, vel, &params);
            assert!(b.depth() >= 3, "a real hierarchy");
            for _ in 0..8 {
                let x: Vec<f64> = (0..cells).map(|_| rnd()).collect();
                let y: Vec<f64> = (0..cells).map(|_| rnd()).collect();
                let (mut bx, mut by) = (vec![0.0; cells], vec![0.0; cells]);
                b.apply(vel, &x, &mut bx);
                b.apply(vel, &y, &mut by);
                let (xbx, xby, ybx) = (dot(&x, &bx), dot(&x, &by), dot(&y, &bx));
                assert!(xbx > 0.0, "scale {scale}: xᵀBx = {xbx}");
                assert!(
                    (xby - ybx).abs() <= 1e-10 * xbx.abs().max(1.0),
                    "scale {scale}: {xby} vs {ybx}"
                );
            }
        }
    }

    #[test]
    fn the_compact_application_equals_the_full_grid_one_bit_for_bit() {
        let (n, fluid, ops) = slab_box();
        let vel = [&ops[0], &ops[1], &ops[2]];
        let cells: usize = n.iter().product();
        let packed = Packed::new(n, |c| fluid(c % n[0], (c / n[0]) % n[1], c / (n[0] * n[1])));
        let mut rnd = uniform_in_half(5);
        // Both precisions: the f32 path scatters straight into the cycle, the f64 one does not.
        for f32_work in [true, false] {
            let params = BfbtParams {
                multigrid: crate::flow::MultigridParams {
                    smoothing_sweeps: 3,
                    coarsest_nodes: 8,
                    f32_work,
                    ..Default::default()
                },
                ..Default::default()
            };
            let b = Bfbt::new(n, [true; 3], vel, &params);
            let r: Vec<f64> = (0..packed.len()).map(|_| rnd()).collect();
            let mut r_full = vec![0.0; cells];
            packed.scatter(&r, &mut r_full);
            let mut z_full = vec![0.0; cells];
            b.apply(vel, &r_full, &mut z_full);
            let mut expect = vec![0.0; packed.len()];
            packed.gather(&z_full, &mut expect);
            let (mut q, mut middle) = (vec![1.0; cells], vec![2.0; cells]);
            let mut cycle = CycleScratch::default();
            let mut z = vec![0.0; packed.len()];
            for _ in 0..2 {
                // Twice: reused buffers give the same result.
                let work = BfbtWork {
                    q: &mut q,
                    middle: &mut middle,
                    cycle: &mut cycle,
                };
                b.apply_packed(vel, &packed, &r, &mut z, work);
                assert!(
                    z.iter()
                        .zip(&expect)
                        .all(|(a, e)| a.to_bits() == e.to_bits()),
                    "f32_work {f32_work}"
                );
            }
        }
    }

    /// Velocity operators in the MAC layout of [`Mac`] (face f of component a between cells
    /// f − e_a and f, periodic), open where both cells are fluid and neither is `closed`
    /// (a fluid cell whose faces are all closed), with unit couplings.
    fn mac_operators(n: [usize; 3], fluid: &[bool], closed: usize) -> Vec<Stencil> {
        let mut ops = Vec::new();
        for a in 0..3 {
            let mut s = Stencil::identity(n, [true; 3]);
            for c in 0..s.len() {
                let f = [c % n[0], (c / n[0]) % n[1], c / (n[0] * n[1])];
                let low = s.neighbour(f, a, false).expect("periodic");
                let low = s.index(low[0], low[1], low[2]);
                if fluid[c] && fluid[low] && c != closed && low != closed {
                    s.active[c] = true;
                    s.diag[c] = 6.0;
                }
            }
            for c in 0..s.len() {
                let f = [c % n[0], (c / n[0]) % n[1], c / (n[0] * n[1])];
                for b in 0..3 {
                    let q = s.neighbour(f, b, true).expect("periodic");
                    if s.active[c] && s.active[s.index(q[0], q[1], q[2])] {
                        s.couple(b, c, 1.0);
                    }
                }
            }
            ops.push(s);
        }
        ops
    }

    #[test]
    fn unit_poisson_couplings_give_the_stored_ones_bit_for_bit_with_inactive_fluid_cells() {
        // A solid slab x = 3..=5, z < 6, enclosing one fluid cell (4, 2, 2) that has no open
        // face: a fluid cell inactive in P, where r is not zero.
        let n = [8, 8, 8];
        let cells: usize = n.iter().product();
        let idx = |i: usize, j: usize, k: usize| i + 8 * (j + 8 * k);
        let mut fluid = vec![true; cells];
        for k in 0..6 {
            for j in 0..8 {
                for i in 3..6 {
                    fluid[idx(i, j, k)] = false;
                }
            }
        }
        fluid[idx(4, 2, 2)] = true;
        // A fluid cell in the open region with all its faces closed: inactive in P, next to
        // active cells.
        let closed = idx(1, 5, 7);
        let ops = mac_operators(n, &fluid, closed);
        let vel = [&ops[0], &ops[1], &ops[2]];
        let params = BfbtParams {
            multigrid: crate::flow::MultigridParams {
                smoothing_sweeps: 3,
                coarsest_nodes: 8,
                f32_work: true,
                ..Default::default()
            },
            ..Default::default()
        };
        let unit = Bfbt::new(n, [true; 3], vel, &params);
        assert!(unit.poisson.fine().unit_weights, "GᵀG has unit couplings");
        assert!(!unit.active[idx(4, 2, 2)] && !unit.active[closed] && unit.active[idx(0, 0, 0)]);
        let mut stored = unit.clone();
        let mac = Mac {
            n,
            comp_shape: [n, n, n],
        };
        stored.poisson = Multigrid::new(
            pressure_laplacian(&mac, [true; 3], vel, false),
            &params.multigrid,
        );
        assert!(!stored.poisson.fine().unit_weights);
        let bits_equal =
            |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits());
        let mut rnd = uniform_in_half(3);
        // A full-grid r with values on the solid cells too.
        let r_all: Vec<f64> = (0..cells).map(|_| rnd()).collect();
        let (mut z_unit, mut z_stored) = (vec![0.0; cells], vec![0.0; cells]);
        unit.apply(vel, &r_all, &mut z_unit);
        stored.apply(vel, &r_all, &mut z_stored);
        assert!(bits_equal(&z_unit, &z_stored));
        assert_eq!(z_unit[idx(4, 2, 2)], r_all[idx(4, 2, 2)]);
        // A compact r over the fluid cells (the isolated one included, non-zero).
        let packed = Packed::new(n, |c| fluid[c]);
        let mut r = vec![0.0; packed.len()];
        packed.gather(&r_all, &mut r);
        let mut r_full = vec![0.0; cells];
        packed.scatter(&r, &mut r_full);
        assert_ne!(r_full[idx(4, 2, 2)], 0.0);
        assert_ne!(r_full[closed], 0.0);
        stored.apply(vel, &r_full, &mut z_stored);
        let (mut q, mut middle) = (vec![0.0; cells], vec![0.0; cells]);
        let mut cycle = CycleScratch::default();
        let mut z = vec![0.0; packed.len()];
        let work = BfbtWork {
            q: &mut q,
            middle: &mut middle,
            cycle: &mut cycle,
        };
        unit.apply_packed(vel, &packed, &r, &mut z, work);
        let mut expect = vec![0.0; packed.len()];
        packed.gather(&z_stored, &mut expect);
        assert!(bits_equal(&z, &expect));
    }
}
