//! Acceptance 4: the change of the vessel volume ∫ A dz equals the time
//! integral of the boundary mass fluxes, ∫ (Q_in - Q_out) dt, to 1e-10
//! relative, for both models on a stenosis with pulsatile inflow, and on
//! vessels whose R0' does not vanish at the ends (a linear taper and a
//! tabulated spline), where the boundary conditions meet the extended
//! model's non-conservative source.

use crate::common;

use bloodflow1d::physics::loss::{ExpansionLoss, SegmentLoss, WithLoss, YoungTsai};
use bloodflow1d::prelude::*;
use common::cases::stenosis;

fn check<M: Model<f64>>(model: M) {
    check_with(model, Scheme::Plain);
}

fn check_with<M: Model<f64>>(model: M, scheme: Scheme) {
    let length = model.length();
    let mut s =
        common::solvers::flow_builder(model, 50, 2, common::cases::sinusoidal_inflow(0.8, 0.02))
            .scheme(scheme)
            .build()
            .unwrap();
    let v0 = s.volume();
    s.advance_to(0.013 * length / 6.0).unwrap();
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

/// The well-balanced schemes (issue 12) keep the mass flux the same on
/// both sides of every interface, so mass is conserved as with the plain
/// scheme.
#[test]
fn the_well_balanced_schemes_conserve_mass() {
    for scheme in [Scheme::WellBalanced, Scheme::WellBalancedMoving] {
        check_with(ClassicalModel::new(stenosis(0.5, 9.0)), scheme);
        check_with(ExtendedModel::new(stenosis(0.5, 9.0)), scheme);
    }
}

/// Steps in R0 and in the wall stiffness inside the vessel (breakpoints,
/// issue 12): the coupling across them gives both sides the same mass
/// flux, for both models and every scheme.
#[test]
fn vessels_with_steps_conserve_mass() {
    let stepped = |extended: bool| {
        let wide =
            || Box::new(Uniform::new(2.0, 0.18).unwrap()) as Box<dyn Geometry<f64> + Send + Sync>;
        let geometry = Piecewise::new(vec![
            wide(),
            Box::new(Uniform::new(1.0, 0.12).unwrap()),
            Box::new(PaperStenosis::new(6.0, 0.18, 0.4).unwrap()),
        ])
        .unwrap();
        let g = 7.0e6;
        let wall = SegmentedWall::new(vec![
            (0.0, SqrtAreaWall::new(g, 0.0).unwrap()),
            (5.0, SqrtAreaWall::new(3.0 * g, 0.0).unwrap()),
        ])
        .unwrap();
        let v = stenosis(0.5, 9.0);
        let v = Vessel::new(geometry, wall, v.closure, v.fluid).unwrap();
        if extended {
            AnyModel::Extended(ExtendedModel::new(v))
        } else {
            AnyModel::Classical(ClassicalModel::new(v))
        }
    };
    for scheme in Scheme::ALL {
        check_with(stepped(false), scheme);
        check_with(stepped(true), scheme);
    }
}

#[test]
fn classical_model_conserves_mass() {
    check(ClassicalModel::new(stenosis(0.5, 9.0)));
}

#[test]
fn extended_model_conserves_mass() {
    check(ExtendedModel::new(stenosis(0.5, 9.0)));
}

/// The stenosis losses act on the momentum equation only: mass stays
/// conserved with either switched on.
#[test]
fn models_with_stenosis_losses_conserve_mass() {
    let v = || stenosis(0.5, 9.0);
    let fluid = v().fluid;
    let segment = || {
        SegmentLoss::new(YoungTsai::new(0.36, 0.18, 1.0).unwrap(), &fluid)
            .over(2.0, 3.0)
            .unwrap()
    };
    let expansion = || ExpansionLoss::of_closure(&v().closure);
    check(WithLoss::new(ClassicalModel::new(v()), expansion()).unwrap());
    check(WithLoss::new(ExtendedModel::new(v()), expansion()).unwrap());
    check(WithLoss::new(ClassicalModel::new(v()), segment()).unwrap());
    check(WithLoss::new(ExtendedModel::new(v()), segment()).unwrap());
}

fn with_geometry<G: Geometry<f64>>(
    g: G,
) -> Vessel<f64, G, SqrtAreaWall<f64>, PowerLawProfile<f64>> {
    use common::cases::*;
    Vessel::new(
        g,
        SqrtAreaWall::thin_shell(H, E, SIGMA, RMAX, 0.0).unwrap(),
        PowerLawProfile::from_gamma(9.0).unwrap(),
        Fluid::new(RHO, NU).unwrap(),
    )
    .unwrap()
}

/// A taper from 0.2 to 0.14 cm: R0' = -0.01 everywhere, ends included.
#[test]
fn tapered_vessel_conserves_mass() {
    let taper = || LinearTaper::new(6.0, 0.2, 0.14).unwrap();
    check(ClassicalModel::new(with_geometry(taper())));
    check(ExtendedModel::new(with_geometry(taper())));
}

/// A spline through a stenosis on a taper: R0' != 0 at both ends.
#[test]
fn tabulated_vessel_conserves_mass() {
    let z: Vec<f64> = (0..=60).map(|i| 0.1 * i as f64).collect();
    let r: Vec<f64> = z
        .iter()
        .map(|z| 0.2 - 0.01 * z - 0.06 * (-((z - 3.0) / 0.5).powi(2)).exp())
        .collect();
    let spline = || Tabulated::new(&z, &r).unwrap();
    assert!(spline().radius_derivative(0.0).abs() > 5e-3);
    assert!(spline().radius_derivative(6.0).abs() > 5e-3);
    check(ClassicalModel::new(with_geometry(spline())));
    check(ExtendedModel::new(with_geometry(spline())));
}
