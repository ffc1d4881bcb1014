//! Checks of a user's geometry or wall law against itself: analytic
//! derivatives, the flux potential, the inverse of the tube law and the
//! geometric source, each compared with finite differences of the
//! implementation's own primary function, naming the first inconsistency.
//!
//! May import: the scalar, [`crate::error`] and the physics.

use crate::Real;
use crate::error::Error;
use crate::physics::geometry::{Geometry, radius_difference};
use crate::physics::wall::{GeometryPoint, WallLaw};

/// Relative agreement asked of an analytic quantity and its difference
/// estimate (the differences are good to about 1e-9 in f64).
const TOLERANCE: f64 = 1e-6;

/// A difference estimate and a bound on its error: the estimate at step h
/// and its change when the step doubles (the truncation error of the
/// estimate at h is smaller than that change, for any order of accuracy).
fn with_error<T: Real>(estimate: impl Fn(T) -> T, h: T) -> (T, T) {
    let (a, b) = (estimate(h), estimate(h + h));
    (a, (a - b).abs())
}

/// `value` agrees with the difference estimate `expected` (of error bound
/// `error`) within TOLERANCE × (|expected| + scale) plus that bound.
fn compare<T: Real>(
    what: &'static str,
    z: T,
    at: T,
    value: T,
    (expected, error): (T, T),
    scale: T,
) -> Result<(), Error> {
    let (v, e, s) = (value.as_f64(), expected.as_f64(), scale.as_f64().abs());
    if v.is_finite() && (v - e).abs() <= TOLERANCE * (e.abs() + s) + error.as_f64() {
        Ok(())
    } else {
        Err(Error::InconsistentImplementation {
            what,
            z: z.as_f64(),
            at: at.as_f64(),
            value: v,
            expected: e,
        })
    }
}

/// Checks a geometry at `samples` (>= 2) evenly spaced points of [0, L]:
/// R0 positive and finite, R0' and R0'' equal to fourth-order differences of
/// R0 within 1e-6 of the largest |R0'| (|R0''|) along the vessel plus R0/L
/// (R0/L²).
///
/// ```
/// use bloodflow1d::physics::check::check_geometry;
/// use bloodflow1d::physics::geometry::{Geometry, PaperStenosis};
/// check_geometry(&PaperStenosis::new(6.0, 0.18, 0.5).unwrap(), 201).unwrap();
///
/// struct Wrong;
/// impl Geometry<f64> for Wrong {
///     fn length(&self) -> f64 { 1.0 }
///     fn radius(&self, z: f64) -> f64 { 1.0 + z * z }
///     fn radius_derivative(&self, z: f64) -> f64 { z } // should be 2 z
/// }
/// let e = check_geometry(&Wrong, 11).unwrap_err();
/// assert!(e.to_string().contains("Geometry::radius_derivative"));
/// ```
pub fn check_geometry<T: Real, G: Geometry<T> + ?Sized>(
    geometry: &G,
    samples: usize,
) -> Result<(), Error> {
    let l = geometry.length();
    let n = samples.max(2);
    let z = |i: usize| l * T::of_usize(i) / T::of_usize(n - 1);
    let h = l * T::of(T::epsilon().as_f64().powf(0.25));
    let mut differences = Vec::with_capacity(n);
    for i in 0..n {
        let r = geometry.radius(z(i));
        if !(r > T::zero() && r.is_finite()) {
            return Err(Error::InvalidGeometry {
                z: z(i).as_f64(),
                radius: r.as_f64(),
            });
        }
        differences.push((
            with_error(|h| radius_difference(geometry, z(i), h, false), h),
            with_error(
                |h| radius_difference(geometry, z(i), h, true),
                h * T::of(3.0),
            ),
        ));
    }
    // errors are judged against the largest derivative along the vessel
    // (a stenosis concentrates R0'' where R0 varies)
    let (s1, s2) = differences
        .iter()
        .fold((T::zero(), T::zero()), |(a, b), (d1, d2)| {
            (a.max(d1.0.abs()), b.max(d2.0.abs()))
        });
    for (i, &(d1, d2)) in differences.iter().enumerate() {
        let (z, r) = (z(i), geometry.radius(z(i)));
        compare(
            "Geometry::radius_derivative",
            z,
            z,
            geometry.radius_derivative(z),
            d1,
            s1 + r / l,
        )?;
        compare(
            "Geometry::radius_second_derivative",
            z,
            z,
            geometry.radius_second_derivative(z),
            d2,
            s2 + r / (l * l),
        )?;
    }
    Ok(())
}

