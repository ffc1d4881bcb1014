//! Issue 4, point 1: after set-up, the DG right-hand side and the SSP-RK3
//! step do no heap allocation (counted per thread by a global allocator);
//! Newton's iterations allocate nothing of their own.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use bloodflow1d::numerics::newton::Factorization;
use bloodflow1d::numerics::time::SemiDiscretization;
use bloodflow1d::prelude::*;

struct Counting;

// Per thread: the test harness's own threads allocate concurrently.
thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn bump() {
    // `try_with`: the thread-local may already be gone while a thread exits
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        bump();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        bump();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn count<R>(f: impl FnOnce() -> R) -> (R, usize) {
    let before = ALLOCATIONS.with(Cell::get);
    let r = f();
    (r, ALLOCATIONS.with(Cell::get) - before)
}

/// The allocations of 20 calls of `step` (a time step, a right-hand side).
fn allocations_of_20<R, E: std::fmt::Debug>(mut step: impl FnMut() -> Result<R, E>) -> usize {
    count(|| {
        for _ in 0..20 {
            step().unwrap();
        }
    })
    .1
}

#[test]
fn rhs_and_time_step_do_not_allocate() {
    let cases = [1, 3]
        .into_iter()
        .flat_map(|k| Scheme::ALL.into_iter().map(move |s| (k, s)));
    for (degree, scheme) in cases {
        let mut s = common::solvers::flow_builder(
            ExtendedModel::new(common::cases::stenosis(0.5, 9.0)),
            50,
            degree,
            common::cases::sinusoidal_inflow(0.5, 0.01),
        )
        .scheme(scheme)
        .build()
        .unwrap();
        s.step().unwrap(); // warm-up
        let steps = allocations_of_20(|| s.step());
        assert_eq!(
            steps,
            0,
            "SSP-RK3 steps allocated {steps} times (k = {degree}, {})",
            scheme.name()
        );
        let u = {
            let mut u = vec![0.0; s.system().len()];
            u[..s.coefficients().len()].copy_from_slice(s.coefficients());
            u
        };
        let mut du = vec![0.0; u.len()];
        let t = s.time();
        let op = s.system_mut();
        let rhs = allocations_of_20(|| op.rhs(t, &u, &mut du));
        assert_eq!(
            rhs,
            0,
            "the right-hand side allocated {rhs} times (k = {degree}, {})",
            scheme.name()
        );
    }
    // the counter itself works
    let (v, n) = count(|| vec![1u8; 10]);
    assert!(n >= 1 && v.len() == 10);
}

/// Steps in R0 and in the wall inside the vessel: the coupling across the
/// breakpoints works on the stack, with every scheme.
#[test]
fn steps_across_breakpoints_do_not_allocate() {
    for scheme in Scheme::ALL {
        let geometry = Piecewise::new(vec![
            Uniform::new(2.0, 0.18).unwrap(),
            Uniform::new(1.0, 0.12).unwrap(),
            Uniform::new(2.0, 0.18).unwrap(),
        ])
        .unwrap();
        let wall = SegmentedWall::new(vec![
            (0.0, SqrtAreaWall::new(7.0e6, 0.0).unwrap()),
            (4.0, SqrtAreaWall::new(2.1e7, 0.0).unwrap()),
        ])
        .unwrap();
        let v = common::cases::stenosis(0.5, 9.0);
        let v = Vessel::new(geometry, wall, v.closure, v.fluid).unwrap();
        let mut s = common::solvers::flow_builder(ExtendedModel::new(v), 50, 2, 2.29)
            .scheme(scheme)
            .build()
            .unwrap();
        assert_eq!(s.operator().breakpoint_nodes().len(), 3);
        s.step().unwrap(); // warm-up
        let steps = allocations_of_20(|| s.step());
        assert_eq!(steps, 0, "{}: {steps} allocations", scheme.name());
    }
}

/// Newton's iterations and its backtracking trials reuse their buffers: with
/// the simplicial LU (faer's supernodal factorisation allocates working
/// memory internally at every call) a solve stopped after six iterations
/// allocates exactly as often as one stopped after three.
#[test]
fn newton_iterations_do_not_allocate() {
    let run = |max_iterations: usize| {
        let mut s = common::solvers::paper_solver(
            ExtendedModel::new(common::cases::stenosis(0.5, 9.0)),
            40,
            2,
        );
        let newton = SteadySolver::default()
            .max_iterations(max_iterations)
            .factorization(Factorization::Simplicial);
        let (r, n) = count(|| newton.solve(&mut s));
        match r {
            Err(Error::SteadyNewtonNotConverged { iterations, .. }) => {
                assert_eq!(iterations, max_iterations)
            }
            other => panic!("expected a stop after {max_iterations} iterations: {other:?}"),
        }
        n
    };
    let (three, six) = (run(3), run(6));
    eprintln!("allocations: {three} for 3 Newton iterations, {six} for 6");
    assert_eq!(six, three, "iterations 4 to 6 allocated");
}

/// A network's time step, global or multirate, allocates nothing after its
/// first steps (three vessels on different levels, a Windkessel outlet).
#[test]
fn network_steps_do_not_allocate() {
    use bloodflow1d::solver::network::{NetworkBuilder, TimeStepping};
    let vessel = common::cases::si_tube;
    for stepping in [
        TimeStepping::Global,
        TimeStepping::Multirate { max_levels: 4 },
    ] {
        let mut net = NetworkBuilder::new();
        let parent = net.add_vessel(
            "parent",
            SolverBuilder::new(vessel(0.2, 6e-3))
                .elements(5)
                .inlet(BoundaryCondition::flow(1e-6)),
        );
        let outlet = || ThreeElementWindkessel::new(1e8, 1e9, 1e-10, 0.0).unwrap();
        let short = net.add_vessel(
            "short",
            SolverBuilder::new(vessel(0.03, 3e-3))
                .elements(6)
                .outlet(outlet()),
        );
        let long = net.add_vessel(
            "long",
            SolverBuilder::new(vessel(0.15, 4e-3))
                .elements(8)
                .outlet(outlet()),
        );
        net.join([parent.outlet(), short.inlet(), long.inlet()]);
        net.time_stepping(stepping);
        let mut s = net.build().unwrap();
        s.advance_steps(5).unwrap();
        let n = allocations_of_20(|| s.step());
        assert_eq!(n, 0, "{stepping:?}: 20 steps allocated {n} times");
    }
}

/// With a stenosis loss (the lossy batch works on a stack buffer) and with
/// a two-port element in a network (inertial and quasi-steady), steps do
/// not allocate either.
#[test]
fn steps_with_stenosis_losses_do_not_allocate() {
    use bloodflow1d::physics::loss::{ExpansionLoss, LumpedStenosis, WithLoss, YoungTsai};
    use bloodflow1d::solver::network::NetworkBuilder;
    let vessel = common::cases::stenosis(0.5, 9.0);
    let model = WithLoss::new(
        ExtendedModel::new(vessel.clone()),
        ExpansionLoss::of_closure(&vessel.closure),
    )
    .unwrap();
    let mut s = common::solvers::paper_solver(model, 50, 2);
    s.step().unwrap();
    let n = allocations_of_20(|| s.step());
    assert_eq!(n, 0, "steps with the expansion loss allocated {n} times");

    let fluid = Fluid::with_dynamic_viscosity(1060.0, 4.0e-3).unwrap();
    let tube = || {
        let wall = SqrtAreaWall::thin_shell(4e-4, 4.0e5, 0.5, 2e-3, 0.0).unwrap();
        ClassicalModel::new(
            Vessel::new(
                Uniform::new(0.05, 2e-3).unwrap(),
                wall,
                PowerLawProfile::poiseuille(),
                fluid,
            )
            .unwrap(),
        )
    };
    for ku in [1.2, 0.0] {
        let lesion = YoungTsai::new(4e-3, 2.5e-3, 0.01)
            .unwrap()
            .with_inertial_coefficient(ku)
            .unwrap();
        let mut net = NetworkBuilder::new();
        let a = net.add_vessel(
            "a",
            SolverBuilder::new(tube())
                .elements(4)
                .inlet(BoundaryCondition::flow(1e-6)),
        );
        let b = net.add_vessel(
            "b",
            SolverBuilder::new(tube())
                .elements(4)
                .outlet(Resistance::new(8e9, 0.0).unwrap()),
        );
        net.join_through(a.outlet(), b.inlet(), LumpedStenosis::new(lesion, &fluid));
        let mut s = net.build().unwrap();
        s.advance_steps(5).unwrap();
        let n = allocations_of_20(|| s.step());
        assert_eq!(n, 0, "Ku = {ku}: 20 network steps allocated {n} times");
    }
}
