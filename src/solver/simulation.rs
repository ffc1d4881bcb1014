//! The one driver: a [`Simulation`] advances any [`VesselSystem`] (one
//! vessel, [`DgSemidiscretization`], or a network of vessels,
//! [`NetworkSemidiscretization`]) in time with a [`TimeStepper`], solves
//! its steady state by Newton's method, records probes in any vessel and
//! samples any vessel ([`VesselView`]).
//!
//! [`Solver`](crate::solver::Solver) (one vessel, built by
//! [`SolverBuilder`](crate::solver::SolverBuilder)) and
//! [`NetworkSolver`](crate::solver::network::NetworkSolver) (built by
//! [`NetworkBuilder`](crate::solver::network::NetworkBuilder)) are this
//! driver over the two systems: every run mode (steps, to a time, to a
//! steady state, to a periodic state, Newton), every observer, probe and
//! stage hook works on both alike. What one vessel and a network differ in
//! is only the system: how its vessels sit in the state vector and how its
//! errors are named.

use std::borrow::Cow;
use std::ops::Range;
use std::time::Instant;

use crate::Real;
use crate::error::{Error, NumericsError, ParameterError, check};
use crate::network::semidiscretization::NetworkSemidiscretization;
use crate::numerics::dg::DgOperator;
use crate::numerics::ends::{EndCondition, Side};
use crate::numerics::flux::NumericalFlux;
use crate::numerics::law::{BalanceLaw, State};
use crate::numerics::mesh::Mesh;
use crate::numerics::newton::{NewtonReport, SteadyProblem, SteadySolver};
use crate::numerics::semidiscretization::{DgSemidiscretization, FLUX_INTEGRALS};
use crate::numerics::source::SourceDiscretization;
use crate::numerics::time::{
    NoHook, ShuOsherTableau, StageHook, TimeStep, TimeStepper, step_by_rule,
};
use crate::physics::model::Model;
use crate::solver::builder::End;
use crate::solver::limits::StepFloor;
use crate::solver::observer::{Observer, Progress, StopReason};
use crate::solver::probe::{Probe, TimeSeries};
use crate::solver::report::{PeriodicCriterion, RunReport, SteadyCriterion};
use crate::solver::run::{Marching, advance_to, run_periodic};
use crate::solver::{Sample, evaluate, located, sample_point, state_at, volume};

/// The semi-discretisation of one vessel of the system `D`.
pub type VesselDiscretization<T, D> = DgSemidiscretization<
    T,
    <D as VesselSystem<T>>::Model,
    <D as VesselSystem<T>>::Flux,
    <D as VesselSystem<T>>::Source,
>;

mod sealed {
    /// Only the crate's two systems are vessel systems.
    pub trait Sealed {}
}

impl<T: Real, L: crate::numerics::law::BalanceLaw<T>, F, S> sealed::Sealed
    for DgSemidiscretization<T, L, F, S>
{
}

impl<T: Real, M: Model<T>, F, S> sealed::Sealed for NetworkSemidiscretization<T, M, F, S> {}

/// What a [`Simulation`] drives: the semi-discretisation of one vessel or
/// of several coupled ones, each a [`DgSemidiscretization`] of the same
/// model type, laid out in one state vector. Implemented by the crate's
/// two systems only (sealed): the vessel's [`DgSemidiscretization`] and the
/// network's [`NetworkSemidiscretization`].
pub trait VesselSystem<T: Real>: SteadyProblem<T> + sealed::Sealed {
    /// The vessels' model.
    type Model: Model<T>;
    /// The vessels' numerical flux.
    type Flux: NumericalFlux<T, Self::Model>;
    /// The vessels' source discretisation.
    type Source: SourceDiscretization<T, Self::Model>;

    /// The vessels, in order.
    fn vessels(&self) -> &[VesselDiscretization<T, Self>];

    /// Where vessel `i`'s steady unknowns (its DG coefficients, then its
    /// ends' state unknowns) sit in the state vector.
    fn steady_range(&self, i: usize) -> Range<usize>;

    /// Vessel `i`'s own state vector, laid out as its
    /// [`DgSemidiscretization`] lays it out, from the system's `u`.
    fn vessel_state<'a>(&self, i: usize, u: &'a [T]) -> Cow<'a, [T]>;

    /// The index in the state vector of the auxiliary unknown `name` of
    /// vessel `i`'s end on `side`.
    fn auxiliary_index(&self, i: usize, side: Side, name: &str) -> Option<usize>;

    /// Replaces the condition at vessel `i`'s end on `side` (a boundary
    /// of the system): the new state vector, with everything else carried
    /// over from `u`, and the condition replaced.
    #[allow(clippy::type_complexity)]
    fn replace_end(
        &mut self,
        i: usize,
        side: Side,
        end: End<T, Self::Model>,
        t: T,
        u: &[T],
    ) -> Result<(Vec<T>, End<T, Self::Model>), Error>;

    /// Whether the system is a network: its vessels' names qualify the
    /// names of its standard probes and its errors.
    const NETWORK: bool = false;

    /// The period of the inflow: that of the first boundary inlet with a
    /// periodic condition.
    fn inlet_period(&self) -> Option<T>;

    /// A run-time error in the system's terms (the default: as it is).
    #[doc(hidden)]
    fn run_error(&self, e: NumericsError, _names: &[String]) -> Error {
        e.into()
    }

    /// An error about vessel `i` in the system's terms (the default: as
    /// it is).
    #[doc(hidden)]
    fn vessel_error(&self, _i: usize, e: Error, _names: &[String]) -> Error {
        e
    }

    /// An error whose vessels and junctions are named by index (`#i`, as
    /// the numerics name them), with the system's names (the default: as
    /// it is).
    #[doc(hidden)]
    fn named_error(&self, e: Error, _names: &[String]) -> Error {
        e
    }

    /// Runs a steady solve with the system's settings for one (the
    /// default: as it is).
    #[doc(hidden)]
    fn with_steady_settings<R>(&mut self, solve: impl FnOnce(&mut Self) -> R) -> R
    where
        Self: Sized,
    {
        solve(self)
    }
}

