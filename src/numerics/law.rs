//! The interface between physics and numerics: a 1D balance law with two
//! unknowns,
//!
//!   ∂t u + ∂z F(u, z) = S(u, ∂z u, z),   u = (u0, u1).
//!
//! The DG operator, numerical fluxes and time steppers see a model only
//! through this trait; they know nothing about blood.

use crate::Real;
use nalgebra::{Matrix2, Vector2};

/// The two conserved variables at one point.
pub type State<T> = Vector2<T>;

/// The central-difference step for component `c` of the state `u`:
/// [`Real::difference_step`] (ε^(1/3)) relative to |u_c|, but at least
/// relative to |u_0|, so that a vanishing second component is perturbed on
/// the scale of the first. Every difference quotient in a state uses it.
#[inline]
pub fn difference_step<T: Real>(u: &State<T>, c: usize) -> T {
    T::difference_step() * u[c].abs().max(T::difference_step() * u[0].abs())
}

/// The jump term N(ū) (u+ - u-)/2 of a gradient-dependent source at a
/// node with the states u- (left of it) and u+ (right of it), ū their mean
/// (the central path of the non-conservative product; see
/// [`BalanceLaw::source_gradient_matrix`]).
#[inline]
pub(crate) fn jump_term<T: Real, L: BalanceLaw<T> + ?Sized>(
    law: &L,
    minus: &State<T>,
    plus: &State<T>,
    p: &L::Point,
) -> State<T> {
    let half = T::of(0.5);
    law.source_gradient_matrix(&((minus + plus) * half), p) * (plus - minus) * half
}

/// A 1D system of two balance laws with z-dependent coefficients.
pub trait BalanceLaw<T: Real> {
    /// Coefficients at one location (precomputed once per quadrature point).
    type Point: Copy + core::fmt::Debug + Send + Sync;

    /// Precomputes the coefficients at z (at a breakpoint, the limit from
    /// the right).
    fn point(&self, z: T) -> Self::Point;

    /// The positions in (0, L) where the coefficients jump, ascending
    /// (empty by default). The DG operator needs a mesh node at each and
    /// couples the two sides there through the law's family of steady
    /// states ([`crate::numerics::breakpoint`]).
    fn breakpoints(&self) -> Vec<T> {
        Vec::new()
    }

    /// The coefficients as z is approached from the left (the same as
    /// [`BalanceLaw::point`] except at a breakpoint).
    fn point_from_left(&self, z: T) -> Self::Point {
        self.point(z)
    }

    /// Length of the domain, [0, L].
    fn length(&self) -> T;

    /// Physical flux F(u).
    fn flux(&self, u: &State<T>, p: &Self::Point) -> State<T>;

    /// Flux Jacobian ∂F/∂u.
    fn flux_jacobian(&self, u: &State<T>, p: &Self::Point) -> Matrix2<T>;

    /// Source S(u, ∂z u). `du` is the local z-derivative of the discrete
    /// solution; laws whose source does not depend on it return `false` from
    /// [`BalanceLaw::source_uses_gradient`] and may ignore it.
    fn source(&self, u: &State<T>, du: &State<T>, p: &Self::Point) -> State<T>;

    /// Whether [`BalanceLaw::source`] reads `du`.
    fn source_uses_gradient(&self) -> bool {
        false
    }

    /// N(u) = ∂S/∂(∂z u), the non-conservative part of a gradient-dependent
    /// source (S = S0(u) + N(u) ∂z u). The DG operator uses it to account for
    /// the jumps of the discrete solution at interfaces, without which such a
    /// source is only O(h^k) consistent. Zero by default.
    fn source_gradient_matrix(&self, _u: &State<T>, _p: &Self::Point) -> Matrix2<T> {
        Matrix2::zeros()
    }

    /// (∂S/∂u, ∂S/∂(∂z u)) for Newton's method. The default differentiates
    /// [`BalanceLaw::source`] by central differences in u and returns
    /// [`BalanceLaw::source_gradient_matrix`] for the gradient part; laws
    /// should override it with the analytic derivative.
    fn source_jacobian(
        &self,
        u: &State<T>,
        du: &State<T>,
        p: &Self::Point,
    ) -> (Matrix2<T>, Matrix2<T>) {
        let mut ju = Matrix2::zeros();
        for c in 0..2 {
            let h = difference_step(u, c);
            let mut up = *u;
            let mut dn = *u;
            up[c] += h;
            dn[c] -= h;
            let d = (self.source(&up, du, p) - self.source(&dn, du, p)) / (h + h);
            ju[(0, c)] = d[0];
            ju[(1, c)] = d[1];
        }
        (ju, self.source_gradient_matrix(u, p))
    }

    /// Eigenvalues of the flux Jacobian, ascending: [λ-, λ+].
    fn eigenvalues(&self, u: &State<T>, p: &Self::Point) -> [T; 2];

    /// Flux and source together (the DG volume loop needs both at every
    /// quadrature point); override to share work such as 1/A.
    #[inline]
    fn flux_and_source(
        &self,
        u: &State<T>,
        du: &State<T>,
        p: &Self::Point,
    ) -> (State<T>, State<T>) {
        (self.flux(u, p), self.source(u, du, p))
    }

