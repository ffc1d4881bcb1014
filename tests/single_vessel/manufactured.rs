//! Acceptance 1: observed L2 convergence order >= k + 0.8 for k = 1, 2, 3,
//! both models, against a manufactured solution on a smooth stenotic R0(z)
//! and on a linear taper (R0' != 0 at both ends, where the boundary
//! conditions meet the extended model's non-conservative source).
//!
//! The exact solution and its forcing come from `tests/common/mms.rs`,
//! derived symbolically with sympy from the equations of SPEC section 4
//! (see `tests/common/mms_derivation.py`); nothing here is computed by the
//! code under test except the numerical solution.

use crate::common;

use bloodflow1d::numerics::basis::gauss_legendre;
use bloodflow1d::numerics::source::{Forced, Pointwise};
use bloodflow1d::physics::loss::{ExpansionLoss, WithLoss};
use bloodflow1d::prelude::*;
use common::mms;

/// The manufactured geometry as a user-defined [`Geometry`].
#[derive(Clone, Copy)]
struct MmsGeometry;

impl Geometry<f64> for MmsGeometry {
    fn length(&self) -> f64 {
        mms::LENGTH
    }
    fn radius(&self, z: f64) -> f64 {
        mms::r0(z)
    }
    fn radius_derivative(&self, z: f64) -> f64 {
        mms::dr0(z)
    }
    fn radius_second_derivative(&self, z: f64) -> f64 {
        mms::d2r0(z)
    }
}

type MmsVessel = Vessel<f64, MmsGeometry, SqrtAreaWall<f64>, PowerLawProfile<f64>>;

fn vessel() -> MmsVessel {
    Vessel::new(
        MmsGeometry,
        SqrtAreaWall::new(mms::STIFFNESS_G, 0.0).unwrap(),
        PowerLawProfile::from_gamma(mms::GAMMA).unwrap(),
        Fluid::new(mms::RHO, mms::NU).unwrap(),
    )
    .unwrap()
}

const FINAL_TIME: f64 = 0.25;

/// The taper of the second manufactured case: R0 = 0.25 at z = 0 to 0.18 at
/// z = 1 (written out here, independently of `LinearTaper`).
const TAPER_INLET: f64 = 0.25;
const TAPER_OUTLET: f64 = 0.18;

fn taper_radius(z: f64) -> f64 {
    TAPER_INLET + (TAPER_OUTLET - TAPER_INLET) * z / mms::LENGTH
}

const TAPER_SLOPE: f64 = (TAPER_OUTLET - TAPER_INLET) / mms::LENGTH;

fn taper_vessel() -> Vessel<f64, LinearTaper<f64>, SqrtAreaWall<f64>, PowerLawProfile<f64>> {
    Vessel::new(
        LinearTaper::new(mms::LENGTH, TAPER_INLET, TAPER_OUTLET).unwrap(),
        SqrtAreaWall::new(mms::STIFFNESS_G, 0.0).unwrap(),
        PowerLawProfile::from_gamma(mms::GAMMA).unwrap(),
        Fluid::new(mms::RHO, mms::NU).unwrap(),
    )
    .unwrap()
}

fn taper_exact(z: f64, t: f64) -> [f64; 2] {
    mms::exact_at(z, t, taper_radius(z))
}

fn taper_forcing_classical(z: f64, t: f64) -> [f64; 2] {
    mms::forcing_classical_at(z, t, taper_radius(z), TAPER_SLOPE)
}

fn taper_forcing_extended(z: f64, t: f64) -> [f64; 2] {
    mms::forcing_extended_at(z, t, taper_radius(z), TAPER_SLOPE, 0.0)
}

/// A manufactured case: the exact solution and the forcing of one model.
#[derive(Clone, Copy)]
struct Case {
    exact: fn(f64, f64) -> [f64; 2],
    forcing: fn(f64, f64) -> [f64; 2],
}