impl<T, M, F, S> VesselSystem<T> for DgSemidiscretization<T, M, F, S>
where
    T: Real,
    M: Model<T>,
    F: NumericalFlux<T, M>,
    S: SourceDiscretization<T, M>,
{
    type Model = M;
    type Flux = F;
    type Source = S;

    fn vessels(&self) -> &[DgSemidiscretization<T, M, F, S>] {
        std::slice::from_ref(self)
    }

    fn steady_range(&self, _i: usize) -> Range<usize> {
        0..self.steady_len()
    }

    fn vessel_state<'a>(&self, _i: usize, u: &'a [T]) -> Cow<'a, [T]> {
        Cow::Borrowed(u)
    }

    fn auxiliary_index(&self, _i: usize, side: Side, name: &str) -> Option<usize> {
        DgSemidiscretization::auxiliary_index(self, side, name)
    }

    fn replace_end(
        &mut self,
        _i: usize,
        side: Side,
        end: End<T, M>,
        t: T,
        u: &[T],
    ) -> Result<(Vec<T>, End<T, M>), Error> {
        DgSemidiscretization::replace_end(self, side, end, t, u)
    }

    fn inlet_period(&self) -> Option<T> {
        self.end(Side::Left).period()
    }
}

impl<T, M, F, S> VesselSystem<T> for NetworkSemidiscretization<T, M, F, S>
where
    T: Real,
    M: Model<T>,
    F: NumericalFlux<T, M>,
    S: SourceDiscretization<T, M>,
{
    type Model = M;
    type Flux = F;
    type Source = S;
    const NETWORK: bool = true;

    fn vessels(&self) -> &[DgSemidiscretization<T, M, F, S>] {
        NetworkSemidiscretization::vessels(self)
    }

    fn steady_range(&self, i: usize) -> Range<usize> {
        NetworkSemidiscretization::steady_range(self, i)
    }

    fn vessel_state<'a>(&self, i: usize, u: &'a [T]) -> Cow<'a, [T]> {
        Cow::Owned(NetworkSemidiscretization::vessel_state(self, i, u))
    }

    fn auxiliary_index(&self, i: usize, side: Side, name: &str) -> Option<usize> {
        NetworkSemidiscretization::auxiliary_index(self, i, side, name)
    }

    fn replace_end(
        &mut self,
        i: usize,
        side: Side,
        end: End<T, M>,
        t: T,
        u: &[T],
    ) -> Result<(Vec<T>, End<T, M>), Error> {
        NetworkSemidiscretization::replace_end(self, i, side, end, t, u)
    }

    fn inlet_period(&self) -> Option<T> {
        self.topology()
            .boundary_ends()
            .filter(|e| e.side == Side::Left)
            .find_map(|e| self.vessels()[e.vessel].end(Side::Left).period())
    }

    fn run_error(&self, e: NumericsError, names: &[String]) -> Error {
        match e {
            NumericsError::InDomain { domain, source } => {
                self.vessel_error(domain, Error::from(*source), names)
            }
            e => self.named_error(e.into(), names),
        }
    }

    fn vessel_error(&self, i: usize, e: Error, names: &[String]) -> Error {
        Error::InVessel {
            vessel: names[i].clone(),
            index: Some(i),
            source: Box::new(e),
        }
    }

    fn named_error(&self, mut e: Error, names: &[String]) -> Error {
        if let Error::JunctionNotConverged { junction, ends, .. } = &mut e {
            *ends = self.topology().junction_label(*junction, names);
        }
        match e {
            Error::InVessel {
                index: Some(i),
                source,
                ..
            } if i < names.len() => self.vessel_error(i, *source, names),
            e => e,
        }
    }

    fn with_steady_settings<R>(&mut self, solve: impl FnOnce(&mut Self) -> R) -> R {
        // Newton needs a residual smooth well below its tolerance: the
        // junctions are solved to rounding inside it (their difference
        // quotients in the Jacobian divide the junction noise by the
        // difference step, ~6e-6; at 1e-12 ADAN56 at P2 stalled at 1.1e-10)
        let tolerance = self.coupling().tolerance;
        self.coupling_mut().tolerance = tolerance.min(1e-15);
        // inertial two-port elements relax to their quasi-steady flow
        // instead of ringing with the vessels' compliance
        self.set_steady_elements(true);
        let result = solve(self);
        self.set_steady_elements(false);
        self.coupling_mut().tolerance = tolerance;
        result
    }
}

/// A semi-discretised system of vessels with its state, time, time
/// stepper, probes and stage hook: the one driver of the crate (see the
/// [module docs](self)). [`Solver`](crate::solver::Solver) and
/// [`NetworkSolver`](crate::solver::network::NetworkSolver) are its two
/// kinds.
pub struct Simulation<T: Real, D> {
    pub(crate) system: D,
    pub(crate) names: Vec<String>,
    stepper: Box<dyn TimeStepper<T, D>>,
    rule: TimeStep<T>,
    t: T,
    steps: usize,
    last_dt: T,
    last_speed: T,
    pub(crate) u: Vec<T>,
    previous: Vec<T>,
    hook: Option<Box<dyn StageHook<T> + Send + Sync>>,
    probes: Vec<TimeSeries<T>>,
    probe_vessels: Vec<usize>,
    floor: StepFloor<T>,
    /// The span of the run going on and its first step (see
    /// [`StepFloor::RelativeToRun`]).
    run_span: Option<T>,
    run_first_step: Option<T>,
}

