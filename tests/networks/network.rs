//! Networks: svOneDSolver's steady bifurcations against their Poiseuille
//! answers, junction conservation and pressure continuity at every step of
//! a transient bifurcation, typed errors, and mixed models.

use crate::network_common;

use bloodflow1d::error::NumericsError;
use bloodflow1d::network::{EndPressure, JunctionPressure};
use bloodflow1d::network::{JunctionCoupling, PressureContinuity};
use bloodflow1d::numerics::newton::NewtonWorkspace;
use bloodflow1d::numerics::time::StageHook;
use bloodflow1d::prelude::*;
use bloodflow1d::solver::network::{NetworkBuilder, NetworkSolver, VesselId};
use network_common::{
    Classical, boundary_inflow, junction_imbalance, sv_daughter, sv_parent, sv_vessel, total_volume,
};

/// svOneDSolver's `bifurcation_P` / `bifurcation_R`: seg0 (L 8.6, area
/// 2.3235) splits into seg1 and seg2 (L 8.5, area 1.131 each), steady
/// inflow 7.985 cm³/s.
fn sv_bifurcation(
    outlet: impl Fn() -> Box<dyn EndCondition<f64, Classical>>,
    continuity: PressureContinuity,
) -> (NetworkSolver<f64, Classical>, [VesselId; 3]) {
    let mut net = NetworkBuilder::new();
    let seg0 = net.add_vessel("seg0", sv_parent(20).inlet(BoundaryCondition::flow(7.985)));
    let seg1 = net.add_vessel("seg1", sv_daughter(20).outlet(outlet()));
    let seg2 = net.add_vessel("seg2", sv_daughter(20).outlet(outlet()));
    net.join([seg0.outlet(), seg1.inlet(), seg2.inlet()]);
    net.coupling(JunctionCoupling::default().continuity(continuity));
    let mut solver = net.build().unwrap();
    let report = SteadySolver::default().solve(&mut solver).unwrap();
    eprintln!(
        "{continuity:?}: Newton {} iterations, residual {:e}, {:?}",
        report.iterations, report.residual, report.wall
    );
    (solver, [seg0, seg1, seg2])
}

fn check_bifurcation(
    solver: &NetworkSolver<f64, Classical>,
    ids: [VesselId; 3],
    expected: [f64; 4],
    label: &str,
    continuity: PressureContinuity,
) {
    let [seg0, seg1, seg2] = ids;
    let rel = |a: f64, b: f64| (a / b - 1.0).abs();
    let p_in = solver.evaluate(seg0.0, 0.0).unwrap().pressure;
    let p_junction_0 = solver.evaluate(seg0.0, 8.6).unwrap().pressure;
    let p_junction_1 = solver.evaluate(seg1.0, 0.0).unwrap().pressure;
    let p_out = solver.evaluate(seg2.0, 8.5).unwrap().pressure;
    let q1 = solver.evaluate(seg1.0, 8.5).unwrap().flow;
    let q2 = solver.evaluate(seg2.0, 8.5).unwrap().flow;
    eprintln!(
        "{label}: p_in {p_in:.5} ({:.5}), p_junction {p_junction_0:.5} / {p_junction_1:.5} \
         ({:.5}), p_out {p_out:.5} ({:.5}), q {q1:.6} {q2:.6} ({:.4})",
        expected[0], expected[1], expected[2], expected[3]
    );
    let tolerance = if continuity == PressureContinuity::Static {
        // the reference assumes no loss at the junction: static pressure
        // continuity is its model, so only the discretisation differs
        1e-6
    } else {
        1e-3
    };
    assert!(rel(p_in, expected[0]) < tolerance, "inlet pressure {p_in}");
    assert!(rel(p_junction_0, expected[1]) < tolerance);
    assert!(rel(p_junction_1, expected[1]) < tolerance);
    if continuity == PressureContinuity::Total {
        // Bernoulli across the junction: p0 - p1 = ρ (U1² - U0²) / 2
        let u0 = solver.evaluate(seg0.0, 8.6).unwrap().velocity;
        let u1 = solver.evaluate(seg1.0, 0.0).unwrap().velocity;
        let bernoulli = 0.5 * 1.06 * (u1 * u1 - u0 * u0);
        eprintln!(
            "  p0 - p1 = {:.6}, ρ ΔU²/2 = {bernoulli:.6}",
            p_junction_0 - p_junction_1
        );
        assert!(rel(p_junction_0 - p_junction_1, bernoulli) < 1e-3);
    }
    assert!(rel(p_out, expected[2]) < 1e-3, "outlet pressure {p_out}");
    assert!(rel(q1, expected[3]) < 1e-3 && rel(q2, expected[3]) < 1e-3);
}

