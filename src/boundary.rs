//! Boundary conditions imposed through the characteristics.
//!
//! At a subsonic boundary one characteristic leaves the domain and one
//! enters. The boundary state u_b keeps the outgoing information of the
//! interior trace u_i: it lies on the integral curve, through u_i, of the
//! right eigenvector r_in = (1, λ_in) of the incoming family (along which the
//! outgoing generalised Riemann invariant is constant). That curve,
//!
//!   dQ/dA = λ_in(A, Q),
//!
//! is followed with RK4 until the prescribed quantity (Q or p) is met; the
//! boundary flux is F(u_b). Only the model's eigenvalues and pressure are
//! used, so this works for any tube law and closure, and for α ≠ 1 where no
//! closed-form Riemann invariants exist.

use std::sync::Arc;

use crate::Real;
use crate::dg::{BoundaryFlux, BoundaryValue, Side};
use crate::error::NumericsError;
use crate::flux::NumericalFlux;
use crate::law::State;
use crate::model::Model;

/// A prescribed function of time.
#[derive(Clone)]
pub enum Waveform<T> {
    /// A constant value.
    Constant(T),
    /// Any function of t.
    Function(Arc<dyn Fn(T) -> T + Send + Sync>),
}

impl<T: Real> Waveform<T> {
    /// A waveform from a closure.
    pub fn function(f: impl Fn(T) -> T + Send + Sync + 'static) -> Self {
        Self::Function(Arc::new(f))
    }
    /// Value at t.
    pub fn at(&self, t: T) -> T {
        match self {
            Self::Constant(c) => *c,
            Self::Function(f) => f(t),
        }
    }
}

impl<T: core::fmt::Debug> core::fmt::Debug for Waveform<T> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Constant(c) => write!(f, "Constant({c:?})"),
            Self::Function(_) => write!(f, "Function(..)"),
        }
    }
}

impl<T> From<T> for Waveform<T> {
    fn from(c: T) -> Self {
        Self::Constant(c)
    }
}

/// What is prescribed at one end of a vessel.
#[derive(Clone)]
pub enum BoundaryCondition<T> {
    /// Volumetric flow rate Q(t) (positive in +z), at either end.
    Flow(Waveform<T>),
    /// Flow given by the peak velocity v(t) of a Poiseuille profile:
    /// Q = A0 v / 2 with A0 the reference area at that end.
    PoiseuillePeakVelocity(Waveform<T>),
    /// Pressure p(t) (for the extended model the total p = p1 + p2).
    /// The paper's zero-stress outlet is `Pressure(0.0.into())`.
    Pressure(Waveform<T>),
    /// Absorbing boundary: the incoming characteristic keeps the value it
    /// has at a reference state, so no wave enters; outgoing waves leave
    /// without reflection (exactly for simple waves at frozen
    /// coefficients). The reference is the state at this end at t = 0:
    /// [`SolverBuilder::build`](crate::solver::SolverBuilder::build) replaces
    /// this variant by [`BoundaryCondition::NonReflectingAbout`] with the
    /// initial trace, so that a steady mean flow passes through unchanged.
    /// (Used outside the builder, it takes the rest state (A0, 0).)
    NonReflecting,
    /// Absorbing boundary about a given reference state (A, Q): the incoming
    /// characteristic keeps its value at that state.
    NonReflectingAbout(State<T>),
    /// A given exterior state u_ext(t), imposed weakly through the numerical
    /// flux F*(u_ext, u_i) (for manufactured solutions and nesting).
    ExteriorState(Arc<dyn Fn(T) -> State<T> + Send + Sync>),
}

impl<T: core::fmt::Debug> core::fmt::Debug for BoundaryCondition<T> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Flow(w) => write!(f, "Flow({w:?})"),
            Self::PoiseuillePeakVelocity(w) => write!(f, "PoiseuillePeakVelocity({w:?})"),
            Self::Pressure(w) => write!(f, "Pressure({w:?})"),
            Self::NonReflecting => write!(f, "NonReflecting"),
            Self::NonReflectingAbout(u) => write!(f, "NonReflectingAbout({:?})", [&u[0], &u[1]]),
            Self::ExteriorState(_) => write!(f, "ExteriorState(..)"),
        }
    }
}

