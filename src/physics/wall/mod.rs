//! Wall (tube) laws: the elastic pressure p1(A, z) of the vessel wall.
//!
//! A tube law gives the model everything the conservative form needs:
//! the pressure and its area derivative (hence the wave speed
//! c^2 = (A/ρ) ∂p1/∂A), the flux potential
//!
//!   I(A, z) = ∫_0^A a ∂p1/∂a(a, z) da        (the momentum flux carries I/ρ),
//!
//! and the geometric source that appears when (A/ρ) ∂z p1 is split into
//! ∂z(I/ρ) plus a remainder:
//!
//!   (A/ρ) dp1/dz = ∂z(I/ρ) - S_geo/ρ,   S_geo = ∂I/∂z|_A - A ∂p1/∂z|_A.
//!
//! Everything that depends on z only is evaluated once per location into a
//! [`WallLaw::Point`].

use crate::Real;
use crate::error::{ParameterError, check};

mod segmented;
pub use segmented::{SegmentPoint, SegmentedWall};

/// Geometry at one location: z, R0, R0', R0'', and whether it is the limit
/// from the left at a breakpoint.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GeometryPoint<T> {
    /// Axial position.
    pub z: T,
    /// Reference radius R0(z).
    pub radius: T,
    /// dR0/dz.
    pub radius_derivative: T,
    /// d^2 R0/dz^2.
    pub radius_second_derivative: T,
    /// Whether this is the limit as z is approached from the left (only
    /// different at a breakpoint, see
    /// [`crate::physics::geometry::Geometry::breakpoints`]; false by
    /// default: the value at z, which at a breakpoint is the limit from
    /// the right).
    pub from_left: bool,
}

impl<T: Real> GeometryPoint<T> {
    /// The geometry at z.
    pub fn of<G: crate::physics::geometry::Geometry<T> + ?Sized>(geometry: &G, z: T) -> Self {
        Self {
            z,
            radius: geometry.radius(z),
            radius_derivative: geometry.radius_derivative(z),
            radius_second_derivative: geometry.radius_second_derivative(z),
            from_left: false,
        }
    }

    /// The geometry as z is approached from the left.
    pub fn left_limit<G: crate::physics::geometry::Geometry<T> + ?Sized>(
        geometry: &G,
        z: T,
    ) -> Self {
        let [radius, radius_derivative, radius_second_derivative] = geometry.left_limit(z);
        Self {
            z,
            radius,
            radius_derivative,
            radius_second_derivative,
            from_left: true,
        }
    }
}

/// An elastic tube law p1(A, z).
pub trait WallLaw<T: Real> {
    /// Wall data precomputed at one location.
    type Point: Copy + core::fmt::Debug + Send + Sync;
    /// Precomputes the wall data at the location described by `geometry`
    /// (at a breakpoint of the wall, the side `geometry.from_left` says).
    fn point(&self, geometry: &GeometryPoint<T>) -> Self::Point;
    /// The positions where the wall's properties jump at fixed R0 (a
    /// stent's edges, a change of material), ascending; empty by default.
    /// They are breakpoints of the vessel as those of the geometry are
    /// ([`crate::physics::geometry::Geometry::breakpoints`]).
    fn breakpoints(&self) -> Vec<T> {
        Vec::new()
    }
    /// Pressure p1(A) (including the external pressure).
    fn pressure(&self, area: T, point: &Self::Point) -> T;
    /// ∂p1/∂A.
    fn pressure_derivative(&self, area: T, point: &Self::Point) -> T;
    /// ∫ c(a)/a da from `a0` to `a1`, c^2 = a ∂p1/∂a / ρ (ρ = 1/`inv_density`),
    /// where the law has it in closed form (`None` by default). With it the
    /// characteristic curves of a model with α = 1 are exact: along them
    /// U changes by ± this integral.
    fn wave_speed_integral(
        &self,
        _a0: T,
        _a1: T,
        _inv_density: T,
        _point: &Self::Point,
    ) -> Option<T> {
        None
    }
    /// A ∂p1/∂A (so that c^2 = A ∂p1/∂A / ρ); override when it is cheaper
    /// than the product.
    fn area_stiffness(&self, area: T, point: &Self::Point) -> T {
        area * self.pressure_derivative(area, point)
    }
    /// The area at which p1 = `pressure`, if one exists.
    fn area(&self, pressure: T, point: &Self::Point) -> Option<T>;
    /// Reference area A0(z), where p1 = p_ext.
    fn reference_area(&self, point: &Self::Point) -> T;
    /// Flux potential I(A) = ∫_0^A a ∂p1/∂a da.
    fn flux_potential(&self, area: T, point: &Self::Point) -> T;
    /// Geometric source S_geo(A) = ∂I/∂z|_A - A ∂p1/∂z|_A.
    fn geometric_source(&self, area: T, point: &Self::Point) -> T;

