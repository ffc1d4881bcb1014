//! Issue 3, kinematic reconstruction: u_r(0) = 0, u_r(R) = ∂R/∂t, the
//! continuity residual of the sampled field converges at second order,
//! straight-vessel steady flow has u_r = 0 and the closure's u_z, and the
//! VTK output reads back. Expected values are analytic.

use crate::common;

use bloodflow1d::prelude::*;
use bloodflow1d::radial::{FlowDivergence, KinematicReconstruction, RadialField, Section};
use std::f64::consts::PI;

type Extended = ExtendedModel<f64, PaperStenosis<f64>, SqrtAreaWall<f64>, PowerLawProfile<f64>>;

const GAMMA: f64 = 9.0;

/// A mass-conserving travelling wave: A = A0 (1 + ε sin(kz - ωt)),
/// Q = Q0 + A0 ε (ω/k) sin(kz - ωt), so ∂A/∂t + ∂Q/∂z = 0 exactly.
fn wave(z: f64, t: f64) -> Section<f64> {
    let (a0, eps, k, w, q0) = (0.1, 0.1, 2.0, 30.0, 2.0);
    let ph = k * z - w * t;
    Section {
        z,
        area: a0 * (1.0 + eps * ph.sin()),
        flow: q0 + a0 * eps * (w / k) * ph.sin(),
        area_z: a0 * eps * k * ph.cos(),
        flow_z: a0 * eps * w * ph.cos(),
        area_t: -a0 * eps * w * ph.cos(),
        reference_radius: (a0 / PI).sqrt(),
        reference_radius_z: 0.0,
    }
}

fn recon() -> KinematicReconstruction<PowerLawProfile<f64>> {
    KinematicReconstruction::new(PowerLawProfile::from_gamma(GAMMA).unwrap())
}

#[test]
fn wall_velocity_equals_dr_dt_for_a_mass_conserving_state() {
    for divergence in [FlowDivergence::Solution, FlowDivergence::MassEquation] {
        let r = recon().with_divergence(divergence);
        for i in 0..50 {
            let s = wave(0.1 * i as f64, 0.013);
            // ∂R/∂t of R = sqrt(A/π), differentiated by hand
            let expected = s.area_t / (2.0 * (PI * s.area).sqrt());
            let (_, ur) = r.velocity(&s, s.radius()).unwrap();
            assert!(
                (ur - expected).abs() <= 1e-10 * expected.abs().max(1e-300),
                "{divergence:?} z = {}: {ur} vs {expected}",
                s.z
            );
            assert_eq!(r.velocity(&s, 0.0).unwrap().1, 0.0);
        }
    }
}

/// In a pulsatile DG run the reconstruction moves the wall exactly as the
/// discrete mass equation does, and u_r vanishes on the axis.
#[test]
fn pulsatile_dg_state_moves_the_wall_consistently() {
    let mut s = pulsatile(0.5);
    let z: Vec<f64> = (0..=120).map(|i| 0.05 * i as f64).collect();
    let sections = s.sections(&z).unwrap();
    let r = recon();
    let mut moving = 0.0f64;
    for sec in &sections {
        let rt = sec.area_t / (2.0 * PI * (sec.area / PI).sqrt());
        moving = moving.max(rt.abs());
        let (_, wall) = r.velocity(sec, sec.radius()).unwrap();
        assert!(
            (wall - rt).abs() <= 1e-10 * rt.abs().max(1e-300),
            "z = {}",
            sec.z
        );
        assert_eq!(r.velocity(sec, 0.0).unwrap().1, 0.0);
    }
    assert!(
        moving > 1e-3,
        "the wall should be moving: max |dR/dt| = {moving}"
    );
}

