//! The one scalar bound used by all generic code.
//!
//! Every generic item in the crate is bounded by [`Real`] alone. It builds on
//! [`num_traits::Float`] (so `x.sqrt()` and friends resolve unambiguously) and
//! adds what `nalgebra` needs to do arithmetic on `Vector2<T>` and `Matrix2<T>`.
//! `f64` is the tested default; `f32` is tested as well (the paper's case with
//! every boundary condition, `tests/single_vessel/single_precision.rs`): iteration
//! tolerances and difference steps scale with the scalar's epsilon
//! ([`Real::resolvable`], [`Real::difference_step`]).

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

    /// Relative step of the central differences used for derivatives that
    /// are not written out analytically: the cube root of the machine
    /// epsilon (6.1e-6 for f64, 4.9e-3 for f32), which balances the
    /// truncation error (h^2) against rounding (eps/h).
    #[inline]
    fn difference_step() -> Self {
        Self::epsilon().cbrt()
    }

    /// A relative tolerance that the scalar can resolve: `tol`, or 1000
    /// machine epsilons if that is larger (1e-10 stays 1e-10 in f64 and
    /// becomes 1.2e-4 in f32).
    #[inline]
    fn resolvable(tol: f64) -> Self {
        Self::of(tol).max(Self::epsilon() * Self::of(1000.0))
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
