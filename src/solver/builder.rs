//! The builder: mesh, DG space, numerical flux, source discretisation,
//! time stepper, end conditions and initial state around a [`Model`].

use std::sync::Arc;

use crate::Real;
use crate::error::{Error, ParameterError};
use crate::numerics::basis::MAX_DEGREE;
use crate::numerics::dg::DgOperator;
use crate::numerics::ends::{EndCondition, Side};
use crate::numerics::flux::{LocalLaxFriedrichs, NumericalFlux};
use crate::numerics::law::State;
use crate::numerics::mesh::Mesh;
use crate::numerics::semidiscretization::DgSemidiscretization;
use crate::numerics::source::{Pointwise, SourceDiscretization};
use crate::numerics::time::{RungeKutta, SemiDiscretization, ShuOsherTableau, SspRk3, TimeStep};
use crate::numerics::well_balanced::Scheme;
use crate::physics::model::Model;
use crate::solver::limits::Limits;
use crate::solver::{Simulation, Solver};

#[cfg(doc)]
use crate::boundary::BoundaryCondition;

/// A boxed end condition, as the solver holds it.
pub type End<T, M> = Box<dyn EndCondition<T, M>>;

/// Initial state of a run.
#[derive(Clone)]
pub enum InitialCondition<T> {
    /// A = A0(z), Q = 0 (the paper's initial state).
    Rest,
    /// At rest at the given pressure: Q = 0 and p1(A, z) = p everywhere
    /// (the model's state at rest, [`crate::numerics::law::BalanceLaw::equilibrium`]; with
    /// p = p_ext it is [`InitialCondition::Rest`]).
    RestAt(T),
    /// A = A0(z), Q = the given constant.
    UniformFlow(T),
    /// Any state u0(z), L2-projected onto the DG space.
    Function(Arc<dyn Fn(T) -> State<T> + Send + Sync>),
}

impl<T: core::fmt::Debug> core::fmt::Debug for InitialCondition<T> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Rest => write!(f, "Rest"),
            Self::RestAt(p) => write!(f, "RestAt({p:?})"),
            Self::UniformFlow(q) => write!(f, "UniformFlow({q:?})"),
            Self::Function(_) => write!(f, "Function(..)"),
        }
    }
}

/// The default number of elements of a vessel.
pub const DEFAULT_ELEMENTS: usize = 100;

/// Default CFL number (stable for SSP-RK3 with every supported degree).
pub const DEFAULT_CFL: f64 = 0.5;

/// The default number of Gauss points per element for degree k:
/// n_q = max(k + 2, ⌈3k/2⌉).
///
/// The rule is exact for polynomials of degree 2 n_q - 1 ≥ 3k - 1, the
/// degree of a quadratic flux times the derivative of a test function
/// (Q^2/A and the tube law's A^(3/2) are close to quadratic over an element),
/// and integrates the mass matrix and the source against P^k exactly for
/// polynomial data. In the manufactured-solution test
/// (`default_quadrature_matches_over_integration` in tests/single_vessel/manufactured.rs)
/// its errors agree with those of 2k + 3 points to 5e-5 relative for
/// k = 1..3 and 1.3e-3 for k = 4, and a step takes about 30 % less time
/// (docs/performance.md). The paper's code used 12 points for P1.
///
/// ```
/// use bloodflow1d::solver::builder::default_quadrature_points;
/// assert_eq!(default_quadrature_points(1), 3);
/// assert_eq!(default_quadrature_points(2), 4);
/// assert_eq!(default_quadrature_points(5), 8);
/// ```
pub fn default_quadrature_points(degree: usize) -> usize {
    (degree + 2).max((3 * degree).div_ceil(2))
}

/// Builder for a [`Solver`].
///
/// ```
/// use bloodflow1d::prelude::*;
/// let vessel = Vessel::new(
///     PaperStenosis::new(6.0_f64, 0.18, 0.5)?,
///     SqrtAreaWall::thin_shell(0.06, 5.02e6, 0.5, 0.18, 0.0)?,
///     PowerLawProfile::from_gamma(9.0)?,
///     Fluid::new(1.055, 0.04)?,
/// )?;
/// let mut solver = SolverBuilder::new(ExtendedModel::new(vessel))
///     .elements(60)
///     .degree(2)
///     .inlet(BoundaryCondition::poiseuille_peak_velocity(45.0))
///     .outlet(BoundaryCondition::pressure(0.0))
///     .build()?;
/// solver.advance_to(1e-3)?;
/// let s = solver.evaluate(3.0)?;
/// assert!(s.area > 0.0 && s.flow.is_finite());
/// # Ok::<(), bloodflow1d::Error>(())
/// ```
pub struct SolverBuilder<T: Real, M, F = LocalLaxFriedrichs, S = Pointwise> {
    model: M,
    flux: F,
    source: S,
    elements: Option<usize>,
    nodes: Option<Vec<T>>,
    degree: usize,
    quadrature_points: Option<usize>,
    /// How the vessel is run alone (None: the defaults); a network has its
    /// own and refuses a vessel's.
    time_step: Option<TimeStep<T>>,
    tableau: Option<ShuOsherTableau<T>>,
    pub(crate) inlet: Option<End<T, M>>,
    pub(crate) outlet: Option<End<T, M>>,
    initial: InitialCondition<T>,
    scheme: Scheme,
    limits: Option<Limits>,
    /// The ends given more than once (an error at build time: the last
    /// would silently win).
    repeated: Vec<&'static str>,
}

