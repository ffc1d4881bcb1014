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

use std::sync::Arc;

use crate::Real;
use crate::error::{Error, ParameterError, check};
use crate::network::junction::{JunctionCoupling, JunctionPressure, JunctionSolution};
use crate::network::multirate::Multirate;
use crate::network::semidiscretization::NetworkSemidiscretization;
use crate::network::topology::{EndRole, Topology, VesselEnd};
use crate::numerics::dg::DgOperator;
use crate::numerics::ends::{Side, SuppliedEnd};
use crate::numerics::flux::{LocalLaxFriedrichs, NumericalFlux};
use crate::numerics::law::State;
use crate::numerics::source::{Pointwise, SourceDiscretization};
use crate::numerics::time::{
    RungeKutta, SemiDiscretization, ShuOsherTableau, SspRk3, TimeStep, TimeStepper,
};
use crate::physics::loss::TwoPort;
use crate::physics::model::Model;
use crate::solver::builder::{DEFAULT_CFL, SolverBuilder};
use crate::solver::limits::Limits;
use crate::solver::{Sample, Simulation};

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
/// time step and the time integrator are the network's (set here; a vessel
/// builder given one is refused at [`NetworkBuilder::build`]).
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
/// SteadySolver::default().solve(&mut solver)?;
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
    /// Junctions' own pressure laws, by junction.
    laws: Vec<(usize, Arc<dyn JunctionPressure<T>>)>,
    coupling: JunctionCoupling,
    time_step: TimeStep<T>,
    tableau: ShuOsherTableau<T>,
    stepping: TimeStepping,
    limits: Limits,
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
            laws: Vec::new(),
            coupling: JunctionCoupling::default(),
            time_step: TimeStep::Cfl(T::of(DEFAULT_CFL)),
            tableau: SspRk3.into(),
            stepping: TimeStepping::Global,
            limits: Limits::default(),
        }
    }

    /// The largest vessel mesh and network model `build` accepts (default
    /// [`Limits::default`]): every vessel's element count against
    /// [`Limits::max_elements_per_vessel`], the unknowns of all vessels
    /// together against [`Limits::max_unknowns`], before any is allocated.
    pub fn limits(&mut self, limits: Limits) -> &mut Self {
        self.limits = limits;
        self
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

    /// Joins vessel ends at a junction that keeps `law`'s junction pressure
    /// equal at its ends (instead of the [`JunctionCoupling`]'s continuity):
    /// a junction with losses, say. Mass is conserved as at every junction.
    ///
    /// ```
    /// use bloodflow1d::prelude::*;
    /// use bloodflow1d::network::{EndPressure, JunctionPressure, PressureContinuity};
    /// use bloodflow1d::solver::network::NetworkBuilder;
    /// /// Total pressure, less K ρ U²/2 on the end the flow leaves by.
    /// struct Lossy(f64);
    /// impl JunctionPressure<f64> for Lossy {
    ///     fn name(&self) -> &str { "lossy" }
    ///     fn pressure(&self, end: &EndPressure<f64>) -> (f64, f64) {
    ///         let (p, slope) = PressureContinuity::Total.pressure(end);
    ///         if end.side != Side::Left { return (p, slope); }
    ///         let (dynamic, d_dynamic) = end.dynamic_pressure();
    ///         (p + self.0 * dynamic, slope + self.0 * d_dynamic)
    ///     }
    /// }
    /// let tube = || -> Result<_, Error> {
    ///     let wall = SqrtAreaWall::thin_shell(4e-4, 4e5, 0.5, 2e-3, 0.0)?;
    ///     Ok(ClassicalModel::new(Vessel::new(Uniform::new(0.05, 2e-3)?, wall,
    ///         PowerLawProfile::poiseuille(), Fluid::with_dynamic_viscosity(1060.0, 4e-3)?)?))
    /// };
    /// let mut net = NetworkBuilder::new();
    /// let a = net.add_vessel("a", SolverBuilder::new(tube()?).elements(4)
    ///     .inlet(BoundaryCondition::flow(1e-6)));
    /// let b = net.add_vessel("b", SolverBuilder::new(tube()?).elements(4)
    ///     .outlet(BoundaryCondition::pressure(0.0)));
    /// net.join_with([a.outlet(), b.inlet()], Lossy(0.5));
    /// let mut solver = net.build()?;
    /// SteadySolver::default().solve(&mut solver)?;
    /// let (up, down) = (solver.evaluate(a.0, 0.05)?, solver.evaluate(b.0, 0.0)?);
    /// // the static pressure drops by the loss K ρ U²/2 (and the tiny change
    /// // of ρ U²/2 between the two ends), to 1 %
    /// let loss = 0.5 * 0.5 * 1060.0 * down.velocity * down.velocity;
    /// let kinetic = 0.5 * 1060.0 * (down.velocity.powi(2) - up.velocity.powi(2));
    /// assert!((up.pressure - down.pressure - loss - kinetic).abs() < 0.01 * loss);
    /// # Ok::<(), bloodflow1d::Error>(())
    /// ```
    pub fn join_with(
        &mut self,
        ends: impl IntoIterator<Item = VesselEnd>,
        law: impl JunctionPressure<T> + 'static,
    ) -> &mut Self {
        self.junctions.push(ends.into_iter().collect());
        self.laws.push((self.junctions.len() - 1, Arc::new(law)));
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
    /// SteadySolver::default().solve(&mut solver)?;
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
        self.time_step.validate()?;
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
        for (i, (name, b)) in self.vessels.iter().enumerate() {
            b.check_limits(Some(&self.limits))
                .map_err(|e| Error::InVessel {
                    vessel: name.clone(),
                    index: Some(i),
                    source: Box::new(e),
                })?;
        }
        let unknowns: f64 = self.vessels.iter().map(|(_, b)| b.planned_unknowns()).sum();
        self.limits.check_unknowns(unknowns)?;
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
            let given = b.run_settings();
            if !given.is_empty() {
                return Err(Error::Configuration(format!(
                    "vessel `{name}` was given {} on its SolverBuilder: a network's vessels \
                     step together, with the NetworkBuilder's settings (set them there)",
                    given.join(", ")
                )));
            }
            let (system, state) =
                b.build_vessel(Some(&self.limits))
                    .map_err(|e| Error::InVessel {
                        vessel: name.clone(),
                        index: Some(i),
                        source: Box::new(e),
                    })?;
            systems.push(system);
            states.push(state);
            names.push(name);
        }
        let mut system = NetworkSemidiscretization::new(systems, topology, self.coupling);
        for (j, port) in self.elements {
            system.set_element(j, port)?;
        }
        for (j, law) in self.laws {
            system.set_junction_pressure(j, law);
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
        let stepper: Box<dyn TimeStepper<T, NetworkSemidiscretization<T, M, F, S>>> =
            match multirate {
                Some(levels) => {
                    let mut m = Multirate::new(self.tableau, len);
                    m.max_levels = levels;
                    Box::new(m)
                }
                None => Box::new(RungeKutta::new(self.tableau, len)),
            };
        Simulation::new(system, names, u, stepper, self.time_step)
    }
}

