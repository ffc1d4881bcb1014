//! Boileau et al. (2015) benchmarks in SI units: the single pulse against
//! linear wave theory (arrival at L/(2 c0), peak ρ c0 Q_peak/A0, viscous
//! damping exp(-a x/c0) with a = K_R/(2 A0)); the common carotid and
//! upper thoracic aorta with their RCR outlets against the Windkessel's
//! exact mean relation and mass conservation; and the three cases with a
//! 3D reference (CCA, UTA, aortic bifurcation) against it, by the paper's
//! error measures, beside the six published 1D codes (the measures and the
//! alignment checked first on the benchmark's own FVM results).

#[path = "../../examples/common/boileau_reference.rs"]
mod boileau_reference;
#[path = "../../examples/common/boileau.rs"]
mod cases;

use std::path::PathBuf;

use bloodflow1d::prelude::*;
use bloodflow1d::solver::TimeSeries;
use bloodflow1d::solver::report::MMHG_PA;
use boileau_reference::{Line, Reference, SiteRecords};
use cases::Case;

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
    let case = cases::PULSE;
    let c0 = case.wave_speed();
    assert!((c0 - 6.17).abs() < 0.01, "c0 = {c0}");
    let (arrival, p_peak) = pulse_at_middle(case);
    let expected_arrival = 0.05 + case.length / (2.0 * c0);
    let expected_peak = case.density * c0 * cases::PULSE_PEAK / case.area();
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
    check_windkessel_case(cases::CCA);
}

#[test]
fn upper_thoracic_aorta_reaches_its_periodic_state() {
    check_windkessel_case(cases::UTA);
}

/// The copy of the benchmark's data that a clean clone has.
fn reference_dir() -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/boileau2015"
    ))
}

#[test]
fn the_measures_reproduce_the_fvm_column_from_the_fvm_files() {
    // the benchmark's FVM code's own results through our measures and the
    // published alignment: a test of both, not of this crate's solver
    let mut worst: f64 = 0.0;
    let mut count = 0;
    for reference in [
        boileau_reference::CCA,
        boileau_reference::UTA,
        boileau_reference::IBIF,
    ] {
        let lines = boileau_reference::compare_fvm(&reference, &reference_dir()).unwrap();
        for l in &lines {
            let published = l.published[3];
            eprintln!(
                "{} {}: {:.4} (Table: {published:.2})",
                reference.case, l.key, l.value
            );
            assert!(
                (l.value - published).abs() <= 0.02,
                "{} {}: {} against the FVM column's {published}",
                reference.case,
                l.key,
                l.value
            );
            worst = worst.max((l.value - published).abs());
            count += 1;
        }
    }
    eprintln!("{count} measures, worst |difference| {worst:.4} points");
    assert_eq!(count, 16 + 16 + 36);
}

/// The example's resolution and periodic tolerance (docs/validation.md §16:
/// the measures at two resolutions, and at a ten times smaller tolerance,
/// differ by less than 0.02 points).
const DEGREE: usize = 2;
const TOLERANCE_MMHG: f64 = 0.01;

fn criterion() -> PeriodicCriterion<f64> {
    PeriodicCriterion::default().tolerance(TOLERANCE_MMHG * MMHG_PA)
}

/// Every measure, rounded to the tables' two decimals, at most the largest
/// of the six codes' (0.005 points over it at most; the bound was
/// 0.05).
fn check_against_published(case: &str, lines: &[Line]) {
    assert!(!lines.is_empty());
    for l in lines {
        eprintln!(
            "{case} {}: {:.4} (six codes {:.2}-{:.2})",
            l.key,
            l.value,
            l.published_min(),
            l.published_max()
        );
    }
    for l in lines {
        assert!(
            l.value <= l.published_max() + 0.005,
            "{case} {}: {} above the six codes' largest {}",
            l.key,
            l.value,
            l.published_max()
        );
    }
}

