//! The parameters of the paper's section 4 (its Table 1, SPEC section 6),
//! CGS: shared by the examples and the integration tests.

#![allow(dead_code)]

use bloodflow1d::prelude::*;

/// Blood density ρ, g/cm^3.
pub const RHO: f64 = 1.055;
/// Kinematic viscosity ν, cm^2/s.
pub const NU: f64 = 0.04;
/// Vessel length L, cm.
pub const LENGTH: f64 = 6.0;
/// Unstenosed radius R_max, cm.
pub const RMAX: f64 = 0.18;
/// Wall thickness h, cm.
pub const H: f64 = 0.06;
/// Young's modulus E, dyn/cm^2.
pub const E: f64 = 5.02e6;
/// Poisson ratio σ.
pub const SIGMA: f64 = 0.5;
/// Peak inflow velocity, cm/s.
pub const PEAK_VELOCITY: f64 = 45.0;

/// The paper's vessel: its stenosis, the thin-shell square-root wall and a
/// power-law profile.
pub type PaperVessel = Vessel<f64, PaperStenosis<f64>, SqrtAreaWall<f64>, PowerLawProfile<f64>>;
