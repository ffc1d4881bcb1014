//! Issue 4, point 2, and issue 8, section 3: the Newton steady-state solver.
//! Its Jacobian matches finite differences of the operator; the README's
//! call converges with its defaults on the meshes a user would pick; a
//! vessel with zero inflow reaches its steady state; it agrees with the
//! time-marched steady state; a failed solve keeps the best state and
//! reports the residual history; any source discretisation with a Jacobian
//! is accepted, one without is refused with a typed error.

use crate::common;

use bloodflow1d::numerics::source::{Forced, Pointwise, QuadratureData, SourceDiscretization};
use bloodflow1d::numerics::time::SemiDiscretization;
use bloodflow1d::prelude::*;

type Extended = ExtendedModel<f64, PaperStenosis<f64>, SqrtAreaWall<f64>, PowerLawProfile<f64>>;

fn solver(elements: usize, degree: usize, ic: InitialCondition<f64>) -> Solver<f64, Extended> {
    solver_with(elements, degree, ic, Scheme::Plain)
}

fn solver_with(
    elements: usize,
    degree: usize,
    ic: InitialCondition<f64>,
    scheme: Scheme,
) -> Solver<f64, Extended> {
    SolverBuilder::new(ExtendedModel::new(common::cases::stenosis(0.5, 9.0)))
        .scheme(scheme)
        .elements(elements)
        .degree(degree)
        .initial_condition(ic)
        .inlet(BoundaryCondition::poiseuille_peak_velocity(
            common::cases::PEAK_VELOCITY,
        ))
        .outlet(BoundaryCondition::pressure(0.0))
        .build()
        .unwrap()
}

/// The assembled Jacobian against central differences of the operator,
/// for both schemes.
#[test]
fn jacobian_matches_finite_differences() {
    for scheme in Scheme::ALL {
        jacobian_matches_finite_differences_for(scheme);
    }
}

fn jacobian_matches_finite_differences_for(scheme: Scheme) {
    let mut s = solver_with(
        std::env::var("NEL")
            .map(|x| x.parse().unwrap())
            .unwrap_or(40),
        2,
        InitialCondition::UniformFlow(2.0),
        scheme,
    );
    s.advance_steps(
        std::env::var("NST")
            .map(|x| x.parse().unwrap())
            .unwrap_or(200),
    )
    .unwrap();
    let u = s.state_vector().to_vec();
    let n = s.degrees_of_freedom();
    let t = s.time();
    let (worst, scale) = common::jacobian::against_differences(s.system_mut(), t, &u, n);
    eprintln!(
        "{}: Jacobian vs FD: max difference {worst:e}, max entry {scale:e}",
        scheme.name()
    );
    // central differences with a relative step 1e-6 are good to about 1e-5
    assert!(worst <= 1e-4 * scale, "{worst:e} vs scale {scale:e}");
}

/// From a uniform flow the Newton solver reaches the steady state and
/// agrees with the time-marched one (to the tolerance that reached).
#[test]
fn newton_agrees_with_time_marching() {
    let q = std::f64::consts::PI * 0.18f64.powi(2) * 22.5;
    let mut newton = solver(60, 3, InitialCondition::UniformFlow(q));
    // An explicit tolerance well above the round-off floor (about 7e-11 per
    // second here, see readme_call_converges_on_every_mesh).
    let report = SteadySolver::with_tolerance(1e-8)
        .unwrap()
        .solve(&mut newton)
        .unwrap();
    eprintln!(
        "Newton: {} iterations, residual {:.2e}, {:.1} ms; history {:?}",
        report.iterations,
        report.residual,
        report.wall.as_secs_f64() * 1e3,
        report.history
    );
    assert!(report.residual <= 1e-8 && report.iterations < 100);
    let mut march = solver(60, 3, InitialCondition::UniformFlow(q));
    let r = march
        .run_to_steady(SteadyCriterion::default().tolerance(1e-7).max_time(10.0))
        .unwrap();
    eprintln!("march: {} steps, {:.1} s", r.steps, r.wall.as_secs_f64());
    let (mut du, mut dp) = (0.0f64, 0.0f64);
    let p0 = march.evaluate(0.0).unwrap().pressure;
    for i in 0..=600 {
        let z = 0.01 * i as f64;
        let (a, b) = (newton.evaluate(z).unwrap(), march.evaluate(z).unwrap());
        du = du.max((a.velocity - b.velocity).abs() / b.velocity);
        dp = dp.max((a.pressure - b.pressure).abs() / p0);
    }
    eprintln!("Newton vs march: max rel U {du:e}, max p/p(0) {dp:e}");
    // the march stopped at 1e-7 per second: its distance from steady is of
    // order residual / decay rate (a few 1e-9 here)
    assert!(du < 1e-6 && dp < 1e-6, "{du:e} {dp:e}");
}