/// Runs a single-vessel case to its periodic state and on by the phase (so
/// that the aligned 3D cycle lies inside the record); its comparison with
/// the 3D reference.
fn single_vessel_compared(
    case: Case,
    elements: usize,
    reference: &Reference,
) -> (Vec<Line>, Vec<boileau_reference::Aligned>) {
    let mut s = case
        .solver(
            ClassicalModel::new(case.vessel().unwrap()),
            DEGREE,
            elements,
        )
        .unwrap();
    s.add_standard_probes(1).unwrap();
    let report = s.run_periodic(criterion()).unwrap();
    assert!(report.periodic_distance.unwrap() < TOLERANCE_MMHG * MMHG_PA);
    let t = s.time();
    s.advance_to(t + reference.phase).unwrap();
    let records = SiteRecords {
        sites: &["in", "mid", "out"],
        probes: s.probes(),
        diastolic_radius: &[case.radius; 3],
    };
    boileau_reference::compare(reference, &reference_dir(), |site, q| {
        records.series(site.name, q)
    })
    .unwrap()
}

fn single_vessel_against_3d(case: Case, elements: usize, reference: Reference) {
    let (lines, _) = single_vessel_compared(case, elements, &reference);
    assert_eq!(lines.len(), 16);
    check_against_published(case.name, &lines);
}

#[test]
fn common_carotid_within_the_six_codes_errors_against_3d() {
    single_vessel_against_3d(cases::CCA, 12, boileau_reference::CCA);
}

#[test]
fn upper_thoracic_aorta_within_the_six_codes_errors_against_3d() {
    single_vessel_against_3d(cases::UTA, 24, boileau_reference::UTA);
}

#[test]
fn aortic_bifurcation_within_the_six_codes_errors_against_3d() {
    let (parent, daughter) = (cases::IBIF_PARENT, cases::IBIF_DAUGHTER);
    let settings = cases::BifurcationSettings {
        degree: DEGREE,
        elements: 6,
        ..Default::default()
    };
    let mut net = cases::bifurcation(parent, daughter, &settings).unwrap();
    net.add_probe(0, "aorta_mid", parent.length / 2.0, 1)
        .unwrap();
    net.add_probe(0, "aorta_end", parent.length, 1).unwrap();
    net.add_probe(1, "iliac_mid", daughter.length / 2.0, 1)
        .unwrap();
    let report = net.run_periodic(criterion()).unwrap();
    assert!(report.periodic_distance.unwrap() < TOLERANCE_MMHG * MMHG_PA);
    let reference = boileau_reference::IBIF;
    let t = net.time();
    net.advance_to(t + reference.phase).unwrap();
    let probes: Vec<TimeSeries<f64>> = net.probes().to_vec();
    let records = SiteRecords {
        sites: &["aorta_mid", "aorta_end", "iliac_mid"],
        probes: &probes,
        diastolic_radius: &[parent.radius, parent.radius, daughter.radius],
    };
    let (lines, _) = boileau_reference::compare(&reference, &reference_dir(), |site, q| {
        records.series(site.name, q)
    })
    .unwrap();
    assert_eq!(lines.len(), 36);
    check_against_published("ibif", &lines);
}

/// The RMS difference of the CCA's pressure difference dP from the
/// benchmark's FVM results over the aligned cycle, per cent, for `case`.
fn cca_dp_against_fvm(case: Case) -> f64 {
    let (_, cycles) = single_vessel_compared(case, 12, &boileau_reference::CCA);
    let dp = cycles
        .iter()
        .find(|c| c.quantity == boileau_reference::Quantity3d::Dp)
        .unwrap();
    boileau_reference::errors(dp.quantity, &dp.ours, dp.fvm.as_ref().unwrap())[0]
}

#[test]
fn the_benchmark_ran_the_cca_with_alpha_one_and_poiseuille_friction() {
    // the evidence for the case's alpha = 1 and zeta = 2 (docs/validation.md
    // §16): the FVM code's pressure difference along the vessel is matched
    // with them and missed with the profile's alpha or zeta = 9
    let ours = cca_dp_against_fvm(cases::CCA);
    let profile_alpha = cca_dp_against_fvm(Case {
        alpha: None,
        ..cases::CCA
    });
    let zeta_9 = cca_dp_against_fvm(Case {
        zeta: 9.0,
        ..cases::CCA
    });
    eprintln!(
        "CCA dP against the FVM, RMS %: alpha = 1, zeta = 2: {ours:.3}; alpha = 4/3: \
         {profile_alpha:.3}; zeta = 9: {zeta_9:.3}"
    );
    assert!(ours < 0.2, "{ours}");
    assert!(profile_alpha > 1.0, "{profile_alpha}");
    assert!(zeta_9 > 1.0, "{zeta_9}");
}
