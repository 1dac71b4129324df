//! Deterministic parallel vector kernels and the two Krylov methods.
//!
//! - [`dot`], [`axpy`], [`norm`]: rayon-parallel, bit-identical for any thread count —
//!   reductions are summed over fixed-size chunks, and the chunk sums in chunk order.
//! - [`pcg`]: preconditioned conjugate gradients (SPD systems: diffusion).
//! - [`minres`]: preconditioned MINRES (Paige & Saunders) for the symmetric indefinite
//!   Stokes saddle-point system.
//!
//! Both take the operator and preconditioner as closures, and a `monitor` closure that sees
//! the iterate every iteration and may stop the iteration (the stop criteria combine the
//! residual with a change of the physical estimate, see the solvers).

use rayon::prelude::*;

/// Fixed reduction chunk; the partial sums do not depend on how rayon splits the work.
const CHUNK: usize = 4096;

/// Σ aᵢ bᵢ, deterministic.
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    let parts: Vec<f64> = a
        .par_chunks(CHUNK)
        .zip(b.par_chunks(CHUNK))
        .map(|(x, y)| x.iter().zip(y).map(|(p, q)| p * q).sum::<f64>())
        .collect();
    parts.iter().sum()
}

/// Σ aᵢ, deterministic (same chunking as [`dot`]).
pub fn sum(a: &[f64]) -> f64 {
    let parts: Vec<f64> = a.par_chunks(CHUNK).map(|x| x.iter().sum::<f64>()).collect();
    parts.iter().sum()
}

/// Euclidean norm, deterministic.
pub fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

/// y ← y + α x.
pub fn axpy(alpha: f64, x: &[f64], y: &mut [f64]) {
    y.par_iter_mut()
        .zip(x.par_iter())
        .for_each(|(yi, xi)| *yi += alpha * xi);
}

/// y ← y + α x, then Σ vᵢ yᵢ of the updated y: one pass instead of [`axpy`] and [`dot`],
/// the same values bit for bit (each chunk is updated, then summed as [`dot`] sums it).
pub fn axpy_then_dot(alpha: f64, x: &[f64], y: &mut [f64], v: &[f64]) -> f64 {
    let parts: Vec<f64> = y
        .par_chunks_mut(CHUNK)
        .zip(x.par_chunks(CHUNK))
        .zip(v.par_chunks(CHUNK))
        .map(|((yc, xc), vc)| {
            for (yi, xi) in yc.iter_mut().zip(xc) {
                *yi += alpha * xi;
            }
            vc.iter().zip(yc.iter()).map(|(p, q)| p * q).sum::<f64>()
        })
        .collect();
    parts.iter().sum()
}

/// What a monitor tells the iteration.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Control {
    Continue,
    Stop,
}

/// Outcome of a Krylov solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KrylovInfo {
    pub iterations: usize,
    /// The monitor stopped the iteration (its criterion was met).
    pub stopped: bool,
    /// Last residual estimate relative to the right-hand side.
    pub relative_residual: f64,
}

