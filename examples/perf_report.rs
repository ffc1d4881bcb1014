//! Performance figures as `key=value` lines (see docs/performance.md).
//!
//! `cargo run --release --example perf_report`
//!
//! * `ns_per_dof_stage`: wall time of one right-hand-side evaluation (one
//!   RK stage) of the extended model on the paper's 50 % stenosis, divided by
//!   the number of degrees of freedom N (k+1) 2, for k = 2, N = 1000; median of
//!   repeated runs. Also printed per k for k = 1..4 (`ns_per_dof_stage_k1`, ...).

mod common;

use std::time::Instant;

use bloodflow1d::prelude::*;
use bloodflow1d::time::SemiDiscretization;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Median wall time of one RHS evaluation per degree of freedom, in ns.
fn ns_per_dof_stage(elements: usize, degree: usize) -> Result<f64, Error> {
    let vessel = Vessel::new(
        PaperStenosis::new(6.0, 0.18, 0.5)?,
        SqrtAreaWall::thin_shell(0.06, 5.02e6, 0.5, 0.18, 0.0)?,
        PowerLawProfile::from_gamma(9.0)?,
        Fluid::new(1.055, 0.04)?,
    )?;
    let mut solver = SolverBuilder::new(ExtendedModel::new(vessel))
        .elements(elements)
        .degree(degree)
        .quadrature_points(
            std::env::var("NQ")
                .ok()
                .and_then(|s| s.parse().ok())
                .unwrap_or(2 * degree + 3),
        )
        .initial_condition(InitialCondition::UniformFlow(2.29))
        .inlet(BoundaryCondition::poiseuille_peak_velocity(45.0))
        .outlet(BoundaryCondition::pressure(0.0))
        .build()?;
    solver.advance_steps(10)?;
    let dofs = solver.degrees_of_freedom();
    let u = solver.coefficients().to_vec();
    let t = solver.time();
    let op = solver.operator_mut();
    let mut full = vec![0.0; op.len()];
    full[..u.len()].copy_from_slice(&u);
    let mut du = vec![0.0; op.len()];
    let reps = (2_000_000 / dofs).max(5);
    let mut samples = Vec::new();
    for _ in 0..15 {
        let start = Instant::now();
        for _ in 0..reps {
            op.rhs(t, &full, &mut du)?;
        }
        samples.push(start.elapsed().as_nanos() as f64 / (reps * dofs) as f64);
    }
    std::hint::black_box(&du);
    Ok(median(samples))
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    println!("ns_per_dof_stage={:.2}", ns_per_dof_stage(1000, 2)?);
    for k in 1..=4 {
        println!("ns_per_dof_stage_k{k}={:.2}", ns_per_dof_stage(1000, k)?);
    }
    Ok(())
}
