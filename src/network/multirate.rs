//! Multirate time stepping across vessels: each vessel advances with a
//! step near its own stable step, a power-of-two fraction of a macro step,
//! instead of the smallest step of the network.
//!
//! A macro step ΔT from t^n:
//!
//! 1. One synchronous right-hand side of the whole network at t^n gives
//!    every vessel's stable step dt_i, its end traces u_i(t^n) and their
//!    rates. The macro step is ΔT = dt_min 2^L (L at most
//!    [`Multirate::max_levels`] - 1, and no more than the spread of the
//!    dt_i asks for), and vessel i takes 2^(l_i) steps of ΔT / 2^(l_i), the
//!    largest such step not above dt_i.
//! 2. The levels advance in turn, coarsest first, each with the network's
//!    Runge–Kutta scheme over its own vessels. A junction is solved at every
//!    stage of every level that has an end there: ends of the level take
//!    their stage traces; ends of coarser vessels (already at t^n + ΔT)
//!    the quadratic Hermite interpolant of their trace (value and rate at
//!    t^n, value at t^n + ΔT); ends of finer vessels (still at t^n) the
//!    quadratic extrapolant (value and rate at t^n, value at the previous
//!    macro step). Both are accurate to O(ΔT^3), so a step's flux errors
//!    are O(ΔT^4) and the scheme keeps third order.
//! 3. Conservation: at a junction whose ends are on different levels, the
//!    volumes that crossed its ends during the macro step (the stages'
//!    flux integrals) need not cancel exactly. The imbalance, O(ΔT^4), is
//!    put back into the end elements of the junction's coarsest ends (split
//!    equally): their flux integrals and their DG coefficients change as if
//!    their end flux had carried it (refluxing, as in Berger and Colella
//!    1989). The network's volume is then conserved to rounding.
//!
//! At every level the steps are the scheme's own; with all vessels on one
//! level the method is the global step.
//!
//! May import: the scalar, [`crate::error`], the numerics, the physics'
//! models and the network's other modules.

use crate::Real;
use crate::error::NumericsError;
use crate::network::semidiscretization::{NetworkSemidiscretization, TraceSource};
use crate::numerics::ends::Side;
use crate::numerics::flux::NumericalFlux;
use crate::numerics::law::State;
use crate::numerics::semidiscretization::FLUX_INTEGRALS;
use crate::numerics::source::SourceDiscretization;
use crate::numerics::time::{
    NoHook, RungeKutta, SemiDiscretization, ShuOsherTableau, StageHook, StepTaken, TimeStep,
    TimeStepper,
};
use crate::physics::model::Model;

/// The multirate stepper's settings and working storage.
#[derive(Debug, Clone)]
pub struct Multirate<T> {
    /// The largest number of levels (rates 1, 1/2, ..., 1/2^(levels - 1));
    /// default 4.
    pub max_levels: usize,
    rk: RungeKutta<T>,
    start: Vec<T>,
    rates: Vec<T>,
    masked: Vec<T>,
    keep: Vec<T>,
    levels: Vec<usize>,
    traces: Vec<[State<T>; 2]>,
    trace_rates: Vec<[State<T>; 2]>,
    ends_after: Vec<[State<T>; 2]>,
    /// The time of the previous macro step, whose traces `previous` holds.
    previous_time: Option<T>,
    previous: Vec<[State<T>; 2]>,
    steps: Vec<T>,
    active: Vec<bool>,
    done: Vec<bool>,
    work: (f64, f64),
    most_levels: usize,
}

/// What one macro step did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MacroStep<T> {
    /// The macro step ΔT.
    pub dt: T,
    /// The smallest vessel step (ΔT / 2^(levels - 1)).
    pub dt_min: T,
    /// The levels used.
    pub levels: usize,
    /// The largest wave speed at t^n.
    pub speed: T,
}

impl<T: Real> Multirate<T> {
    /// A stepper with the scheme `tableau` for state vectors of `len`
    /// entries.
    pub fn new(tableau: ShuOsherTableau<T>, len: usize) -> Self {
        Self {
            max_levels: 4,
            rk: RungeKutta::new(tableau, len),
            start: vec![T::zero(); len],
            rates: vec![T::zero(); len],
            masked: vec![T::zero(); len],
            keep: vec![T::zero(); len],
            levels: Vec::new(),
            traces: Vec::new(),
            trace_rates: Vec::new(),
            ends_after: Vec::new(),
            previous_time: None,
            previous: Vec::new(),
            steps: Vec::new(),
            active: Vec::new(),
            done: Vec::new(),
            work: (0.0, 0.0),
            most_levels: 0,
        }
    }

