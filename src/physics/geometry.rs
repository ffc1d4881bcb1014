//! Vessel geometry: the reference (unloaded) lumen radius R0(z) on [0, L].
//!
//! A [`Geometry`] gives R0 and, when it can, R0' and R0'' analytically; the
//! models need all three (the extended model's Coriolis correction uses
//! (R0')^2 and its derivative R0' R0'', the viscous pressure correction uses
//! d^2/dz^2 ln R0). A geometry that gives only R0 gets fourth-order finite
//! differences inside [0, L] ([`radius_derivatives_by_differences`]).
//! Positivity of R0 is checked where the solver samples it; a user's
//! analytic derivatives can be checked against differences with
//! [`crate::physics::check::check_geometry`].

use crate::Real;
use crate::error::{ParameterError, check};
use crate::numerics::spline::CubicSpline;

/// Reference radius R0(z) of a vessel of length L, with its derivatives.
///
/// Only `length` and `radius` are required; the derivatives default to
/// fourth-order differences that sample R0 inside [0, L] only (one-sided
/// near the ends; see [`radius_derivatives_by_differences`]).
/// Give them analytically when you can: they are exact and cheaper.
///
/// ```
/// use bloodflow1d::physics::geometry::Geometry;
/// struct Bulge;
/// impl Geometry<f64> for Bulge {
///     fn length(&self) -> f64 { 2.0 }
///     fn radius(&self, z: f64) -> f64 { 0.3 + 0.1 * (std::f64::consts::PI * z).sin() }
/// }
/// let exact = 0.1 * std::f64::consts::PI * (std::f64::consts::PI * 0.0).cos();
/// assert!((Bulge.radius_derivative(0.0) - exact).abs() < 1e-8);
/// ```
pub trait Geometry<T: Real> {
    /// Vessel length L (z runs over [0, L]).
    fn length(&self) -> T;
    /// Reference radius R0(z).
    fn radius(&self, z: T) -> T;
    /// dR0/dz (default: differences, see the trait docs).
    fn radius_derivative(&self, z: T) -> T {
        radius_derivatives_by_differences(self, z).0
    }
    /// d^2 R0/dz^2 (default: differences, see the trait docs).
    fn radius_second_derivative(&self, z: T) -> T {
        radius_derivatives_by_differences(self, z).1
    }
    /// The positions in (0, L) where R0 or one of its derivatives jumps
    /// (a step, a kink), ascending; empty by default (a smooth R0). There
    /// [`Geometry::radius`] and its derivatives give the limit from the
    /// right and [`Geometry::left_limit`] the limit from the left. The
    /// solvers place mesh nodes at breakpoints and couple the two sides
    /// through the law's steady states
    /// ([`crate::numerics::breakpoint`]).
    fn breakpoints(&self) -> Vec<T> {
        Vec::new()
    }
    /// (R0, R0', R0'') as z is approached from the left: the values at z
    /// except at a breakpoint.
    fn left_limit(&self, z: T) -> [T; 3] {
        [
            self.radius(z),
            self.radius_derivative(z),
            self.radius_second_derivative(z),
        ]
    }
}

/// (R0', R0'') at z by fourth-order differences of R0 that sample only
/// [0, L]: central stencils inside, one-sided ones within two steps of an
/// end. The steps, ε^(1/4) L for R0' and 3 ε^(1/4) L for R0'' (1.2e-4 L and
/// 3.7e-4 L in f64), are smaller than the ones that would balance
/// truncation against rounding for a feature as long as the vessel, so that
/// a stenosis a twentieth of the vessel long is still resolved (rounding
/// then costs about 1e-12 relative).
pub fn radius_derivatives_by_differences<T: Real, G: Geometry<T> + ?Sized>(
    geometry: &G,
    z: T,
) -> (T, T) {
    let h = geometry.length() * T::of(T::epsilon().as_f64().powf(0.25));
    (
        radius_difference(geometry, z, h, false),
        radius_difference(geometry, z, h * T::of(3.0), true),
    )
}

