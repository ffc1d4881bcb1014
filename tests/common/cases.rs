//! Parameters of the paper's section 4 (Table 1, SPEC section 6), CGS.

use bloodflow1d::prelude::*;

pub const RHO: f64 = 1.055;
pub const NU: f64 = 0.04;
pub const LENGTH: f64 = 6.0;
pub const RMAX: f64 = 0.18;
pub const H: f64 = 0.06;
pub const E: f64 = 5.02e6;
pub const SIGMA: f64 = 0.5;
pub const PEAK_VELOCITY: f64 = 45.0;

pub type StenosisVessel = Vessel<f64, PaperStenosis<f64>, SqrtAreaWall<f64>, PowerLawProfile<f64>>;

/// The paper's stenosis of the given severity with the profile exponent γ.
pub fn stenosis(severity: f64, gamma: f64) -> StenosisVessel {
    Vessel::new(
        PaperStenosis::new(LENGTH, RMAX, severity).unwrap(),
        SqrtAreaWall::thin_shell(H, E, SIGMA, RMAX, 0.0).unwrap(),
        PowerLawProfile::from_gamma(gamma).unwrap(),
        Fluid::new(RHO, NU).unwrap(),
    )
    .unwrap()
}
