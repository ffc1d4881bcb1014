//! The well-balanced option of the DG discretisation: steady states of a
//! balance law's family ([`BalanceLaw::equilibrium`]) are preserved to
//! round-off, at every polynomial degree.
//!
//! A plain DG scheme leaves, for a steady state u* that is not a
//! polynomial, the residual of its projection: the flux divergence and the
//! source no longer cancel, and spurious flows start where the
//! coefficients vary fast (a stenosis). The well-balanced scheme removes
//! that residual element by element (a fluctuation form, after Castro &
//! Parés 2020 and, for blood flow, Müller, Parés & Toro 2013):
//!
//! 1. in every element e the member u*_e = u*(z; θ_e, q_e) of the family
//!    is fitted whose projection w_e has the element mean of the
//!    solution's first component, with q_e = 0 ([`Scheme::WellBalanced`]:
//!    for a vessel, the state at rest with the same volume) or q_e the
//!    element mean of the second ([`Scheme::WellBalancedMoving`]: the
//!    steady flow with the same volume and flow);
//! 2. interface fluxes and end conditions see the traces
//!    u_h + (u*_e - w_e), i.e. the exact member plus the fluctuation;
//! 3. the element residual is that of u_h minus that of the member:
//!
//!      ∫ (F(u_h) - F(w_e)) ∂z φ_j + ∫ (S(u_h) - S(w_e)) φ_j
//!      - (F* - F(u*_e)) φ_j at both ends.
//!
//! The scheme's solution is u_h + (u*_e - w_e) (what the DG operator's
//! `state_in` and the solvers' sampling return): exact for members.
//!
//! If u_h is the projection of a member, every element fits that member,
//! each difference vanishes and the reconstructed traces of neighbours
//! agree, so the numerical flux returns the physical one: the state stays
//! steady to round-off. What is subtracted is the member's own residual,
//! which tends to zero with h as fast as the scheme's truncation error (of
//! the balance the members satisfy,
//! [`BalanceLaw::equilibrium_flux_and_source`]), so order and conservation
//! of the first component (whose flux is the same on both sides of every
//! interface) are kept.
//!
//! May import: the scalar, [`crate::error`] and the other numerics modules.

use crate::Real;
use crate::error::NumericsError;
use crate::numerics::basis::ReferenceElement;
use crate::numerics::law::{BalanceLaw, State, difference_step};
use nalgebra::Matrix2;

/// The space discretisation: the plain DG scheme or its well-balanced form.
///
/// ```
/// use bloodflow1d::numerics::well_balanced::Scheme;
/// let s: Scheme = "well-balanced".parse()?;
/// assert_eq!(s, Scheme::WellBalanced);
/// assert_eq!(Scheme::default().name(), "plain");
/// # Ok::<(), bloodflow1d::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Scheme {
    /// The plain DG scheme (the paper's).
    #[default]
    Plain,
    /// Steady states of the law's family at rest preserved to round-off
    /// (see the [module docs](self)); for the blood-flow models, every state
    /// at rest ("man at eternal rest").
    WellBalanced,
    /// The law's moving steady states too: each element fits the member
    /// with its mean flow; for the blood-flow models, every inviscid steady
    /// flow of the classical model ("living man"), with the states at rest
    /// among them.
    WellBalancedMoving,
}

impl Scheme {
    /// Every scheme, in the order of [`Scheme::name`]'s list.
    pub const ALL: [Scheme; 3] = [
        Scheme::Plain,
        Scheme::WellBalanced,
        Scheme::WellBalancedMoving,
    ];

    /// The name used on command lines and in output.
    pub fn name(self) -> &'static str {
        match self {
            Self::Plain => "plain",
            Self::WellBalanced => "well-balanced",
            Self::WellBalancedMoving => "well-balanced-moving",
        }
    }
}

impl core::str::FromStr for Scheme {
    type Err = crate::Error;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        crate::error::parse_name(s, &Self::ALL, Self::name, "scheme")
    }
}