    /// dS_geo/dA (for Newton's method); central differences by default.
    fn geometric_source_derivative(&self, area: T, point: &Self::Point) -> T {
        let h = T::difference_step() * area;
        (self.geometric_source(area + h, point) - self.geometric_source(area - h, point)) / (h + h)
    }

    /// (I(A), A ∂p1/∂A) together; override to share work.
    #[inline]
    fn flux_potential_and_area_stiffness(&self, area: T, point: &Self::Point) -> (T, T) {
        (
            self.flux_potential(area, point),
            self.area_stiffness(area, point),
        )
    }
}

/// How the stiffness G of [`SqrtAreaWall`] is given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Stiffness<T> {
    /// G constant along the vessel.
    Constant(T),
    /// G(z) = K / R0(z)^2 with K = h E / ((1 - σ^2) √π): the thin-shell law
    /// with the local reference radius.
    ThinShellLocal(T),
    /// The thin-shell law with the local reference radius and a wall
    /// thickness that follows it empirically, h(R0) = R0 (a e^(b R0) +
    /// c e^(d R0)): G(z) = K (a e^(b R0) + c e^(d R0)) / R0 with K = E /
    /// ((1 - σ^2) √π). See [`SqrtAreaWall::thin_shell_empirical_thickness`].
    ThinShellEmpirical {
        /// K = E / ((1 - σ^2) √π).
        modulus: T,
        /// The thickness coefficients [a, b, c, d] (b and d in 1/length).
        thickness: [T; 4],
    },
}

/// The square-root tube law p1 = p_ext + G(z) (√A - √A0(z)).
///
/// This covers the paper's law p1 = p_ext + C0 (R - R0), C0 = h E /
/// ((1 - σ^2) R0*^2), with G = C0/√π ([`SqrtAreaWall::thin_shell`]), and the
/// law of Boileau et al. (2015), p = p_d + (β/A_d)(√A - √A_d)
/// ([`SqrtAreaWall::from_beta`]).
///
/// ```
/// use bloodflow1d::physics::wall::{GeometryPoint, SqrtAreaWall, WallLaw};
/// // Table 1 of the paper, CGS: h = 0.06 cm, E = 5.02e6 dyn/cm^2, σ = 0.5, R0* = 0.18 cm
/// let wall = SqrtAreaWall::thin_shell(0.06_f64, 5.02e6, 0.5, 0.18, 0.0).unwrap();
/// let pt = wall.point(&GeometryPoint { z: 0.0, radius: 0.18, ..Default::default() });
/// let a = wall.area(1000.0, &pt).unwrap();
/// assert!((wall.pressure(a, &pt) - 1000.0).abs() < 1e-9);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SqrtAreaWall<T> {
    stiffness: Stiffness<T>,
    external_pressure: T,
}

/// Data of [`SqrtAreaWall`] at one location.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SqrtAreaPoint<T> {
    /// Stiffness G(z).
    pub stiffness: T,
    /// dG/dz.
    pub stiffness_derivative: T,
    /// √A0(z) = √π R0(z).
    pub sqrt_reference_area: T,
    /// d√A0/dz = √π R0'(z).
    pub sqrt_reference_area_derivative: T,
    /// External pressure.
    pub external_pressure: T,
}

