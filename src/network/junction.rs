//! The coupling of vessel ends at a junction.
//!
//! At a junction of n vessel ends the exterior (boundary) states u_j of
//! the ends are found together from the ends' interior traces. Each u_j
//! keeps the outgoing information of its vessel: it lies on the integral
//! curve, through the trace, of the incoming family's eigenvector
//! (dQ/dA = λ_in, as at a boundary; [`crate::physics::characteristics`]),
//! so one unknown per end remains, its area A_j. The n equations are
//!
//! * conservation of mass, Σ s_j Q_j = 0, with s_j = +1 for a vessel's
//!   outlet (flow into the junction) and -1 for its inlet;
//! * continuity of pressure, P_j = P* for every end, where P is the total
//!   pressure p + ρ U²/2 ([`PressureContinuity::Total`], the default) or the
//!   static pressure p.
//!
//! Total pressure is the default because it is what an inviscid flow
//! through a junction conserves along streamlines (Bernoulli), and
//! because with it the junction neither creates nor destroys mechanical
//! energy to first order in the velocities, whereas static-pressure
//! continuity can feed energy into the network when the velocities of the
//! ends differ (Formaggia, Lamponi and Quarteroni 2003; Sherwin et al.
//! 2003). For the slow flows of large arteries the two differ by ρ ΔU²/2,
//! a few pascal.
//!
//! Newton's method solves the system with its analytic Jacobian: along a
//! curve dQ_j/dA_j = λ_j, and dP_j/dA_j = p_A + p_Q λ_j (+ ρ(Q λ_j/A² -
//! Q²/A³) for the total pressure). The Jacobian is an arrowhead (each
//! pressure equation involves one end and P*), so an iteration costs O(n)
//! and no matrix is formed. Iterations start from the previous stage's
//! solution; P* is the weighted mean of the P_j that makes the
//! first-order corrections balance, recomputed at every iterate. A solve
//! converges when both residuals are below the tolerance, or when a full
//! Newton step no longer moves any area beyond 8 machine epsilons and the
//! residuals are below 1e-9 (the rounding floor). A solve that does not
//! converge is an error ([`Error::JunctionNotConverged`](crate::Error::JunctionNotConverged)), never ignored.
//!
//! May import: the scalar, the numerics' state and `Side`, the physics'
//! models and characteristics.

use crate::Real;
use crate::numerics::ends::Side;
use crate::numerics::law::State;
use crate::physics::characteristics::{curve_to_area, eigenvalue, incoming_family};
use crate::physics::model::Model;

/// The largest residual accepted when Newton's steps have reached the
/// rounding of the areas but the residuals have not reached the tolerance.
const ROUNDING_CAP: f64 = 1e-9;

/// Which pressure is continuous across a junction (see the
/// [module docs](self)).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PressureContinuity {
    /// p + ρ U²/2 (the default).
    #[default]
    Total,
    /// p.
    Static,
}

/// s = +1 for a vessel's outlet, -1 for its inlet: s Q is the flow into
/// a junction from the end.
pub(crate) fn inflow_sign<T: Real>(side: Side) -> T {
    match side {
        Side::Left => -T::one(),
        Side::Right => T::one(),
    }
}

/// What a junction keeps equal at its ends besides conserving mass: each
/// end's junction pressure P_j, a function of the end's state that must
/// equal one P* for all of its ends (see the [module docs](self)).
/// [`PressureContinuity`] (total or static pressure) is the shipped one and
/// the default of every junction; a junction with losses is one more type,
/// whose P_j of an end adds that end's loss (given to
/// [`crate::solver::network::NetworkBuilder::join_with`]). Newton's method
/// needs dP_j/dA_j along the end's curve, on which dQ/dA = λ.
///
/// A junction with a state of its own (a 0D compliance at the branch
/// point) does not fit this trait: it needs an unknown of the network.
pub trait JunctionPressure<T: Real>: Send + Sync {
    /// A short name for messages.
    fn name(&self) -> &str;
    /// (P_j, dP_j/dA_j along the curve) at the end `end`.
    fn pressure(&self, end: &EndPressure<T>) -> (T, T);
}

