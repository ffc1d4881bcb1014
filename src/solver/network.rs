//! The solver for a network of vessels: a [`NetworkBuilder`] takes one
//! [`SolverBuilder`] per vessel (its model, mesh, degree, numerical flux
//! and the conditions at its boundary ends) and the junctions, and
//! assembles a [`NetworkSolver`], which advances the network in time (to a
//! time or to a periodic state), finds its steady state by Newton's method
//! and records probes in every vessel.
//!
//! Every vessel has its own model value, so one network may mix the
//! classical and the extended model (through
//! [`AnyModel`](crate::physics::any_model::AnyModel)), tube laws and
//! closures of different parameters, meshes and degrees.

use std::time::Instant;

use crate::Real;
use crate::error::{Error, NumericsError, ParameterError, check};
use crate::network::junction::{JunctionCoupling, JunctionSolution};
use crate::network::multirate::Multirate;
use crate::network::semidiscretization::NetworkSemidiscretization;
use crate::network::topology::{EndRole, Topology, VesselEnd};
use crate::numerics::dg::DgOperator;
use crate::numerics::ends::{EndCondition, Side, SuppliedEnd};
use crate::numerics::flux::{LocalLaxFriedrichs, NumericalFlux};
use crate::numerics::law::State;
use crate::numerics::newton::{NewtonReport, SteadyProblem, SteadySolver};
use crate::numerics::semidiscretization::FLUX_INTEGRALS;
use crate::numerics::source::{Pointwise, SourceDiscretization};
use crate::numerics::time::{
    NoHook, SemiDiscretization, ShuOsherTableau, SspRk3, TimeLoop, TimeStep,
};
use crate::physics::loss::TwoPort;
use crate::physics::model::Model;
use crate::solver::builder::{DEFAULT_CFL, End, SolverBuilder};
use crate::solver::observer::{Observer, Progress};
use crate::solver::probe::{Probe, TimeSeries};
use crate::solver::report::{PeriodicCriterion, RunReport};
use crate::solver::run::{Marching, advance_to, run_periodic};
use crate::solver::{Sample, evaluate, volume};

/// A vessel of a network under construction, by its index.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct VesselId(pub usize);

impl VesselId {
    /// Its inlet (z = 0).
    pub fn inlet(self) -> VesselEnd {
        VesselEnd::inlet(self.0)
    }
    /// Its outlet (z = L).
    pub fn outlet(self) -> VesselEnd {
        VesselEnd::outlet(self.0)
    }
}

/// How a network advances in time.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TimeStepping {
    /// Every vessel takes the smallest stable step of the network (the
    /// default).
    #[default]
    Global,
    /// Each vessel takes a power-of-two fraction of a macro step near its
    /// own stable step, with at most `max_levels` rates
    /// ([`crate::network::multirate`]).
    Multirate {
        /// The largest number of levels (rates 1, 1/2, ..., 1/2^(max_levels - 1)).
        max_levels: usize,
    },
}