impl<T: Real, M: Model<T>> SolverBuilder<T, M> {
    /// Starts from a model with the defaults: P2, 100 uniform elements,
    /// local Lax–Friedrichs flux, pointwise sources, SSP-RK3, CFL 0.5,
    /// initial state at rest.
    pub fn new(model: M) -> Self {
        Self {
            model,
            flux: LocalLaxFriedrichs,
            source: Pointwise,
            elements: None,
            nodes: None,
            degree: 2,
            quadrature_points: None,
            time_step: None,
            tableau: None,
            inlet: None,
            outlet: None,
            initial: InitialCondition::Rest,
            scheme: Scheme::Plain,
            limits: None,
            repeated: Vec::new(),
        }
    }
}

impl<T: Real, M: Model<T>, F: NumericalFlux<T, M>, S: SourceDiscretization<T, M>>
    SolverBuilder<T, M, F, S>
{
    /// Number of uniform elements N >= 1 (default 100).
    pub fn elements(mut self, n: usize) -> Self {
        self.elements = Some(n);
        self.nodes = None;
        self
    }

    /// Explicit element nodes 0 = z_0 < ... < z_N = L.
    pub fn nodes(mut self, nodes: Vec<T>) -> Self {
        self.nodes = Some(nodes);
        self.elements = None;
        self
    }

    /// Polynomial degree k in 0..=6 (default 2).
    pub fn degree(mut self, k: usize) -> Self {
        self.degree = k;
        self
    }

    /// Gauss points per element (default [`default_quadrature_points`]:
    /// max(k + 2, ⌈3k/2⌉), exact for polynomials of degree 2 n_q - 1).
    pub fn quadrature_points(mut self, n: usize) -> Self {
        self.quadrature_points = Some(n);
        self
    }

    /// CFL number in (0, 1] (default 0.5). A run setting: a vessel of a
    /// network takes the network's ([`NetworkBuilder::cfl`]; given here, it
    /// is an error there).
    ///
    /// [`NetworkBuilder::cfl`]: crate::solver::network::NetworkBuilder::cfl
    pub fn cfl(mut self, cfl: T) -> Self {
        self.time_step = Some(TimeStep::Cfl(cfl));
        self
    }

    /// A fixed time step dt > 0 instead of the CFL condition (a run
    /// setting, as [`SolverBuilder::cfl`]).
    pub fn fixed_time_step(mut self, dt: T) -> Self {
        self.time_step = Some(TimeStep::Fixed(dt));
        self
    }

    /// The time integrator (default [`SspRk3`]; a run setting, as
    /// [`SolverBuilder::cfl`]).
    pub fn time_stepper(mut self, tableau: impl Into<ShuOsherTableau<T>>) -> Self {
        self.tableau = Some(tableau.into());
        self
    }

    /// Condition at z = 0: a [`BoundaryCondition`], an outlet model of
    /// [`crate::boundary`] or any [`EndCondition`]. Given twice, `build`
    /// refuses (the second would silently replace the first).
    pub fn inlet(mut self, end: impl EndCondition<T, M> + 'static) -> Self {
        if self.inlet.replace(Box::new(end)).is_some() {
            self.repeated.push("inlet");
        }
        self
    }

    /// Condition at z = L (see [`SolverBuilder::inlet`]).
    pub fn outlet(mut self, end: impl EndCondition<T, M> + 'static) -> Self {
        if self.outlet.replace(Box::new(end)).is_some() {
            self.repeated.push("outlet");
        }
        self
    }

    /// The largest mesh and model `build` accepts (default
    /// [`Limits::default`]); a vessel of a network takes the network's
    /// ([`NetworkBuilder::limits`]; given here, it is an error there).
    ///
    /// [`NetworkBuilder::limits`]: crate::solver::network::NetworkBuilder::limits
    pub fn limits(mut self, limits: Limits) -> Self {
        self.limits = Some(limits);
        self
    }

    /// Initial state (default [`InitialCondition::Rest`]).
    pub fn initial_condition(mut self, ic: InitialCondition<T>) -> Self {
        self.initial = ic;
        self
    }

    /// Initial state u0(z).
    pub fn initial_state(self, f: impl Fn(T) -> State<T> + Send + Sync + 'static) -> Self {
        self.initial_condition(InitialCondition::Function(Arc::new(f)))
    }

    /// The space discretisation (default [`Scheme::Plain`]);
    /// [`Scheme::WellBalanced`] keeps every state at rest of the model
    /// (Q = 0, p1 constant) steady to round-off, at every degree
    /// ([`crate::numerics::well_balanced`]).
    pub fn scheme(mut self, scheme: Scheme) -> Self {
        self.scheme = scheme;
        self
    }

    /// Replaces the numerical flux.
    pub fn numerical_flux<G: NumericalFlux<T, M>>(self, flux: G) -> SolverBuilder<T, M, G, S> {
        self.with_parts(|_, source| (flux, source))
    }

    /// Replaces the source discretisation.
    pub fn source_discretization<R: SourceDiscretization<T, M>>(
        self,
        source: R,
    ) -> SolverBuilder<T, M, F, R> {
        self.with_parts(|flux, _| (flux, source))
    }

    /// The same settings with the flux and the source discretisation that
    /// `parts` makes of the present ones.
    fn with_parts<G, R>(self, parts: impl FnOnce(F, S) -> (G, R)) -> SolverBuilder<T, M, G, R> {
        let (flux, source) = parts(self.flux, self.source);
        SolverBuilder {
            model: self.model,
            flux,
            source,
            elements: self.elements,
            nodes: self.nodes,
            degree: self.degree,
            quadrature_points: self.quadrature_points,
            time_step: self.time_step,
            tableau: self.tableau,
            inlet: self.inlet,
            outlet: self.outlet,
            initial: self.initial,
            scheme: self.scheme,
            limits: self.limits,
            repeated: self.repeated,
        }
    }

    /// Validates everything and assembles the solver.
    pub fn build(self) -> Result<Solver<T, M, F, S>, Error> {
        let time_step = self.time_step.unwrap_or(TimeStep::Cfl(T::of(DEFAULT_CFL)));
        time_step.validate()?;
        let mut this = self;
        let tableau = this.tableau.take().unwrap_or_else(|| SspRk3.into());
        let (system, u) = this.build_vessel(None)?;
        let len = u.len();
        Simulation::new(
            system,
            vec!["vessel".to_string()],
            u,
            Box::new(RungeKutta::new(tableau, len)),
            time_step,
        )
    }

    /// The run settings given to this builder, by name (a vessel of a
    /// network must give none).
    pub(crate) fn run_settings(&self) -> Vec<&'static str> {
        let mut given = Vec::new();
        match self.time_step {
            Some(TimeStep::Cfl(_)) => given.push("cfl"),
            Some(TimeStep::Fixed(_)) => given.push("fixed_time_step"),
            None => {}
        }
        if self.tableau.is_some() {
            given.push("time_stepper");
        }
        if self.limits.is_some() {
            given.push("limits");
        }
        given
    }

    /// The mesh's element count as asked for, before any mesh is made.
    fn planned_elements(&self) -> usize {
        match &self.nodes {
            Some(nodes) => nodes.len().saturating_sub(1),
            None => self.elements.unwrap_or(DEFAULT_ELEMENTS),
        }
    }

    /// The DG unknowns the vessel will have (a real number, as asked for).
    pub(crate) fn planned_unknowns(&self) -> f64 {
        crate::solver::limits::unknowns(self.planned_elements(), self.degree)
    }

    /// An error unless the mesh and the model fit the limits, the
    /// builder's own or `network`'s.
    pub(crate) fn check_limits(&self, network: Option<&Limits>) -> Result<(), Error> {
        let limits = network
            .or(self.limits.as_ref())
            .copied()
            .unwrap_or_default();
        let length = self.model.length().as_f64();
        limits.check_elements(length, self.planned_elements() as f64)?;
        limits.check_unknowns(self.planned_unknowns())
    }

    /// Validates the vessel and assembles its semi-discretisation with the
    /// initial state (without the run settings).
    #[allow(clippy::type_complexity)]
    pub(crate) fn build_vessel(
        self,
        network_limits: Option<&Limits>,
    ) -> Result<(DgSemidiscretization<T, M, F, S>, Vec<T>), Error> {
        if let Some(end) = self.repeated.first() {
            return Err(Error::Configuration(format!(
                "the {end} condition was given twice to the SolverBuilder (the second would \
                 silently replace the first)"
            )));
        }
        if self.degree > MAX_DEGREE {
            return Err(ParameterError::new(
                "degree",
                self.degree as f64,
                "a polynomial degree in 0..=6",
            )
            .into());
        }
        self.check_limits(network_limits)?;
        let length = self.model.length();
        let mesh = match (self.nodes, self.elements) {
            (Some(nodes), _) => {
                let mesh = Mesh::from_nodes(nodes)?;
                let end = mesh.length();
                if (end - length).abs() > T::resolvable(1e-12) * length {
                    return Err(ParameterError::new(
                        "nodes[N]",
                        end.as_f64(),
                        "the vessel length (meshes end at z = L)",
                    )
                    .into());
                }
                mesh
            }
            // nodes at the vessel's breakpoints, where its properties jump
            (None, n) => Mesh::uniform_with_breakpoints(
                length,
                n.unwrap_or(DEFAULT_ELEMENTS),
                &self.model.breakpoints(),
            )?,
        };
        let nq = self
            .quadrature_points
            .unwrap_or_else(|| default_quadrature_points(self.degree));
        if nq < self.degree + 1 || nq > 64 {
            return Err(ParameterError::new(
                "quadrature_points",
                nq as f64,
                "between k + 1 and 64 Gauss points",
            )
            .into());
        }
        let inlet = self
            .inlet
            .ok_or_else(|| Error::Configuration("no inlet boundary condition given".into()))?;
        let outlet = self
            .outlet
            .ok_or_else(|| Error::Configuration("no outlet boundary condition given".into()))?;
        inlet.validate("inlet")?;
        outlet.validate("outlet")?;
        let operator = DgOperator::new(self.model, self.flux, self.source, mesh, self.degree, nq)?;
        // Geometry and coefficients must be valid wherever they are used.
        for (z, p) in operator
            .quadrature_z()
            .iter()
            .zip(operator.quadrature_points())
        {
            let r = operator.law().reference_radius(p);
            let a0 = operator.law().reference_area(p);
            if !(r > T::zero() && r.is_finite() && a0 > T::zero() && a0.is_finite()) {
                return Err(Error::InvalidGeometry {
                    z: z.as_f64(),
                    radius: r.as_f64(),
                });
            }
            check_derived(operator.law(), p, *z)?;
        }
        let mut operator = operator;
        if self.scheme != Scheme::Plain {
            check_equilibria(operator.law(), operator.end_point(Side::Left), self.scheme)?;
        } else if !operator.breakpoint_nodes().is_empty() {
            // the coupling across a jump of the properties carries traces
            // along the model's steady states
            check_equilibria(
                operator.law(),
                operator.end_point(Side::Left),
                Scheme::WellBalanced,
            )
            .map_err(|_| {
                Error::Configuration(format!(
                    "the properties of the vessel jump at a breakpoint, and the coupling \
                         across it needs the states at rest of the model `{}` \
                         (BalanceLaw::equilibrium), which it has not",
                    operator.law().name()
                ))
            })?;
        }
        operator.set_scheme(self.scheme);
        let mut system = DgSemidiscretization::new(operator, inlet, outlet)?;
        let mut u = vec![T::zero(); system.len()];
        project_initial(system.operator(), &self.initial, &mut u)?;
        check_projection(system.operator(), &u)?;
        system.initialize_ends(T::zero(), &mut u);
        system.check_start(T::zero(), &u)?;
        Ok((system, u))
    }
}

