//! The solver: builder, time loop, steady-state runs and output.
//!
//! [`SolverBuilder`] assembles mesh, DG space, numerical flux, source
//! discretisation, time stepper and boundary conditions around a
//! [`Model`]; [`Solver`] advances it to a time, for a number of steps, or to
//! a steady state, and evaluates A, Q, U and p anywhere.

use std::io::Write;
use std::sync::Arc;
use std::time::{Duration, Instant};

use crate::Real;
use crate::basis::MAX_DEGREE;
use crate::boundary::BoundaryCondition;
use crate::dg::DgOperator;
use crate::error::{Error, NumericsError, ParameterError, check};
use crate::flux::{LocalLaxFriedrichs, NumericalFlux};
use crate::law::State;
use crate::mesh::Mesh;
use crate::model::Model;
use crate::source::{Pointwise, SourceDiscretization};
use crate::time::{NoHook, RungeKutta, SemiDiscretization, ShuOsherTableau, SspRk3, StageHook};

/// Initial state of a run.
#[derive(Clone)]
pub enum InitialCondition<T> {
    /// A = A0(z), Q = 0 (the paper's initial state).
    Rest,
    /// A = A0(z), Q = the given constant.
    UniformFlow(T),
    /// Any state u0(z), L2-projected onto the DG space.
    Function(Arc<dyn Fn(T) -> State<T> + Send + Sync>),
}

impl<T: core::fmt::Debug> core::fmt::Debug for InitialCondition<T> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Rest => write!(f, "Rest"),
            Self::UniformFlow(q) => write!(f, "UniformFlow({q:?})"),
            Self::Function(_) => write!(f, "Function(..)"),
        }
    }
}

/// How the time step is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TimeStep<T> {
    /// dt = CFL · h_min / ((2k + 1) max |λ|), CFL in (0, 1], recomputed every step.
    Cfl(T),
    /// A fixed dt (the paper's published code uses 1e-5 s); still checked
    /// against positivity, not against stability.
    Fixed(T),
}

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
/// (`default_quadrature_matches_over_integration` in tests/manufactured.rs)
/// its errors agree with those of 2k + 3 points to 5e-5 relative for
/// k = 1..3 and 1.3e-3 for k = 4, and a step takes about 30 % less time
/// (docs/performance.md). The paper's code used 12 points for P1.
///
/// ```
/// use bloodflow1d::solver::default_quadrature_points;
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
    time_step: TimeStep<T>,
    tableau: ShuOsherTableau<T>,
    inlet: Option<BoundaryCondition<T>>,
    outlet: Option<BoundaryCondition<T>>,
    initial: InitialCondition<T>,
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
            time_step: TimeStep::Cfl(T::of(DEFAULT_CFL)),
            tableau: SspRk3.into(),
            inlet: None,
            outlet: None,
            initial: InitialCondition::Rest,
        }
    }
}

