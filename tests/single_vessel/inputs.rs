//! Inputs checked before any work, and runs that cannot end stopped (issue
//! 25's reproducers): meshes beyond the limits, ends given twice, initial
//! states the mesh cannot represent, parameters that overflow the wall,
//! Windkessels too stiff for their vessel, steps that collapse, tables
//! whose spline overflows.

use bloodflow1d::prelude::*;

use crate::common::{self, cases};

type Tube = Vessel<f64, LinearTaper<f64>, SqrtAreaWall<f64>, PowerLawProfile<f64>>;

fn tube(radius_out: f64) -> Tube {
    Vessel::new(
        LinearTaper::new(10.0, 0.5, radius_out).unwrap(),
        SqrtAreaWall::new(2.0e6, 0.0).unwrap(),
        PowerLawProfile::poiseuille(),
        Fluid::new(1.06, 0.035).unwrap(),
    )
    .unwrap()
}

type TubeModel = ClassicalModel<f64, LinearTaper<f64>, SqrtAreaWall<f64>, PowerLawProfile<f64>>;

fn builder() -> SolverBuilder<f64, TubeModel> {
    SolverBuilder::new(ClassicalModel::new(tube(0.5)))
        .elements(10)
        .inlet(BoundaryCondition::flow(1.0))
        .outlet(BoundaryCondition::pressure(0.0))
}

#[test]
fn a_mesh_beyond_the_limits_is_refused_before_allocating() {
    // 99,999,999,999 elements once aborted the process (young_tsai
    // --elements 99999999999)
    let started = std::time::Instant::now();
    let e = builder().elements(99_999_999_999).build().err().unwrap();
    assert!(
        started.elapsed().as_secs_f64() < 10.0,
        "not refused before allocating"
    );
    let Error::TooManyElements {
        length,
        element_length,
        elements,
        limit,
    } = e
    else {
        panic!("{e}")
    };
    assert_eq!(
        (length, elements, limit),
        (10.0, 99_999_999_999.0, 1_000_000)
    );
    assert!((element_length * elements / 10.0 - 1.0).abs() < 1e-15);
    // limits of the user's choosing: per vessel, then in all
    let limited = |elements, unknowns| builder().limits(Limits::new(elements, unknowns));
    assert!(limited(10, 60).degree(2).build().is_ok());
    assert!(matches!(
        limited(9, 60).build(),
        Err(Error::TooManyElements { elements, limit: 9, .. }) if elements == 10.0
    ));
    assert!(matches!(
        limited(10, 59).build(),
        Err(Error::TooManyUnknowns { unknowns, limit: 59 }) if unknowns == 60.0
    ));
    // explicit nodes count too
    let nodes: Vec<f64> = (0..=10).map(|i| i as f64).collect();
    assert!(matches!(
        limited(9, 60).nodes(nodes).build(),
        Err(Error::TooManyElements { .. })
    ));
}

#[test]
fn an_end_given_twice_is_an_error_not_the_last_one() {
    let e = builder()
        .inlet(BoundaryCondition::flow(2.0))
        .build()
        .err()
        .unwrap();
    assert!(
        e.to_string().contains("inlet condition was given twice"),
        "{e}"
    );
    let e = builder()
        .outlet(BoundaryCondition::pressure(1.0))
        .build()
        .err()
        .unwrap();
    assert!(
        e.to_string().contains("outlet condition was given twice"),
        "{e}"
    );
}