#[test]
fn sv_one_d_solver_bifurcation_with_outlet_pressure() {
    // answers of svOneDSolver's test suite (../shared/benchmarks/README.md)
    let expected = [4039.45953, 4026.67221, 4000.0, 3.9925];
    for continuity in [PressureContinuity::Total, PressureContinuity::Static] {
        let (s, ids) = sv_bifurcation(|| Box::new(BoundaryCondition::pressure(4000.0)), continuity);
        check_bifurcation(&s, ids, expected, "bifurcation_P", continuity);
    }
}

#[test]
fn sv_one_d_solver_bifurcation_with_resistance_outlets() {
    let expected = [3997.46433, 3984.67701, 3958.0048, 3.9925];
    let (s, ids) = sv_bifurcation(
        || Box::new(Resistance::new(991.36, 0.0).unwrap()),
        PressureContinuity::Total,
    );
    check_bifurcation(
        &s,
        ids,
        expected,
        "bifurcation_R",
        PressureContinuity::Total,
    );
}

type Tapered = ClassicalModel<f64, Uniform<f64>, SqrtAreaWall<f64>, PowerLawProfile<f64>>;

const IBIF_WINDKESSEL: (f64, f64, f64) = (6.8123e7, 3.1013e9, 3.6664e-10);

/// A vessel of [`ibif`]: length, zero-pressure radius, Young's modulus, wall
/// thickness.
fn ibif_vessel(l: f64, r0: f64, e: f64, h0: f64) -> Tapered {
    let wall = SqrtAreaWall::thin_shell(h0, e, 0.5, r0, 0.0).unwrap();
    let fluid = Fluid::with_dynamic_viscosity(1060.0, 4.0e-3).unwrap();
    let closure = PowerLawProfile::from_gamma(9.0).unwrap();
    ClassicalModel::new(Vessel::new(Uniform::new(l, r0).unwrap(), wall, closure, fluid).unwrap())
}

/// openBF's `ibif.yaml` (Boileau et al. 2015, aortic bifurcation) built in
/// code: parent L 8.6e-2 m, R0 7.581e-3 m, E 500 kPa, h0 0.9 mm; daughters
/// L 8.5e-2 m, R0 5.492e-3 m, E 700 kPa, h0 0.68 mm, each with an RCR
/// outlet; ρ = 1060, μ = 4e-3, γ = 9. The tube law p = β'(sqrt(A/A0) - 1),
/// β' = (4/3) E h0 / R0, is `thin_shell` with σ = 1/2.
fn ibif(elements: usize, degree: usize) -> (NetworkSolver<f64, Tapered>, PeriodicSpline<f64>) {
    let vessel = ibif_vessel;
    let inflow = PeriodicSpline::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/openbf/ibif_inlet.dat"
    ))
    .unwrap();
    let mut net = NetworkBuilder::new();
    let parent = net.add_vessel(
        "parent",
        SolverBuilder::new(vessel(8.6e-2, 0.7581e-2, 500.0e3, 0.9e-3))
            .elements(elements)
            .degree(degree)
            .inlet(BoundaryCondition::flow(inflow.clone())),
    );
    let (r1, r2, c) = IBIF_WINDKESSEL;
    let mut daughter = |name| {
        net.add_vessel(
            name,
            SolverBuilder::new(vessel(8.5e-2, 0.5492e-2, 700.0e3, 0.68e-3))
                .elements(elements)
                .degree(degree)
                .outlet(ThreeElementWindkessel::new(r1, r2, c, 0.0).unwrap()),
        )
    };
    let (d1, d2) = (daughter("d1"), daughter("d2"));
    net.join([parent.outlet(), d1.inlet(), d2.inlet()]);
    (net.build().unwrap(), inflow)
}

#[test]
fn aortic_bifurcation_conserves_mass_at_every_step_and_reaches_the_periodic_state() {
    let (mut s, inflow) = ibif(6, 2);
    let v0 = total_volume(&s);
    let period = inflow.period();
    let mut worst = (0.0f64, 0.0f64);
    while s.time() < 0.3 * period {
        s.step().unwrap();
        let passed = s.flux_integrals(0).unwrap().0[0].abs().max(1e-12);
        worst.0 = worst.0.max(junction_imbalance(&s) / passed);
        let balance = total_volume(&s) - v0 - boundary_inflow(&s);
        worst.1 = worst.1.max(balance.abs() / v0);
    }
    let (_, extremes) = s.junction_report();
    eprintln!(
        "{} steps: junction volume imbalance {:e} of the inflow volume; network volume \
         balance {:e}; per stage: mass {:e}, pressure {:e}, ≤ {} iterations",
        s.steps(),
        worst.0,
        worst.1,
        extremes.mass_residual,
        extremes.pressure_residual,
        extremes.iterations
    );
    assert!(worst.0 <= 1e-10, "junction imbalance {:e}", worst.0);
    assert!(worst.1 <= 1e-10, "volume balance {:e}", worst.1);
    // mass to rounding (the last imbalance is shared out), pressure to the
    // Newton tolerance (1e-12 of the pressure scale)
    assert!(extremes.mass_residual <= 1e-14 && extremes.pressure_residual <= 1e-12);

    let report = s.run_periodic(PeriodicCriterion::default()).unwrap();
    eprintln!(
        "periodic after {:?} cycles (change {:?} Pa, estimated distance {:?} Pa), {} steps, {:?}",
        report.cycles, report.periodic_change, report.periodic_distance, report.steps, report.wall
    );
    assert!(report.periodic_distance.unwrap() < 133.322);
    // mean pressure at each outlet over the last cycle = Q_mean,i (R1 + R2)
    let (r1, r2, _) = IBIF_WINDKESSEL;
    for name in ["d1/outlet", "d2/outlet"] {
        let probe = s.probes().iter().find(|p| p.probe.name == name).unwrap();
        let mean = |v: &[f64]| {
            let t = &probe.t;
            let area: f64 = (1..t.len())
                .map(|k| 0.5 * (v[k] + v[k - 1]) * (t[k] - t[k - 1]))
                .sum();
            area / (t[t.len() - 1] - t[0])
        };
        let (p_mean, q_mean) = (mean(&probe.pressure), mean(&probe.flow));
        let expected = q_mean * (r1 + r2);
        eprintln!(
            "{name}: mean p {p_mean:.2} Pa, Q_mean (R1 + R2) = {expected:.2} Pa, Q_mean {q_mean:e} \
             (inflow mean / 2 = {:e})",
            inflow.mean() / 2.0
        );
        assert!((p_mean / expected - 1.0).abs() < 5e-3);
    }
}