    /// Flux and source at many points at once: `flux[i]` and `source[i]`
    /// for the state `u[i]`, gradient `du[i]` and coefficients `p[i]` (all
    /// slices of one length). The DG operator calls it once per right-hand
    /// side with every quadrature point of the mesh, so that the per-point
    /// arithmetic runs in one loop the compiler can vectorise. The default
    /// loops over [`BalanceLaw::flux_and_source`].
    #[inline(always)]
    fn flux_and_source_batch(
        &self,
        u: &[State<T>],
        du: &[State<T>],
        p: &[Self::Point],
        flux: &mut [State<T>],
        source: &mut [State<T>],
    ) {
        let at = |u: &State<T>, du: &State<T>, p: &Self::Point| self.flux_and_source(u, du, p);
        pointwise_batch_in(u, du, p, at, flux, source);
    }

    /// [`BalanceLaw::flux_and_source_batch`] on points held inside larger
    /// records: the point of `u[i]` is `point(&p[i])`. A law that wraps
    /// this one (a loss on a model) hands over its own points with the
    /// accessor to this law's part. The default copies the points out in
    /// chunks and calls [`BalanceLaw::flux_and_source_batch`], so that a
    /// law's own batch is used; a law whose batch is the point-by-point
    /// loop overrides it to read the points in place (the shipped models
    /// do), and a law that chooses its physics at run time to choose once
    /// per batch.
    #[inline(always)]
    fn flux_and_source_batch_in<Q>(
        &self,
        u: &[State<T>],
        du: &[State<T>],
        p: &[Q],
        point: impl Fn(&Q) -> &Self::Point,
        flux: &mut [State<T>],
        source: &mut [State<T>],
    ) where
        Self: Sized,
    {
        in_chunks(&p[..u.len()], point, |r, points| {
            let (f, s) = (&mut flux[r.clone()], &mut source[r.clone()]);
            self.flux_and_source_batch(&u[r.clone()], &du[r], points, f, s);
        });
    }

    /// The index of the first state of `u` that is not admissible at its
    /// point `p[i]`, if there is one. The default asks
    /// [`BalanceLaw::is_admissible`] point by point; a law may override it
    /// with a cheaper test of the whole batch that gives the same answer.
    #[inline(always)]
    fn first_inadmissible(&self, u: &[State<T>], p: &[Self::Point]) -> Option<usize> {
        u.iter().zip(p).position(|(u, p)| !self.is_admissible(u, p))
    }

    /// [`BalanceLaw::first_inadmissible`] on points held inside larger
    /// records (see [`BalanceLaw::flux_and_source_batch_in`]); by default
    /// [`BalanceLaw::first_inadmissible`] on chunks of copied points.
    #[inline(always)]
    fn first_inadmissible_in<Q>(
        &self,
        u: &[State<T>],
        p: &[Q],
        point: impl Fn(&Q) -> &Self::Point,
    ) -> Option<usize>
    where
        Self: Sized,
    {
        let mut first = None;
        in_chunks(&p[..u.len()], point, |r, points| {
            if first.is_none() {
                first = self
                    .first_inadmissible(&u[r.clone()], points)
                    .map(|i| r.start + i);
            }
        });
        first
    }

    /// Flux and eigenvalues together (numerical fluxes need both at every
    /// trace); override to share work.
    #[inline]
    fn flux_and_eigenvalues(&self, u: &State<T>, p: &Self::Point) -> (State<T>, [T; 2]) {
        (self.flux(u, p), self.eigenvalues(u, p))
    }

    /// Right eigenvectors (columns, ordered as [`BalanceLaw::eigenvalues`]).
    /// The default derives them from the Jacobian.
    fn right_eigenvectors(&self, u: &State<T>, p: &Self::Point) -> Matrix2<T> {
        let j = self.flux_jacobian(u, p);
        let l = self.eigenvalues(u, p);
        let col = |lam: T| {
            if j[(0, 1)].abs() >= j[(1, 0)].abs() {
                Vector2::new(j[(0, 1)], lam - j[(0, 0)])
            } else {
                Vector2::new(lam - j[(1, 1)], j[(1, 0)])
            }
        };
        Matrix2::from_columns(&[col(l[0]), col(l[1])])
    }

    /// Left eigenvectors (rows), the inverse of the right eigenvector matrix:
    /// the rows map an increment du to increments of the characteristic
    /// variables.
    fn left_eigenvectors(&self, u: &State<T>, p: &Self::Point) -> Matrix2<T> {
        let r = self.right_eigenvectors(u, p);
        let det = r[(0, 0)] * r[(1, 1)] - r[(0, 1)] * r[(1, 0)];
        Matrix2::new(r[(1, 1)], -r[(0, 1)], -r[(1, 0)], r[(0, 0)]) / det
    }

