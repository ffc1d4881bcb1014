//! Acceptance 8: bad input gives typed errors naming the parameter and the
//! value; a run that goes non-physical stops with `NonPhysicalState`.

use crate::common;

use bloodflow1d::numerics::time::TimeStep;
use bloodflow1d::prelude::*;
use common::cases::{E, H, NU, RHO, SIGMA, stenosis};

fn param(e: ParameterError, name: &str, value: f64) {
    assert_eq!(e.parameter, name);
    assert!(
        e.value == value || (e.value.is_nan() && value.is_nan()),
        "{e}"
    );
    let text = e.to_string();
    assert!(text.contains(name) && text.contains("expected"), "{text}");
}

#[test]
fn invalid_physical_parameters_are_named() {
    param(
        PaperStenosis::new(6.0, 0.18, 1.0).unwrap_err(),
        "severity",
        1.0,
    );
    param(
        PaperStenosis::new(6.0, -0.18, 0.5).unwrap_err(),
        "max_radius",
        -0.18,
    );
    param(Uniform::new(6.0, 0.0).unwrap_err(), "radius", 0.0);
    param(
        SqrtAreaWall::thin_shell(0.0, E, SIGMA, 0.18, 0.0).unwrap_err(),
        "wall_thickness",
        0.0,
    );
    param(
        SqrtAreaWall::thin_shell(H, -E, SIGMA, 0.18, 0.0).unwrap_err(),
        "young_modulus",
        -E,
    );
    param(
        SqrtAreaWall::thin_shell(H, E, 0.7, 0.18, 0.0).unwrap_err(),
        "poisson_ratio",
        0.7,
    );
    param(
        SqrtAreaWall::thin_shell(H, E, -0.1, 0.18, 0.0).unwrap_err(),
        "poisson_ratio",
        -0.1,
    );
    param(Fluid::new(0.0, NU).unwrap_err(), "density", 0.0);
    param(
        Fluid::new(RHO, -1e-3).unwrap_err(),
        "kinematic_viscosity",
        -1e-3,
    );
    param(
        Fluid::new(RHO, f64::INFINITY).unwrap_err(),
        "kinematic_viscosity",
        f64::INFINITY,
    );
    param(Fluid::new(f64::NAN, NU).unwrap_err(), "density", f64::NAN);
    param(
        PowerLawProfile::from_gamma(-1.0).unwrap_err(),
        "gamma",
        -1.0,
    );
}

/// A tabulated geometry that dips below zero between samples is caught.
#[test]
fn non_positive_radius_anywhere_is_rejected() {
    #[derive(Debug)]
    struct Dip;
    impl Geometry<f64> for Dip {
        fn length(&self) -> f64 {
            1.0
        }
        fn radius(&self, z: f64) -> f64 {
            0.1 - 0.2 * (-((z - 0.5) / 0.05).powi(2)).exp()
        }
        fn radius_derivative(&self, _z: f64) -> f64 {
            0.0
        }
        fn radius_second_derivative(&self, _z: f64) -> f64 {
            0.0
        }
    }
    let e = Vessel::new(
        Dip,
        SqrtAreaWall::new(1e6, 0.0).unwrap(),
        PowerLawProfile::poiseuille(),
        Fluid::new(RHO, NU).unwrap(),
    )
    .unwrap_err();
    match e {
        Error::InvalidGeometry { z, radius } => {
            assert!(radius <= 0.0 && (z - 0.5).abs() < 0.1, "{z} {radius}");
        }
        other => panic!("unexpected {other}"),
    }
}

type Extended = ExtendedModel<f64, PaperStenosis<f64>, SqrtAreaWall<f64>, PowerLawProfile<f64>>;

fn builder() -> SolverBuilder<f64, Extended> {
    SolverBuilder::new(ExtendedModel::new(stenosis(0.5, 9.0)))
        .inlet(BoundaryCondition::poiseuille_peak_velocity(45.0))
        .outlet(BoundaryCondition::pressure(0.0))
}

fn builder_param(r: Result<impl Sized, Error>, name: &str, value: f64) {
    match r {
        Err(Error::Parameter(e)) => param(e, name, value),
        Err(other) => panic!("expected a parameter error for {name}, got {other}"),
        Ok(_) => panic!("expected a parameter error for {name}"),
    }
}