fn check_shell<T: Real>(thickness: T, young: T, poisson: T) -> Result<T, ParameterError> {
    let h = check("wall_thickness", thickness, "a positive thickness", |h| {
        h > T::zero()
    })?;
    let e = check("young_modulus", young, "a positive Young's modulus", |e| {
        e > T::zero()
    })?;
    let s = check(
        "poisson_ratio",
        poisson,
        "a Poisson ratio in [0, 0.5]",
        |s| s >= T::zero() && s <= T::of(0.5),
    )?;
    Ok(h * e / ((T::one() - s * s) * T::PI().sqrt()))
}

impl<T: Real> SqrtAreaWall<T> {
    /// A constant stiffness G > 0 and external pressure.
    pub fn new(stiffness: T, external_pressure: T) -> Result<Self, ParameterError> {
        Ok(Self {
            stiffness: Stiffness::Constant(check(
                "stiffness",
                stiffness,
                "a positive stiffness G",
                |g| g > T::zero(),
            )?),
            external_pressure: check(
                "external_pressure",
                external_pressure,
                "a finite pressure",
                |_| true,
            )?,
        })
    }

    /// The paper's law with a constant reference radius R0* (the paper takes
    /// R0* = Rmax): G = h E / ((1 - σ^2) R0*^2 √π). Requires h, E, R0* > 0 and
    /// σ in [0, 0.5] (0.5, incompressible, is the paper's value).
    pub fn thin_shell(
        wall_thickness: T,
        young_modulus: T,
        poisson_ratio: T,
        reference_radius: T,
        external_pressure: T,
    ) -> Result<Self, ParameterError> {
        let k = check_shell(wall_thickness, young_modulus, poisson_ratio)?;
        let r = check(
            "reference_radius",
            reference_radius,
            "a positive radius R0*",
            |r| r > T::zero(),
        )?;
        Self::new(k / (r * r), external_pressure)
    }

    /// The thin-shell law with the local radius, G(z) = h E / ((1 - σ^2) R0(z)^2 √π).
    pub fn thin_shell_local(
        wall_thickness: T,
        young_modulus: T,
        poisson_ratio: T,
        external_pressure: T,
    ) -> Result<Self, ParameterError> {
        let k = check_shell(wall_thickness, young_modulus, poisson_ratio)?;
        let mut w = Self::new(T::one(), external_pressure)?;
        w.stiffness = Stiffness::ThinShellLocal(k);
        Ok(w)
    }

    /// The thin-shell law with the local radius and the wall thickness of
    /// an empirical fit to arteries, h(R0) = R0 (a e^(b R0) + c e^(d R0)),
    /// with a = 0.2802, b = -505.3 1/m, c = 0.1324, d = -11.14 1/m (Avolio
    /// 1980, the default of openBF for a vessel without `h0`). **SI units**:
    /// R0 in metres. So G(z) = E (a e^(b R0) + c e^(d R0)) / ((1 - σ^2) √π R0).
    ///
    /// ```
    /// use bloodflow1d::physics::wall::{GeometryPoint, SqrtAreaWall, WallLaw};
    /// let wall = SqrtAreaWall::thin_shell_empirical_thickness(4.0e5_f64, 0.5, 0.0)?;
    /// let r0 = 0.01_f64;
    /// let h = r0 * (0.2802 * (-505.3 * r0).exp() + 0.1324 * (-11.14 * r0).exp());
    /// let local = SqrtAreaWall::thin_shell_local(h, 4.0e5, 0.5, 0.0)?;
    /// let g = GeometryPoint { z: 0.0, radius: r0, ..Default::default() };
    /// let (a, b) = (wall.point(&g), local.point(&g));
    /// assert!((a.stiffness / b.stiffness - 1.0).abs() < 1e-14);
    /// # Ok::<(), bloodflow1d::ParameterError>(())
    /// ```
    pub fn thin_shell_empirical_thickness(
        young_modulus: T,
        poisson_ratio: T,
        external_pressure: T,
    ) -> Result<Self, ParameterError> {
        let k = check_shell(T::one(), young_modulus, poisson_ratio)?;
        let mut w = Self::new(T::one(), external_pressure)?;
        w.stiffness = Stiffness::ThinShellEmpirical {
            modulus: k,
            thickness: [T::of(0.2802), T::of(-505.3), T::of(0.1324), T::of(-11.14)],
        };
        Ok(w)
    }