/// The largest RMS difference over the probes between the last cycles of
/// two runs, the second interpolated linearly at the first's phases (the
/// runs' time steps differ).
fn last_cycle_distance(
    a: &NetworkSolver<f64, Tapered>,
    b: &NetworkSolver<f64, Tapered>,
    period: f64,
) -> f64 {
    let phase = |t: f64| t.rem_euclid(period);
    a.probes()
        .iter()
        .zip(b.probes())
        .map(|(pa, pb)| {
            let mut reference: Vec<(f64, f64)> =
                pb.t.iter()
                    .map(|&t| phase(t))
                    .zip(pb.pressure.iter().copied())
                    .collect();
            reference.sort_by(|x, y| x.0.total_cmp(&y.0));
            let at = |x: f64| {
                let k = reference.partition_point(|r| r.0 < x);
                let (lo, hi) = match k {
                    0 => (reference[reference.len() - 1], reference[0]),
                    k if k == reference.len() => (reference[k - 1], reference[0]),
                    k => (reference[k - 1], reference[k]),
                };
                let span = (hi.0 - lo.0).rem_euclid(period);
                if span == 0.0 {
                    return lo.1;
                }
                let w = (x - lo.0).rem_euclid(period) / span;
                lo.1 + w * (hi.1 - lo.1)
            };
            let sum: f64 =
                pa.t.iter()
                    .zip(&pa.pressure)
                    .map(|(&t, &p)| (p - at(phase(t))).powi(2))
                    .sum();
            (sum / pa.t.len() as f64).sqrt()
        })
        .fold(0.0, f64::max)
}

/// The aortic bifurcation's outlets charge over several cycles (R2 C = 1.14
/// s, about the period): the change between two cycles understates how far
/// the state still is from its periodic one, the estimated distance does not.
/// Truth: the same network run until the estimate is 1e-4 mmHg.
#[test]
fn the_estimated_distance_stops_within_its_tolerance_of_the_periodic_state() {
    let run = |measure, tolerance| {
        let (mut s, inflow) = ibif(6, 2);
        let criterion = PeriodicCriterion::default()
            .measure(measure)
            .tolerance(tolerance)
            .max_cycles(100);
        let report = s.run_periodic(criterion).unwrap();
        (s, report, inflow.period())
    };
    let tolerance = 133.322;
    let (truth, _, period) = run(PeriodicMeasure::Distance, 1e-4 * tolerance);
    let (by_change, change_report, _) = run(PeriodicMeasure::Change, tolerance);
    let (by_distance, report, _) = run(PeriodicMeasure::Distance, tolerance);
    let left_by_change = last_cycle_distance(&by_change, &truth, period);
    let left = last_cycle_distance(&by_distance, &truth, period);
    let estimate = report.periodic_distance.unwrap();
    eprintln!(
        "change criterion: {} cycles, change {:.2} Pa, left {left_by_change:.2} Pa; distance \
         criterion: {} cycles, estimate {estimate:.2} Pa, left {left:.2} Pa",
        change_report.cycles.unwrap(),
        change_report.periodic_change.unwrap(),
        report.cycles.unwrap()
    );
    assert!(left < tolerance, "left {left} Pa");
    assert!(
        (estimate / left - 1.0).abs() < 0.02,
        "estimate {estimate} vs {left}"
    );
    assert!(
        left_by_change > tolerance,
        "the change criterion left {left_by_change} Pa"
    );
}

type Mixed = AnyModel<
    f64,
    std::sync::Arc<dyn Geometry<f64> + Send + Sync>,
    SqrtAreaWall<f64>,
    PowerLawProfile<f64>,