/// A 67 % stenosis on 12 P1 elements projects its state at rest to A < 0
/// near the throat: once `build` succeeded and the first step stopped with
/// `NonPhysicalState` at t = 0.
#[test]
fn a_stenosis_the_mesh_cannot_represent_is_refused_at_build() {
    let v = cases::stenosis(0.669808142323366, 9.0);
    for scheme in [Scheme::Plain, Scheme::WellBalanced] {
        let e = common::solvers::rest_builder(ClassicalModel::new(v.clone()), 12, 1, 0.0)
            .scheme(scheme)
            .build()
            .err()
            .expect("refused");
        let Error::UnresolvedInitialState {
            z,
            area,
            element,
            elements,
            degree,
            ..
        } = e
        else {
            panic!("{e}")
        };
        assert!(area <= 0.0 && (z - 3.0).abs() < 1.0, "z {z} A {area}");
        assert_eq!((elements, degree), (12, 1));
        assert!(element < 12);
        assert!(e.to_string().contains("refine the mesh"), "{e}");
    }
    // resolved, it builds
    assert!(
        common::solvers::rest_builder(ClassicalModel::new(v), 48, 1, 0.0)
            .build()
            .is_ok()
    );
}

/// A steep taper on one P1 element projects to A < 0 at z = L, and the
/// Windkessel there once started from a NaN capacitor pressure.
#[test]
fn a_taper_the_mesh_cannot_represent_is_refused_at_build() {
    let windkessel = ThreeElementWindkessel::new(100.0, 2000.0, 2.0e-4, 0.0).unwrap();
    let e = SolverBuilder::new(ClassicalModel::new(tube(0.02)))
        .elements(1)
        .degree(1)
        .inlet(BoundaryCondition::flow(1.0))
        .outlet(windkessel.clone())
        .build()
        .err()
        .expect("refused");
    let Error::UnresolvedInitialState { z, area, .. } = e else {
        panic!("{e}")
    };
    assert!(area <= 0.0 && z > 9.0, "z {z} A {area}");
    let mut s = SolverBuilder::new(ClassicalModel::new(tube(0.02)))
        .elements(20)
        .degree(1)
        .inlet(BoundaryCondition::flow(1.0))
        .outlet(windkessel)
        .build()
        .unwrap();
    assert!(
        s.vessel(0)
            .unwrap()
            .auxiliary(Side::Right, "capacitor_pressure")
            .unwrap()
            .is_finite()
    );
    s.advance_steps(5).unwrap();
}

#[test]
fn a_wall_stiffness_that_overflows_is_refused_at_build() {
    // h E / ((1 - σ²) √π R0²) with E = 1e308, h = 1, R0 = 0.5 is +inf
    // (3e308): once evaluate() returned p = -inf after a successful build
    let wall = SqrtAreaWall::thin_shell_local(1.0, 1e308, 0.5, 0.0).unwrap();
    let v = Vessel::new(
        Uniform::new(10.0, 0.5).unwrap(),
        wall,
        PowerLawProfile::poiseuille(),
        Fluid::new(1.06, 0.035).unwrap(),
    )
    .unwrap();
    let e = SolverBuilder::new(ClassicalModel::new(v))
        .elements(10)
        .inlet(BoundaryCondition::flow(1.0))
        .outlet(BoundaryCondition::pressure(0.0))
        .build()
        .err()
        .expect("refused");
    assert!(matches!(e, Error::InvalidDerivedQuantity { .. }), "{e}");
    assert!(e.to_string().contains("check E, h0, rho"), "{e}");
}

/// A compliance of 1e-30 once collapsed the step to 3.9e-22 s without a
/// word (206k steps to reach t = 1e-16).
#[test]
fn a_windkessel_too_stiff_for_its_vessel_is_refused_at_build() {
    let with_outlet = |c| {
        SolverBuilder::new(ClassicalModel::new(tube(0.5)))
            .elements(10)
            .inlet(BoundaryCondition::flow(1.0))
            .outlet(ThreeElementWindkessel::new(100.0, 2000.0, c, 0.0).unwrap())
            .build()
    };
    let e = with_outlet(1e-30).err().expect("refused");
    let Error::StiffEnd {
        side,
        relaxation_time,
        capped_step,
        wave_step,
    } = e
    else {
        panic!("{e}")
    };
    assert_eq!(side, "outlet");
    assert!(relaxation_time < 1e-25 && capped_step == 2.0 * relaxation_time);
    assert!(capped_step < 1e-6 * wave_step);
    // the compliance of the docs' examples builds
    assert!(with_outlet(2.0e-4).is_ok());
}

