//! The paper's section 4 cases, built from its Table 1 (the parameters in
//! `examples/common/table1.rs`, shared with the examples).

use bloodflow1d::prelude::*;

#[path = "../../examples/common/table1.rs"]
mod table1;
pub use table1::*;

/// The paper's stenosis of the given severity with the profile exponent γ.
pub fn stenosis(severity: f64, gamma: f64) -> PaperVessel {
    Vessel::new(
        PaperStenosis::new(LENGTH, RMAX, severity).unwrap(),
        SqrtAreaWall::thin_shell(H, E, SIGMA, RMAX, 0.0).unwrap(),
        PowerLawProfile::from_gamma(gamma).unwrap(),
        Fluid::new(RHO, NU).unwrap(),
    )
    .unwrap()
}

/// A straight classical tube in SI units (blood of 1060 kg/m³ and 4 mPa s,
/// E = 0.4 MPa, h = R/10, γ = 9), as the network tests use.
pub fn si_tube(
    length: f64,
    radius: f64,
) -> ClassicalModel<f64, Uniform<f64>, SqrtAreaWall<f64>, PowerLawProfile<f64>> {
    let wall = SqrtAreaWall::thin_shell(0.1 * radius, 4.0e5, 0.5, radius, 0.0).unwrap();
    let fluid = Fluid::with_dynamic_viscosity(1060.0, 4.0e-3).unwrap();
    let tube = Uniform::new(length, radius).unwrap();
    ClassicalModel::new(
        Vessel::new(tube, wall, PowerLawProfile::from_gamma(9.0).unwrap(), fluid).unwrap(),
    )
}

/// A sinusoidal inflow of mean 22.5 cm/s over the paper's inlet area,
/// Q0 (1 + `amplitude` sin(2 π t / `period`)).
pub fn sinusoidal_inflow(amplitude: f64, period: f64) -> Waveform<f64> {
    let q0 = std::f64::consts::PI * RMAX.powi(2) * 22.5;
    Waveform::function(move |t: f64| {
        q0 * (1.0 + amplitude * (2.0 * std::f64::consts::PI * t / period).sin())
    })
}
