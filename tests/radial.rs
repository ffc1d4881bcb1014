//! Issue 3, kinematic reconstruction: u_r(0) = 0, u_r(R) = ∂R/∂t, the
//! continuity residual of the sampled field converges at second order,
//! straight-vessel steady flow has u_r = 0 and the closure's u_z, and the
//! VTK output reads back. Expected values are analytic.

mod common;

use bloodflow1d::prelude::*;
use bloodflow1d::radial::{FlowDivergence, KinematicReconstruction, RadialField, Section};
use std::f64::consts::PI;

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
    let q0 = PI * 0.18f64.powi(2) * 22.5;
    let mut s = SolverBuilder::new(ExtendedModel::new(common::cases::stenosis(0.5, GAMMA)))
        .elements(40)
        .degree(3)
        .inlet(BoundaryCondition::flow(Waveform::function(
            move |t: f64| q0 * (1.0 + 0.5 * (2.0 * PI * t / 0.01).sin()),
        )))
        .outlet(BoundaryCondition::pressure(0.0))
        .build()
        .unwrap();
    s.advance_to(0.0123).unwrap();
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
    let mut s = SolverBuilder::new(ExtendedModel::new(vessel))
        .elements(20)
        .degree(2)
        .initial_condition(InitialCondition::UniformFlow(q))
        .inlet(BoundaryCondition::flow(q))
        .outlet(BoundaryCondition::pressure(0.0))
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

use bloodflow1d::closure::Closure;
use bloodflow1d::radial::MomentumReconstruction;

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

/// The nonlinear problem against an independent shooting integration (RK4
/// from the axis with u ≈ c r, secant iteration on c).
#[test]
fn momentum_ode_matches_shooting_for_the_nonlinear_problem() {
    let gamma = 9.0;
    let closure = PowerLawProfile::from_gamma(gamma).unwrap();
    let (radius, u, nu, r0, dr0) = (0.12, 50.0, 0.04, 0.12, -0.25);
    let w = 0.4; // w R/ν = 1.2: the u_r u_r' term matters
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
            -dv / r + v / (r * r) + (v * dv + uz(r) * dr0 / r0 * v) / nu,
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
            let k1 = rhs(r, y);
            let k2 = rhs(
                r + h / 2.0,
                [y[0] + h / 2.0 * k1[0], y[1] + h / 2.0 * k1[1]],
            );
            let k3 = rhs(
                r + h / 2.0,
                [y[0] + h / 2.0 * k2[0], y[1] + h / 2.0 * k2[1]],
            );
            let k4 = rhs(r + h, [y[0] + h * k3[0], y[1] + h * k3[1]]);
            for i in 0..2 {
                y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
            r += h;
            if record {
                out.push((r, y[0]));
            }
        }
        (y[0], out)
    };
    let (mut c0, mut c1) = (w / radius, 1.1 * w / radius);
    let (mut f0, mut f1) = (shoot(c0, false).0 - w, shoot(c1, false).0 - w);
    for _ in 0..50 {
        let c2 = c1 - f1 * (c1 - c0) / (f1 - f0);
        (c0, f0) = (c1, f1);
        c1 = c2;
        f1 = shoot(c1, false).0 - w;
        if f1.abs() < 1e-14 * w {
            break;
        }
    }
    let (_, path) = shoot(c1, true);
    let mut worst = 0.0f64;
    for (r, ur) in p.r.iter().zip(&p.radial).skip(1) {
        // nearest shooting point (the shooting grid is 50x finer)
        let i = path.partition_point(|(x, _)| x < r).min(path.len() - 1);
        worst = worst.max((ur - path[i].1).abs() / w);
    }
    eprintln!(
        "nonlinear check: max difference {worst:e} of w, Newton iterations {}",
        p.iterations
    );
    assert!(worst < 1e-4, "{worst}");
    assert!(
        p.iterations >= 2,
        "a nonlinear problem needs more than one Newton step"
    );
}

fn pulsatile_sections(severity: f64) -> Vec<Section<f64>> {
    let q0 = PI * 0.18f64.powi(2) * 22.5;
    let mut s = SolverBuilder::new(ExtendedModel::new(common::cases::stenosis(severity, GAMMA)))
        .elements(40)
        .degree(3)
        .inlet(BoundaryCondition::flow(Waveform::function(
            move |t: f64| q0 * (1.0 + 0.5 * (2.0 * PI * t / 0.01).sin()),
        )))
        .outlet(BoundaryCondition::pressure(0.0))
        .build()
        .unwrap();
    s.advance_to(0.0123).unwrap();
    let z: Vec<f64> = (0..=60).map(|i| 0.1 * i as f64).collect();
    s.sections(&z).unwrap()
}

