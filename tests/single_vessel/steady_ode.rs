//! Acceptance 2: the time-marched steady state of the paper's 50 % case
//! (γ = 2 and γ = 9, both models) matches an independent integration of the
//! steady ODE.
//!
//! Steady flow has Q constant. The momentum equation of SPEC section 4 then
//! gives (the α_c' terms of flux and source cancel)
//!
//!   A_z [c^2 - a U^2 - σ s ν U ∂z ln R0] = -K_R U + (G/ρ) A √π R0'
//!                                          - σ s ν Q ∂z^2 ln R0,
//!
//! with c^2 = G √A/(2ρ), a = α + e α_c, e = 1 for the extended model and 0
//! for the classical one, and σ the sign of p2 in p = p1 + σ p2 (1 for the
//! paper's extended model, -1 with the consistent wall traction, 0 for the
//! classical model). It is integrated here from the outlet (p = 0) towards
//! the inlet with RK4 and 120 000 steps. Everything below is written from
//! the SPEC formulas and docs/theory.md, not from the library.

use bloodflow1d::prelude::*;

use crate::common;

use common::cases::{E, H, LENGTH as L, NU, PEAK_VELOCITY, RHO, RMAX, SIGMA, stenosis};

const SEVERITY: f64 = 0.5;

/// R0, R0', R0'' of the paper's stenosis (derivatives by hand).
fn geometry(z: f64) -> (f64, f64, f64) {
    let d = z - 2.5;
    let e1 = (-0.5 * d * d).exp();
    let g = z - 3.4 + 0.95 * e1;
    let g1 = 1.0 - 0.95 * d * e1;
    let g2 = -0.95 * e1 * (1.0 - d * d);
    let b = (-50.0 * g.powi(4)).exp();
    let b1 = -200.0 * g.powi(3) * g1 * b;
    let b2 =
        (-600.0 * g * g * g1 * g1 - 200.0 * g.powi(3) * g2) * b + (-200.0 * g.powi(3) * g1) * b1;
    (
        RMAX * (1.0 - SEVERITY * b),
        -RMAX * SEVERITY * b1,
        -RMAX * SEVERITY * b2,
    )
}

/// Q of a Poiseuille profile with the given peak velocity.
fn inflow() -> f64 {
    std::f64::consts::PI * RMAX * RMAX * PEAK_VELOCITY / 2.0
}

struct Reference {
    z: Vec<f64>,
    velocity: Vec<f64>,
    pressure: Vec<f64>,
}

/// The model the reference is written for.
#[derive(Clone, Copy)]
enum Kind {
    Classical,
    /// The paper's extended model, p = p1 + p2.
    Extended,
    /// The extended model with the consistent wall traction, p = p1 - p2.
    ExtendedConsistent,
}

/// max |U - U_ref|/U_ref and max |p - p_ref|/dp at every 200th ODE node
/// (601 points 0.01 apart).
fn errors<M: Model<f64>>(solver: &Solver<f64, M>, r: &Reference, dp: f64) -> (f64, f64) {
    let (mut eu, mut ep) = (0.0f64, 0.0f64);
    for i in (0..r.z.len()).step_by(200) {
        let s = solver.evaluate(r.z[i]).unwrap();
        eu = eu.max((s.velocity - r.velocity[i]).abs() / r.velocity[i]);
        ep = ep.max((s.pressure - r.pressure[i]).abs() / dp);
    }
    (eu, ep)
}

fn reference(gamma: f64, kind: Kind) -> Reference {
    let pi = std::f64::consts::PI;
    let g_stiff = H * E / ((1.0 - SIGMA * SIGMA) * RMAX * RMAX) / pi.sqrt();
    let alpha = (gamma + 2.0) / (gamma + 1.0);
    let s = gamma + 2.0;
    let k_r = 2.0 * pi * s * NU;
    let q = inflow();
    let (ext, sigma) = match kind {
        Kind::Classical => (0.0, 0.0),
        Kind::Extended => (1.0, 1.0),
        Kind::ExtendedConsistent => (1.0, -1.0),
    };
    let rhs = |z: f64, a: f64| {
        let (r0, r1, r2) = geometry(z);
        let dln = r1 / r0;
        let d2ln = r2 / r0 - dln * dln;
        let alpha_c = -2.0 / 35.0 * r1 * r1;
        let coef = alpha + ext * alpha_c;
        let u = q / a;
        let c2 = g_stiff * a.sqrt() / (2.0 * RHO);
        let num = -k_r * u + g_stiff / RHO * a * pi.sqrt() * r1 - sigma * s * NU * q * d2ln;
        let den = c2 - coef * u * u - sigma * s * NU * u * dln;
        num / den
    };
    let pressure = |z: f64, a: f64| {
        let (r0, r1, _) = geometry(z);
        g_stiff * (a.sqrt() - pi.sqrt() * r0) + sigma * s * RHO * NU * (q / a) * (r1 / r0)
    };
    // Outlet: p(A, Q) = 0, solved by Newton (p is monotone in A).
    let mut a = pi * geometry(L).0.powi(2);
    for _ in 0..50 {
        let h = 1e-7 * a;
        let dp = (pressure(L, a + h) - pressure(L, a - h)) / (2.0 * h);
        a -= pressure(L, a) / dp;
    }
    let n = 120_000;
    let dz = L / n as f64;
    let mut zs = vec![L];
    let mut areas = vec![a];
    let mut z = L;
    for _ in 0..n {
        let h = -dz;
        let k1 = rhs(z, a);
        let k2 = rhs(z + 0.5 * h, a + 0.5 * h * k1);
        let k3 = rhs(z + 0.5 * h, a + 0.5 * h * k2);
        let k4 = rhs(z + h, a + h * k3);
        a += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        z += h;
        zs.push(z.max(0.0));
        areas.push(a);
    }
    zs.reverse();
    areas.reverse();
    Reference {
        velocity: areas.iter().map(|a| q / a).collect(),
        pressure: zs
            .iter()
            .zip(&areas)
            .map(|(z, a)| pressure(*z, *a))
            .collect(),
        z: zs,
    }
}

