//! Acceptance 4: the change of the vessel volume ∫ A dz equals the time
//! integral of the boundary mass fluxes, ∫ (Q_in - Q_out) dt, to 1e-10
//! relative, for both models on a stenosis with pulsatile inflow.

mod common;

use bloodflow1d::prelude::*;
use common::cases::stenosis;

fn check<M: Model<f64>>(model: M) {
    let q0 = std::f64::consts::PI * 0.18f64.powi(2) * 22.5;
    let mut s = SolverBuilder::new(model)
        .elements(50)
        .degree(2)
        .inlet(BoundaryCondition::flow(Waveform::function(
            move |t: f64| q0 * (1.0 + 0.8 * (2.0 * std::f64::consts::PI * t / 0.02).sin()),
        )))
        .outlet(BoundaryCondition::pressure(0.0))
        .build()
        .unwrap();
    let v0 = s.volume();
    s.advance_to(0.013).unwrap();
    let dv = s.volume() - v0;
    let (inlet, outlet) = s.boundary_flux_integrals();
    let through = inlet[0] - outlet[0];
    eprintln!("{}: dV = {dv:e}, in - out = {through:e}", s.model().name());
    // a real change of volume, not a trivially balanced zero
    assert!(dv.abs() > 1e-3 * v0, "volume barely changed: {dv:e}");
    assert!(
        (dv - through).abs() <= 1e-10 * dv.abs(),
        "volume change {dv:e} vs boundary fluxes {through:e}"
    );
}

#[test]
fn classical_model_conserves_mass() {
    check(ClassicalModel::new(stenosis(0.5, 9.0)));
}

#[test]
fn extended_model_conserves_mass() {
    check(ExtendedModel::new(stenosis(0.5, 9.0)));
}