/// Iterations allowed to fit an element's member.
const FIT_ITERATIONS: usize = 50;

/// The most quadrature points of an element ([`crate::solver::builder`]
/// refuses more).
pub(crate) const MAX_POINTS: usize = 64;

/// One element as the fit sees it.
#[derive(Clone, Copy)]
pub(crate) struct ElementData<'a, T, P> {
    pub element: &'a ReferenceElement<T>,
    /// The law's coefficients at the element's quadrature points.
    pub points: &'a [P],
    /// ... and at its two ends.
    pub ends: [&'a P; 2],
    /// 2/h.
    pub inv_half_width: T,
    /// The middle of the element (for error messages).
    pub z: T,
    /// Whether the law's source reads gradients (then ∂z w_e is formed).
    pub gradients: bool,
    /// The members' flow q (0 for the states at rest).
    pub flow: T,
}

/// The member fitted to one element.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Member<T> {
    /// θ_e.
    pub theta: T,
    /// d(element mean of the member's first component)/dθ at θ_e.
    pub slope: T,
    /// F(u*_e) at the left and right end.
    pub end_flux: [State<T>; 2],
    /// u*_e - w_e there (added to the traces).
    pub offset: [State<T>; 2],
}

impl<T: Real> Member<T> {
    /// A member not fitted yet (its slope is zero).
    fn unfitted() -> Self {
        Self {
            theta: T::zero(),
            slope: T::zero(),
            end_flux: [State::zeros(); 2],
            offset: [State::zeros(); 2],
        }
    }

    /// θ as the start of the next fit, if this member was fitted.
    pub fn guess(&self) -> Option<T> {
        (self.slope != T::zero()).then_some(self.theta)
    }
}

/// The member θ at the element's quadrature points into `values`, with
/// the element mean of its first component and that mean's θ-derivative;
/// `None` where θ has no member.
#[inline(always)]
fn member_values<T: Real, L: BalanceLaw<T>>(
    law: &L,
    d: &ElementData<'_, T, L::Point>,
    theta: T,
    values: &mut [State<T>],
) -> Option<(T, T)> {
    let m = d.element.modes();
    let half = T::of(0.5);
    let (mut g, mut dg) = (T::zero(), T::zero());
    for (q, (p, v)) in d.points.iter().zip(values.iter_mut()).enumerate() {
        let (s, ds) = law.equilibrium(theta, d.flow, p)?;
        *v = s;
        let w = d.element.w_phi[q * m] * half;
        g += s[0] * w;
        dg += ds[0] * w;
    }
    Some((g, dg))
}

/// The member θ projected onto the element: w_e and ∂z w_e at the
/// quadrature points into `states` and `gradients` (zero unless the law
/// reads gradients), and its end data; `None` where θ has no member.
/// `slope` is returned as zero (the fit fills it).
pub(crate) fn project_member<T: Real, L: BalanceLaw<T>>(
    law: &L,
    d: &ElementData<'_, T, L::Point>,
    theta: T,
    states: &mut [State<T>],
    gradients: &mut [State<T>],
) -> Option<Member<T>> {
    member_values(law, d, theta, states)?;
    project_values(law, d, theta, states, gradients)
}