impl<T: Real, D: VesselSystem<T>> Simulation<T, D> {
    /// A simulation of `system` from the state `u` at t = 0, its vessels
    /// named `names`, stepping with `stepper` by `rule`.
    pub(crate) fn new(
        system: D,
        names: Vec<String>,
        u: Vec<T>,
        stepper: Box<dyn TimeStepper<T, D>>,
        rule: TimeStep<T>,
    ) -> Result<Self, Error> {
        stepper.accepts(rule).map_err(Error::Configuration)?;
        Ok(Self {
            system,
            names,
            stepper,
            rule,
            t: T::zero(),
            steps: 0,
            last_dt: T::zero(),
            last_speed: T::zero(),
            previous: Vec::new(),
            u,
            hook: None,
            probes: Vec::new(),
            probe_vessels: Vec::new(),
            floor: StepFloor::default(),
            run_span: None,
            run_first_step: None,
        })
    }

    /// Current time.
    pub fn time(&self) -> T {
        self.t
    }

    /// Steps taken.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// The last time step taken (0 before the first step).
    pub fn last_time_step(&self) -> T {
        self.last_dt
    }

    /// How the time step is chosen.
    pub fn time_step_rule(&self) -> TimeStep<T> {
        self.rule
    }

    /// The time stepper.
    pub fn stepper(&self) -> &dyn TimeStepper<T, D> {
        self.stepper.as_ref()
    }

    /// Changes how the time step is chosen from the next step on (a
    /// smaller CFL number, or a fixed step, after a step that went
    /// non-physical, say); an error if the rule is unusable or the stepper
    /// cannot follow it (multirate takes a CFL number only).
    pub fn set_time_step(&mut self, rule: TimeStep<T>) -> Result<(), Error> {
        rule.validate()?;
        self.stepper.accepts(rule).map_err(Error::Configuration)?;
        self.rule = rule;
        Ok(())
    }

    /// How short a step may get before a run stops with
    /// [`Error::TimeStepCollapsed`] (default
    /// [`StepFloor::RelativeToRun`]`(1e-10)`: below 1e-10 of the run's span
    /// and a millionth of its first step); an error if the fraction or step
    /// is not positive and finite. The last step of `advance_to`,
    /// shortened to land on t_end, is never checked.
    ///
    /// ```
    /// use bloodflow1d::prelude::*;
    /// use bloodflow1d::solver::StepFloor;
    /// let vessel = Vessel::new(Uniform::new(10.0_f64, 0.5)?, SqrtAreaWall::new(2.0e6, 0.0)?,
    ///     PowerLawProfile::poiseuille(), Fluid::new(1.06, 0.035)?)?;
    /// let mut solver = SolverBuilder::new(ClassicalModel::new(vessel))
    ///     .elements(10)
    ///     .inlet(BoundaryCondition::flow(1.0))
    ///     .outlet(BoundaryCondition::pressure(0.0))
    ///     .build()?;
    /// // a floor above the stable step: the first step of the run stops it
    /// solver.set_step_floor(StepFloor::Absolute(1.0))?;
    /// let e = solver.advance_to(0.01).unwrap_err();
    /// assert!(matches!(e, Error::TimeStepCollapsed { .. }), "{e}");
    /// solver.set_step_floor(StepFloor::Off)?;
    /// solver.advance_to(0.01)?;
    /// # Ok::<(), bloodflow1d::Error>(())
    /// ```
    pub fn set_step_floor(&mut self, floor: StepFloor<T>) -> Result<(), Error> {
        floor.validate()?;
        self.floor = floor;
        Ok(())
    }

    /// The step floor ([`Simulation::set_step_floor`]).
    pub fn step_floor(&self) -> StepFloor<T> {
        self.floor
    }

    /// Replaces the time stepper from the next step on (its storage laid
    /// out for this state): a Runge–Kutta scheme of another tableau,
    /// `Box::new(RungeKutta::new(SspRk2.into(), 0))`, say. An error if it
    /// cannot follow the current rule or run the installed stage hook.
    pub fn set_time_stepper(
        &mut self,
        mut stepper: Box<dyn TimeStepper<T, D>>,
    ) -> Result<(), Error> {
        stepper.accepts(self.rule).map_err(Error::Configuration)?;
        if self.hook.is_some() && !stepper.runs_stage_hooks() {
            return Err(Error::Configuration(format!(
                "the time stepper `{}` does not run stage hooks, and one is installed",
                stepper.name()
            )));
        }
        stepper.resize(self.u.len());
        self.stepper = stepper;
        Ok(())
    }

    /// The time integrator's Runge–Kutta scheme.
    pub fn tableau(&self) -> &ShuOsherTableau<T> {
        self.stepper.tableau()
    }

    /// The semi-discretisation.
    pub fn system(&self) -> &D {
        &self.system
    }

    /// The semi-discretisation, mutably (to evaluate the right-hand side
    /// directly, e.g. for benchmarks).
    pub fn system_mut(&mut self) -> &mut D {
        &mut self.system
    }

    /// The full state vector (the layout is the system's:
    /// [`crate::numerics::semidiscretization`] for one vessel,
    /// [`crate::network::semidiscretization`] for a network).
    pub fn state_vector(&self) -> &[T] {
        &self.u
    }

    /// Number of vessels.
    pub fn vessel_count(&self) -> usize {
        self.names.len()
    }

    /// The vessels' names, in order (one vessel alone is `vessel`).
    pub fn vessel_names(&self) -> &[String] {
        &self.names
    }