impl<T: Real, M: Model<T>, F: NumericalFlux<T>, S: SourceDiscretization<T, M>>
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

    /// CFL number in (0, 1] (default 0.5).
    pub fn cfl(mut self, cfl: T) -> Self {
        self.time_step = TimeStep::Cfl(cfl);
        self
    }

    /// A fixed time step dt > 0 instead of the CFL condition.
    pub fn fixed_time_step(mut self, dt: T) -> Self {
        self.time_step = TimeStep::Fixed(dt);
        self
    }

    /// The time integrator (default [`SspRk3`]).
    pub fn time_stepper(mut self, tableau: impl Into<ShuOsherTableau<T>>) -> Self {
        self.tableau = tableau.into();
        self
    }

    /// Condition at z = 0.
    pub fn inlet(mut self, bc: BoundaryCondition<T>) -> Self {
        self.inlet = Some(bc);
        self
    }

    /// Condition at z = L.
    pub fn outlet(mut self, bc: BoundaryCondition<T>) -> Self {
        self.outlet = Some(bc);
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

    /// Replaces the numerical flux.
    pub fn numerical_flux<G: NumericalFlux<T>>(self, flux: G) -> SolverBuilder<T, M, G, S> {
        SolverBuilder {
            model: self.model,
            flux,
            source: self.source,
            elements: self.elements,
            nodes: self.nodes,
            degree: self.degree,
            quadrature_points: self.quadrature_points,
            time_step: self.time_step,
            tableau: self.tableau,
            inlet: self.inlet,
            outlet: self.outlet,
            initial: self.initial,
        }
    }

    /// Replaces the source discretisation.
    pub fn source_discretization<R: SourceDiscretization<T, M>>(
        self,
        source: R,
    ) -> SolverBuilder<T, M, F, R> {
        SolverBuilder {
            model: self.model,
            flux: self.flux,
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
        }
    }

    /// Validates everything and assembles the solver.
    pub fn build(self) -> Result<Solver<T, M, F, S>, Error> {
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
            (None, n) => Mesh::uniform(length, n.unwrap_or(100))?,
        };
        if self.degree > MAX_DEGREE {
            return Err(ParameterError::new(
                "degree",
                self.degree as f64,
                "a polynomial degree in 0..=6",
            )
            .into());
        }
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
        match self.time_step {
            TimeStep::Cfl(c) => {
                check("cfl", c, "a CFL number in (0, 1]", |c| {
                    c > T::zero() && c <= T::one()
                })?;
            }
            TimeStep::Fixed(dt) => {
                check("time_step", dt, "a positive time step", |d| d > T::zero())?;
            }
        }
        let inlet = self
            .inlet
            .ok_or_else(|| Error::Configuration("no inlet boundary condition given".into()))?;
        let outlet = self
            .outlet
            .ok_or_else(|| Error::Configuration("no outlet boundary condition given".into()))?;
        for (name, bc) in [("inlet", &inlet), ("outlet", &outlet)] {
            if let BoundaryCondition::Flow(crate::boundary::Waveform::Constant(q))
            | BoundaryCondition::PoiseuillePeakVelocity(crate::boundary::Waveform::Constant(
                q,
            ))
            | BoundaryCondition::Pressure(crate::boundary::Waveform::Constant(q)) = bc
            {
                check(name, *q, "a finite boundary value", |_| true)?;
            }
            if let BoundaryCondition::NonReflectingAbout(r) = bc {
                let what = "a reference state with positive, finite area and finite flow";
                check(name, r[0], what, |a| a > T::zero())?;
                check(name, r[1], what, |_| true)?;
            }
        }
        let operator = DgOperator::new(
            self.model,
            self.flux,
            self.source,
            inlet,
            outlet,
            mesh,
            self.degree,
            nq,
        );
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
        }
        let len = operator.len();
        let mut solver = Solver {
            rk: RungeKutta::new(self.tableau, len),
            u: vec![T::zero(); len],
            previous: vec![T::zero(); len],
            t: T::zero(),
            steps: 0,
            time_step: self.time_step,
            last_dt: T::zero(),
            last_speed: T::zero(),
            hook: None,
            operator,
        };
        solver.project_initial(&self.initial)?;
        // An absorbing end without an explicit reference absorbs about the
        // state it starts from.
        let (left, right) = solver.operator.end_traces(&solver.u);
        let (inlet, outlet) = solver.operator.boundaries_mut();
        for (bc, trace) in [(inlet, left), (outlet, right)] {
            if let BoundaryCondition::NonReflecting = bc {
                *bc = BoundaryCondition::NonReflectingAbout(trace);
            }
        }
        Ok(solver)
    }
}

/// Summary of a run segment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunReport<T> {
    /// Time reached.
    pub t: T,
    /// Steps taken in this segment.
    pub steps: usize,
    /// Wall-clock time of the segment.
    pub wall: Duration,
}

/// Result of a steady-state run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteadyReport<T> {
    /// Time reached.
    pub t: T,
    /// Steps taken.
    pub steps: usize,
    /// Residual reached: [`steady_residual`](crate::steady::steady_residual)
    /// of the rate (u^{n+1} - u^n)/dt, in 1/time units.
    pub residual: T,
    /// Wall-clock time.
    pub wall: Duration,
}