const STENOSIS_CLASSICAL: Case = Case {
    exact: mms::exact,
    forcing: mms::forcing_classical,
};
const STENOSIS_EXTENDED: Case = Case {
    exact: mms::exact,
    forcing: mms::forcing_extended,
};
const TAPER_CLASSICAL: Case = Case {
    exact: taper_exact,
    forcing: taper_forcing_classical,
};
const TAPER_EXTENDED: Case = Case {
    exact: taper_exact,
    forcing: taper_forcing_extended,
};

/// The expansion loss's coefficient in the manufactured cases with the loss.
const LOSS_K: f64 = 1.25;

/// The expansion loss's sink at the manufactured state, written out from
/// its definition (docs/theory.md, section 16): downstream of the throat at
/// z = CENTER (R0' > 0, and Q > 0 throughout), widening to A_d at z = L,
/// s = -K A (A_d - A_t)/(A_d + A_t) (2 R0'/R0) / A0^2 Q^2, zero upstream.
fn mms_loss(z: f64, t: f64) -> f64 {
    let dr = mms::dr0(z);
    if dr <= 0.0 {
        return 0.0;
    }
    let [a, q] = mms::exact(z, t);
    assert!(q > 0.0);
    let r = mms::r0(z);
    let a0 = std::f64::consts::PI * r * r;
    let at = std::f64::consts::PI * (mms::RMAX * (1.0 - mms::SEVERITY)).powi(2);
    let ad = std::f64::consts::PI * mms::r0(mms::LENGTH).powi(2);
    -LOSS_K * a * (ad - at) / (ad + at) * (2.0 * dr / r) / (a0 * a0) * q * q
}

fn forcing_classical_with_loss(z: f64, t: f64) -> [f64; 2] {
    let [f0, f1] = mms::forcing_classical(z, t);
    [f0, f1 - mms_loss(z, t)]
}

fn forcing_extended_with_loss(z: f64, t: f64) -> [f64; 2] {
    let [f0, f1] = mms::forcing_extended(z, t);
    [f0, f1 - mms_loss(z, t)]
}

const LOSS_CLASSICAL: Case = Case {
    exact: mms::exact,
    forcing: forcing_classical_with_loss,
};
const LOSS_EXTENDED: Case = Case {
    exact: mms::exact,
    forcing: forcing_extended_with_loss,
};

/// Relative L2 errors of A and Q at FINAL_TIME, measured with a 12-point
/// Gauss rule per element.
fn errors<M: Model<f64>>(
    model: M,
    case: Case,
    elements: usize,
    degree: usize,
    quadrature_points: Option<usize>,
) -> [f64; 2] {
    errors_with(
        model,
        case,
        elements,
        degree,
        quadrature_points,
        Scheme::Plain,
    )
}

