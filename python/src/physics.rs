//! Geometry, wall law, velocity profile, fluid and vessel.
//!
//! Units are the caller's, consistently (the paper's cases are in CGS,
//! openBF's and Boileau's in SI); nothing converts them.

use std::sync::Arc;

use bloodflow1d::physics::geometry::{self as geom, Geometry as _};
use bloodflow1d::physics::wall::SqrtAreaWall;
use bloodflow1d::prelude::{PowerLawProfile as RsProfile, Vessel as RsVessel};
use pyo3::prelude::*;

use crate::errors::IntoPy;

/// A geometry chosen at run time.
pub type DynGeometry = Arc<dyn geom::Geometry<f64> + Send + Sync>;

/// The vessel type behind every Python vessel.
pub type PyVesselType = RsVessel<f64, DynGeometry, SqrtAreaWall<f64>, RsProfile<f64>>;

/// The reference radius R0(z) on [0, L].
///
/// Build one with a static method: ``Geometry.uniform``,
/// ``Geometry.linear_taper``, ``Geometry.paper_stenosis``,
/// ``Geometry.tabulated`` or ``Geometry.piecewise``.
#[pyclass(frozen, from_py_object, module = "bloodflow1d")]
#[derive(Clone)]
pub struct Geometry {
    pub inner: DynGeometry,
    description: String,
}

impl Geometry {
    fn of(g: impl geom::Geometry<f64> + Send + Sync + 'static, description: String) -> Self {
        Self {
            inner: Arc::new(g),
            description,
        }
    }
}

#[pymethods]
impl Geometry {
    /// A straight vessel of the given length and radius.
    #[staticmethod]
    fn uniform(length: f64, radius: f64) -> PyResult<Self> {
        Ok(Self::of(
            geom::Uniform::new(length, radius).py()?,
            format!("Geometry.uniform({length}, {radius})"),
        ))
    }

    /// R0 linear from ``inlet_radius`` at z = 0 to ``outlet_radius`` at z = L.
    #[staticmethod]
    fn linear_taper(length: f64, inlet_radius: f64, outlet_radius: f64) -> PyResult<Self> {
        Ok(Self::of(
            geom::LinearTaper::new(length, inlet_radius, outlet_radius).py()?,
            format!("Geometry.linear_taper({length}, {inlet_radius}, {outlet_radius})"),
        ))
    }

    /// The paper's stenosis: R0(z) = Rmax - s Rmax exp(-50 g(z)^4) with
    /// g(z) = z - 3.4 + 0.95 exp(-0.5 (z - 2.5)^2), z in cm (or in units
    /// where 1 cm = ``length_scale``: 0.01 for metres, or a factor that
    /// stretches the lesion); the throat, R0 = (1 - s) Rmax, lies near
    /// z = 2.45 cm.
    #[staticmethod]
    #[pyo3(signature = (length, max_radius, severity, length_scale = 1.0))]
    fn paper_stenosis(
        length: f64,
        max_radius: f64,
        severity: f64,
        length_scale: f64,
    ) -> PyResult<Self> {
        Ok(Self::of(
            geom::PaperStenosis::with_length_scale(length, max_radius, severity, length_scale)
                .py()?,
            format!(
                "Geometry.paper_stenosis({length}, {max_radius}, {severity}, length_scale={length_scale})"
            ),
        ))
    }

    /// R0 interpolated through the samples (z_i, R0_i) by a C2 cubic spline;
    /// ``z`` increasing from 0 to L.
    #[staticmethod]
    fn tabulated(z: Vec<f64>, radius: Vec<f64>) -> PyResult<Self> {
        let n = z.len();
        Ok(Self::of(
            geom::Tabulated::new(&z, &radius).py()?,
            format!("Geometry.tabulated(<{n} samples>)"),
        ))
    }

    /// Geometries joined end to end; R0 may jump where they meet (a step
    /// stenosis), and the solver puts a mesh node there.
    #[staticmethod]
    fn piecewise(pieces: Vec<Geometry>) -> PyResult<Self> {
        let n = pieces.len();
        let inner: Vec<DynGeometry> = pieces.into_iter().map(|p| p.inner).collect();
        Ok(Self::of(
            geom::Piecewise::new(inner).py()?,
            format!("Geometry.piecewise(<{n} pieces>)"),
        ))
    }

    /// The length L.
    #[getter]
    fn length(&self) -> f64 {
        self.inner.length()
    }

