//! Discretisation of the source term inside the DG operator.
//!
//! The operator hands each element's quadrature data to a
//! [`SourceDiscretization`], which returns the source values at the
//! quadrature points. The default, [`Pointwise`], evaluates the balance
//! law's S(u, ∂z u) there; alternatives (well-balanced treatments,
//! stenosis-loss terms, manufactured-solution forcing) replace or wrap it
//! without touching the models.

use crate::Real;
use crate::law::{BalanceLaw, State};

/// Quadrature data of one element.
#[derive(Debug, Clone, Copy)]
pub struct ElementData<'a, T, P> {
    /// Stage time.
    pub t: T,
    /// Element index.
    pub element: usize,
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
    /// Writes the source at each quadrature point of the element into `out`.
    fn element_source(&self, law: &L, element: &ElementData<'_, T, L::Point>, out: &mut [State<T>]);

    /// Writes the physical flux and the source at each quadrature point. The
    /// default evaluates the flux and calls [`SourceDiscretization::element_source`].
    fn element_terms(
        &self,
        law: &L,
        element: &ElementData<'_, T, L::Point>,
        fluxes: &mut [State<T>],
        sources: &mut [State<T>],
    ) {
        for (q, f) in fluxes.iter_mut().enumerate() {
            *f = law.flux(&element.states[q], &element.points[q]);
        }
        self.element_source(law, element, sources);
    }
}

/// S(u, ∂z u) evaluated at each quadrature point (the paper's choice).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Pointwise;

impl<T: Real, L: BalanceLaw<T>> SourceDiscretization<T, L> for Pointwise {
    #[inline]
    fn element_source(&self, law: &L, e: &ElementData<'_, T, L::Point>, out: &mut [State<T>]) {
        for (q, o) in out.iter_mut().enumerate() {
            *o = law.source(&e.states[q], &e.gradients[q], &e.points[q]);
        }
    }

    #[inline]
    fn element_terms(
        &self,
        law: &L,
        e: &ElementData<'_, T, L::Point>,
        fluxes: &mut [State<T>],
        sources: &mut [State<T>],
    ) {
        for q in 0..sources.len() {
            (fluxes[q], sources[q]) =
                law.flux_and_source(&e.states[q], &e.gradients[q], &e.points[q]);
        }
    }
}

/// Another discretisation plus an explicit forcing f(z, t), e.g. for the
/// method of manufactured solutions.
///
/// ```
/// use bloodflow1d::source::{Forced, Pointwise};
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
    fn element_source(&self, law: &L, e: &ElementData<'_, T, L::Point>, out: &mut [State<T>]) {
        self.inner.element_source(law, e, out);
        for (q, o) in out.iter_mut().enumerate() {
            *o += (self.forcing)(e.z[q], e.t);
        }
    }

    fn element_terms(
        &self,
        law: &L,
        e: &ElementData<'_, T, L::Point>,
        fluxes: &mut [State<T>],
        sources: &mut [State<T>],
    ) {
        self.inner.element_terms(law, e, fluxes, sources);
        for (q, o) in sources.iter_mut().enumerate() {
            *o += (self.forcing)(e.z[q], e.t);
        }
    }
}