/// max |(1/r) ∂r(r u_r) + ∂z u_z| over the interior of the sampled grid, by
/// central differences in the wall-following coordinates (z, ξ = r/R).
fn continuity_residual(f: &RadialField<f64>) -> f64 {
    let (nz, nr) = (f.nz, f.nr);
    let dz = f.z[1] - f.z[0];
    let dxi = 1.0 / (nr - 1) as f64;
    let mut worst = 0.0f64;
    for i in 1..nz - 1 {
        let radius = f.radius[i];
        let radius_z = (f.radius[i + 1] - f.radius[i - 1]) / (2.0 * dz);
        for j in 1..nr - 1 {
            let xi = j as f64 * dxi;
            let k = i * nr + j;
            let uz_xi = (f.axial[k + 1] - f.axial[k - 1]) / (2.0 * dxi);
            let uz_z =
                (f.axial[k + nr] - f.axial[k - nr]) / (2.0 * dz) - xi * radius_z / radius * uz_xi;
            let ur_xi = (f.radial[k + 1] - f.radial[k - 1]) / (2.0 * dxi);
            let div_r = (ur_xi + f.radial[k] / xi) / radius;
            worst = worst.max((div_r + uz_z).abs());
        }
    }
    worst
}

#[test]
fn continuity_residual_converges_at_second_order() {
    let r = recon();
    let field = |n: usize| {
        let sections: Vec<Section<f64>> = (0..=n)
            .map(|i| wave(3.0 * i as f64 / n as f64, 0.02))
            .collect();
        let p = vec![0.0; sections.len()];
        RadialField::from_sections(&r, &sections, &p, n / 2 + 1).unwrap()
    };
    let res: Vec<f64> = [40, 80, 160, 320]
        .iter()
        .map(|&n| continuity_residual(&field(n)))
        .collect();
    let scale = 2.0 / 0.1; // U / 1
    eprintln!("continuity residuals {res:?}");
    // pre-asymptotic on the coarsest grids (the γ = 9 profile bends sharply
    // near the wall); the finest pair must show the second order of the
    // central differences
    for w in res.windows(2) {
        assert!(w[1] < w[0], "residual must fall with refinement ({res:?})");
    }
    let order = (res[2] / res[3]).log2();
    assert!(order > 1.9, "observed order {order} ({res:?})");
    assert!(res[3] < 1e-3 * scale);
}

#[test]
fn steady_flow_in_a_straight_inviscid_vessel_is_parallel() {
    let vessel = Vessel::new(
        Uniform::new(5.0, 0.2).unwrap(),
        SqrtAreaWall::new(5e6, 0.0).unwrap(),
        PowerLawProfile::from_gamma(GAMMA).unwrap(),
        Fluid::new(1.05, 0.0).unwrap(),
    )
    .unwrap();
    let q = 1.5;
    let mut s = common::solvers::flow_builder(ExtendedModel::new(vessel), 20, 2, q)
        .initial_condition(InitialCondition::UniformFlow(q))
        .build()
        .unwrap();
    // the initial state is already the steady state; march a while to let
    // any discretisation transient show
    s.advance_to(0.2).unwrap();
    let z: Vec<f64> = (0..=50).map(|i| 0.1 * i as f64).collect();
    let sections = s.sections(&z).unwrap();
    let r = recon();
    for sec in &sections {
        let u = sec.flow / sec.area;
        for j in 0..=20 {
            let xi = j as f64 / 20.0;
            let (uz, ur) = r.velocity(sec, xi * sec.radius()).unwrap();
            let expected = (GAMMA + 2.0) / GAMMA * u * (1.0 - xi.powf(GAMMA));
            assert!((uz - expected).abs() <= 1e-12 * u, "u_z at z = {}", sec.z);
            assert!(ur.abs() <= 1e-10 * u, "u_r = {ur} at z = {}", sec.z);
        }
    }
}

