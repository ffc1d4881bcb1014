//! Issue 13, part 1: parameter sweeps in Rust. Results come back in input
//! order and equal case-by-case solves; a failing case is reported in its
//! place without stopping the others; reusing the sparsity analysis does
//! not change a result; a Newton workspace analyses a new pattern only
//! when the mesh changes.

use crate::common;

use bloodflow1d::numerics::newton::NewtonWorkspace;
use bloodflow1d::prelude::*;
use bloodflow1d::solver::sweep::Sweep;
use common::cases;

type Paper = ClassicalModel<f64, PaperStenosis<f64>, SqrtAreaWall<f64>, PowerLawProfile<f64>>;

const Q: f64 = 2.29;

fn solver(severity: f64, elements: usize) -> Result<Solver<f64, Paper>, Error> {
    let vessel = Vessel::new(
        PaperStenosis::new(cases::LENGTH, cases::RMAX, severity)?,
        SqrtAreaWall::thin_shell(cases::H, cases::E, cases::SIGMA, cases::RMAX, 0.0)?,
        PowerLawProfile::from_gamma(9.0)?,
        Fluid::new(cases::RHO, cases::NU)?,
    )?;
    common::solvers::flow_builder(ClassicalModel::new(vessel), elements, 1, Q)
        .initial_condition(InitialCondition::UniformFlow(Q))
        .build()
}

/// p(0) of every case by a sweep with the given settings.
fn inlet_pressures(severities: &[f64], sweep: Sweep) -> Vec<Result<f64, Error>> {
    sweep
        .steady(
            severities,
            |&s| solver(s, 100),
            |_, solver, _| Ok(solver.evaluate(0.0)?.pressure),
        )
        .unwrap()
}

/// Two threads, chunks of three, warm starts and a kept pattern: every
/// case's p(0) equals that of its own cold solve (both stop at the default
/// residual of 1e-10 per second) to 1e-9, in input order.
#[test]
fn a_sweep_equals_case_by_case_solves_in_input_order() {
    let severities: Vec<f64> = (0..12).map(|i| 0.2 + 0.04 * i as f64).collect();
    let swept = inlet_pressures(&severities, Sweep::new().threads(2).chunk(3));
    for (&s, r) in severities.iter().zip(&swept) {
        let mut alone = solver(s, 100).unwrap();
        SteadySolver::default().solve(&mut alone).unwrap();
        let expected = alone.evaluate(0.0).unwrap().pressure;
        let got = *r.as_ref().unwrap();
        eprintln!("severity {s:.2}: sweep {got:.9}, alone {expected:.9}");
        assert!(
            (got - expected).abs() <= 1e-9 * expected,
            "{s}: {got} vs {expected}"
        );
    }
}

/// The kept pattern changes no arithmetic: without warm starts the results
/// with and without reuse are the same to the last bit.
#[test]
fn reusing_the_pattern_changes_no_result() {
    let severities = [0.25, 0.35, 0.45, 0.55];
    let settings = |reuse| {
        Sweep::new()
            .threads(1)
            .warm_start(false)
            .reuse_pattern(reuse)
    };
    let a = inlet_pressures(&severities, settings(true));
    let b = inlet_pressures(&severities, settings(false));
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.as_ref().unwrap(), y.as_ref().unwrap());
    }
}

/// An invalid case (severity 1: a closed lumen) and one whose Newton solve
/// cannot converge (2 iterations allowed) come back as errors in their
/// places; the cases after them, warm-started or not, are solved.
#[test]
fn failures_are_reported_in_place() {
    let severities = [0.3, 1.0, 0.4, 0.5];
    let results = inlet_pressures(&severities, Sweep::new().threads(2).chunk(4));
    assert!(results[0].is_ok() && results[2].is_ok() && results[3].is_ok());
    match &results[1] {
        Err(Error::Parameter(p)) => assert_eq!(p.parameter, "severity"),
        other => panic!("expected the severity to be refused, got {other:?}"),
    }
    let strict = SteadySolver::default().max_iterations(2);
    let results = inlet_pressures(&[0.3, 0.5], Sweep::new().threads(1).newton(strict));
    for r in &results {
        assert!(
            matches!(r, Err(Error::SteadyNewtonNotConverged { .. })),
            "{r:?}"
        );
    }
}

/// `Sweep::run` takes any per-case work (here a short time march) and
/// keeps the input order; bad settings are refused by name.
#[test]
fn any_work_runs_in_input_order() {
    let steps: Vec<usize> = (1..=9).collect();
    let times = Sweep::new()
        .threads(2)
        .chunk(2)
        .run(&steps, |&n| {
            let mut s = solver(0.5, 20)?;
            s.advance_steps(n)?;
            Ok((n, s.time()))
        })
        .unwrap();
    let times: Vec<(usize, f64)> = times.into_iter().map(Result::unwrap).collect();
    assert!(times.iter().zip(&steps).all(|(t, &n)| t.0 == n));
    assert!(times.windows(2).all(|w| w[1].1 > w[0].1));
    let e = Sweep::new().threads(0).run(&steps, |_| Ok(())).unwrap_err();
    assert!(matches!(e, Error::Parameter(ref p) if p.parameter == "threads"));
    let e = Sweep::new().chunk(0).run(&steps, |_| Ok(())).unwrap_err();
    assert!(matches!(e, Error::Parameter(ref p) if p.parameter == "chunk"));
}

/// A workspace keeps its analysis while the mesh stays and makes a new one
/// when it changes.
#[test]
fn a_workspace_analyses_each_new_pattern_once() {
    let mut workspace = NewtonWorkspace::new();
    for (severity, elements) in [(0.3, 40), (0.4, 40), (0.5, 60), (0.6, 60)] {
        let mut s = solver(severity, elements).unwrap();
        SteadySolver::default()
            .solve_with(&mut s, &mut workspace)
            .unwrap();
    }
    assert_eq!(workspace.analyses(), 2);
}
