//! [`Real`]: the floating-point type of a work vector, `f64` or `f32`.
//!
//! The stencil kernels ([`super::operators`]) and the multigrid cycle ([`super::multigrid`])
//! are written once for both. The Krylov solvers (MINRES, CG) always work in `f64`; a
//! multigrid cycle may run on `f32` vectors ([`super::MultigridParams::f32_work`]), which
//! halves the memory traffic of the dominant part of a Stokes iteration. The operators'
//! weights and diagonals are `f32` either way, converted with [`Real::from_f32`] (exact).

use std::fmt::Debug;
use std::ops::{Add, AddAssign, Div, Mul, Sub};

/// `f32` or `f64` arithmetic for the kernels.
pub trait Real:
    Copy
    + Send
    + Sync
    + Debug
    + PartialEq
    + Default
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + AddAssign
    + 'static
{
    const ZERO: Self;
    /// Exact widening (f64) or the identity (f32).
    fn from_f32(v: f32) -> Self;
    /// Rounding to nearest (f32) or the identity (f64).
    fn from_f64(v: f64) -> Self;
    fn to_f64(self) -> f64;
}

impl Real for f64 {
    const ZERO: Self = 0.0;
    #[inline(always)]
    fn from_f32(v: f32) -> Self {
        v as f64
    }
    #[inline(always)]
    fn from_f64(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self
    }
}

impl Real for f32 {
    const ZERO: Self = 0.0;
    #[inline(always)]
    fn from_f32(v: f32) -> Self {
        v
    }
    #[inline(always)]
    fn from_f64(v: f64) -> Self {
        v as f32
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self as f64
    }
}
