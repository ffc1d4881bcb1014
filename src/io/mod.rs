//! Output: CSV tables of samples and time series, and legacy-VTK grids.
//!
//! May import: the scalar and [`crate::error`].

pub mod csv;
pub mod vtk;
