//! Multirate time stepping across vessels: with vessels on different
//! levels the network's volume is conserved to rounding at every macro
//! step, junction by junction, the time discretisation keeps third order
//! (errors against a global-step run at a 16 times smaller step, on the
//! same mesh), and the results agree with the global step's.

use crate::common;

use crate::network_common;

use bloodflow1d::prelude::*;
use bloodflow1d::solver::network::{NetworkBuilder, NetworkSolver, TimeStepping};
use network_common::{boundary_inflow, junction_imbalance, total_volume};

type Model = ClassicalModel<f64, Uniform<f64>, SqrtAreaWall<f64>, PowerLawProfile<f64>>;

/// A long parent on a coarse mesh splits into a short, finely meshed
/// daughter and a long one: three stable steps a factor 2 to 8 apart.
fn network(stepping: TimeStepping, cfl: f64) -> NetworkSolver<f64, Model> {
    let vessel = common::cases::si_tube;
    let pulse = |t: f64| 2.0e-6 * (-4.0e3 * (t - 0.03) * (t - 0.03)).exp();
    let mut net = NetworkBuilder::new();
    let parent = net.add_vessel(
        "parent",
        SolverBuilder::new(vessel(0.2, 6e-3))
            .elements(5)
            .inlet(BoundaryCondition::flow(pulse)),
    );
    let short = net.add_vessel(
        "short",
        SolverBuilder::new(vessel(0.03, 3e-3))
            .elements(6)
            .outlet(ThreeElementWindkessel::new(1e8, 1e9, 1e-10, 0.0).unwrap()),
    );
    let long = net.add_vessel(
        "long",
        SolverBuilder::new(vessel(0.15, 4e-3))
            .elements(8)
            .outlet(ThreeElementWindkessel::new(5e7, 8e8, 2e-10, 0.0).unwrap()),
    );
    net.join([parent.outlet(), short.inlet(), long.inlet()]);
    net.cfl(cfl).time_stepping(stepping);
    net.build().unwrap()
}

/// Pressures at 5 points of every vessel at t.
fn pressures(s: &mut NetworkSolver<f64, Model>, t: f64) -> Vec<f64> {
    s.advance_to(t).unwrap();
    (0..s.vessel_count())
        .flat_map(|i| {
            let l = s.model(i).unwrap().length();
            (0..5)
                .map(|k| s.evaluate(i, l * k as f64 / 4.0).unwrap().pressure)
                .collect::<Vec<_>>()
        })
        .collect()
}

const MULTIRATE: TimeStepping = TimeStepping::Multirate { max_levels: 4 };

#[test]
fn multirate_conserves_volume_at_every_macro_step() {
    let mut s = network(MULTIRATE, 0.5);
    let v0 = total_volume(&s);
    let mut worst = (0.0f64, 0.0f64);
    while s.time() < 0.08 {
        s.step().unwrap();
        let entered = s.flux_integrals(0).unwrap().0[0].abs().max(1e-15);
        worst.0 = worst.0.max(junction_imbalance(&s) / entered);
        let balance = total_volume(&s) - v0 - boundary_inflow(&s);
        worst.1 = worst.1.max(balance.abs() / v0);
    }
    let m = s.multirate().unwrap();
    eprintln!(
        "{} macro steps, {} levels ({:?}), work {:.3} of the global step's; junction imbalance \
         {:e} of the inflow volume, volume balance {:e}",
        s.steps(),
        m.most_levels(),
        m.levels(),
        m.work_fraction(),
        worst.0,
        worst.1
    );
    assert!(
        m.most_levels() >= 3,
        "the test needs vessels on different levels"
    );
    assert!(worst.0 <= 1e-12, "junction imbalance {:e}", worst.0);
    assert!(worst.1 <= 1e-12, "volume balance {:e}", worst.1);
}

#[test]
fn multirate_keeps_third_order_in_time() {
    let t = 0.06;
    let reference = pressures(&mut network(TimeStepping::Global, 0.5 / 16.0), t);
    let scale = reference.iter().fold(0.0f64, |m, p| m.max(p.abs()));
    let errors: Vec<f64> = [0.4, 0.2, 0.1]
        .iter()
        .map(|&cfl| {
            let p = pressures(&mut network(MULTIRATE, cfl), t);
            p.iter()
                .zip(&reference)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
                / scale
        })
        .collect();
    let orders: Vec<f64> = errors.windows(2).map(|e| (e[0] / e[1]).log2()).collect();
    eprintln!(
        "multirate errors {errors:?} (relative to max |p| = {scale:.1} Pa), orders {orders:.2?}"
    );
    assert!(
        orders.iter().all(|&o| o > 2.6),
        "observed orders {orders:?}"
    );
    // and the global step itself, for comparison
    let global = pressures(&mut network(TimeStepping::Global, 0.4), t);
    let e = global
        .iter()
        .zip(&reference)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
        / scale;
    eprintln!("global step at CFL 0.4: error {e:e}");
}

/// A macro step that fails (here: junctions allowed no Newton iteration
/// once the pulse arrives) leaves the state as it was.
#[test]
fn a_failed_macro_step_leaves_the_state_unchanged() {
    let mut s = network(MULTIRATE, 0.5);
    s.advance_to(0.02).unwrap();
    let before = s.state_vector().to_vec();
    let t = s.time();
    s.system_mut().coupling_mut().max_iterations = 0;
    let err = s.step().unwrap_err();
    assert!(matches!(err, Error::JunctionNotConverged { .. }), "{err}");
    assert_eq!(s.time(), t);
    assert_eq!(s.state_vector(), &before[..]);
}