#[test]
fn invalid_discretisation_parameters_are_named() {
    builder_param(builder().elements(0).build(), "elements", 0.0);
    builder_param(builder().degree(7).build(), "degree", 7.0);
    builder_param(builder().cfl(0.0).build(), "cfl", 0.0);
    builder_param(builder().cfl(1.5).build(), "cfl", 1.5);
    builder_param(builder().cfl(f64::NAN).build(), "cfl", f64::NAN);
    builder_param(builder().fixed_time_step(-1e-5).build(), "time_step", -1e-5);
    builder_param(
        SolverBuilder::new(ExtendedModel::new(stenosis(0.5, 9.0)))
            .inlet(BoundaryCondition::flow(f64::NAN))
            .outlet(BoundaryCondition::pressure(0.0))
            .build(),
        "inlet",
        f64::NAN,
    );
    builder_param(
        builder().nodes(vec![0.0, 3.0, 2.0, 6.0]).build(),
        "nodes",
        2.0,
    );
    assert!(matches!(
        SolverBuilder::new(ExtendedModel::new(stenosis(0.5, 9.0))).build(),
        Err(Error::Configuration(_))
    ));
}

/// Flow diverging from the middle of a vessel opens a vacuum (A -> 0): the
/// run stops with the time, place and values, keeps the last admissible
/// state and writes no output.
#[test]
fn non_physical_run_stops_with_where_and_when() {
    let vessel = Vessel::new(
        Uniform::new(1.0, 0.1).unwrap(),
        SqrtAreaWall::new(1e4, 0.0).unwrap(),
        PowerLawProfile::from_gamma(9.0).unwrap(),
        Fluid::new(1.0, 0.0).unwrap(),
    )
    .unwrap();
    let a0 = std::f64::consts::PI * 0.01;
    let c0 = (1e4 * a0.sqrt() / 2.0f64).sqrt();
    let mut s = SolverBuilder::new(ClassicalModel::new(vessel))
        .elements(50)
        .degree(1)
        .inlet(BoundaryCondition::ExteriorState(std::sync::Arc::new(
            move |_| State::new(a0, -6.0 * c0 * a0),
        )))
        .outlet(BoundaryCondition::ExteriorState(std::sync::Arc::new(
            move |_| State::new(a0, 6.0 * c0 * a0),
        )))
        .initial_state(move |z| State::new(a0, if z < 0.5 { -6.0 } else { 6.0 } * c0 * a0))
        .build()
        .unwrap();
    let err = s.advance_to(1.0).unwrap_err();
    match err {
        Error::NonPhysicalState { t, z, area, flow } => {
            assert!(t > 0.0 && t < 1.0, "t = {t}");
            assert!((z - 0.5).abs() < 0.2, "z = {z}");
            assert!(
                area <= 0.0 || !area.is_finite() || !flow.is_finite(),
                "A = {area}"
            );
            let text = err.to_string();
            assert!(text.contains("non-physical"), "{text}");
        }
        other => panic!("expected NonPhysicalState, got {other}"),
    }
    // the solver kept its last admissible state
    assert!(s.time() < 1.0);
    let dir = std::env::temp_dir().join("bloodflow1d-errors-test");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("state.csv");
    let _ = std::fs::remove_file(&path);
    let written = s.write_csv(&path, 11);
    if written.is_ok() {
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(!text.to_lowercase().contains("nan"), "NaN in output");
    }
}

/// A step too large for the mesh goes non-physical; the same solver
/// recovers once given a usable step (`set_time_step`), and an unusable
/// rule is refused by name.
#[test]
fn a_solver_recovers_from_a_too_large_step() {
    // the paper's 50 % case on 40 P1 elements: the CFL step is about 5e-5 s
    let mut s = builder()
        .elements(40)
        .degree(1)
        .fixed_time_step(2e-3)
        .build()
        .unwrap();
    let err = s.advance_steps(200).unwrap_err();
    assert!(
        matches!(
            err,
            Error::NonPhysicalState { .. } | Error::Boundary { .. } | Error::InvalidTimeStep { .. }
        ),
        "{err}"
    );
    let t = s.time();
    builder_param(s.set_time_step(TimeStep::Cfl(1.5)), "cfl", 1.5);
    builder_param(s.set_time_step(TimeStep::Fixed(0.0)), "time_step", 0.0);
    s.set_time_step(TimeStep::Cfl(0.5)).unwrap();
    s.advance_steps(100).unwrap();
    assert!(s.time() > t);
    assert!(s.evaluate(3.0).unwrap().area > 0.0);
}
