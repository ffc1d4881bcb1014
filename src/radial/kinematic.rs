//! The kinematic reconstruction: continuity and the closure's profile.
//!
//! With the closure's profile φ (u_z = U φ(r/R)) and the continuity
//! equation of the axisymmetric flow,
//!
//!   (1/r) ∂r(r u_r) + ∂z u_z = 0,   u_r(0) = 0,
//!
//! the radial velocity follows in closed form: with ξ = r/R and
//! M(ξ) = ∫_0^ξ s φ(s) ds (the closure's profile moment),
//!
//!   u_r = -(R ∂zU) M(ξ)/ξ + U ∂zR (ξ^2 φ(ξ) - 2 M(ξ))/ξ.
//!
//! At the wall (M(1) = 1/2, φ(1) = 0) this is u_r(R) = -(R ∂zU/2 + U ∂zR)
//! = -(∂zQ)/(2πR), which equals ∂R/∂t = (∂A/∂t)/(2πR) wherever the 1D mass
//! equation ∂A/∂t + ∂Q/∂z = 0 holds. With [`FlowDivergence::MassEquation`]
//! (the default) ∂Q/∂z is taken as -∂A/∂t of the discrete solution, so the
//! reconstructed field moves the wall exactly as the 1D solution does.

use super::{Profile, Reconstruction, Section};
use crate::Real;
use crate::error::{Error, ParameterError};
use crate::physics::closure::Closure;

/// Which ∂Q/∂z the reconstruction uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FlowDivergence {
    /// ∂Q/∂z = -∂A/∂t (the 1D mass equation): u_r(R) = ∂R/∂t exactly.
    #[default]
    MassEquation,
    /// ∂Q/∂z of the 1D solution itself.
    Solution,
}

/// The kinematic (continuity-based) reconstruction; see the
/// [module docs](self).
///
/// ```
/// use bloodflow1d::physics::closure::PowerLawProfile;
/// use bloodflow1d::radial::{KinematicReconstruction, Section};
/// let recon = KinematicReconstruction::new(PowerLawProfile::from_gamma(2.0_f64).unwrap());
/// // a section that is filling: ∂A/∂t > 0, steady mean velocity
/// let s = Section { z: 0.0, area: 0.1, flow: 2.0, area_z: 0.0, flow_z: -0.3, area_t: 0.3,
///     reference_radius: 0.18, reference_radius_z: 0.0 };
/// let (uz_axis, ur_axis) = recon.velocity(&s, 0.0).unwrap();
/// assert_eq!(ur_axis, 0.0);
/// assert!((uz_axis - 2.0 * s.velocity()).abs() < 1e-12); // Poiseuille: peak = 2 U
/// let (_, ur_wall) = recon.velocity(&s, s.radius()).unwrap();
/// assert!((ur_wall - s.wall_velocity()).abs() < 1e-14);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KinematicReconstruction<C> {
    closure: C,
    divergence: FlowDivergence,
}

impl<C> KinematicReconstruction<C> {
    /// Reconstruction with the profile of `closure`, ∂Q/∂z from the mass equation.
    pub fn new(closure: C) -> Self {
        Self {
            closure,
            divergence: FlowDivergence::MassEquation,
        }
    }

    /// Chooses where ∂Q/∂z comes from.
    pub fn with_divergence(mut self, divergence: FlowDivergence) -> Self {
        self.divergence = divergence;
        self
    }

    /// The closure.
    pub fn closure(&self) -> &C {
        &self.closure
    }

    /// (u_z, u_r) at radius r in [0, R] of the section.
    pub fn velocity<T: Real>(&self, s: &Section<T>, r: T) -> Result<(T, T), ParameterError>
    where
        C: Closure<T>,
    {
        s.check_radii(&[r])?;
        Ok(velocity(&self.closure, self.divergence, s, r))
    }
}