/// First zero of the Bessel function J1: below it the linearised radial
/// operator (a Helmholtz-type operator for converging sections) is definite.
const J1_FIRST_ZERO: f64 = 3.831_705_970_207_512;

/// On the paper's geometries: in the steady state the reconstruction is
/// u_r = 0 (the wall does not move; no iteration needed). In a pulsatile
/// state Newton reaches 1e-12 within 10 iterations wherever the local
/// parameter |β(0)| = R^2 |u_z(0) ∂z ln R0|/ν stays below the first Bessel
/// resonance j_{1,1}^2; beyond it the problem can lose its solution and a
/// typed error is returned (see docs/validation.md).
#[test]
fn newton_converges_on_the_paper_cases() {
    let m = MomentumReconstruction::new(PowerLawProfile::from_gamma(GAMMA).unwrap(), 0.04, 6.0)
        .unwrap()
        .with_newton(1e-12, 10)
        .unwrap();
    // steady states: the wall is at rest
    for severity in [1.0 - 0.1394 / 0.18, 0.4, 0.5] {
        let mut s =
            SolverBuilder::new(ExtendedModel::new(common::cases::stenosis(severity, GAMMA)))
                .elements(30)
                .degree(3)
                .initial_condition(InitialCondition::UniformFlow(PI * 0.18f64.powi(2) * 22.5))
                .inlet(BoundaryCondition::poiseuille_peak_velocity(45.0))
                .outlet(BoundaryCondition::pressure(0.0))
                .build()
                .unwrap();
        s.run_to_steady(SteadyCriterion {
            tolerance: 1e-3,
            max_time: 2.0,
        })
        .unwrap();
        let z: Vec<f64> = (0..=60).map(|i| 0.1 * i as f64).collect();
        for sec in s.sections(&z).unwrap() {
            let p = m.solve(&sec).unwrap();
            assert!(p.residual <= 1e-12 && p.iterations <= 10);
            let scale = sec.velocity() * sec.radius() / 6.0;
            // u_r is of the size of the (residual) wall motion, i.e. tiny
            let worst = p.radial.iter().fold(0.0f64, |a, u| a.max(u.abs()));
            assert!(
                worst <= 1e-2 * scale + sec.wall_velocity().abs() * 2.0,
                "{worst}"
            );
        }
    }
    // pulsatile states
    let closure = PowerLawProfile::from_gamma(GAMMA).unwrap();
    let (mut below, mut above, mut above_failed, mut worst_iterations) = (0, 0, 0, 0);
    for severity in [1.0 - 0.1394 / 0.18, 0.4, 0.5] {
        for s in pulsatile_sections(severity) {
            let beta0 = s.radius().powi(2)
                * s.velocity()
                * closure.profile(0.0)
                * (s.reference_radius_z / s.reference_radius).abs()
                / 0.04;
            match m.solve(&s) {
                Ok(p) => {
                    assert!(
                        p.residual <= 1e-12 && p.iterations <= 10,
                        "z = {}: {p:?}",
                        s.z
                    );
                    assert_eq!(p.radial[0], 0.0);
                    let wall = *p.radial.last().unwrap();
                    assert!(
                        (wall - s.wall_velocity()).abs()
                            <= 1e-12 * s.wall_velocity().abs().max(1e-300)
                    );
                    worst_iterations = worst_iterations.max(p.iterations);
                    if beta0 < J1_FIRST_ZERO.powi(2) {
                        below += 1
                    } else {
                        above += 1
                    }
                }
                Err(Error::RadialNotConverged { .. }) => {
                    assert!(
                        beta0 >= J1_FIRST_ZERO.powi(2),
                        "no convergence below the first resonance: z = {}, |β(0)| = {beta0}",
                        s.z
                    );
                    above_failed += 1;
                }
                Err(e) => panic!("{e}"),
            }
        }
    }
    eprintln!(
        "pulsatile: {below} sections below the resonance converged (worst {worst_iterations} \
         iterations); above it {above} converged, {above_failed} failed"
    );
    assert!(below > 100 && worst_iterations >= 1);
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