/// [`errors`] with a choice of the space discretisation.
fn errors_with<M: Model<f64>>(
    model: M,
    case: Case,
    elements: usize,
    degree: usize,
    quadrature_points: Option<usize>,
    scheme: Scheme,
) -> [f64; 2] {
    let Case { exact, forcing } = case;
    let exact_state = move |z: f64, t: f64| {
        let [a, q] = exact(z, t);
        State::new(a, q)
    };
    let forced = Forced::new(Pointwise, move |z: f64, t: f64| {
        let [f0, f1] = forcing(z, t);
        State::new(f0, f1)
    });
    let builder = SolverBuilder::new(model)
        .scheme(scheme)
        .elements(elements)
        .degree(degree)
        .cfl(0.4)
        .inlet(BoundaryCondition::exterior_state(move |t| {
            exact_state(0.0, t)
        }))
        .outlet(BoundaryCondition::exterior_state(move |t| {
            exact_state(mms::LENGTH, t)
        }))
        .initial_state(move |z| exact_state(z, 0.0))
        .source_discretization(forced);
    let builder = match quadrature_points {
        Some(n) => builder.quadrature_points(n),
        None => builder,
    };
    // The time error must stay below the spatial one: SSP-RK3 for k <= 2,
    // the classical fourth-order scheme for k = 3.
    let builder = if degree >= 3 {
        builder.time_stepper(ClassicalRk4)
    } else {
        builder
    };
    let mut solver = builder.build().unwrap();
    solver.advance_to(FINAL_TIME).unwrap();
    assert!((solver.time() - FINAL_TIME).abs() < 1e-12);

    let (x, w) = gauss_legendre(12);
    let mut err = [0.0; 2];
    let mut norm = [0.0; 2];
    let nodes = solver.mesh().nodes().to_vec();
    for e in 0..elements {
        let (z0, z1) = (nodes[e], nodes[e + 1]);
        for (xq, wq) in x.iter().zip(&w) {
            let z = 0.5 * (z0 + z1) + 0.5 * (z1 - z0) * xq;
            let (u, _) = solver.state_at(z).unwrap();
            let ex = exact_state(z, FINAL_TIME);
            for v in 0..2 {
                err[v] += wq * 0.5 * (z1 - z0) * (u[v] - ex[v]).powi(2);
                norm[v] += wq * 0.5 * (z1 - z0) * ex[v].powi(2);
            }
        }
    }
    [(err[0] / norm[0]).sqrt(), (err[1] / norm[1]).sqrt()]
}

fn check_order<M: Model<f64>>(
    name: &str,
    make: impl Fn() -> M,
    case: Case,
    degree: usize,
    meshes: &[usize],
) {
    check_order_with(name, make, case, degree, meshes, Scheme::Plain);
}

/// [`check_order`] with a choice of the space discretisation.
fn check_order_with<M: Model<f64>>(
    name: &str,
    make: impl Fn() -> M,
    case: Case,
    degree: usize,
    meshes: &[usize],
    scheme: Scheme,
) {
    let errs: Vec<[f64; 2]> = meshes
        .iter()
        .map(|&n| errors_with(make(), case, n, degree, None, scheme))
        .collect();
    for i in 1..meshes.len() {
        let ratio = meshes[i] as f64 / meshes[i - 1] as f64;
        let order: Vec<f64> = (0..2)
            .map(|v| (errs[i - 1][v] / errs[i][v]).ln() / ratio.ln())
            .collect();
        eprintln!(
            "{name} k={degree} N={}: errors A {:.3e} Q {:.3e}, orders {:.2} {:.2}",
            meshes[i], errs[i][0], errs[i][1], order[0], order[1]
        );
        if i == meshes.len() - 1 {
            for (v, o) in order.iter().enumerate() {
                assert!(
                    *o >= degree as f64 + 0.8,
                    "{name} k={degree}: observed order {o:.3} of variable {v} < k + 0.8 \
                     (errors {:?})",
                    errs
                );
            }
        }
    }
}

const MESHES: [&[usize]; 3] = [&[10, 20, 40, 80], &[10, 20, 40, 80, 160], &[8, 16, 32, 64]];

#[test]
fn classical_model_converges_at_order_k_plus_one() {
    for k in 1..=3 {
        check_order(
            "classical",
            || ClassicalModel::new(vessel()),
            STENOSIS_CLASSICAL,
            k,
            MESHES[k - 1],
        );
    }
}

#[test]
fn extended_model_converges_at_order_k_plus_one() {
    for k in 1..=3 {
        check_order(
            "extended",
            || ExtendedModel::new(vessel()),
            STENOSIS_EXTENDED,
            k,
            MESHES[k - 1],
        );
    }
}

/// The well-balanced schemes (issue 12, at rest and moving) keep order
/// k + 1 for both models on the manufactured stenosis, whose solution is
/// far from rest and from any inviscid steady flow.
#[test]
fn the_well_balanced_schemes_keep_the_convergence_order() {
    for scheme in [Scheme::WellBalanced, Scheme::WellBalancedMoving] {
        well_balanced_orders(scheme);
    }
}

