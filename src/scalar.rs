//! The one scalar bound used by all generic code.
//!
//! Every generic item in the crate is bounded by [`Real`] alone. It builds on
//! [`num_traits::Float`] (so `x.sqrt()` and friends resolve unambiguously) and
//! adds what `nalgebra` needs to do arithmetic on `Vector2<T>` and `Matrix2<T>`.
//! `f64` is the tested default; `f32` is implemented as well.

use core::fmt::{Debug, Display, LowerExp};

/// Real scalar type of the solver (`f64` or `f32`).
///
/// Conversions from `f64` literals go through [`Real::of`], which is
/// infallible for the implemented types, so library code never unwraps a
/// numeric cast.
pub trait Real:
    num_traits::Float
    + num_traits::FloatConst
    + num_traits::NumAssign
    + nalgebra::Scalar
    + Copy
    + Default
    + Send
    + Sync
    + Debug
    + Display
    + LowerExp
    + 'static
{
    /// Converts an `f64` constant to this type (rounding for `f32`).
    fn of(x: f64) -> Self;
    /// Converts to `f64` (exact for `f64`, widening for `f32`).
    fn as_f64(self) -> f64;
    /// Converts a count to this type.
    fn of_usize(n: usize) -> Self {
        Self::of(n as f64)
    }
}

impl Real for f64 {
    #[inline(always)]
    fn of(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn as_f64(self) -> f64 {
        self
    }
}

impl Real for f32 {
    #[inline(always)]
    fn of(x: f64) -> Self {
        x as f32
    }
    #[inline(always)]
    fn as_f64(self) -> f64 {
        f64::from(self)
    }
}
