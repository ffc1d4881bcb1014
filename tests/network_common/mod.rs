//! Volume bookkeeping of a network and svOneDSolver's vessels, shared by the
//! network tests (each uses a part).
#![allow(dead_code)]

use bloodflow1d::prelude::*;
use bloodflow1d::solver::network::NetworkSolver;

/// Σ over the vessels of ∫ A dz.
pub fn total_volume<M: Model<f64>>(s: &NetworkSolver<f64, M>) -> f64 {
    (0..s.vessel_count()).map(|i| s.volume(i).unwrap()).sum()
}

/// The volume that entered through an end since t = 0 (the inflow at an
/// inlet, minus the outflow at an outlet).
pub fn entered<M: Model<f64>>(s: &NetworkSolver<f64, M>, vessel: usize, side: Side) -> f64 {
    let (left, right) = s.flux_integrals(vessel).unwrap();
    match side {
        Side::Left => left[0],
        Side::Right => -right[0],
    }
}

/// Σ over the network's boundary ends of the volume that entered there.
pub fn boundary_inflow<M: Model<f64>>(s: &NetworkSolver<f64, M>) -> f64 {
    s.topology()
        .boundary_ends()
        .map(|e| entered(s, e.vessel, e.side))
        .sum()
}

/// Σ over junctions of |Σ_j ∫ Q_j dt| into the junction: the volume the
/// junctions created or lost.
pub fn junction_imbalance<M: Model<f64>>(s: &NetworkSolver<f64, M>) -> f64 {
    s.topology()
        .junctions()
        .iter()
        .map(|ends| {
            ends.iter()
                .map(|e| entered(s, e.vessel, e.side))
                .sum::<f64>()
                .abs()
        })
        .sum()
}

/// The classical model on a uniform vessel with the square-root law.
pub type Classical = ClassicalModel<f64, Uniform<f64>, SqrtAreaWall<f64>, PowerLawProfile<f64>>;

/// A straight vessel in svOneDSolver's CGS units with its Olufsen material
/// `MATERIAL MAT1 OLUFSEN 1.06 0.04 0 2.0 1.0e15 -20 1e9` (density,
/// dynamic viscosity, reference pressure, profile exponent, k1, k2, k3):
/// E h / r0 = k1 exp(k2 r0) + k3, and Olufsen's law
/// p = (4/3)(E h / r0)(1 - sqrt(A0/A)) agrees with the square-root law
/// p = β'(sqrt(A/A0) - 1), β' = (4/3) E h / r0, to first order in A - A0
/// (the two differ by O((A/A0 - 1)²), here below 1e-11 relative, as the wall
/// is near-rigid: p / β' < 1e-5). Profile exponent 2 is Poiseuille flow:
/// friction 8 π μ.
pub fn sv_vessel(length: f64, area: f64) -> Classical {
    let r0 = (area / std::f64::consts::PI).sqrt();
    let eh_over_r0 = 1.0e15 * (-20.0 * r0).exp() + 1.0e9;
    let beta = 4.0 / 3.0 * eh_over_r0;
    // G = β' / sqrt(A0) in p = G (sqrt(A) - sqrt(A0))
    let wall = SqrtAreaWall::new(beta / area.sqrt(), 0.0).unwrap();
    let fluid = Fluid::with_dynamic_viscosity(1.06, 0.04).unwrap();
    ClassicalModel::new(
        Vessel::new(
            Uniform::new(length, r0).unwrap(),
            wall,
            PowerLawProfile::poiseuille(),
            fluid,
        )
        .unwrap(),
    )
}

/// svOneDSolver's bifurcation parent (seg0: L 8.6, area 2.3235) on
/// `elements` elements.
pub fn sv_parent(elements: usize) -> SolverBuilder<f64, Classical> {
    SolverBuilder::new(sv_vessel(8.6, 2.32352192659501)).elements(elements)
}

/// One of its daughters (seg1, seg2: L 8.5, area 1.131).
pub fn sv_daughter(elements: usize) -> SolverBuilder<f64, Classical> {
    SolverBuilder::new(sv_vessel(8.5, 1.13097335529233)).elements(elements)
}
