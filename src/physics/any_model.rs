//! Run-time choice of model: [`AnyModel`] holds the classical model, the
//! extended one or any user model on the same vessel data, so that a program
//! choosing "classical" or "extended" from a string (a command line, a model
//! file, Python) builds one solver type. [`ModelKind`] names the shipped
//! models and parses them from strings.
//!
//! May import: the scalar, [`crate::error`], the numerics' balance-law
//! interface and the physics.

use std::sync::Arc;

use nalgebra::Matrix2;

use crate::Real;
use crate::error::Error;
use crate::numerics::law::{BalanceLaw, State};
use crate::physics::closure::Closure;
use crate::physics::geometry::Geometry;
use crate::physics::model::{ClassicalModel, ExtendedModel, Model, WallTraction};
use crate::physics::vessel::{Vessel, VesselPoint};
use crate::physics::wall::WallLaw;

/// A user model on the vessel data of [`AnyModel`] (same point type as the
/// shipped models).
pub type CustomModel<T, W> =
    Arc<dyn Model<T, Point = VesselPoint<T, <W as WallLaw<T>>::Point>> + Send + Sync>;

/// One of the models, chosen at run time.
///
/// ```
/// use bloodflow1d::prelude::*;
/// let vessel = Vessel::new(
///     PaperStenosis::new(6.0_f64, 0.18, 0.5)?,
///     SqrtAreaWall::thin_shell(0.06, 5.02e6, 0.5, 0.18, 0.0)?,
///     PowerLawProfile::from_gamma(9.0)?,
///     Fluid::new(1.055, 0.04)?,
/// )?;
/// let kind: ModelKind = "extended".parse()?;
/// let mut solver = SolverBuilder::new(kind.build(vessel))
///     .elements(40)
///     .inlet(BoundaryCondition::poiseuille_peak_velocity(45.0))
///     .outlet(BoundaryCondition::pressure(0.0))
///     .build()?;
/// SteadySolver::default().solve(&mut solver)?;
/// assert_eq!(solver.model().name(), "extended");
/// # Ok::<(), bloodflow1d::Error>(())
/// ```
#[derive(Clone)]
pub enum AnyModel<T: Real, G, W: WallLaw<T>, C> {
    /// [`ClassicalModel`].
    Classical(ClassicalModel<T, G, W, C>),
    /// [`ExtendedModel`] (either wall traction).
    Extended(ExtendedModel<T, G, W, C>),
    /// Any other model on the same vessel data.
    Custom(CustomModel<T, W>),
}

impl<T: Real, G: Geometry<T>, W: WallLaw<T>, C: Closure<T>> AnyModel<T, G, W, C> {
    /// The vessel data of a shipped model (`None` for a custom one, whose
    /// data are its own).
    pub fn vessel(&self) -> Option<&Vessel<T, G, W, C>> {
        match self {
            Self::Classical(m) => Some(m.vessel()),
            Self::Extended(m) => Some(m.vessel()),
            Self::Custom(_) => None,
        }
    }
}

impl<T: Real, G, W: WallLaw<T>, C> core::fmt::Debug for AnyModel<T, G, W, C>
where
    ClassicalModel<T, G, W, C>: core::fmt::Debug,
    ExtendedModel<T, G, W, C>: core::fmt::Debug,
{
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Classical(m) => m.fmt(f),
            Self::Extended(m) => m.fmt(f),
            Self::Custom(m) => write!(f, "Custom({})", m.name()),
        }
    }
}

/// The shipped models by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModelKind {
    /// `"classical"`.
    Classical,
    /// `"extended"`: the extended model with the paper's wall traction.
    Extended,
    /// `"extended-consistent"`: with [`WallTraction::Consistent`].
    ExtendedConsistent,
}

impl ModelKind {
    /// Every kind, in the order of [`ModelKind::NAMES`].
    pub const ALL: [ModelKind; 3] = [
        ModelKind::Classical,
        ModelKind::Extended,
        ModelKind::ExtendedConsistent,
    ];
    /// The names [`ModelKind`] parses.
    pub const NAMES: [&'static str; 3] = ["classical", "extended", "extended-consistent"];

    /// The name (as [`Model::name`] of the model it builds).
    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }

    /// The model of this kind on `vessel`.
    pub fn build<T: Real, G: Geometry<T>, W: WallLaw<T>, C: Closure<T>>(
        self,
        vessel: Vessel<T, G, W, C>,
    ) -> AnyModel<T, G, W, C> {
        match self {
            Self::Classical => AnyModel::Classical(ClassicalModel::new(vessel)),
            Self::Extended => AnyModel::Extended(ExtendedModel::new(vessel)),
            Self::ExtendedConsistent => AnyModel::Extended(
                ExtendedModel::new(vessel).with_wall_traction(WallTraction::Consistent),
            ),
        }
    }
}

impl core::str::FromStr for ModelKind {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self, Error> {
        crate::error::parse_name(s, &Self::ALL, Self::name, "model")
    }
}

/// Calls the same method on whichever model is held.
macro_rules! each {
    ($self:ident, $m:ident => $e:expr) => {
        match $self {
            AnyModel::Classical($m) => $e,
            AnyModel::Extended($m) => $e,
            AnyModel::Custom($m) => $e,
        }
    };
}

impl<T: Real, G: Geometry<T>, W: WallLaw<T>, C: Closure<T>> BalanceLaw<T> for AnyModel<T, G, W, C> {
    type Point = VesselPoint<T, W::Point>;