/// What an end gives its junction pressure: its state on its curve, the
/// model's pressure there and its gradient, the blood's density and the
/// incoming family's speed λ (dQ/dA along the curve).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct EndPressure<T> {
    /// The end's place in the junction (the order of
    /// [`crate::solver::network::NetworkBuilder::join`]'s list).
    pub end: usize,
    /// Which end of its vessel.
    pub side: Side,
    /// (A, Q) of the end.
    pub state: State<T>,
    /// The model's pressure p there.
    pub pressure: T,
    /// (∂p/∂A, ∂p/∂Q).
    pub pressure_gradient: [T; 2],
    /// ρ.
    pub density: T,
    /// λ of the incoming family.
    pub speed: T,
}

impl<T: Real> EndPressure<T> {
    /// The data of an end (for testing a [`JunctionPressure`] outside a
    /// network; a network builds them itself).
    pub fn new(
        end: usize,
        side: Side,
        state: State<T>,
        pressure: T,
        pressure_gradient: [T; 2],
        density: T,
        speed: T,
    ) -> Self {
        Self {
            end,
            side,
            state,
            pressure,
            pressure_gradient,
            density,
            speed,
        }
    }

    /// dp/dA along the curve: ∂p/∂A + ∂p/∂Q λ.
    #[inline]
    pub fn pressure_slope(&self) -> T {
        let [p_a, p_q] = self.pressure_gradient;
        p_a + p_q * self.speed
    }

    /// The dynamic pressure ρ U²/2 and its derivative along the curve.
    #[inline]
    pub fn dynamic_pressure(&self) -> (T, T) {
        let (u, rho, lambda) = (self.state, self.density, self.speed);
        let v = u[1] / u[0];
        (T::of(0.5) * rho * v * v, rho * (v * lambda - v * v) / u[0])
    }
}

impl<T: Real> JunctionPressure<T> for PressureContinuity {
    #[inline]
    fn name(&self) -> &str {
        match self {
            Self::Total => "total pressure",
            Self::Static => "static pressure",
        }
    }
    #[inline]
    fn pressure(&self, end: &EndPressure<T>) -> (T, T) {
        let (p, slope) = (end.pressure, end.pressure_slope());
        match self {
            Self::Total => {
                let (dynamic, d_slope) = end.dynamic_pressure();
                (p + dynamic, slope + d_slope)
            }
            Self::Static => (p, slope),
        }
    }
}

/// The junction pressure P of the state `u` at end `end` of a junction by
/// `law`, and its derivative dP/dA along the end's curve, on which dQ/dA =
/// λ.
#[allow(clippy::too_many_arguments)]
#[inline]
pub(crate) fn pressure_along_curve<T: Real, M: Model<T>, L: JunctionPressure<T> + ?Sized>(
    model: &M,
    point: &M::Point,
    u: &State<T>,
    lambda: T,
    law: &L,
    end: usize,
    side: Side,
) -> (T, T) {
    let (p, gradient) = (model.pressure(u, point), model.pressure_gradient(u, point));
    law.pressure(&EndPressure::new(
        end,
        side,
        *u,
        p,
        gradient,
        model.density(),
        lambda,
    ))
}

/// How junctions are solved (`JunctionCoupling::default()
/// .continuity(PressureContinuity::Static)`).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct JunctionCoupling {
    /// Which pressure is continuous.
    pub continuity: PressureContinuity,
    /// Convergence tolerance: the mass imbalance relative to the flow
    /// scale and the pressure mismatch relative to the pressure scale (see
    /// [`JunctionSolution`]) must both fall below it (default 1e-12; at
    /// 1e-10 a network at rest picked up flows of 1e-12 A c). The mass
    /// imbalance left at convergence is then shared by the ends' flows, so
    /// that mass is conserved to rounding whatever the tolerance.
    pub tolerance: f64,
    /// Newton iterations allowed per solve (default 30).
    pub max_iterations: usize,
}

crate::setters::setters!(impl[] JunctionCoupling {
    continuity: PressureContinuity,
    tolerance: f64,
    max_iterations: usize,
});

impl Default for JunctionCoupling {
    fn default() -> Self {
        Self {
            continuity: PressureContinuity::Total,
            tolerance: 1e-12,
            max_iterations: 30,
        }
    }
}

/// What a junction sees of one of its ends at one stage.
#[derive(Debug, Clone, Copy)]
pub(crate) struct JunctionEnd<'a, T: Real, M: Model<T>> {
    /// The vessel's model.
    pub model: &'a M,
    /// The model's coefficients at the end.
    pub point: &'a M::Point,
    /// Which end of its vessel.
    pub side: Side,
    /// The interior trace there.
    pub interior: State<T>,
}

