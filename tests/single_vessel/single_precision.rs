//! f32: the paper's 50 % case runs for 100 steps in single precision with
//! every kind of boundary condition, and stays within single-precision
//! accuracy of the same run in f64 (the tolerances of the boundary
//! iterations and difference quotients scale with the scalar's epsilon).

use bloodflow1d::Real;
use bloodflow1d::prelude::*;

const STEPS: usize = 100;

type Pair<T> = (BoundaryCondition<T>, BoundaryCondition<T>);

/// The inlet/outlet pairs: every condition appears at least once.
fn conditions<T: Real>(case: usize) -> Pair<T> {
    let q = T::of(std::f64::consts::PI * 0.18 * 0.18 * 22.5);
    let a0 = T::of(std::f64::consts::PI * 0.18 * 0.18);
    match case {
        0 => (
            BoundaryCondition::poiseuille_peak_velocity(Waveform::Constant(T::of(45.0))),
            BoundaryCondition::pressure(Waveform::Constant(T::zero())),
        ),
        1 => (
            BoundaryCondition::flow(Waveform::Constant(q)),
            BoundaryCondition::non_reflecting(),
        ),
        2 => (
            BoundaryCondition::pressure(Waveform::Constant(T::of(2000.0))),
            BoundaryCondition::pressure(Waveform::Constant(T::zero())),
        ),
        3 => (
            BoundaryCondition::non_reflecting(),
            BoundaryCondition::flow(Waveform::Constant(q)),
        ),
        _ => (
            BoundaryCondition::exterior_state(move |_t: T| State::new(a0, q)),
            BoundaryCondition::exterior_state(move |_t: T| State::new(a0, q)),
        ),
    }
}

const NAMES: [&str; 5] = [
    "Poiseuille inlet, pressure outlet",
    "flow inlet, absorbing outlet",
    "pressure inlet, pressure outlet",
    "absorbing inlet, flow outlet",
    "exterior states",
];

/// (A, Q) at 61 points after STEPS steps, in f64.
fn run<T: Real>(case: usize) -> Vec<[f64; 2]> {
    let vessel = Vessel::new(
        PaperStenosis::new(T::of(6.0), T::of(0.18), T::of(0.5)).unwrap(),
        SqrtAreaWall::thin_shell(
            T::of(0.06),
            T::of(5.02e6),
            T::of(0.5),
            T::of(0.18),
            T::zero(),
        )
        .unwrap(),
        PowerLawProfile::from_gamma(T::of(9.0)).unwrap(),
        Fluid::new(T::of(1.055), T::of(0.04)).unwrap(),
    )
    .unwrap();
    let (inlet, outlet) = conditions::<T>(case);
    let mut s = SolverBuilder::new(ExtendedModel::new(vessel))
        .elements(60)
        .degree(2)
        .fixed_time_step(T::of(2e-6))
        .initial_condition(InitialCondition::UniformFlow(T::of(
            std::f64::consts::PI * 0.18 * 0.18 * 22.5,
        )))
        .inlet(inlet)
        .outlet(outlet)
        .build()
        .unwrap_or_else(|e| panic!("{}: {e}", NAMES[case]));
    s.advance_steps(STEPS)
        .unwrap_or_else(|e| panic!("{} ({}): {e}", NAMES[case], std::any::type_name::<T>()));
    (0..=60)
        .map(|i| {
            let x = s.evaluate(T::of(0.1 * i as f64)).unwrap();
            [x.area.as_f64(), x.flow.as_f64()]
        })
        .collect()
}

#[test]
fn paper_case_runs_in_single_precision_with_every_boundary_condition() {
    for (case, name) in NAMES.iter().enumerate() {
        let (single, double) = (run::<f32>(case), run::<f64>(case));
        let scale_a = double.iter().fold(0.0f64, |m, x| m.max(x[0].abs()));
        let scale_q = double.iter().fold(0.0f64, |m, x| m.max(x[1].abs()));
        let (mut da, mut dq) = (0.0f64, 0.0f64);
        for (s, d) in single.iter().zip(&double) {
            da = da.max((s[0] - d[0]).abs() / scale_a);
            dq = dq.max((s[1] - d[1]).abs() / scale_q);
        }
        eprintln!("{name}: f32 vs f64 after {STEPS} steps: A {da:.2e}, Q {dq:.2e}");
        // single precision resolves about 1e-7; a DG step differences terms
        // of size (I/rho)/h against Q, which costs a few digits
        assert!(da < 2e-5 && dq < 1e-3, "{name}: A {da:e}, Q {dq:e}");
    }
}
