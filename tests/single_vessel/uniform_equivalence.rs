//! Acceptance 3: with uniform R0 the extended and classical models give the
//! same solution (to 1e-12 relative) after 1000 steps of a pulsatile run.

use crate::common;

use bloodflow1d::prelude::*;
use common::cases::{E, H, NU, RHO, SIGMA};

fn vessel() -> Vessel<f64, Uniform<f64>, SqrtAreaWall<f64>, PowerLawProfile<f64>> {
    Vessel::new(
        Uniform::new(6.0, 0.18).unwrap(),
        SqrtAreaWall::thin_shell(H, E, SIGMA, 0.18, 0.0).unwrap(),
        PowerLawProfile::from_gamma(9.0).unwrap(),
        Fluid::new(RHO, NU).unwrap(),
    )
    .unwrap()
}

fn run<M: Model<f64>>(model: M) -> Vec<f64> {
    let mut s =
        common::solvers::flow_builder(model, 40, 3, common::cases::sinusoidal_inflow(0.5, 0.01))
            .build()
            .unwrap();
    s.advance_steps(1000).unwrap();
    s.coefficients().to_vec()
}

#[test]
fn models_coincide_for_a_straight_vessel() {
    let a = run(ClassicalModel::new(vessel()));
    let b = run(ExtendedModel::new(vessel()));
    let scale = [
        a.iter().step_by(2).fold(0.0f64, |m, x| m.max(x.abs())),
        a.iter()
            .skip(1)
            .step_by(2)
            .fold(0.0f64, |m, x| m.max(x.abs())),
    ];
    // the run must actually have moved: the inflow pulse has entered
    assert!(scale[1] > 1.0);
    for (i, (x, y)) in a.iter().zip(&b).enumerate() {
        assert!(
            (x - y).abs() <= 1e-12 * scale[i % 2],
            "coefficient {i}: {x} vs {y}"
        );
    }
}