>;

/// The paper's 50 % stenosis (extended model, CGS) followed by a uniform
/// classical vessel of the stenosis's end radius: the steady pressure drop
/// over the stenotic segment equals that of the stenosis solved alone with
/// the network's pressure at its end as outlet condition.
#[test]
fn an_extended_stenosis_inside_a_classical_network_matches_the_single_vessel() {
    let wall = SqrtAreaWall::thin_shell(0.06, 5.02e6, 0.5, 0.18, 0.0).unwrap();
    let fluid = Fluid::new(1.055, 0.04).unwrap();
    let closure = PowerLawProfile::from_gamma(9.0).unwrap();
    let stenosis: std::sync::Arc<dyn Geometry<f64> + Send + Sync> =
        std::sync::Arc::new(PaperStenosis::new(6.0, 0.18, 0.5).unwrap());
    let straight: std::sync::Arc<dyn Geometry<f64> + Send + Sync> =
        std::sync::Arc::new(Uniform::new(4.0, 0.18).unwrap());
    let stenotic: Mixed =
        ModelKind::Extended.build(Vessel::new(stenosis, wall, closure, fluid).unwrap());
    let downstream: Mixed =
        ModelKind::Classical.build(Vessel::new(straight, wall, closure, fluid).unwrap());
    let inflow = BoundaryCondition::poiseuille_peak_velocity(45.0);
    let mut net = NetworkBuilder::new();
    let a = net.add_vessel(
        "stenosis",
        SolverBuilder::new(stenotic.clone())
            .elements(60)
            .degree(2)
            .inlet(inflow.clone()),
    );
    let b = net.add_vessel(
        "downstream",
        SolverBuilder::new(downstream)
            .elements(20)
            .degree(2)
            .outlet(BoundaryCondition::pressure(0.0)),
    );
    net.join([a.outlet(), b.inlet()]);
    let mut network = net.build().unwrap();
    SteadySolver::default().solve(&mut network).unwrap();
    let p_in = network.evaluate(a.0, 0.0).unwrap().pressure;
    let p_end = network.evaluate(a.0, 6.0).unwrap().pressure;
    let p_next = network.evaluate(b.0, 0.0).unwrap().pressure;
    // the single vessel with the network's pressure at its end
    let mut single = SolverBuilder::new(stenotic)
        .elements(60)
        .degree(2)
        .inlet(inflow)
        .outlet(BoundaryCondition::pressure(p_end))
        .build()
        .unwrap();
    SteadySolver::default().solve(&mut single).unwrap();
    let q = single.evaluate(3.0).unwrap().flow;
    let p_single = single.evaluate(0.0).unwrap().pressure;
    eprintln!(
        "stenosis in a network: p_in {p_in:.4}, p_end {p_end:.4} (downstream starts at \
         {p_next:.4}); alone with p_out = p_end: p_in {p_single:.4}; Q = {q:.4}"
    );
    // equal areas at the junction: static and total pressure continuity agree
    assert!((p_end - p_next).abs() < 1e-6 * p_in.abs());
    assert!(
        (p_in - p_single).abs() < 1e-6 * (p_in - p_end).abs(),
        "{p_in} vs {p_single}"
    );
    assert!(
        p_in - p_end > 0.0 && p_end > 0.0,
        "a pressure drop over both vessels"
    );
}

/// A junction that cannot be solved stops the run with a typed error naming
/// its ends, the time, the residual and the iterations; nothing continues.
#[test]
fn a_failed_junction_solve_is_a_typed_error() {
    let mut s = sv_bifurcation_unsolved();
    let err = s.advance_to(1e-3).unwrap_err();
    match err {
        Error::JunctionNotConverged {
            junction,
            ends,
            t,
            iterations,
            residual,
            ..
        } => {
            assert_eq!(junction, 0);
            assert_eq!(ends, "seg0 outlet, seg1 inlet, seg2 inlet");
            assert!((0.0..1e-3).contains(&t));
            assert_eq!(iterations, 0);
            assert!(residual > 0.0 && residual.is_finite());
        }
        other => panic!("expected JunctionNotConverged, got {other:?}"),
    }
    // the solver kept the last completed step
    assert!(s.time() < 1e-3);
    assert!(s.evaluate(0, 0.0).unwrap().pressure.is_finite());
}

/// svOneDSolver's bifurcation with a junction allowed no Newton iteration,
/// started away from rest so that its first solve has work to do.
fn sv_bifurcation_unsolved() -> NetworkSolver<f64, Classical> {
    let mut net = NetworkBuilder::new();
    let seg0 = net.add_vessel(
        "seg0",
        sv_parent(4)
            .initial_condition(InitialCondition::UniformFlow(7.985))
            .inlet(BoundaryCondition::flow(7.985)),
    );
    let mut daughter = |name| {
        net.add_vessel(
            name,
            sv_daughter(4).outlet(BoundaryCondition::pressure(4000.0)),
        )
    };
    let (seg1, seg2) = (daughter("seg1"), daughter("seg2"));
    net.join([seg0.outlet(), seg1.inlet(), seg2.inlet()]);
    net.coupling(JunctionCoupling::default().max_iterations(0));
    net.build().unwrap()
}