fn compare<M: Model<f64> + Clone>(model: M, gamma: f64, kind: Kind) -> f64 {
    let newton_model = model.clone();
    let mut solver = common::solvers::paper_builder(model, 100, 5)
        .initial_condition(InitialCondition::UniformFlow(inflow()))
        .build()
        .unwrap();
    let report = solver
        .run_to_steady(SteadyCriterion::default().tolerance(1e-6).max_time(10.0))
        .unwrap();
    let r = reference(gamma, kind);
    let dp = r.pressure[0] - r.pressure[r.pressure.len() - 1];
    let (eu, ep) = errors(&solver, &r, dp);
    eprintln!(
        "{} gamma={gamma}: t={:.3} steps={} residual={:.2e}; max rel err U {eu:.2e}, p/dp {ep:.2e}, p(0)={:.4}",
        solver.model().name(),
        report.t,
        report.steps,
        report.residual.unwrap_or(f64::NAN),
        r.pressure[0]
    );
    assert!(eu <= 1e-4, "velocity error {eu:e}");
    assert!(ep <= 1e-3, "pressure error {ep:e} of p(0) - p(L)");

    // The Newton steady solver from the paper's initial state (rest), same
    // resolution, same reference.
    let mut newton = common::solvers::paper_solver(newton_model, 100, 5);
    let nr = SteadySolver::with_tolerance(1e-8)
        .unwrap()
        .solve(&mut newton)
        .unwrap();
    let (nu_err, np_err) = errors(&newton, &r, dp);
    eprintln!(
        "  Newton: {} iterations, {:.1} ms, residual {:.1e}; max rel err U {nu_err:.2e}, p/dp {np_err:.2e}",
        nr.iterations,
        nr.wall.as_secs_f64() * 1e3,
        nr.residual
    );
    assert!(nu_err <= 1e-4, "Newton velocity error {nu_err:e}");
    assert!(np_err <= 1e-3, "Newton pressure error {np_err:e}");
    r.pressure[0]
}

#[test]
fn classical_steady_state_matches_ode_gamma_2() {
    compare(
        ClassicalModel::new(stenosis(SEVERITY, 2.0)),
        2.0,
        Kind::Classical,
    );
}

#[test]
fn classical_steady_state_matches_ode_gamma_9() {
    compare(
        ClassicalModel::new(stenosis(SEVERITY, 9.0)),
        9.0,
        Kind::Classical,
    );
}

#[test]
fn extended_steady_state_matches_ode_gamma_2() {
    compare(
        ExtendedModel::new(stenosis(SEVERITY, 2.0)),
        2.0,
        Kind::Extended,
    );
}

#[test]
fn extended_steady_state_matches_ode_gamma_9() {
    compare(
        ExtendedModel::new(stenosis(SEVERITY, 9.0)),
        9.0,
        Kind::Extended,
    );
}

/// The consistent wall traction flips the sign of p2: the steady state
/// matches the reference ODE with the flipped sign. The total pressure p,
/// which the momentum balance fixes, barely moves; the elastic pressure p1
/// (what the wall carries, hence the area) moves by about 2 p2 where the
/// lumen changes.
#[test]
fn consistent_wall_traction_matches_ode_gamma_9() {
    compare(
        ExtendedModel::new(stenosis(SEVERITY, 9.0)).with_wall_traction(WallTraction::Consistent),
        9.0,
        Kind::ExtendedConsistent,
    );
    let (paper, consistent) = (
        reference(9.0, Kind::Extended),
        reference(9.0, Kind::ExtendedConsistent),
    );
    let pi = std::f64::consts::PI;
    let g_stiff = H * E / ((1.0 - SIGMA * SIGMA) * RMAX * RMAX) / pi.sqrt();
    let elastic = |r: &Reference, i: usize| {
        let a = inflow() / r.velocity[i];
        g_stiff * (a.sqrt() - pi.sqrt() * geometry(r.z[i]).0)
    };
    // p2 = s ρ ν U ∂z ln R0 along the paper model's reference state
    let s = 11.0;
    let (mut p2_max, mut dp_max, mut dp1_max) = (0.0f64, 0.0f64, 0.0f64);
    for i in (0..paper.z.len()).step_by(20) {
        let (r0, r1, _) = geometry(paper.z[i]);
        p2_max = p2_max.max((s * RHO * NU * paper.velocity[i] * r1 / r0).abs());
        dp_max = dp_max.max((paper.pressure[i] - consistent.pressure[i]).abs());
        dp1_max = dp1_max.max((elastic(&paper, i) - elastic(&consistent, i)).abs());
    }
    eprintln!(
        "p(0): paper {:.4}, consistent {:.4}; max |p2| {p2_max:.2}; max difference of p \
         {dp_max:.2}, of p1 {dp1_max:.2}",
        paper.pressure[0], consistent.pressure[0]
    );
    assert!(
        (dp1_max / (2.0 * p2_max) - 1.0).abs() < 0.1,
        "{dp1_max} vs 2 x {p2_max}"
    );
    assert!(dp_max < 0.05 * dp1_max, "{dp_max} vs {dp1_max}");
    assert!(p2_max > 50.0 && p2_max < 150.0, "{p2_max}");
}
