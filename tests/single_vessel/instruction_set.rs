//! The right-hand side runs in a version compiled for the processor's
//! widest vector instructions (AVX2 on x86-64-v3) when it has them. That
//! version must give bitwise the same numbers as the baseline build: the
//! kernel performs the same IEEE operations in the same order either way.

use crate::common;

use bloodflow1d::numerics::dg::InstructionSet;
use bloodflow1d::numerics::time::SemiDiscretization;
use bloodflow1d::prelude::*;

#[test]
fn vectorised_and_baseline_kernels_agree_bitwise() {
    #[cfg(target_arch = "x86_64")]
    eprintln!(
        "this processor has AVX2: {}",
        std::arch::is_x86_feature_detected!("avx2")
    );
    for degree in 0..=5 {
        for gamma in [2.0, 9.0] {
            let mut solver =
                SolverBuilder::new(ExtendedModel::new(common::cases::stenosis(0.5, gamma)))
                    // an element count that is not a multiple of any lane width
                    .elements(37)
                    .degree(degree)
                    .inlet(BoundaryCondition::flow(common::cases::sinusoidal_inflow(
                        0.5, 0.01,
                    )))
                    .outlet(BoundaryCondition::pressure(0.0))
                    .build()
                    .unwrap();
            // a state with structure in every mode
            solver.advance_steps(200).unwrap();
            let t = solver.time();
            let u = solver.state_vector().to_vec();
            let op = solver.system_mut();
            let mut rates = Vec::new();
            for set in [InstructionSet::Detect, InstructionSet::Baseline] {
                op.operator_mut().set_instruction_set(set);
                assert_eq!(op.operator().instruction_set(), set);
                let mut du = vec![0.0; op.len()];
                let speed = op.rhs(t, &u, &mut du).unwrap();
                assert!(du.iter().all(|x| x.is_finite()) && speed > 0.0);
                rates.push((du, speed));
            }
            let (fast, base) = (&rates[0], &rates[1]);
            let differing = fast
                .0
                .iter()
                .zip(&base.0)
                .filter(|(a, b)| a.to_bits() != b.to_bits())
                .count();
            assert_eq!(
                differing, 0,
                "k={degree}, γ={gamma}: {differing} entries differ"
            );
            assert_eq!(fast.1.to_bits(), base.1.to_bits());
        }
    }
}
