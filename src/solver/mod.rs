//! The solver for one vessel: a [`SolverBuilder`] assembles a [`Solver`],
//! which advances it in time (to a time, for a number of steps, to a steady
//! state or to a periodic state; [`run`]), finds steady states by Newton's
//! method ([`SteadySolver`](crate::numerics::newton::SteadySolver)),
//! records time series at probes ([`probe`]), reports to observers
//! ([`observer`]) and evaluates A, Q, U and p anywhere.
//!
//! May import: everything below it ([`crate::numerics`],
//! [`crate::physics`], [`crate::boundary`], [`crate::io`]).

pub mod builder;
pub mod network;
pub mod observer;
pub mod probe;
pub mod report;
pub mod run;
mod steady;
pub mod sweep;

use crate::Real;
use crate::error::{Error, ParameterError};
use crate::numerics::dg::DgOperator;
use crate::numerics::ends::{EndCondition, Side};
use crate::numerics::flux::{LocalLaxFriedrichs, NumericalFlux};
use crate::numerics::law::State;
use crate::numerics::mesh::Mesh;
use crate::numerics::newton::SteadyProblem;
use crate::numerics::semidiscretization::{DgSemidiscretization, FLUX_INTEGRALS};
use crate::numerics::source::{Pointwise, SourceDiscretization};
use crate::numerics::time::{SemiDiscretization, ShuOsherTableau, StageHook, TimeLoop};
use crate::physics::model::Model;

pub use builder::{DEFAULT_CFL, End, InitialCondition, SolverBuilder, default_quadrature_points};
pub use observer::{Observer, Progress, ProgressPrinter, StopReason};
pub use probe::{Probe, Quantity, TimeSeries};
pub use report::{PeriodicCriterion, PeriodicMeasure, RunReport, SteadyCriterion};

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
    system: DgSemidiscretization<T, M, F, S>,
    clock: TimeLoop<T>,
    u: Vec<T>,
    previous: Vec<T>,
    hook: Option<Box<dyn StageHook<T> + Send>>,
    probes: Vec<TimeSeries<T>>,
}

