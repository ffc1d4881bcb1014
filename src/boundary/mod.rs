//! Boundary models: prescribed waveforms, conditions imposed through the
//! characteristics (flow, pressure, absorbing, reflection coefficient,
//! weak exterior state) and lumped outlet models (Windkessel, resistance),
//! all implementing the numerics' object-safe
//! [`EndCondition`](crate::numerics::ends::EndCondition).
//!
//! May import: the scalar, [`crate::error`], [`crate::numerics::ends`] and
//! [`crate::numerics::law`], and [`crate::physics`].

pub mod characteristic;
pub mod outlet;
pub mod waveform;

pub use characteristic::BoundaryCondition;
pub use outlet::{CapacitorStart, Resistance, ThreeElementWindkessel};
pub use waveform::{FourierSeries, PeriodicSpline, Waveform};