/// Reads back the legacy VTK file: header, dimensions, points and data.
#[test]
fn vtk_output_reads_back() {
    let sections: Vec<Section<f64>> = (0..=6).map(|i| wave(0.5 * i as f64, 0.0)).collect();
    let p: Vec<f64> = (0..=6).map(|i| 100.0 * i as f64).collect();
    let f = RadialField::from_sections(&recon(), &sections, &p, 5).unwrap();
    let dir = std::env::temp_dir().join("bloodflow1d-radial-test");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("field.vtk");
    f.write_vtk(&path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "# vtk DataFile Version 3.0");
    assert_eq!(lines[2], "ASCII");
    assert_eq!(lines[3], "DATASET STRUCTURED_GRID");
    assert_eq!(lines[4], "DIMENSIONS 5 7 1");
    assert_eq!(lines[5], "POINTS 35 double");
    let nums = |l: &str| -> Vec<f64> { l.split_whitespace().map(|x| x.parse().unwrap()).collect() };
    for k in 0..35 {
        let (i, j) = (k / 5, k % 5);
        let pt = nums(lines[6 + k]);
        assert_eq!(pt, vec![sections[i].z, f.r[k], 0.0]);
        if j == 4 {
            assert_eq!(pt[1], sections[i].radius());
        }
    }
    assert_eq!(lines[41], "POINT_DATA 35");
    assert_eq!(lines[42], "VECTORS velocity double");
    for k in 0..35 {
        assert_eq!(nums(lines[43 + k]), vec![f.axial[k], f.radial[k], 0.0]);
    }
    assert_eq!(lines[78], "SCALARS pressure double 1");
    assert_eq!(lines[79], "LOOKUP_TABLE default");
    for k in 0..35 {
        assert_eq!(nums(lines[80 + k]), vec![p[k / 5]]);
    }
    assert_eq!(lines.len(), 115);
    // and the CSV
    let csv = dir.join("field.csv");
    f.write_csv(&csv).unwrap();
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut rows = text.lines();
    assert_eq!(rows.next(), Some("z,r,u_z,u_r"));
    assert_eq!(rows.count(), 35);
}

// ---------------------------------------------------------------------------
// Momentum-ODE reconstruction
// ---------------------------------------------------------------------------

use bloodflow1d::physics::closure::Closure;
use bloodflow1d::radial::MomentumReconstruction;

/// One classical RK4 step of y' = f(x, y) for two unknowns.
fn rk4_step(f: impl Fn(f64, [f64; 2]) -> [f64; 2], x: f64, h: f64, y: [f64; 2]) -> [f64; 2] {
    let k1 = f(x, y);
    let k2 = f(
        x + h / 2.0,
        [y[0] + h / 2.0 * k1[0], y[1] + h / 2.0 * k1[1]],
    );
    let k3 = f(
        x + h / 2.0,
        [y[0] + h / 2.0 * k2[0], y[1] + h / 2.0 * k2[1]],
    );
    let k4 = f(x + h, [y[0] + h * k3[0], y[1] + h * k3[1]]);
    [0, 1].map(|c| y[c] + h / 6.0 * (k1[c] + 2.0 * k2[c] + 2.0 * k3[c] + k4[c]))
}

/// The root of f by the secant method from c0, c1: stops when |f| <= tol,
/// when two values coincide, or after 60 iterations.
fn secant(f: impl Fn(f64) -> f64, mut c0: f64, mut c1: f64, tol: f64) -> f64 {
    let (mut f0, mut f1) = (f(c0), f(c1));
    for _ in 0..60 {
        if f1 == f0 || f1.abs() <= tol {
            break;
        }
        let c2 = c1 - f1 * (c1 - c0) / (f1 - f0);
        (c0, f0) = (c1, f1);
        c1 = c2;
        f1 = f(c1);
    }
    c1
}

/// Plug flow φ ≡ 1 (not no-slip, but it makes β constant for an analytic check).
#[derive(Debug, Clone, Copy)]
struct Plug;
impl Closure<f64> for Plug {
    fn alpha(&self) -> f64 {
        1.0
    }
    fn wall_shear_factor(&self) -> f64 {
        0.0
    }
    fn profile(&self, _xi: f64) -> f64 {
        1.0
    }
    fn profile_moment(&self, xi: f64) -> f64 {
        xi * xi / 2.0
    }
}

/// Modified Bessel function I1 by its power series.
fn bessel_i1(x: f64) -> f64 {
    let mut term = x / 2.0;
    let mut sum = term;
    for k in 1..60 {
        term *= (x / 2.0).powi(2) / (k as f64 * (k as f64 + 1.0));
        sum += term;
    }
    sum
}

fn section(radius: f64, velocity: f64, wall: f64, r0: f64, dr0: f64) -> Section<f64> {
    let area = PI * radius * radius;
    Section {
        z: 1.0,
        area,
        flow: velocity * area,
        area_z: 0.0,
        flow_z: 0.0,
        area_t: wall * 2.0 * PI * radius,
        reference_radius: r0,
        reference_radius_z: dr0,
    }
}