/// A network of DG-discretised vessels coupled at junctions (see the
/// [module docs](self) and [`NetworkBuilder`]): the one driver
/// ([`Simulation`]) over the network's semi-discretisation.
pub type NetworkSolver<T, M, F = LocalLaxFriedrichs, S = Pointwise> =
    Simulation<T, NetworkSemidiscretization<T, M, F, S>>;

impl<T: Real, M: Model<T>, F: NumericalFlux<T, M>, S: SourceDiscretization<T, M>>
    Simulation<T, NetworkSemidiscretization<T, M, F, S>>
{
    /// The multirate stepper, if the network steps so.
    pub fn multirate(&self) -> Option<&Multirate<T>> {
        self.stepper().as_any().downcast_ref::<Multirate<T>>()
    }

    /// The topology.
    pub fn topology(&self) -> &Topology {
        self.system.topology()
    }

    /// Vessel `i`'s DG operator (its model, mesh and degree); a bad index
    /// is a typed error (find an index by name with
    /// [`Simulation::vessel_index`]).
    pub fn operator(&self, i: usize) -> Result<&DgOperator<T, M, F, S>, Error> {
        Ok(self.vessel(i)?.operator())
    }

    /// Vessel `i`'s model (see [`NetworkSolver::operator`]).
    pub fn model(&self, i: usize) -> Result<&M, Error> {
        Ok(self.vessel(i)?.model())
    }

    /// A, Q, U and p in vessel `i` at z in [0, L_i].
    pub fn evaluate(&self, i: usize, z: T) -> Result<Sample<T>, Error> {
        self.vessel(i)?.evaluate(z)
    }

    /// Samples of vessel `i` at `n >= 2` evenly spaced points of [0, L_i].
    pub fn sample(&self, i: usize, n: usize) -> Result<Vec<Sample<T>>, Error> {
        self.vessel(i)?.sample(n)
    }

    /// The discrete state (A, Q) of vessel `i` and its z-derivative at z
    /// (see [`crate::solver::VesselView::state_at`]).
    pub fn state_at(&self, i: usize, z: T) -> Result<(State<T>, State<T>), Error> {
        self.vessel(i)?.state_at(z)
    }

    /// The boundary state at vessel `i`'s end on `side`, a boundary of the
    /// network (see [`crate::solver::VesselView::end_sample`]).
    pub fn end_sample(&self, i: usize, side: Side) -> Result<Sample<T>, Error> {
        self.vessel(i)?.end_sample(side)
    }

    /// Cross-section data of vessel `i` at the given positions, as the
    /// input of the radial reconstruction ([`crate::radial`]).
    pub fn sections(&mut self, i: usize, z: &[T]) -> Result<Vec<crate::radial::Section<T>>, Error> {
        self.vessel_sections(i, z)
    }

    /// Vessel `i`'s volume ∫ A dz.
    pub fn volume(&self, i: usize) -> Result<T, Error> {
        Ok(self.vessel(i)?.volume())
    }

    /// The auxiliary unknown `name` of vessel `i`'s end on `side` (a
    /// Windkessel's `"capacitor_pressure"`, or the flux integrals); `None`
    /// if the end has none.
    pub fn auxiliary(&self, i: usize, side: Side, name: &str) -> Result<Option<T>, Error> {
        Ok(self.vessel(i)?.auxiliary(side, name))
    }

    /// The time integrals, since t = 0, of the fluxes through vessel `i`'s
    /// two ends (see [`crate::solver::VesselView::flux_integrals`]).
    pub fn flux_integrals(&self, i: usize) -> Result<(State<T>, State<T>), Error> {
        Ok(self.vessel(i)?.flux_integrals())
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

    /// The ends that meet at junction `j`, as `parent outlet, d1 inlet, ...`.
    pub fn junction_label(&self, j: usize) -> Result<String, Error> {
        if j >= self.topology().junctions().len() {
            return Err(ParameterError::new("junction", j as f64, "a junction index").into());
        }
        Ok(self.topology().junction_label(j, &self.names))
    }

    /// Adds a probe in vessel `i` at z in [0, L_i], recording every
    /// `every` >= 1 steps; returns its index in [`Simulation::probes`].
    pub fn add_probe(
        &mut self,
        i: usize,
        name: impl Into<String>,
        z: T,
        every: usize,
    ) -> Result<usize, Error> {
        self.add_vessel_probe(i, name, z, every)
    }
}