/// The fourth-order difference estimate of R0' (or R0'' if `second`) at z
/// with step h, sampling only [0, L].
pub(crate) fn radius_difference<T: Real, G: Geometry<T> + ?Sized>(
    geometry: &G,
    z: T,
    h: T,
    second: bool,
) -> T {
    let l = geometry.length();
    let r = |x: T| geometry.radius(x);
    {
        let twelve = T::of(12.0);
        let inside = z - h * T::of(2.0) >= T::zero() && z + h * T::of(2.0) <= l;
        if inside {
            let (m2, m1, p1, p2) = (r(z - h - h), r(z - h), r(z + h), r(z + h + h));
            if second {
                (-m2 + T::of(16.0) * (m1 + p1) - T::of(30.0) * r(z) - p2) / (twelve * h * h)
            } else {
                (m2 - T::of(8.0) * m1 + T::of(8.0) * p1 - p2) / (twelve * h)
            }
        } else {
            // one-sided, into the vessel: s = +1 from the left end, -1 from the right
            let s = if z - h * T::of(2.0) < T::zero() {
                h
            } else {
                -h
            };
            let f = |k: f64| r(z + s * T::of(k));
            if second {
                (T::of(45.0) * f(0.0) - T::of(154.0) * f(1.0) + T::of(214.0) * f(2.0)
                    - T::of(156.0) * f(3.0)
                    + T::of(61.0) * f(4.0)
                    - T::of(10.0) * f(5.0))
                    / (twelve * h * h)
            } else {
                (-T::of(25.0) * f(0.0) + T::of(48.0) * f(1.0) - T::of(36.0) * f(2.0)
                    + T::of(16.0) * f(3.0)
                    - T::of(3.0) * f(4.0))
                    / (twelve * s)
            }
        }
    }
}

macro_rules! delegate_geometry {
    ($($pointer:ty),*) => {$(
        impl<T: Real, G: Geometry<T> + ?Sized> Geometry<T> for $pointer {
            fn length(&self) -> T {
                (**self).length()
            }
            fn radius(&self, z: T) -> T {
                (**self).radius(z)
            }
            fn radius_derivative(&self, z: T) -> T {
                (**self).radius_derivative(z)
            }
            fn radius_second_derivative(&self, z: T) -> T {
                (**self).radius_second_derivative(z)
            }
            fn breakpoints(&self) -> Vec<T> {
                (**self).breakpoints()
            }
            fn left_limit(&self, z: T) -> [T; 3] {
                (**self).left_limit(z)
            }
        }
    )*};
}

// `&G`, `Box<G>` and `Arc<G>`, so that `Arc<dyn Geometry<T> + Send + Sync>`
// chooses a geometry at run time.
delegate_geometry!(&G, Box<G>, std::sync::Arc<G>);

fn check_length<T: Real>(length: T) -> Result<T, ParameterError> {
    check("length", length, "a positive, finite length", |l| {
        l > T::zero()
    })
}

/// A straight vessel: R0(z) = R0 for all z.
///
/// ```
/// use bloodflow1d::physics::geometry::{Geometry, Uniform};
/// let g = Uniform::new(10.0, 0.5).unwrap();
/// assert_eq!(g.radius(3.0), 0.5);
/// assert_eq!(g.radius_derivative(3.0), 0.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Uniform<T> {
    length: T,
    radius: T,
}

impl<T: Real> Uniform<T> {
    /// A vessel of the given length and constant reference radius (both > 0).
    pub fn new(length: T, radius: T) -> Result<Self, ParameterError> {
        Ok(Self {
            length: check_length(length)?,
            radius: check("radius", radius, "a positive, finite radius", |r| {
                r > T::zero()
            })?,
        })
    }
}

