//! Run-time choices give the same numbers as the static ones: the model
//! chosen from a string (`ModelKind`, `AnyModel`), geometry and closure as
//! `Arc<dyn …>`, and a geometry that gives only R0 (derivatives by
//! differences). The consistency checks accept the shipped physics and name
//! a wrong implementation.

use crate::common;

use std::sync::Arc;

use bloodflow1d::physics::check::{check_geometry, check_wall_law};
use bloodflow1d::physics::wall::GeometryPoint;
use bloodflow1d::prelude::*;

fn vessel() -> common::cases::PaperVessel {
    common::cases::stenosis(0.5, 9.0)
}

fn run<M: Model<f64> + 'static>(model: M) -> Vec<f64> {
    let mut s = common::solvers::paper_solver(model, 30, 2);
    s.advance_steps(200).unwrap();
    s.coefficients().to_vec()
}

#[test]
fn models_chosen_at_run_time_match_the_static_ones_bitwise() {
    assert_eq!(
        run("classical".parse::<ModelKind>().unwrap().build(vessel())),
        run(ClassicalModel::new(vessel()))
    );
    assert_eq!(
        run("extended".parse::<ModelKind>().unwrap().build(vessel())),
        run(ExtendedModel::new(vessel()))
    );
    assert_eq!(
        run(ModelKind::ExtendedConsistent.build(vessel())),
        run(ExtendedModel::new(vessel()).with_wall_traction(WallTraction::Consistent))
    );
    let custom: AnyModel<f64, PaperStenosis<f64>, SqrtAreaWall<f64>, PowerLawProfile<f64>> =
        AnyModel::Custom(Arc::new(ClassicalModel::new(vessel())));
    assert_eq!(run(custom), run(ClassicalModel::new(vessel())));
    for (kind, name) in ModelKind::ALL.into_iter().zip(ModelKind::NAMES) {
        assert_eq!(kind.build(vessel()).name(), name);
    }
    let err = "extnded".parse::<ModelKind>().unwrap_err().to_string();
    assert!(
        err.contains("extnded") && err.contains("extended-consistent"),
        "{err}"
    );
}

#[test]
fn geometry_and_closure_as_trait_objects_match_bitwise() {
    let geometry: Arc<dyn Geometry<f64> + Send + Sync> =
        Arc::new(PaperStenosis::new(6.0, 0.18, 0.5).unwrap());
    let closure: Arc<dyn Closure<f64> + Send + Sync> =
        Arc::new(PowerLawProfile::from_gamma(9.0).unwrap());
    let dynamic = Vessel::new(
        geometry,
        SqrtAreaWall::thin_shell(0.06, 5.02e6, 0.5, 0.18, 0.0).unwrap(),
        closure,
        Fluid::new(1.055, 0.04).unwrap(),
    )
    .unwrap();
    assert_eq!(
        run(ExtendedModel::new(dynamic)),
        run(ExtendedModel::new(vessel()))
    );
}

/// The paper's stenosis with R0 only: its derivatives come from differences.
struct RadiusOnly(PaperStenosis<f64>);

impl Geometry<f64> for RadiusOnly {
    fn length(&self) -> f64 {
        self.0.length()
    }
    fn radius(&self, z: f64) -> f64 {
        self.0.radius(z)
    }
}

#[test]
fn a_geometry_without_derivatives_gets_accurate_differences() {
    let exact = PaperStenosis::new(6.0, 0.18, 0.5).unwrap();
    let g = RadiusOnly(exact);
    let (mut worst1, mut worst2) = (0.0f64, 0.0f64);
    for i in 0..=600 {
        let z = 6.0 * i as f64 / 600.0;
        worst1 = worst1.max((g.radius_derivative(z) - exact.radius_derivative(z)).abs());
        worst2 =
            worst2.max((g.radius_second_derivative(z) - exact.radius_second_derivative(z)).abs());
    }
    let scale1 = (0..=600)
        .map(|i| exact.radius_derivative(0.01 * i as f64).abs())
        .fold(0.0, f64::max);
    let scale2 = (0..=600)
        .map(|i| exact.radius_second_derivative(0.01 * i as f64).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "R0' error {:.2e} of {scale1:.3}, R0'' error {:.2e} of {scale2:.3}",
        worst1, worst2
    );
    assert!(worst1 < 1e-8 * scale1 && worst2 < 1e-6 * scale2);
    check_geometry(&g, 301).unwrap();

    // the steady state barely notices
    let with = |geometry| {
        let v = Vessel::new(
            geometry,
            SqrtAreaWall::thin_shell(0.06, 5.02e6, 0.5, 0.18, 0.0).unwrap(),
            PowerLawProfile::from_gamma(9.0).unwrap(),
            Fluid::new(1.055, 0.04).unwrap(),
        )
        .unwrap();
        let mut s = common::solvers::paper_solver(ExtendedModel::new(v), 60, 3);
        SteadySolver::default().solve(&mut s).unwrap();
        s.evaluate(0.0).unwrap().pressure
    };
    let exact_p0 = with(Box::new(exact) as Box<dyn Geometry<f64> + Send + Sync>);
    let fd_p0 = with(Box::new(RadiusOnly(exact)) as Box<dyn Geometry<f64> + Send + Sync>);
    eprintln!("p(0): analytic derivatives {exact_p0:.10}, differences {fd_p0:.10}");
    assert!((fd_p0 / exact_p0 - 1.0).abs() < 1e-7);
}

