//! Runtime CPU dispatch for the flow kernels: [`with_avx2`].
//!
//! The crate is built for the baseline x86-64 target (SSE2), so a portable binary runs
//! anywhere; the stencil kernels then vectorise 4 `f32` lanes wide. The multigrid sweeps are
//! compute-bound at that width (a fine Jacobi sweep of a 256³ image took 16.8 ms per sweep
//! with SSE2 and 13.8 ms with AVX2 on 2 threads, `jacobi_pair::tests::bench_pair`), so the hot
//! plane kernels run inside [`with_avx2`], which compiles its closure a second time with AVX2
//! enabled and picks that copy when the CPU has it.
//!
//! The results do not depend on the choice, bit for bit: Rust never contracts a multiply and
//! an add into an FMA nor reorders floating-point operations, so a wider vector computes the
//! same IEEE operations lane by lane (`with_and_without_avx2_give_the_same_bits` checks a
//! sweep both ways).

/// Run `f`, compiled with AVX2 enabled when this x86-64 CPU has it (otherwise as it is).
/// `f` and what it calls must inline into it for the wider code to apply: the kernels it
/// wraps mark their row helpers `#[inline(always)]`.
#[inline(always)]
pub fn with_avx2<R>(f: impl FnOnce() -> R) -> R {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            #[target_feature(enable = "avx2")]
            fn wide<R>(f: impl FnOnce() -> R) -> R {
                f()
            }
            // SAFETY: the CPU supports AVX2 (checked just above), the only requirement of
            // calling a function compiled with it.
            return unsafe { wide(f) };
        }
    }
    f()
}

#[cfg(test)]
mod tests {
    use crate::flow::jacobi_pair::tests::{masked, random_operator};
    use crate::flow::operators::RowScratch;

    #[test]
    fn with_and_without_avx2_give_the_same_bits() {
        let shape = [37, 20, 9];
        let s = random_operator(shape, [true, false, true], false);
        let n = s.len();
        let (x, b): (Vec<f32>, Vec<f32>) = (masked(&s, 4), masked(&s, 5));
        // Baseline: the plane kernel called here directly (compiled for the baseline target);
        // wide: `Stencil::jacobi`, which runs it inside `with_avx2`.
        let (mut plain, mut wide) = (vec![0.0f32; n], vec![0.0f32; n]);
        let plane = shape[0] * shape[1];
        let mut rs = RowScratch::new(shape[0]);
        for k in 0..shape[2] {
            let out = &mut plain[k * plane..(k + 1) * plane];
            s.jacobi_plane(0.8, s.planes_of(&x, k), k, &b, out, &mut rs);
        }
        s.jacobi(0.8, &x, &b, &mut wide);
        let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&plain), bits(&wide));
    }
}
