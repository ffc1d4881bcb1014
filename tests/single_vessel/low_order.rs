//! Issue 8, section 5: what the plain (not well-balanced) scheme delivers at
//! the paper's own resolution. Flowing case: pointwise errors of the steady
//! state for k = 1..5 on N = 100 against a finer Newton reference (N = 200,
//! P5). At rest: the spurious velocity and pressure that a stenosis at rest
//! keeps at k = 1, 2. The numbers are recorded in docs/validation.md; the
//! bands below are those measurements with a margin, so that a change of
//! the scheme that moves them shows up here.

use crate::common;

use bloodflow1d::prelude::*;
use common::cases::stenosis;

fn steady(elements: usize, degree: usize) -> Vec<Sample<f64>> {
    let mut s =
        common::solvers::paper_solver(ExtendedModel::new(stenosis(0.5, 9.0)), elements, degree);
    SteadySolver::default().solve(&mut s).unwrap();
    s.sample(601).unwrap()
}

#[test]
fn pointwise_errors_of_low_degrees_at_the_papers_resolution() {
    let reference = steady(200, 5);
    let drop = reference[0].pressure - reference[600].pressure;
    let mut errors = Vec::new();
    for k in 1..=5 {
        let s = steady(100, k);
        let (mut ep, mut eu) = (0.0f64, 0.0f64);
        for (a, b) in s.iter().zip(&reference) {
            ep = ep.max((a.pressure - b.pressure).abs() / drop);
            eu = eu.max((a.velocity - b.velocity).abs() / b.velocity);
        }
        let e0 = (s[0].pressure - reference[0].pressure).abs() / reference[0].pressure;
        eprintln!(
            "N = 100, P{k}: max |p - p_ref|/(p(0) - p(L)) {ep:.3e}, max rel. U {eu:.3e}, \
             rel. p(0) {e0:.2e}"
        );
        errors.push((ep, eu, e0));
    }
    for w in errors.windows(2) {
        assert!(w[1].0 < w[0].0 && w[1].1 < w[0].1, "{errors:?}");
    }
    let (p1, u1, p0_1) = errors[0];
    assert!(p1 > 1.4 && p1 < 2.3, "P1 pressure error {p1}");
    assert!(u1 > 0.25 && u1 < 0.45, "P1 velocity error {u1}");
    assert!(p0_1 < 2e-3, "P1 inlet pressure {p0_1}");
    assert!(
        errors[1].0 > 0.1 && errors[1].0 < 0.17,
        "P2 {:?}",
        errors[1]
    );
    assert!(
        errors[4].0 < 1e-3 && errors[4].1 < 1e-3,
        "P5 {:?}",
        errors[4]
    );
}

/// The 50 % stenosis at rest (no inflow, p = 0 at the outlet), marched
/// from rest to t = 0.5 s: the exact solution stays at rest; the plain
/// scheme does not.
#[test]
fn spurious_flow_at_rest_over_the_stenosis() {
    for (k, u_band, p_band) in [
        (1, (9.0, 15.0), (1.1e4, 1.9e4)),
        (2, (1.1, 1.9), (8e2, 1.3e3)),
    ] {
        let mut s =
            common::solvers::flow_builder(ExtendedModel::new(stenosis(0.5, 9.0)), 100, k, 0.0)
                .build()
                .unwrap();
        s.advance_to(0.5).unwrap();
        let samples = s.sample(601).unwrap();
        let u = samples.iter().map(|x| x.velocity.abs()).fold(0.0, f64::max);
        let p = samples.iter().map(|x| x.pressure.abs()).fold(0.0, f64::max);
        eprintln!(
            "at rest, N = 100, P{k}, t = 0.5 s ({} steps): max |U| {u:.3} cm/s, max |p| {p:.3e} dyn/cm^2",
            s.steps()
        );
        assert!(u > u_band.0 && u < u_band.1, "P{k}: {u}");
        assert!(p > p_band.0 && p < p_band.1, "P{k}: {p}");
    }
}
