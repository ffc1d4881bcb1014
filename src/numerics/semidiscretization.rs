//! One domain's semi-discretisation as a value: the DG operator, the
//! conditions at its two ends and the auxiliary unknowns they own, laid out
//! in one state vector that the time integrators advance and the steady
//! Newton solver solves.
//!
//! The state vector holds, in order:
//!
//! 1. the DG coefficients;
//! 2. the state-kind auxiliary unknowns of the left end, then of the right
//!    end (each in the order its [`EndCondition::auxiliary`] lists them);
//! 3. the running integrals: for each end (left first) the two components
//!    of ∫ F* dt through it, named `"flux_integral_0"` and
//!    `"flux_integral_1"` (component 0 of a blood-flow model is the volume
//!    that passed), then the end's own integral-kind unknowns.
//!
//! Items 1 and 2 are the steady unknowns ([`SteadyProblem::steady_len`]);
//! the integrals grow in a steady state and are left out of a steady solve.
//! Look unknowns up by name with [`DgSemidiscretization::auxiliary_index`].
//!
//! May import: the scalar, [`crate::error`] and the other numerics modules.

use crate::Real;
use crate::error::{Error, NumericsError};
use crate::numerics::dg::DgOperator;
use crate::numerics::ends::{AuxiliaryKind, EndCondition, EndContext, EndState, EndValue, Side};
use crate::numerics::flux::NumericalFlux;
use crate::numerics::law::{BalanceLaw, State, difference_step};
use crate::numerics::newton::{SteadyProblem, steady_residual};
use crate::numerics::source::SourceDiscretization;
use crate::numerics::time::SemiDiscretization;

/// Names of the two running integrals of the end flux at each end.
pub const FLUX_INTEGRALS: [&str; 2] = ["flux_integral_0", "flux_integral_1"];

/// Where one auxiliary unknown sits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AuxiliarySlot {
    /// The end that owns it.
    pub side: Side,
    /// Its name.
    pub name: &'static str,
    /// State variable or running integral.
    pub kind: AuxiliaryKind,
    /// Its index in the state vector.
    pub index: usize,
}

/// The unknowns of one end: indices of its own auxiliary unknowns (in its
/// declared order) and of its two flux integrals, with scratch for one
/// stage's values and rates (two of each, for central differences).
#[derive(Debug, Clone, Default)]
struct EndSlots<T> {
    own: Vec<usize>,
    integrals: [usize; 2],
    values: [Vec<T>; 2],
    rates: [Vec<T>; 2],
    /// The end's relaxation time at the last stage, if it has one.
    relaxation: Option<T>,
}

/// A DG operator with the conditions at its two ends (see the
/// [module docs](self)).
pub struct DgSemidiscretization<T: Real, L: BalanceLaw<T>, F, S, E = Box<dyn EndCondition<T, L>>> {
    operator: DgOperator<T, L, F, S>,
    ends: [E; 2],
    slots: [EndSlots<T>; 2],
    layout: Vec<AuxiliarySlot>,
    steady_len: usize,
}

