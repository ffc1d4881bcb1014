//! Benchmarks of the DG kernel: one right-hand-side evaluation and one
//! SSP-RK3 step of the extended model on the paper's 50 % stenosis.
//!
//! `cargo bench --bench dg_kernel`

use bloodflow1d::prelude::*;

fn main() {
    divan::main();
}

type V = Vessel<f64, PaperStenosis<f64>, SqrtAreaWall<f64>, PowerLawProfile<f64>>;

fn vessel() -> V {
    Vessel::new(
        PaperStenosis::new(6.0, 0.18, 0.5).unwrap(),
        SqrtAreaWall::thin_shell(0.06, 5.02e6, 0.5, 0.18, 0.0).unwrap(),
        PowerLawProfile::from_gamma(9.0).unwrap(),
        Fluid::new(1.055, 0.04).unwrap(),
    )
    .unwrap()
}

type Extended = ExtendedModel<f64, PaperStenosis<f64>, SqrtAreaWall<f64>, PowerLawProfile<f64>>;

fn solver(elements: usize, degree: usize) -> Solver<f64, Extended> {
    SolverBuilder::new(ExtendedModel::new(vessel()))
        .elements(elements)
        .degree(degree)
        .initial_condition(InitialCondition::UniformFlow(2.29))
        .inlet(BoundaryCondition::poiseuille_peak_velocity(45.0))
        .outlet(BoundaryCondition::pressure(0.0))
        .build()
        .unwrap()
}

#[divan::bench(args = [(100, 1), (100, 2), (100, 3), (100, 4), (1000, 2), (10000, 2)])]
fn ssp_rk3_step(bencher: divan::Bencher, (elements, degree): (usize, usize)) {
    let mut s = solver(elements, degree);
    bencher.bench_local(|| s.step().unwrap());
}