/// [`project_member`] from the member's values at the quadrature points,
/// given in `states` (and replaced there by the projection's).
#[inline(always)]
fn project_values<T: Real, L: BalanceLaw<T>>(
    law: &L,
    d: &ElementData<'_, T, L::Point>,
    theta: T,
    states: &mut [State<T>],
    gradients: &mut [State<T>],
) -> Option<Member<T>> {
    let e_ref = d.element;
    let (m, nq) = (e_ref.modes(), e_ref.points());
    // the coefficients, formed as the initial projection forms them
    let mut c = [State::<T>::zeros(); crate::numerics::basis::MAX_DEGREE + 1];
    for (q, s) in states.iter().enumerate().take(nq) {
        for (j, cj) in c.iter_mut().enumerate().take(m) {
            *cj += s * e_ref.projection_weight(q, j);
        }
    }
    let c = &c[..m];
    for q in 0..nq {
        let (mut v, mut g) = (State::zeros(), State::zeros());
        for (j, cj) in c.iter().enumerate() {
            v += cj * e_ref.phi[q * m + j];
            g += cj * e_ref.dphi[q * m + j];
        }
        states[q] = v;
        gradients[q] = if d.gradients {
            g * d.inv_half_width
        } else {
            State::zeros()
        };
    }
    let (mut left, mut right) = (State::zeros(), State::zeros());
    for (j, cj) in c.iter().enumerate() {
        right += cj;
        if j % 2 == 0 {
            left += cj;
        } else {
            left -= cj;
        }
    }
    let mut member = Member {
        theta,
        ..Member::unfitted()
    };
    for (k, trace) in [left, right].into_iter().enumerate() {
        let (exact, _) = law.equilibrium(theta, d.flow, d.ends[k])?;
        member.end_flux[k] = law
            .equilibrium_flux_and_source(&exact, &State::zeros(), d.ends[k])
            .0;
        member.offset[k] = exact - trace;
    }
    Some(member)
}

/// The member whose element mean of the first component is that of `mean`
/// (Newton's method from `guess`, or from the member through the mean
/// state, halving its step while a trial θ has no member), projected as
/// [`project_member`] does. The fit stops once the Newton step is below
/// round-off, at the last θ evaluated.
#[inline(always)]
pub(crate) fn fit_member<T: Real, L: BalanceLaw<T>>(
    law: &L,
    d: &ElementData<'_, T, L::Point>,
    t: T,
    mean: State<T>,
    guess: Option<T>,
    states: &mut [State<T>],
    gradients: &mut [State<T>],
) -> Result<Member<T>, NumericsError> {
    let fail = |reason: &str| NumericsError::Equilibrium {
        t: t.as_f64(),
        z: d.z.as_f64(),
        mean: [mean[0].as_f64(), mean[1].as_f64()],
        reason: reason.to_string(),
    };
    let nq = d.points.len();
    let half = T::of(0.5);
    let target = mean[0];
    let start = State::new(target, T::zero());
    let from_mean = || law.equilibrium_parameter(&start, &d.points[nq / 2]);
    let tolerance = T::of(4.0) * T::epsilon();
    let from_guess = guess.and_then(|theta| Some((theta, member_values(law, d, theta, states)?)));
    let (mut theta, (mut g, mut dg)) = match from_guess {
        Some(start) => start,
        None => {
            let theta =
                from_mean().ok_or_else(|| fail("the law has no family of steady states"))?;
            let values = member_values(law, d, theta, states)
                .ok_or_else(|| fail("no member of the family through the element's mean"))?;
            (theta, values)
        }
    };
    // the residual of the last iterate: when members are themselves solved
    // iteratively their means carry round-off, and the fit stops at that
    // floor once the residual stops falling
    let mut last = T::infinity();
    for _ in 0..FIT_ITERATIONS {
        if !(dg.abs() > T::zero() && dg.is_finite()) {
            return Err(fail("the member's mean does not depend on its parameter"));
        }
        let step = (g - target) / dg;
        let residual = (g - target).abs();
        let at_floor = residual >= last && residual <= T::of(64.0) * T::epsilon() * target.abs();
        last = residual;
        if step.abs() <= tolerance * (target / dg).abs() || at_floor {
            let mut member = project_values(law, d, theta, states, gradients)
                .ok_or_else(|| fail("the fitted member does not reach the element's ends"))?;
            member.slope = dg;
            return Ok(member);
        }
        let mut trial = step;
        let mut next = None;
        for _ in 0..60 {
            if let Some(v) = member_values(law, d, theta - trial, states) {
                next = Some(v);
                break;
            }
            trial *= half;
        }
        (g, dg) = next.ok_or_else(|| fail("every trial member left the family"))?;
        theta -= trial;
    }
    Err(fail("the fit of the element's member did not converge"))
}