/// Checks a wall law on a geometry at `samples` (>= 2) positions and the
/// areas A0 × {0.5, 0.8, 1, 1.25, 2}: ∂p1/∂A and A ∂p1/∂A against
/// differences of p1 in A; ∂I/∂A = A ∂p1/∂A (the flux potential); the area
/// at p1(A) is A; S_geo = ∂I/∂z|_A - A ∂p1/∂z|_A with the z-derivatives by
/// differences of the wall data built at z ± h; dS_geo/dA against
/// differences. All within 1e-6 relative.
///
/// ```
/// use bloodflow1d::physics::check::check_wall_law;
/// use bloodflow1d::physics::geometry::PaperStenosis;
/// use bloodflow1d::physics::wall::SqrtAreaWall;
/// let wall = SqrtAreaWall::thin_shell_local(0.06, 5.02e6, 0.5, 0.0).unwrap();
/// check_wall_law(&wall, &PaperStenosis::new(6.0, 0.18, 0.5).unwrap(), 101).unwrap();
/// ```
pub fn check_wall_law<T: Real, W: WallLaw<T>, G: Geometry<T> + ?Sized>(
    wall: &W,
    geometry: &G,
    samples: usize,
) -> Result<(), Error> {
    let l = geometry.length();
    let n = samples.max(2);
    let eps = T::epsilon().as_f64();
    for i in 0..n {
        let z = l * T::of_usize(i) / T::of_usize(n - 1);
        let point = wall.point(&GeometryPoint::of(geometry, z));
        let a0 = wall.reference_area(&point);
        // second-order differences in z that stay inside [0, L]: central,
        // or one-sided at the ends
        let d_dz = |f: &dyn Fn(&W::Point) -> T, hz: T| {
            let stencil = if z - hz - hz < T::zero() {
                [
                    (z, -T::of(1.5)),
                    (z + hz, T::of(2.0)),
                    (z + hz + hz, -T::of(0.5)),
                ]
            } else if z + hz + hz > l {
                [
                    (z, T::of(1.5)),
                    (z - hz, -T::of(2.0)),
                    (z - hz - hz, T::of(0.5)),
                ]
            } else {
                [(z - hz, -T::of(0.5)), (z + hz, T::of(0.5)), (z, T::zero())]
            };
            stencil.iter().fold(T::zero(), |s, &(x, w)| {
                s + f(&wall.point(&GeometryPoint::of(geometry, x))) * w / hz
            })
        };
        let hz = l * T::of(eps.powf(1.0 / 3.0));
        for f in [0.5, 0.8, 1.0, 1.25, 2.0] {
            let a = a0 * T::of(f);
            let h = T::difference_step() * a;
            let p = |x: T| wall.pressure(x, &point);
            let d_da = |f: &dyn Fn(T) -> T| with_error(|h| (f(a + h) - f(a - h)) / (h + h), h);
            let dp = d_da(&p);
            let stiffness = (a * dp.0, a * dp.1);
            compare(
                "WallLaw::pressure_derivative",
                z,
                a,
                wall.pressure_derivative(a, &point),
                dp,
                T::zero(),
            )?;
            compare(
                "WallLaw::area_stiffness",
                z,
                a,
                wall.area_stiffness(a, &point),
                stiffness,
                T::zero(),
            )?;
            let di = d_da(&|x| wall.flux_potential(x, &point));
            compare(
                "WallLaw::flux_potential (dI/dA = A dp1/dA)",
                z,
                a,
                di.0,
                (stiffness.0, stiffness.1 + di.1),
                T::zero(),
            )?;
            let back = wall.area(p(a), &point).unwrap_or(T::nan());
            compare(
                "WallLaw::area (the inverse of pressure)",
                z,
                a,
                back,
                (a, T::zero()),
                T::zero(),
            )?;
            // S_geo from its definition, by differences in z at fixed A
            let source = |hz: T| {
                d_dz(&|q| wall.flux_potential(a, q), hz) - a * d_dz(&|q| wall.pressure(a, q), hz)
            };
            let expected = with_error(source, hz);
            let (di_dz, dp_dz) = (
                d_dz(&|q| wall.flux_potential(a, q), hz),
                d_dz(&|q| wall.pressure(a, q), hz),
            );
            // where R0' vanishes both terms are rounding: allow for what
            // rounding I and A p1 to ε leaves in their difference quotients
            let rounding = T::epsilon()
                * T::of(4.0)
                * (wall.flux_potential(a, &point).abs() + (a * p(a)).abs())
                / hz;
            let scale = di_dz.abs() + (a * dp_dz).abs() + rounding / T::of(TOLERANCE);
            compare(
                "WallLaw::geometric_source",
                z,
                a,
                wall.geometric_source(a, &point),
                expected,
                scale,
            )?;
            let ds = d_da(&|x| wall.geometric_source(x, &point));
            compare(
                "WallLaw::geometric_source_derivative",
                z,
                a,
                wall.geometric_source_derivative(a, &point),
                ds,
                scale / a,
            )?;
        }
    }
    Ok(())
}