    /// The index of the vessel named `name`.
    pub fn vessel_index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// Number of DG degrees of freedom of all vessels (N (k + 1) 2 each).
    pub fn degrees_of_freedom(&self) -> usize {
        self.system
            .vessels()
            .iter()
            .map(|v| v.operator().coefficients())
            .sum()
    }

    /// A bad vessel index as a typed error.
    fn check_vessel(&self, i: usize) -> Result<(), Error> {
        if i < self.names.len() {
            Ok(())
        } else {
            Err(ParameterError::new(
                "vessel",
                i as f64,
                "a vessel index (0..vessel_count(); by name: vessel_index)",
            )
            .into())
        }
    }

    /// Vessel `i`: its model, mesh and state, to evaluate and sample
    /// (an error if `i` is not a vessel index).
    pub fn vessel(&self, i: usize) -> Result<VesselView<'_, T, D>, Error> {
        self.check_vessel(i)?;
        Ok(VesselView { sim: self, i })
    }

    /// Vessel `i` whose index is known to be valid.
    pub(crate) fn vessel_unchecked(&self, i: usize) -> VesselView<'_, T, D> {
        VesselView { sim: self, i }
    }

    /// Replaces the steady unknowns (every vessel's coefficients and ends'
    /// state unknowns; the flux integrals are kept), after checking that
    /// the state is admissible everywhere (and a network's junctions
    /// solvable).
    pub fn set_state_vector(&mut self, u: &[T]) -> Result<(), Error> {
        if u.len() != self.u.len() {
            return Err(ParameterError::new(
                "u.len()",
                u.len() as f64,
                "the solver's state length",
            )
            .into());
        }
        let mut du = vec![T::zero(); u.len()];
        let t = self.time();
        self.system
            .rhs(t, u, &mut du)
            .map_err(|e| self.system.run_error(e, &self.names))?;
        let n = self.system.steady_len();
        self.u[..n].copy_from_slice(&u[..n]);
        self.stepper.forget_history();
        Ok(())
    }

    /// Replaces the condition at vessel `i`'s end on `side`, a boundary
    /// of the system, between runs (the state, the other ends' unknowns
    /// and the flux integrals are kept; the new end starts from the
    /// current state, see its [`EndCondition::initialize`]). Returns the
    /// condition replaced.
    pub fn set_boundary(
        &mut self,
        i: usize,
        side: Side,
        end: impl EndCondition<T, D::Model> + 'static,
    ) -> Result<End<T, D::Model>, Error> {
        self.set_boundary_boxed(i, side, Box::new(end))
    }

    pub(crate) fn set_boundary_boxed(
        &mut self,
        i: usize,
        side: Side,
        end: End<T, D::Model>,
    ) -> Result<End<T, D::Model>, Error> {
        self.check_vessel(i)?;
        end.validate(side.name())?;
        let t = self.time();
        let (u, previous) = self.system.replace_end(i, side, end, t, &self.u)?;
        self.u = u;
        self.stepper.resize(self.u.len());
        Ok(previous)
    }

    /// Solves for the steady state with the given boundary conditions in
    /// place of the system's (a steady inflow at its mean, say), then puts
    /// the system's own conditions back: the state is left at that steady
    /// state, Windkessel capacitors charged, as a start for a periodic run
    /// (see [`Simulation::run_periodic`]).
    pub fn settle_with(
        &mut self,
        newton: &SteadySolver,
        ends: Vec<(usize, Side, End<T, D::Model>)>,
    ) -> Result<NewtonReport, Error> {
        let mut originals = Vec::with_capacity(ends.len());
        let mut failed = None;
        for (i, side, end) in ends {
            match self.set_boundary_boxed(i, side, end) {
                Ok(previous) => originals.push((i, side, previous)),
                Err(e) => {
                    failed = Some(e);
                    break;
                }
            }
        }
        let result = match failed {
            None => newton.solve(self),
            Some(e) => Err(e),
        };
        // the system's own conditions back, whatever happened (last
        // replaced first)
        for (i, side, end) in originals.into_iter().rev() {
            self.set_boundary_boxed(i, side, end)?;
        }
        result
    }

    /// The rates du/dt = L(t, u) of the whole state vector at the current
    /// state (allocates; for post-processing).
    pub fn rates(&mut self) -> Result<Vec<T>, Error> {
        let mut du = vec![T::zero(); self.u.len()];
        let t = self.time();
        self.system
            .rhs(t, &self.u, &mut du)
            .map_err(|e| self.system.run_error(e, &self.names))?;
        Ok(du)
    }

    /// Cross-section data (A, Q, their z-derivatives and ∂A/∂t of the
    /// discrete solution) of vessel `i` at the given positions, as the
    /// input of the radial reconstruction ([`crate::radial`]).
    pub fn vessel_sections(
        &mut self,
        i: usize,
        z: &[T],
    ) -> Result<Vec<crate::radial::Section<T>>, Error> {
        self.check_vessel(i)?;
        let rates = self.rates()?;
        let view = self.vessel_unchecked(i);
        let op = view.operator();
        let range = self.system.steady_range(i);
        z.iter()
            .map(|&z| {
                let (u, du) = view.state_at(z)?;
                // the rates as a DG field of the vessel
                let rates = &rates[range.clone()];
                let (ut, _) = located(op, z, |e, xi| op.evaluate_in(rates, e, xi))
                    .map_err(|e| self.system.vessel_error(i, e, &self.names))?;
                let p = sample_point(op, z);
                Ok(crate::radial::Section {
                    reference_radius: op.law().reference_radius(&p),
                    reference_radius_z: op.law().reference_radius_derivative(&p),
                    z,
                    area: u[0],
                    flow: u[1],
                    area_z: du[0],
                    flow_z: du[1],
                    area_t: ut[0],
                })
            })
            .collect()
    }

    /// Installs a stage hook (a limiter, say), run after every Runge–Kutta
    /// stage; an error if the time stepper does not run hooks (multirate).
    pub fn set_stage_hook(
        &mut self,
        hook: Box<dyn StageHook<T> + Send + Sync>,
    ) -> Result<(), Error> {
        if !self.stepper.runs_stage_hooks() {
            return Err(Error::Configuration(format!(
                "the time stepper `{}` does not run stage hooks",
                self.stepper.name()
            )));
        }
        self.hook = Some(hook);
        Ok(())
    }

    /// Adds a probe in vessel `i` at z in [0, L_i], recording after every
    /// `every`-th step (`every` >= 1); returns its index in
    /// [`Simulation::probes`].
    pub fn add_vessel_probe(
        &mut self,
        i: usize,
        name: impl Into<String>,
        z: T,
        every: usize,
    ) -> Result<usize, Error> {
        let view = self.vessel(i)?;
        let l = view.model().length();
        check("z", z, "a probe position in [0, L] of the vessel", |z| {
            z >= T::zero() && z <= l
        })?;
        if every == 0 {
            return Err(ParameterError::new(
                "every",
                0.0,
                "a recording interval of at least 1 step",
            )
            .into());
        }
        let first = view.evaluate(z)?;
        let mut series = TimeSeries::new(Probe {
            name: name.into(),
            z,
            every,
        });
        series.push(self.time(), &first);
        self.probes.push(series);
        self.probe_vessels.push(i);
        Ok(self.probes.len() - 1)
    }

    /// Probes at every vessel's inlet, middle and outlet, recording every
    /// `every` steps: named `inlet`, `mid` and `outlet` for one vessel,
    /// `<vessel>/inlet`, `<vessel>/mid` and `<vessel>/outlet` in a network.
    pub fn add_standard_probes(&mut self, every: usize) -> Result<(), Error> {
        for i in 0..self.names.len() {
            let l = self.system.vessels()[i].operator().law().length();
            let prefix = if D::NETWORK {
                format!("{}/", self.names[i])
            } else {
                String::new()
            };
            self.add_vessel_probe(i, format!("{prefix}inlet"), T::zero(), every)?;
            self.add_vessel_probe(i, format!("{prefix}mid"), l * T::of(0.5), every)?;
            self.add_vessel_probe(i, format!("{prefix}outlet"), l, every)?;
        }
        Ok(())
    }

    /// The probes' time series.
    pub fn probes(&self) -> &[TimeSeries<T>] {
        &self.probes
    }

    /// The vessel of each probe.
    pub fn probe_vessels(&self) -> &[usize] {
        &self.probe_vessels
    }

    /// Forgets what the probes recorded (they keep recording).
    pub fn clear_probes(&mut self) {
        self.probes.iter_mut().for_each(TimeSeries::clear);
    }

    fn record(&mut self) -> Result<(), Error> {
        let steps = self.steps;
        for k in 0..self.probes.len() {
            let p = &self.probes[k].probe;
            if steps.is_multiple_of(p.every) {
                let s = self.vessel_unchecked(self.probe_vessels[k]).evaluate(p.z)?;
                let t = self.t;
                self.probes[k].push(t, &s);
            }
        }
        Ok(())
    }

    fn step_limited(&mut self, max_dt: Option<T>) -> Result<T, Error> {
        let mut nohook = NoHook;
        let hook: &mut dyn StageHook<T> = match self.hook.as_mut() {
            Some(h) => h.as_mut(),
            None => &mut nohook,
        };
        let taken = self
            .stepper
            .step(
                &mut self.system,
                self.t,
                &mut self.u,
                self.rule,
                max_dt,
                hook,
            )
            .map_err(|e| self.system.run_error(e, &self.names))?;
        self.t += taken.dt;
        self.steps += 1;
        self.last_dt = taken.dt;
        self.last_speed = taken.speed;
        if !self.probes.is_empty() {
            self.record()?;
        }
        let shortened = max_dt.is_some_and(|m| taken.dt >= m);
        if self.run_span.is_some() && self.run_first_step.is_none() {
            self.run_first_step = Some(taken.dt);
        }
        let floor = self.floor.for_run(self.run_span, self.run_first_step);
        if taken.dt < floor && !shortened {
            return Err(Error::TimeStepCollapsed {
                t: self.t.as_f64(),
                dt: taken.dt.as_f64(),
                floor: floor.as_f64(),
                cause: self.collapse_cause(taken.dt),
            });
        }
        Ok(taken.dt)
    }

    /// What limits a collapsed step `dt`, and its likely cause: the
    /// waves where they are fastest, or else the relaxation of an end or a
    /// 0D element.
    fn collapse_cause(&self, dt: T) -> String {
        let cfl = match self.rule {
            TimeStep::Cfl(c) => c,
            TimeStep::Fixed(_) => return "the fixed time step is below the floor".into(),
        };
        // (wave step, vessel, z, state, speed) where the waves are fastest
        let mut fastest: Option<(T, usize, T, State<T>, T)> = None;
        for i in 0..self.vessel_count() {
            let v = self.vessel_unchecked(i);
            let op = v.operator();
            if let Some((z, s, speed)) = op.fastest_end_state(v.coefficients()) {
                let step = op.stable_time_step(cfl, speed);
                if fastest.is_none_or(|f| step < f.0) {
                    fastest = Some((step, i, z, s, speed));
                }
            }
        }
        match fastest {
            Some((step, i, z, s, speed)) if step <= dt * T::of(1.01) => format!(
                "the waves are fastest at z = {} in vessel `{}` (A = {:e}, Q = {:e}, wave speed \
                 {:e}): a state going singular there (a stenosis throat closing, a wave \
                 steepening into a shock: refine the mesh there, lower the inflow or add a \
                 stenosis loss)",
                z.as_f64(),
                self.names[i],
                s[0].as_f64(),
                s[1].as_f64(),
                speed.as_f64()
            ),
            _ => "an end or a 0D element relaxes this fast (its relaxation time τ caps the \
                  step at 2 CFL τ): a compliance or resistance far too small, or in the wrong \
                  units"
                .into(),
        }
    }

    fn progress(&self, dt: T, start: Instant) -> Progress<'_, T> {
        Progress {
            t: self.time(),
            steps: self.steps(),
            dt,
            residual: None,
            cycle: None,
            periodic_distance: None,
            wall: start.elapsed(),
            state: &self.u,
            probes: &self.probes,
        }
    }

    /// One time step; returns dt.
    pub fn step(&mut self) -> Result<T, Error> {
        self.step_limited(None)
    }

    /// Takes `n` steps.
    pub fn advance_steps(&mut self, n: usize) -> Result<RunReport<T>, Error> {
        let start = Instant::now();
        for _ in 0..n {
            self.step()?;
        }
        Ok(RunReport::new(
            self.time(),
            n,
            start.elapsed(),
            StopReason::Reached,
        ))
    }

    /// Advances to exactly `t_end` (the last step is shortened); `t_end`
    /// earlier than now is an error.
    pub fn advance_to(&mut self, t_end: T) -> Result<RunReport<T>, Error> {
        self.advance_to_with(t_end, &mut ())
    }

    /// [`Simulation::advance_to`] with an observer.
    pub fn advance_to_with(
        &mut self,
        t_end: T,
        observer: &mut impl Observer<T>,
    ) -> Result<RunReport<T>, Error> {
        advance_to(self, t_end, observer)
    }

    /// Marches until the relative change per unit time falls below the
    /// tolerance (see [`RunReport::residual`]).
    pub fn run_to_steady(&mut self, criterion: SteadyCriterion<T>) -> Result<RunReport<T>, Error> {
        self.run_to_steady_with(criterion, &mut ())
    }

    /// [`Simulation::run_to_steady`] with an observer.
    pub fn run_to_steady_with(
        &mut self,
        criterion: SteadyCriterion<T>,
        observer: &mut impl Observer<T>,
    ) -> Result<RunReport<T>, Error> {
        check(
            "tolerance",
            criterion.tolerance,
            "a positive tolerance",
            |x| x > T::zero(),
        )?;
        check("max_time", criterion.max_time, "a finite time", |_| true)?;
        self.set_run_span(Some(criterion.max_time - self.time()));
        let result = self.march_to_steady(criterion, observer);
        self.set_run_span(None);
        result
    }

    /// [`Simulation::run_to_steady_with`] within its span.
    fn march_to_steady(
        &mut self,
        criterion: SteadyCriterion<T>,
        observer: &mut impl Observer<T>,
    ) -> Result<RunReport<T>, Error> {
        let start = Instant::now();
        let steps0 = self.steps();
        let n = self.system.steady_len();
        self.previous.resize(n, T::zero());
        let mut residual = T::infinity();
        while self.time() < criterion.max_time {
            self.previous[..n].copy_from_slice(&self.u[..n]);
            let dt = self.step()?;
            // the previous state becomes the rate (u^{n+1} - u^n)/dt in place
            for (r, &now) in self.previous[..n].iter_mut().zip(&self.u[..n]) {
                *r = (now - *r) / dt;
            }
            let speed = self.last_speed;
            residual = T::of(self.system.residual_norm(&self.u, speed, &self.previous));
            let stop = if residual < criterion.tolerance {
                Some(StopReason::Reached)
            } else {
                let mut p = self.progress(dt, start);
                p.residual = Some(residual);
                (!observer.observe(&p)).then_some(StopReason::Observer)
            };
            if let Some(stop) = stop {
                let mut report =
                    RunReport::new(self.time(), self.steps() - steps0, start.elapsed(), stop);
                report.residual = Some(residual);
                return Ok(report);
            }
        }
        Err(Error::SteadyStateNotReached {
            t: self.time().as_f64(),
            steps: self.steps() - steps0,
            residual: residual.as_f64(),
            tolerance: criterion.tolerance.as_f64(),
        })
    }

    /// Runs cardiac cycles until the criterion's measure is below its
    /// tolerance at every probe (if no probe was added, every vessel's
    /// inlet, middle and outlet are probed, about 2000 records a cycle: see
    /// [`Simulation::add_standard_probes`]): by default the distance from
    /// the periodic state estimated from the RMS changes of pressure
    /// between consecutive cycles
    /// ([`PeriodicMeasure::Distance`](crate::solver::PeriodicMeasure::Distance)),
    /// or that change itself
    /// ([`PeriodicMeasure::Change`](crate::solver::PeriodicMeasure::Change));
    /// the pressure is sampled at `samples_per_cycle` instants of each
    /// cycle. Cycles start at the current time; the period is the inlet's
    /// (the first boundary inlet with a periodic waveform) unless the
    /// criterion gives one. The report gives the cycles run, the last
    /// change and (from the third cycle) the estimated distance; the probes
    /// hold the last cycle.
    ///
    /// ```
    /// use bloodflow1d::prelude::*;
    /// let vessel = Vessel::new(Uniform::new(10.0, 0.5)?, SqrtAreaWall::new(2.0e6, 0.0)?,
    ///     PowerLawProfile::poiseuille(), Fluid::new(1.06, 0.035)?)?;
    /// let inflow = FourierSeries::new(0.8, 5.0, vec![3.0], vec![2.0])?;
    /// let mut solver = SolverBuilder::new(ClassicalModel::new(vessel))
    ///     .elements(10)
    ///     .inlet(BoundaryCondition::flow(inflow))
    ///     .outlet(ThreeElementWindkessel::new(100.0, 2000.0, 2.0e-4, 0.0)?)
    ///     .build()?;
    /// let report = solver.run_periodic(PeriodicCriterion::cgs())?;
    /// // within 1 mmHg (in dyn/cm²) of the periodic state, by the estimate
    /// assert!(report.periodic_distance.unwrap() < 1333.22);
    /// assert!(report.periodic_change.unwrap() <= report.periodic_distance.unwrap());
    /// # Ok::<(), bloodflow1d::Error>(())
    /// ```
    pub fn run_periodic(&mut self, criterion: PeriodicCriterion<T>) -> Result<RunReport<T>, Error> {
        self.run_periodic_with(criterion, &mut ())
    }

    /// [`Simulation::run_periodic`] with an observer.
    pub fn run_periodic_with(
        &mut self,
        criterion: PeriodicCriterion<T>,
        observer: &mut impl Observer<T>,
    ) -> Result<RunReport<T>, Error> {
        if self.probes.is_empty() {
            let every = self.default_probe_interval(criterion.period)?;
            self.add_standard_probes(every)?;
        }
        run_periodic(self, criterion, observer)
    }

    /// The recording interval of the standard probes a periodic run adds
    /// when it has none: about 2000 records a cycle (at the current stable
    /// step; fewer with multirate's longer macro steps), whatever the mesh,
    /// so that their memory stays bounded; every step if the period is not
    /// known here.
    fn default_probe_interval(&mut self, period: Option<T>) -> Result<usize, Error> {
        let Some(period) = period.or_else(|| self.system.inlet_period()) else {
            return Ok(1);
        };
        let mut rates = vec![T::zero(); self.u.len()];
        let speed = self
            .system
            .rhs(self.t, &self.u, &mut rates)
            .map_err(|e| self.system.run_error(e, &self.names))?;
        let dt = step_by_rule(self.rule, &self.system, self.t, speed, None)
            .map_err(|e| self.system.run_error(e, &self.names))?;
        let every = (period / (dt * T::of(2000.0))).floor().as_f64();
        Ok(if every >= 1.0 { every as usize } else { 1 })
    }
}