    /// Resizes the storage after the state vector was laid out anew (and
    /// forgets the trace history).
    pub fn resize(&mut self, len: usize) {
        *self = Self {
            max_levels: self.max_levels,
            ..Self::new(self.rk.tableau().clone(), len)
        };
    }

    /// Each vessel's level in the last macro step (0 the coarsest).
    pub fn levels(&self) -> &[usize] {
        &self.levels
    }

    /// The most levels any macro step used so far.
    pub fn most_levels(&self) -> usize {
        self.most_levels
    }

    /// Degrees of freedom times vessel steps taken so far (Σ over macro
    /// steps and vessels of N_i 2^(l_i)): times the scheme's stages, the
    /// DOF-stages the run evaluated.
    pub fn dof_steps(&self) -> f64 {
        self.work.0
    }

    /// The vessel-stages taken, weighted by degrees of freedom, over those
    /// the global step would have taken for the same time, since the start
    /// (1 before the first step).
    pub fn work_fraction(&self) -> f64 {
        if self.work.1 > 0.0 {
            self.work.0 / self.work.1
        } else {
            1.0
        }
    }

    /// Forgets the trace history (call when the state changed outside a
    /// step: the next macro step then extrapolates linearly).
    pub fn forget_history(&mut self) {
        self.previous_time = None;
    }

    /// One macro step of `net` from (t, u), no longer than `max_dt`. On
    /// failure `u` is left as it was (and the history forgotten).
    pub fn step<M, F, S>(
        &mut self,
        net: &mut NetworkSemidiscretization<T, M, F, S>,
        t: T,
        u: &mut [T],
        cfl: T,
        max_dt: Option<T>,
    ) -> Result<MacroStep<T>, NumericsError>
    where
        M: Model<T>,
        F: NumericalFlux<T, M>,
        S: SourceDiscretization<T, M>,
    {
        let result = self.try_step(net, t, u, cfl, max_dt);
        if result.is_err() {
            u.copy_from_slice(&self.start);
            self.previous_time = None;
        }
        result
    }