/// With a vanishing wall velocity amplitude the equation is linear,
/// ν (u'' + u'/r - u/r^2) = β' u, and u = w I1(k r)/I1(k R), k^2 = U ∂z ln R0/ν.
#[test]
fn momentum_ode_matches_the_bessel_solution_of_the_linear_problem() {
    let (radius, u, nu, r0, dr0) = (0.15, 40.0, 0.04, 0.15, 0.3);
    let w = 1e-9;
    let s = section(radius, u, w, r0, dr0);
    let k = (u * dr0 / r0 / nu).sqrt();
    let errors: Vec<f64> = [100, 200]
        .iter()
        .map(|&n| {
            let m = MomentumReconstruction::new(Plug, nu, 6.0)
                .unwrap()
                .with_intervals(n)
                .unwrap();
            let p = m.solve(&s).unwrap();
            p.r.iter()
                .zip(&p.radial)
                .map(|(r, ur)| (ur - w * bessel_i1(k * r) / bessel_i1(k * radius)).abs() / w)
                .fold(0.0, f64::max)
        })
        .collect();
    eprintln!("Bessel check: errors {errors:?}");
    assert!(errors[1] < 1e-4, "{errors:?}");
    assert!((errors[0] / errors[1]).log2() > 1.9, "{errors:?}");
}

/// The nonlinear, forced problem against an independent shooting
/// integration (RK4 from the axis with u ≈ c r, secant iteration on c) of
///
///   ν (u'' + u'/r - u/r^2) - u u' - u_z ∂z ln R0 u + s ν U ∂z ln R0/R = 0.
#[test]
fn momentum_ode_matches_shooting_for_the_nonlinear_problem() {
    let gamma = 9.0;
    let closure = PowerLawProfile::from_gamma(gamma).unwrap();
    let (radius, u, nu, r0, dr0) = (0.12, 50.0, 0.04, 0.12, -0.08);
    let w = 0.4; // w R/ν = 1.2: the u_r u_r' term matters
    let shear = gamma + 2.0;
    let s = section(radius, u, w, r0, dr0);
    let m = MomentumReconstruction::new(closure, nu, 6.0)
        .unwrap()
        .with_intervals(800)
        .unwrap();
    let p = m.solve(&s).unwrap();
    // shooting
    let uz = |r: f64| u * (gamma + 2.0) / gamma * (1.0 - (r / radius).powf(gamma));
    let rhs = |r: f64, y: [f64; 2]| -> [f64; 2] {
        let (v, dv) = (y[0], y[1]);
        [
            dv,
            -dv / r + v / (r * r) + (v * dv + uz(r) * dr0 / r0 * v) / nu
                - shear * u * dr0 / r0 / radius,
        ]
    };
    let shoot = |c: f64, record: bool| -> (f64, Vec<(f64, f64)>) {
        let steps = 40_000;
        let r_start = 1e-6 * radius;
        let h = (radius - r_start) / steps as f64;
        let mut r = r_start;
        let mut y = [c * r, c];
        let mut out = Vec::new();
        for _ in 0..steps {
            y = rk4_step(rhs, r, h, y);
            r += h;
            if record {
                out.push((r, y[0]));
            }
        }
        (y[0], out)
    };
    // start the secant from the axial slope of the finite-difference
    // solution (the problem can have several solutions; this picks the
    // same one, whose equation the shooting then checks independently)
    let slope = p.radial[1] / p.r[1];
    let c1 = secant(|c| shoot(c, false).0 - w, slope, 1.01 * slope, 1e-14 * w);
    let (_, path) = shoot(c1, true);
    let peak = path.iter().fold(0.0f64, |m, x| m.max(x.1.abs()));
    let mut worst = 0.0f64;
    for (r, ur) in p.r.iter().zip(&p.radial).skip(1) {
        // nearest shooting point (the shooting grid is 50x finer)
        let i = path.partition_point(|(x, _)| x < r).min(path.len() - 1);
        worst = worst.max((ur - path[i].1).abs() / peak);
    }
    eprintln!(
        "nonlinear check: max difference {worst:e} of max |u_r| = {peak:.4}, Newton iterations {}",
        p.iterations
    );
    // the forcing dominates the wall motion
    assert!(peak > 2.0 * w, "{peak}");
    assert!(worst < 1e-4, "{worst}");
    assert!(
        p.iterations >= 2,
        "a nonlinear problem needs more than one Newton step"
    );
}

