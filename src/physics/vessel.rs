//! A vessel: geometry, wall law, velocity-profile closure and fluid.
//!
//! Vessel data belong to the vessel, not to the solver, so that a network
//! can hold many vessels with different properties.

use crate::Real;
use crate::error::Error;
use crate::physics::closure::Closure;
use crate::physics::fluid::Fluid;
use crate::physics::geometry::Geometry;
use crate::physics::wall::{GeometryPoint, WallLaw};

/// One compliant vessel.
#[derive(Debug, Clone, PartialEq)]
pub struct Vessel<T, G, W, C> {
    /// Reference radius R0(z) on [0, L].
    pub geometry: G,
    /// Tube law.
    pub wall: W,
    /// Velocity-profile closure.
    pub closure: C,
    /// Blood properties.
    pub fluid: Fluid<T>,
}

/// Everything a model needs at one location z, computed once at set-up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VesselPoint<T, P> {
    /// Geometry at z.
    pub geometry: GeometryPoint<T>,
    /// Wall data at z.
    pub wall: P,
    /// d/dz ln R0 = R0'/R0.
    pub dln_radius: T,
    /// d^2/dz^2 ln R0 = R0''/R0 - (R0'/R0)^2.
    pub d2ln_radius: T,
    /// Coriolis correction α_c = -(2/35) (R0')^2 of the extended model.
    pub alpha_correction: T,
    /// dα_c/dz = -(4/35) R0' R0''.
    pub alpha_correction_derivative: T,
}

/// Number of evenly spaced points at which [`Vessel::new`] checks R0 > 0.
const GEOMETRY_CHECKS: usize = 2001;

impl<T: Real, G: Geometry<T>, W: WallLaw<T>, C: Closure<T>> Vessel<T, G, W, C> {
    /// Assembles a vessel. Fails with [`Error::InvalidGeometry`] if R0 (or a
    /// derivative) is not positive and finite at one of 2001 evenly spaced
    /// check points; the solver checks every quadrature point again.
    pub fn new(geometry: G, wall: W, closure: C, fluid: Fluid<T>) -> Result<Self, Error> {
        let v = Self {
            geometry,
            wall,
            closure,
            fluid,
        };
        let l = v.geometry.length();
        for i in 0..GEOMETRY_CHECKS {
            let z = l * T::of_usize(i) / T::of_usize(GEOMETRY_CHECKS - 1);
            v.check_point(z)?;
        }
        for z in v.breakpoints() {
            check_values(z, v.geometry.left_limit(z))?;
        }
        Ok(v)
    }

    /// Checks R0 > 0 and finite derivatives at z.
    pub fn check_point(&self, z: T) -> Result<(), Error> {
        let g = &self.geometry;
        check_values(
            z,
            [
                g.radius(z),
                g.radius_derivative(z),
                g.radius_second_derivative(z),
            ],
        )
    }

    /// Vessel length.
    pub fn length(&self) -> T {
        self.geometry.length()
    }

    /// Friction coefficient K_R = 2 π s ν (s the closure's wall-shear factor):
    /// the wall friction per unit length is -K_R Q/A.
    pub fn friction_coefficient(&self) -> T {
        T::of(2.0) * T::PI() * self.closure.wall_shear_factor() * self.fluid.kinematic_viscosity()
    }

    /// Precomputes the data at z (at a breakpoint, the limit from the right).
    pub fn point(&self, z: T) -> VesselPoint<T, W::Point> {
        self.point_of(GeometryPoint::of(&self.geometry, z))
    }

    /// The data as z is approached from the left (the same as
    /// [`Vessel::point`] except at a breakpoint).
    pub fn point_from_left(&self, z: T) -> VesselPoint<T, W::Point> {
        self.point_of(GeometryPoint::left_limit(&self.geometry, z))
    }

    /// The breakpoints of the geometry and of the wall in (0, L),
    /// ascending, each once: where R0, its derivatives or the wall's
    /// properties may jump. Those within 1e-12 L of an end are left out
    /// (the end sees the vessel's inside).
    pub fn breakpoints(&self) -> Vec<T> {
        let l = self.length();
        let margin = T::resolvable(1e-12) * l;
        let mut out: Vec<T> = self.geometry.breakpoints();
        out.extend(self.wall.breakpoints());
        out.retain(|&z| z > margin && z < l - margin);
        out.sort_by(|a, b| a.partial_cmp(b).unwrap_or(core::cmp::Ordering::Equal));
        out.dedup();
        out
    }

    fn point_of(&self, geometry: GeometryPoint<T>) -> VesselPoint<T, W::Point> {
        let r = geometry.radius;
        let d1 = geometry.radius_derivative;
        let d2 = geometry.radius_second_derivative;
        let dln = d1 / r;
        VesselPoint {
            wall: self.wall.point(&geometry),
            geometry,
            dln_radius: dln,
            d2ln_radius: d2 / r - dln * dln,
            alpha_correction: T::of(-2.0 / 35.0) * d1 * d1,
            alpha_correction_derivative: T::of(-4.0 / 35.0) * d1 * d2,
        }
    }
}

/// R0 > 0 and finite, with finite R0' and R0'', at z ([R0, R0', R0'']).
fn check_values<T: Real>(z: T, [r, d1, d2]: [T; 3]) -> Result<(), Error> {
    if r > T::zero() && r.is_finite() && d1.is_finite() && d2.is_finite() {
        Ok(())
    } else {
        Err(Error::InvalidGeometry {
            z: z.as_f64(),
            radius: r.as_f64(),
        })
    }
}