/// The builder names what is missing or contradictory.
#[test]
fn the_network_builder_refuses_incomplete_or_contradictory_networks() {
    let build = |inlet_on_junction: bool, outlet_given: bool, same_name: bool| {
        let mut net = NetworkBuilder::new();
        let seg0 = net.add_vessel("seg0", sv_parent(2).inlet(BoundaryCondition::flow(7.985)));
        let mut b = sv_daughter(2);
        if inlet_on_junction {
            b = b.inlet(BoundaryCondition::flow(1.0));
        }
        if outlet_given {
            b = b.outlet(BoundaryCondition::pressure(4000.0));
        }
        let seg1 = net.add_vessel(if same_name { "seg0" } else { "seg1" }, b);
        net.join([seg0.outlet(), seg1.inlet()]);
        net.build().err().map(|e| e.to_string())
    };
    assert_eq!(build(false, true, false), None);
    let missing = build(false, false, false).unwrap();
    assert!(
        missing.contains(
            "the outlet of vessel `seg1` is a boundary of the network but has no condition"
        ),
        "{missing}"
    );
    let both = build(true, true, false).unwrap();
    assert!(
        both.contains(
            "the inlet of vessel `seg1` is in junction 0 but also has a boundary condition"
        ),
        "{both}"
    );
    let twice = build(false, true, true).unwrap();
    assert!(twice.contains("two vessels are named `seg0`"), "{twice}");
}

/// The sv bifurcation with resistance outlets `r` to p = 0 and a steady
/// inflow, from rest (no solve).
fn sv_bifurcation_with_resistances(
    inflow: f64,
    r: f64,
) -> (NetworkSolver<f64, Classical>, [VesselId; 3]) {
    let mut net = NetworkBuilder::new();
    let seg0 = net.add_vessel("seg0", sv_parent(4).inlet(BoundaryCondition::flow(inflow)));
    let mut daughter = |name| {
        net.add_vessel(
            name,
            sv_daughter(4).outlet(Resistance::new(r, 0.0).unwrap()),
        )
    };
    let (seg1, seg2) = (daughter("seg1"), daughter("seg2"));
    net.join([seg0.outlet(), seg1.inlet(), seg2.inlet()]);
    (net.build().unwrap(), [seg0, seg1, seg2])
}

/// openBF's aortic bifurcation (as [`ibif`]) with a steady inflow `q` and
/// resistance outlets `r` to p = 0, on 4 P2 elements a vessel.
fn soft_bifurcation(q: f64, r: f64) -> (NetworkSolver<f64, Tapered>, [VesselId; 3]) {
    let vessel = ibif_vessel;
    let mut net = NetworkBuilder::new();
    let parent = net.add_vessel(
        "parent",
        SolverBuilder::new(vessel(8.6e-2, 0.7581e-2, 500.0e3, 0.9e-3))
            .elements(4)
            .inlet(BoundaryCondition::flow(q)),
    );
    let mut daughter = |name| {
        net.add_vessel(
            name,
            SolverBuilder::new(vessel(8.5e-2, 0.5492e-2, 700.0e3, 0.68e-3))
                .elements(4)
                .outlet(Resistance::new(r, 0.0).unwrap()),
        )
    };
    let (d1, d2) = (daughter("d1"), daughter("d2"));
    net.join([parent.outlet(), d1.inlet(), d2.inlet()]);
    (net.build().unwrap(), [parent, d1, d2])
}

