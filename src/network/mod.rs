//! Networks of vessels: the [`topology`] (which vessel ends meet where),
//! the [`junction`] coupling (mass conservation and pressure continuity,
//! solved by Newton at every stage) and the network's
//! [`semidiscretization`] (one DG discretisation per vessel, each with its
//! own model, mesh and degree, coupled at the junctions), with 0D two-port
//! [`element`]s (a lumped stenosis) at junctions of two ends. The solver that
//! runs a network is [`crate::solver::network::NetworkSolver`].
//!
//! May import: the scalar, [`crate::error`], the numerics, the physics and
//! the boundary conditions.

pub mod element;
pub mod junction;
pub mod multirate;
pub mod semidiscretization;
pub mod topology;

pub use junction::{
    EndPressure, JunctionCoupling, JunctionPressure, JunctionSolution, PressureContinuity,
};
pub use multirate::Multirate;
pub use semidiscretization::NetworkSemidiscretization;
pub use topology::{EndRole, Topology, VesselEnd};
