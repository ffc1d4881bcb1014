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
    s.run_to_steady(SteadyCriterion {
        tolerance: 1e-10,
        max_time: 1.0,
    })
    .unwrap();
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
