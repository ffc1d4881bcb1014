//! The coupling of two elements across a breakpoint: a mesh node where the
//! law's coefficients jump ([`BalanceLaw::breakpoints`]), e.g. a step in the
//! reference radius of a vessel or the edge of a stiffer segment.
//!
//! A jump of the coefficients makes the source singular at the node, and
//! a flux of the traces taken on either side alone is not consistent. The
//! node is coupled as a generalised hydrostatic reconstruction (Audusse et
//! al. 2004; Castro & Parés 2020): the left trace u_L is carried to the
//! right side of the node along the law's steady state through it,
//!
//!   ũ_L = u*(z+; θ(u_L), q),  the member with u_L's parameter at z-,
//!
//! the numerical flux is formed at z+ between ũ_L and u_R, and the left
//! element receives it plus the jump of the balanced flux along the member,
//!
//!   F*_R = F*(ũ_L, u_R; z+),   F*_L = F*_R + F_eq(u_L; z-) - F_eq(ũ_L; z+),
//!
//! which is the integral of the singular source across the node. If u_L
//! and u_R lie on one steady state, ũ_L = u_R and both sides receive their
//! own physical flux: steady states of the family pass the node exactly.
//! The first component (the members' second component is its flux) has
//! the same flux on both sides, so it is conserved. Where the member
//! through u_L does not reach z+ (for a vessel: a flow that would choke
//! in the narrower side) the right trace is carried to z- instead.
//!
//! The members carry the second component of the trace: the moving
//! members of the family where the law has them
//! ([`BalanceLaw::has_moving_equilibria`]; for a vessel, Bernoulli's total
//! pressure and the flow are continuous, the inviscid junction condition),
//! otherwise the member at rest with the trace's second component kept
//! (for a vessel, static pressure continuous).
//!
//! A gradient-dependent source's jump term is formed at the common point
//! between the carried and the other trace.
//!
//! May import: the scalar, [`crate::error`] and the other numerics modules.

use crate::Real;
use crate::numerics::flux::NumericalFlux;
use crate::numerics::law::{BalanceLaw, State, jump_term};

/// What the two elements at a breakpoint receive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Coupling<T> {
    /// The flux the left element sees at its right end.
    pub left_flux: State<T>,
    /// The flux the right element sees at its left end.
    pub right_flux: State<T>,
    /// The jump term N(ū) (u_R - u_L)/2 at the common point (zero unless the
    /// law's source reads gradients).
    pub jump: State<T>,
    /// The largest wave speed of the traces.
    pub speed: T,
}

/// The state `u` at the point `from` carried to the point `to` along the
/// member of the law's family through it (see the module docs); `None`
/// where the family has no such member.
pub(crate) fn carry<T: Real, L: BalanceLaw<T>>(
    law: &L,
    u: &State<T>,
    from: &L::Point,
    to: &L::Point,
) -> Option<State<T>> {
    if law.has_moving_equilibria() {
        let theta = law.equilibrium_parameter(u, from)?;
        let (carried, _) = law.equilibrium(theta, u[1], to)?;
        Some(carried)
    } else {
        let theta = law.equilibrium_parameter(&State::new(u[0], T::zero()), from)?;
        let (carried, _) = law.equilibrium(theta, T::zero(), to)?;
        Some(State::new(carried[0], u[1]))
    }
}

/// The coupling of the traces `left` (at the point `left_point`, the limit
/// from the left) and `right` (at `right_point`) across a breakpoint;
/// `None` if neither trace can be carried to the other side.
pub(crate) fn couple<T: Real, L: BalanceLaw<T>, F: NumericalFlux<T, L>>(
    law: &L,
    flux: &F,
    left: &State<T>,
    right: &State<T>,
    [left_point, right_point]: [&L::Point; 2],
) -> Option<Coupling<T>> {
    let balanced =
        |u: &State<T>, p: &L::Point| law.equilibrium_flux_and_source(u, &State::zeros(), p).0;
    let jump = |minus: &State<T>, plus: &State<T>, p: &L::Point| {
        if law.source_uses_gradient() {
            jump_term(law, minus, plus, p)
        } else {
            State::zeros()
        }
    };
    let speed = |u: &State<T>, p: &L::Point| {
        let [a, b] = law.eigenvalues(u, p);
        a.abs().max(b.abs())
    };
    let own = speed(left, left_point).max(speed(right, right_point));
    if let Some(carried) = carry(law, left, left_point, right_point) {
        let (right_flux, s) = flux.flux(law, &carried, right, right_point);
        let left_flux = right_flux + balanced(left, left_point) - balanced(&carried, right_point);
        return Some(Coupling {
            left_flux,
            right_flux,
            jump: jump(&carried, right, right_point),
            speed: s.max(own),
        });
    }
    let carried = carry(law, right, right_point, left_point)?;
    let (left_flux, s) = flux.flux(law, left, &carried, left_point);
    let right_flux = left_flux + balanced(right, right_point) - balanced(&carried, left_point);
    Some(Coupling {
        left_flux,
        right_flux,
        jump: jump(left, &carried, left_point),
        speed: s.max(own),
    })
}
