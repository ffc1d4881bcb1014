//! Acceptance 5: a small pulse in a uniform inviscid vessel arrives at L/c0
//! (within 1 %) with the amplitude of linear theory, p = ρ c0 Q/A0 (within
//! 1 %), and the non-reflecting outlet reflects less than 1 % of it.
//!
//! Expected values are those of linear acoustics in a tube,
//! c0^2 = G √A0/(2ρ) for the square-root law, not the solver's output.

use bloodflow1d::prelude::*;

const L: f64 = 20.0;
const R0: f64 = 0.5;
const RHO: f64 = 1.06;
const C0: f64 = 500.0;
const T0: f64 = 0.012;
const TAU: f64 = 0.003;

#[test]
fn pulse_travels_at_c0_with_linear_amplitude_and_no_reflection() {
    let pi = std::f64::consts::PI;
    let a0 = pi * R0 * R0;
    let g = 2.0 * RHO * C0 * C0 / a0.sqrt();
    let q_peak = 1e-3 * C0 * a0;
    let vessel = Vessel::new(
        Uniform::new(L, R0).unwrap(),
        SqrtAreaWall::new(g, 0.0).unwrap(),
        PowerLawProfile::from_gamma(9.0).unwrap(),
        Fluid::new(RHO, 0.0).unwrap(),
    )
    .unwrap();
    let mut s = SolverBuilder::new(ClassicalModel::new(vessel))
        .elements(100)
        .degree(3)
        .inlet(BoundaryCondition::flow(Waveform::function(
            move |t: f64| q_peak * (-((t - T0) / TAU).powi(2)).exp(),
        )))
        .outlet(BoundaryCondition::NonReflecting)
        .build()
        .unwrap();
    let travel = L / C0;
    let t_end = T0 + 2.0 * travel;
    let mut outlet = Vec::new();
    let mut middle = Vec::new();
    while s.time() < t_end {
        s.step().unwrap();
        outlet.push((s.time(), s.evaluate(L).unwrap().pressure));
        middle.push((s.time(), s.evaluate(0.5 * L).unwrap().pressure));
    }
    // peak time at the outlet by a parabola through the three largest samples
    let i = (1..outlet.len() - 1)
        .max_by(|&a, &b| outlet[a].1.total_cmp(&outlet[b].1))
        .unwrap();
    let (t1, p1) = outlet[i - 1];
    let (t2, p2) = outlet[i];
    let (t3, p3) = outlet[i + 1];
    let denom = (t1 - t2) * (t1 - t3) * (t2 - t3);
    let a = (t3 * (p2 - p1) + t2 * (p1 - p3) + t1 * (p3 - p2)) / denom;
    let b = (t3 * t3 * (p1 - p2) + t2 * t2 * (p3 - p1) + t1 * t1 * (p2 - p3)) / denom;
    let t_peak = -b / (2.0 * a);
    let arrival = t_peak - T0;
    let expected_amplitude = RHO * C0 * q_peak / a0;
    let peak = p2.max(p1).max(p3);
    eprintln!(
        "arrival {arrival:.6e} (L/c0 = {travel:.6e}), amplitude {peak:.6e} (linear {expected_amplitude:.6e})"
    );
    assert!(
        (arrival - travel).abs() < 0.01 * travel,
        "arrival {arrival}"
    );
    assert!(
        (peak - expected_amplitude).abs() < 0.01 * expected_amplitude,
        "amplitude {peak}"
    );
    // The incident pulse passes the middle at T0 + travel/2; a reflection from
    // the outlet would pass it again around T0 + 1.5 travel.
    let incident = middle.iter().map(|x| x.1.abs()).fold(0.0, f64::max);
    let reflected = middle
        .iter()
        .filter(|(t, _)| *t > T0 + 0.5 * travel + 4.0 * TAU)
        .map(|x| x.1.abs())
        .fold(0.0, f64::max);
    eprintln!(
        "reflection {:.3e} of incident {incident:.6e}",
        reflected / incident
    );
    assert!(
        reflected < 0.01 * incident,
        "reflected {reflected} of {incident}"
    );
    assert!((incident - expected_amplitude).abs() < 0.01 * expected_amplitude);
}