/// Builder for a [`NetworkSolver`].
///
/// Each vessel is configured with its own [`SolverBuilder`]: its model,
/// elements, degree, quadrature, numerical flux, source discretisation,
/// initial state, and the conditions at those of its ends that are
/// boundaries of the network (an end in a junction must have none). The
/// time step and the time integrator are the network's (set here; those of
/// the vessel builders are not used).
///
/// An aortic bifurcation:
///
/// ```
/// use bloodflow1d::prelude::*;
/// use bloodflow1d::solver::network::NetworkBuilder;
/// let vessel = |l: f64, r: f64, e: f64, h: f64| -> Result<_, Error> {
///     let wall = SqrtAreaWall::thin_shell(h, e, 0.5, r, 0.0)?;
///     Ok(ClassicalModel::new(Vessel::new(Uniform::new(l, r)?, wall,
///         PowerLawProfile::from_gamma(9.0)?, Fluid::with_dynamic_viscosity(1060.0, 4e-3)?)?))
/// };
/// let mut net = NetworkBuilder::new();
/// let parent = net.add_vessel("parent", SolverBuilder::new(vessel(0.086, 7.6e-3, 5e5, 9e-4)?)
///     .elements(8).inlet(BoundaryCondition::flow(1e-5)));
/// let mut daughter = |name| -> Result<_, Error> {
///     let outlet = ThreeElementWindkessel::new(6.8e7, 3.1e9, 3.7e-10, 0.0)?;
///     Ok(net.add_vessel(name, SolverBuilder::new(vessel(0.085, 5.5e-3, 7e5, 6.8e-4)?)
///         .elements(8).outlet(outlet)))
/// };
/// let (d1, d2) = (daughter("d1")?, daughter("d2")?);
/// net.join([parent.outlet(), d1.inlet(), d2.inlet()]);
/// let mut solver = net.build()?;
/// SteadySolver::default().solve_network(&mut solver)?;
/// // Poiseuille: the outlets carry half the inflow each, at p = Q (R1 + R2)
/// let outlet = solver.evaluate(d1.0, 0.085)?;
/// assert!((outlet.flow - 5e-6).abs() < 1e-9);
/// assert!((outlet.pressure - 5e-6 * (6.8e7 + 3.1e9)).abs() < 1.0);
/// # Ok::<(), bloodflow1d::Error>(())
/// ```
pub struct NetworkBuilder<T: Real, M, F = LocalLaxFriedrichs, S = Pointwise> {
    vessels: Vec<(String, SolverBuilder<T, M, F, S>)>,
    junctions: Vec<Vec<VesselEnd>>,
    /// Two-port elements, by junction.
    elements: Vec<(usize, Box<dyn TwoPort<T>>)>,
    coupling: JunctionCoupling,
    time_step: TimeStep<T>,
    tableau: ShuOsherTableau<T>,
    stepping: TimeStepping,
}