impl<T: Real> Geometry<T> for Uniform<T> {
    fn length(&self) -> T {
        self.length
    }
    fn radius(&self, _z: T) -> T {
        self.radius
    }
    fn radius_derivative(&self, _z: T) -> T {
        T::zero()
    }
    fn radius_second_derivative(&self, _z: T) -> T {
        T::zero()
    }
}

/// A linearly tapered vessel: R0(z) = R_in + (R_out - R_in) z / L.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearTaper<T> {
    length: T,
    inlet_radius: T,
    outlet_radius: T,
}

impl<T: Real> LinearTaper<T> {
    /// A taper from `inlet_radius` at z = 0 to `outlet_radius` at z = L (both > 0).
    pub fn new(length: T, inlet_radius: T, outlet_radius: T) -> Result<Self, ParameterError> {
        let positive = |r: T| r > T::zero();
        Ok(Self {
            length: check_length(length)?,
            inlet_radius: check("inlet_radius", inlet_radius, "a positive radius", positive)?,
            outlet_radius: check(
                "outlet_radius",
                outlet_radius,
                "a positive radius",
                positive,
            )?,
        })
    }
}

impl<T: Real> Geometry<T> for LinearTaper<T> {
    fn length(&self) -> T {
        self.length
    }
    fn radius(&self, z: T) -> T {
        self.inlet_radius + (self.outlet_radius - self.inlet_radius) * z / self.length
    }
    fn radius_derivative(&self, _z: T) -> T {
        (self.outlet_radius - self.inlet_radius) / self.length
    }
    fn radius_second_derivative(&self, _z: T) -> T {
        T::zero()
    }
}

/// The stenosis profile of Canic et al. (paper section 4, SPEC section 6):
///
/// R0(z) = Rmax - s Rmax exp(-50 g(z)^4),  g(z) = z - 3.4 + 0.95 exp(-0.5 (z - 2.5)^2),
///
/// with z in the paper's units (cm; the shape constants are in cm). The
/// throat (R0 = (1 - s) Rmax) lies near z = 2.45. Severity s is the fractional
/// reduction of the radius, in (0, 1); the paper's cases are s = 0.2256
/// ("23 %", Rmin = 0.1394 cm), 0.40 and 0.50 with Rmax = 0.18 cm, L = 6 cm.
///
/// For a run in other units use [`PaperStenosis::with_length_scale`], which
/// evaluates the same shape with z measured in units of `scale` cm.
///
/// ```
/// use bloodflow1d::physics::geometry::{Geometry, PaperStenosis};
/// let g = PaperStenosis::new(6.0, 0.18, 0.5).unwrap();
/// let (zmin, rmin) = (0..6001)
///     .map(|i| { let z = i as f64 * 1e-3; (z, g.radius(z)) })
///     .fold((0.0, f64::MAX), |a, b| if b.1 < a.1 { b } else { a });
/// assert!((rmin - 0.09).abs() < 1e-6);
/// assert!((zmin - 2.45).abs() < 0.05);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperStenosis<T> {
    length: T,
    max_radius: T,
    severity: T,
    /// Length of one shape unit (cm) in the caller's units: z_cm = z / scale.
    scale: T,
}

impl<T: Real> PaperStenosis<T> {
    /// The paper's shape in cm: length L, unobstructed radius Rmax, severity s in (0, 1).
    pub fn new(length: T, max_radius: T, severity: T) -> Result<Self, ParameterError> {
        Self::with_length_scale(length, max_radius, severity, T::one())
    }

    /// The same shape with lengths in units where 1 cm = `scale`
    /// (e.g. `scale = 0.01` for metres). `length` and `max_radius` are in the
    /// caller's units.
    pub fn with_length_scale(
        length: T,
        max_radius: T,
        severity: T,
        scale: T,
    ) -> Result<Self, ParameterError> {
        Ok(Self {
            length: check_length(length)?,
            max_radius: check("max_radius", max_radius, "a positive radius", |r| {
                r > T::zero()
            })?,
            severity: check(
                "severity",
                severity,
                "a fraction in (0, 1) (1 would close the lumen)",
                |s| s > T::zero() && s < T::one(),
            )?,
            scale: check("scale", scale, "a positive length scale", |s| s > T::zero())?,
        })
    }