impl<T: Real> BoundaryCondition<T> {
    /// Constant or time-dependent flow rate.
    pub fn flow(q: impl Into<Waveform<T>>) -> Self {
        Self::Flow(q.into())
    }
    /// Constant or time-dependent pressure.
    pub fn pressure(p: impl Into<Waveform<T>>) -> Self {
        Self::Pressure(p.into())
    }
    /// Poiseuille inflow of the given peak velocity.
    pub fn poiseuille_peak_velocity(v: impl Into<Waveform<T>>) -> Self {
        Self::PoiseuillePeakVelocity(v.into())
    }
    /// Absorbing boundary about the state at this end at t = 0 (see
    /// [`BoundaryCondition::NonReflecting`]).
    pub fn non_reflecting() -> Self {
        Self::NonReflecting
    }
    /// Absorbing boundary about the reference state `(area, flow)`.
    pub fn non_reflecting_about(area: T, flow: T) -> Self {
        Self::NonReflectingAbout(State::new(area, flow))
    }
    /// Exterior state for weak imposition.
    pub fn exterior_state(f: impl Fn(T) -> State<T> + Send + Sync + 'static) -> Self {
        Self::ExteriorState(Arc::new(f))
    }
}

/// RK4 substeps used to follow an integral curve.
const CURVE_STEPS: usize = 8;
/// Newton iterations allowed for a pressure condition.
const NEWTON_ITERATIONS: usize = 50;

fn fail<T: Real>(t: T, z: T, reason: impl Into<String>) -> NumericsError {
    NumericsError::Boundary {
        t: t.as_f64(),
        z: z.as_f64(),
        reason: reason.into(),
    }
}

/// Index of the family entering the domain: λ+ at the left end, λ- at the
/// right end.
fn incoming_family(side: Side) -> usize {
    match side {
        Side::Left => 1,
        Side::Right => 0,
    }
}

#[inline]
fn eigenvalue<T: Real, M: Model<T>>(model: &M, family: usize, a: T, q: T, p: &M::Point) -> T {
    model.eigenvalues(&State::new(a, q), p)[family]
}

/// Integrates dy/dx = f(x, y) from (x0, y0) to x1 with CURVE_STEPS RK4 steps.
fn rk4<T: Real>(x0: T, y0: T, x1: T, f: impl Fn(T, T) -> T) -> T {
    let h = (x1 - x0) / T::of_usize(CURVE_STEPS);
    let half = T::of(0.5);
    let (mut x, mut y) = (x0, y0);
    for _ in 0..CURVE_STEPS {
        let k1 = f(x, y);
        let k2 = f(x + half * h, y + half * h * k1);
        let k3 = f(x + half * h, y + half * h * k2);
        let k4 = f(x + h, y + h * k3);
        y += h / T::of(6.0) * (k1 + T::of(2.0) * (k2 + k3) + k4);
        x += h;
    }
    y
}

/// Follows the integral curve of r = (1, λ_family) from `start` to Q = q
/// (dA/dQ = 1/λ).
fn curve_to_flow<T: Real, M: Model<T>>(
    model: &M,
    family: usize,
    start: &State<T>,
    q: T,
    p: &M::Point,
) -> State<T> {
    let a = rk4(start[1], start[0], q, |q, a| {
        T::one() / eigenvalue(model, family, a, q, p)
    });
    State::new(a, q)
}

/// Follows the integral curve of r = (1, λ_family) from `start` to area `a`
/// (dQ/dA = λ).
fn curve_to_area<T: Real, M: Model<T>>(
    model: &M,
    family: usize,
    start: &State<T>,
    a: T,
    p: &M::Point,
) -> State<T> {
    let q = rk4(start[0], start[1], a, |a, q| {
        eigenvalue(model, family, a, q, p)
    });
    State::new(a, q)
}

/// Newton's method for the area a at which g(curve(a)) = 0, where the curve
/// is that of the incoming family through the interior state; `slope`
/// gives dg/da along the curve.
fn solve_on_curve<T: Real, M: Model<T>>(
    model: &M,
    family: usize,
    interior: &State<T>,
    p: &M::Point,
    g: impl Fn(&State<T>) -> T,
    slope: impl Fn(&State<T>) -> T,
) -> Option<State<T>> {
    // Converged once a step is below 1e-10 relative (or what the scalar
    // resolves, see `Real::resolvable`); Newton's quadratic
    // convergence makes the one further step exact to rounding, and a
    // stricter test could be defeated by rounding noise in g.
    let mut u = *interior;
    let mut converged = false;
    for _ in 0..NEWTON_ITERATIONS {
        let step = g(&u) / slope(&u);
        let next = u[0] - step;
        if !(next > T::zero() && next.is_finite()) {
            return None;
        }
        u = curve_to_area(model, family, interior, next, p);
        if converged {
            return Some(u);
        }
        converged = step.abs() <= T::resolvable(1e-10) * next;
    }
    None
}

