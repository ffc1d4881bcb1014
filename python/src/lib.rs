//! Python bindings of bloodflow1d: vessels, solvers, networks (openBF YAML
//! files among them), sweeps, probes and the radial field from Python,
//! results as numpy arrays, the crate's typed errors as exceptions with
//! their fields, the GIL released while Rust computes.
//!
//! The Python package `bloodflow1d` re-exports this module (`_native`) and
//! adds pure-Python helpers (docs and stubs in `bloodflow1d/`).

mod boundary;
mod errors;
mod loss;
mod network;
mod observe;
mod physics;
mod simulation;
mod solver;
mod sweep;
mod table;

use pyo3::prelude::*;

/// The native module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::register(m)?;
    m.add_class::<physics::Geometry>()?;
    m.add_class::<physics::Wall>()?;
    m.add_class::<physics::PowerLawProfile>()?;
    m.add_class::<physics::Fluid>()?;
    m.add_class::<physics::Vessel>()?;
    m.add_class::<loss::Loss>()?;
    m.add_class::<boundary::PeriodicSpline>()?;
    m.add_class::<boundary::FourierSeries>()?;
    m.add_class::<boundary::Boundary>()?;
    m.add_class::<solver::Initial>()?;
    m.add_class::<solver::SolverSpec>()?;
    m.add_class::<simulation::Simulation>()?;
    m.add_class::<solver::Solver>()?;
    m.add_class::<solver::RadialField>()?;
    m.add_class::<table::Table>()?;
    m.add_class::<network::Network>()?;
    m.add_class::<network::NetworkSolver>()?;
    m.add_class::<sweep::SweepResult>()?;
    m.add_class::<sweep::PeriodicSweepResult>()?;
    m.add_function(wrap_pyfunction!(sweep::sweep_steady, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep_periodic, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
