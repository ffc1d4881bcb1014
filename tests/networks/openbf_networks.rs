//! openBF's shipped networks (the 37-artery Matthys network, the circle of
//! Willis, ADAN56) run from their YAML files to the periodic state without
//! error (leniently where the files misspell `gamma_profile`), starting
//! from the steady state at the mean inflow, with every junction solved to
//! its tolerance and the network's volume balanced.
#![cfg(feature = "serde")]

use crate::network_common;

use bloodflow1d::io::openbf::{OpenBfModel, OpenBfOptions, OpenBfVesselModel, Strictness};
use bloodflow1d::prelude::*;
use bloodflow1d::solver::network::{NetworkSolver, TimeStepping};
use bloodflow1d::solver::report::MMHG_PA;
use network_common::{boundary_inflow, total_volume};

/// Runs the model to its periodic state; returns the network (probes hold
/// the last cycle).
fn run_to_periodic(
    file: &str,
    strictness: Strictness,
    stepping: TimeStepping,
) -> NetworkSolver<f64, OpenBfVesselModel> {
    let path = format!("{}/tests/data/openbf/{file}", env!("CARGO_MANIFEST_DIR"));
    let model = OpenBfModel::read(&path, strictness).unwrap();
    let options = OpenBfOptions::default().degree(1);
    let mut builder = model.network(&options).unwrap();
    builder.time_stepping(stepping);
    let mut net = builder.build().unwrap();
    let newton = model.settle(&mut net, &SteadySolver::default()).unwrap();
    let v0 = total_volume(&net);
    let in0 = boundary_inflow(&net);
    let criterion = PeriodicCriterion::default()
        .tolerance(model.solver.convergence_tolerance * MMHG_PA)
        .max_cycles(12);
    let report = net.run_periodic(criterion).unwrap();
    let (_, junctions) = net.junction_report();
    let balance = (total_volume(&net) - v0 - (boundary_inflow(&net) - in0)).abs() / v0;
    eprintln!(
        "{file}: {} vessels, {} DOFs, Newton {} iterations, periodic after {:?} cycles \
         (change {:.1} Pa, estimated distance {:.1} Pa), {} steps, {:.1} s; junctions ≤ {} \
         iterations, mass {:e}; volume balance {balance:e}",
        net.vessel_count(),
        net.degrees_of_freedom(),
        newton.iterations,
        report.cycles,
        report.periodic_change.unwrap(),
        report.periodic_distance.unwrap(),
        report.steps,
        report.wall.as_secs_f64(),
        junctions.iterations,
        junctions.mass_residual
    );
    assert!(report.periodic_distance.unwrap() < criterion.tolerance);
    assert!(junctions.mass_residual <= 1e-14 && junctions.pressure_residual <= 1e-12);
    assert!(balance <= 1e-10, "volume balance {balance:e}");
    net
}

#[test]
fn matthys_37_artery_network_reaches_the_periodic_state() {
    run_to_periodic(
        "invitro_model.yaml",
        Strictness::Lenient,
        TimeStepping::Global,
    );
}

#[test]
fn circle_of_willis_reaches_the_periodic_state() {
    run_to_periodic(
        "circle_of_willis.yaml",
        Strictness::Lenient,
        TimeStepping::Global,
    );
}

#[test]
fn adan56_reaches_the_periodic_state_with_global_and_multirate_steps() {
    let global = run_to_periodic("adan56.yaml", Strictness::Strict, TimeStepping::Global);
    let multirate = run_to_periodic(
        "adan56.yaml",
        Strictness::Strict,
        TimeStepping::Multirate { max_levels: 4 },
    );
    assert!(multirate.multirate().unwrap().most_levels() >= 2);
    // the two periodic states agree: systolic and diastolic pressure at
    // every vessel's middle within 0.2 mmHg
    let extremes = |s: &NetworkSolver<f64, OpenBfVesselModel>, k: usize| {
        let p = &s.probes()[k].pressure;
        let max = p.iter().cloned().fold(f64::MIN, f64::max);
        let min = p.iter().cloned().fold(f64::MAX, f64::min);
        (max, min)
    };
    let mut worst = 0.0f64;
    for i in 0..global.vessel_count() {
        let (a, b) = (
            extremes(&global, 3 * i + 1),
            extremes(&multirate, 3 * i + 1),
        );
        worst = worst.max((a.0 - b.0).abs()).max((a.1 - b.1).abs());
    }
    eprintln!(
        "ADAN56: global and multirate periodic states differ by {:.3} mmHg at most",
        worst / MMHG_PA
    );
    assert!(worst < 0.2 * MMHG_PA);
}