/// Preconditioned CG for A x = b from x = 0. `monitor(iter, x, rel_residual)` decides when to stop.
pub fn pcg<A, M, F>(
    apply: A,
    precond: M,
    b: &[f64],
    x: &mut [f64],
    max_iterations: usize,
    mut monitor: F,
) -> KrylovInfo
where
    A: Fn(&[f64], &mut [f64]),
    M: Fn(&[f64], &mut [f64]),
    F: FnMut(usize, &[f64], f64) -> Control,
{
    let n = b.len();
    x.iter_mut().for_each(|v| *v = 0.0);
    let bnorm = norm(b);
    if bnorm == 0.0 {
        return KrylovInfo {
            iterations: 0,
            stopped: true,
            relative_residual: 0.0,
        };
    }
    let mut r = b.to_vec();
    let mut z = vec![0.0; n];
    let mut q = vec![0.0; n];
    precond(&r, &mut z);
    let mut p = z.clone();
    let mut rz = dot(&r, &z);
    let mut rel = 1.0;
    for it in 1..=max_iterations {
        apply(&p, &mut q);
        let pq = dot(&p, &q);
        if pq <= 0.0 || !pq.is_finite() {
            return KrylovInfo {
                iterations: it - 1,
                stopped: false,
                relative_residual: rel,
            };
        }
        let alpha = rz / pq;
        axpy(alpha, &p, x);
        axpy(-alpha, &q, &mut r);
        rel = norm(&r) / bnorm;
        if monitor(it, x, rel) == Control::Stop {
            return KrylovInfo {
                iterations: it,
                stopped: true,
                relative_residual: rel,
            };
        }
        precond(&r, &mut z);
        let rz_new = dot(&r, &z);
        let beta = rz_new / rz;
        rz = rz_new;
        p.par_iter_mut()
            .zip(z.par_iter())
            .for_each(|(pi, zi)| *pi = zi + beta * *pi);
    }
    KrylovInfo {
        iterations: max_iterations,
        stopped: false,
        relative_residual: rel,
    }
}