/// When to stop a steady-state run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteadyCriterion<T> {
    /// Stop when the residual (relative change per unit time) falls below this.
    pub tolerance: T,
    /// Give up (with [`Error::SteadyStateNotReached`]) at this time.
    pub max_time: T,
}

/// What an observer sees after each step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress<T> {
    /// Time.
    pub t: T,
    /// Steps taken so far (in total).
    pub steps: usize,
    /// Last time step.
    pub dt: T,
    /// Steady-state residual (steady runs only).
    pub residual: Option<T>,
    /// Wall-clock time since the run started.
    pub wall: Duration,
}

/// Monitors a run; return `false` to stop it early.
pub trait Observer<T> {
    /// Called after every step.
    fn observe(&mut self, progress: &Progress<T>) -> bool;
}

impl<T> Observer<T> for () {
    fn observe(&mut self, _: &Progress<T>) -> bool {
        true
    }
}

/// Prints a progress line to stderr at most every `interval`.
#[derive(Debug, Clone)]
pub struct ProgressPrinter {
    label: String,
    interval: Duration,
    last: Option<Instant>,
}

impl ProgressPrinter {
    /// A printer with the given label, printing every `interval`.
    pub fn new(label: impl Into<String>, interval: Duration) -> Self {
        Self {
            label: label.into(),
            interval,
            last: None,
        }
    }
}

impl<T: Real> Observer<T> for ProgressPrinter {
    fn observe(&mut self, p: &Progress<T>) -> bool {
        let now = Instant::now();
        if self.last.is_none_or(|l| now - l >= self.interval) {
            self.last = Some(now);
            let res = p
                .residual
                .map(|r| format!(", residual {:.3e}", r.as_f64()))
                .unwrap_or_default();
            eprintln!(
                "[{}] t = {:.6}, step {}, dt = {:.3e}{} ({:.1} s)",
                self.label,
                p.t.as_f64(),
                p.steps,
                p.dt.as_f64(),
                res,
                p.wall.as_secs_f64()
            );
        }
        true
    }
}

/// The solution at one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample<T> {
    /// Position.
    pub z: T,
    /// Area A.
    pub area: T,
    /// Flow rate Q.
    pub flow: T,
    /// Mean velocity U = Q/A.
    pub velocity: T,
    /// Pressure p (p1 + p2 for the extended model).
    pub pressure: T,
}

/// A DG solver for one vessel and a [`Model`].
pub struct Solver<T: Real, M: Model<T>, F = LocalLaxFriedrichs, S = Pointwise> {
    operator: DgOperator<T, M, F, S, BoundaryCondition<T>>,
    rk: RungeKutta<T>,
    u: Vec<T>,
    previous: Vec<T>,
    t: T,
    steps: usize,
    time_step: TimeStep<T>,
    last_dt: T,
    /// Largest wave speed at the start of the last step.
    last_speed: T,
    hook: Option<Box<dyn StageHook<T> + Send>>,
}

impl<T: Real, M: Model<T>, F: NumericalFlux<T>, S: SourceDiscretization<T, M>> Solver<T, M, F, S> {
    fn project_initial(&mut self, ic: &InitialCondition<T>) -> Result<(), Error> {
        let op = &self.operator;
        let e_ref = op.reference_element();
        let (m, nq) = (e_ref.modes(), e_ref.points());
        let ne = op.mesh().elements();
        let mut u = vec![T::zero(); self.u.len()];
        for e in 0..ne {
            for q in 0..nq {
                let z = op.quadrature_z()[e * nq + q];
                let p = &op.quadrature_points()[e * nq + q];
                let a0 = op.law().reference_area(p);
                let v = match ic {
                    InitialCondition::Rest => State::new(a0, T::zero()),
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
                    // c_j = (2j+1)/2 ∫ u φ_j dξ
                    let w = e_ref.w_phi[q * m + j] * T::of_usize(2 * j + 1) * T::of(0.5);
                    u[(e * m + j) * 2] += v[0] * w;
                    u[(e * m + j) * 2 + 1] += v[1] * w;
                }
            }
        }
        self.u = u;
        Ok(())
    }