fn pulsatile_sections(severity: f64) -> Vec<Section<f64>> {
    let z: Vec<f64> = (0..=60).map(|i| 0.1 * i as f64).collect();
    pulsatile(severity).sections(&z).unwrap()
}

/// The paper's stenosis under a sinusoidal inflow (mean 22.5 cm/s, 50 %,
/// period 0.01 s) on 40 x P3, at t = 0.0123.
fn pulsatile(severity: f64) -> Solver<f64, Extended> {
    let inflow = common::cases::sinusoidal_inflow(0.5, 0.01);
    let model = ExtendedModel::new(common::cases::stenosis(severity, GAMMA));
    let mut s = common::solvers::flow_builder(model, 40, 3, inflow)
        .build()
        .unwrap();
    s.advance_to(0.0123).unwrap();
    s
}

/// Zeros of the Bessel function J1: where -β passes j_{1,k}^2 the
/// linearised radial operator of the momentum ODE is singular.
const J1_ZEROS: [f64; 2] = [3.831_705_970_207_512, 7.015_586_669_815_619];

/// The steady states of the paper's three cases (Newton, 100 x P5).
fn steady_sections(severity: f64, z: &[f64]) -> Vec<Section<f64>> {
    let mut s = common::solvers::paper_solver(
        ExtendedModel::new(common::cases::stenosis(severity, GAMMA)),
        100,
        5,
    );
    SteadySolver::default().solve(&mut s).unwrap();
    s.sections(z).unwrap()
}

const SEVERITIES: [f64; 3] = [1.0 - 0.1394 / 0.18, 0.4, 0.5];

/// On the paper's geometries, steady and pulsatile: every section either
/// converges (residual <= 1e-12 within 10 iterations, u_r(0) = 0,
/// u_r(R) = dR/dt) or, near a resonance of the linearised operator, returns
/// the typed resonance error; Newton never fails otherwise. The forced
/// equation gives a non-trivial steady profile where the lumen changes.
#[test]
fn momentum_ode_on_the_paper_cases() {
    let m = MomentumReconstruction::new(PowerLawProfile::from_gamma(GAMMA).unwrap(), 0.04, 6.0)
        .unwrap()
        .with_newton(1e-12, 10)
        .unwrap();
    let z: Vec<f64> = (0..=300).map(|i| 0.02 * i as f64).collect();
    let (mut converged, mut resonant, mut worst_iterations) = (0, 0, 0);
    let mut classify = |s: &Section<f64>| match m.solve(s) {
        Ok(p) => {
            assert!(
                p.residual <= 1e-12 && p.iterations <= 10,
                "z = {}: {p:?}",
                s.z
            );
            assert_eq!(p.radial[0], 0.0);
            let wall = *p.radial.last().unwrap();
            let rt = s.wall_velocity();
            assert!((wall - rt).abs() <= 1e-12 * rt.abs().max(1e-300));
            assert!(p.resonance_margin >= 0.02);
            worst_iterations = worst_iterations.max(p.iterations);
            converged += 1;
        }
        Err(Error::RadialResonance { margin, mode, .. }) => {
            assert!(margin < 0.02 && mode >= 1, "z = {}", s.z);
            resonant += 1;
        }
        Err(e) => panic!("z = {}: {e}", s.z),
    };
    for severity in SEVERITIES {
        for s in steady_sections(severity, &z) {
            classify(&s);
        }
        for s in pulsatile_sections(severity) {
            classify(&s);
        }
    }
    eprintln!(
        "paper cases, steady and pulsatile: {converged} sections converged (at most \
         {worst_iterations} iterations), {resonant} at a resonance"
    );
    assert!(
        converged >= 1070 && resonant <= 20,
        "{converged} {resonant}"
    );
    // the 50 % case at the paper's probe lines: a real radial flow, inward
    // upstream of the throat and outward downstream
    let probes = steady_sections(0.5, &[2.16, 2.82]);
    let peak = |s: &Section<f64>| {
        let p = m.solve(s).unwrap();
        p.radial
            .iter()
            .fold(0.0f64, |a, &v| if v.abs() > a.abs() { v } else { a })
    };
    let (up, down) = (peak(&probes[0]), peak(&probes[1]));
    eprintln!("50 %: max |u_r| {up:.3} cm/s at z = 2.16, {down:.3} cm/s at z = 2.82");
    assert!(up < -0.1 && down > 0.1, "{up} {down}");
}

