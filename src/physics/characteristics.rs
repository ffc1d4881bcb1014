//! Characteristics of a blood-flow model: the integral curves of its
//! eigenvector fields in the (A, Q) plane, along which the other family's
//! generalised Riemann invariant is constant.
//!
//! The curve of family f through a state is dQ/dA = λ_f(A, Q): in closed
//! form where the model has it ([`Model::integral_curve`]; α = 1 with the
//! square-root law), else followed with RK4, which needs only the model's
//! eigenvalues and so works for any tube law and closure, and for α ≠ 1
//! where no closed-form Riemann invariants exist. The boundary conditions
//! ([`crate::boundary`]) and the junctions ([`crate::network`]) build on
//! these curves.
//!
//! May import: the scalar, the numerics' [`State`] and
//! `Side`, and the models.

use crate::Real;
use crate::numerics::ends::Side;
use crate::numerics::law::State;
use crate::physics::model::Model;

/// Index of the family entering the domain at `side`: λ+ (1) at the left
/// end, λ- (0) at the right end.
pub fn incoming_family(side: Side) -> usize {
    match side {
        Side::Left => 1,
        Side::Right => 0,
    }
}

/// Whether the state is subsonic (λ- < 0 < λ+), so that one condition at
/// an end determines the boundary state.
pub fn is_subsonic<T: Real, M: Model<T>>(model: &M, u: &State<T>, p: &M::Point) -> bool {
    let [lm, lp] = model.eigenvalues(u, p);
    lm < T::zero() && lp > T::zero()
}

/// RK4 substeps used to follow an integral curve over Q.
const CURVE_STEPS: usize = 8;
/// The longest RK4 step over A, as a fraction of the smaller end area:
/// a curve over ΔA takes ⌈64 |ΔA| / A⌉ steps (at least one, at most 64).
/// Junction and outlet states lie a fraction of a percent from the trace,
/// where one step is exact to rounding (its error is O((ΔA/A)^5)), and the
/// step count changes only where that error is below 1e-9 relative.
const AREA_STEPS_PER_UNIT: f64 = 64.0;
/// Newton iterations allowed when solving along a curve.
const NEWTON_ITERATIONS: usize = 50;

/// Eigenvalue `family` (0: λ-, 1: λ+) of the model at (A, Q).
#[inline]
pub fn eigenvalue<T: Real, M: Model<T>>(model: &M, family: usize, a: T, q: T, p: &M::Point) -> T {
    model.eigenvalues(&State::new(a, q), p)[family]
}

/// Integrates dy/dx = f(x, y) from (x0, y0) to x1 with `steps` RK4 steps.
#[inline]
fn rk4<T: Real>(x0: T, y0: T, x1: T, steps: usize, f: impl Fn(T, T) -> T) -> T {
    let h = (x1 - x0) / T::of_usize(steps);
    let half = T::of(0.5);
    let (mut x, mut y) = (x0, y0);
    for _ in 0..steps {
        let k1 = f(x, y);
        let k2 = f(x + half * h, y + half * h * k1);
        let k3 = f(x + half * h, y + half * h * k2);
        let k4 = f(x + h, y + h * k3);
        y += h / T::of(6.0) * (k1 + T::of(2.0) * (k2 + k3) + k4);
        x += h;
    }
    y
}

/// Follows the integral curve of r = (1, λ_family) from `start` to Q = q
/// (dA/dQ = 1/λ): where the model has the curve in closed form
/// ([`Model::integral_curve`]), Newton's method for the area at which its
/// flow is q (dQ/dA = λ along the curve), else RK4 over Q.
pub fn curve_to_flow<T: Real, M: Model<T>>(
    model: &M,
    family: usize,
    start: &State<T>,
    q: T,
    p: &M::Point,
) -> State<T> {
    if model.integral_curve(family, start, start[0], p).is_some() {
        // Q(A) is monotone and convex (concave) along the λ+ (λ-) curve, so
        // Newton from the subsonic start reaches the subsonic state of flow
        // q if there is one; if it fails there is none, and the area is NaN
        // (the caller's admissibility check names the end)
        let on_curve = solve_on_curve(
            model,
            family,
            start,
            p,
            |u| u[1] - q,
            |u| eigenvalue(model, family, u[0], u[1], p),
        );
        return State::new(on_curve.map_or(T::nan(), |u| u[0]), q);
    }
    let a = rk4(start[1], start[0], q, CURVE_STEPS, |q, a| {
        T::one() / eigenvalue(model, family, a, q, p)
    });
    State::new(a, q)
}