impl<T: Real, D: VesselSystem<T>> Marching<T> for Simulation<T, D> {
    fn now(&self) -> T {
        self.t
    }
    fn step_count(&self) -> usize {
        self.steps
    }
    fn last_dt(&self) -> T {
        self.last_dt
    }
    fn step_limited(&mut self, max_dt: Option<T>) -> Result<T, Error> {
        Simulation::step_limited(self, max_dt)
    }
    fn progress(&self, dt: T, start: Instant) -> Progress<'_, T> {
        Simulation::progress(self, dt, start)
    }
    fn inlet_period(&self) -> Option<T> {
        self.system.inlet_period()
    }
    fn probe_count(&self) -> usize {
        self.probes.len()
    }
    fn forget_probes(&mut self) {
        self.clear_probes();
    }
    fn set_run_span(&mut self, span: Option<T>) {
        self.run_span = span;
        self.run_first_step = None;
    }
    fn probe_pressures(&self, out: &mut [T]) -> Result<(), Error> {
        for (k, o) in out.iter_mut().enumerate() {
            *o = self
                .vessel_unchecked(self.probe_vessels[k])
                .evaluate(self.probes[k].probe.z)?
                .pressure;
        }
        Ok(())
    }
}

impl SteadySolver {
    /// Drives `simulation` to its steady state in place (every vessel's DG
    /// coefficients and ends' state unknowns, a Windkessel's capacitor
    /// pressure say; a network's junctions are solved inside every
    /// residual). On failure it keeps the best state reached (the smallest
    /// residual) and the error carries the residual history. Any source
    /// discretisation that provides its Jacobian
    /// ([`SourceDiscretization::source_jacobian`]) is accepted.
    pub fn solve<T: Real, D: VesselSystem<T>>(
        &self,
        simulation: &mut Simulation<T, D>,
    ) -> Result<NewtonReport, Error> {
        self.solve_with(
            simulation,
            &mut crate::numerics::newton::NewtonWorkspace::new(),
        )
    }

