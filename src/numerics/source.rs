//! Discretisation of the source term inside the DG operator.
//!
//! The operator hands the quadrature data of the whole mesh (or of any
//! batch of points) to a [`SourceDiscretization`], which returns the flux
//! and source values there. The default, [`Pointwise`], evaluates the
//! balance law's S(u, ∂z u) at each point; alternatives (well-balanced
//! treatments, stenosis-loss terms, manufactured-solution forcing) replace
//! or wrap it without touching the models.
//!
//! The data come as flat slices over all quadrature points, element after
//! element (`[e * n_q + q]`), so that the per-point physics runs as one long
//! loop the compiler can vectorise.

use crate::Real;
use crate::numerics::law::{BalanceLaw, State};
use nalgebra::Matrix2;

/// Quadrature data of a batch of points (the DG operator passes all of its
/// quadrature points at once, ordered `[e * points_per_element + q]`).
#[derive(Debug, Clone, Copy)]
pub struct QuadratureData<'a, T, P> {
    /// Stage time.
    pub t: T,
    /// Quadrature points per element (point i lies in element
    /// `i / points_per_element`).
    pub points_per_element: usize,
    /// Quadrature-point coordinates.
    pub z: &'a [T],
    /// Discrete solution at the quadrature points.
    pub states: &'a [State<T>],
    /// Its z-derivative (zero if the law does not use gradients).
    pub gradients: &'a [State<T>],
    /// Law coefficients at the quadrature points.
    pub points: &'a [P],
}

/// How the source integral ∫ S φ_j dz is evaluated.
pub trait SourceDiscretization<T: Real, L: BalanceLaw<T>> {
    /// Writes the source at each quadrature point into `out`.
    fn sources(&self, law: &L, data: &QuadratureData<'_, T, L::Point>, out: &mut [State<T>]);

    /// Writes the physical flux and the source at each quadrature point. The
    /// default evaluates the flux and calls [`SourceDiscretization::sources`].
    fn terms(
        &self,
        law: &L,
        data: &QuadratureData<'_, T, L::Point>,
        fluxes: &mut [State<T>],
        sources: &mut [State<T>],
    ) {
        for ((f, u), p) in fluxes.iter_mut().zip(data.states).zip(data.points) {
            *f = law.flux(u, p);
        }
        self.sources(law, data, sources);
    }

    /// (∂S/∂u, ∂S/∂(∂z u)) of the discrete source at one quadrature point
    /// (time t, position z), for the steady Newton solver; `None` (the
    /// default) if the discretisation provides no Jacobian, in which case
    /// the Newton solver reports that instead of converging slowly.
    fn source_jacobian(
        &self,
        _law: &L,
        _t: T,
        _z: T,
        _u: &State<T>,
        _du: &State<T>,
        _p: &L::Point,
    ) -> Option<(Matrix2<T>, Matrix2<T>)> {
        None
    }
}

/// S(u, ∂z u) evaluated at each quadrature point (the paper's choice).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Pointwise;

impl<T: Real, L: BalanceLaw<T>> SourceDiscretization<T, L> for Pointwise {
    #[inline]
    fn sources(&self, law: &L, d: &QuadratureData<'_, T, L::Point>, out: &mut [State<T>]) {
        for (((o, u), du), p) in out.iter_mut().zip(d.states).zip(d.gradients).zip(d.points) {
            *o = law.source(u, du, p);
        }
    }

    #[inline(always)]
    fn terms(
        &self,
        law: &L,
        d: &QuadratureData<'_, T, L::Point>,
        fluxes: &mut [State<T>],
        sources: &mut [State<T>],
    ) {
        law.flux_and_source_batch(d.states, d.gradients, d.points, fluxes, sources);
    }

    fn source_jacobian(
        &self,
        law: &L,
        _t: T,
        _z: T,
        u: &State<T>,
        du: &State<T>,
        p: &L::Point,
    ) -> Option<(Matrix2<T>, Matrix2<T>)> {
        Some(law.source_jacobian(u, du, p))
    }
}

/// Another discretisation plus an explicit forcing f(z, t), e.g. for the
/// method of manufactured solutions.
///
/// ```
/// use bloodflow1d::numerics::source::{Forced, Pointwise};
/// use bloodflow1d::State;
/// let forced = Forced::new(Pointwise, |z: f64, t: f64| State::new(0.0, z * t));
/// # let _ = forced;
/// ```
#[derive(Debug, Clone, Copy)]
pub struct Forced<S, F> {
    inner: S,
    forcing: F,
}

impl<S, F> Forced<S, F> {
    /// `inner` plus the forcing `f(z, t)`.
    pub fn new(inner: S, forcing: F) -> Self {
        Self { inner, forcing }
    }
}

impl<T: Real, L: BalanceLaw<T>, S: SourceDiscretization<T, L>, F: Fn(T, T) -> State<T>>
    SourceDiscretization<T, L> for Forced<S, F>
{
    fn sources(&self, law: &L, d: &QuadratureData<'_, T, L::Point>, out: &mut [State<T>]) {
        self.inner.sources(law, d, out);
        for (o, &z) in out.iter_mut().zip(d.z) {
            *o += (self.forcing)(z, d.t);
        }
    }

    fn terms(
        &self,
        law: &L,
        d: &QuadratureData<'_, T, L::Point>,
        fluxes: &mut [State<T>],
        sources: &mut [State<T>],
    ) {
        self.inner.terms(law, d, fluxes, sources);
        for (o, &z) in sources.iter_mut().zip(d.z) {
            *o += (self.forcing)(z, d.t);
        }
    }

    /// The inner discretisation's Jacobian (the forcing does not depend on u).
    fn source_jacobian(
        &self,
        law: &L,
        t: T,
        z: T,
        u: &State<T>,
        du: &State<T>,
        p: &L::Point,
    ) -> Option<(Matrix2<T>, Matrix2<T>)> {
        self.inner.source_jacobian(law, t, z, u, du, p)
    }
}