impl<T: Real> BoundaryCondition<T> {
    /// The boundary state u_b for the interior trace `interior` (see the
    /// module docs). For [`BoundaryCondition::ExteriorState`] it is the
    /// exterior state.
    pub fn boundary_state<M: Model<T>>(
        &self,
        model: &M,
        side: Side,
        t: T,
        interior: &State<T>,
        p: &M::Point,
    ) -> Result<State<T>, NumericsError> {
        let z = match side {
            Side::Left => T::zero(),
            Side::Right => model.length(),
        };
        let family = incoming_family(side);
        let check_subsonic = || {
            let [lm, lp] = model.eigenvalues(interior, p);
            if lm < T::zero() && lp > T::zero() {
                Ok(())
            } else {
                Err(fail(
                    t,
                    z,
                    format!(
                        "flow is not subsonic at the boundary (eigenvalues {lm:e}, {lp:e}); \
                         one condition cannot determine the state"
                    ),
                ))
            }
        };
        let state = match self {
            Self::NonReflecting | Self::NonReflectingAbout(_) => {
                check_subsonic()?;
                // Outgoing invariant from the interior, incoming invariant of
                // the reference state: u_b is where the incoming-family
                // curve through u_i meets the outgoing-family curve through
                // the reference.
                let reference = match self {
                    Self::NonReflectingAbout(r) => *r,
                    _ => State::new(model.reference_area(p), T::zero()),
                };
                let out = 1 - family;
                solve_on_curve(
                    model,
                    family,
                    interior,
                    p,
                    |u| u[1] - curve_to_area(model, out, &reference, u[0], p)[1],
                    |u| {
                        let v = curve_to_area(model, out, &reference, u[0], p);
                        eigenvalue(model, family, u[0], u[1], p)
                            - eigenvalue(model, out, v[0], v[1], p)
                    },
                )
                .ok_or_else(|| fail(t, z, "no non-reflecting boundary state found"))?
            }
            Self::ExteriorState(f) => f(t),
            Self::Flow(w) => {
                check_subsonic()?;
                curve_to_flow(model, family, interior, w.at(t), p)
            }
            Self::PoiseuillePeakVelocity(w) => {
                check_subsonic()?;
                let q = model.reference_area(p) * w.at(t) * T::of(0.5);
                curve_to_flow(model, family, interior, q, p)
            }
            Self::Pressure(w) => {
                check_subsonic()?;
                let target = w.at(t);
                solve_on_curve(
                    model,
                    family,
                    interior,
                    p,
                    |u| model.pressure(u, p) - target,
                    |u| {
                        let [dpa, dpq] = model.pressure_gradient(u, p);
                        dpa + dpq * eigenvalue(model, family, u[0], u[1], p)
                    },
                )
                .ok_or_else(|| {
                    fail(
                        t,
                        z,
                        format!("pressure {target:e} could not be reached from the interior state"),
                    )
                })?
            }
        };
        if !model.is_admissible(&state, p) {
            return Err(fail(
                t,
                z,
                format!(
                    "boundary state {:?} is not admissible",
                    [state[0], state[1]]
                ),
            ));
        }
        Ok(state)
    }
}

impl<T: Real, M: Model<T>> BoundaryFlux<T, M> for BoundaryCondition<T> {
    fn boundary_flux<F: NumericalFlux<T>>(
        &self,
        model: &M,
        flux: &F,
        side: Side,
        t: T,
        interior: &State<T>,
        p: &M::Point,
    ) -> Result<BoundaryValue<T>, NumericsError> {
        let ub = self.boundary_state(model, side, t, interior, p)?;
        if let Self::ExteriorState(_) = self {
            let (f, speed) = match side {
                Side::Left => flux.flux(model, &ub, interior, p),
                Side::Right => flux.flux(model, interior, &ub, p),
            };
            return Ok(BoundaryValue {
                flux: f,
                exterior: ub,
                speed,
            });
        }
        let [a, b] = model.eigenvalues(&ub, p);
        let [c, d] = model.eigenvalues(interior, p);
        let speed = a.abs().max(b.abs()).max(c.abs()).max(d.abs());
        Ok(BoundaryValue {
            flux: model.flux(&ub, p),
            exterior: ub,
            speed,
        })
    }
}