    /// [`SteadySolver::solve`] with the sparsity analysis of the Newton
    /// systems kept in `workspace` and reused by the next solve of the same
    /// pattern (the same meshes, degrees, ends and junctions).
    pub fn solve_with<T: Real, D: VesselSystem<T>>(
        &self,
        simulation: &mut Simulation<T, D>,
        workspace: &mut crate::numerics::newton::NewtonWorkspace,
    ) -> Result<NewtonReport, Error> {
        let t = simulation.time();
        let Simulation {
            system,
            u,
            stepper,
            names,
            ..
        } = simulation;
        let result = system.with_steady_settings(|s| self.solve_problem_with(s, t, u, workspace));
        stepper.forget_history();
        result.map_err(|e| system.named_error(e, names))
    }

    /// [`SteadySolver::solve`] for a network (the same function).
    #[deprecated(
        since = "0.1.0",
        note = "use `SteadySolver::solve`, which takes any simulation"
    )]
    pub fn solve_network<T: Real, D: VesselSystem<T>>(
        &self,
        network: &mut Simulation<T, D>,
    ) -> Result<NewtonReport, Error> {
        self.solve(network)
    }
}

/// One vessel of a [`Simulation`] (from [`Simulation::vessel`]): its
/// model, mesh and discrete state, evaluated anywhere in it.
pub struct VesselView<'a, T: Real, D> {
    sim: &'a Simulation<T, D>,
    i: usize,
}