/// Follows the integral curve of r = (1, λ_family) from `start` to area `a`
/// (dQ/dA = λ): in closed form where the model has it
/// ([`Model::integral_curve`]: α = 1 with the square-root law), else by RK4.
pub fn curve_to_area<T: Real, M: Model<T>>(
    model: &M,
    family: usize,
    start: &State<T>,
    a: T,
    p: &M::Point,
) -> State<T> {
    if let Some(u) = model.integral_curve(family, start, a, p) {
        return u;
    }
    let scale = start[0].abs().min(a.abs());
    let steps = (T::of(AREA_STEPS_PER_UNIT) * (a - start[0]).abs() / scale)
        .ceil()
        .as_f64();
    // NaN (a non-finite target) takes one step and yields NaN, as it should
    let steps = if steps >= AREA_STEPS_PER_UNIT {
        AREA_STEPS_PER_UNIT as usize
    } else if steps >= 1.0 {
        steps as usize
    } else {
        1
    };
    let q = rk4(start[0], start[1], a, steps, |a, q| {
        eigenvalue(model, family, a, q, p)
    });
    State::new(a, q)
}

/// Newton's method for the area a at which g(curve(a)) = 0, where the curve
/// is that of `family` through `interior`; `slope` gives dg/da along the
/// curve. `None` if the iteration leaves A > 0 or does not converge.
pub fn solve_on_curve<T: Real, M: Model<T>>(
    model: &M,
    family: usize,
    interior: &State<T>,
    p: &M::Point,
    g: impl Fn(&State<T>) -> T,
    slope: impl Fn(&State<T>) -> T,
) -> Option<State<T>> {
    // Converged once a step is below 1e-10 relative (or what the scalar
    // resolves, see `Real::resolvable`); Newton's quadratic
    // convergence makes the one further step exact to rounding, and a
    // stricter test could be defeated by rounding noise in g.
    let mut u = *interior;
    let mut converged = false;
    for _ in 0..NEWTON_ITERATIONS {
        let step = g(&u) / slope(&u);
        let next = u[0] - step;
        if !(next > T::zero() && next.is_finite()) {
            return None;
        }
        u = curve_to_area(model, family, interior, next, p);
        if converged {
            return Some(u);
        }
        converged = step.abs() <= T::resolvable(1e-10) * next;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numerics::law::BalanceLaw;
    use crate::physics::closure::PowerLawProfile;
    use crate::physics::fluid::Fluid;
    use crate::physics::geometry::Uniform;
    use crate::physics::model::ClassicalModel;
    use crate::physics::vessel::Vessel;
    use crate::physics::wall::SqrtAreaWall;

    type TestModel = ClassicalModel<f64, Uniform<f64>, SqrtAreaWall<f64>, PowerLawProfile<f64>>;

    /// A model with closed-form curves: α = 1 with the square-root law.
    fn closed_form_model() -> TestModel {
        let closure = PowerLawProfile::from_gamma(9.0)
            .unwrap()
            .with_momentum_coefficient(1.0)
            .unwrap();
        let vessel = Vessel::new(
            Uniform::new(0.1, 5e-3).unwrap(),
            SqrtAreaWall::thin_shell(5e-4, 4e5, 0.5, 5e-3, 0.0).unwrap(),
            closure,
            Fluid::with_dynamic_viscosity(1060.0, 4e-3).unwrap(),
        )
        .unwrap();
        ClassicalModel::new(vessel)
    }

    #[test]
    fn the_flow_on_the_closed_form_curve_matches_a_fine_numerical_integration() {
        let model = closed_form_model();
        let p = model.point(0.05);
        let a0 = model.reference_area(&p);
        let c0 = model.eigenvalues(&State::new(a0, 0.0), &p)[1];
        let start = State::new(1.05 * a0, 3e-5);
        for family in [0, 1] {
            for dq in [-0.3, -1e-4, 1e-4, 0.3] {
                let q = start[1] + dq * a0 * c0;
                let u = curve_to_flow(&model, family, &start, q, &p);
                // an independent RK4 integration of dA/dQ = 1/λ with 20000 steps
                let n = 20000;
                let h = (q - start[1]) / n as f64;
                let (mut y, mut a) = (start[1], start[0]);
                let f = |q: f64, a: f64| 1.0 / model.eigenvalues(&State::new(a, q), &p)[family];
                for _ in 0..n {
                    let k1 = f(y, a);
                    let k2 = f(y + 0.5 * h, a + 0.5 * h * k1);
                    let k3 = f(y + 0.5 * h, a + 0.5 * h * k2);
                    let k4 = f(y + h, a + h * k3);
                    a += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
                    y += h;
                }
                assert_eq!(u[1], q);
                assert!(
                    (u[0] - a).abs() < 1e-12 * a0,
                    "family {family}, dQ = {dq} A0 c0: {} vs {a}",
                    u[0]
                );
            }
        }
    }

    #[test]
    fn a_flow_no_subsonic_state_carries_has_no_area() {
        let model = closed_form_model();
        let p = model.point(0.05);
        let a0 = model.reference_area(&p);
        let c0 = model.eigenvalues(&State::new(a0, 0.0), &p)[1];
        let start = State::new(a0, 0.0);
        // from rest along the λ+ curve Q = 4 A0 c0 x (x^(1/4) - 1), x = A/A0,
        // whose minimum, at the sonic state x = (4/5)^4, is -0.328 A0 c0: a
        // flow of -A0 c0 is out of reach, as is A0 c0 along the λ- curve
        for (family, q) in [(1, -a0 * c0), (0, a0 * c0)] {
            let u = curve_to_flow(&model, family, &start, q, &p);
            assert!(u[0].is_nan(), "family {family}: A = {}", u[0]);
            assert_eq!(u[1], q);
        }
        // a flow within reach has an area
        let u = curve_to_flow(&model, 1, &start, -0.1 * a0 * c0, &p);
        assert!(u[0] > 0.0 && u[0] < a0);
    }

    #[test]
    fn the_closed_form_curve_matches_a_fine_numerical_integration() {
        let model = closed_form_model();
        let p = model.point(0.05);
        let a0 = model.reference_area(&p);
        let start = State::new(1.05 * a0, 3e-5);
        for family in [0, 1] {
            for ratio in [0.7, 0.999, 1.001, 1.4] {
                let a = ratio * start[0];
                let exact = model.integral_curve(family, &start, a, &p).unwrap();
                // an independent RK4 integration of dQ/dA = λ with 4000 steps
                let n = 4000;
                let h = (a - start[0]) / n as f64;
                let (mut x, mut q) = (start[0], start[1]);
                let f = |x: f64, q: f64| model.eigenvalues(&State::new(x, q), &p)[family];
                for _ in 0..n {
                    let k1 = f(x, q);
                    let k2 = f(x + 0.5 * h, q + 0.5 * h * k1);
                    let k3 = f(x + 0.5 * h, q + 0.5 * h * k2);
                    let k4 = f(x + h, q + h * k3);
                    q += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
                    x += h;
                }
                let scale = a0 * model.eigenvalues(&State::new(a0, 0.0), &p)[1];
                assert!(
                    (exact[1] - q).abs() < 1e-13 * scale,
                    "family {family}, A/A_i = {ratio}: {} vs {q}",
                    exact[1]
                );
            }
        }
        // α ≠ 1: no closed form, the curve is followed numerically
        let mut vessel = model.vessel().clone();
        vessel.closure = PowerLawProfile::from_gamma(9.0).unwrap();
        let profile = ClassicalModel::new(vessel);
        assert!(profile.integral_curve(0, &start, a0, &p).is_none());
    }
}