impl<T: Real, M: Model<T>, F: NumericalFlux<T, M>, S: SourceDiscretization<T, M>> Default
    for NetworkBuilder<T, M, F, S>
{
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Real, M: Model<T>, F: NumericalFlux<T, M>, S: SourceDiscretization<T, M>>
    NetworkBuilder<T, M, F, S>
{
    /// An empty network: SSP-RK3 at CFL 0.5 (the global stable step of all
    /// vessels), junctions with total-pressure continuity.
    pub fn new() -> Self {
        Self {
            vessels: Vec::new(),
            junctions: Vec::new(),
            elements: Vec::new(),
            coupling: JunctionCoupling::default(),
            time_step: TimeStep::Cfl(T::of(DEFAULT_CFL)),
            tableau: SspRk3.into(),
            stepping: TimeStepping::Global,
        }
    }

    /// Global (default) or multirate time stepping.
    pub fn time_stepping(&mut self, stepping: TimeStepping) -> &mut Self {
        self.stepping = stepping;
        self
    }

    /// Adds a vessel named `name` (unique in the network), configured by
    /// `vessel`; returns its id.
    pub fn add_vessel(
        &mut self,
        name: impl Into<String>,
        vessel: SolverBuilder<T, M, F, S>,
    ) -> VesselId {
        self.vessels.push((name.into(), vessel));
        VesselId(self.vessels.len() - 1)
    }

    /// Joins vessel ends at a junction (two or more ends).
    pub fn join(&mut self, ends: impl IntoIterator<Item = VesselEnd>) -> &mut Self {
        self.junctions.push(ends.into_iter().collect());
        self
    }

    /// Joins two vessel ends through a 0D two-port element (a lumped
    /// stenosis, [`crate::physics::loss::LumpedStenosis`]): flow out of
    /// `from` passes the element into `to`, with P_from - P_to = R(q) +
    /// L dq/dt in the pressure of the [`JunctionCoupling`] (total by
    /// default). An element with inertance L > 0 adds its flow q to the
    /// network's unknowns and cannot be used with multirate stepping.
    ///
    /// ```
    /// use bloodflow1d::prelude::*;
    /// use bloodflow1d::physics::loss::{LumpedStenosis, YoungTsai};
    /// use bloodflow1d::solver::network::NetworkBuilder;
    /// let fluid = Fluid::with_dynamic_viscosity(1060.0_f64, 4e-3)?;
    /// let vessel = || -> Result<_, Error> {
    ///     let wall = SqrtAreaWall::thin_shell(4e-4, 4e5, 0.5, 2e-3, 0.0)?;
    ///     Ok(ClassicalModel::new(Vessel::new(Uniform::new(0.05, 2e-3)?, wall,
    ///         PowerLawProfile::poiseuille(), fluid)?))
    /// };
    /// // a 70 % (area) coronary lesion, 1 cm long, between two segments
    /// let lesion = YoungTsai::new(4e-3, 4e-3 * 0.3_f64.sqrt(), 0.01)?;
    /// let mut net = NetworkBuilder::new();
    /// let a = net.add_vessel("proximal", SolverBuilder::new(vessel()?).elements(4)
    ///     .inlet(BoundaryCondition::flow(1e-6)));
    /// let b = net.add_vessel("distal", SolverBuilder::new(vessel()?).elements(4)
    ///     .outlet(Resistance::new(8e9, 0.0)?));
    /// net.join_through(a.outlet(), b.inlet(), LumpedStenosis::new(lesion, &fluid));
    /// let mut solver = net.build()?;
    /// SteadySolver::default().solve_network(&mut solver)?;
    /// let drop = solver.evaluate(a.0, 0.05)?.pressure - solver.evaluate(b.0, 0.0)?.pressure;
    /// assert!(drop > 0.0 && (solver.element_flow(0).unwrap() - 1e-6).abs() < 1e-12);
    /// # Ok::<(), bloodflow1d::Error>(())
    /// ```
    pub fn join_through(
        &mut self,
        from: VesselEnd,
        to: VesselEnd,
        element: impl TwoPort<T> + 'static,
    ) -> &mut Self {
        self.junctions.push(vec![from, to]);
        self.elements
            .push((self.junctions.len() - 1, Box::new(element)));
        self
    }

    /// How junctions are solved (default [`JunctionCoupling::default`]).
    pub fn coupling(&mut self, coupling: JunctionCoupling) -> &mut Self {
        self.coupling = coupling;
        self
    }

    /// CFL number in (0, 1] of the global time step (default 0.5).
    pub fn cfl(&mut self, cfl: T) -> &mut Self {
        self.time_step = TimeStep::Cfl(cfl);
        self
    }

    /// A fixed time step instead of the CFL condition.
    pub fn fixed_time_step(&mut self, dt: T) -> &mut Self {
        self.time_step = TimeStep::Fixed(dt);
        self
    }

    /// The time integrator (default [`SspRk3`]).
    pub fn time_stepper(&mut self, tableau: impl Into<ShuOsherTableau<T>>) -> &mut Self {
        self.tableau = tableau.into();
        self
    }

    /// Validates the topology and every vessel, and assembles the solver.
    pub fn build(self) -> Result<NetworkSolver<T, M, F, S>, Error> {
        let n = self.vessels.len();
        for (i, (name, _)) in self.vessels.iter().enumerate() {
            if self.vessels[..i].iter().any(|(other, _)| other == name) {
                return Err(Error::Configuration(format!(
                    "two vessels are named `{name}`; vessel names must be unique"
                )));
            }
        }
        if let TimeStep::Cfl(c) = self.time_step {
            check("cfl", c, "a CFL number in (0, 1]", |c| {
                c > T::zero() && c <= T::one()
            })?;
        }
        if let TimeStep::Fixed(dt) = self.time_step {
            check("time_step", dt, "a positive time step", |d| d > T::zero())?;
        }
        let multirate = match self.stepping {
            TimeStepping::Global => None,
            TimeStepping::Multirate { max_levels } => {
                if !(1..=16).contains(&max_levels) {
                    return Err(ParameterError::new(
                        "max_levels",
                        max_levels as f64,
                        "between 1 and 16 multirate levels",
                    )
                    .into());
                }
                if matches!(self.time_step, TimeStep::Fixed(_)) {
                    return Err(Error::Configuration(
                        "multirate stepping chooses its steps from the CFL condition; it \
                         cannot take a fixed time step"
                            .into(),
                    ));
                }
                Some(max_levels)
            }
        };
        check(
            "coupling.tolerance",
            self.coupling.tolerance,
            "a positive junction tolerance",
            |x| x > 0.0,
        )?;
        let topology = Topology::new(n, self.junctions)?;
        let mut names = Vec::with_capacity(n);
        let mut systems = Vec::with_capacity(n);
        let mut states = Vec::with_capacity(n);
        for (i, (name, mut b)) in self.vessels.into_iter().enumerate() {
            for side in Side::BOTH {
                let end = VesselEnd { vessel: i, side };
                let given = match side {
                    Side::Left => b.inlet.is_some(),
                    Side::Right => b.outlet.is_some(),
                };
                match (topology.role(end), given) {
                    (EndRole::Boundary, false) => {
                        return Err(Error::Configuration(format!(
                            "the {} of vessel `{name}` is a boundary of the network but has \
                             no condition",
                            side.name()
                        )));
                    }
                    (EndRole::Junction { junction, .. }, true) => {
                        return Err(Error::Configuration(format!(
                            "the {} of vessel `{name}` is in junction {junction} but also has \
                             a boundary condition",
                            side.name()
                        )));
                    }
                    (EndRole::Junction { .. }, false) => match side {
                        Side::Left => b = b.inlet(SuppliedEnd),
                        Side::Right => b = b.outlet(SuppliedEnd),
                    },
                    (EndRole::Boundary, true) => {}
                }
            }
            let solver = b.build().map_err(|e| Error::InVessel {
                vessel: name.clone(),
                source: Box::new(e),
            })?;
            systems.push(solver.system);
            states.push(solver.u);
            names.push(name);
        }
        let mut system = NetworkSemidiscretization::new(systems, topology, self.coupling);
        for (j, port) in self.elements {
            system.set_element(j, port)?;
        }
        if multirate.is_some() && system.has_inertial_elements() {
            return Err(Error::Configuration(
                "an element with inertance adds its flow to the network's unknowns, which \
                 multirate stepping does not advance: use global stepping, or an element \
                 without inertance"
                    .into(),
            ));
        }
        let mut u = vec![T::zero(); system.len()];
        for (i, v) in states.iter().enumerate() {
            system.set_vessel_state(i, v, &mut u);
        }
        system.initialize_elements(&mut u);
        let len = u.len();
        let multirate = multirate.map(|levels| {
            let mut m = Multirate::new(self.tableau.clone(), len);
            m.max_levels = levels;
            m
        });
        Ok(NetworkSolver {
            multirate,
            clock: TimeLoop::new(self.tableau, len, self.time_step),
            system,
            names,
            u,
            probes: Vec::new(),
            probe_vessels: Vec::new(),
        })
    }
}

/// A network of DG-discretised vessels coupled at junctions (see the
/// [module docs](self) and [`NetworkBuilder`]).
pub struct NetworkSolver<T: Real, M: Model<T>, F = LocalLaxFriedrichs, S = Pointwise> {
    system: NetworkSemidiscretization<T, M, F, S>,
    names: Vec<String>,
    clock: TimeLoop<T>,
    u: Vec<T>,
    probes: Vec<TimeSeries<T>>,
    probe_vessels: Vec<usize>,
    multirate: Option<Multirate<T>>,
}

impl<T: Real, M: Model<T>, F: NumericalFlux<T, M>, S: SourceDiscretization<T, M>>
    NetworkSolver<T, M, F, S>
{
    /// The multirate stepper, if the network steps so.
    pub fn multirate(&self) -> Option<&Multirate<T>> {
        self.multirate.as_ref()
    }

    /// Current time.
    pub fn time(&self) -> T {
        self.clock.time()
    }

    /// Steps taken.
    pub fn steps(&self) -> usize {
        self.clock.steps()
    }

    /// The last time step taken.
    pub fn last_time_step(&self) -> T {
        self.clock.last_time_step()
    }

    /// The semi-discretisation (vessels, topology, junctions).
    pub fn system(&self) -> &NetworkSemidiscretization<T, M, F, S> {
        &self.system
    }

    /// The semi-discretisation, mutably.
    pub fn system_mut(&mut self) -> &mut NetworkSemidiscretization<T, M, F, S> {
        &mut self.system
    }

    /// The topology.
    pub fn topology(&self) -> &Topology {
        self.system.topology()
    }

    /// Number of vessels.
    pub fn vessel_count(&self) -> usize {
        self.names.len()
    }

    /// The vessels' names, in order.
    pub fn vessel_names(&self) -> &[String] {
        &self.names
    }

    /// The index of the vessel named `name`.
    pub fn vessel_index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// Vessel `i`'s DG operator (its model, mesh and degree).
    ///
    /// # Panics
    ///
    /// If `i` is not a vessel index (`0..vessel_count()`; find one by name
    /// with [`NetworkSolver::vessel_index`]).
    pub fn operator(&self, i: usize) -> &DgOperator<T, M, F, S> {
        self.system.vessels()[i].operator()
    }

    /// Vessel `i`'s model (panics as [`NetworkSolver::operator`]).
    pub fn model(&self, i: usize) -> &M {
        self.operator(i).law()
    }

    /// Number of DG degrees of freedom of all vessels.
    pub fn degrees_of_freedom(&self) -> usize {
        self.system
            .vessels()
            .iter()
            .map(|v| v.operator().coefficients())
            .sum()
    }

    /// The full state vector (see
    /// [`crate::network::semidiscretization`]).
    pub fn state_vector(&self) -> &[T] {
        &self.u
    }

    /// Replaces the steady unknowns (all vessels' coefficients and ends'
    /// state unknowns; the flux integrals are kept), after checking that
    /// the state is admissible and its junctions solvable.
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
            .map_err(|e| self.translate(e))?;
        let n = self.system.steady_len();
        self.u[..n].copy_from_slice(&u[..n]);
        if let Some(m) = &mut self.multirate {
            m.forget_history();
        }
        Ok(())
    }

    /// A, Q, U and p in vessel `i` at z in [0, L_i].
    pub fn evaluate(&self, i: usize, z: T) -> Result<Sample<T>, Error> {
        self.check_vessel(i)?;
        let r = self.system.steady_range(i);
        evaluate(self.operator(i), &self.u[r], z, self.time()).map_err(|e| self.in_vessel(i, e))
    }

    fn check_vessel(&self, i: usize) -> Result<(), Error> {
        if i < self.names.len() {
            Ok(())
        } else {
            Err(ParameterError::new("vessel", i as f64, "a vessel index of the network").into())
        }
    }

    /// Vessel `i`'s volume ∫ A dz.
    ///
    /// # Panics
    ///
    /// If `i` is not a vessel index (as for [`NetworkSolver::operator`]).
    pub fn volume(&self, i: usize) -> T {
        volume(self.operator(i), &self.u[self.system.steady_range(i)])
    }

    /// The auxiliary unknown `name` of vessel `i`'s end on `side` (a
    /// Windkessel's `"capacitor_pressure"`, or the flux integrals).
    pub fn auxiliary(&self, i: usize, side: Side, name: &str) -> Option<T> {
        if i >= self.names.len() {
            return None;
        }
        self.system
            .auxiliary_index(i, side, name)
            .map(|k| self.u[k])
    }

    /// The time integrals, since t = 0, of the fluxes through vessel `i`'s
    /// two ends (see [`crate::solver::Solver::boundary_flux_integrals`]):
    /// component 0 is the volume that entered at z = 0 and left at z = L.
    /// Panics as [`NetworkSolver::operator`].
    pub fn flux_integrals(&self, i: usize) -> (State<T>, State<T>) {
        let [a, b] = FLUX_INTEGRALS;
        let get = |side, name| {
            self.auxiliary(i, side, name)
                .expect("flux integrals are laid out")
        };
        (
            State::new(get(Side::Left, a), get(Side::Left, b)),
            State::new(get(Side::Right, a), get(Side::Right, b)),
        )
    }

    /// The last solution of every junction, and the largest iterations and
    /// residuals since the last [`NetworkSolver::reset_junction_extremes`].
    pub fn junction_report(&self) -> (&[JunctionSolution], JunctionSolution) {
        (
            self.system.junction_solutions(),
            self.system.junction_extremes(),
        )
    }

    /// Forgets the junction extremes.
    pub fn reset_junction_extremes(&mut self) {
        self.system.reset_junction_extremes();
    }

    /// The flow through the two-port element at junction `j` in the current
    /// state (an inertial element's unknown, or the quasi-steady flow solved
    /// from the ends' traces); `None` if junction `j` has no element.
    pub fn element_flow(&self, j: usize) -> Option<T> {
        self.system.element_flow(j, &self.u)
    }

    /// The ends that meet at junction `j`, as `parent outlet, d1 inlet, ...`
    /// (panics if `j` is not a junction index).
    pub fn junction_label(&self, j: usize) -> String {
        self.topology().junctions()[j]
            .iter()
            .map(|e| format!("{} {}", self.names[e.vessel], e.side.name()))
            .collect::<Vec<_>>()
            .join(", ")
    }

    fn in_vessel(&self, i: usize, e: Error) -> Error {
        Error::InVessel {
            vessel: self.names[i].clone(),
            source: Box::new(e),
        }
    }

    /// The run-time error in the network's terms (vessel and junction names).
    fn translate(&self, e: NumericsError) -> Error {
        match e {
            NumericsError::InDomain { domain, source } => {
                self.in_vessel(domain, Error::from(*source))
            }
            e => self.rename(e.into()),
        }
    }

    /// Renames the placeholders of errors converted without the network's
    /// names (from the Newton solver).
    fn rename(&self, e: Error) -> Error {
        match e {
            Error::InVessel { vessel, source } => {
                let i = vessel
                    .strip_prefix('#')
                    .and_then(|k| k.parse::<usize>().ok());
                match i {
                    Some(i) if i < self.names.len() => self.in_vessel(i, *source),
                    _ => Error::InVessel { vessel, source },
                }
            }
            Error::JunctionNotConverged {
                junction,
                t,
                iterations,
                residual,
                reason,
                ..
            } => Error::JunctionNotConverged {
                junction,
                ends: self.junction_label(junction),
                t,
                iterations,
                residual,
                reason,
            },
            e => e,
        }
    }

    /// Adds a probe in vessel `i` at z in [0, L_i], recording every
    /// `every` >= 1 steps; returns its index in [`NetworkSolver::probes`].
    pub fn add_probe(
        &mut self,
        i: usize,
        name: impl Into<String>,
        z: T,
        every: usize,
    ) -> Result<usize, Error> {
        if i >= self.names.len() {
            return Err(
                ParameterError::new("vessel", i as f64, "a vessel index of the network").into(),
            );
        }
        let l = self.model(i).length();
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
        let mut series = TimeSeries::new(Probe {
            name: name.into(),
            z,
            every,
        });
        series.push(self.time(), &self.evaluate(i, z)?);
        self.probes.push(series);
        self.probe_vessels.push(i);
        Ok(self.probes.len() - 1)
    }

    /// Probes at every vessel's inlet, middle and outlet, named
    /// `<vessel>/inlet`, `<vessel>/mid` and `<vessel>/outlet`, recording
    /// every `every` steps.
    pub fn add_standard_probes(&mut self, every: usize) -> Result<(), Error> {
        for i in 0..self.names.len() {
            let l = self.model(i).length();
            let name = self.names[i].clone();
            self.add_probe(i, format!("{name}/inlet"), T::zero(), every)?;
            self.add_probe(i, format!("{name}/mid"), l * T::of(0.5), every)?;
            self.add_probe(i, format!("{name}/outlet"), l, every)?;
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
        let steps = self.steps();
        for k in 0..self.probes.len() {
            let p = &self.probes[k].probe;
            if steps.is_multiple_of(p.every) {
                let s = self.evaluate(self.probe_vessels[k], p.z)?;
                let t = self.time();
                self.probes[k].push(t, &s);
            }
        }
        Ok(())
    }

    fn step_limited(&mut self, max_dt: Option<T>) -> Result<T, Error> {
        let dt = match (&mut self.multirate, self.clock.rule()) {
            (Some(m), TimeStep::Cfl(cfl)) => {
                let t = self.clock.time();
                let step = m
                    .step(&mut self.system, t, &mut self.u, cfl, max_dt)
                    .map_err(|e| self.translate(e))?;
                self.clock.record_step(step.dt, step.speed);
                step.dt
            }
            _ => self
                .clock
                .step(&mut self.system, &mut self.u, max_dt, &mut NoHook)
                .map_err(|e| self.translate(e))?,
        };
        if !self.probes.is_empty() {
            self.record()?;
        }
        Ok(dt)
    }

    /// One time step (the global stable step of all vessels); returns dt.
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
            crate::solver::StopReason::Reached,
        ))
    }

    /// Advances to exactly `t_end` (the last step shortened).
    pub fn advance_to(&mut self, t_end: T) -> Result<RunReport<T>, Error> {
        advance_to(self, t_end, &mut ())
    }

    /// [`NetworkSolver::advance_to`] with an observer.
    pub fn advance_to_with(
        &mut self,
        t_end: T,
        observer: &mut impl Observer<T>,
    ) -> Result<RunReport<T>, Error> {
        advance_to(self, t_end, observer)
    }

    /// Runs cardiac cycles until the criterion's measure (by default the
    /// estimated distance from the periodic state, see
    /// [`Solver::run_periodic`](crate::solver::Solver::run_periodic)) is
    /// below the tolerance at every probe (without probes, the standard
    /// ones are added, recording every 10 steps); the period is the inlet's
    /// (the first vessel with a periodic inlet waveform) unless the
    /// criterion gives one.
    pub fn run_periodic(&mut self, criterion: PeriodicCriterion<T>) -> Result<RunReport<T>, Error> {
        self.run_periodic_with(criterion, &mut ())
    }

    /// [`NetworkSolver::run_periodic`] with an observer.
    pub fn run_periodic_with(
        &mut self,
        criterion: PeriodicCriterion<T>,
        observer: &mut impl Observer<T>,
    ) -> Result<RunReport<T>, Error> {
        if self.probes.is_empty() {
            self.add_standard_probes(10)?;
        }
        run_periodic(self, criterion, observer)
    }
}