    /// R0(z).
    fn radius(&self, z: f64) -> f64 {
        self.inner.radius(z)
    }

    /// Where R0 jumps (inside the vessel).
    fn breakpoints(&self) -> Vec<f64> {
        self.inner.breakpoints()
    }

    fn __repr__(&self) -> String {
        self.description.clone()
    }
}

/// The square-root tube law p1 = p_ext + G(z) (sqrt(A) - sqrt(A0(z))) with
/// the stiffness G.
///
/// Build one with ``Wall.thin_shell`` (the paper's law), ``Wall.thin_shell_local``,
/// ``Wall.thin_shell_empirical_thickness`` (openBF's default, SI),
/// ``Wall.from_beta`` (Boileau et al.) or ``Wall(stiffness, external_pressure)``.
#[pyclass(frozen, from_py_object, module = "bloodflow1d")]
#[derive(Clone)]
pub struct Wall {
    pub inner: SqrtAreaWall<f64>,
    description: String,
}

#[pymethods]
impl Wall {
    /// A constant stiffness G > 0 and the external pressure.
    #[new]
    #[pyo3(signature = (stiffness, external_pressure = 0.0))]
    fn new(stiffness: f64, external_pressure: f64) -> PyResult<Self> {
        Ok(Self {
            inner: SqrtAreaWall::new(stiffness, external_pressure).py()?,
            description: format!("Wall({stiffness}, {external_pressure})"),
        })
    }

    /// The paper's law: G = h E / ((1 - sigma^2) R0*^2 sqrt(pi)).
    #[staticmethod]
    #[pyo3(signature = (wall_thickness, young_modulus, poisson_ratio, reference_radius, external_pressure = 0.0))]
    fn thin_shell(
        wall_thickness: f64,
        young_modulus: f64,
        poisson_ratio: f64,
        reference_radius: f64,
        external_pressure: f64,
    ) -> PyResult<Self> {
        Ok(Self {
            inner: SqrtAreaWall::thin_shell(
                wall_thickness,
                young_modulus,
                poisson_ratio,
                reference_radius,
                external_pressure,
            )
            .py()?,
            description: format!(
                "Wall.thin_shell({wall_thickness}, {young_modulus}, {poisson_ratio}, {reference_radius}, {external_pressure})"
            ),
        })
    }

    /// The thin-shell law with the local radius R0(z).
    #[staticmethod]
    #[pyo3(signature = (wall_thickness, young_modulus, poisson_ratio, external_pressure = 0.0))]
    fn thin_shell_local(
        wall_thickness: f64,
        young_modulus: f64,
        poisson_ratio: f64,
        external_pressure: f64,
    ) -> PyResult<Self> {
        Ok(Self {
            inner: SqrtAreaWall::thin_shell_local(
                wall_thickness,
                young_modulus,
                poisson_ratio,
                external_pressure,
            )
            .py()?,
            description: format!(
                "Wall.thin_shell_local({wall_thickness}, {young_modulus}, {poisson_ratio}, {external_pressure})"
            ),
        })
    }

    /// The thin-shell law with openBF's empirical wall thickness h(R0)
    /// (SI units: R0 in metres).
    #[staticmethod]
    #[pyo3(signature = (young_modulus, poisson_ratio, external_pressure = 0.0))]
    fn thin_shell_empirical_thickness(
        young_modulus: f64,
        poisson_ratio: f64,
        external_pressure: f64,
    ) -> PyResult<Self> {
        Ok(Self {
            inner: SqrtAreaWall::thin_shell_empirical_thickness(
                young_modulus,
                poisson_ratio,
                external_pressure,
            )
            .py()?,
            description: format!(
                "Wall.thin_shell_empirical_thickness({young_modulus}, {poisson_ratio}, {external_pressure})"
            ),
        })
    }

    /// Boileau et al. (2015): p = p_d + (beta / A_d)(sqrt(A) - sqrt(A_d)),
    /// i.e. G = beta / A_d with ``external_pressure`` = p_d; the law's
    /// reference area is the vessel's A0(z) (``reference_area`` only sets
    /// the stiffness).
    #[staticmethod]
    #[pyo3(signature = (beta, reference_area, external_pressure = 0.0))]
    fn from_beta(beta: f64, reference_area: f64, external_pressure: f64) -> PyResult<Self> {
        Ok(Self {
            inner: SqrtAreaWall::from_beta(beta, reference_area, external_pressure).py()?,
            description: format!("Wall.from_beta({beta}, {reference_area}, {external_pressure})"),
        })
    }

