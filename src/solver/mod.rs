//! The solvers: one driver, [`Simulation`] ([`simulation`]), for one vessel
//! ([`Solver`], assembled by a [`SolverBuilder`]) and for networks
//! ([`network::NetworkSolver`], assembled by a
//! [`network::NetworkBuilder`]). It advances the system in time (to a time,
//! for a number of steps, to a steady state or to a periodic state), finds
//! steady states by Newton's method
//! ([`SteadySolver`](crate::numerics::newton::SteadySolver)), records time
//! series at probes ([`probe`]), reports to observers ([`observer`]),
//! evaluates A, Q, U and p anywhere ([`VesselView`]) and runs sweeps of
//! independent cases ([`sweep`]).
//!
//! May import: everything below it ([`crate::numerics`],
//! [`crate::physics`], [`crate::boundary`], [`crate::io`]).

pub mod builder;
pub mod limits;
pub mod network;
pub mod observer;
pub mod probe;
pub mod report;
pub mod run;
pub mod simulation;
pub mod sweep;

use crate::Real;
use crate::error::{Error, ParameterError};
use crate::numerics::dg::DgOperator;
use crate::numerics::ends::{EndCondition, Side};
use crate::numerics::flux::{LocalLaxFriedrichs, NumericalFlux};
use crate::numerics::law::State;
use crate::numerics::mesh::Mesh;
use crate::numerics::semidiscretization::DgSemidiscretization;
use crate::numerics::source::{Pointwise, SourceDiscretization};
use crate::physics::model::Model;

pub use builder::{DEFAULT_CFL, End, InitialCondition, SolverBuilder, default_quadrature_points};
pub use limits::{Limits, StepFloor};
pub use observer::{Observer, Progress, ProgressPrinter, StopReason};
pub use probe::{Probe, Quantity, TimeSeries};
pub use report::{PeriodicCriterion, PeriodicMeasure, RunReport, SteadyCriterion};
pub use simulation::{Simulation, VesselSystem, VesselView};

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

/// A DG solver for one vessel and a [`Model`]: the one driver
/// ([`Simulation`]) over the vessel's semi-discretisation. Built by
/// [`SolverBuilder`]; everything a network does, it does (it is a system
/// of one vessel, named `vessel`), and it keeps the shorter calls of one
/// vessel below.
pub type Solver<T, M, F = LocalLaxFriedrichs, S = Pointwise> =
    Simulation<T, DgSemidiscretization<T, M, F, S>>;