impl<T: Real, M: Model<T>, F: NumericalFlux<T, M>, S: SourceDiscretization<T, M>> Marching<T>
    for NetworkSolver<T, M, F, S>
{
    fn now(&self) -> T {
        self.time()
    }
    fn step_count(&self) -> usize {
        self.steps()
    }
    fn last_dt(&self) -> T {
        self.clock.last_time_step()
    }
    fn step_limited(&mut self, max_dt: Option<T>) -> Result<T, Error> {
        NetworkSolver::step_limited(self, max_dt)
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
    fn inlet_period(&self) -> Option<T> {
        self.topology()
            .boundary_ends()
            .filter(|e| e.side == Side::Left)
            .find_map(|e| self.system.vessels()[e.vessel].end(Side::Left).period())
    }
    fn probe_count(&self) -> usize {
        self.probes.len()
    }
    fn forget_probes(&mut self) {
        self.clear_probes();
    }
    fn probe_pressures(&self, out: &mut [T]) -> Result<(), Error> {
        for (k, o) in out.iter_mut().enumerate() {
            *o = self
                .evaluate(self.probe_vessels[k], self.probes[k].probe.z)?
                .pressure;
        }
        Ok(())
    }
}

impl<T: Real, M: Model<T>, F: NumericalFlux<T, M>, S: SourceDiscretization<T, M>>
    NetworkSolver<T, M, F, S>
{
    /// Replaces the condition at a boundary end of vessel `i` between runs
    /// (the state, the other ends' unknowns and the flux integrals are
    /// kept; the new end starts from the current state). Returns the
    /// condition replaced.
    pub fn set_boundary(
        &mut self,
        i: usize,
        side: Side,
        end: impl EndCondition<T, M> + 'static,
    ) -> Result<End<T, M>, Error> {
        self.set_boundary_boxed(i, side, Box::new(end))
    }

    fn set_boundary_boxed(
        &mut self,
        i: usize,
        side: Side,
        end: End<T, M>,
    ) -> Result<End<T, M>, Error> {
        end.validate(side.name())?;
        let t = self.time();
        let (u, previous) = self.system.replace_end(i, side, end, t, &self.u)?;
        self.u = u;
        self.clock.resize(self.u.len());
        if let Some(m) = &mut self.multirate {
            m.resize(self.u.len());
        }
        Ok(previous)
    }

    /// Solves for the steady state with the given boundary conditions in
    /// place of the network's (a steady inflow at its mean, say), then puts
    /// the network's own conditions back: the state is left at that steady
    /// state, Windkessel capacitors charged, as a start for a periodic run
    /// (see [`NetworkSolver::run_periodic`]).
    pub fn settle_with(
        &mut self,
        newton: &SteadySolver,
        ends: Vec<(usize, Side, End<T, M>)>,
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
            None => newton.solve_network(self),
            Some(e) => Err(e),
        };
        // the network's own conditions back, whatever happened (last
        // replaced first)
        for (i, side, end) in originals.into_iter().rev() {
            self.set_boundary_boxed(i, side, end)?;
        }
        result
    }
}