    /// Severity s.
    pub fn severity(&self) -> T {
        self.severity
    }

    /// Unobstructed radius Rmax.
    pub fn max_radius(&self) -> T {
        self.max_radius
    }

    /// e(x) = exp(-50 g^4) and its first two derivatives in shape units.
    fn bump(&self, z: T) -> (T, T, T) {
        let c = T::of;
        let x = z / self.scale;
        let d = x - c(2.5);
        let e1 = (c(-0.5) * d * d).exp();
        let g = x - c(3.4) + c(0.95) * e1;
        let g1 = T::one() - c(0.95) * d * e1;
        let g2 = c(-0.95) * e1 * (T::one() - d * d);
        let g3 = g * g * g;
        let phi = c(-50.0) * g3 * g;
        let phi1 = c(-200.0) * g3 * g1;
        let phi2 = c(-600.0) * g * g * g1 * g1 - c(200.0) * g3 * g2;
        let e = phi.exp();
        (e, phi1 * e, (phi2 + phi1 * phi1) * e)
    }
}

impl<T: Real> Geometry<T> for PaperStenosis<T> {
    fn length(&self) -> T {
        self.length
    }
    fn radius(&self, z: T) -> T {
        self.max_radius * (T::one() - self.severity * self.bump(z).0)
    }
    fn radius_derivative(&self, z: T) -> T {
        -self.max_radius * self.severity * self.bump(z).1 / self.scale
    }
    fn radius_second_derivative(&self, z: T) -> T {
        -self.max_radius * self.severity * self.bump(z).2 / (self.scale * self.scale)
    }
}

/// R0(z) interpolated from samples by a natural cubic spline (C^2, with
/// analytic first and second derivatives). Outside [z_0, z_n] the end
/// polynomials are continued.
///
/// ```
/// use bloodflow1d::physics::geometry::{Geometry, Tabulated};
/// let z: Vec<f64> = (0..=10).map(|i| i as f64).collect();
/// let r: Vec<f64> = z.iter().map(|z| 1.0 + 0.1 * z).collect();
/// let g = Tabulated::new(&z, &r).unwrap();
/// assert!((g.radius(2.5) - 1.25).abs() < 1e-12);
/// assert!((g.radius_derivative(7.3) - 0.1).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Tabulated<T> {
    spline: CubicSpline<T>,
}

impl<T: Real> Tabulated<T> {
    /// Builds the spline through `(z[i], radius[i])`. Requires at least three
    /// samples, `z[0] = 0`, strictly increasing z, positive radii, all finite.
    pub fn new(z: &[T], radius: &[T]) -> Result<Self, ParameterError> {
        CubicSpline::check_samples(z, radius, ("z", "radius"), 3)?;
        check("z[0]", z[0], "0 (the vessel starts at z = 0)", |z0| {
            z0 == T::zero()
        })?;
        for &r in radius {
            check("radius", r, "positive, finite samples", |r| r > T::zero())?;
        }
        Ok(Self {
            spline: CubicSpline::natural(z.to_vec(), radius.to_vec()),
        })
    }

    /// (R0, R0', R0'') at z.
    fn eval(&self, z: T) -> (T, T, T) {
        self.spline.evaluate(z)
    }
}

impl<T: Real> Geometry<T> for Tabulated<T> {
    fn length(&self) -> T {
        let z = self.spline.knots();
        z[z.len() - 1]
    }
    fn radius(&self, z: T) -> T {
        self.eval(z).0
    }
    fn radius_derivative(&self, z: T) -> T {
        self.eval(z).1
    }
    fn radius_second_derivative(&self, z: T) -> T {
        self.eval(z).2
    }
}

