//! The numerics layer: balance laws in the abstract, the DG space
//! discretisation, numerical fluxes, time integration and the steady Newton
//! solver. Nothing here knows about blood: a model enters only through
//! [`law::BalanceLaw`], and whatever lies beyond a domain's ends only
//! through [`ends::EndCondition`].
//!
//! May import: the scalar ([`crate::Real`]) and [`crate::error`]; never
//! [`crate::physics`], [`crate::boundary`] or [`crate::solver`].

pub mod basis;
pub mod breakpoint;
pub mod dg;
pub mod ends;
pub mod flux;
pub mod law;
pub mod mesh;
pub mod newton;
pub mod semidiscretization;
pub mod source;
pub mod spline;
pub mod time;
pub mod well_balanced;