fn well_balanced_orders(scheme: Scheme) {
    for k in 1..=3 {
        check_order_with(
            &format!("classical {}", scheme.name()),
            || ClassicalModel::new(vessel()),
            STENOSIS_CLASSICAL,
            k,
            MESHES[k - 1],
            scheme,
        );
        check_order_with(
            &format!("extended {}", scheme.name()),
            || ExtendedModel::new(vessel()),
            STENOSIS_EXTENDED,
            k,
            MESHES[k - 1],
            scheme,
        );
    }
}

/// R0' != 0 at both ends: the boundary states meet the extended model's
/// non-conservative source there, and the jump term at the ends keeps the
/// order.
#[test]
fn tapered_vessel_converges_at_order_k_plus_one() {
    for k in 1..=3 {
        check_order(
            "classical taper",
            || ClassicalModel::new(taper_vessel()),
            TAPER_CLASSICAL,
            k,
            MESHES[k - 1],
        );
        check_order(
            "extended taper",
            || ExtendedModel::new(taper_vessel()),
            TAPER_EXTENDED,
            k,
            MESHES[k - 1],
        );
    }
}

/// With the distributed expansion loss switched on (acting downstream of
/// the manufactured stenosis' throat), both models keep order k + 1.
#[test]
fn the_expansion_loss_keeps_the_convergence_order() {
    let loss = || ExpansionLoss::new(LOSS_K).unwrap();
    for k in 1..=3 {
        check_order(
            "classical + expansion loss",
            || WithLoss::new(ClassicalModel::new(vessel()), loss()).unwrap(),
            LOSS_CLASSICAL,
            k,
            MESHES[k - 1],
        );
        check_order(
            "extended + expansion loss",
            || WithLoss::new(ExtendedModel::new(vessel()), loss()).unwrap(),
            LOSS_EXTENDED,
            k,
            MESHES[k - 1],
        );
    }
    // and the loss matters: without it in the forcing the error stays
    let e = errors(
        WithLoss::new(ClassicalModel::new(vessel()), loss()).unwrap(),
        STENOSIS_CLASSICAL,
        40,
        2,
        None,
    );
    assert!(e[1] > 1e-3, "loss left out of the forcing: error {e:?}");
}

/// The forcing is specific to each model: the wrong one must not converge.
#[test]
fn wrong_forcing_does_not_converge() {
    let e = errors(
        ExtendedModel::new(vessel()),
        STENOSIS_CLASSICAL,
        40,
        2,
        None,
    );
    assert!(
        e[1] > 1e-3,
        "extended model with classical forcing: error {e:?}"
    );
}

/// The default quadrature, max(k + 2, ⌈3k/2⌉) points, is as accurate as
/// heavy over-integration with 2k + 3 points: on meshes where the error is
/// well above round-off, the two errors agree to better than 1 %, i.e. the
/// quadrature error is negligible against the discretisation error.
#[test]
fn default_quadrature_matches_over_integration() {
    for (k, n) in [(1, 40), (2, 40), (3, 16), (4, 8)] {
        let default = errors(ExtendedModel::new(vessel()), STENOSIS_EXTENDED, n, k, None);
        let over = errors(
            ExtendedModel::new(vessel()),
            STENOSIS_EXTENDED,
            n,
            k,
            Some(2 * k + 3),
        );
        let points = bloodflow1d::solver::default_quadrature_points(k);
        for v in 0..2 {
            let rel = (default[v] / over[v] - 1.0).abs();
            eprintln!(
                "k={k} N={n} variable {v}: error {:.4e} with {points} points, {:.4e} with {}, \
                 relative difference {rel:.1e}",
                default[v],
                over[v],
                2 * k + 3
            );
            assert!(
                rel < 1e-2,
                "k={k}: default quadrature error {} differs from over-integrated {} by {rel}",
                default[v],
                over[v]
            );
        }
    }
}