/// Preconditioned MINRES for a symmetric (possibly indefinite, possibly singular but
/// consistent) K x = b from x = 0; the preconditioner must be symmetric positive definite.
/// The residual passed to `monitor` is the preconditioned-norm estimate ‖r‖_{M⁻¹}/‖b‖_{M⁻¹}.
///
/// Memory: `b` is taken by value and becomes the first Lanczos vector, and the two search
/// directions are updated in place, so the solve holds six work vectors besides `x`
/// (Paige & Saunders' formulation keeps eight plus `b`).
pub fn minres<A, M, F>(
    apply: A,
    precond: M,
    b: Vec<f64>,
    x: &mut [f64],
    max_iterations: usize,
    mut monitor: F,
) -> KrylovInfo
where
    A: Fn(&[f64], &mut [f64]),
    M: Fn(&[f64], &mut [f64]),
    F: FnMut(usize, &[f64], f64) -> Control,
{
    let n = b.len();
    x.iter_mut().for_each(|v| *v = 0.0);
    let mut r1 = b;
    let mut y = vec![0.0; n];
    precond(&r1, &mut y);
    let beta1 = dot(&r1, &y);
    if beta1 <= 0.0 || !beta1.is_finite() {
        return KrylovInfo {
            iterations: 0,
            stopped: beta1 == 0.0,
            relative_residual: 0.0,
        };
    }
    let beta1 = beta1.sqrt();
    let mut r2 = r1.clone();
    let mut v = vec![0.0; n];
    // (w1, w2) = (w_{k−2}, w_{k−1}); w_k overwrites w1 in place, then the two swap.
    let mut w1 = vec![0.0; n];
    let mut w2 = vec![0.0; n];
    let (mut beta, mut oldb) = (beta1, 0.0);
    let (mut dbar, mut epsln, mut phibar) = (0.0, 0.0, beta1);
    let (mut cs, mut sn) = (-1.0f64, 0.0f64);
    let mut rel = 1.0;
    for it in 1..=max_iterations {
        let s = 1.0 / beta;
        v.par_iter_mut()
            .zip(y.par_iter())
            .for_each(|(vi, yi)| *vi = s * yi);
        apply(&v, &mut y);
        let alfa = if it >= 2 {
            axpy_then_dot(-beta / oldb, &r1, &mut y, &v)
        } else {
            dot(&v, &y)
        };
        axpy(-alfa / beta, &r2, &mut y);
        // (r1, r2) ← (r2, y); y takes the old r1's storage and is overwritten next.
        std::mem::swap(&mut r1, &mut r2);
        std::mem::swap(&mut r2, &mut y);
        precond(&r2, &mut y);
        oldb = beta;
        let b2 = dot(&r2, &y);
        if b2 < 0.0 || !b2.is_finite() {
            return KrylovInfo {
                iterations: it - 1,
                stopped: false,
                relative_residual: rel,
            };
        }
        beta = b2.sqrt();
        let oldeps = epsln;
        let delta = cs * dbar + sn * alfa;
        let gbar = sn * dbar - cs * alfa;
        epsln = sn * beta;
        dbar = -cs * beta;
        let gamma = gbar.hypot(beta).max(f64::EPSILON);
        cs = gbar / gamma;
        sn = beta / gamma;
        let phi = cs * phibar;
        phibar *= sn;
        let denom = 1.0 / gamma;
        // w_k = (v − oldeps·w_{k−2} − delta·w_{k−1})/γ, written over w_{k−2}, and
        // x += φ w_k in the same pass.
        w1.par_iter_mut()
            .zip(v.par_iter().zip(w2.par_iter()))
            .zip(x.par_iter_mut())
            .for_each(|((a, (vi, b)), xi)| {
                let w = (vi - oldeps * *a - delta * b) * denom;
                *a = w;
                *xi += phi * w;
            });
        std::mem::swap(&mut w1, &mut w2);
        rel = phibar / beta1;
        if monitor(it, x, rel) == Control::Stop {
            return KrylovInfo {
                iterations: it,
                stopped: true,
                relative_residual: rel,
            };
        }
        if beta == 0.0 {
            return KrylovInfo {
                iterations: it,
                stopped: true,
                relative_residual: rel,
            };
        }
    }
    KrylovInfo {
        iterations: max_iterations,
        stopped: false,
        relative_residual: rel,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lap1d(x: &[f64], y: &mut [f64], shift: f64) {
        let n = x.len();
        for i in 0..n {
            let l = if i > 0 { x[i - 1] } else { 0.0 };
            let r = if i + 1 < n { x[i + 1] } else { 0.0 };
            y[i] = (2.0 + shift) * x[i] - l - r;
        }
    }

    #[test]
    fn cg_and_minres_solve_a_1d_laplacian() {
        let n = 50;
        let b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.3).sin()).collect();
        let id = |r: &[f64], z: &mut [f64]| z.copy_from_slice(r);
        for indefinite in [false, true] {
            let shift = if indefinite { -0.5 } else { 0.0 };
            let a = |x: &[f64], y: &mut [f64]| lap1d(x, y, shift);
            let mut x = vec![0.0; n];
            let info = if indefinite {
                minres(a, id, b.clone(), &mut x, 500, |_, _, r| {
                    if r < 1e-10 {
                        Control::Stop
                    } else {
                        Control::Continue
                    }
                })
            } else {
                pcg(a, id, &b, &mut x, 500, |_, _, r| {
                    if r < 1e-10 {
                        Control::Stop
                    } else {
                        Control::Continue
                    }
                })
            };
            assert!(info.stopped, "{info:?}");
            let mut ax = vec![0.0; n];
            lap1d(&x, &mut ax, shift);
            let err: f64 = ax
                .iter()
                .zip(&b)
                .map(|(p, q)| (p - q).abs())
                .fold(0.0, f64::max);
            assert!(err < 1e-8, "indefinite={indefinite} err={err}");
        }
    }

    #[test]
    fn the_fused_update_and_dot_equal_axpy_then_dot_bit_for_bit() {
        // Longer than two reduction chunks, with a partial last one.
        let n = 2 * CHUNK + 123;
        let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
        let v: Vec<f64> = (0..n).map(|i| (i as f64 * 0.11).cos()).collect();
        let y0: Vec<f64> = (0..n).map(|i| 1.0 / (1.0 + i as f64)).collect();
        let mut y1 = y0.clone();
        axpy(-0.73, &x, &mut y1);
        let d1 = dot(&v, &y1);
        let mut y2 = y0;
        let d2 = axpy_then_dot(-0.73, &x, &mut y2, &v);
        assert_eq!(y1, y2);
        assert_eq!(d1.to_bits(), d2.to_bits());
    }
}
