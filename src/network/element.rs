//! A 0D two-port element (a lumped stenosis) between two vessel ends.
//!
//! The element joins the end the flow leaves ("from", end 0) to the end it
//! enters ("to", end 1) and holds no volume, so the flow q through it is
//! the flow out of the one and into the other. Each end's exterior state
//! keeps the outgoing information of its vessel, as at a junction
//! ([`crate::network::junction`]): it lies on the incoming family's integral
//! curve through the end's trace, at the area where the end's flow is q.
//! The element's law P_from - P_to = R(q) + L dq/dt
//! ([`TwoPort`]) then gives
//!
//! * for L > 0, the rate dq/dt = (P_from - P_to - R(q))/L of the unknown q,
//!   advanced by the Runge–Kutta stages with the vessels;
//! * for L = 0, the equation P_from(q) - P_to(q) = R(q), solved for q by
//!   Newton at every stage, with dP/dq = (dP/dA)/(dQ/dA) along each curve.
//!
//! With L > 0 the element relaxes on the time scale
//! τ = L/(R'(q) - dP_from/dq + dP_to/dq), which bounds the explicit step as
//! a stiff 0D end does (dt <= 2 CFL τ).
//!
//! For a steady solve the inertance does not matter (dq/dt = 0), but with
//! it q lags the vessels in the pseudo-transient continuation of the Newton
//! solver, whose pseudo steps start at the explicit step. In steady mode
//! the element therefore supplies the ends of the quasi-steady solution q*
//! and makes its unknown follow it at once, dq/dt = (q* - q)/(ε τ) with
//! ε = 1e-8 (so that a Newton step sets q = q* whatever the pseudo step);
//! its residual is reported as |q* - q|/τ, relative to the flow, as if it
//! relaxed on its own time scale. The steady state is the same.
//!
//! May import: the scalar, the numerics' state and `Side`, the physics'
//! models, characteristics and losses, and the network's junctions.

use crate::Real;
use crate::network::junction::{
    JunctionCoupling, JunctionEnd, JunctionFailure, JunctionSolution, PressureContinuity,
    inflow_sign, pressure_along_curve,
};
use crate::numerics::law::State;
use crate::physics::characteristics::{eigenvalue, incoming_family, solve_on_curve};
use crate::physics::loss::TwoPort;
use crate::physics::model::Model;

/// A two-port element at a junction of two ends (see the
/// [module docs](self)).
pub struct Element<T: Real> {
    port: Box<dyn TwoPort<T>>,
    /// The flow of the last solve (the warm start of a quasi-steady one).
    flow: T,
    /// The index of q in the network's state vector (L > 0).
    pub(crate) state: Option<usize>,
    /// The rate dq/dt of the last solve (L > 0).
    rate: T,
    /// τ of the last solve (L > 0).
    relaxation: Option<T>,
    /// A flow scale of the last solve, for the steady residual.
    flow_scale: T,
    /// The factor from the rate to the reported residual (ε in steady mode).
    residual_factor: T,
}

/// One end of the element at a given flow.
#[derive(Debug, Clone, Copy)]
pub(crate) struct EndAtFlow<T> {
    state: State<T>,
    pressure: T,
    /// dP/dq along the end's curve.
    dp_dq: T,
    /// A dP/dA, the end's pressure scale.
    pressure_scale: T,
    /// A |λ|, the end's flow scale.
    wave_flow: T,
}

/// A quasi-steady solve: both ends, the flow, iterations and residual.
pub(crate) struct QuasiSteady<T> {
    ends: [EndAtFlow<T>; 2],
    pub(crate) flow: T,
    iterations: usize,
    residual: f64,
}

/// Newton iterations of a quasi-steady solve.
const ITERATIONS: usize = 30;

/// ε: how much faster than its own relaxation an element's flow follows
/// the quasi-steady flow in steady mode.
const STEADY_FOLLOW: f64 = 1e-8;

impl<T: Real> Element<T> {
    /// The element `port`.
    pub fn new(port: Box<dyn TwoPort<T>>) -> Self {
        Self {
            port,
            flow: T::zero(),
            state: None,
            rate: T::zero(),
            relaxation: None,
            flow_scale: T::one(),
            residual_factor: T::one(),
        }
    }

    /// The element's law.
    pub fn port(&self) -> &dyn TwoPort<T> {
        &*self.port
    }

    /// Whether q is an unknown of the network (L > 0).
    pub fn is_inertial(&self) -> bool {
        self.port.inertance() > T::zero()
    }

    /// The flow q of the last solve.
    pub fn flow(&self) -> T {
        self.flow
    }