impl<T: Real, M: Model<T>, F: NumericalFlux<T, M>, S: SourceDiscretization<T, M>>
    Solver<T, M, F, S>
{
    /// Current time.
    pub fn time(&self) -> T {
        self.clock.time()
    }

    /// Steps taken.
    pub fn steps(&self) -> usize {
        self.clock.steps()
    }

    /// Last time step taken (0 before the first step).
    pub fn last_time_step(&self) -> T {
        self.clock.last_time_step()
    }

    /// The model.
    pub fn model(&self) -> &M {
        self.system.operator().law()
    }

    /// The mesh.
    pub fn mesh(&self) -> &Mesh<T> {
        self.system.operator().mesh()
    }

    /// Polynomial degree k.
    pub fn degree(&self) -> usize {
        self.system.operator().reference_element().degree
    }

    /// The time integrator's tableau.
    pub fn tableau(&self) -> &ShuOsherTableau<T> {
        self.clock.tableau()
    }

    /// The DG operator.
    pub fn operator(&self) -> &DgOperator<T, M, F, S> {
        self.system.operator()
    }

    /// The semi-discretisation: the DG operator with both end conditions
    /// and their auxiliary unknowns (a [`SemiDiscretization`] and a
    /// [`SteadyProblem`]).
    pub fn system(&self) -> &DgSemidiscretization<T, M, F, S> {
        &self.system
    }

    /// The semi-discretisation, mutably (to evaluate the right-hand side
    /// directly, e.g. for benchmarks).
    pub fn system_mut(&mut self) -> &mut DgSemidiscretization<T, M, F, S> {
        &mut self.system
    }

    /// The full state vector: the DG coefficients, the auxiliary unknowns
    /// of the ends, then the running flux integrals (see
    /// [`crate::numerics::semidiscretization`]).
    pub fn state_vector(&self) -> &[T] {
        &self.u
    }

    /// The auxiliary unknown `name` of the end on `side` (a Windkessel's
    /// `"capacitor_pressure"`, or the flux integrals
    /// `"flux_integral_0"`/`"flux_integral_1"`).
    pub fn auxiliary(&self, side: Side, name: &str) -> Option<T> {
        self.system.auxiliary_index(side, name).map(|i| self.u[i])
    }

    /// Replaces the condition at the outlet (z = L) between runs: the
    /// coefficients, the inlet's unknowns and the flux integrals are kept,
    /// the new outlet's unknowns start from the current state (see its
    /// [`EndCondition::initialize`]).
    pub fn set_outlet(&mut self, end: impl EndCondition<T, M> + 'static) -> Result<(), Error> {
        self.set_end(Side::Right, Box::new(end))
    }

    /// Replaces the condition at the inlet (z = 0) between runs (see
    /// [`Solver::set_outlet`]).
    pub fn set_inlet(&mut self, end: impl EndCondition<T, M> + 'static) -> Result<(), Error> {
        self.set_end(Side::Left, Box::new(end))
    }

    fn set_end(&mut self, side: Side, end: End<T, M>) -> Result<(), Error> {
        end.validate(side.name())?;
        let t = self.time();
        (self.u, _) = self.system.replace_end(side, end, t, &self.u)?;
        self.previous = vec![T::zero(); self.u.len()];
        self.clock.resize(self.u.len());
        Ok(())
    }

    /// Replaces the steady unknowns (coefficients and the ends' state
    /// unknowns; the flux integrals are kept); checks that the new state is
    /// admissible everywhere.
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
        self.system.rhs(self.time(), u, &mut du)?;
        let n = self.system.steady_len();
        self.u[..n].copy_from_slice(&u[..n]);
        Ok(())
    }

    /// DG coefficients, `[(e * (k+1) + j) * 2 + v]` (v = 0: A, v = 1: Q).
    pub fn coefficients(&self) -> &[T] {
        &self.u[..self.operator().coefficients()]
    }

    /// Number of degrees of freedom N (k + 1) 2.
    pub fn degrees_of_freedom(&self) -> usize {
        self.operator().coefficients()
    }

    /// Vessel volume ∫ A dz of the discrete solution.
    pub fn volume(&self) -> T {
        volume(self.operator(), &self.u)
    }

    /// Time integrals of the boundary numerical fluxes since t = 0:
    /// (∫ F*(0) dt, ∫ F*(L) dt); component 0 is the volume that entered at
    /// z = 0 and left at z = L.
    pub fn boundary_flux_integrals(&self) -> (State<T>, State<T>) {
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

    /// The discrete state (A, Q) and its z-derivative at z in [0, L]. At an
    /// element interface (within 1e-9 of the element width) the mean of the
    /// two traces is returned, except at a breakpoint of the vessel's
    /// properties, where the trace from the right is (the side whose
    /// coefficients a sample there takes).
    pub fn state_at(&self, z: T) -> Result<(State<T>, State<T>), Error> {
        state_at(self.operator(), &self.u, z)
    }

    /// A DG field given by `coefficients` (laid out like [`Solver::coefficients`])
    /// and its z-derivative at z, with the interface rule of [`Solver::state_at`].
    fn field_at(&self, coefficients: &[T], z: T) -> Result<(State<T>, State<T>), Error> {
        field_at(self.operator(), coefficients, z)
    }

    /// The semi-discrete time derivative L(t, u) of the current state, laid
    /// out like [`Solver::coefficients`] (allocates; for post-processing).
    pub fn time_derivative(&mut self) -> Result<Vec<T>, Error> {
        let mut du = vec![T::zero(); self.u.len()];
        self.system.rhs(self.time(), &self.u, &mut du)?;
        du.truncate(self.operator().coefficients());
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
                let p = sample_point(self.operator(), z);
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
        evaluate(self.operator(), &self.u, z, self.time())
    }

    /// The boundary state at one end (the exterior state its condition
    /// imposes, from which the end flux is formed), as a sample: at an
    /// outlet model this is where its pressure–flow relation holds exactly,
    /// while the interior trace ([`Solver::evaluate`]) differs from it by the
    /// discretisation error.
    pub fn end_sample(&self, side: Side) -> Result<Sample<T>, Error> {
        let v = self.system.end_value(side, self.time(), &self.u)?;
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

/// The DG field of `op` given by `coefficients` and its z-derivative at z
/// in [0, L], with the interface rule of [`located`].
fn field_at<T, M, F, S>(
    op: &DgOperator<T, M, F, S>,
    coefficients: &[T],
    z: T,
) -> Result<(State<T>, State<T>), Error>
where
    T: Real,
    M: Model<T>,
    F: NumericalFlux<T, M>,
    S: SourceDiscretization<T, M>,
{
    located(op, z, |e, xi| op.evaluate_in(coefficients, e, xi))
}

/// The state `u` of `op` and its z-derivative at z as the scheme represents
/// it ([`DgOperator::state_in`]), with the interface rule of [`field_at`].
pub(crate) fn state_at<T, M, F, S>(
    op: &DgOperator<T, M, F, S>,
    u: &[T],
    z: T,
) -> Result<(State<T>, State<T>), Error>
where
    T: Real,
    M: Model<T>,
    F: NumericalFlux<T, M>,
    S: SourceDiscretization<T, M>,
{
    located(op, z, |e, xi| op.state_in(u, e, xi))
}

/// The element containing z (see [`Mesh::locate`]), z's reference
/// coordinate ξ there, and the node (e or e + 1) of which z is a rounding
/// (within 1e-9 of the element width), if any.
fn position<T: Real>(mesh: &Mesh<T>, z: T) -> Option<(usize, T, Option<usize>)> {
    let e = mesh.locate(z)?;
    let xi = (z - mesh.nodes()[e]) / (mesh.width(e) * T::of(0.5)) - T::one();
    let near = T::resolvable(1e-9);
    let node = if xi > T::one() - near {
        Some(e + 1)
    } else if xi < near - T::one() {
        Some(e)
    } else {
        None
    };
    Some((e, xi, node))
}

/// The law's coefficients that go with the state sampled at z (see
/// [`located`]): at a breakpoint node, or a rounding from one, the node's
/// right limit, whose element the state comes from; at z = L the limit from
/// inside; elsewhere those at z.
fn sample_point<T, M, F, S>(op: &DgOperator<T, M, F, S>, z: T) -> M::Point
where
    T: Real,
    M: Model<T>,
    F: NumericalFlux<T, M>,
    S: SourceDiscretization<T, M>,
{
    let mesh = op.mesh();
    let special =
        |i: usize| i == mesh.elements() || op.breakpoint_nodes().binary_search(&i).is_ok();
    match position(mesh, z) {
        Some((_, _, Some(i))) if special(i) => op.node_points()[i],
        _ => op.law().point(z),
    }
}

/// `at(e, ξ)` at z in [0, L]; at an element interface (within 1e-9 of the
/// element width) the mean of both sides, at a breakpoint the side to the
/// right of it.
fn located<T, M, F, S>(
    op: &DgOperator<T, M, F, S>,
    z: T,
    at: impl Fn(usize, T) -> (State<T>, State<T>),
) -> Result<(State<T>, State<T>), Error>
where
    T: Real,
    M: Model<T>,
    F: NumericalFlux<T, M>,
    S: SourceDiscretization<T, M>,
{
    let mesh = op.mesh();
    let (e, xi, node) = position(mesh, z).ok_or_else(|| {
        ParameterError::new("z", z.as_f64(), "a position inside the vessel, [0, L]")
    })?;
    let here = at(e, xi);
    // At an interface (up to rounding) the solution is two-valued: use
    // the mean of both traces, so that the result does not depend on
    // which side rounding picked. At a breakpoint it jumps with the
    // coefficients: there the element to the right of the node, whose
    // coefficients a sample takes.
    let breakpoint = |i: usize| op.breakpoint_nodes().binary_search(&i).is_ok();
    let other = match node {
        Some(i) if i == e + 1 && i < mesh.elements() => {
            if breakpoint(i) {
                return Ok(at(i, -T::one()));
            }
            Some(at(i, -T::one()))
        }
        Some(i) if i == e && e > 0 => {
            if breakpoint(i) {
                return Ok(here);
            }
            Some(at(e - 1, T::one()))
        }
        _ => None,
    };
    Ok(match other {
        Some((v, d)) => {
            let half = T::of(0.5);
            ((here.0 + v) * half, (here.1 + d) * half)
        }
        None => here,
    })
}

/// A, Q, U and p of the DG state `u` of `op` at z (time t names the
/// moment in an error).
fn evaluate<T, M, F, S>(
    op: &DgOperator<T, M, F, S>,
    u: &[T],
    z: T,
    t: T,
) -> Result<Sample<T>, Error>
where
    T: Real,
    M: Model<T>,
    F: NumericalFlux<T, M>,
    S: SourceDiscretization<T, M>,
{
    let (u, _) = state_at(op, u, z)?;
    let model = op.law();
    let p = sample_point(op, z);
    if !model.is_admissible(&u, &p) {
        return Err(Error::NonPhysicalState {
            t: t.as_f64(),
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

/// Vessel volume ∫ A dz of the DG state `u` of `op`.
fn volume<T, M, F, S>(op: &DgOperator<T, M, F, S>, u: &[T]) -> T
where
    T: Real,
    M: Model<T>,
    F: NumericalFlux<T, M>,
    S: SourceDiscretization<T, M>,
{
    let m = op.reference_element().modes();
    let mesh = op.mesh();
    (0..mesh.elements())
        .map(|e| u[e * m * 2] * mesh.width(e))
        .fold(T::zero(), |a, b| a + b)
}

/// Writes samples as CSV with header `z,A,Q,U,p` (full precision).
pub fn write_samples_csv<T: Real>(
    path: impl AsRef<std::path::Path>,
    samples: &[Sample<T>],
) -> Result<(), Error> {
    let columns: [Vec<T>; 5] = [
        samples.iter().map(|s| s.z).collect(),
        samples.iter().map(|s| s.area).collect(),
        samples.iter().map(|s| s.flow).collect(),
        samples.iter().map(|s| s.velocity).collect(),
        samples.iter().map(|s| s.pressure).collect(),
    ];
    let refs: Vec<&[T]> = columns.iter().map(|c| c.as_slice()).collect();
    crate::io::csv::write_columns(path, &["z", "A", "Q", "U", "p"], &refs)
}
