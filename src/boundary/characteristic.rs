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
//! is followed with RK4 ([`crate::physics::characteristics`]) until the
//! prescribed relation is met: a flow, a pressure, or a pressure–flow line
//! p = p0 + R Q_out (resistances and Windkessels); the boundary flux is
//! F(u_b). Only the model's eigenvalues and pressure are used, so this works
//! for any tube law and closure, and for α ≠ 1 where no closed-form Riemann
//! invariants exist.
//!
//! May import: the scalar, [`crate::error`], the numerics' end interface and
//! state, the physics' models and characteristics, and the waveforms.

use std::sync::Arc;

use crate::Real;
use crate::boundary::waveform::Waveform;
use crate::error::{NumericsError, ParameterError};
use crate::numerics::ends::{EndCondition, EndContext, EndFlux, EndState, Side};
use crate::numerics::law::State;
use crate::physics::characteristics::{
    curve_to_area, curve_to_flow, eigenvalue, incoming_family, is_subsonic, solve_on_curve,
};
use crate::physics::model::Model;

fn fail<T: Real>(t: T, z: T, reason: impl Into<String>) -> NumericsError {
    NumericsError::Boundary {
        t: t.as_f64(),
        z: z.as_f64(),
        reason: reason.into(),
    }
}

/// +1 at the right end, -1 at the left end: the outward flow is sign · Q.
pub fn outward_sign<T: Real>(side: Side) -> T {
    match side {
        Side::Left => -T::one(),
        Side::Right => T::one(),
    }
}

fn subsonic<T: Real, M: Model<T>>(
    model: &M,
    end: &EndContext<'_, T, M::Point>,
) -> Result<(), NumericsError> {
    if is_subsonic(model, &end.interior, end.point) {
        return Ok(());
    }
    let [lm, lp] = model.eigenvalues(&end.interior, end.point);
    Err(fail(
        end.t,
        end.z,
        format!(
            "flow is not subsonic at the {} (eigenvalues {lm:e}, {lp:e}); one condition \
             cannot determine the state (time step too large, or a mesh too coarse for a \
             steep start?)",
            end.side.name()
        ),
    ))
}

fn admissible<T: Real, M: Model<T>>(
    model: &M,
    end: &EndContext<'_, T, M::Point>,
    state: State<T>,
) -> Result<EndState<T>, NumericsError> {
    if !model.is_admissible(&state, end.point) {
        return Err(fail(
            end.t,
            end.z,
            format!(
                "boundary state {:?} at the {} is not admissible",
                [state[0], state[1]],
                end.side.name()
            ),
        ));
    }
    Ok(EndState {
        exterior: state,
        flux: EndFlux::Physical,
    })
}

/// The boundary state of flow `q` on the incoming characteristic through
/// the interior trace (a prescribed flow, or the flow of a 0D element).
pub fn state_with_flow<T: Real, M: Model<T>>(
    model: &M,
    end: &EndContext<'_, T, M::Point>,
    q: T,
) -> Result<EndState<T>, NumericsError> {
    subsonic(model, end)?;
    let family = incoming_family(end.side);
    admissible(
        model,
        end,
        curve_to_flow(model, family, &end.interior, q, end.point),
    )
}

/// The boundary state on the incoming characteristic through the interior
/// trace where p(u_b) = p0 + r Q_out, Q_out the outward flow (Q at the
/// outlet, -Q at the inlet): r = 0 prescribes the pressure p0, r > 0 a
/// resistance r to the pressure p0 beyond it.
pub fn state_on_pressure_line<T: Real, M: Model<T>>(
    model: &M,
    end: &EndContext<'_, T, M::Point>,
    p0: T,
    r: T,
) -> Result<EndState<T>, NumericsError> {
    subsonic(model, end)?;
    let family = incoming_family(end.side);
    let p = end.point;
    let rs = r * outward_sign::<T>(end.side);
    let state = solve_on_curve(
        model,
        family,
        &end.interior,
        p,
        |u| model.pressure(u, p) - p0 - rs * u[1],
        |u| {
            let [dpa, dpq] = model.pressure_gradient(u, p);
            dpa + (dpq - rs) * eigenvalue(model, family, u[0], u[1], p)
        },
    )
    .ok_or_else(|| {
        fail(
            end.t,
            end.z,
            format!(
                "no boundary state at the {} with p = {p0:e} + {r:e} Q_out on the incoming \
                 characteristic of the interior state {:?}",
                end.side.name(),
                [end.interior[0], end.interior[1]]
            ),
        )
    })?;
    admissible(model, end, state)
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
    /// [`EndCondition::initialize`] replaces this variant by
    /// [`BoundaryCondition::NonReflectingAbout`] with the initial trace, so
    /// that a steady mean flow passes through unchanged.
    NonReflecting,
    /// Absorbing boundary about a given reference state (A, Q): the incoming
    /// characteristic keeps its value at that state.
    NonReflectingAbout(State<T>),
    /// A given exterior state u_ext(t), imposed weakly through the numerical
    /// flux F*(u_ext, u_i) (for manufactured solutions and nesting).
    ExteriorState(Arc<dyn Fn(T) -> State<T> + Send + Sync>),
    /// Linear-wave reflection coefficient Rt in [-1, 1] (openBF's `Rt`):
    /// an incident pressure wave δp returns as Rt δp. Imposed as the
    /// resistance R = Z0 (1 + Rt)/(1 - Rt) about the reference state (the
    /// state at this end at t = 0), Z0 = ρ c0/A0 the characteristic
    /// impedance there: p - p_ref = R (Q_out - Q_out,ref). Rt = 0 absorbs
    /// linear waves, Rt = 1 is a closed end (Q = Q_ref), Rt = -1 an open
    /// one (p = p_ref).
    Reflection {
        /// Rt.
        coefficient: T,
        /// The reference state (set from the initial trace).
        reference: Option<State<T>>,
    },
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
            Self::Reflection { coefficient, .. } => write!(f, "Reflection({coefficient:?})"),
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
    /// Reflection coefficient Rt in [-1, 1] about the initial state (see
    /// [`BoundaryCondition::Reflection`]).
    pub fn reflection(coefficient: T) -> Result<Self, ParameterError> {
        crate::error::check(
            "reflection coefficient",
            coefficient,
            "a reflection coefficient Rt in [-1, 1]",
            |r| r >= -T::one() && r <= T::one(),
        )?;
        Ok(Self::Reflection {
            coefficient,
            reference: None,
        })
    }

    /// Checks the values it holds: constants finite, reference states of
    /// positive area. `name` is the end's name in the error.
    pub fn check_values(&self, name: &'static str) -> Result<(), ParameterError> {
        use crate::error::check;
        if let Self::Flow(Waveform::Constant(q))
        | Self::PoiseuillePeakVelocity(Waveform::Constant(q))
        | Self::Pressure(Waveform::Constant(q)) = self
        {
            check(name, *q, "a finite boundary value", |_| true)?;
        }
        if let Self::NonReflectingAbout(r) = self {
            let what = "a reference state with positive, finite area and finite flow";
            check(name, r[0], what, |a| a > T::zero())?;
            check(name, r[1], what, |_| true)?;
        }
        Ok(())
    }
}