/// Every run mode of one vessel works on a network: marching to the steady
/// state (checked against the exact outlet law p = R Q/2 of each daughter
/// and against Newton's solution of the same equations), Newton with a
/// kept workspace, samples.
#[test]
fn a_network_runs_to_its_steady_state_and_keeps_a_newton_workspace() {
    // about the daughters' characteristic impedance, so that waves leave
    let (q, r) = (8.0e-6, 8.0e7);
    let (mut marched, [_, d1, d2]) = soft_bifurcation(q, r);
    let report = marched
        .run_to_steady(SteadyCriterion::default().tolerance(1e-9).max_time(5.0))
        .unwrap();
    let (mut solved, _) = soft_bifurcation(q, r);
    let mut workspace = NewtonWorkspace::new();
    SteadySolver::default()
        .solve_with(&mut solved, &mut workspace)
        .unwrap();
    for d in [d1, d2] {
        // each daughter carries half the inflow (symmetry); the outlet's
        // own law p = R Q holds at its end state by construction, so the
        // pressure is not a check
        let out = marched.end_sample(d.0, Side::Right).unwrap();
        eprintln!(
            "marched {} steps to t = {:.3}: daughter outlet Q = {:.6e} (Q/2 = {:.6e})",
            report.steps,
            report.t,
            out.flow,
            q / 2.0
        );
        assert!((out.flow / (q / 2.0) - 1.0).abs() < 1e-6);
    }
    let (pm, pn) = (
        marched.evaluate(0, 0.0).unwrap().pressure,
        solved.evaluate(0, 0.0).unwrap().pressure,
    );
    assert!((pm / pn - 1.0).abs() < 1e-6, "{pm} vs {pn}");
    // the same pattern again: the analysis is reused
    let (mut again, _) = soft_bifurcation(1.1 * q, r);
    SteadySolver::default()
        .solve_with(&mut again, &mut workspace)
        .unwrap();
    assert_eq!(workspace.analyses(), 1);
    let p_again = again.evaluate(0, 0.0).unwrap().pressure;
    assert!(p_again > pn);
    // samples of every vessel, ends included
    let samples = solved.sample(1, 5).unwrap();
    assert_eq!(samples.len(), 5);
    assert_eq!(samples[4], solved.evaluate(1, 8.5e-2).unwrap());
    // a bad vessel (or junction) index is a typed error everywhere
    assert!(solved.sample(3, 5).is_err());
    assert!(solved.vessel(3).is_err());
    assert!(solved.evaluate(7, 0.0).is_err());
    assert!(solved.flux_integrals(7).is_err());
    assert!(solved.volume(7).is_err());
    assert!(solved.operator(7).is_err());
    assert!(solved.model(7).is_err());
    assert!(solved.auxiliary(7, Side::Left, "flux_integral_0").is_err());
    assert!(solved.add_probe(7, "p", 0.0, 1).is_err());
    assert!(solved.junction_label(1).is_err());
    assert_eq!(
        solved.junction_label(0).unwrap(),
        "parent outlet, d1 inlet, d2 inlet"
    );
}

/// Counts stages.
struct Stages(std::sync::Arc<std::sync::atomic::AtomicUsize>);

impl StageHook<f64> for Stages {
    fn after_stage(&mut self, _t: f64, _u: &mut [f64]) -> Result<(), NumericsError> {
        self.0.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        Ok(())
    }
}

#[test]
fn stage_hooks_run_on_a_network_and_multirate_refuses_them() {
    let (mut net, _) = sv_bifurcation_with_resistances(7.985, 1000.0);
    let count = std::sync::Arc::new(std::sync::atomic::AtomicUsize::new(0));
    net.set_stage_hook(Box::new(Stages(count.clone()))).unwrap();
    net.advance_steps(10).unwrap();
    // SSP-RK3: three stages a step
    assert_eq!(count.load(std::sync::atomic::Ordering::Relaxed), 30);
    let mut multirate = {
        let mut b = NetworkBuilder::new();
        let a = b.add_vessel("a", sv_parent(2).inlet(BoundaryCondition::flow(1.0)));
        let c = b.add_vessel(
            "c",
            sv_daughter(2).outlet(Resistance::new(1000.0, 0.0).unwrap()),
        );
        b.join([a.outlet(), c.inlet()]);
        b.time_stepping(bloodflow1d::solver::network::TimeStepping::Multirate { max_levels: 2 });
        b.build().unwrap()
    };
    let e = multirate
        .set_stage_hook(Box::new(Stages(count.clone())))
        .unwrap_err()
        .to_string();
    assert!(e.contains("does not run stage hooks"), "{e}");
}

#[test]
fn a_vessel_run_setting_inside_a_network_is_refused() {
    for (setting, b) in [
        (
            "cfl",
            SolverBuilder::new(sv_vessel(8.5, 1.13097335529233)).cfl(0.3),
        ),
        (
            "fixed_time_step",
            SolverBuilder::new(sv_vessel(8.5, 1.13097335529233)).fixed_time_step(1e-5),
        ),
        (
            "time_stepper",
            SolverBuilder::new(sv_vessel(8.5, 1.13097335529233)).time_stepper(SspRk2),
        ),
    ] {
        let mut net = NetworkBuilder::new();
        let a = net.add_vessel("a", sv_parent(2).inlet(BoundaryCondition::flow(1.0)));
        let c = net.add_vessel(
            "c",
            b.elements(2).outlet(Resistance::new(1000.0, 0.0).unwrap()),
        );
        net.join([a.outlet(), c.inlet()]);
        let e = net.build().err().expect("refused").to_string();
        assert!(e.contains("vessel `c`") && e.contains(setting), "{e}");
    }
}