#[test]
fn shipped_geometries_and_wall_laws_pass_their_checks() {
    let z: Vec<f64> = (0..=20).map(|i| 0.3 * i as f64).collect();
    let r: Vec<f64> = z.iter().map(|z| 0.2 + 0.02 * (z * 1.3).sin()).collect();
    let geometries: Vec<Box<dyn Geometry<f64>>> = vec![
        Box::new(Uniform::new(6.0, 0.18).unwrap()),
        Box::new(LinearTaper::new(6.0, 0.2, 0.15).unwrap()),
        Box::new(PaperStenosis::new(6.0, 0.18, 0.5).unwrap()),
        Box::new(Tabulated::new(&z, &r).unwrap()),
    ];
    for g in &geometries {
        check_geometry(g.as_ref(), 301).unwrap();
        check_wall_law(
            &SqrtAreaWall::thin_shell(0.06, 5.02e6, 0.5, 0.18, 0.0).unwrap(),
            g.as_ref(),
            61,
        )
        .unwrap();
        check_wall_law(
            &SqrtAreaWall::thin_shell_local(0.06, 5.02e6, 0.5, 1.0e3).unwrap(),
            g.as_ref(),
            61,
        )
        .unwrap();
    }
}

/// A wall law whose geometric source is wrong (it forgets the stiffness
/// gradient's part): the check names it.
struct ForgetfulWall(SqrtAreaWall<f64>);

impl WallLaw<f64> for ForgetfulWall {
    type Point = <SqrtAreaWall<f64> as WallLaw<f64>>::Point;
    fn point(&self, g: &GeometryPoint<f64>) -> Self::Point {
        self.0.point(g)
    }
    fn pressure(&self, a: f64, p: &Self::Point) -> f64 {
        self.0.pressure(a, p)
    }
    fn pressure_derivative(&self, a: f64, p: &Self::Point) -> f64 {
        self.0.pressure_derivative(a, p)
    }
    fn area(&self, pressure: f64, p: &Self::Point) -> Option<f64> {
        self.0.area(pressure, p)
    }
    fn reference_area(&self, p: &Self::Point) -> f64 {
        self.0.reference_area(p)
    }
    fn flux_potential(&self, a: f64, p: &Self::Point) -> f64 {
        self.0.flux_potential(a, p)
    }
    fn geometric_source(&self, a: f64, p: &Self::Point) -> f64 {
        0.5 * self.0.geometric_source(a, p)
    }
}

#[test]
fn a_wrong_geometric_source_is_named() {
    let wall = ForgetfulWall(SqrtAreaWall::thin_shell_local(0.06, 5.02e6, 0.5, 0.0).unwrap());
    let err = check_wall_law(&wall, &PaperStenosis::new(6.0, 0.18, 0.5).unwrap(), 61).unwrap_err();
    match err {
        Error::InconsistentImplementation { what, z, .. } => {
            assert_eq!(what, "WallLaw::geometric_source");
            assert!(z > 0.0 && z < 6.0, "found at z = {z}, where R0' != 0");
        }
        other => panic!("expected an inconsistency, got {other}"),
    }
}

type Extended = ExtendedModel<f64, PaperStenosis<f64>, SqrtAreaWall<f64>, PowerLawProfile<f64>>;

/// 200 steps, then the Newton steady state, with the given flux.
fn solved<F: NumericalFlux<f64, Extended>>(flux: F) -> (Vec<f64>, usize) {
    let mut s = common::solvers::paper_builder(ExtendedModel::new(vessel()), 30, 2)
        .numerical_flux(flux)
        .build()
        .unwrap();
    s.advance_steps(200).unwrap();
    let newton = SteadySolver::default().solve(&mut s).unwrap();
    (s.coefficients().to_vec(), newton.iterations)
}

#[test]
fn a_numerical_flux_chosen_at_run_time_matches_bitwise() {
    type Boxed = Box<dyn NumericalFlux<f64, Extended>>;
    assert_eq!(solved(Box::new(Hll) as Boxed), solved(Hll));
    assert_eq!(
        solved(Box::new(LocalLaxFriedrichs) as Boxed),
        solved(LocalLaxFriedrichs)
    );
}
