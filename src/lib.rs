#![doc = include_str!("../README.md")]
#![warn(missing_docs)]
// Index loops mirror the quadrature sums of the DG formulas; iterator chains would hide them.
#![allow(clippy::needless_range_loop)]

//! # Layout
//!
//! The module tree follows the layers, each importing only the ones before it:
//! [`numerics`] (balance laws in the abstract, DG, fluxes, time integration,
//! Newton; no blood), [`physics`] (fluid, geometry, wall laws, closures,
//! vessels, models, characteristics, stenosis losses), [`boundary`]
//! (waveforms, characteristic conditions, 0D outlets), [`network`]
//! (topology, junctions, two-port elements, the network's
//! semi-discretisation, multirate stepping),
//! [`solver`] (builder, run loop, observers, probes, report; the network
//! builder and solver), [`radial`] (the 2D reconstruction) and [`io`] (CSV,
//! VTK, openBF model files).

pub mod boundary;
pub mod error;
mod files;
pub mod io;
pub mod network;
pub mod numerics;
pub mod physics;
pub mod radial;
mod scalar;
mod setters;
pub mod solver;

pub use error::{Error, ParameterError};
pub use numerics::law::State;
pub use physics::fluid::Fluid;
pub use scalar::Real;

/// The commonly used types and traits.
pub mod prelude {
    pub use crate::boundary::{
        BoundaryCondition, CapacitorStart, FourierSeries, PeriodicSpline, Resistance,
        ThreeElementWindkessel, Waveform,
    };
    pub use crate::error::{Error, ParameterError};
    pub use crate::numerics::ends::{EndCondition, Side};
    pub use crate::numerics::flux::{Hll, LocalLaxFriedrichs, NumericalFlux};
    pub use crate::numerics::law::{BalanceLaw, State};
    pub use crate::numerics::newton::{NewtonReport, SteadySolver};
    pub use crate::numerics::time::{ClassicalRk4, ForwardEuler, SspRk2, SspRk3};
    pub use crate::numerics::well_balanced::Scheme;
    pub use crate::physics::any_model::{AnyModel, ModelKind};
    pub use crate::physics::closure::{Closure, PowerLawProfile};
    pub use crate::physics::fluid::Fluid;
    pub use crate::physics::geometry::{
        Geometry, LinearTaper, PaperStenosis, Piecewise, Tabulated, Uniform,
    };
    pub use crate::physics::model::{ClassicalModel, ExtendedModel, Model, WallTraction};
    pub use crate::physics::vessel::Vessel;
    pub use crate::physics::vessel_model::VesselModel;
    pub use crate::physics::wall::{SegmentedWall, SqrtAreaWall, WallLaw};
    pub use crate::solver::{
        InitialCondition, Limits, Observer, PeriodicCriterion, PeriodicMeasure, Progress,
        ProgressPrinter, Quantity, RunReport, Sample, Solver, SolverBuilder, SteadyCriterion,
        StepFloor, StopReason,
    };
}