    fn point(&self, z: T) -> Self::Point {
        each!(self, m => m.point(z))
    }
    fn point_from_left(&self, z: T) -> Self::Point {
        each!(self, m => m.point_from_left(z))
    }
    fn breakpoints(&self) -> Vec<T> {
        each!(self, m => m.breakpoints())
    }
    fn length(&self) -> T {
        each!(self, m => m.length())
    }
    #[inline]
    fn flux(&self, u: &State<T>, p: &Self::Point) -> State<T> {
        each!(self, m => m.flux(u, p))
    }
    fn flux_jacobian(&self, u: &State<T>, p: &Self::Point) -> Matrix2<T> {
        each!(self, m => m.flux_jacobian(u, p))
    }
    #[inline]
    fn source(&self, u: &State<T>, du: &State<T>, p: &Self::Point) -> State<T> {
        each!(self, m => m.source(u, du, p))
    }
    fn source_uses_gradient(&self) -> bool {
        each!(self, m => m.source_uses_gradient())
    }
    #[inline]
    fn source_gradient_matrix(&self, u: &State<T>, p: &Self::Point) -> Matrix2<T> {
        each!(self, m => m.source_gradient_matrix(u, p))
    }
    fn source_jacobian(
        &self,
        u: &State<T>,
        du: &State<T>,
        p: &Self::Point,
    ) -> (Matrix2<T>, Matrix2<T>) {
        each!(self, m => m.source_jacobian(u, du, p))
    }
    #[inline]
    fn eigenvalues(&self, u: &State<T>, p: &Self::Point) -> [T; 2] {
        each!(self, m => m.eigenvalues(u, p))
    }
    #[inline]
    fn flux_and_source(
        &self,
        u: &State<T>,
        du: &State<T>,
        p: &Self::Point,
    ) -> (State<T>, State<T>) {
        each!(self, m => m.flux_and_source(u, du, p))
    }
    #[inline(always)]
    fn flux_and_source_batch(
        &self,
        u: &[State<T>],
        du: &[State<T>],
        p: &[Self::Point],
        flux: &mut [State<T>],
        source: &mut [State<T>],
    ) {
        each!(self, m => m.flux_and_source_batch(u, du, p, flux, source))
    }
    #[inline(always)]
    fn first_inadmissible(&self, u: &[State<T>], p: &[Self::Point]) -> Option<usize> {
        each!(self, m => m.first_inadmissible(u, p))
    }
    #[inline]
    fn flux_and_eigenvalues(&self, u: &State<T>, p: &Self::Point) -> (State<T>, [T; 2]) {
        each!(self, m => m.flux_and_eigenvalues(u, p))
    }
    fn right_eigenvectors(&self, u: &State<T>, p: &Self::Point) -> Matrix2<T> {
        each!(self, m => m.right_eigenvectors(u, p))
    }
    fn left_eigenvectors(&self, u: &State<T>, p: &Self::Point) -> Matrix2<T> {
        each!(self, m => m.left_eigenvectors(u, p))
    }
    #[inline]
    fn equilibrium(&self, theta: T, flow: T, p: &Self::Point) -> Option<(State<T>, State<T>)> {
        each!(self, m => m.equilibrium(theta, flow, p))
    }
    fn equilibrium_parameter(&self, u: &State<T>, p: &Self::Point) -> Option<T> {
        each!(self, m => m.equilibrium_parameter(u, p))
    }
    fn has_moving_equilibria(&self) -> bool {
        each!(self, m => m.has_moving_equilibria())
    }
    #[inline]
    fn equilibrium_flux_and_source(
        &self,
        u: &State<T>,
        du: &State<T>,
        p: &Self::Point,
    ) -> (State<T>, State<T>) {
        each!(self, m => m.equilibrium_flux_and_source(u, du, p))
    }
    /// The held model's batch: one choice of model for all points.
    #[inline(always)]
    fn equilibrium_flux_and_source_batch(
        &self,
        u: &[State<T>],
        du: &[State<T>],
        p: &[Self::Point],
        flux: &mut [State<T>],
        source: &mut [State<T>],
    ) {
        each!(self, m => m.equilibrium_flux_and_source_batch(u, du, p, flux, source))
    }
    fn is_admissible(&self, u: &State<T>, p: &Self::Point) -> bool {
        each!(self, m => m.is_admissible(u, p))
    }
}

impl<T: Real, G: Geometry<T>, W: WallLaw<T>, C: Closure<T>> Model<T> for AnyModel<T, G, W, C> {
    fn name(&self) -> &str {
        each!(self, m => m.name())
    }
    fn pressure(&self, u: &State<T>, p: &Self::Point) -> T {
        each!(self, m => m.pressure(u, p))
    }
    fn pressure_gradient(&self, u: &State<T>, p: &Self::Point) -> [T; 2] {
        each!(self, m => m.pressure_gradient(u, p))
    }
    fn reference_area(&self, p: &Self::Point) -> T {
        each!(self, m => m.reference_area(p))
    }
    fn reference_radius(&self, p: &Self::Point) -> T {
        each!(self, m => m.reference_radius(p))
    }
    fn reference_radius_derivative(&self, p: &Self::Point) -> T {
        each!(self, m => m.reference_radius_derivative(p))
    }
    fn density(&self) -> T {
        each!(self, m => m.density())
    }
    fn integral_curve(
        &self,
        family: usize,
        start: &State<T>,
        a: T,
        p: &Self::Point,
    ) -> Option<State<T>> {
        each!(self, m => m.integral_curve(family, start, a, p))
    }
    fn wall_friction(&self, u: &State<T>, p: &Self::Point) -> Option<(T, [T; 2])> {
        each!(self, m => m.wall_friction(u, p))
    }
}