    fn try_step<M, F, S>(
        &mut self,
        net: &mut NetworkSemidiscretization<T, M, F, S>,
        t: T,
        u: &mut [T],
        cfl: T,
        max_dt: Option<T>,
    ) -> Result<MacroStep<T>, NumericsError>
    where
        M: Model<T>,
        F: NumericalFlux<T, M>,
        S: SourceDiscretization<T, M>,
    {
        let n = net.vessels().len();
        self.start.copy_from_slice(u);
        let speed = net.rhs(t, u, &mut self.rates)?;
        self.steps.clear();
        self.steps
            .extend((0..n).map(|i| net.vessel_time_step(i, cfl)));
        let dt_min = self.steps.iter().fold(T::infinity(), |a, &b| a.min(b));
        let dt_max = self.steps.iter().fold(T::zero(), |a, &b| a.max(b));
        let mut top = 0;
        while top + 1 < self.max_levels && dt_min * T::of_usize(1 << (top + 1)) <= dt_max {
            top += 1;
        }
        let mut macro_dt = dt_min * T::of_usize(1 << top);
        if let Some(m) = max_dt
            && m < macro_dt
        {
            macro_dt = m;
        }
        if !(macro_dt > T::zero() && macro_dt.is_finite()) {
            return Err(NumericsError::InvalidTimeStep {
                t: t.as_f64(),
                dt: macro_dt.as_f64(),
                max_speed: speed.as_f64(),
            });
        }
        // vessel i: the coarsest level whose step is within its own
        self.levels.clear();
        self.levels.extend(self.steps.iter().map(|&dt_i| {
            let mut l = 0;
            while l < top && macro_dt / T::of_usize(1 << l) > dt_i {
                l += 1;
            }
            l
        }));
        let top = self.levels.iter().copied().max().unwrap_or(0);
        self.most_levels = self.most_levels.max(top + 1);
        // traces and their rates at t^n
        self.traces.clear();
        self.trace_rates.clear();
        for i in 0..n {
            let (tr, rate) = net.end_traces_and_rates(i, u, &self.rates);
            self.traces.push(tr);
            self.trace_rates.push(rate);
        }
        self.ends_after.clear();
        self.ends_after.extend_from_slice(&self.traces);
        self.done.clear();
        self.done.resize(n, false);
        for level in 0..=top {
            self.active.clear();
            self.active.extend(self.levels.iter().map(|&l| l == level));
            if !self.active.iter().any(|&a| a) {
                continue;
            }
            let (active, done) = (&self.active, &mut self.done);
            let substeps = 1usize << level;
            let dt = macro_dt / T::of_usize(substeps);
            for k in 0..substeps {
                let tk = t + dt * T::of_usize(k);
                self.keep.copy_from_slice(u);
                let source = ForeignTraces {
                    t0: t,
                    dt: macro_dt,
                    done,
                    traces: &self.traces,
                    rates: &self.trace_rates,
                    after: &self.ends_after,
                    previous: self.previous_time.map(|tp| (tp, self.previous.as_slice())),
                };
                let mut view = LevelView {
                    net,
                    active,
                    source: &source,
                };
                if k == 0 {
                    // the synchronous right-hand side at t^n is this one's
                    // first stage: the foreign traces are exact at t^n
                    for i in 0..n {
                        if !active[i] {
                            for r in [view.net.steady_range(i), view.net.integral_range(i)] {
                                self.masked[r].iter_mut().for_each(|x| *x = T::zero());
                            }
                        } else {
                            for r in [view.net.steady_range(i), view.net.integral_range(i)] {
                                self.masked[r.clone()].copy_from_slice(&self.rates[r]);
                            }
                        }
                    }
                    self.rk.step_with_first_rate(
                        &mut view,
                        tk,
                        u,
                        &self.masked,
                        dt,
                        &mut NoHook,
                    )?;
                } else {
                    self.rk.step(&mut view, tk, u, |_, _| Ok(dt), &mut NoHook)?;
                }
                // the inactive vessels stay exactly where they were
                for i in 0..n {
                    if !active[i] {
                        for r in [net.steady_range(i), net.integral_range(i)] {
                            u[r.clone()].copy_from_slice(&self.keep[r]);
                        }
                    }
                }
            }
            for i in 0..n {
                if active[i] {
                    done[i] = true;
                    let r = net.steady_range(i);
                    let op = net.vessels()[i].operator();
                    self.ends_after[i] = Side::BOTH.map(|side| op.end_trace(side, &u[r.clone()]));
                }
            }
        }
        self.reflux(net, u);
        // work: vessel-stages by DOFs, against all vessels at dt_min
        for (i, v) in net.vessels().iter().enumerate() {
            let dofs = v.operator().coefficients() as f64;
            // its substeps (the synchronous right-hand side is the first
            // stage of its first substep)
            self.work.0 += dofs * (1usize << self.levels[i]) as f64;
            self.work.1 += dofs * (macro_dt / dt_min).as_f64().max(1.0);
        }
        std::mem::swap(&mut self.previous, &mut self.traces);
        self.previous_time = Some(t);
        Ok(MacroStep {
            dt: macro_dt,
            dt_min: macro_dt / T::of_usize(1 << top),
            levels: top + 1,
            speed,
        })
    }

    /// Puts the volume imbalance of every junction with ends on different
    /// levels back into its coarsest ends (see the [module docs](self)).
    fn reflux<M, F, S>(&self, net: &NetworkSemidiscretization<T, M, F, S>, u: &mut [T])
    where
        M: Model<T>,
        F: NumericalFlux<T, M>,
        S: SourceDiscretization<T, M>,
    {
        for ends in net.topology().junctions() {
            let level = |e: &crate::network::topology::VesselEnd| self.levels[e.vessel];
            let coarsest = ends.iter().map(level).min().unwrap_or(0);
            let coarse = ends.iter().filter(|e| level(e) == coarsest).count();
            if coarse == ends.len() {
                continue;
            }
            let sign = |side: Side| match side {
                Side::Left => -T::one(),
                Side::Right => T::one(),
            };
            let index = |e: &crate::network::topology::VesselEnd| {
                net.auxiliary_index(e.vessel, e.side, FLUX_INTEGRALS[0])
                    .expect("flux integrals are laid out")
            };
            // net volume into the junction during the macro step
            let imbalance = ends.iter().fold(T::zero(), |s, e| {
                let i = index(e);
                s + sign(e.side) * (u[i] - self.start[i])
            });
            let share = imbalance / T::of_usize(coarse);
            for e in ends.iter().filter(|e| level(e) == coarsest) {
                // the end's flux integral changes by Δ with sign(side) Δ = -share
                let delta = -share * sign(e.side);
                u[index(e)] += delta;
                let op = net.vessels()[e.vessel].operator();
                let base = net.steady_range(e.vessel).start;
                let elem = op.end_element(e.side);
                for j in 0..op.reference_element().modes() {
                    let c = base + op.coefficient_index(elem, j, 0);
                    u[c] += op.end_lift_weight(e.side, j) * delta;
                }
            }
        }
    }
}