    /// Installs a stage hook (e.g. a limiter), run after every RK stage.
    pub fn set_stage_hook(&mut self, hook: Box<dyn StageHook<T> + Send>) {
        self.hook = Some(hook);
    }

    /// Current time.
    pub fn time(&self) -> T {
        self.t
    }

    /// Steps taken.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// Last time step taken (0 before the first step).
    pub fn last_time_step(&self) -> T {
        self.last_dt
    }

    /// The model.
    pub fn model(&self) -> &M {
        self.operator.law()
    }

    /// The mesh.
    pub fn mesh(&self) -> &Mesh<T> {
        self.operator.mesh()
    }

    /// Polynomial degree k.
    pub fn degree(&self) -> usize {
        self.operator.reference_element().degree
    }

    /// The time integrator's tableau.
    pub fn tableau(&self) -> &ShuOsherTableau<T> {
        self.rk.tableau()
    }

    /// The DG operator.
    pub fn operator(&self) -> &DgOperator<T, M, F, S, BoundaryCondition<T>> {
        &self.operator
    }

    /// The DG operator, mutably (to evaluate the right-hand side directly,
    /// e.g. for benchmarks).
    pub fn operator_mut(&mut self) -> &mut DgOperator<T, M, F, S, BoundaryCondition<T>> {
        &mut self.operator
    }

    /// The full state vector (coefficients followed by the boundary-flux
    /// bookkeeping slots).
    pub fn state_vector(&self) -> &[T] {
        &self.u
    }

