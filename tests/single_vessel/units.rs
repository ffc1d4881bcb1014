//! Acceptance 6: the 50 % case computed in CGS and in SI agrees after
//! conversion to 1e-9 relative (nothing in the library hard-codes a unit).

use crate::common;

use bloodflow1d::prelude::*;
use bloodflow1d::radial::{KinematicReconstruction, MomentumReconstruction, RadialField};
use common::cases::{E, H, LENGTH, NU, PEAK_VELOCITY, RHO, RMAX, SIGMA};

const CM: f64 = 0.01; // m
const DYN_PER_CM2: f64 = 0.1; // Pa
const G_PER_CM3: f64 = 1000.0; // kg/m^3

fn run(si: bool) -> (Vec<Sample<f64>>, RadialField<f64>, Vec<Vec<f64>>) {
    let (len, press, dens) = if si {
        (CM, DYN_PER_CM2, G_PER_CM3)
    } else {
        (1.0, 1.0, 1.0)
    };
    let geometry = if si {
        PaperStenosis::with_length_scale(LENGTH * len, RMAX * len, 0.5, len).unwrap()
    } else {
        PaperStenosis::new(LENGTH, RMAX, 0.5).unwrap()
    };
    let vessel = Vessel::new(
        geometry,
        SqrtAreaWall::thin_shell(H * len, E * press, SIGMA, RMAX * len, 0.0).unwrap(),
        PowerLawProfile::from_gamma(9.0).unwrap(),
        Fluid::new(RHO * dens, NU * len * len).unwrap(),
    )
    .unwrap();
    let mut s = SolverBuilder::new(ExtendedModel::new(vessel))
        .elements(60)
        .degree(3)
        .inlet(BoundaryCondition::poiseuille_peak_velocity(
            PEAK_VELOCITY * len,
        ))
        .outlet(BoundaryCondition::pressure(0.0))
        .build()
        .unwrap();
    s.run_to_steady(SteadyCriterion::default().tolerance(1e-9).max_time(5.0))
        .unwrap();
    let samples = s.sample(601).unwrap();
    // the kinematic radial reconstruction of the same state
    let z: Vec<f64> = samples.iter().map(|x| x.z).collect();
    let p: Vec<f64> = samples.iter().map(|x| x.pressure).collect();
    let sections = s.sections(&z).unwrap();
    let recon = KinematicReconstruction::new(PowerLawProfile::from_gamma(9.0).unwrap());
    let field = RadialField::from_sections(&recon, &sections, &p, 21).unwrap();
    // and the momentum-ODE reconstruction at the paper's probe lines
    let momentum = MomentumReconstruction::new(
        PowerLawProfile::from_gamma(9.0).unwrap(),
        NU * len * len,
        LENGTH * len,
    )
    .unwrap();
    let probes = s.sections(&[2.16 * len, 2.82 * len]).unwrap();
    let profiles = probes
        .iter()
        .map(|sec| momentum.solve(sec).unwrap().radial)
        .collect();
    (samples, field, profiles)
}

#[test]
fn cgs_and_si_runs_agree() {
    let (cgs, cgs_field, cgs_momentum) = run(false);
    let (si, si_field, si_momentum) = run(true);
    let p_scale = cgs.iter().map(|s| s.pressure.abs()).fold(0.0, f64::max);
    for (c, s) in cgs.iter().zip(&si) {
        let rel = |a: f64, b: f64, scale: f64| (a - b).abs() / scale;
        assert!(rel(c.z * CM, s.z, s.z.abs().max(1e-300)) < 1e-12 || c.z == 0.0);
        assert!(
            rel(c.area * CM * CM, s.area, s.area) < 1e-9,
            "A at z = {}: {:e}",
            c.z,
            rel(c.area * CM * CM, s.area, s.area)
        );
        assert!(
            rel(c.flow * CM.powi(3), s.flow, s.flow) < 1e-9,
            "Q at z = {}",
            c.z
        );
        assert!(
            rel(c.velocity * CM, s.velocity, s.velocity) < 1e-9,
            "U at z = {}",
            c.z
        );
        assert!(
            rel(c.pressure * DYN_PER_CM2, s.pressure, p_scale * DYN_PER_CM2) < 1e-9,
            "p at z = {}: {} vs {}",
            c.z,
            c.pressure * DYN_PER_CM2,
            s.pressure
        );
    }
    // radial reconstruction: u_z and u_r scale as velocities
    let max_abs = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let (uz_scale, ur_scale) = (max_abs(&si_field.axial), max_abs(&si_field.radial));
    assert!(ur_scale > 0.0);
    for k in 0..si_field.axial.len() {
        assert!(
            (cgs_field.r[k] * CM - si_field.r[k]).abs() <= 1e-9 * si_field.r[k].abs().max(1e-300)
        );
        assert!(
            (cgs_field.axial[k] * CM - si_field.axial[k]).abs() <= 1e-9 * uz_scale,
            "u_z at {k}"
        );
        assert!(
            (cgs_field.radial[k] * CM - si_field.radial[k]).abs() <= 1e-9 * ur_scale,
            "u_r at {k}"
        );
    }
    // momentum ODE: the forced radial flow scales as a velocity too
    let m_scale = si_momentum
        .iter()
        .flatten()
        .fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(m_scale > 1e-3 * ur_scale, "{m_scale}");
    for (a, b) in cgs_momentum
        .iter()
        .flatten()
        .zip(si_momentum.iter().flatten())
    {
        assert!(
            (a * CM - b).abs() <= 1e-9 * m_scale,
            "momentum u_r {a} vs {b}"
        );
    }
}