impl<'a, T: Real, D: VesselSystem<T>> VesselView<'a, T, D> {
    /// The vessel's index.
    pub fn index(&self) -> usize {
        self.i
    }

    /// The vessel's name.
    pub fn name(&self) -> &'a str {
        &self.sim.names[self.i]
    }

    /// The vessel's semi-discretisation (its DG operator and ends).
    pub fn system(&self) -> &'a VesselDiscretization<T, D> {
        &self.sim.system.vessels()[self.i]
    }

    /// The vessel's DG operator (model, mesh, degree).
    pub fn operator(&self) -> &'a DgOperator<T, D::Model, D::Flux, D::Source> {
        self.system().operator()
    }

    /// The vessel's model.
    pub fn model(&self) -> &'a D::Model {
        self.operator().law()
    }

    /// The vessel's mesh.
    pub fn mesh(&self) -> &'a Mesh<T> {
        self.operator().mesh()
    }

    /// The vessel's polynomial degree k.
    pub fn degree(&self) -> usize {
        self.operator().reference_element().degree
    }

    /// The vessel's steady unknowns (its DG coefficients, `[(e * (k+1) +
    /// j) * 2 + v]`, v = 0: A, v = 1: Q, then its ends' state unknowns).
    fn steady(&self) -> &'a [T] {
        &self.sim.u[self.sim.system.steady_range(self.i)]
    }

    /// The vessel's DG coefficients, `[(e * (k+1) + j) * 2 + v]` (v = 0:
    /// A, v = 1: Q).
    pub fn coefficients(&self) -> &'a [T] {
        &self.steady()[..self.operator().coefficients()]
    }

    fn in_vessel(&self, e: Error) -> Error {
        self.sim.system.vessel_error(self.i, e, &self.sim.names)
    }

    /// A, Q, U and p at z in [0, L].
    pub fn evaluate(&self, z: T) -> Result<Sample<T>, Error> {
        evaluate(self.operator(), self.steady(), z, self.sim.time()).map_err(|e| self.in_vessel(e))
    }

    /// The discrete state (A, Q) and its z-derivative at z in [0, L]. At an
    /// element interface (within 1e-9 of the element width) the mean of the
    /// two traces is returned, except at a breakpoint of the vessel's
    /// properties, where the trace from the right is (the side whose
    /// coefficients a sample there takes).
    pub fn state_at(&self, z: T) -> Result<(State<T>, State<T>), Error> {
        state_at(self.operator(), self.steady(), z).map_err(|e| self.in_vessel(e))
    }

    /// Samples at `n >= 2` evenly spaced points of [0, L] (ends included).
    pub fn sample(&self, n: usize) -> Result<Vec<Sample<T>>, Error> {
        if n < 2 {
            return Err(ParameterError::new("n", n as f64, "at least 2 sample points").into());
        }
        let l = self.model().length();
        (0..n)
            .map(|i| {
                let z = if i == n - 1 {
                    l
                } else {
                    l * T::of_usize(i) / T::of_usize(n - 1)
                };
                self.evaluate(z)
            })
            .collect()
    }

    /// Writes `n` evenly spaced samples as CSV with header `z,area,flow,velocity,pressure`.
    pub fn write_csv(&self, path: impl AsRef<std::path::Path>, n: usize) -> Result<(), Error> {
        crate::solver::write_samples_csv(path, &self.sample(n)?)
    }

    /// The vessel's volume ∫ A dz.
    pub fn volume(&self) -> T {
        volume(self.operator(), self.steady())
    }

    /// The auxiliary unknown `name` of the vessel's end on `side` (a
    /// Windkessel's `"capacitor_pressure"`, or the flux integrals
    /// `"flux_integral_0"`/`"flux_integral_1"`).
    pub fn auxiliary(&self, side: Side, name: &str) -> Option<T> {
        self.sim
            .system
            .auxiliary_index(self.i, side, name)
            .map(|k| self.sim.u[k])
    }

    /// Time integrals of the numerical fluxes through the vessel's two ends
    /// since t = 0: (∫ F*(0) dt, ∫ F*(L) dt); component 0 is the volume that
    /// entered at z = 0 and left at z = L.
    pub fn flux_integrals(&self) -> (State<T>, State<T>) {
        let [a, b] = FLUX_INTEGRALS;
        let get = |side, name| {
            self.auxiliary(side, name)
                .expect("flux integrals are laid out")
        };
        (
            State::new(get(Side::Left, a), get(Side::Left, b)),
            State::new(get(Side::Right, a), get(Side::Right, b)),
        )
    }

    /// The boundary state at one end (the exterior state its condition
    /// imposes, from which the end flux is formed), as a sample: at an
    /// outlet model this is where its pressure–flow relation holds exactly,
    /// while the interior trace ([`VesselView::evaluate`]) differs from it
    /// by the discretisation error. An end in a junction has no condition
    /// of its own (an error).
    pub fn end_sample(&self, side: Side) -> Result<Sample<T>, Error> {
        let own = self.sim.system.vessel_state(self.i, &self.sim.u);
        let v = self
            .system()
            .end_value(side, self.sim.time(), &own)
            .map_err(|e| self.in_vessel(e.into()))?;
        let u = v.exterior;
        let op = self.operator();
        let p = op.end_point(side);
        Ok(Sample {
            z: op.end_z(side),
            area: u[0],
            flow: u[1],
            velocity: u[1] / u[0],
            pressure: self.model().pressure(&u, p),
        })
    }
}