    /// dq/dt of the last solve (0 for a quasi-steady element).
    pub fn rate(&self) -> T {
        self.rate
    }

    /// τ of the last solve (`None` for a quasi-steady element).
    pub fn relaxation_time(&self) -> Option<T> {
        self.relaxation
    }

    /// |dq/dt| relative to max(|q|, the ends' flow scale), the element's
    /// share of the steady residual.
    pub fn residual(&self, q: T, rate: T) -> f64 {
        (self.residual_factor * rate / q.abs().max(self.flow_scale))
            .abs()
            .as_f64()
    }

    /// The difference step in q for the Jacobian.
    pub(crate) fn flow_step(&self) -> T {
        T::difference_step() * self.flow.abs().max(self.flow_scale)
    }

    /// Solves the element from its two ends (`end(0)` the one the flow
    /// leaves, `end(1)` the one it enters), with q = `flow` if the element
    /// is inertial (in `steady` mode the ends take the quasi-steady flow and
    /// q relaxes towards it, see the [module docs](self)); returns the ends'
    /// exterior states.
    pub(crate) fn solve<'a, M: Model<T> + 'a>(
        &mut self,
        end: impl Fn(usize) -> JunctionEnd<'a, T, M>,
        flow: Option<T>,
        coupling: &JunctionCoupling,
        steady: bool,
    ) -> Result<([State<T>; 2], JunctionSolution), JunctionFailure> {
        let (ends, iterations, residual) = match flow {
            Some(q) if steady => {
                let (ends, iterations, residual) = self.solve_quasi_steady(&end, coupling)?;
                let star = self.flow;
                let stiffness = self.stiffness(star, &ends);
                let follow = T::of(STEADY_FOLLOW);
                let tau = self.port.inertance() / stiffness;
                self.rate = (star - q) / (follow * tau);
                self.residual_factor = follow;
                // the pseudo steps are not limited by the element
                self.relaxation = None;
                (ends, iterations, residual)
            }
            Some(q) => {
                let ends = self.ends_at_flow(&end, q, coupling.continuity, 0)?;
                let l = self.port.inertance();
                let stiffness = self.stiffness(q, &ends);
                self.rate = self.balance(q, &ends) / l;
                self.residual_factor = T::one();
                self.relaxation = (stiffness > T::zero()).then(|| l / stiffness);
                self.flow = q;
                (ends, 0, 0.0)
            }
            None => self.solve_quasi_steady(&end, coupling)?,
        };
        self.flow_scale = T::of(1e-3) * ends[0].wave_flow.max(ends[1].wave_flow);
        Ok((
            [ends[0].state, ends[1].state],
            JunctionSolution {
                iterations,
                mass_residual: 0.0,
                pressure_residual: residual,
            },
        ))
    }

    /// Newton for q in P_from(q) - P_to(q) = R(q), from the last flow.
    fn solve_quasi_steady<'a, M: Model<T> + 'a>(
        &mut self,
        end: &impl Fn(usize) -> JunctionEnd<'a, T, M>,
        coupling: &JunctionCoupling,
    ) -> Result<([EndAtFlow<T>; 2], usize, f64), JunctionFailure> {
        let QuasiSteady {
            ends,
            flow: q,
            iterations,
            residual,
        } = self.quasi_steady_flow(end, coupling, self.flow)?;
        self.flow = q;
        self.rate = T::zero();
        self.relaxation = None;
        Ok((ends, iterations, residual))
    }