impl SteadySolver {
    /// Drives a network to its steady state in place (every vessel's
    /// coefficients and ends' state unknowns; the junctions are solved
    /// inside every residual). On failure the network keeps the best state
    /// reached.
    pub fn solve_network<
        T: Real,
        M: Model<T>,
        F: NumericalFlux<T, M>,
        S: SourceDiscretization<T, M>,
    >(
        &self,
        network: &mut NetworkSolver<T, M, F, S>,
    ) -> Result<NewtonReport, Error> {
        let t = network.time();
        // Newton needs a residual smooth well below its tolerance: the
        // junctions are solved to rounding inside it (their difference
        // quotients in the Jacobian divide the junction noise by the
        // difference step, ~6e-6; at 1e-12 ADAN56 at P2 stalled at 1.1e-10)
        let tolerance = network.system.coupling().tolerance;
        network.system.coupling_mut().tolerance = tolerance.min(1e-15);
        // inertial two-port elements relax to their quasi-steady flow
        // instead of ringing with the vessels' compliance
        network.system.set_steady_elements(true);
        let result = self.solve_problem(&mut network.system, t, &mut network.u);
        network.system.set_steady_elements(false);
        network.system.coupling_mut().tolerance = tolerance;
        if let Some(m) = &mut network.multirate {
            m.forget_history();
        }
        result.map_err(|e| network.rename(e))
    }
}