/// Pieces joined end to end: piece k, of length L_k, covers
/// [s_k, s_k + L_k] with s_0 = 0 and s_(k+1) = s_k + L_k, and is evaluated
/// at z - s_k. The joints are breakpoints ([`Geometry::breakpoints`]): R0
/// may step there (a sudden contraction or expansion, a stent's edge), and
/// each side keeps its own derivatives, by differences within its own
/// piece where the piece gives none. Pieces of different types join as
/// `Arc<dyn Geometry<T> + Send + Sync>`.
///
/// ```
/// use bloodflow1d::physics::geometry::{Geometry, Piecewise, Uniform};
/// // a step stenosis: 2 cm at R0 = 0.18, 1 cm at 0.12, 2 cm at 0.18
/// let g = Piecewise::new(vec![
///     Uniform::new(2.0, 0.18)?,
///     Uniform::new(1.0, 0.12)?,
///     Uniform::new(2.0, 0.18)?,
/// ])?;
/// assert_eq!(g.length(), 5.0);
/// assert_eq!(g.breakpoints(), vec![2.0, 3.0]);
/// assert_eq!(g.radius(2.0), 0.12); // the limit from the right
/// assert_eq!(g.left_limit(2.0)[0], 0.18);
/// # Ok::<(), bloodflow1d::error::ParameterError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Piecewise<G, T> {
    pieces: Vec<G>,
    /// s_k, and L at the end.
    starts: Vec<T>,
    /// Each piece's own breakpoints, in its own coordinate.
    inner: Vec<Vec<T>>,
}

impl<T: Real, G: Geometry<T>> Piecewise<G, T> {
    /// Joins at least one piece (each of positive, finite length).
    pub fn new(pieces: Vec<G>) -> Result<Self, ParameterError> {
        if pieces.is_empty() {
            return Err(ParameterError::new(
                "pieces.len()",
                0.0,
                "at least one piece",
            ));
        }
        let mut starts = vec![T::zero()];
        for piece in &pieces {
            let l = check_length(piece.length())?;
            let end = starts[starts.len() - 1] + l;
            starts.push(end);
        }
        let inner = pieces.iter().map(|p| p.breakpoints()).collect();
        Ok(Self {
            pieces,
            starts,
            inner,
        })
    }

    /// z in the coordinate of piece k, onto the piece's own breakpoint
    /// where z is one shifted by s_k (the shift rounds, and the sides of a
    /// breakpoint must stay apart).
    fn local(&self, k: usize, z: T) -> T {
        let x = z - self.starts[k];
        let tolerance = T::of(8.0) * T::epsilon() * self.length();
        self.inner[k]
            .iter()
            .copied()
            .find(|&b| (b + self.starts[k] - z).abs() <= tolerance)
            .unwrap_or(x)
    }

    /// The pieces.
    pub fn pieces(&self) -> &[G] {
        &self.pieces
    }

    /// The piece containing z, closed on the left (the last one from L on),
    /// and z in its own coordinate.
    fn locate(&self, z: T) -> (&G, T) {
        let n = self.pieces.len();
        let k = self.starts[1..n].partition_point(|&s| s <= z);
        (&self.pieces[k], self.local(k, z))
    }
}