/// The README's call, `SteadySolver::default().solve(&mut solver)`, with its
/// defaults, on the meshes a new user tried (the README's own is 40 x P3).
#[test]
fn readme_call_converges_on_every_mesh() {
    for (n, k) in [
        (40, 2),
        (40, 3),
        (60, 3),
        (100, 3),
        (100, 5),
        (200, 5),
        (400, 2),
    ] {
        let mut s = solver(n, k, InitialCondition::Rest);
        let r = SteadySolver::default()
            .solve(&mut s)
            .unwrap_or_else(|e| panic!("{n} x P{k}: {e}"));
        eprintln!(
            "{n} x P{k}: {} iterations, residual {:.2e}, floor {:.2e}, target {:.2e}, {:.1} ms",
            r.iterations,
            r.residual,
            r.floor,
            r.target,
            r.wall.as_secs_f64() * 1e3
        );
        assert!(r.residual <= r.target && r.iterations < 30);
        // the target is the tolerance or a small multiple of the floor
        assert!(r.target <= (1e-10f64).max(10.0 * r.floor) * (1.0 + 1e-12));
        // and the state is the steady one: the inlet flow is through
        let q = std::f64::consts::PI * 0.18f64.powi(2) * 22.5;
        for z in [0.0, 2.45, 6.0] {
            let x = s.evaluate(z).unwrap();
            assert!(
                (x.flow - q).abs() <= 1e-3 * q,
                "{n} x P{k}: Q({z}) = {}",
                x.flow
            );
        }
    }
}

/// With zero inflow and a pressure outlet the steady state is (close to)
/// rest: the solve converges, and on a fine mesh the state is rest to the
/// discretisation error (a plain DG scheme is not well balanced).
#[test]
fn zero_inflow_reaches_its_steady_state() {
    for (n, k, q_bound, p_bound) in [(40, 2, 1.0, 2e4), (100, 5, 1e-3, 2.0)] {
        let mut s = common::solvers::flow_builder(
            ExtendedModel::new(common::cases::stenosis(0.5, 9.0)),
            n,
            k,
            0.0,
        )
        .initial_condition(InitialCondition::UniformFlow(2.0))
        .build()
        .unwrap();
        let r = SteadySolver::default().solve(&mut s).unwrap();
        let samples = s.sample(601).unwrap();
        let q = samples.iter().map(|x| x.flow.abs()).fold(0.0, f64::max);
        let p = samples.iter().map(|x| x.pressure.abs()).fold(0.0, f64::max);
        eprintln!(
            "zero inflow, {n} x P{k}: {} iterations, residual {:.2e}; max |Q| {q:.2e}, max |p| {p:.2e}",
            r.iterations, r.residual
        );
        assert!(r.residual <= r.target);
        assert!(q < q_bound && p < p_bound, "{q:e} {p:e}");
    }
}

#[test]
fn newton_reports_non_convergence_and_keeps_the_best_state() {
    let mut s = solver(40, 2, InitialCondition::Rest);
    let initial = s.state_vector().to_vec();
    let e = SteadySolver::default()
        .max_iterations(2)
        .solve(&mut s)
        .unwrap_err();
    let Error::SteadyNewtonNotConverged {
        iterations,
        residual,
        history,
        target,
        floor,
        ..
    } = &e
    else {
        panic!("{e}")
    };
    eprintln!("{e}");
    assert_eq!((*iterations, history.len()), (2, 3));
    let best = history.iter().copied().fold(f64::INFINITY, f64::min);
    assert_eq!(*residual, best);
    assert!(best < history[0] && *target > *floor && *residual > *target);
    // the solver holds the best state, not the initial one
    assert_ne!(s.state_vector(), &initial[..]);
    let mut r = vec![0.0; s.state_vector().len()];
    let u = s.state_vector().to_vec();
    let speed = s.system_mut().rhs(0.0, &u, &mut r).unwrap();
    let n = s.degrees_of_freedom();
    let kept = bloodflow1d::numerics::newton::steady_residual(&u[..n], speed, &r[..n]);
    assert!((kept - best).abs() <= 1e-12 * best, "{kept} vs {best}");
    assert!(SteadySolver::with_tolerance(-1.0).is_err());
    let bad = SteadySolver::default().round_off_factor(0.5);
    assert!(
        matches!(bad.solve(&mut s), Err(Error::Parameter(p)) if p.parameter == "round_off_factor")
    );
}

/// A source discretisation without a Jacobian, and a forced one whose
/// Jacobian is the inner one's.
struct NoJacobian;

impl<L: BalanceLaw<f64>> SourceDiscretization<f64, L> for NoJacobian {
    fn sources(&self, law: &L, d: &QuadratureData<'_, f64, L::Point>, out: &mut [State<f64>]) {
        Pointwise.sources(law, d, out)
    }
}

#[test]
fn newton_takes_any_source_discretisation_with_a_jacobian() {
    let build = |init| solver(20, 2, init);
    let mut plain = build(InitialCondition::UniformFlow(2.0));
    SteadySolver::default().solve(&mut plain).unwrap();
    // a zero forcing: the same discrete problem through `Forced`
    let forced = |law: Extended| {
        common::solvers::paper_builder(law, 20, 2)
            .source_discretization(Forced::new(Pointwise, |_z: f64, _t: f64| {
                State::new(0.0, 0.0)
            }))
            .initial_condition(InitialCondition::UniformFlow(2.0))
            .build()
            .unwrap()
    };
    let mut s = forced(plain.model().clone());
    SteadySolver::default().solve(&mut s).unwrap();
    assert_eq!(s.coefficients(), plain.coefficients());

    let mut none = common::solvers::paper_builder(plain.model().clone(), 20, 2)
        .source_discretization(NoJacobian)
        .build()
        .unwrap();
    let err = SteadySolver::default().solve(&mut none).unwrap_err();
    assert!(err.to_string().contains("no Jacobian"), "{err}");
}