/// Where a level's stages find the traces of the other levels' vessels.
struct ForeignTraces<'a, T> {
    t0: T,
    dt: T,
    done: &'a [bool],
    traces: &'a [[State<T>; 2]],
    rates: &'a [[State<T>; 2]],
    after: &'a [[State<T>; 2]],
    previous: Option<(T, &'a [[State<T>; 2]])>,
}

impl<T: Real> TraceSource<T> for ForeignTraces<'_, T> {
    fn trace(&self, vessel: usize, t: T) -> [State<T>; 2] {
        let s = t - self.t0;
        let [v0, r0] = [self.traces[vessel], self.rates[vessel]];
        Side::BOTH.map(|side| {
            let k = side as usize;
            let (v, r) = (v0[k], r0[k]);
            if self.done[vessel] {
                // coarser, at t0 + dt: v + r s + c s², through the new value
                let c = (self.after[vessel][k] - v - r * self.dt) / (self.dt * self.dt);
                v + r * s + c * (s * s)
            } else {
                // finer, still at t0: through the value of the previous macro step
                match self.previous {
                    // a previous step much shorter than this one (the last
                    // step before an output time) would amplify its
                    // rounding by (ΔT/h)²: extrapolate linearly then
                    Some((tp, old)) if self.t0 - tp >= T::of(0.25) * self.dt => {
                        let h = self.t0 - tp;
                        let c = (old[vessel][k] - v + r * h) / (h * h);
                        v + r * s + c * (s * s)
                    }
                    _ => v + r * s,
                }
            }
        })
    }
}

/// The network restricted to one level's vessels, the others supplying
/// traces only.
struct LevelView<'a, T: Real, M: Model<T>, F, S> {
    net: &'a mut NetworkSemidiscretization<T, M, F, S>,
    active: &'a [bool],
    source: &'a ForeignTraces<'a, T>,
}

impl<T, M, F, S> SemiDiscretization<T> for LevelView<'_, T, M, F, S>
where
    T: Real,
    M: Model<T>,
    F: NumericalFlux<T, M>,
    S: SourceDiscretization<T, M>,
{
    fn len(&self) -> usize {
        self.net.len()
    }
    fn rhs(&mut self, t: T, u: &[T], du: &mut [T]) -> Result<T, NumericsError> {
        self.net.rhs_active(t, u, du, self.active, self.source)
    }
    fn stable_time_step(&self, cfl: T, max_speed: T) -> T {
        self.net.stable_time_step(cfl, max_speed)
    }
}

/// Multirate stepping as a [`TimeStepper`] of a network: the step rule
/// must be a CFL number (each vessel's step comes from its own stable
/// step); stage hooks are not run (the levels' stages are not the
/// network's).
impl<T, M, F, S> TimeStepper<T, NetworkSemidiscretization<T, M, F, S>> for Multirate<T>
where
    T: Real,
    M: Model<T>,
    F: NumericalFlux<T, M>,
    S: SourceDiscretization<T, M>,
{
    fn name(&self) -> String {
        format!(
            "multirate {} ({} levels)",
            self.rk.tableau().name,
            self.max_levels
        )
    }
    fn tableau(&self) -> &ShuOsherTableau<T> {
        self.rk.tableau()
    }
    fn step(
        &mut self,
        net: &mut NetworkSemidiscretization<T, M, F, S>,
        t: T,
        u: &mut [T],
        rule: TimeStep<T>,
        max_dt: Option<T>,
        _hook: &mut dyn StageHook<T>,
    ) -> Result<StepTaken<T>, NumericsError> {
        let TimeStep::Cfl(cfl) = rule else {
            return Err(NumericsError::InvalidTimeStep {
                t: t.as_f64(),
                dt: f64::NAN,
                max_speed: f64::NAN,
            });
        };
        let step = Multirate::step(self, net, t, u, cfl, max_dt)?;
        Ok(StepTaken {
            dt: step.dt,
            speed: step.speed,
        })
    }
    fn resize(&mut self, len: usize) {
        Multirate::resize(self, len);
    }
    fn forget_history(&mut self) {
        Multirate::forget_history(self);
    }
    fn accepts(&self, rule: TimeStep<T>) -> Result<(), String> {
        match rule {
            TimeStep::Cfl(_) => Ok(()),
            TimeStep::Fixed(_) => Err("multirate stepping chooses its steps from the CFL \
                 condition; it cannot take a fixed time step"
                .into()),
        }
    }
    fn runs_stage_hooks(&self) -> bool {
        false
    }
    fn as_any(&self) -> &dyn core::any::Any {
        self
    }
}