/// The fields of a `TimeStepCollapsed` error: (t, dt, floor, cause).
fn collapsed(e: Error) -> (f64, f64, f64, String) {
    match e {
        Error::TimeStepCollapsed {
            t,
            dt,
            floor,
            cause,
        } => (t, dt, floor, cause),
        e => panic!("expected TimeStepCollapsed, got {e}"),
    }
}

/// An end that relaxes fast enough to pass the build but sets a step
/// below an absolute floor: the run stops at its first step, naming the
/// cause, and goes on once the floor is lifted.
#[test]
fn a_step_below_the_floor_stops_the_run_with_its_cause() {
    let mut s = SolverBuilder::new(ClassicalModel::new(tube(0.5)))
        .elements(10)
        .inlet(BoundaryCondition::flow(1.0))
        .outlet(ThreeElementWindkessel::new(100.0, 2000.0, 1e-9, 0.0).unwrap())
        .build()
        .unwrap();
    // the outlet allows steps of about 1e-7 s
    s.set_step_floor(StepFloor::Absolute(1e-4)).unwrap();
    let e = s.advance_to(1.0).expect_err("stopped");
    let (t, dt, floor, cause) = collapsed(e);
    assert_eq!(floor, 1e-4);
    assert!(dt < floor && t == dt, "t {t} dt {dt}");
    assert!(cause.contains("relaxes this fast"), "{cause}");
    assert_eq!(s.steps(), 1);
    s.set_step_floor(StepFloor::Off).unwrap();
    s.advance_to(s.time() + 1e-5).unwrap();
    assert!(s.step_floor() == StepFloor::Off);
    assert!(s.set_step_floor(StepFloor::RelativeToRun(0.0)).is_err());
    assert!(s.set_step_floor(StepFloor::Absolute(f64::NAN)).is_err());
    // the default floor lets a long run of a healthy vessel go on: a
    // generous max_time does not make its steps too short
    let mut healthy = builder().build().unwrap();
    let report = healthy
        .run_to_steady(SteadyCriterion::default().max_time(1e6).tolerance(1e-3))
        .unwrap();
    assert!(report.steps > 1);
}

/// The waves as the cause: a vessel whose wave speed makes the step
/// shorter than an absolute floor.
#[test]
fn a_step_the_waves_collapse_names_where_they_are_fastest() {
    let mut s = builder().build().unwrap();
    s.set_step_floor(StepFloor::Absolute(1.0)).unwrap();
    let e = s.step().expect_err("stopped");
    let Error::TimeStepCollapsed { ref cause, .. } = e else {
        panic!("{e}")
    };
    assert!(
        cause.contains("waves are fastest at z = ") && cause.contains("vessel `vessel`"),
        "{cause}"
    );
}

