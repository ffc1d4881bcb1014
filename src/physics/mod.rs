//! The physics layer: blood, vessel geometry, wall (tube) laws,
//! velocity-profile closures, the vessel that joins them, the classical and
//! extended models with their fluxes, sources and wave speeds, the
//! models' characteristics, and stenosis pressure losses.
//!
//! May import: the scalar, [`crate::error`] and the numerics' balance-law
//! interface ([`crate::numerics::law`]) that the models implement, and
//! [`crate::numerics::ends::Side`].

pub mod any_model;
pub mod characteristics;
pub mod check;
pub mod closure;
mod delegate;
pub mod fluid;
pub mod geometry;
pub mod loss;
pub mod model;
pub mod vessel;
pub mod vessel_model;
pub mod wall;
