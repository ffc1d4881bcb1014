#![doc = include_str!("../README.md")]
#![warn(missing_docs)]
// Index loops mirror the quadrature sums of the DG formulas; iterator chains would hide them.
#![allow(clippy::needless_range_loop)]

pub mod basis;
pub mod boundary;
pub mod closure;
pub mod dg;
pub mod error;
pub mod fluid;
pub mod flux;
pub mod geometry;
pub mod law;
pub mod mesh;
pub mod model;
pub mod radial;
mod scalar;
pub mod solver;
pub mod source;
pub mod steady;
pub mod time;
pub mod vessel;
pub mod wall;

pub use error::{Error, ParameterError};
pub use fluid::Fluid;
pub use law::State;
pub use scalar::Real;

/// The commonly used types and traits.
pub mod prelude {
    pub use crate::boundary::{BoundaryCondition, Waveform};
    pub use crate::closure::{Closure, PowerLawProfile};
    pub use crate::error::{Error, ParameterError};
    pub use crate::fluid::Fluid;
    pub use crate::flux::{Hll, LocalLaxFriedrichs, NumericalFlux};
    pub use crate::geometry::{Geometry, LinearTaper, PaperStenosis, Tabulated, Uniform};
    pub use crate::law::{BalanceLaw, State};
    pub use crate::model::{ClassicalModel, ExtendedModel, Model, WallTraction};
    pub use crate::solver::{
        InitialCondition, Sample, Solver, SolverBuilder, SteadyCriterion, SteadyReport,
    };
    pub use crate::steady::{NewtonReport, SteadySolver};
    pub use crate::time::{ClassicalRk4, ForwardEuler, SspRk2, SspRk3};
    pub use crate::vessel::Vessel;
    pub use crate::wall::{SqrtAreaWall, WallLaw};
}
