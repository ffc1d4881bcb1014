//! Run-time choice of a pressure loss.

use super::{
    ExpansionLoss, ExpansionPoint, LossSite, LossVessel, PressureLoss, SegmentLoss, SegmentPoint,
};
use crate::Real;
use crate::error::Error;
use crate::numerics::law::State;

/// No loss, the lumped [`SegmentLoss`] or the distributed
/// [`ExpansionLoss`], chosen at run time (a command line, a model file),
/// so that one solver type serves all three.
///
/// ```
/// use bloodflow1d::prelude::*;
/// use bloodflow1d::physics::loss::{AnyLoss, ExpansionLoss, LossKind, PressureLoss, WithLoss};
/// let vessel = Vessel::new(
///     Uniform::new(10.0_f64, 0.3)?,
///     SqrtAreaWall::new(1.0e5, 0.0)?,
///     PowerLawProfile::poiseuille(),
///     Fluid::new(1.06, 0.04)?,
/// )?;
/// let kind: LossKind = "expansion".parse()?;
/// assert_eq!(kind, LossKind::Expansion);
/// let model = WithLoss::new(
///     ClassicalModel::new(vessel),
///     AnyLoss::Expansion(ExpansionLoss::borda_carnot()),
/// )?;
/// assert_eq!(model.loss().name(), "expansion");
/// # Ok::<(), bloodflow1d::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub enum AnyLoss<T> {
    /// No loss.
    None,
    /// [`SegmentLoss`].
    Segment(SegmentLoss<T>),
    /// [`ExpansionLoss`].
    Expansion(ExpansionLoss<T>),
}

/// The point data of an [`AnyLoss`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AnyLossPoint<T> {
    /// No loss.
    None,
    /// [`SegmentLoss`].
    Segment(SegmentPoint<T>),
    /// [`ExpansionLoss`].
    Expansion(ExpansionPoint<T>),
}

/// The shipped losses by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LossKind {
    /// `"none"`.
    #[default]
    None,
    /// `"young-tsai"`: [`SegmentLoss`].
    YoungTsai,
    /// `"expansion"`: [`ExpansionLoss`].
    Expansion,
}

impl LossKind {
    /// Every kind, in the order of [`LossKind::NAMES`].
    pub const ALL: [LossKind; 3] = [LossKind::None, LossKind::YoungTsai, LossKind::Expansion];
    /// The names [`LossKind`] parses.
    pub const NAMES: [&'static str; 3] = ["none", "young-tsai", "expansion"];

    /// The name.
    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }
}

impl core::str::FromStr for LossKind {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self, Error> {
        crate::error::parse_name(s, &Self::ALL, Self::name, "stenosis loss")
    }
}

impl<T: Real> PressureLoss<T> for AnyLoss<T> {
    type Point = AnyLossPoint<T>;

    fn name(&self) -> &str {
        match self {
            Self::None => "none",
            Self::Segment(l) => l.name(),
            Self::Expansion(l) => l.name(),
        }
    }

    fn prepare(&mut self, vessel: &LossVessel<'_, T>) -> Result<(), Error> {
        match self {
            Self::None => Ok(()),
            Self::Segment(l) => l.prepare(vessel),
            Self::Expansion(l) => l.prepare(vessel),
        }
    }

    fn point(&self, site: &LossSite<T>) -> AnyLossPoint<T> {
        match self {
            Self::None => AnyLossPoint::None,
            Self::Segment(l) => AnyLossPoint::Segment(l.point(site)),
            Self::Expansion(l) => AnyLossPoint::Expansion(l.point(site)),
        }
    }

    #[inline]
    fn source(&self, u: &State<T>, p: &AnyLossPoint<T>) -> T {
        match (self, p) {
            (Self::Segment(l), AnyLossPoint::Segment(p)) => l.source(u, p),
            (Self::Expansion(l), AnyLossPoint::Expansion(p)) => l.source(u, p),
            _ => T::zero(),
        }
    }

    fn source_derivatives(&self, u: &State<T>, p: &AnyLossPoint<T>) -> [T; 2] {
        match (self, p) {
            (Self::Segment(l), AnyLossPoint::Segment(p)) => l.source_derivatives(u, p),
            (Self::Expansion(l), AnyLossPoint::Expansion(p)) => l.source_derivatives(u, p),
            _ => [T::zero(); 2],
        }
    }

    fn acts(&self) -> bool {
        !matches!(self, Self::None)
    }

    fn may_replace_wall_friction(&self) -> bool {
        match self {
            Self::Segment(l) => l.may_replace_wall_friction(),
            _ => false,
        }
    }

    fn replaces_wall_friction(&self, p: &AnyLossPoint<T>) -> bool {
        match (self, p) {
            (Self::Segment(l), AnyLossPoint::Segment(p)) => l.replaces_wall_friction(p),
            _ => false,
        }
    }
}