impl<T, L, F, S, E> DgSemidiscretization<T, L, F, S, E>
where
    T: Real,
    L: BalanceLaw<T>,
    F: NumericalFlux<T, L>,
    S: SourceDiscretization<T, L>,
    E: EndCondition<T, L>,
{
    /// Joins an operator and its two end conditions. The auxiliary unknowns
    /// are laid out but not initialised: call
    /// [`DgSemidiscretization::initialize_ends`] with the initial state.
    ///
    /// Fails if an end declares two auxiliary unknowns of one name, one named
    /// like a flux integral ([`FLUX_INTEGRALS`]), or one with a scale that is
    /// not positive and finite.
    pub fn new(operator: DgOperator<T, L, F, S>, left: E, right: E) -> Result<Self, Error> {
        let mut s = Self {
            operator,
            ends: [left, right],
            slots: Default::default(),
            layout: Vec::new(),
            steady_len: 0,
        };
        s.lay_out()?;
        Ok(s)
    }

    fn check_declarations(&self) -> Result<(), Error> {
        for (end, side) in self.ends.iter().zip(Side::BOTH) {
            let declared = end.auxiliary();
            for (i, a) in declared.iter().enumerate() {
                if FLUX_INTEGRALS.contains(&a.name)
                    || declared[..i].iter().any(|b| b.name == a.name)
                {
                    return Err(Error::Configuration(format!(
                        "the {} condition declares the auxiliary unknown `{}` twice or \
                         under a reserved name",
                        side.name(),
                        a.name
                    )));
                }
                if !(a.scale > T::zero() && a.scale.is_finite()) {
                    return Err(Error::Configuration(format!(
                        "the {} condition gives the auxiliary unknown `{}` the scale {:e}; \
                         expected a positive, finite typical magnitude",
                        side.name(),
                        a.name,
                        a.scale.as_f64()
                    )));
                }
            }
        }
        Ok(())
    }

    /// Assigns every auxiliary unknown its index (see the [module docs](self)).
    fn lay_out(&mut self) -> Result<(), Error> {
        self.check_declarations()?;
        let mut next = self.operator.coefficients();
        self.layout.clear();
        for (slots, end) in self.slots.iter_mut().zip(&self.ends) {
            let n = end.auxiliary().len();
            slots.own = vec![0; n];
            slots.values = [vec![T::zero(); n], vec![T::zero(); n]];
            slots.rates = [vec![T::zero(); n], vec![T::zero(); n]];
        }
        for kind in [AuxiliaryKind::State, AuxiliaryKind::Integral] {
            for (k, side) in Side::BOTH.into_iter().enumerate() {
                let place = |name, index| AuxiliarySlot {
                    side,
                    name,
                    kind,
                    index,
                };
                if kind == AuxiliaryKind::Integral {
                    for (c, name) in FLUX_INTEGRALS.into_iter().enumerate() {
                        self.slots[k].integrals[c] = next;
                        self.layout.push(place(name, next));
                        next += 1;
                    }
                }
                for (a, declared) in self.ends[k].auxiliary().iter().enumerate() {
                    if declared.kind == kind {
                        self.slots[k].own[a] = next;
                        self.layout.push(place(declared.name, next));
                        next += 1;
                    }
                }
            }
            if kind == AuxiliaryKind::State {
                self.steady_len = next;
            }
        }
        Ok(())
    }

    /// Initialises the auxiliary unknowns of both ends in `u` (a state
    /// vector of [`SemiDiscretization::len`] entries whose coefficients are
    /// the initial state): zero, then whatever each end's
    /// [`EndCondition::initialize`] sets from the initial trace. The flux
    /// integrals start at zero.
    pub fn initialize_ends(&mut self, t: T, u: &mut [T]) {
        for side in Side::BOTH {
            self.initialize_end(side, t, u);
        }
    }

    fn initialize_end(&mut self, side: Side, t: T, u: &mut [T]) {
        let k = side as usize;
        let ctx = self
            .operator
            .end_context(side, t, self.operator.end_trace(side, u));
        let slots = &mut self.slots[k];
        let values = &mut slots.values[0];
        values.iter_mut().for_each(|v| *v = T::zero());
        self.ends[k].initialize(self.operator.law(), &ctx, values);
        for (&i, &v) in slots.own.iter().zip(values.iter()) {
            u[i] = v;
        }
        for i in slots.integrals {
            u[i] = T::zero();
        }
    }

    /// An error unless a freshly initialised state vector `u` can be
    /// marched: every auxiliary unknown finite
    /// ([`Error::InvalidEndStart`]), and no end relaxing so fast that it
    /// would cut the waves' step by more than
    /// [`STIFF_END_RATIO`](crate::solver::limits::STIFF_END_RATIO)
    /// ([`Error::StiffEnd`]).
    pub fn check_start(&self, t: T, u: &[T]) -> Result<(), Error> {
        for s in &self.layout {
            if !u[s.index].is_finite() {
                return Err(Error::InvalidEndStart {
                    side: s.side.name(),
                    unknown: s.name.to_string(),
                    value: u[s.index].as_f64(),
                });
            }
        }
        let op = &self.operator;
        let speed = op.fastest_end_state(u).map_or(T::zero(), |(_, _, s)| s);
        // both steps scale with the CFL number: compare them at 1
        let wave_step = op.stable_time_step(T::one(), speed);
        for (k, side) in Side::BOTH.into_iter().enumerate() {
            let ctx = op.end_context(side, t, op.end_trace(side, u));
            let aux: Vec<T> = self.slots[k].own.iter().map(|&i| u[i]).collect();
            let Some(tau) = self.ends[k].relaxation_time(op.law(), &ctx, &aux) else {
                continue;
            };
            let capped = T::of(2.0) * tau;
            if capped < T::of(crate::solver::limits::STIFF_END_RATIO) * wave_step {
                return Err(Error::StiffEnd {
                    side: side.name(),
                    relaxation_time: tau.as_f64(),
                    capped_step: capped.as_f64(),
                    wave_step: wave_step.as_f64(),
                });
            }
        }
        Ok(())
    }

    /// Replaces the condition at one end and lays the state vector out
    /// again: returns the new state vector, with the coefficients, the
    /// other end's unknowns and both ends' flux integrals of `u` carried
    /// over and the new end initialised from the current trace, and the
    /// condition replaced.
    pub fn replace_end(&mut self, side: Side, end: E, t: T, u: &[T]) -> Result<(Vec<T>, E), Error> {
        let keep: Vec<(Side, &'static str, T)> = self
            .layout
            .iter()
            .filter(|s| s.side != side || FLUX_INTEGRALS.contains(&s.name))
            .map(|s| (s.side, s.name, u[s.index]))
            .collect();
        let previous = std::mem::replace(&mut self.ends[side as usize], end);
        if let Err(e) = self.lay_out() {
            self.ends[side as usize] = previous;
            self.lay_out()?;
            return Err(e);
        }
        let n = self.operator.coefficients();
        let mut v = vec![T::zero(); self.len()];
        v[..n].copy_from_slice(&u[..n]);
        self.initialize_end(side, t, &mut v);
        for (s, name, x) in keep {
            if let Some(i) = self.auxiliary_index(s, name) {
                v[i] = x;
            }
        }
        Ok((v, previous))
    }

    /// The DG operator.
    pub fn operator(&self) -> &DgOperator<T, L, F, S> {
        &self.operator
    }

    /// The DG operator, mutably (to choose its instruction set, say).
    pub fn operator_mut(&mut self) -> &mut DgOperator<T, L, F, S> {
        &mut self.operator
    }

    /// The condition at one end.
    pub fn end(&self, side: Side) -> &E {
        &self.ends[side as usize]
    }

    /// Every auxiliary unknown with its place in the state vector, in
    /// state-vector order.
    pub fn auxiliary_slots(&self) -> &[AuxiliarySlot] {
        &self.layout
    }

    /// The index in the state vector of the auxiliary unknown `name` of
    /// the end on `side` (including the flux integrals, see
    /// [`FLUX_INTEGRALS`]).
    pub fn auxiliary_index(&self, side: Side, name: &str) -> Option<usize> {
        self.layout
            .iter()
            .find(|s| s.side == side && s.name == name)
            .map(|s| s.index)
    }

    /// The end value at `side` for the state vector `u` at time t: the
    /// exterior state the end condition supplies, the flux formed from it
    /// and the wave speed (allocates; for output).
    pub fn end_value(&self, side: Side, t: T, u: &[T]) -> Result<EndValue<T>, NumericsError> {
        let ctx = self
            .operator
            .end_context(side, t, self.operator.end_trace(side, u));
        let k = side as usize;
        let aux: Vec<T> = self.slots[k].own.iter().map(|&i| u[i]).collect();
        let state = self.ends[k].exterior(self.operator.law(), &ctx, &aux)?;
        Ok(self.operator.end_value(side, &ctx.interior, &state))
    }
}

impl<T, L, F, S, E> DgSemidiscretization<T, L, F, S, E>
where
    T: Real,
    L: BalanceLaw<T>,
    F: NumericalFlux<T, L>,
    S: SourceDiscretization<T, L>,
    E: EndCondition<T, L>,
{
    /// Phase 1 of a right-hand side split for coupling (a network solves
    /// its junctions between the phases): the end traces (at z = 0 and
    /// z = L) of the steady part `u` of a state vector (its first
    /// [`SteadyProblem::steady_len`] entries).
    pub fn traces(&mut self, t: T, u: &[T]) -> Result<(State<T>, State<T>), NumericsError> {
        self.operator.traces(t, u)
    }

    /// Phase 2: the rates of the steady unknowns into `du` (as long as `u`)
    /// and of the running integrals into `integrals` (the entries after
    /// the steady part, from index [`SteadyProblem::steady_len`] on), given
    /// the traces of phase 1. An end with a `supplied` state takes it
    /// instead of asking its condition (which is then never called: a
    /// [`SuppliedEnd`](crate::numerics::ends::SuppliedEnd) placeholder will
    /// do); its flux integrals are kept as for any end. Returns the largest
    /// wave speed.
    pub fn finish(
        &mut self,
        t: T,
        u: &[T],
        traces: (State<T>, State<T>),
        supplied: [Option<&EndState<T>>; 2],
        du: &mut [T],
        integrals: &mut [T],
    ) -> Result<T, NumericsError> {
        let n = self.steady_len;
        let mut values = [EndValue {
            flux: State::zeros(),
            exterior: State::zeros(),
            speed: T::zero(),
        }; 2];
        for (k, side) in Side::BOTH.into_iter().enumerate() {
            let interior = if k == 0 { traces.0 } else { traces.1 };
            let (op, end, slots) = (&self.operator, &self.ends[k], &mut self.slots[k]);
            let value = if let Some(state) = supplied[k] {
                op.end_value(side, &interior, state)
            } else {
                let ctx = op.end_context(side, t, interior);
                let (aux, rates) = (&mut slots.values[0], &mut slots.rates[0]);
                for (v, &i) in aux.iter_mut().zip(&slots.own) {
                    *v = stage_value(u, i);
                }
                let (value, _) = end_response(op, end, &ctx, aux, rates)?;
                slots.relaxation = end.relaxation_time(op.law(), &ctx, aux);
                for (a, (&i, &r)) in end
                    .auxiliary()
                    .iter()
                    .zip(slots.own.iter().zip(rates.iter()))
                {
                    if !r.is_finite() {
                        return Err(NumericsError::Boundary {
                            t: t.as_f64(),
                            z: ctx.z.as_f64(),
                            reason: format!(
                                "the rate of the {} unknown `{}` is not finite ({:e})",
                                side.name(),
                                a.name,
                                r.as_f64()
                            ),
                        });
                    }
                    if i < n {
                        du[i] = r;
                    } else {
                        integrals[i - n] = r;
                    }
                }
                value
            };
            integrals[slots.integrals[0] - n] = value.flux[0];
            integrals[slots.integrals[1] - n] = value.flux[1];
            values[k] = value;
        }
        self.operator.finish(t, u, &values[0], &values[1], du)
    }

    /// The Jacobian of [`SteadyProblem::jacobian_into`], leaving out the
    /// blocks of the ends marked in `skip` (ends whose state is supplied
    /// from outside, whose blocks the caller adds).
    pub fn jacobian_without_ends(
        &mut self,
        t: T,
        u: &[T],
        skip: [bool; 2],
        out: &mut Vec<(usize, usize, T)>,
    ) -> Result<(), NumericsError> {
        self.operator.jacobian_into(t, u, out)?;
        for side in Side::BOTH {
            if !skip[side as usize] {
                self.end_jacobian(side, t, u, out)?;
            }
        }
        Ok(())
    }

    /// The end block of one end: the lifted end flux and the end's
    /// auxiliary rates differentiated by central differences in the
    /// interior trace and in the end's state-kind auxiliary unknowns.
    fn end_jacobian(
        &mut self,
        side: Side,
        t: T,
        u: &[T],
        out: &mut Vec<(usize, usize, T)>,
    ) -> Result<(), NumericsError> {
        let op = &self.operator;
        let m = op.reference_element().modes();
        let k = side as usize;
        let (end, slots) = (&self.ends[k], &mut self.slots[k]);
        let e = op.end_element(side);
        let base = op.end_context(side, t, op.end_trace(side, u));
        let [plus, minus] = &mut slots.values;
        let [rp, rm] = &mut slots.rates;
        let own = &slots.own;
        let declared = end.auxiliary();
        // column `col`: a trace component (0, 1) or a state unknown (2 + a);
        // d(row)/d(column) for an end coefficient's row or an unknown's row
        let chain = op.end_trace_chain(side, u);
        let push = |out: &mut Vec<(usize, usize, T)>, col: usize, row: usize, d: T, w: T| {
            if col < 2 {
                for l in 0..m {
                    let c = op.coefficient_index(e, l, col);
                    out.push((row, c, d * w * op.end_trace_weight(side, l)));
                }
                if let Some(v) = chain {
                    // the well-balanced trace moves with the element means
                    for mean in 0..2 {
                        let c = op.coefficient_index(e, 0, mean);
                        out.push((row, c, d * w * v[(col, mean)]));
                    }
                }
            } else {
                out.push((row, own[col - 2], d * w));
            }
        };
        for col in 0..2 + own.len() {
            if col >= 2 && declared[col - 2].kind != AuxiliaryKind::State {
                continue;
            }
            for (a, &i) in own.iter().enumerate() {
                let v = stage_value(u, i);
                (plus[a], minus[a]) = (v, v);
            }
            let (mut up, mut down) = (base, base);
            let h = if col < 2 {
                let h = difference_step(&base.interior, col);
                up.interior[col] += h;
                down.interior[col] -= h;
                h
            } else {
                let a = col - 2;
                let h = T::difference_step() * plus[a].abs().max(declared[a].scale);
                plus[a] += h;
                minus[a] -= h;
                h
            };
            let (_, gp) = end_response(op, end, &up, plus, rp)?;
            let (_, gm) = end_response(op, end, &down, minus, rm)?;
            let dg = (gp - gm) / (h + h);
            for j in 0..m {
                let w = op.end_lift_weight(side, j);
                for v in 0..2 {
                    push(out, col, op.coefficient_index(e, j, v), dg[v], w);
                }
            }
            for (a, &row) in own.iter().enumerate() {
                if declared[a].kind == AuxiliaryKind::State {
                    push(out, col, row, (rp[a] - rm[a]) / (h + h), T::one());
                }
            }
        }
        Ok(())
    }
}

/// The stage value of an end's own unknown at index `i` of the state
/// vector, of which `u` is the steady part: running integrals (past it)
/// are not inputs of a stage and read zero.
fn stage_value<T: Real>(u: &[T], i: usize) -> T {
    u.get(i).copied().unwrap_or_else(T::zero)
}

/// What one stage needs from an end: the end value for the context `ctx`
/// and auxiliary values `aux`, with the lifted end flux, and the rates of
/// the end's own auxiliary unknowns in `rates` (the Jacobian differentiates
/// this).
fn end_response<T, L, F, S, E>(
    op: &DgOperator<T, L, F, S>,
    end: &E,
    ctx: &EndContext<'_, T, L::Point>,
    aux: &[T],
    rates: &mut [T],
) -> Result<(EndValue<T>, State<T>), NumericsError>
where
    T: Real,
    L: BalanceLaw<T>,
    F: NumericalFlux<T, L>,
    S: SourceDiscretization<T, L>,
    E: EndCondition<T, L>,
{
    let state = end.exterior(op.law(), ctx, aux)?;
    let value = op.end_value(ctx.side, &ctx.interior, &state);
    end.auxiliary_rate(op.law(), ctx, aux, &value, rates)?;
    let lifted = op.lifted_end_flux(ctx.side, &ctx.interior, &value);
    Ok((value, lifted))
}

impl<T, L, F, S, E> SemiDiscretization<T> for DgSemidiscretization<T, L, F, S, E>
where
    T: Real,
    L: BalanceLaw<T>,
    F: NumericalFlux<T, L>,
    S: SourceDiscretization<T, L>,
    E: EndCondition<T, L>,
{
    fn len(&self) -> usize {
        self.layout
            .last()
            .map_or(self.operator.coefficients(), |s| s.index + 1)
    }

    fn rhs(&mut self, t: T, u: &[T], du: &mut [T]) -> Result<T, NumericsError> {
        let n = self.steady_len;
        let traces = self.traces(t, &u[..n])?;
        let (steady, integrals) = du.split_at_mut(n);
        self.finish(t, &u[..n], traces, [None, None], steady, integrals)
    }

    /// The operator's CFL step, no longer than 2 CFL τ for an end whose
    /// auxiliary unknowns relax with time τ
    /// ([`EndCondition::relaxation_time`]).
    fn stable_time_step(&self, cfl: T, max_speed: T) -> T {
        let dt = self.operator.stable_time_step(cfl, max_speed);
        self.slots
            .iter()
            .filter_map(|s| s.relaxation)
            .fold(dt, |dt, tau| dt.min(T::of(2.0) * cfl * tau))
    }
}

impl<T, L, F, S, E> SteadyProblem<T> for DgSemidiscretization<T, L, F, S, E>
where
    T: Real,
    L: BalanceLaw<T>,
    F: NumericalFlux<T, L>,
    S: SourceDiscretization<T, L>,
    E: EndCondition<T, L>,
{
    fn steady_len(&self) -> usize {
        self.steady_len
    }

    /// The larger of [`steady_residual`] over the coefficients and, for each
    /// state-kind auxiliary unknown x, |dx/dt| / max(|x|, scale).
    fn residual_norm(&self, u: &[T], speed: T, rate: &[T]) -> f64 {
        let n = self.operator.coefficients();
        let mut r = steady_residual(&u[..n], speed, &rate[..n]);
        for (slots, end) in self.slots.iter().zip(&self.ends) {
            for (a, &i) in end.auxiliary().iter().zip(&slots.own) {
                if a.kind == AuxiliaryKind::State {
                    let size = u[i].abs().max(a.scale);
                    r = r.max((rate[i] / size).abs().as_f64());
                }
            }
        }
        r
    }

    /// The operator's interior Jacobian plus the end blocks: the lifted end
    /// flux and the end's auxiliary rates differentiated by central
    /// differences in the interior trace and in the end's state-kind
    /// auxiliary unknowns.
    fn jacobian_into(
        &mut self,
        t: T,
        u: &[T],
        out: &mut Vec<(usize, usize, T)>,
    ) -> Result<(), NumericsError> {
        self.jacobian_without_ends(t, u, [false, false], out)
    }
}
