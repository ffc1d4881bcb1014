//! Networks: svOneDSolver's steady bifurcations against their Poiseuille
//! answers, junction conservation and pressure continuity at every step of
//! a transient bifurcation, typed errors, and mixed models.

mod network_common;

use bloodflow1d::network::{JunctionCoupling, PressureContinuity};
use bloodflow1d::prelude::*;
use bloodflow1d::solver::network::{NetworkBuilder, NetworkSolver, VesselId};
use network_common::{Classical, boundary_inflow, junction_imbalance, sv_vessel, total_volume};

/// svOneDSolver's `bifurcation_P` / `bifurcation_R`: seg0 (L 8.6, area
/// 2.3235) splits into seg1 and seg2 (L 8.5, area 1.131 each), steady
/// inflow 7.985 cm³/s.
fn sv_bifurcation(
    outlet: impl Fn() -> Box<dyn EndCondition<f64, Classical>>,
    continuity: PressureContinuity,
) -> (NetworkSolver<f64, Classical>, [VesselId; 3]) {
    let mut net = NetworkBuilder::new();
    let seg0 = net.add_vessel(
        "seg0",
        SolverBuilder::new(sv_vessel(8.6, 2.32352192659501))
            .elements(20)
            .inlet(BoundaryCondition::flow(7.985)),
    );
    let seg1 = net.add_vessel(
        "seg1",
        SolverBuilder::new(sv_vessel(8.5, 1.13097335529233))
            .elements(20)
            .outlet(outlet()),
    );
    let seg2 = net.add_vessel(
        "seg2",
        SolverBuilder::new(sv_vessel(8.5, 1.13097335529233))
            .elements(20)
            .outlet(outlet()),
    );
    net.join([seg0.outlet(), seg1.inlet(), seg2.inlet()]);
    net.coupling(JunctionCoupling {
        continuity,
        ..Default::default()
    });
    let mut solver = net.build().unwrap();
    let report = SteadySolver::default().solve_network(&mut solver).unwrap();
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

/// openBF's `ibif.yaml` (Boileau et al. 2015, aortic bifurcation) built in
/// code: parent L 8.6e-2 m, R0 7.581e-3 m, E 500 kPa, h0 0.9 mm; daughters
/// L 8.5e-2 m, R0 5.492e-3 m, E 700 kPa, h0 0.68 mm, each with an RCR
/// outlet; ρ = 1060, μ = 4e-3, γ = 9. The tube law p = β'(sqrt(A/A0) - 1),
/// β' = (4/3) E h0 / R0, is `thin_shell` with σ = 1/2.
fn ibif(elements: usize, degree: usize) -> (NetworkSolver<f64, Tapered>, PeriodicSpline<f64>) {
    let vessel = |l: f64, r0: f64, e: f64, h0: f64| {
        let wall = SqrtAreaWall::thin_shell(h0, e, 0.5, r0, 0.0).unwrap();
        let fluid = Fluid::with_dynamic_viscosity(1060.0, 4.0e-3).unwrap();
        let closure = PowerLawProfile::from_gamma(9.0).unwrap();
        ClassicalModel::new(
            Vessel::new(Uniform::new(l, r0).unwrap(), wall, closure, fluid).unwrap(),
        )
    };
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
        let passed = s.flux_integrals(0).0[0].abs().max(1e-12);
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
        let criterion = PeriodicCriterion {
            measure,
            tolerance,
            max_cycles: 100,
            ..PeriodicCriterion::default()
        };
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
    SteadySolver::default().solve_network(&mut network).unwrap();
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
        SolverBuilder::new(sv_vessel(8.6, 2.32352192659501))
            .elements(4)
            .initial_condition(InitialCondition::UniformFlow(7.985))
            .inlet(BoundaryCondition::flow(7.985)),
    );
    let mut daughter = |name| {
        net.add_vessel(
            name,
            SolverBuilder::new(sv_vessel(8.5, 1.13097335529233))
                .elements(4)
                .outlet(BoundaryCondition::pressure(4000.0)),
        )
    };
    let (seg1, seg2) = (daughter("seg1"), daughter("seg2"));
    net.join([seg0.outlet(), seg1.inlet(), seg2.inlet()]);
    net.coupling(JunctionCoupling {
        max_iterations: 0,
        ..Default::default()
    });
    net.build().unwrap()
}

/// The builder names what is missing or contradictory.
#[test]
fn the_network_builder_refuses_incomplete_or_contradictory_networks() {
    let build = |inlet_on_junction: bool, outlet_given: bool, same_name: bool| {
        let mut net = NetworkBuilder::new();
        let seg0 = net.add_vessel(
            "seg0",
            SolverBuilder::new(sv_vessel(8.6, 2.32352192659501))
                .elements(2)
                .inlet(BoundaryCondition::flow(7.985)),
        );
        let mut b = SolverBuilder::new(sv_vessel(8.5, 1.13097335529233)).elements(2);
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