impl<T: Real, M: Model<T>> EndCondition<T, M> for BoundaryCondition<T> {
    fn validate(&self, name: &'static str) -> Result<(), ParameterError> {
        self.check_values(name)
    }

    fn period(&self) -> Option<T> {
        match self {
            Self::Flow(w) | Self::PoiseuillePeakVelocity(w) | Self::Pressure(w) => w.period(),
            _ => None,
        }
    }

    fn initialize(&mut self, _model: &M, end: &EndContext<'_, T, M::Point>, _aux: &mut [T]) {
        match self {
            Self::NonReflecting => *self = Self::NonReflectingAbout(end.interior),
            Self::Reflection { reference, .. } if reference.is_none() => {
                *reference = Some(end.interior);
            }
            _ => {}
        }
    }

    fn exterior(
        &self,
        model: &M,
        end: &EndContext<'_, T, M::Point>,
        _aux: &[T],
    ) -> Result<EndState<T>, NumericsError> {
        let p = end.point;
        let family = incoming_family(end.side);
        let t = end.t;
        match self {
            Self::NonReflecting | Self::NonReflectingAbout(_) => {
                subsonic(model, end)?;
                // Outgoing invariant from the interior, incoming invariant of
                // the reference state: u_b is where the incoming-family
                // curve through u_i meets the outgoing-family curve through
                // the reference.
                let reference = match self {
                    Self::NonReflectingAbout(r) => *r,
                    _ => State::new(model.reference_area(p), T::zero()),
                };
                let out = 1 - family;
                let state = solve_on_curve(
                    model,
                    family,
                    &end.interior,
                    p,
                    |u| u[1] - curve_to_area(model, out, &reference, u[0], p)[1],
                    |u| {
                        let v = curve_to_area(model, out, &reference, u[0], p);
                        eigenvalue(model, family, u[0], u[1], p)
                            - eigenvalue(model, out, v[0], v[1], p)
                    },
                )
                .ok_or_else(|| fail(t, end.z, "no non-reflecting boundary state found"))?;
                admissible(model, end, state)
            }
            Self::ExteriorState(f) => {
                let state = f(t);
                admissible(model, end, state)?;
                Ok(EndState {
                    exterior: state,
                    flux: EndFlux::Numerical,
                })
            }
            Self::Flow(w) => state_with_flow(model, end, w.at(t)),
            Self::PoiseuillePeakVelocity(w) => {
                let q = model.reference_area(p) * w.at(t) * T::of(0.5);
                state_with_flow(model, end, q)
            }
            Self::Pressure(w) => state_on_pressure_line(model, end, w.at(t), T::zero()),
            Self::Reflection {
                coefficient,
                reference,
            } => {
                let r = reference.unwrap_or_else(|| State::new(model.reference_area(p), T::zero()));
                let rt = *coefficient;
                if rt == T::one() {
                    return state_with_flow(model, end, r[1]);
                }
                let p_ref = model.pressure(&r, p);
                // Z0 = ρ c/A with c^2 = (A/ρ) ∂p/∂A: Z0 = sqrt(ρ ∂p/∂A / A)
                let z0 = (model.density() * model.pressure_gradient(&r, p)[0] / r[0]).sqrt();
                let resistance = z0 * (T::one() + rt) / (T::one() - rt);
                let q_out_ref = outward_sign::<T>(end.side) * r[1];
                state_on_pressure_line(model, end, p_ref - resistance * q_out_ref, resistance)
            }
        }
    }
}