    /// A family of steady states u*(z; θ, q) of the law, which the
    /// well-balanced discretisation ([`crate::numerics::well_balanced`])
    /// preserves exactly: members whose second component is the constant
    /// `flow` q (the flux of the first component, constant along a steady
    /// state), one for each parameter θ. Returns the member at the point `p`
    /// and its derivative ∂u*/∂θ at fixed q there, or `None` where (θ, q) has
    /// no member. Members with q = 0 are the states at rest; laws that also
    /// have moving ones say so with [`BalanceLaw::has_moving_equilibria`].
    /// Laws without a family keep the default, `None`.
    fn equilibrium(&self, _theta: T, _flow: T, _p: &Self::Point) -> Option<(State<T>, State<T>)> {
        None
    }

    /// The parameter θ of the member of [`BalanceLaw::equilibrium`] that
    /// passes through the state `u` at `p` (the starting guess when an
    /// element's member is fitted), `None` by default.
    fn equilibrium_parameter(&self, _u: &State<T>, _p: &Self::Point) -> Option<T> {
        None
    }

    /// Whether [`BalanceLaw::equilibrium`] has members with a flow q ≠ 0
    /// (false by default).
    fn has_moving_equilibria(&self) -> bool {
        false
    }

    /// Flux and source of the part of the law whose steady states the
    /// members of [`BalanceLaw::equilibrium`] are (the whole law by default;
    /// a law whose family leaves out, say, a friction term returns the
    /// balance without it, so that the well-balanced scheme subtracts only
    /// what the members balance).
    #[inline]
    fn equilibrium_flux_and_source(
        &self,
        u: &State<T>,
        du: &State<T>,
        p: &Self::Point,
    ) -> (State<T>, State<T>) {
        self.flux_and_source(u, du, p)
    }

    /// [`BalanceLaw::equilibrium_flux_and_source`] at many points at once,
    /// as [`BalanceLaw::flux_and_source_batch`] does for the whole law (the
    /// well-balanced DG operator calls it once per right-hand side with
    /// every quadrature point). The default loops over the pointwise method.
    #[inline(always)]
    fn equilibrium_flux_and_source_batch(
        &self,
        u: &[State<T>],
        du: &[State<T>],
        p: &[Self::Point],
        flux: &mut [State<T>],
        source: &mut [State<T>],
    ) {
        let at = |u: &State<T>, du: &State<T>, p: &Self::Point| {
            self.equilibrium_flux_and_source(u, du, p)
        };
        pointwise_batch_in(u, du, p, at, flux, source);
    }

    /// [`BalanceLaw::equilibrium_flux_and_source_batch`] on points held
    /// inside larger records (see [`BalanceLaw::flux_and_source_batch_in`]);
    /// by default the law's batch on chunks of copied points.
    #[inline(always)]
    fn equilibrium_flux_and_source_batch_in<Q>(
        &self,
        u: &[State<T>],
        du: &[State<T>],
        p: &[Q],
        point: impl Fn(&Q) -> &Self::Point,
        flux: &mut [State<T>],
        source: &mut [State<T>],
    ) where
        Self: Sized,
    {
        in_chunks(&p[..u.len()], point, |r, points| {
            let (f, s) = (&mut flux[r.clone()], &mut source[r.clone()]);
            self.equilibrium_flux_and_source_batch(&u[r.clone()], &du[r], points, f, s);
        });
    }

    /// Whether `u` lies in the admissible set (finite, and whatever the law
    /// requires, e.g. positive area).
    fn is_admissible(&self, u: &State<T>, p: &Self::Point) -> bool;
}

/// `f(range, points)` over consecutive chunks of `p`, with the chunk's
/// points copied out of the records by `point` (the defaults of the `_in`
/// batch methods).
#[inline(always)]
pub(crate) fn in_chunks<Q, P: Copy>(
    p: &[Q],
    point: impl Fn(&Q) -> &P,
    mut f: impl FnMut(core::ops::Range<usize>, &[P]),
) {
    const CHUNK: usize = 64;
    let Some(first) = p.first() else {
        return;
    };
    let mut buffer = [*point(first); CHUNK];
    for (k, records) in p.chunks(CHUNK).enumerate() {
        for (slot, q) in buffer.iter_mut().zip(records) {
            *slot = *point(q);
        }
        let start = k * CHUNK;
        f(start..start + records.len(), &buffer[..records.len()]);
    }
}

/// The point-by-point flux and source of `law` on points held inside larger
/// records (or on the law's own points): the default batches, and the `_in`
/// batch of a law whose batch is the default loop (reads the points in
/// place).
#[inline(always)]
pub(crate) fn pointwise_batch_in<T: Real, Q>(
    u: &[State<T>],
    du: &[State<T>],
    p: &[Q],
    mut at: impl FnMut(&State<T>, &State<T>, &Q) -> (State<T>, State<T>),
    flux: &mut [State<T>],
    source: &mut [State<T>],
) {
    let n = u.len();
    let (du, p, flux, source) = (&du[..n], &p[..n], &mut flux[..n], &mut source[..n]);
    for i in 0..n {
        (flux[i], source[i]) = at(&u[i], &du[i], &p[i]);
    }
}