/// The radial field of one vessel of openBF's `ibif.yaml` during systole:
/// the closure's axial profile, u_r = 0 on the axis, and at the wall the
/// radial velocity of the flow's divergence equals the wall's velocity
/// from the time derivative (the 1D mass equation), up to the scheme's
/// pointwise residual.
#[cfg(feature = "serde")]
#[test]
fn the_radial_field_of_a_vessel_of_a_network() {
    use bloodflow1d::io::openbf::{OpenBfModel, OpenBfOptions, Strictness};
    use bloodflow1d::radial::{FlowDivergence, KinematicReconstruction, RadialField};
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/openbf/ibif.yaml");
    let model = OpenBfModel::read(path, Strictness::Strict).unwrap();
    let options = OpenBfOptions::default().element_length(0.01);
    let mut net = model.network(&options).unwrap().build().unwrap();
    net.advance_to(0.2).unwrap();
    let d1 = net.vessel_index("d1").unwrap();
    let z: Vec<f64> = (1..8).map(|k| 0.085 * k as f64 / 8.0).collect();
    let sections = net.sections(d1, &z).unwrap();
    let pressure: Vec<f64> = z
        .iter()
        .map(|&z| net.evaluate(d1, z).unwrap().pressure)
        .collect();
    // openBF's gamma_profile 9 with its alpha = 1 in the flux: the profile's shape
    let closure = PowerLawProfile::from_gamma(9.0).unwrap();
    let recon = KinematicReconstruction::new(closure).with_divergence(FlowDivergence::Solution);
    let nr = 9;
    let field = RadialField::from_sections(&recon, &sections, &pressure, nr).unwrap();
    let wall_speed = sections
        .iter()
        .map(|s| s.wall_velocity().abs())
        .fold(0.0, f64::max);
    assert!(wall_speed > 0.0);
    let mut worst: f64 = 0.0;
    for (i, s) in sections.iter().enumerate() {
        let e = net.evaluate(d1, s.z).unwrap();
        assert_eq!((s.area, s.flow), (e.area, e.flow));
        let axis = field.axial[i * nr];
        assert!((axis - e.velocity * 11.0 / 9.0).abs() < 1e-12 * e.velocity.abs().max(1e-3));
        assert_eq!(field.radial[i * nr], 0.0);
        worst = worst.max((field.radial[i * nr + nr - 1] - s.wall_velocity()).abs());
    }
    eprintln!(
        "d1 at t = 0.2 s: wall velocity up to {wall_speed:.3e} m/s, u_r(R) - dR/dt up to \
         {worst:.3e}"
    );
    assert!(worst < 0.01 * wall_speed, "{worst} against {wall_speed}");
}

/// `Sweep::steady` over networks: 100 inflows into the sv bifurcation with
/// resistance outlets R; each daughter carries half the inflow (symmetry),
/// the inlet pressure is that of rigid Poiseuille tubes (R q/2 + 8 π μ L
/// Q/A² per segment + the junction's Bernoulli jump ρ (U1² - U0²)/2 of the
/// total pressure; the walls are near-rigid, p/β' < 1e-5), and the
/// warm-started sweep's answers equal cold solves of the same cases.
#[test]
fn a_sweep_of_networks() {
    use bloodflow1d::solver::sweep::Sweep;
    let inflows: Vec<f64> = (0..100).map(|k| 2.0 + 0.1 * k as f64).collect();
    let r = 1000.0;
    let results = Sweep::new()
        .threads(2)
        .steady(
            &inflows,
            |&q| Ok(sv_bifurcation_with_resistances(q, r).0),
            |&q, net, _| {
                let out = net.end_sample(1, Side::Right)?;
                Ok((q, out.flow, net.evaluate(0, 0.0)?.pressure))
            },
        )
        .unwrap();
    assert_eq!(results.len(), 100);
    let results: Vec<(f64, f64, f64)> = results.into_iter().map(Result::unwrap).collect();
    for &(q, flow, _) in &results {
        assert!((flow / (q / 2.0) - 1.0).abs() < 1e-8, "{q}: {flow}");
    }
    let (mu, rho) = (0.04, 1.06);
    let (l0, a0, l1, a1) = (8.6, 2.32352192659501, 8.5, 1.13097335529233);
    let poiseuille = |q: f64| {
        let qd = q / 2.0;
        let drops = 8.0 * std::f64::consts::PI * mu * (l0 * q / (a0 * a0) + l1 * qd / (a1 * a1));
        r * qd + drops + 0.5 * rho * ((qd / a1).powi(2) - (q / a0).powi(2))
    };
    let worst = results
        .iter()
        .map(|&(q, _, p)| (p / poiseuille(q) - 1.0).abs())
        .fold(0.0, f64::max);
    eprintln!("sweep of 100 networks: inlet pressure within {worst:.1e} of rigid Poiseuille");
    assert!(worst < 1e-6);
    for k in [0, 57, 99] {
        let (q, _, p_sweep) = results[k];
        let (mut cold, _) = sv_bifurcation_with_resistances(q, r);
        SteadySolver::default().solve(&mut cold).unwrap();
        let p = cold.evaluate(0, 0.0).unwrap().pressure;
        // both stop at Newton's residual target, from different starts
        // (the neighbour's solution, rest): their states agree to what
        // that target resolves (2e-8 of p here, through the stiff walls)
        assert!((p_sweep / p - 1.0).abs() < 1e-7, "{q}: {p_sweep} vs {p}");
    }
}