/// A converged junction solve.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[non_exhaustive]
pub struct JunctionSolution {
    /// Newton iterations taken.
    pub iterations: usize,
    /// |Σ s_j Q_j| over the flow scale max(max_j |Q_j|, 1e-3 max_j A_j |λ_j|)
    /// (the floor keeps the measure meaningful at rest, where the flows are
    /// resolved only to rounding of A λ), after the last imbalance has been
    /// shared among the ends: what the junction does not conserve, rounding.
    pub mass_residual: f64,
    /// max_j |P_j - P*| over the pressure scale min_j A_j dP_j/dA_j (a
    /// relative area error).
    pub pressure_residual: f64,
}

/// A junction solve that failed.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct JunctionFailure {
    /// Iterations taken.
    pub iterations: usize,
    /// The larger of the two relative residuals at the last iterate.
    pub residual: f64,
    /// Why.
    pub reason: String,
}

/// Per-end working values of a solve, kept between stages (the areas are
/// the warm start).
#[derive(Debug, Clone, Default)]
pub(crate) struct JunctionScratch<T> {
    /// The areas A_j of the last solution.
    pub areas: Vec<T>,
    /// The exterior states of the last solution.
    pub states: Vec<State<T>>,
    pressure: Vec<T>,
    slope: Vec<T>,
    speed: Vec<T>,
    sign: Vec<T>,
    trial: Vec<T>,
}

impl<T: Real> JunctionScratch<T> {
    /// Scratch for a junction of `n` ends, with no warm start yet.
    pub fn new(n: usize) -> Self {
        Self {
            areas: vec![T::zero(); n],
            states: vec![State::zeros(); n],
            pressure: vec![T::zero(); n],
            slope: vec![T::zero(); n],
            speed: vec![T::zero(); n],
            sign: vec![T::zero(); n],
            trial: vec![T::zero(); n],
        }
    }
}

impl JunctionCoupling {
    /// Solves the junction of the ends `end(0)`, ..., `end(n - 1)` (n =
    /// `scratch.areas.len()`), starting from `scratch.areas` where they are
    /// positive (else from the traces). On success `scratch.states` holds
    /// the exterior states.
    pub(crate) fn solve<'a, T: Real, M: Model<T> + 'a, L: JunctionPressure<T> + ?Sized>(
        &self,
        law: &L,
        end: impl Fn(usize) -> JunctionEnd<'a, T, M>,
        scratch: &mut JunctionScratch<T>,
    ) -> Result<JunctionSolution, JunctionFailure> {
        let n = scratch.areas.len();
        for j in 0..n {
            let e = end(j);
            let a = scratch.areas[j];
            if !(a > T::zero() && a.is_finite()) {
                scratch.areas[j] = e.interior[0];
            }
            scratch.sign[j] = inflow_sign(e.side);
        }
        let mut residual = f64::INFINITY;
        // set once a full Newton step no longer changes any area beyond
        // rounding: the residuals are then at their floor
        let mut at_rounding = false;
        for iteration in 0..=self.max_iterations {
            let (mass, pressure_star) =
                self.evaluate(law, &end, scratch)
                    .map_err(|f| JunctionFailure {
                        iterations: iteration,
                        residual,
                        ..f
                    })?;
            let (r_mass, r_pressure) = self.residuals(scratch, mass, pressure_star);
            residual = r_mass.max(r_pressure);
            let converged = r_mass <= self.tolerance && r_pressure <= self.tolerance;
            // at the rounding floor (a full step no longer moves an area) a
            // residual above the tolerance is accepted, but only up to 1e-9
            if converged || (at_rounding && residual <= ROUNDING_CAP) {
                // mass exactly: the last imbalance (below the tolerance)
                // shared equally by the ends' flows, off their curves by as
                // little
                let share = mass / T::of_usize(n);
                for j in 0..n {
                    scratch.states[j][1] -= scratch.sign[j] * share;
                }
                let exact =
                    (0..n).fold(T::zero(), |m, j| m + scratch.sign[j] * scratch.states[j][1]);
                let (r_mass, _) = self.residuals(scratch, exact, pressure_star);
                return Ok(JunctionSolution {
                    iterations: iteration,
                    mass_residual: r_mass,
                    pressure_residual: r_pressure,
                });
            }
            if iteration == self.max_iterations {
                break;
            }
            // δA_j = (δP - r_j) / P'_j with r_j = P_j - P*, and the mass
            // equation Σ s_j λ_j δA_j = -mass fixes δP.
            let (mut num, mut den) = (-mass, T::zero());
            for j in 0..n {
                let w = scratch.sign[j] * scratch.speed[j] / scratch.slope[j];
                num += w * (scratch.pressure[j] - pressure_star);
                den += w;
            }
            let dp = num / den;
            let mut fraction = T::one();
            loop {
                let mut ok = true;
                for j in 0..n {
                    let step = (dp - (scratch.pressure[j] - pressure_star)) / scratch.slope[j];
                    let a = scratch.areas[j] + fraction * step;
                    ok &= a > T::zero() && a.is_finite();
                    scratch.trial[j] = a;
                }
                if ok {
                    break;
                }
                fraction *= T::of(0.5);
                if fraction < T::of(1e-3) {
                    return Err(JunctionFailure {
                        iterations: iteration,
                        residual,
                        reason: "the Newton step drives an area to zero or below".into(),
                    });
                }
            }
            let eps = T::epsilon() * T::of(8.0);
            at_rounding = fraction == T::one()
                && (0..n)
                    .all(|j| (scratch.trial[j] - scratch.areas[j]).abs() <= eps * scratch.areas[j]);
            scratch.areas.copy_from_slice(&scratch.trial);
        }
        Err(JunctionFailure {
            iterations: self.max_iterations,
            residual,
            reason: format!(
                "not converged to the tolerance {:e} in {} iterations",
                self.tolerance, self.max_iterations
            ),
        })
    }