/// The closed form of the [module docs](self) (r in [0, R], unchecked).
pub(super) fn velocity<T: Real, C: Closure<T>>(
    closure: &C,
    divergence: FlowDivergence,
    s: &Section<T>,
    r: T,
) -> (T, T) {
    let radius = s.radius();
    let xi = (r / radius).min(T::one());
    let u = s.velocity();
    let flow_z = match divergence {
        FlowDivergence::MassEquation => -s.area_t,
        FlowDivergence::Solution => s.flow_z,
    };
    let u_z_mean = (flow_z - u * s.area_z) / s.area;
    let radius_z = s.area_z / (T::of(2.0) * T::PI() * radius);
    let phi = closure.profile(xi);
    let axial = u * phi;
    if xi == T::zero() {
        return (axial, T::zero());
    }
    let m = closure.profile_moment(xi);
    let radial = (-radius * u_z_mean * m + u * radius_z * (xi * xi * phi - T::of(2.0) * m)) / xi;
    (axial, radial)
}

impl<T: Real, C: Closure<T>> Reconstruction<T> for KinematicReconstruction<C> {
    fn name(&self) -> &'static str {
        "kinematic"
    }

    fn profile(&self, s: &Section<T>, r: &[T]) -> Result<Profile<T>, Error> {
        s.check_radii(r)?;
        let (axial, radial) = r
            .iter()
            .map(|&x| velocity(&self.closure, self.divergence, s, x))
            .unzip();
        Ok(Profile {
            r: r.to_vec(),
            axial,
            radial,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::closure::PowerLawProfile;

    /// The closed form against a direct quadrature of -(1/r)∫ s ∂z u_z ds,
    /// with ∂z u_z by central differences of u_z at fixed r.
    #[test]
    fn closed_form_matches_quadrature_of_continuity() {
        let recon = KinematicReconstruction::new(PowerLawProfile::from_gamma(9.0).unwrap())
            .with_divergence(FlowDivergence::Solution);
        let pi = std::f64::consts::PI;
        // a smooth field A(z), Q(z)
        let area = |z: f64| pi * (0.2 + 0.05 * z.sin()).powi(2);
        let flow = |z: f64| 2.0 + 0.3 * z.cos();
        let section = |z: f64| {
            let h = 1e-6;
            Section {
                z,
                area: area(z),
                flow: flow(z),
                area_z: (area(z + h) - area(z - h)) / (2.0 * h),
                flow_z: (flow(z + h) - flow(z - h)) / (2.0 * h),
                area_t: 0.0,
                reference_radius: 0.2,
                reference_radius_z: 0.0,
            }
        };
        let z = 0.7;
        let s = section(z);
        let uz = |z: f64, r: f64| {
            let s = section(z);
            let xi = r / s.radius();
            s.velocity() * recon.closure().profile(xi)
        };
        for frac in [0.2, 0.5, 0.8, 0.95] {
            let r = frac * s.radius();
            let n = 4000;
            let mut integral = 0.0;
            for k in 0..n {
                let rho = (k as f64 + 0.5) / n as f64 * r;
                let d = (uz(z + 1e-5, rho) - uz(z - 1e-5, rho)) / 2e-5;
                integral += rho * d * r / n as f64;
            }
            let expected = -integral / r;
            let (_, ur) = recon.velocity(&s, r).unwrap();
            assert!(
                (ur - expected).abs() < 1e-5 * expected.abs().max(1e-3),
                "r/R = {frac}: {ur} vs {expected}"
            );
        }
    }

    #[test]
    fn radius_outside_the_lumen_is_rejected() {
        let recon = KinematicReconstruction::new(PowerLawProfile::<f64>::poiseuille());
        let s = Section {
            z: 0.0,
            area: 1.0,
            flow: 1.0,
            area_z: 0.0,
            flow_z: 0.0,
            area_t: 0.0,
            reference_radius: 1.0,
            reference_radius_z: 0.0,
        };
        assert_eq!(recon.velocity(&s, 2.0).unwrap_err().parameter, "r");
        assert!(recon.velocity(&s, -0.1).is_err());
        assert!(recon.profile(&s, &[0.0, 3.0]).is_err());
    }
}