/// An error unless the pressure and the wave speeds of the reference
/// state (A0, Q = 0) at the point `p` (at z) are finite and the waves run
/// both ways: what an overflowing stiffness or density breaks.
fn check_derived<T: Real, M: Model<T>>(model: &M, p: &M::Point, z: T) -> Result<(), Error> {
    let rest = State::new(model.reference_area(p), T::zero());
    let bad = |quantity, value: T| Error::InvalidDerivedQuantity {
        quantity,
        z: z.as_f64(),
        value: value.as_f64(),
    };
    let pressure = model.pressure(&rest, p);
    if !pressure.is_finite() {
        return Err(bad("pressure", pressure));
    }
    let [minus, plus] = model.eigenvalues(&rest, p);
    if !(plus > T::zero() && plus.is_finite()) {
        return Err(bad("wave speed", plus));
    }
    if !(minus < T::zero() && minus.is_finite()) {
        return Err(bad("backward wave speed", minus));
    }
    Ok(())
}

/// An error unless the projected initial state `u` is admissible at every
/// element end and quadrature point (a state admissible where it was
/// sampled can still project to A <= 0 on an element too wide for the
/// geometry).
fn check_projection<T, M, F, S>(op: &DgOperator<T, M, F, S>, u: &[T]) -> Result<(), Error>
where
    T: Real,
    M: Model<T>,
    F: NumericalFlux<T, M>,
    S: SourceDiscretization<T, M>,
{
    let mesh = op.mesh();
    let ne = mesh.elements();
    let nq = op.reference_element().points();
    let (xi, _) = crate::numerics::basis::gauss_legendre(nq);
    let degree = op.reference_element().modes() - 1;
    let bad = |e: usize, z: T, v: State<T>| Error::UnresolvedInitialState {
        z: z.as_f64(),
        area: v[0].as_f64(),
        flow: v[1].as_f64(),
        element: e,
        elements: ne,
        degree,
    };
    if let Some((e, z, v, _)) = op
        .end_states(u)
        .find(|(_, _, v, p)| !op.law().is_admissible(v, p))
    {
        return Err(bad(e, z, v));
    }
    for e in 0..ne {
        for (q, &x) in xi.iter().enumerate() {
            let (v, _) = op.evaluate_in(u, e, T::of(x));
            if !op
                .law()
                .is_admissible(&v, &op.quadrature_points()[e * nq + q])
            {
                return Err(bad(e, op.quadrature_z()[e * nq + q], v));
            }
        }
    }
    Ok(())
}