    /// Boileau et al. (2015): p = p_d + (β/A_d)(√A - √A_d), i.e. G = β/A_d.
    /// (Their β = (4/3) √π E h.) Here the reference area of the law is the
    /// vessel's A0(z); `reference_area` only sets the stiffness.
    pub fn from_beta(
        beta: T,
        reference_area: T,
        external_pressure: T,
    ) -> Result<Self, ParameterError> {
        let b = check("beta", beta, "a positive β", |b| b > T::zero())?;
        let a = check("reference_area", reference_area, "a positive area", |a| {
            a > T::zero()
        })?;
        Self::new(b / a, external_pressure)
    }

    /// The stiffness description.
    pub fn stiffness(&self) -> Stiffness<T> {
        self.stiffness
    }

    /// External pressure.
    pub fn external_pressure(&self) -> T {
        self.external_pressure
    }
}

impl<T: Real> WallLaw<T> for SqrtAreaWall<T> {
    type Point = SqrtAreaPoint<T>;

    fn point(&self, g: &GeometryPoint<T>) -> SqrtAreaPoint<T> {
        let sqrt_pi = T::PI().sqrt();
        let (stiffness, stiffness_derivative) = match self.stiffness {
            Stiffness::Constant(c) => (c, T::zero()),
            Stiffness::ThinShellLocal(k) => {
                let c = k / (g.radius * g.radius);
                (c, T::of(-2.0) * c * g.radius_derivative / g.radius)
            }
            Stiffness::ThinShellEmpirical {
                modulus,
                thickness: [a, b, c, d],
            } => {
                let r = g.radius;
                let (eb, ed) = ((b * r).exp(), (d * r).exp());
                let f = a * eb + c * ed;
                let df = a * b * eb + c * d * ed;
                let stiffness = modulus * f / r;
                // dG/dz = K (f'/R0 - f/R0^2) R0'
                let derivative = modulus * (df / r - f / (r * r)) * g.radius_derivative;
                (stiffness, derivative)
            }
        };
        SqrtAreaPoint {
            stiffness,
            stiffness_derivative,
            sqrt_reference_area: sqrt_pi * g.radius,
            sqrt_reference_area_derivative: sqrt_pi * g.radius_derivative,
            external_pressure: self.external_pressure,
        }
    }

    #[inline]
    fn pressure(&self, area: T, p: &SqrtAreaPoint<T>) -> T {
        p.external_pressure + p.stiffness * (area.sqrt() - p.sqrt_reference_area)
    }

    #[inline]
    fn pressure_derivative(&self, area: T, p: &SqrtAreaPoint<T>) -> T {
        p.stiffness / (T::of(2.0) * area.sqrt())
    }

    #[inline]
    fn area_stiffness(&self, area: T, p: &SqrtAreaPoint<T>) -> T {
        T::of(0.5) * (p.stiffness * area.sqrt())
    }

    /// c = sqrt(G √a / (2ρ)) ∝ a^(1/4), so ∫ c/a da = 4 (c(a1) - c(a0)).
    #[inline]
    fn wave_speed_integral(&self, a0: T, a1: T, inv_density: T, p: &SqrtAreaPoint<T>) -> Option<T> {
        let c = |a: T| (inv_density * self.area_stiffness(a, p)).sqrt();
        Some(T::of(4.0) * (c(a1) - c(a0)))
    }

    fn area(&self, pressure: T, p: &SqrtAreaPoint<T>) -> Option<T> {
        let root = p.sqrt_reference_area + (pressure - p.external_pressure) / p.stiffness;
        (root > T::zero() && root.is_finite()).then(|| root * root)
    }

    fn reference_area(&self, p: &SqrtAreaPoint<T>) -> T {
        p.sqrt_reference_area * p.sqrt_reference_area
    }

    #[inline]
    fn flux_potential(&self, area: T, p: &SqrtAreaPoint<T>) -> T {
        p.stiffness * area.sqrt() * area * T::of(1.0 / 3.0)
    }