/// With a plug profile (no forcing: its wall shear is zero) and a small
/// wall velocity the problem is linear with constant β = -k^2: the solver
/// refuses exactly around the Bessel resonances k = j_{1,1}, j_{1,2} and
/// names them, and solves on either side.
#[test]
fn momentum_ode_reports_the_bessel_resonances() {
    let (radius, u, nu, r0) = (0.15, 40.0, 0.04, 0.15);
    let m = MomentumReconstruction::new(Plug, nu, 6.0).unwrap();
    // β = R^2 U ∂z ln R0/ν = -k^2
    let section_for = |k: f64| {
        let dln = -k * k * nu / (radius * radius * u);
        section(radius, u, 1e-6, r0, dln * r0)
    };
    for (mode, zero) in J1_ZEROS.iter().enumerate() {
        match m.solve(&section_for(*zero)) {
            Err(Error::RadialResonance {
                mode: named,
                margin,
                beta_axis,
                ..
            }) => {
                eprintln!(
                    "k = j_1,{}: resonance {named}, margin {margin:.1e}, beta(0) {beta_axis:.3}",
                    mode + 1
                );
                assert_eq!(named, mode + 1);
                assert!(margin < 1e-3);
                assert!((beta_axis + zero * zero).abs() < 1e-9 * zero * zero);
            }
            other => panic!("k = {zero}: expected a resonance, got {other:?}"),
        }
        for (factor, passed) in [(0.9, mode), (1.1, mode + 1)] {
            let p = m.solve(&section_for(factor * zero)).unwrap();
            assert_eq!(p.resonances_passed, passed, "k = {factor} j_1,{}", mode + 1);
            assert!(p.resonance_margin > 0.02);
        }
    }
}

/// Second-order convergence under r-grid refinement.
#[test]
fn momentum_ode_converges_with_the_r_grid() {
    let sections = pulsatile_sections(0.5);
    let s = sections
        .iter()
        .max_by(|a, b| a.wall_velocity().abs().total_cmp(&b.wall_velocity().abs()))
        .unwrap();
    let solve = |n: usize| {
        MomentumReconstruction::new(PowerLawProfile::from_gamma(GAMMA).unwrap(), 0.04, 6.0)
            .unwrap()
            .with_intervals(n)
            .unwrap()
            .solve(s)
            .unwrap()
    };
    let fine = solve(1600);
    let errs: Vec<f64> = [50, 100, 200, 400]
        .iter()
        .map(|&n| {
            let p = solve(n);
            let step = 1600 / n;
            p.radial
                .iter()
                .enumerate()
                .map(|(j, u)| (u - fine.radial[j * step]).abs())
                .fold(0.0, f64::max)
        })
        .collect();
    eprintln!("r-grid study at z = {}: errors {errs:?}", s.z);
    for w in errs.windows(2) {
        assert!((w[0] / w[1]).log2() > 1.8, "{errs:?}");
    }
}

/// The same section in CGS and SI gives the same profile after conversion.
#[test]
fn momentum_ode_is_unit_independent() {
    let solve = |len: f64| {
        // a gently converging section, below the Bessel resonance of the
        // linearised operator (see newton_converges_on_the_paper_cases)
        let s = section(0.13 * len, 45.0 * len, 0.2 * len, 0.13 * len, -0.05);
        MomentumReconstruction::new(
            PowerLawProfile::from_gamma(GAMMA).unwrap(),
            0.04 * len * len,
            6.0 * len,
        )
        .unwrap()
        .solve(&s)
        .unwrap()
    };
    let (cgs, si) = (solve(1.0), solve(0.01));
    let scale = cgs.radial.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for (a, b) in cgs.radial.iter().zip(&si.radial) {
        assert!((a * 0.01 - b).abs() <= 1e-9 * scale * 0.01);
    }
}

// ---------------------------------------------------------------------------
// The paper code's ODE
// ---------------------------------------------------------------------------

