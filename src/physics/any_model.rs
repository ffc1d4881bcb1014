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
use crate::numerics::law::{BalanceLaw, State, in_chunks};
use crate::physics::closure::Closure;
use crate::physics::delegate;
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

/// Trait methods that call the same method on whichever model is held, one
/// signature a line: the arguments are passed on by name, and the point `p`
/// (after the `;`, of type `&Self::Point`) last.
macro_rules! each_method {
    ($($(#[$attr:meta])* fn $name:ident(&self $(, $arg:ident: $ty:ty)* $(; $p:ident)?) $(-> $ret:ty)?;)*) => {
        $(
            $(#[$attr])*
            fn $name(&self $(, $arg: $ty)* $(, $p: &Self::Point)?) $(-> $ret)? {
                match self {
                    AnyModel::Classical(m) => m.$name($($arg,)* $($p)?),
                    AnyModel::Extended(m) => m.$name($($arg,)* $($p)?),
                    AnyModel::Custom(m) => m.$name($($arg,)* $($p)?),
                }
            }
        )*
    };
}

impl<T: Real, G: Geometry<T>, W: WallLaw<T>, C: Closure<T>> BalanceLaw<T> for AnyModel<T, G, W, C> {
    type Point = VesselPoint<T, W::Point>;

    each_method! {
        fn point(&self, z: T) -> Self::Point;
        fn point_from_left(&self, z: T) -> Self::Point;
        #[inline] fn source(&self, u: &State<T>, du: &State<T>; p) -> State<T>;
        fn source_jacobian(&self, u: &State<T>, du: &State<T>; p) -> (Matrix2<T>, Matrix2<T>);
        #[inline] fn flux_and_source(&self, u: &State<T>, du: &State<T>; p) -> (State<T>, State<T>);
        #[inline(always)] fn flux_and_source_batch(&self, u: &[State<T>], du: &[State<T>], p: &[Self::Point], flux: &mut [State<T>], source: &mut [State<T>]);
        #[inline(always)] fn first_inadmissible(&self, u: &[State<T>], p: &[Self::Point]) -> Option<usize>;
        /// The held model's batch: one choice of model for all points.
        #[inline(always)] fn equilibrium_flux_and_source_batch(&self, u: &[State<T>], du: &[State<T>], p: &[Self::Point], flux: &mut [State<T>], source: &mut [State<T>]);
    }
    delegate::law_methods!(each_method);

    /// The held model's batch on the records' points: one choice of model
    /// for all points (a custom model's own batch on chunks of copied
    /// points).
    #[inline(always)]
    fn flux_and_source_batch_in<Q>(
        &self,
        u: &[State<T>],
        du: &[State<T>],
        p: &[Q],
        point: impl Fn(&Q) -> &Self::Point,
        flux: &mut [State<T>],
        source: &mut [State<T>],
    ) {
        match self {
            AnyModel::Classical(m) => m.flux_and_source_batch_in(u, du, p, point, flux, source),
            AnyModel::Extended(m) => m.flux_and_source_batch_in(u, du, p, point, flux, source),
            AnyModel::Custom(m) => in_chunks(&p[..u.len()], point, |r, points| {
                let (f, s) = (&mut flux[r.clone()], &mut source[r.clone()]);
                m.flux_and_source_batch(&u[r.clone()], &du[r], points, f, s);
            }),
        }
    }

    /// The held model's test on the records' points (see
    /// [`AnyModel::flux_and_source_batch_in`]).
    #[inline(always)]
    fn first_inadmissible_in<Q>(
        &self,
        u: &[State<T>],
        p: &[Q],
        point: impl Fn(&Q) -> &Self::Point,
    ) -> Option<usize> {
        match self {
            AnyModel::Classical(m) => m.first_inadmissible_in(u, p, point),
            AnyModel::Extended(m) => m.first_inadmissible_in(u, p, point),
            AnyModel::Custom(m) => {
                let mut first = None;
                in_chunks(&p[..u.len()], point, |r, points| {
                    if first.is_none() {
                        first = m
                            .first_inadmissible(&u[r.clone()], points)
                            .map(|i| r.start + i);
                    }
                });
                first
            }
        }
    }

    /// The held model's batch on the records' points (see
    /// [`AnyModel::flux_and_source_batch_in`]).
    #[inline(always)]
    fn equilibrium_flux_and_source_batch_in<Q>(
        &self,
        u: &[State<T>],
        du: &[State<T>],
        p: &[Q],
        point: impl Fn(&Q) -> &Self::Point,
        flux: &mut [State<T>],
        source: &mut [State<T>],
    ) {
        match self {
            AnyModel::Classical(m) => {
                m.equilibrium_flux_and_source_batch_in(u, du, p, point, flux, source)
            }
            AnyModel::Extended(m) => {
                m.equilibrium_flux_and_source_batch_in(u, du, p, point, flux, source)
            }
            AnyModel::Custom(m) => in_chunks(&p[..u.len()], point, |r, points| {
                let (f, s) = (&mut flux[r.clone()], &mut source[r.clone()]);
                m.equilibrium_flux_and_source_batch(&u[r.clone()], &du[r], points, f, s);
            }),
        }
    }
}

impl<T: Real, G: Geometry<T>, W: WallLaw<T>, C: Closure<T>> Model<T> for AnyModel<T, G, W, C> {
    delegate::model_methods!(each_method);
    each_method! {
        fn wall_friction(&self, u: &State<T>; p) -> Option<(T, [T; 2])>;
    }
}
