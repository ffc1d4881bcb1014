//! Blood as an incompressible Newtonian fluid.

use crate::Real;
use crate::error::{ParameterError, check};

/// Density ρ and kinematic viscosity ν (any consistent unit system,
/// e.g. g/cm^3 and cm^2/s, or kg/m^3 and m^2/s).
///
/// ```
/// use bloodflow1d::Fluid;
/// let blood = Fluid::new(1.055_f64, 0.04).unwrap();
/// assert!((blood.dynamic_viscosity() - 0.0422).abs() < 1e-12);
/// assert!(Fluid::new(1.055, -1.0).is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fluid<T> {
    density: T,
    kinematic_viscosity: T,
}

impl<T: Real> Fluid<T> {
    /// ρ > 0 and ν >= 0 (ν = 0 is inviscid).
    pub fn new(density: T, kinematic_viscosity: T) -> Result<Self, ParameterError> {
        Ok(Self {
            density: check("density", density, "a positive density", |r| r > T::zero())?,
            kinematic_viscosity: check(
                "kinematic_viscosity",
                kinematic_viscosity,
                "a non-negative viscosity",
                |n| n >= T::zero(),
            )?,
        })
    }

    /// From density and dynamic viscosity μ = ρ ν.
    pub fn with_dynamic_viscosity(
        density: T,
        dynamic_viscosity: T,
    ) -> Result<Self, ParameterError> {
        let rho = check("density", density, "a positive density", |r| r > T::zero())?;
        let mu = check(
            "dynamic_viscosity",
            dynamic_viscosity,
            "a non-negative viscosity",
            |m| m >= T::zero(),
        )?;
        Self::new(rho, mu / rho)
    }

    /// Density ρ.
    pub fn density(&self) -> T {
        self.density
    }

    /// Kinematic viscosity ν.
    pub fn kinematic_viscosity(&self) -> T {
        self.kinematic_viscosity
    }

    /// Dynamic viscosity μ = ρ ν.
    pub fn dynamic_viscosity(&self) -> T {
        self.density * self.kinematic_viscosity
    }
}