impl<T: Real, M: Model<T>, F: NumericalFlux<T, M>, S: SourceDiscretization<T, M>>
    Simulation<T, DgSemidiscretization<T, M, F, S>>
{
    /// The vessel (the one a single-vessel solver has).
    fn the_vessel(&self) -> VesselView<'_, T, DgSemidiscretization<T, M, F, S>> {
        self.vessel_unchecked(0)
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

    /// The DG operator.
    pub fn operator(&self) -> &DgOperator<T, M, F, S> {
        self.system.operator()
    }

    /// The auxiliary unknown `name` of the end on `side` (a Windkessel's
    /// `"capacitor_pressure"`, or the flux integrals
    /// `"flux_integral_0"`/`"flux_integral_1"`).
    pub fn auxiliary(&self, side: Side, name: &str) -> Option<T> {
        self.the_vessel().auxiliary(side, name)
    }

    /// Replaces the condition at the outlet (z = L) between runs: the
    /// coefficients, the inlet's unknowns and the flux integrals are kept,
    /// the new outlet's unknowns start from the current state (see its
    /// [`EndCondition::initialize`]).
    pub fn set_outlet(&mut self, end: impl EndCondition<T, M> + 'static) -> Result<(), Error> {
        self.set_boundary(0, Side::Right, end).map(drop)
    }

    /// Replaces the condition at the inlet (z = 0) between runs (see
    /// [`Solver::set_outlet`]).
    pub fn set_inlet(&mut self, end: impl EndCondition<T, M> + 'static) -> Result<(), Error> {
        self.set_boundary(0, Side::Left, end).map(drop)
    }

    /// DG coefficients, `[(e * (k+1) + j) * 2 + v]` (v = 0: A, v = 1: Q).
    pub fn coefficients(&self) -> &[T] {
        self.the_vessel().coefficients()
    }

    /// Vessel volume ∫ A dz of the discrete solution.
    pub fn volume(&self) -> T {
        self.the_vessel().volume()
    }

    /// Time integrals of the boundary numerical fluxes since t = 0:
    /// (∫ F*(0) dt, ∫ F*(L) dt); component 0 is the volume that entered at
    /// z = 0 and left at z = L.
    pub fn boundary_flux_integrals(&self) -> (State<T>, State<T>) {
        self.the_vessel().flux_integrals()
    }

    /// The discrete state (A, Q) and its z-derivative at z in [0, L] (see
    /// [`VesselView::state_at`]).
    pub fn state_at(&self, z: T) -> Result<(State<T>, State<T>), Error> {
        self.the_vessel().state_at(z)
    }

    /// The semi-discrete time derivative L(t, u) of the current state, laid
    /// out like [`Solver::coefficients`] (allocates; for post-processing).
    pub fn time_derivative(&mut self) -> Result<Vec<T>, Error> {
        let mut du = self.rates()?;
        du.truncate(self.operator().coefficients());
        Ok(du)
    }

    /// Cross-section data (A, Q, their z-derivatives and ∂A/∂t of the
    /// discrete solution) at the given positions, as the input of the
    /// radial reconstruction ([`crate::radial`]).
    pub fn sections(&mut self, z: &[T]) -> Result<Vec<crate::radial::Section<T>>, Error> {
        self.vessel_sections(0, z)
    }

    /// A, Q, U and p at z in [0, L].
    pub fn evaluate(&self, z: T) -> Result<Sample<T>, Error> {
        self.the_vessel().evaluate(z)
    }

    /// The boundary state at one end (see [`VesselView::end_sample`]).
    pub fn end_sample(&self, side: Side) -> Result<Sample<T>, Error> {
        self.the_vessel().end_sample(side)
    }

    /// Samples at `n >= 2` evenly spaced points of [0, L] (ends included).
    pub fn sample(&self, n: usize) -> Result<Vec<Sample<T>>, Error> {
        self.the_vessel().sample(n)
    }

    /// Writes `n` evenly spaced samples as CSV with header `z,area,flow,velocity,pressure`.
    pub fn write_csv(&self, path: impl AsRef<std::path::Path>, n: usize) -> Result<(), Error> {
        self.the_vessel().write_csv(path, n)
    }

    /// Adds a probe at z in [0, L], recording after every `every`-th step
    /// (`every` >= 1); returns its index in [`Simulation::probes`].
    pub fn add_probe(
        &mut self,
        name: impl Into<String>,
        z: T,
        every: usize,
    ) -> Result<usize, Error> {
        self.add_vessel_probe(0, name, z, every)
    }
}

/// The state `u` of `op` and its z-derivative at z as the scheme represents
/// it ([`DgOperator::state_in`]), with the interface rule of [`located`].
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
pub(crate) fn sample_point<T, M, F, S>(op: &DgOperator<T, M, F, S>, z: T) -> M::Point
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
pub(crate) fn located<T, M, F, S>(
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
pub(crate) fn evaluate<T, M, F, S>(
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
pub(crate) fn volume<T, M, F, S>(op: &DgOperator<T, M, F, S>, u: &[T]) -> T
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

/// Writes samples as CSV with header `z,area,flow,velocity,pressure` (full precision).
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
    crate::io::csv::write_columns(path, &["z", "area", "flow", "velocity", "pressure"], &refs)
}
