//! The solver settings the tests share: a mesh and a degree with the
//! paper's ends (the Poiseuille inflow of peak velocity 45 cm/s, p = 0 at
//! the outlet) or a prescribed inflow.

use bloodflow1d::prelude::*;

use super::cases::PEAK_VELOCITY;

/// `elements` elements of degree `degree` with the given ends.
pub fn builder<M: Model<f64>>(
    model: M,
    elements: usize,
    degree: usize,
    inlet: BoundaryCondition<f64>,
    outlet: BoundaryCondition<f64>,
) -> SolverBuilder<f64, M> {
    SolverBuilder::new(model)
        .elements(elements)
        .degree(degree)
        .inlet(inlet)
        .outlet(outlet)
}

/// With the paper's inflow and p = 0 at the outlet.
pub fn paper_builder<M: Model<f64>>(
    model: M,
    elements: usize,
    degree: usize,
) -> SolverBuilder<f64, M> {
    outlet_at_zero(
        model,
        elements,
        degree,
        BoundaryCondition::poiseuille_peak_velocity(PEAK_VELOCITY),
    )
}

/// The same, built.
pub fn paper_solver<M: Model<f64>>(model: M, elements: usize, degree: usize) -> Solver<f64, M> {
    paper_builder(model, elements, degree).build().unwrap()
}

/// With the inflow `flow` and p = 0 at the outlet.
pub fn flow_builder<M: Model<f64>>(
    model: M,
    elements: usize,
    degree: usize,
    flow: impl Into<Waveform<f64>>,
) -> SolverBuilder<f64, M> {
    outlet_at_zero(model, elements, degree, BoundaryCondition::flow(flow))
}

fn outlet_at_zero<M: Model<f64>>(
    model: M,
    elements: usize,
    degree: usize,
    inlet: BoundaryCondition<f64>,
) -> SolverBuilder<f64, M> {
    builder(
        model,
        elements,
        degree,
        inlet,
        BoundaryCondition::pressure(0.0),
    )
}

/// At rest at the pressure `p_rest`: Q = 0 at the inlet, p = `p_rest` at
/// the outlet, started at rest there.
pub fn rest_builder<M: Model<f64>>(
    model: M,
    elements: usize,
    degree: usize,
    p_rest: f64,
) -> SolverBuilder<f64, M> {
    let (inlet, outlet) = (
        BoundaryCondition::flow(0.0),
        BoundaryCondition::pressure(p_rest),
    );
    builder(model, elements, degree, inlet, outlet)
        .initial_condition(InitialCondition::RestAt(p_rest))
}