/// u*_e - w_e and its z-derivative at the reference coordinate ξ of the
/// element (left end `left`, so z = left + (ξ + 1)/(2/h)): what the
/// well-balanced representation adds to u_h there. ∂z u*_e is a central
/// difference inside the element. `None` where θ has no member.
pub(crate) fn member_offset_at<T: Real, L: BalanceLaw<T>>(
    law: &L,
    d: &ElementData<'_, T, L::Point>,
    theta: T,
    left: T,
    xi: T,
) -> Option<(State<T>, State<T>)> {
    let e_ref = d.element;
    let (m, nq) = (e_ref.modes(), e_ref.points());
    let mut values = [State::<T>::zeros(); MAX_POINTS];
    member_values(law, d, theta, &mut values[..nq])?;
    let (p, dp) = crate::numerics::basis::legendre(e_ref.degree, xi.as_f64());
    let (mut w, mut dw) = (State::zeros(), State::zeros());
    for j in 0..m {
        let mut c = State::zeros();
        for (q, v) in values[..nq].iter().enumerate() {
            c += v * e_ref.projection_weight(q, j);
        }
        w += c * T::of(p[j]);
        dw += c * T::of(dp[j]);
    }
    let width = (T::one() + T::one()) / d.inv_half_width;
    let right = left + width;
    let z = left + (xi + T::one()) / d.inv_half_width;
    // at the element's ends its own end points: there the coefficients
    // may jump (a breakpoint), and the element sees its own side
    let exact = |z: T| {
        let member = if z == left {
            law.equilibrium(theta, d.flow, d.ends[0])
        } else if z == right {
            law.equilibrium(theta, d.flow, d.ends[1])
        } else {
            law.equilibrium(theta, d.flow, &law.point(z))
        };
        member.map(|(u, _)| u)
    };
    let delta = T::difference_step() * width;
    let (lo, hi) = ((z - delta).max(left), (z + delta).min(right));
    let slope = (exact(hi)? - exact(lo)?) / (hi - lo);
    Some((exact(z)? - w, slope - dw * d.inv_half_width))
}

/// How the fitted member of an element moves with the element means of
/// both components (the mean of the second matters only for moving
/// members, `moving`): d(offsets)/d(means) at the two ends into `offset`
/// and d(member residual)/d(means) into `residual` (m entries), each a
/// matrix whose columns are the two means; by central differences of
/// refitted members.
#[allow(clippy::too_many_arguments)]
pub(crate) fn member_slopes<T: Real, L: BalanceLaw<T>>(
    law: &L,
    d: &ElementData<'_, T, L::Point>,
    t: T,
    mean: State<T>,
    member: &Member<T>,
    moving: bool,
    offset: &mut [Matrix2<T>; 2],
    residual: &mut [Matrix2<T>],
) -> Result<(), NumericsError> {
    let m = residual.len();
    let nq = d.points.len();
    let mut states = [State::<T>::zeros(); MAX_POINTS];
    let mut gradients = [State::<T>::zeros(); MAX_POINTS];
    let mut sides = [[State::<T>::zeros(); crate::numerics::basis::MAX_DEGREE + 1]; 2];
    *offset = [Matrix2::zeros(); 2];
    residual.iter_mut().for_each(|r| *r = Matrix2::zeros());
    for col in 0..if moving { 2 } else { 1 } {
        let h = difference_step(&mean, col);
        let mut offsets = [[State::<T>::zeros(); 2]; 2];
        for (side, sign) in [T::one(), -T::one()].into_iter().enumerate() {
            let mut shifted = mean;
            shifted[col] += sign * h;
            let ds = ElementData {
                flow: if moving { shifted[1] } else { d.flow },
                ..*d
            };
            let fitted = fit_member(
                law,
                &ds,
                t,
                shifted,
                Some(member.theta),
                &mut states[..nq],
                &mut gradients[..nq],
            )?;
            offsets[side] = fitted.offset;
            if m == 0 {
                continue;
            }
            member_residual(law, &ds, fitted.theta, &mut sides[side][..m]).ok_or_else(|| {
                NumericsError::Equilibrium {
                    t: t.as_f64(),
                    z: d.z.as_f64(),
                    mean: [mean[0].as_f64(), mean[1].as_f64()],
                    reason: "a neighbouring member of the family is missing".into(),
                }
            })?;
        }
        let scale = T::one() / (h + h);
        for k in 0..2 {
            let v = (offsets[0][k] - offsets[1][k]) * scale;
            offset[k].set_column(col, &v);
        }
        for (j, r) in residual.iter_mut().enumerate() {
            let v = (sides[0][j] - sides[1][j]) * scale;
            r.set_column(col, &v);
        }
    }
    Ok(())
}

