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
use crate::numerics::ends::{Auxiliary, AuxiliaryKind, EndCondition, EndContext, EndValue, Side};
use crate::numerics::flux::NumericalFlux;
use crate::numerics::law::{BalanceLaw, State};
use crate::numerics::newton::{SteadyProblem, steady_residual};
use crate::numerics::source::SourceDiscretization;
use crate::numerics::time::SemiDiscretization;

/// Names of the two running integrals of the end flux at each end.
pub const FLUX_INTEGRALS: [&str; 2] = ["flux_integral_0", "flux_integral_1"];

/// Where one auxiliary unknown sits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AuxiliarySlot<T> {
    /// The end that owns it.
    pub side: Side,
    /// Its declaration (name, kind, scale).
    pub auxiliary: Auxiliary<T>,
    /// Its index in the state vector.
    pub index: usize,
}

/// The unknowns of one end: indices of its own auxiliary unknowns (in its
/// declared order) and of its two flux integrals, with scratch for one
/// stage's values and rates.
#[derive(Debug, Clone)]
struct EndSlots<T> {
    own: Vec<usize>,
    integrals: [usize; 2],
    values: Vec<T>,
    rates: Vec<T>,
    probe: Vec<T>,
    rates_minus: Vec<T>,
}

/// A DG operator with the conditions at its two ends (see the
/// [module docs](self)).
pub struct DgSemidiscretization<T: Real, L: BalanceLaw<T>, F, S, E = Box<dyn EndCondition<T, L>>> {
    operator: DgOperator<T, L, F, S>,
    ends: [E; 2],
    slots: [EndSlots<T>; 2],
    layout: Vec<AuxiliarySlot<T>>,
    steady_len: usize,
    len: usize,
}