    /// The states, pressures, slopes and speeds at the current areas; returns
    /// the mass imbalance Σ s_j Q_j and the weighted mean pressure P* that
    /// makes the first-order pressure corrections balance.
    fn evaluate<'a, T: Real, M: Model<T> + 'a, L: JunctionPressure<T> + ?Sized>(
        &self,
        law: &L,
        end: &impl Fn(usize) -> JunctionEnd<'a, T, M>,
        s: &mut JunctionScratch<T>,
    ) -> Result<(T, T), JunctionFailure> {
        let n = s.areas.len();
        let mut mass = T::zero();
        let (mut weighted, mut weights) = (T::zero(), T::zero());
        for j in 0..n {
            let e = end(j);
            let family = incoming_family(e.side);
            let u = curve_to_area(e.model, family, &e.interior, s.areas[j], e.point);
            let (a, q) = (u[0], u[1]);
            let lambda = eigenvalue(e.model, family, a, q, e.point);
            let (p, slope) = pressure_along_curve(e.model, e.point, &u, lambda, law, j, e.side);
            // the incoming wave must enter: λ+ > 0 at an inlet, λ- < 0 at an outlet
            let enters = s.sign[j] * lambda < T::zero();
            if !(enters && slope > T::zero() && p.is_finite() && q.is_finite()) {
                return Err(JunctionFailure {
                    iterations: 0,
                    residual: f64::INFINITY,
                    reason: format!(
                        "end {j} ({} of its vessel) is not subsonic or its pressure does not \
                         increase with the area there (A = {:e}, Q = {:e}, λ_in = {:e}, \
                         dP/dA = {:e})",
                        e.side.name(),
                        a.as_f64(),
                        q.as_f64(),
                        lambda.as_f64(),
                        slope.as_f64()
                    ),
                });
            }
            s.states[j] = u;
            s.pressure[j] = p;
            s.slope[j] = slope;
            s.speed[j] = lambda;
            mass += s.sign[j] * q;
            let w = s.sign[j] * lambda / slope;
            weighted += w * p;
            weights += w;
        }
        Ok((mass, weighted / weights))
    }

    fn residuals<T: Real>(&self, s: &JunctionScratch<T>, mass: T, pressure_star: T) -> (f64, f64) {
        let n = s.areas.len();
        let (mut q_scale, mut wave_scale, mut p_scale) = (0.0f64, 0.0f64, f64::INFINITY);
        let mut mismatch = 0.0f64;
        for j in 0..n {
            let a = s.areas[j].as_f64();
            q_scale = q_scale.max(s.states[j][1].as_f64().abs());
            wave_scale = wave_scale.max(a * s.speed[j].as_f64().abs());
            p_scale = p_scale.min(a * s.slope[j].as_f64());
            mismatch = mismatch.max((s.pressure[j] - pressure_star).as_f64().abs());
        }
        let q_scale = q_scale.max(1e-3 * wave_scale);
        (mass.as_f64().abs() / q_scale, mismatch / p_scale)
    }
}