use bloodflow1d::radial::{PaperCodeReconstruction, Reconstruction};

/// An independent integration of the ODE of the paper's MATLAB code,
/// written from the code: for x in [1e-4, R], y(1e-4) = 0, y(R) = 0,
///
///   y'' = (y Re/U_r - R0/x) y' + (2 y Re u_z (1 - x^2/R^2)/(R0 U_r)
///         - 4 u_z/R) R0' - R0 y/x^2,
///
/// Re = 0.1, u_z = 1.5 U, U_r = 1.5 U R0/L, u_r = U_r y. Classical RK4 in x
/// on a geometric grid (the solution has a layer of width x0 at the start),
/// secant iteration on y'(x0). Returns u_r at the given radii (0 below x0).
fn paper_code_by_shooting(s: &Section<f64>, radii: &[f64]) -> Vec<f64> {
    let (x0, re, length) = (1e-4, 0.1, 6.0);
    let radius = s.radius();
    let u = s.velocity();
    let (r0, dr0) = (s.reference_radius, s.reference_radius_z);
    let (uz, ur) = (1.5 * u, 1.5 * u * r0 / length);
    let rhs = |x: f64, y: [f64; 2]| -> [f64; 2] {
        [
            y[1],
            (y[0] * re / ur - r0 / x) * y[1]
                + (2.0 * y[0] * re * uz * (1.0 - x * x / (radius * radius)) / (r0 * ur)
                    - 4.0 * uz / radius)
                    * dr0
                - r0 * y[0] / (x * x),
        ]
    };
    let steps = 40_000;
    let q = (radius / x0).powf(1.0 / steps as f64);
    let shoot = |slope: f64| -> Vec<(f64, [f64; 2])> {
        let mut x = x0;
        let mut y = [0.0, slope];
        let mut path = vec![(x, y)];
        for i in 0..steps {
            let next = if i == steps - 1 { radius } else { x * q };
            let h = next - x;
            y = rk4_step(rhs, x, h, y);
            x = next;
            path.push((x, y));
        }
        path
    };
    let end = |slope: f64| shoot(slope).last().unwrap().1[0];
    let path = shoot(secant(end, 0.0, 1.0, 1e-15));
    radii
        .iter()
        .map(|&r| {
            if r < x0 {
                return 0.0;
            }
            // cubic Hermite between the two grid points around r
            let i = path
                .partition_point(|(x, _)| *x < r)
                .clamp(1, path.len() - 1);
            let ((xa, ya), (xb, yb)) = (path[i - 1], path[i]);
            let h = xb - xa;
            let t = (r - xa) / h;
            let (h00, h10) = (
                2.0 * t.powi(3) - 3.0 * t * t + 1.0,
                t.powi(3) - 2.0 * t * t + t,
            );
            let (h01, h11) = (-2.0 * t.powi(3) + 3.0 * t * t, t.powi(3) - t * t);
            ur * (h00 * ya[0] + h10 * h * ya[1] + h01 * yb[0] + h11 * h * yb[1])
        })
        .collect()
}

/// The paper-code variant equals the independent integration of the same
/// ODE to 1e-6 (of the profile's maximum) at the paper's probe lines of all
/// three cases, on the example's steady states (Newton, 100 x P5).
#[test]
fn paper_code_variant_matches_an_independent_integration() {
    let code =
        PaperCodeReconstruction::new(PowerLawProfile::from_gamma(GAMMA).unwrap(), 6.0).unwrap();
    for severity in SEVERITIES {
        for s in steady_sections(severity, &[2.16, 2.82]) {
            let radii: Vec<f64> = (0..=50).map(|j| s.radius() * j as f64 / 50.0).collect();
            let ours = code.profile(&s, &radii).unwrap().radial;
            let reference = paper_code_by_shooting(&s, &radii);
            let peak = reference.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let worst = ours
                .iter()
                .zip(&reference)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            eprintln!(
                "paper code, severity {severity:.3}, z = {}: max |u_r| {peak:.4} cm/s, \
                 difference {:.1e} of it",
                s.z,
                worst / peak
            );
            assert!(peak > 0.1 && worst <= 1e-6 * peak, "{worst:e} of {peak}");
        }
    }
}