#[test]
fn tables_whose_spline_overflows_or_whose_period_is_absurd_are_refused() {
    // `0 0 / 0.5 1e308 / 1 0`: once read, and mean() was NaN
    let e = PeriodicSpline::new(&[0.0, 0.5, 1.0], &[0.0, 1e308, 0.0]).unwrap_err();
    assert!(e.to_string().contains("rescale the table"), "{e}");
    for period in [1e300, 2e-200] {
        let e = PeriodicSpline::new(&[0.0, 0.5 * period, period], &[0.0, 1.0, 0.0]).unwrap_err();
        assert_eq!(e.parameter, "period", "{e}");
        let e = PeriodicSpline::with_period(&[0.0, 0.5 * period], &[0.0, 1.0], period).unwrap_err();
        assert_eq!(e.parameter, "period", "{e}");
    }
    let e = PeriodicSpline::new(&[0.0, 1e-12, 1.0], &[0.0, 1.0, 0.0]).unwrap_err();
    assert_eq!(e.parameter, "t", "{e}");
    // a pulse next to a long rest: the spline overshoots by more than half
    // the range, and `read` says to read it piecewise linear
    let dir =
        std::env::temp_dir().join(format!("bloodflow1d-inputs-tables-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("pulse.dat");
    std::fs::write(&path, "0 0\n0.05 1\n0.1 0\n0.15 0\n1 0\n").unwrap();
    let e = PeriodicSpline::<f64>::read(&path).unwrap_err();
    assert!(e.to_string().contains("read_piecewise_linear"), "{e}");
    let linear = PeriodicSpline::<f64>::read_piecewise_linear(&path).unwrap();
    assert!((linear.mean() - 0.05).abs() < 1e-15);
    assert_eq!(linear.overshoot(), 0.0);
}

/// The paper's 90 % stenosis marched on 200 P1 elements: the throat closes
/// and the step shrinks without bound (once 544k steps reached t = 0.071 s
/// at dt = 3.4e-18 s, still going after 900 s). With `max_time` 3 s the
/// floor is the smaller of 3e-10 s and a millionth of the first step: the
/// run stops near t = 0.07 s, at the throat.
#[test]
fn a_closing_throat_stops_the_march_instead_of_crawling_on() {
    let v = cases::stenosis(0.9, 9.0);
    let mut s = common::solvers::paper_solver(ExtendedModel::new(v), 200, 1);
    let e = s
        .run_to_steady(SteadyCriterion::default().max_time(3.0))
        .expect_err("stopped");
    let (t, dt, floor, cause) = collapsed(e);
    assert!(
        floor <= 3e-10 && dt < floor && t < 0.1,
        "t {t} dt {dt} floor {floor}"
    );
    let z: f64 = cause
        .strip_prefix("the waves are fastest at z = ")
        .and_then(|c| c.split(' ').next())
        .and_then(|z| z.parse().ok())
        .unwrap_or_else(|| panic!("{cause}"));
    assert!((2.0..4.0).contains(&z), "{cause}");
}

/// Newton on the paper's 50 % case at N = 10, P1 once returned `Ok` at
/// residual 1.4e2 (against a target of 2.6e2 from its round-off floor)
/// with p(0) = 142,766 dyn/cm² (converged: 8,683): its floor is 2e13
/// rounding units per wave step, which no trustworthy state has. Resolved
/// meshes stay accepted, with the verdict saying by which criterion.
#[test]
fn newton_refuses_a_state_swamped_by_rounding() {
    use bloodflow1d::numerics::newton::{UNTRUSTED_FLOOR, Verdict};
    for (elements, degree) in [(10, 1), (20, 1), (10, 2)] {
        let mut s = common::solvers::paper_solver(
            ExtendedModel::new(cases::stenosis(0.5, 9.0)),
            elements,
            degree,
        );
        let e = SteadySolver::default()
            .solve(&mut s)
            .expect_err("untrusted");
        let Error::SteadyStateUntrusted { rounding_units, .. } = e else {
            panic!("N = {elements}, P{degree}: {e}")
        };
        assert!(rounding_units > 1e9 * UNTRUSTED_FLOOR, "{rounding_units:e}");
        assert!(e.to_string().contains("refine the mesh"), "{e}");
    }
    let mut s =
        common::solvers::paper_solver(ExtendedModel::new(cases::stenosis(0.5, 9.0)), 100, 2);
    let report = SteadySolver::default().solve(&mut s).unwrap();
    match report.verdict {
        Verdict::Converged => assert!(report.residual <= report.tolerance),
        Verdict::RoundOffFloor { floor, residual } => {
            assert!(residual > report.tolerance && residual <= 10.0 * floor)
        }
        other => panic!("{other:?}"),
    }
    // the independent ODE integration's p(0) (docs/validation.md §2)
    let p0 = s.evaluate(0.0).unwrap().pressure;
    assert!((p0 / 8682.757405 - 1.0).abs() < 1e-3, "p(0) = {p0}");
}