/// An error unless the model has a state at rest at the point `p`, which
/// the well-balanced schemes need, and moving steady states for
/// [`Scheme::WellBalancedMoving`].
pub(crate) fn check_equilibria<T: Real, M: Model<T>>(
    model: &M,
    p: &M::Point,
    scheme: Scheme,
) -> Result<(), Error> {
    let rest = State::new(model.reference_area(p), T::zero());
    let at_rest = model
        .equilibrium_parameter(&rest, p)
        .and_then(|theta| model.equilibrium(theta, T::zero(), p))
        .is_some();
    if !at_rest {
        return Err(Error::Configuration(format!(
            "the {} scheme needs the states at rest of the model `{}` \
             (BalanceLaw::equilibrium), and it has none",
            scheme.name(),
            model.name()
        )));
    }
    if scheme == Scheme::WellBalancedMoving && !model.has_moving_equilibria() {
        return Err(Error::Configuration(format!(
            "the {} scheme needs moving steady states of the model `{}` \
             (BalanceLaw::has_moving_equilibria), and it has only states at rest: \
             use Scheme::WellBalanced",
            scheme.name(),
            model.name()
        )));
    }
    Ok(())
}

/// The L2 projection of the initial condition onto the DG space, into the
/// coefficients of `u`.
fn project_initial<T, M, F, S>(
    op: &DgOperator<T, M, F, S>,
    ic: &InitialCondition<T>,
    u: &mut [T],
) -> Result<(), Error>
where
    T: Real,
    M: Model<T>,
    F: NumericalFlux<T, M>,
    S: SourceDiscretization<T, M>,
{
    let e_ref = op.reference_element();
    let (m, nq) = (e_ref.modes(), e_ref.points());
    let ne = op.mesh().elements();
    u[..op.coefficients()]
        .iter_mut()
        .for_each(|x| *x = T::zero());
    for e in 0..ne {
        for q in 0..nq {
            let z = op.quadrature_z()[e * nq + q];
            let p = &op.quadrature_points()[e * nq + q];
            let a0 = op.law().reference_area(p);
            let v = match ic {
                InitialCondition::Rest => State::new(a0, T::zero()),
                InitialCondition::RestAt(pressure) => {
                    match op.law().equilibrium(*pressure, T::zero(), p) {
                        Some((state, _)) => state,
                        None => {
                            return Err(ParameterError::new(
                            "initial pressure",
                            pressure.as_f64(),
                            "a pressure the wall can hold at rest (positive area) at every point",
                        )
                        .into());
                        }
                    }
                }
                InitialCondition::UniformFlow(qq) => State::new(a0, *qq),
                InitialCondition::Function(f) => f(z),
            };
            if !op.law().is_admissible(&v, p) {
                return Err(Error::NonPhysicalState {
                    t: 0.0,
                    z: z.as_f64(),
                    area: v[0].as_f64(),
                    flow: v[1].as_f64(),
                });
            }
            for j in 0..m {
                let w = e_ref.projection_weight(q, j);
                u[(e * m + j) * 2] += v[0] * w;
                u[(e * m + j) * 2 + 1] += v[1] * w;
            }
        }
    }
    Ok(())
}