/// An error inside one vessel names it and carries its index: at build time
/// (a vessel's bad setting) and at run time (a step too large for the
/// daughters' resistance outlets, whatever vessel fails first).
#[test]
fn an_error_in_a_vessel_carries_its_name_and_index() {
    let mut net = NetworkBuilder::new();
    let a = net.add_vessel("a", sv_parent(4).inlet(BoundaryCondition::flow(1.0)));
    let b = net.add_vessel(
        "b",
        sv_daughter(4)
            .degree(99)
            .outlet(BoundaryCondition::pressure(0.0)),
    );
    net.join([a.outlet(), b.inlet()]);
    let Err(Error::InVessel {
        vessel,
        index,
        source,
    }) = net.build()
    else {
        panic!("the degree 99 of vessel b is refused");
    };
    assert_eq!((vessel.as_str(), index), ("b", Some(b.0)));
    assert!(
        matches!(*source, Error::Parameter(ref p) if p.parameter == "degree"),
        "{source}"
    );

    let (mut s, ids) = sv_bifurcation_with_resistances(7.985, 1000.0);
    s.set_time_step(bloodflow1d::numerics::time::TimeStep::Fixed(0.5))
        .unwrap();
    let e = s.advance_steps(5).unwrap_err();
    let Error::InVessel {
        vessel,
        index: Some(i),
        ..
    } = &e
    else {
        panic!("a non-physical state in a vessel, not {e}");
    };
    let names = ["seg0", "seg1", "seg2"];
    assert_eq!(ids.map(|v| v.0), [0, 1, 2]);
    assert_eq!(vessel, names[*i], "{e}");
}

/// Total pressure, less K ρ U²/2 on the end the flow leaves the junction by
/// (a vessel's inlet): a junction with a loss, one new type.
struct LossyJunction(f64);

impl JunctionPressure<f64> for LossyJunction {
    fn name(&self) -> &str {
        "lossy"
    }
    fn pressure(&self, end: &EndPressure<f64>) -> (f64, f64) {
        let (p, slope) = PressureContinuity::Total.pressure(end);
        if end.side != Side::Left {
            return (p, slope);
        }
        let (dynamic, d_dynamic) = end.dynamic_pressure();
        (p + self.0 * dynamic, slope + self.0 * d_dynamic)
    }
}

/// Two of svOneDSolver's parent segments in series (steady inflow 7.985
/// cm³/s, p = 0 at the outlet) joined by `join`.
fn two_segments(
    join: impl FnOnce(&mut NetworkBuilder<f64, Classical>, [VesselId; 2]),
) -> NetworkSolver<f64, Classical> {
    let mut net = NetworkBuilder::new();
    let a = net.add_vessel(
        "a",
        sv_parent(16)
            .degree(3)
            .inlet(BoundaryCondition::flow(7.985)),
    );
    let b = net.add_vessel(
        "b",
        sv_parent(16)
            .degree(3)
            .outlet(BoundaryCondition::pressure(0.0)),
    );
    join(&mut net, [a, b]);
    let mut s = net.build().unwrap();
    SteadySolver::default().solve(&mut s).unwrap();
    s
}

/// A junction's own pressure law: the static one given per junction is the
/// coupling's static continuity to the bit, and a lossy junction takes K ρ
/// U²/2 of total pressure across it (the steady traces at both sides, to
/// the discretisation error: within 1e-6 of ρ U²/2; 2e-8 measured).
#[test]
fn a_junction_keeps_its_own_pressure_law() {
    let per_junction = two_segments(|net, [a, b]| {
        net.join_with([a.outlet(), b.inlet()], PressureContinuity::Static);
    });
    let coupled = two_segments(|net, [a, b]| {
        net.join([a.outlet(), b.inlet()]);
        net.coupling(JunctionCoupling::default().continuity(PressureContinuity::Static));
    });
    assert_eq!(per_junction.state_vector(), coupled.state_vector());

    let total = |s: &NetworkSolver<f64, Classical>, v: usize, z: f64| {
        let x = s.evaluate(v, z).unwrap();
        x.pressure + 0.5 * 1.06 * x.velocity * x.velocity
    };
    for k in [0.0, 1.0, 4.0] {
        let s = two_segments(|net, [a, b]| {
            net.join_with([a.outlet(), b.inlet()], LossyJunction(k));
        });
        let downstream = s.evaluate(1, 0.0).unwrap();
        let loss = k * 0.5 * 1.06 * downstream.velocity * downstream.velocity;
        let jump = total(&s, 0, 8.6) - total(&s, 1, 0.0);
        let dynamic = 0.5 * 1.06 * downstream.velocity.powi(2);
        eprintln!("K = {k}: jump {jump:.9e}, loss {loss:.9e}, dynamic {dynamic:.3e}");
        assert!(
            (jump - loss).abs() < 1e-6 * dynamic,
            "K = {k}: jump {jump} against {loss}"
        );
    }
}