    /// The quasi-steady flow from `start` (nothing of the element changes):
    /// Newton on g(q) = P_from - P_to - R(q), which falls monotonically with
    /// q, its step halved while an end cannot carry the trial flow.
    pub(crate) fn quasi_steady_flow<'a, M: Model<T> + 'a>(
        &self,
        end: &impl Fn(usize) -> JunctionEnd<'a, T, M>,
        coupling: &JunctionCoupling,
        start: T,
    ) -> Result<QuasiSteady<T>, JunctionFailure> {
        let mut q = start;
        let mut ends = self.ends_at_flow(end, q, coupling.continuity, 0)?;
        let mut residual = f64::INFINITY;
        let max = coupling.max_iterations.max(ITERATIONS);
        for iteration in 0..=max {
            let g = self.balance(q, &ends);
            let scale = ends[0].pressure_scale.min(ends[1].pressure_scale);
            residual = (g / scale).abs().as_f64();
            if residual <= coupling.tolerance {
                return Ok(QuasiSteady {
                    ends,
                    flow: q,
                    iterations: iteration,
                    residual,
                });
            }
            let stiffness = self.stiffness(q, &ends);
            if stiffness.is_nan() || stiffness <= T::zero() {
                return Err(JunctionFailure {
                    iterations: iteration,
                    residual,
                    reason: format!(
                        "the element's pressure balance does not fall with the flow \
                         (d/dq = {:e} at q = {:e})",
                        (-stiffness).as_f64(),
                        q.as_f64()
                    ),
                });
            }
            let mut step = -g / stiffness;
            // at the rounding floor of q the residual is as small as it gets
            let flow_scale = T::of(1e-3) * ends[0].wave_flow.max(ends[1].wave_flow);
            if iteration > 0
                && step.abs() <= T::epsilon() * T::of(8.0) * q.abs().max(flow_scale)
                && residual <= 1e-9
            {
                return Ok(QuasiSteady {
                    ends,
                    flow: q,
                    iterations: iteration,
                    residual,
                });
            }
            let mut halvings = 0;
            ends = loop {
                match self.ends_at_flow(end, q - step, coupling.continuity, iteration) {
                    Ok(e) => break e,
                    Err(f) if halvings == 20 => return Err(f),
                    Err(_) => {
                        step *= T::of(0.5);
                        halvings += 1;
                    }
                }
            };
            q -= step;
        }
        Err(JunctionFailure {
            iterations: max,
            residual,
            reason: format!(
                "the element's flow did not converge to the tolerance {:e} in {max} iterations",
                coupling.tolerance
            ),
        })
    }

    /// The element's pressure balance g(q) = P_from - P_to - R(q) (L dq/dt).
    fn balance(&self, q: T, ends: &[EndAtFlow<T>; 2]) -> T {
        ends[0].pressure - ends[1].pressure - self.port.pressure_drop(q)
    }

    /// -dg/dq = R'(q) - dP_from/dq + dP_to/dq (L/τ).
    fn stiffness(&self, q: T, ends: &[EndAtFlow<T>; 2]) -> T {
        self.port.pressure_drop_derivative(q) - ends[0].dp_dq + ends[1].dp_dq
    }

    /// Both ends at flow q (out of end 0, into end 1).
    fn ends_at_flow<'a, M: Model<T> + 'a>(
        &self,
        end: &impl Fn(usize) -> JunctionEnd<'a, T, M>,
        q: T,
        continuity: PressureContinuity,
        iteration: usize,
    ) -> Result<[EndAtFlow<T>; 2], JunctionFailure> {
        let at = |k: usize| -> Result<EndAtFlow<T>, JunctionFailure> {
            let e = end(k);
            let family = incoming_family(e.side);
            // s Q is the flow into the element from the end: q out of end
            // 0, -q out of end 1
            let s: T = inflow_sign(e.side);
            let target = if k == 0 { q } else { -q };
            let fail = |reason: String| JunctionFailure {
                iterations: iteration,
                residual: f64::INFINITY,
                reason,
            };
            let mut u = solve_on_curve(
                e.model,
                family,
                &e.interior,
                e.point,
                |u| s * u[1] - target,
                |u| s * eigenvalue(e.model, family, u[0], u[1], e.point),
            )
            .ok_or_else(|| {
                fail(format!(
                    "end {k} ({} of its vessel) cannot carry the element's flow {:e} \
                     (trace A = {:e}, Q = {:e})",
                    e.side.name(),
                    q.as_f64(),
                    e.interior[0].as_f64(),
                    e.interior[1].as_f64()
                ))
            })?;
            // the flow exactly, so that the element conserves mass to rounding
            u[1] = s * target;
            let (a, flow) = (u[0], u[1]);
            let lambda = eigenvalue(e.model, family, a, flow, e.point);
            let (p, slope) =
                pressure_along_curve(e.model, e.point, &u, lambda, &continuity, k, e.side);
            if !(s * lambda < T::zero() && slope > T::zero() && p.is_finite()) {
                return Err(fail(format!(
                    "end {k} ({} of its vessel) is not subsonic or its pressure does not \
                     increase with the area there (A = {:e}, Q = {:e}, λ_in = {:e})",
                    e.side.name(),
                    a.as_f64(),
                    flow.as_f64(),
                    lambda.as_f64()
                )));
            }
            // d(s Q)/dA = s λ along the curve and d(s Q)/dq = ±1
            let sign = if k == 0 { T::one() } else { -T::one() };
            Ok(EndAtFlow {
                state: u,
                pressure: p,
                dp_dq: slope * sign / (s * lambda),
                pressure_scale: a * slope,
                wave_flow: a * lambda.abs(),
            })
        };
        Ok([at(0)?, at(1)?])
    }
}