impl<T: Real, G: Geometry<T>> Geometry<T> for Piecewise<G, T> {
    fn length(&self) -> T {
        self.starts[self.pieces.len()]
    }
    fn radius(&self, z: T) -> T {
        let (g, x) = self.locate(z);
        g.radius(x)
    }
    fn radius_derivative(&self, z: T) -> T {
        let (g, x) = self.locate(z);
        g.radius_derivative(x)
    }
    fn radius_second_derivative(&self, z: T) -> T {
        let (g, x) = self.locate(z);
        g.radius_second_derivative(x)
    }
    fn breakpoints(&self) -> Vec<T> {
        let n = self.pieces.len();
        let mut out = Vec::new();
        for (k, piece) in self.pieces.iter().enumerate() {
            // a piece's own breakpoints, then its joint with the next
            out.extend(piece.breakpoints().into_iter().map(|b| b + self.starts[k]));
            if k + 1 < n {
                out.push(self.starts[k + 1]);
            }
        }
        out
    }
    fn left_limit(&self, z: T) -> [T; 3] {
        let n = self.pieces.len();
        // the piece containing z, closed on the right
        let k = self.starts[1..n].partition_point(|&s| s < z);
        self.pieces[k].left_limit(self.local(k, z))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fd_check<G: Geometry<f64>>(g: &G, z: f64) {
        let h = 1e-4;
        let d1 = (g.radius(z + h) - g.radius(z - h)) / (2.0 * h);
        let d2 = (g.radius_derivative(z + h) - g.radius_derivative(z - h)) / (2.0 * h);
        assert!((d1 - g.radius_derivative(z)).abs() < 1e-6, "R0' at {z}");
        assert!(
            (d2 - g.radius_second_derivative(z)).abs() < 1e-4,
            "R0'' at {z}"
        );
    }

    #[test]
    fn stenosis_derivatives_match_finite_differences() {
        let g = PaperStenosis::new(6.0, 0.18, 0.5).unwrap();
        for i in 0..=60 {
            fd_check(&g, 0.1 * i as f64);
        }
    }

    #[test]
    fn stenosis_in_metres_is_the_same_shape() {
        let cm = PaperStenosis::new(6.0, 0.18, 0.4).unwrap();
        let m = PaperStenosis::with_length_scale(0.06, 0.0018, 0.4, 0.01).unwrap();
        for i in 0..=60 {
            let z = 0.1 * i as f64;
            assert!((cm.radius(z) * 0.01 - m.radius(z * 0.01)).abs() < 1e-15);
            assert!((cm.radius_derivative(z) - m.radius_derivative(z * 0.01)).abs() < 1e-12);
            let d2 = cm.radius_second_derivative(z) * 100.0;
            assert!((d2 - m.radius_second_derivative(z * 0.01)).abs() < 1e-9 * d2.abs().max(1.0));
        }
    }

    #[test]
    fn severity_one_is_rejected() {
        let e = PaperStenosis::new(6.0, 0.18, 1.0).unwrap_err();
        assert_eq!(e.parameter, "severity");
        assert!(PaperStenosis::new(6.0, 0.18, f64::NAN).is_err());
        assert!(PaperStenosis::new(-6.0, 0.18, 0.5).is_err());
    }

    #[test]
    fn spline_reproduces_a_cubic_interior_and_is_c2() {
        let z: Vec<f64> = (0..=40).map(|i| i as f64 * 0.05).collect();
        let r: Vec<f64> = z.iter().map(|&z| 1.0 + 0.2 * (3.0 * z).sin()).collect();
        let g = Tabulated::new(&z, &r).unwrap();
        for i in 1..39 {
            let zi = z[i];
            let e = 1e-9;
            assert!((g.radius(zi - e) - g.radius(zi + e)).abs() < 1e-8);
            assert!((g.radius_derivative(zi - e) - g.radius_derivative(zi + e)).abs() < 1e-7);
            assert!(
                (g.radius_second_derivative(zi - e) - g.radius_second_derivative(zi + e)).abs()
                    < 1e-6
            );
        }
        // interpolation error of a smooth function, away from the natural ends
        let zt = 1.0123;
        assert!((g.radius(zt) - (1.0 + 0.2 * (3.0 * zt).sin())).abs() < 1e-5);
        fd_check(&g, 0.77);
    }

    #[test]
    fn spline_rejects_bad_samples() {
        assert!(Tabulated::new(&[0.0, 1.0], &[1.0, 1.0]).is_err());
        assert!(Tabulated::new(&[0.0, 1.0, 1.0], &[1.0, 1.0, 1.0]).is_err());
        assert!(Tabulated::new(&[0.0, 1.0, 2.0], &[1.0, -1.0, 1.0]).is_err());
        assert!(Tabulated::new(&[0.1, 1.0, 2.0], &[1.0, 1.0, 1.0]).is_err());
    }

    #[test]
    fn pieces_join_with_their_own_limits_on_each_side() {
        let taper = LinearTaper::<f64>::new(1.0, 0.2, 0.1).unwrap();
        let flat = LinearTaper::new(2.0, 0.15, 0.15).unwrap();
        let g = Piecewise::new(vec![taper, flat, taper]).unwrap();
        assert_eq!(g.length(), 4.0);
        assert_eq!(g.breakpoints(), vec![1.0, 3.0]);
        // right limits at the joints, left limits from the piece before
        assert_eq!(g.radius(1.0), 0.15);
        assert_eq!(g.left_limit(1.0), [0.1, -0.1, 0.0]);
        assert_eq!(g.radius(3.0), 0.2);
        assert_eq!(g.radius_derivative(3.0), -0.1);
        assert_eq!(g.left_limit(3.0), [0.15, 0.0, 0.0]);
        // inside a piece, its own coordinate
        assert!((g.radius(3.5) - 0.15).abs() < 1e-15);
        assert!((g.radius(0.5) - 0.15).abs() < 1e-15);
        assert_eq!(g.radius(4.0), 0.1);
        assert!(Piecewise::<Uniform<f64>, f64>::new(vec![]).is_err());
    }

    #[test]
    fn nested_pieces_keep_the_sides_of_their_breakpoints() {
        // the inner joint at 0.1 lies at 0.2 + 0.1 in the outer coordinate,
        // which rounds: (0.2 + 0.1) - 0.2 != 0.1
        type Shared = std::sync::Arc<dyn Geometry<f64> + Send + Sync>;
        let inner = Piecewise::new(vec![
            Uniform::new(0.1, 0.3).unwrap(),
            Uniform::new(0.9, 0.2).unwrap(),
        ])
        .unwrap();
        let pieces: Vec<Shared> = vec![
            std::sync::Arc::new(Uniform::new(0.2, 0.3).unwrap()),
            std::sync::Arc::new(inner),
        ];
        let g = Piecewise::new(pieces).unwrap();
        let b = g.breakpoints();
        assert_eq!(b.len(), 2);
        assert_ne!(b[1] - 0.2, 0.1);
        assert_eq!(g.left_limit(b[1])[0], 0.3);
        assert_eq!(g.radius(b[1]), 0.2);
    }

    #[test]
    fn differences_in_a_piece_stay_in_the_piece() {
        // a piece without analytic derivatives next to a step
        struct Parabola;
        impl Geometry<f64> for Parabola {
            fn length(&self) -> f64 {
                1.0
            }
            fn radius(&self, z: f64) -> f64 {
                0.2 + 0.05 * z * z
            }
        }
        type Shared = std::sync::Arc<dyn Geometry<f64> + Send + Sync>;
        let first: Shared = std::sync::Arc::new(Parabola);
        let second: Shared = std::sync::Arc::new(Uniform::new(1.0, 0.5).unwrap());
        let g = Piecewise::new(vec![first, second]).unwrap();
        // R0' = 0.1 z, R0'' = 0.1 up to the joint, from the left
        let [r, d1, d2] = g.left_limit(1.0);
        assert!((r - 0.25).abs() < 1e-15);
        assert!((d1 - 0.1).abs() < 1e-9, "{d1}");
        assert!((d2 - 0.1).abs() < 1e-6, "{d2}");
        assert_eq!(g.radius_derivative(1.0), 0.0);
    }
}
