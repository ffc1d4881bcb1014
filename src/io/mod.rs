//! Input and output: CSV tables of samples and time series, legacy-VTK
//! grids, and (feature `serde`) openBF model files with the limits their
//! YAML is checked against.
//!
//! May import: the scalar and [`crate::error`]; `openbf`, which builds
//! networks, everything.

pub mod csv;
#[cfg(feature = "serde")]
pub mod openbf;
pub mod vtk;
#[cfg(feature = "serde")]
pub mod yaml_limits;