    fn geometric_source_derivative(&self, area: T, p: &SqrtAreaPoint<T>) -> T {
        p.stiffness * p.sqrt_reference_area_derivative
            - p.stiffness_derivative * (area.sqrt() - p.sqrt_reference_area)
    }

    #[inline]
    fn flux_potential_and_area_stiffness(&self, area: T, p: &SqrtAreaPoint<T>) -> (T, T) {
        let g_root = p.stiffness * area.sqrt();
        (g_root * area * T::of(1.0 / 3.0), T::of(0.5) * g_root)
    }

    #[inline]
    fn geometric_source(&self, area: T, p: &SqrtAreaPoint<T>) -> T {
        // no branch on G' = 0: the batch loops over quadrature points stay
        // vectorisable, and with G' = 0 the second term is exactly zero
        p.stiffness * area * p.sqrt_reference_area_derivative
            - p.stiffness_derivative
                * (T::of(2.0 / 3.0) * area * area.sqrt() - area * p.sqrt_reference_area)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flux_potential_and_geometric_source_split_the_pressure_gradient() {
        // (A/ρ) dp1/dz along a path A(z) equals d/dz(I/ρ) - S_geo/ρ; check with
        // finite differences for both stiffness variants (ρ = 1).
        let walls = [
            SqrtAreaWall::thin_shell(0.06, 5.02e6, 0.5, 0.18, 0.0).unwrap(),
            SqrtAreaWall::thin_shell_local(0.06, 5.02e6, 0.5, 10.0).unwrap(),
        ];
        let r0 = |z: f64| 0.18 - 0.05 * (-(z - 1.0) * (z - 1.0)).exp();
        let dr0 = |z: f64| 0.1 * (z - 1.0) * (-(z - 1.0) * (z - 1.0)).exp();
        let area = |z: f64| 0.09 + 0.01 * z.sin();
        for wall in walls {
            let pt = |z: f64| {
                wall.point(&GeometryPoint {
                    z,
                    radius: r0(z),
                    radius_derivative: dr0(z),
                    radius_second_derivative: 0.0,
                    from_left: false,
                })
            };
            for z in [0.3, 0.9, 1.4] {
                let h = 1e-6;
                let dp = (wall.pressure(area(z + h), &pt(z + h))
                    - wall.pressure(area(z - h), &pt(z - h)))
                    / (2.0 * h);
                let di = (wall.flux_potential(area(z + h), &pt(z + h))
                    - wall.flux_potential(area(z - h), &pt(z - h)))
                    / (2.0 * h);
                let lhs = area(z) * dp;
                let rhs = di - wall.geometric_source(area(z), &pt(z));
                assert!(
                    (lhs - rhs).abs() < 1e-6 * lhs.abs().max(1.0),
                    "{lhs} vs {rhs}"
                );
                let dpa = (wall.pressure(area(z) * (1.0 + 1e-7), &pt(z))
                    - wall.pressure(area(z) * (1.0 - 1e-7), &pt(z)))
                    / (2e-7 * area(z));
                let exact = wall.pressure_derivative(area(z), &pt(z));
                assert!((dpa - exact).abs() < 1e-6 * exact);
            }
        }
    }

    #[test]
    fn shell_parameters_are_validated() {
        let e = SqrtAreaWall::thin_shell(0.0, 1.0, 0.3, 1.0, 0.0).unwrap_err();
        assert_eq!(e.parameter, "wall_thickness");
        let e = SqrtAreaWall::thin_shell(1.0, -1.0, 0.3, 1.0, 0.0).unwrap_err();
        assert_eq!(e.parameter, "young_modulus");
        let e = SqrtAreaWall::thin_shell(1.0, 1.0, 0.6, 1.0, 0.0).unwrap_err();
        assert_eq!(e.parameter, "poisson_ratio");
        let e = SqrtAreaWall::thin_shell(1.0, 1.0, -0.1, 1.0, 0.0).unwrap_err();
        assert_eq!(e.parameter, "poisson_ratio");
        assert!(SqrtAreaWall::thin_shell(1.0, 1.0, 0.5, 1.0, 0.0).is_ok());
        assert!(SqrtAreaWall::thin_shell(1.0, 1.0, 0.3, 1.0, f64::NAN).is_err());
    }
}