fn uniform_vessel(
    nu: f64,
    external_pressure: f64,
) -> bloodflow1d::physics::vessel::Vessel<f64, Uniform<f64>, SqrtAreaWall<f64>, PowerLawProfile<f64>>
{
    let a0 = std::f64::consts::PI * R0 * R0;
    let g = 2.0 * RHO * C0 * C0 / a0.sqrt();
    Vessel::new(
        Uniform::new(L, R0).unwrap(),
        SqrtAreaWall::new(g, external_pressure).unwrap(),
        PowerLawProfile::from_gamma(9.0).unwrap(),
        Fluid::new(RHO, nu).unwrap(),
    )
    .unwrap()
}

/// A steady uniform flow (inviscid, so that it is an exact steady state)
/// passes through the absorbing outlet unchanged: its reference is the
/// state at the outlet at t = 0. An outlet that absorbs about the rest
/// state instead lets a wave in that moves the vessel to another state (the
/// inlet keeps Q, the pressure rises).
#[test]
fn steady_mean_flow_passes_through_the_absorbing_outlet() {
    let a0 = std::f64::consts::PI * R0 * R0;
    let q0 = 0.05 * C0 * a0; // 5 % of the wave speed
    let p_ext = 1.0e4;
    let run = |outlet: BoundaryCondition<f64>| {
        let mut s = SolverBuilder::new(ClassicalModel::new(uniform_vessel(0.0, p_ext)))
            .elements(40)
            .degree(2)
            .initial_condition(InitialCondition::UniformFlow(q0))
            .inlet(BoundaryCondition::flow(q0))
            .outlet(outlet)
            .build()
            .unwrap();
        s.advance_steps(10_000).unwrap();
        let (mut dq, mut dp) = (0.0f64, 0.0f64);
        for i in 0..=80 {
            let x = s.evaluate(L * i as f64 / 80.0).unwrap();
            dq = dq.max((x.flow - q0).abs() / q0);
            dp = dp.max((x.pressure - p_ext).abs() / p_ext);
        }
        (dq, dp)
    };
    let (dq, dp) = run(BoundaryCondition::non_reflecting());
    eprintln!("mean flow through the absorbing outlet: max rel. change Q {dq:e}, p {dp:e}");
    assert!(dq <= 1e-10 && dp <= 1e-10, "{dq:e} {dp:e}");
    let (dq_rest, dp_rest) = run(BoundaryCondition::non_reflecting_about(a0, 0.0));
    eprintln!("about the rest state instead: Q {dq_rest:e}, p {dp_rest:e}");
    assert!(dp_rest > 1e-2, "{dq_rest:e} {dp_rest:e}");
}

/// A small pulse riding on a mean flow leaves through the absorbing outlet
/// with a reflection below 1e-3 of its amplitude.
#[test]
fn pulse_on_a_mean_flow_leaves_without_reflection() {
    let pi = std::f64::consts::PI;
    let a0 = pi * R0 * R0;
    let q0 = 0.05 * C0 * a0;
    let q_peak = 1e-3 * C0 * a0;
    let p_ext = 1.0e4;
    let mut s = SolverBuilder::new(ClassicalModel::new(uniform_vessel(0.0, p_ext)))
        .elements(100)
        .degree(3)
        .initial_condition(InitialCondition::UniformFlow(q0))
        .inlet(BoundaryCondition::flow(Waveform::function(
            move |t: f64| q0 + q_peak * (-((t - T0) / TAU).powi(2)).exp(),
        )))
        .outlet(BoundaryCondition::non_reflecting())
        .build()
        .unwrap();
    // the incident wave travels at about c0 + U, the reflection back at c0 - U
    let u0 = q0 / a0;
    let (out, back) = (L / (C0 + u0), 0.5 * L / (C0 - u0));
    let t_end = T0 + out + back + 6.0 * TAU;
    let mut middle = Vec::new();
    while s.time() < t_end {
        s.step().unwrap();
        middle.push((s.time(), s.evaluate(0.5 * L).unwrap().pressure - p_ext));
    }
    let incident = middle.iter().map(|x| x.1.abs()).fold(0.0, f64::max);
    let reflected = middle
        .iter()
        .filter(|(t, _)| *t > T0 + 0.5 * L / (C0 + u0) + 4.0 * TAU)
        .map(|x| x.1.abs())
        .fold(0.0, f64::max);
    eprintln!(
        "pulse on a mean flow: reflection {:.3e} of incident {incident:.6e}",
        reflected / incident
    );
    assert!(incident > 0.5 * RHO * C0 * q_peak / a0);
    assert!(reflected < 1e-3 * incident, "{reflected:e} of {incident:e}");
}