    /// Replaces the coefficients (the bookkeeping slots are kept); checks
    /// that the new state is admissible everywhere.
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
        self.operator.rhs(self.t, u, &mut du)?;
        let n = self.operator.coefficients();
        self.u[..n].copy_from_slice(&u[..n]);
        Ok(())
    }

    /// DG coefficients, `[(e * (k+1) + j) * 2 + v]` (v = 0: A, v = 1: Q).
    pub fn coefficients(&self) -> &[T] {
        &self.u[..self.operator.coefficients()]
    }

    /// Number of degrees of freedom N (k + 1) 2.
    pub fn degrees_of_freedom(&self) -> usize {
        self.operator.coefficients()
    }

    /// Vessel volume ∫ A dz of the discrete solution.
    pub fn volume(&self) -> T {
        let m = self.operator.reference_element().modes();
        (0..self.mesh().elements())
            .map(|e| self.u[e * m * 2] * self.mesh().width(e))
            .fold(T::zero(), |a, b| a + b)
    }

    /// Time integrals of the boundary numerical fluxes since t = 0:
    /// (∫ F*(0) dt, ∫ F*(L) dt); component 0 is the volume that entered at
    /// z = 0 and left at z = L.
    pub fn boundary_flux_integrals(&self) -> (State<T>, State<T>) {
        let n = self.operator.coefficients();
        (
            State::new(self.u[n], self.u[n + 1]),
            State::new(self.u[n + 2], self.u[n + 3]),
        )
    }

    fn dt_rule(
        &self,
        max_dt: Option<T>,
    ) -> impl FnOnce(T) -> Result<T, NumericsError> + use<T, M, F, S> {
        let ts = self.time_step;
        let k = self.degree();
        let h = self.mesh().min_width();
        let t = self.t;
        move |speed: T| {
            let dt = match ts {
                TimeStep::Cfl(c) => c * h / (T::of_usize(2 * k + 1) * speed),
                TimeStep::Fixed(dt) => dt,
            };
            let dt = match max_dt {
                Some(m) if m < dt => m,
                _ => dt,
            };
            if dt > T::zero() && dt.is_finite() {
                Ok(dt)
            } else {
                Err(NumericsError::InvalidTimeStep {
                    t: t.as_f64(),
                    dt: dt.as_f64(),
                    max_speed: speed.as_f64(),
                })
            }
        }
    }

    fn step_limited(&mut self, max_dt: Option<T>) -> Result<T, Error> {
        let choose = self.dt_rule(max_dt);
        let mut speed = T::zero();
        let rule = |s: T| {
            speed = s;
            choose(s)
        };
        let mut nohook = NoHook;
        let hook: &mut dyn StageHook<T> = match self.hook.as_mut() {
            Some(h) => h.as_mut(),
            None => &mut nohook,
        };
        let dt = self
            .rk
            .step(&mut self.operator, self.t, &mut self.u, rule, hook)?;
        self.t += dt;
        self.steps += 1;
        self.last_dt = dt;
        self.last_speed = speed;
        Ok(dt)
    }

    /// One time step; returns dt.
    pub fn step(&mut self) -> Result<T, Error> {
        self.step_limited(None)
    }

    /// Advances to exactly `t_end` (the last step is shortened).
    pub fn advance_to(&mut self, t_end: T) -> Result<RunReport<T>, Error> {
        self.advance_to_with(t_end, &mut ())
    }

    /// [`Solver::advance_to`] with an observer.
    pub fn advance_to_with(
        &mut self,
        t_end: T,
        observer: &mut impl Observer<T>,
    ) -> Result<RunReport<T>, Error> {
        check("t_end", t_end, "a finite end time", |_| true)?;
        let start = Instant::now();
        let steps0 = self.steps;
        let tiny = T::resolvable(1e-12) * t_end.abs().max(T::one());
        while t_end - self.t > tiny {
            let dt = self.step_limited(Some(t_end - self.t))?;
            let p = Progress {
                t: self.t,
                steps: self.steps,
                dt,
                residual: None,
                wall: start.elapsed(),
            };
            if !observer.observe(&p) {
                break;
            }
        }
        Ok(RunReport {
            t: self.t,
            steps: self.steps - steps0,
            wall: start.elapsed(),
        })
    }

    /// Takes `n` steps.
    pub fn advance_steps(&mut self, n: usize) -> Result<RunReport<T>, Error> {
        let start = Instant::now();
        for _ in 0..n {
            self.step()?;
        }
        Ok(RunReport {
            t: self.t,
            steps: n,
            wall: start.elapsed(),
        })
    }

    /// Marches until the relative change per unit time falls below the
    /// tolerance (see [`SteadyReport::residual`]).
    pub fn run_to_steady(
        &mut self,
        criterion: SteadyCriterion<T>,
    ) -> Result<SteadyReport<T>, Error> {
        self.run_to_steady_with(criterion, &mut ())
    }

    /// [`Solver::run_to_steady`] with an observer.
    pub fn run_to_steady_with(
        &mut self,
        criterion: SteadyCriterion<T>,
        observer: &mut impl Observer<T>,
    ) -> Result<SteadyReport<T>, Error> {
        check(
            "tolerance",
            criterion.tolerance,
            "a positive tolerance",
            |x| x > T::zero(),
        )?;
        check("max_time", criterion.max_time, "a finite time", |_| true)?;
        let start = Instant::now();
        let steps0 = self.steps;
        let n = self.operator.coefficients();
        let mut residual = T::infinity();
        while self.t < criterion.max_time {
            self.previous[..n].copy_from_slice(&self.u[..n]);
            let dt = self.step()?;
            let (now, before) = (&self.u[..n], &self.previous[..n]);
            residual = T::of(crate::steady::steady_residual(now, self.last_speed, |i| {
                (now[i] - before[i]) / dt
            }));
            let p = Progress {
                t: self.t,
                steps: self.steps,
                dt,
                residual: Some(residual),
                wall: start.elapsed(),
            };
            if residual < criterion.tolerance {
                return Ok(SteadyReport {
                    t: self.t,
                    steps: self.steps - steps0,
                    residual,
                    wall: start.elapsed(),
                });
            }
            if !observer.observe(&p) {
                break;
            }
        }
        Err(Error::SteadyStateNotReached {
            t: self.t.as_f64(),
            steps: self.steps - steps0,
            residual: residual.as_f64(),
            tolerance: criterion.tolerance.as_f64(),
        })
    }

    /// The discrete state (A, Q) and its z-derivative at z in [0, L]. At an
    /// element interface (within 1e-9 of the element width) the mean of the
    /// two traces is returned.
    pub fn state_at(&self, z: T) -> Result<(State<T>, State<T>), Error> {
        self.field_at(&self.u, z)
    }

    /// A DG field given by `coefficients` (laid out like [`Solver::coefficients`])
    /// and its z-derivative at z, with the interface rule of [`Solver::state_at`].
    fn field_at(&self, coefficients: &[T], z: T) -> Result<(State<T>, State<T>), Error> {
        let e = self.mesh().locate(z).ok_or_else(|| {
            ParameterError::new("z", z.as_f64(), "a position inside the vessel, [0, L]")
        })?;
        let h2 = self.mesh().width(e) * T::of(0.5);
        let xi = (z - self.mesh().nodes()[e]) / h2 - T::one();
        let here = self.operator.evaluate_in(coefficients, e, xi);
        // At an interface (up to rounding) the solution is two-valued: use
        // the mean of both traces, so that the result does not depend on
        // which side rounding picked.
        let near = T::resolvable(1e-9);
        let other = if xi > T::one() - near && e + 1 < self.mesh().elements() {
            Some(self.operator.evaluate_in(coefficients, e + 1, -T::one()))
        } else if xi < near - T::one() && e > 0 {
            Some(self.operator.evaluate_in(coefficients, e - 1, T::one()))
        } else {
            None
        };
        Ok(match other {
            Some((v, d)) => {
                let half = T::of(0.5);
                ((here.0 + v) * half, (here.1 + d) * half)
            }
            None => here,
        })
    }

    /// The semi-discrete time derivative L(t, u) of the current state, laid
    /// out like [`Solver::coefficients`] (allocates; for post-processing).
    pub fn time_derivative(&mut self) -> Result<Vec<T>, Error> {
        let mut du = vec![T::zero(); self.u.len()];
        self.operator.rhs(self.t, &self.u, &mut du)?;
        du.truncate(self.operator.coefficients());
        Ok(du)
    }

    /// Cross-section data (A, Q, their z-derivatives and ∂A/∂t of the
    /// discrete solution) at the given positions, as the input of the
    /// radial reconstruction ([`crate::radial`]).
    pub fn sections(&mut self, z: &[T]) -> Result<Vec<crate::radial::Section<T>>, Error> {
        let rates = self.time_derivative()?;
        z.iter()
            .map(|&z| {
                let (u, du) = self.state_at(z)?;
                let (ut, _) = self.field_at(&rates, z)?;
                let p = self.model().point(z);
                Ok(crate::radial::Section {
                    reference_radius: self.model().reference_radius(&p),
                    reference_radius_z: self.model().reference_radius_derivative(&p),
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

    /// A, Q, U and p at z in [0, L].
    pub fn evaluate(&self, z: T) -> Result<Sample<T>, Error> {
        let (u, _) = self.state_at(z)?;
        let model = self.model();
        let p = model.point(z);
        if !model.is_admissible(&u, &p) {
            return Err(Error::NonPhysicalState {
                t: self.t.as_f64(),
                z: z.as_f64(),
                area: u[0].as_f64(),
                flow: u[1].as_f64(),
            });
        }
        Ok(Sample {
            z,
            area: u[0],
            flow: u[1],
            velocity: u[1] / u[0],
            pressure: model.pressure(&u, &p),
        })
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

    /// Writes `n` evenly spaced samples as CSV with header `z,A,Q,U,p`.
    pub fn write_csv(&self, path: impl AsRef<std::path::Path>, n: usize) -> Result<(), Error> {
        let samples = self.sample(n)?;
        write_samples_csv(path, &samples)
    }
}

/// Writes samples as CSV with header `z,A,Q,U,p` (full precision).
pub fn write_samples_csv<T: Real>(
    path: impl AsRef<std::path::Path>,
    samples: &[Sample<T>],
) -> Result<(), Error> {
    let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(out, "z,A,Q,U,p")?;
    for s in samples {
        writeln!(
            out,
            "{:e},{:e},{:e},{:e},{:e}",
            s.z, s.area, s.flow, s.velocity, s.pressure
        )?;
    }
    out.flush()?;
    Ok(())
}