/// The member's own residual, the part the well-balanced scheme subtracts
/// from an element's residual (before the mass matrix), with the flux and
/// source its members balance ([`BalanceLaw::equilibrium_flux_and_source`]):
/// Σ_q w_q (F(w) ∂ξ φ_j + (h/2) S(w) φ_j) - F(u*(right)) + (-1)^j F(u*(left)),
/// for the member θ; `None` where θ has no member.
pub(crate) fn member_residual<T: Real, L: BalanceLaw<T>>(
    law: &L,
    d: &ElementData<'_, T, L::Point>,
    theta: T,
    residual: &mut [State<T>],
) -> Option<Member<T>> {
    let e_ref = d.element;
    let (m, nq) = (e_ref.modes(), e_ref.points());
    let mut states = [State::<T>::zeros(); MAX_POINTS];
    let mut gradients = [State::<T>::zeros(); MAX_POINTS];
    let member = project_member(law, d, theta, &mut states[..nq], &mut gradients[..nq])?;
    let h2 = T::one() / d.inv_half_width;
    for (j, r) in residual.iter_mut().enumerate().take(m) {
        *r = -member.end_flux[1];
        if j % 2 == 0 {
            *r += member.end_flux[0];
        } else {
            *r -= member.end_flux[0];
        }
    }
    for q in 0..nq {
        let (f, s) = law.equilibrium_flux_and_source(&states[q], &gradients[q], &d.points[q]);
        for (j, r) in residual.iter_mut().enumerate().take(m) {
            *r += f * e_ref.w_dphi[q * m + j] + s * (e_ref.w_phi[q * m + j] * h2);
        }
    }
    Some(member)
}

/// The fitted members of every element, their projections at the
/// quadrature points and the law's flux and source there.
#[derive(Debug, Clone)]
pub(crate) struct Equilibria<T> {
    /// The member of each element.
    pub members: Vec<Member<T>>,
    /// w_e and ∂z w_e at the quadrature points, and the law's flux and
    /// source there, [e * n_q + q].
    pub states: Vec<State<T>>,
    pub gradients: Vec<State<T>>,
    pub fluxes: Vec<State<T>>,
    pub sources: Vec<State<T>>,
    /// For the Jacobian: d(member residual)/d(element means), [e * m + j],
    /// and the same of the offsets (columns: the two means).
    pub residual_slope: Vec<Matrix2<T>>,
    pub offset_slope: Vec<[Matrix2<T>; 2]>,
    /// Whether the members move (their flow is the element mean of the
    /// second component) or are at rest.
    pub moving: bool,
}

impl<T: Real> Equilibria<T> {
    /// Scratch for `ne` elements with `nq` quadrature points and `m` modes
    /// each, for moving members or members at rest.
    pub fn new(ne: usize, nq: usize, m: usize, moving: bool) -> Self {
        let zero = State::zeros();
        Self {
            members: vec![Member::unfitted(); ne],
            states: vec![zero; ne * nq],
            gradients: vec![zero; ne * nq],
            fluxes: vec![zero; ne * nq],
            sources: vec![zero; ne * nq],
            residual_slope: vec![Matrix2::zeros(); ne * m],
            offset_slope: vec![[Matrix2::zeros(); 2]; ne],
            moving,
        }
    }
}
