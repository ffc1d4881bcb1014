//! Output: CSV tables of samples and time series, and VTK fields.
//!
//! May import: the scalar and [`crate::error`].

pub mod csv;