    fn __repr__(&self) -> String {
        self.description.clone()
    }
}

/// The power-law velocity profile u_z ~ 1 - (r/R)^gamma; alpha =
/// (gamma + 2)/(gamma + 1).
#[pyclass(frozen, from_py_object, module = "bloodflow1d")]
#[derive(Clone)]
pub struct PowerLawProfile {
    pub inner: RsProfile<f64>,
}

#[pymethods]
impl PowerLawProfile {
    /// The profile of exponent ``gamma`` (9 in the paper, 2 is Poiseuille).
    #[new]
    #[pyo3(signature = (gamma = 9.0))]
    fn new(gamma: f64) -> PyResult<Self> {
        Ok(Self {
            inner: RsProfile::from_gamma(gamma).py()?,
        })
    }

    /// The profile whose momentum coefficient is ``alpha`` (> 1).
    #[staticmethod]
    fn from_alpha(alpha: f64) -> PyResult<Self> {
        Ok(Self {
            inner: RsProfile::from_alpha(alpha).py()?,
        })
    }

    /// The profile of exponent ``gamma`` with its alpha replaced (openBF
    /// takes alpha = 1 with gamma's friction).
    fn with_momentum_coefficient(&self, alpha: f64) -> PyResult<Self> {
        Ok(Self {
            inner: self.inner.with_momentum_coefficient(alpha).py()?,
        })
    }

    /// The exponent gamma.
    #[getter]
    fn gamma(&self) -> f64 {
        self.inner.gamma()
    }

    /// The momentum coefficient alpha.
    #[getter]
    fn alpha(&self) -> f64 {
        use bloodflow1d::physics::closure::Closure;
        self.inner.alpha()
    }

    fn __repr__(&self) -> String {
        format!("PowerLawProfile(gamma={})", self.inner.gamma())
    }
}

/// Blood: density and kinematic viscosity (``Fluid.with_dynamic_viscosity``
/// takes mu instead).
#[pyclass(frozen, from_py_object, module = "bloodflow1d")]
#[derive(Clone)]
pub struct Fluid {
    pub inner: bloodflow1d::Fluid<f64>,
}

#[pymethods]
impl Fluid {
    /// Density rho and kinematic viscosity nu.
    #[new]
    fn new(density: f64, kinematic_viscosity: f64) -> PyResult<Self> {
        Ok(Self {
            inner: bloodflow1d::Fluid::new(density, kinematic_viscosity).py()?,
        })
    }

    /// Density rho and dynamic viscosity mu = rho nu.
    #[staticmethod]
    fn with_dynamic_viscosity(density: f64, dynamic_viscosity: f64) -> PyResult<Self> {
        Ok(Self {
            inner: bloodflow1d::Fluid::with_dynamic_viscosity(density, dynamic_viscosity).py()?,
        })
    }

    /// rho.
    #[getter]
    fn density(&self) -> f64 {
        self.inner.density()
    }

    /// nu.
    #[getter]
    fn kinematic_viscosity(&self) -> f64 {
        self.inner.kinematic_viscosity()
    }

    fn __repr__(&self) -> String {
        format!(
            "Fluid(density={}, kinematic_viscosity={})",
            self.inner.density(),
            self.inner.kinematic_viscosity()
        )
    }
}

/// One compliant vessel: geometry, wall law, velocity profile and fluid.
#[pyclass(frozen, from_py_object, module = "bloodflow1d")]
#[derive(Clone)]
pub struct Vessel {
    pub inner: PyVesselType,
    geometry: Geometry,
}

#[pymethods]
impl Vessel {
    /// Checks the combination (R0 positive and finite along the vessel...).
    #[new]
    #[pyo3(signature = (geometry, wall, profile, fluid))]
    fn new(
        geometry: Geometry,
        wall: Wall,
        profile: PowerLawProfile,
        fluid: Fluid,
    ) -> PyResult<Self> {
        let inner = RsVessel::new(
            geometry.inner.clone(),
            wall.inner,
            profile.inner,
            fluid.inner,
        )
        .py()?;
        Ok(Self { inner, geometry })
    }

    /// The length L.
    #[getter]
    fn length(&self) -> f64 {
        self.inner.geometry.length()
    }

    /// The geometry.
    #[getter]
    fn geometry(&self) -> Geometry {
        self.geometry.clone()
    }

    fn __repr__(&self) -> String {
        format!("Vessel({}, ...)", self.geometry.description)
    }
}