impl<T, L, F, S, E> DgSemidiscretization<T, L, F, S, E>
where
    T: Real,
    L: BalanceLaw<T>,
    F: NumericalFlux<T>,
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
            slots: std::array::from_fn(|_| EndSlots {
                own: Vec::new(),
                integrals: [0; 2],
                values: Vec::new(),
                rates: Vec::new(),
                probe: Vec::new(),
                rates_minus: Vec::new(),
            }),
            layout: Vec::new(),
            steady_len: 0,
            len: 0,
        };
        s.lay_out()?;
        Ok(s)
    }

    fn lay_out(&mut self) -> Result<(), Error> {
        for (k, side) in Side::BOTH.into_iter().enumerate() {
            let declared = self.ends[k].auxiliary();
            for (i, a) in declared.iter().enumerate() {
                let clash = FLUX_INTEGRALS.contains(&a.name)
                    || declared[..i].iter().any(|b| b.name == a.name);
                if clash {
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
        let mut next = self.operator.coefficients();
        let mut layout = Vec::new();
        for kind in [AuxiliaryKind::State, AuxiliaryKind::Integral] {
            for (k, side) in Side::BOTH.into_iter().enumerate() {
                if kind == AuxiliaryKind::Integral {
                    for (c, name) in FLUX_INTEGRALS.into_iter().enumerate() {
                        self.slots[k].integrals[c] = next;
                        layout.push(AuxiliarySlot {
                            side,
                            auxiliary: Auxiliary {
                                name,
                                kind,
                                scale: T::one(),
                            },
                            index: next,
                        });
                        next += 1;
                    }
                }
                for a in self.ends[k].auxiliary() {
                    if a.kind == kind {
                        layout.push(AuxiliarySlot {
                            side,
                            auxiliary: *a,
                            index: next,
                        });
                        next += 1;
                    }
                }
            }
            if kind == AuxiliaryKind::State {
                self.steady_len = next;
            }
        }
        for (k, side) in Side::BOTH.into_iter().enumerate() {
            let own: Vec<usize> = self.ends[k]
                .auxiliary()
                .iter()
                .map(|a| {
                    layout
                        .iter()
                        .find(|s| s.side == side && s.auxiliary.name == a.name)
                        .map(|s| s.index)
                        .expect("every declared auxiliary unknown is laid out")
                })
                .collect();
            self.slots[k].values = vec![T::zero(); own.len()];
            self.slots[k].rates = vec![T::zero(); own.len()];
            self.slots[k].probe = vec![T::zero(); own.len()];
            self.slots[k].rates_minus = vec![T::zero(); own.len()];
            self.slots[k].own = own;
        }
        self.layout = layout;
        self.len = next;
        Ok(())
    }

    /// Initialises the auxiliary unknowns of both ends in `u` (a state
    /// vector of [`SemiDiscretization::len`] entries whose coefficients are
    /// the initial state): zero, then whatever each end's
    /// [`EndCondition::initialize`] sets from the initial trace. The flux
    /// integrals start at zero.
    pub fn initialize_ends(&mut self, t: T, u: &mut [T]) -> Result<(), NumericsError> {
        for side in Side::BOTH {
            self.initialize_end(side, t, u)?;
        }
        Ok(())
    }

    fn initialize_end(&mut self, side: Side, t: T, u: &mut [T]) -> Result<(), NumericsError> {
        let k = side as usize;
        let (left, right) = self.operator.end_traces(u);
        let interior = if side == Side::Left { left } else { right };
        let ctx = EndContext {
            side,
            t,
            z: self.operator.end_z(side),
            interior,
            point: self.operator.end_point(side),
        };
        let slots = &mut self.slots[k];
        slots.values.iter_mut().for_each(|v| *v = T::zero());
        self.ends[k].initialize(self.operator.law(), &ctx, &mut slots.values);
        for (&i, &v) in slots.own.iter().zip(&slots.values) {
            u[i] = v;
        }
        for i in slots.integrals {
            u[i] = T::zero();
        }
        Ok(())
    }

    /// Replaces the condition at one end and lays the state vector out
    /// again: returns the new state vector, with the coefficients, the
    /// other end's unknowns and both ends' flux integrals of `u` carried
    /// over and the new end initialised from the current trace.
    pub fn replace_end(&mut self, side: Side, end: E, t: T, u: &[T]) -> Result<Vec<T>, Error> {
        let keep: Vec<(Side, &'static str, T)> = self
            .layout
            .iter()
            .filter(|s| s.side != side || FLUX_INTEGRALS.contains(&s.auxiliary.name))
            .map(|s| (s.side, s.auxiliary.name, u[s.index]))
            .collect();
        let previous = std::mem::replace(&mut self.ends[side as usize], end);
        if let Err(e) = self.lay_out() {
            self.ends[side as usize] = previous;
            self.lay_out()?;
            return Err(e);
        }
        let n = self.operator.coefficients();
        let mut v = vec![T::zero(); self.len];
        v[..n].copy_from_slice(&u[..n]);
        self.initialize_end(side, t, &mut v)?;
        for (s, name, x) in keep {
            if let Some(i) = self.auxiliary_index(s, name) {
                v[i] = x;
            }
        }
        Ok(v)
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
    pub fn auxiliary_slots(&self) -> &[AuxiliarySlot<T>] {
        &self.layout
    }

    /// The index in the state vector of the auxiliary unknown `name` of
    /// the end on `side` (including the flux integrals, see
    /// [`FLUX_INTEGRALS`]).
    pub fn auxiliary_index(&self, side: Side, name: &str) -> Option<usize> {
        self.layout
            .iter()
            .find(|s| s.side == side && s.auxiliary.name == name)
            .map(|s| s.index)
    }

    /// The end value at `side` for the state vector `u` at time t: the
    /// exterior state the end condition supplies, the flux formed from it
    /// and the wave speed (allocates; for output).
    pub fn end_value(&self, side: Side, t: T, u: &[T]) -> Result<EndValue<T>, NumericsError> {
        let ctx = self.context(side, t, u);
        let k = side as usize;
        let aux: Vec<T> = self.slots[k].own.iter().map(|&i| u[i]).collect();
        let state = self.ends[k].exterior(self.operator.law(), &ctx, &aux)?;
        Ok(self.operator.end_value(side, &ctx.interior, &state))
    }

    /// The end context of `side` for the coefficients of `u` (the traces
    /// are computed from the coefficients directly).
    fn context(&self, side: Side, t: T, u: &[T]) -> EndContext<'_, T, L::Point> {
        let (left, right) = self.operator.end_traces(u);
        EndContext {
            side,
            t,
            z: self.operator.end_z(side),
            interior: if side == Side::Left { left } else { right },
            point: self.operator.end_point(side),
        }
    }

    /// The lifted end flux and the rates of the end's own auxiliary
    /// unknowns for the interior trace `interior` and auxiliary values
    /// `aux` (the Jacobian differentiates this).
    fn end_response(
        &self,
        side: Side,
        t: T,
        interior: State<T>,
        aux: &[T],
        rates: &mut [T],
    ) -> Result<State<T>, NumericsError> {
        let k = side as usize;
        let ctx = EndContext {
            side,
            t,
            z: self.operator.end_z(side),
            interior,
            point: self.operator.end_point(side),
        };
        let law = self.operator.law();
        let state = self.ends[k].exterior(law, &ctx, aux)?;
        let value = self.operator.end_value(side, &interior, &state);
        self.ends[k].auxiliary_rate(law, &ctx, aux, &value, rates)?;
        Ok(self.operator.lifted_end_flux(side, &interior, &value))
    }
}

impl<T, L, F, S, E> SemiDiscretization<T> for DgSemidiscretization<T, L, F, S, E>
where
    T: Real,
    L: BalanceLaw<T>,
    F: NumericalFlux<T>,
    S: SourceDiscretization<T, L>,
    E: EndCondition<T, L>,
{
    fn len(&self) -> usize {
        self.len
    }

    fn rhs(&mut self, t: T, u: &[T], du: &mut [T]) -> Result<T, NumericsError> {
        let traces = self.operator.traces(t, u)?;
        let mut values = [None; 2];
        for (k, side) in Side::BOTH.into_iter().enumerate() {
            let interior = if k == 0 { traces.0 } else { traces.1 };
            let ctx = EndContext {
                side,
                t,
                z: self.operator.end_z(side),
                interior,
                point: self.operator.end_point(side),
            };
            let slots = &mut self.slots[k];
            for (v, &i) in slots.values.iter_mut().zip(&slots.own) {
                *v = u[i];
            }
            let law = self.operator.law();
            let state = self.ends[k].exterior(law, &ctx, &slots.values)?;
            let value = self.operator.end_value(side, &interior, &state);
            self.ends[k].auxiliary_rate(law, &ctx, &slots.values, &value, &mut slots.rates)?;
            for (a, (&i, &r)) in self.ends[k]
                .auxiliary()
                .iter()
                .zip(slots.own.iter().zip(&slots.rates))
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
                du[i] = r;
            }
            du[slots.integrals[0]] = value.flux[0];
            du[slots.integrals[1]] = value.flux[1];
            values[k] = Some(value);
        }
        let [Some(left), Some(right)] = values else {
            unreachable!("both ends were evaluated above")
        };
        self.operator.finish(t, u, &left, &right, du)
    }

    fn stable_time_step(&self, cfl: T, max_speed: T) -> T {
        self.operator.stable_time_step(cfl, max_speed)
    }
}

impl<T, L, F, S, E> SteadyProblem<T> for DgSemidiscretization<T, L, F, S, E>
where
    T: Real,
    L: BalanceLaw<T>,
    F: NumericalFlux<T>,
    S: SourceDiscretization<T, L>,
    E: EndCondition<T, L>,
{
    fn steady_len(&self) -> usize {
        self.steady_len
    }

    /// The larger of [`steady_residual`] over the coefficients and, for each
    /// state-kind auxiliary unknown x, |dx/dt| / max(|x|, scale).
    fn residual_norm(&self, u: &[T], speed: T, rate: &dyn Fn(usize) -> T) -> f64 {
        let n = self.operator.coefficients();
        let mut r = steady_residual(&u[..n], speed, rate);
        for k in 0..2 {
            let declared = self.ends[k].auxiliary();
            for (a, &i) in self.slots[k].own.iter().enumerate() {
                if declared[a].kind == AuxiliaryKind::State {
                    let size = u[i].abs().max(declared[a].scale);
                    r = r.max((rate(i) / size).abs().as_f64());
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
        self.operator.jacobian_into(t, u, out)?;
        let m = self.operator.reference_element().modes();
        for (k, side) in Side::BOTH.into_iter().enumerate() {
            let e = self.operator.end_element(side);
            let interior = self.context(side, t, u).interior;
            // the scratch leaves self while self is borrowed for the responses
            let mut plus = std::mem::take(&mut self.slots[k].values);
            let mut minus = std::mem::take(&mut self.slots[k].probe);
            let mut rp = std::mem::take(&mut self.slots[k].rates);
            let mut rm = std::mem::take(&mut self.slots[k].rates_minus);
            let own = &self.slots[k].own;
            let declared = self.ends[k].auxiliary();
            let is_state = |a: usize| declared[a].kind == AuxiliaryKind::State;
            // columns: the two trace components, then the state unknowns
            for col in 0..2 + own.len() {
                if col >= 2 && !is_state(col - 2) {
                    continue;
                }
                for (a, &i) in own.iter().enumerate() {
                    (plus[a], minus[a]) = (u[i], u[i]);
                }
                let (mut ip, mut im) = (interior, interior);
                let h = if col < 2 {
                    let h = T::difference_step()
                        * interior[col]
                            .abs()
                            .max(T::difference_step() * interior[0].abs());
                    ip[col] += h;
                    im[col] -= h;
                    h
                } else {
                    let a = col - 2;
                    let h = T::difference_step() * plus[a].abs().max(declared[a].scale);
                    plus[a] += h;
                    minus[a] -= h;
                    h
                };
                let gp = self.end_response(side, t, ip, &plus, &mut rp)?;
                let gm = self.end_response(side, t, im, &minus, &mut rm)?;
                let dg = (gp - gm) / (h + h);
                for j in 0..m {
                    let w = self.operator.end_lift_weight(side, j);
                    for v in 0..2 {
                        let row = self.operator.coefficient_index(e, j, v);
                        if col < 2 {
                            for l in 0..m {
                                let c = self.operator.coefficient_index(e, l, col);
                                let tw = self.operator.end_trace_weight(side, l);
                                out.push((row, c, dg[v] * w * tw));
                            }
                        } else {
                            out.push((row, own[col - 2], dg[v] * w));
                        }
                    }
                }
                for (a, &row) in own.iter().enumerate() {
                    if !is_state(a) {
                        continue;
                    }
                    let dr = (rp[a] - rm[a]) / (h + h);
                    if col < 2 {
                        for l in 0..m {
                            let c = self.operator.coefficient_index(e, l, col);
                            out.push((row, c, dr * self.operator.end_trace_weight(side, l)));
                        }
                    } else {
                        out.push((row, own[col - 2], dr));
                    }
                }
            }
            let slots = &mut self.slots[k];
            (slots.values, slots.probe, slots.rates, slots.rates_minus) = (plus, minus, rp, rm);
        }
        Ok(())
    }
}
