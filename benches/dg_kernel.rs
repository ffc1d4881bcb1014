//! Benchmarks of the DG kernel on the paper's 50 % stenosis (extended model):
//! one right-hand-side evaluation (one RK stage) and one SSP-RK3 step, for
//! k = 1..4 and N = 100, 1000, 10 000.
//!
//! `cargo bench --bench dg_kernel`

use bloodflow1d::numerics::time::SemiDiscretization;
use bloodflow1d::prelude::*;

fn main() {
    divan::main();
}

type Extended = ExtendedModel<f64, PaperStenosis<f64>, SqrtAreaWall<f64>, PowerLawProfile<f64>>;

fn solver(elements: usize, degree: usize) -> Solver<f64, Extended> {
    let vessel = Vessel::new(
        PaperStenosis::new(6.0, 0.18, 0.5).unwrap(),
        SqrtAreaWall::thin_shell(0.06, 5.02e6, 0.5, 0.18, 0.0).unwrap(),
        PowerLawProfile::from_gamma(9.0).unwrap(),
        Fluid::new(1.055, 0.04).unwrap(),
    )
    .unwrap();
    SolverBuilder::new(ExtendedModel::new(vessel))
        .elements(elements)
        .degree(degree)
        .initial_condition(InitialCondition::UniformFlow(2.29))
        .inlet(BoundaryCondition::poiseuille_peak_velocity(45.0))
        .outlet(BoundaryCondition::pressure(0.0))
        .build()
        .unwrap()
}

const CASES: [(usize, usize); 12] = [
    (100, 1),
    (100, 2),
    (100, 3),
    (100, 4),
    (1000, 1),
    (1000, 2),
    (1000, 3),
    (1000, 4),
    (10000, 1),
    (10000, 2),
    (10000, 3),
    (10000, 4),
];

/// One right-hand-side evaluation; (N, k).
#[divan::bench(args = CASES)]
fn rhs(bencher: divan::Bencher, (elements, degree): (usize, usize)) {
    let mut s = solver(elements, degree);
    let mut u = vec![0.0; s.system().len()];
    u[..s.coefficients().len()].copy_from_slice(s.coefficients());
    let mut du = vec![0.0; u.len()];
    let op = s.system_mut();
    bencher.bench_local(|| op.rhs(0.0, &u, &mut du).unwrap());
}

/// One SSP-RK3 step (three stages, CFL time step); (N, k).
#[divan::bench(args = CASES)]
fn ssp_rk3_step(bencher: divan::Bencher, (elements, degree): (usize, usize)) {
    let mut s = solver(elements, degree);
    bencher.bench_local(|| s.step().unwrap());
}

fn paper_case(severity: f64) -> Solver<f64, Extended> {
    let vessel = Vessel::new(
        PaperStenosis::new(6.0, 0.18, severity).unwrap(),
        SqrtAreaWall::thin_shell(0.06, 5.02e6, 0.5, 0.18, 0.0).unwrap(),
        PowerLawProfile::from_gamma(9.0).unwrap(),
        Fluid::new(1.055, 0.04).unwrap(),
    )
    .unwrap();
    SolverBuilder::new(ExtendedModel::new(vessel))
        .elements(100)
        .degree(5)
        .inlet(BoundaryCondition::poiseuille_peak_velocity(45.0))
        .outlet(BoundaryCondition::pressure(0.0))
        .build()
        .unwrap()
}

const SEVERITIES: [f64; 3] = [0.225_555_555_555_555_6, 0.4, 0.5];

/// Newton steady solve from rest of the paper's cases (N = 100, P5), to a
/// residual of 1e-6 per second.
#[divan::bench(args = SEVERITIES, sample_count = 10, sample_size = 1)]
fn newton_steady(bencher: divan::Bencher, severity: f64) {
    bencher
        .with_inputs(|| paper_case(severity))
        .bench_local_values(|mut s| {
            SteadySolver::with_tolerance(1e-6)
                .unwrap()
                .solve(&mut s)
                .unwrap()
        });
}

/// Time-marching (SSP-RK3, CFL 0.5) from rest to the same residual; about
/// 30 s per sample.
#[divan::bench(args = SEVERITIES, sample_count = 1, sample_size = 1)]
fn march_steady(bencher: divan::Bencher, severity: f64) {
    bencher
        .with_inputs(|| paper_case(severity))
        .bench_local_values(|mut s| {
            s.run_to_steady(SteadyCriterion::default().tolerance(1e-6).max_time(20.0))
                .unwrap()
        });
}
