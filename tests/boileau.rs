//! Boileau et al. (2015) benchmarks in SI units: the single pulse against
//! linear wave theory (arrival at L/(2 c0), peak ρ c0 Q_peak/A0, viscous
//! damping exp(-a x/c0) with a = K_R/(2 A0)), and the common carotid and
//! upper thoracic aorta with their RCR outlets against the Windkessel's
//! exact mean relation and mass conservation.

#[path = "../examples/common/boileau.rs"]
mod boileau;

use bloodflow1d::prelude::*;
use boileau::Case;

/// Time and value of the pressure peak at the probe, refined by a parabola
/// through the largest sample and its neighbours.
fn peak(t: &[f64], p: &[f64]) -> (f64, f64) {
    let k = (1..p.len() - 1)
        .max_by(|&a, &b| p[a].total_cmp(&p[b]))
        .unwrap();
    let (t0, t1, t2) = (t[k - 1], t[k], t[k + 1]);
    let (y0, y1, y2) = (p[k - 1], p[k], p[k + 1]);
    // parabola through three (possibly unevenly spaced) points
    let d0 = (y1 - y0) / (t1 - t0);
    let d1 = (y2 - y1) / (t2 - t1);
    let a = (d1 - d0) / (t2 - t0);
    let b = d0 - a * (t0 + t1);
    let tp = -b / (2.0 * a);
    let yp = y1 + (tp - t1) * (d0 + a * (tp - t0));
    (tp, yp)
}

fn pulse_at_middle(case: Case) -> (f64, f64) {
    let mut s = case
        .solver(ClassicalModel::new(case.vessel().unwrap()), 2, 800)
        .unwrap();
    s.add_probe("mid", case.length / 2.0, 1).unwrap();
    s.advance_to(0.05 + case.length / (2.0 * case.wave_speed()) + 0.1)
        .unwrap();
    let probe = &s.probes()[0];
    peak(&probe.t, &probe.pressure)
}

#[test]
fn single_pulse_travels_at_c0_with_the_linear_amplitude() {
    let case = boileau::PULSE;
    let c0 = case.wave_speed();
    assert!((c0 - 6.17).abs() < 0.01, "c0 = {c0}");
    let (arrival, p_peak) = pulse_at_middle(case);
    let expected_arrival = 0.05 + case.length / (2.0 * c0);
    let expected_peak = case.density * c0 * boileau::PULSE_PEAK / case.area();
    eprintln!(
        "inviscid: arrival {arrival:.5} s (expected {expected_arrival:.5}), peak {p_peak:.5} Pa \
         (expected {expected_peak:.5})"
    );
    assert!((arrival / expected_arrival - 1.0).abs() < 5e-3);
    assert!((p_peak / expected_peak - 1.0).abs() < 5e-3);

    let viscous = Case {
        viscosity: 4.0e-3,
        ..case
    };
    let (_, p_viscous) = pulse_at_middle(viscous);
    let a = viscous.friction() / (2.0 * viscous.area());
    let damping = (-a * (viscous.length / 2.0) / c0).exp();
    eprintln!(
        "viscous: peak ratio {:.5}, expected exp(-a x/c0) = {damping:.5}",
        p_viscous / p_peak
    );
    assert!((p_viscous / p_peak / damping - 1.0).abs() < 1e-2);
}

/// Runs a Windkessel case to its periodic state; returns the solver.
type CaseModel = ClassicalModel<f64, Uniform<f64>, SqrtAreaWall<f64>, PowerLawProfile<f64>>;

fn periodic(case: Case) -> (Solver<f64, CaseModel>, RunReport<f64>) {
    let mut s = case
        .solver(ClassicalModel::new(case.vessel().unwrap()), 2, 24)
        .unwrap();
    s.add_standard_probes(1).unwrap();
    let r = s.run_periodic(PeriodicCriterion::default()).unwrap();
    (s, r)
}

fn time_mean(t: &[f64], y: &[f64]) -> f64 {
    let mut s = 0.0;
    for i in 1..t.len() {
        s += 0.5 * (y[i] + y[i - 1]) * (t[i] - t[i - 1]);
    }
    s / (t[t.len() - 1] - t[0])
}

fn check_windkessel_case(case: Case) {
    let (s, report) = periodic(case);
    let (r1, r2, _) = case.windkessel.unwrap();
    let probes = s.probes();
    let inflow = case.inflow().unwrap();
    let q_mean = inflow.mean().unwrap();
    let mean_q_in = time_mean(&probes[0].t, &probes[0].flow);
    let mean_q_out = time_mean(&probes[2].t, &probes[2].flow);
    let mean_p_out = time_mean(&probes[2].t, &probes[2].pressure);
    let expected = q_mean * (r1 + r2);
    eprintln!(
        "{}: {} cycles, change {:.3e} Pa; mean p_out {mean_p_out:.2} Pa (Q_mean (R1 + R2) = \
         {expected:.2}); mean Q in {mean_q_in:.6e}, out {mean_q_out:.6e}, table {q_mean:.6e}",
        case.name,
        report.cycles.unwrap(),
        report.periodic_change.unwrap()
    );
    assert!(report.periodic_distance.unwrap() < 133.322);
    assert!((mean_p_out / expected - 1.0).abs() < 5e-3);
    assert!((mean_q_out / mean_q_in - 1.0).abs() < 1e-3);
    assert!((mean_q_in / q_mean - 1.0).abs() < 1e-3);
}

#[test]
fn common_carotid_reaches_its_periodic_state() {
    check_windkessel_case(boileau::CCA);
}

#[test]
fn upper_thoracic_aorta_reaches_its_periodic_state() {
    check_windkessel_case(boileau::UTA);
}
