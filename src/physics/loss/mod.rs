//! Stenosis pressure losses: momentum sinks for the energy that the 1D
//! equations do not dissipate.
//!
//! Neither the classical nor the extended model loses mechanical energy
//! when the jet leaving a stenosis separates and mixes: downstream of the
//! throat the pressure recovers as in an inviscid flow, so both underpredict
//! the translesional pressure drop of moderate and severe stenoses
//! (docs/theory.md, section 16). A [`PressureLoss`] adds the missing sink to
//! the momentum equation of any [`Model`]; [`WithLoss`] joins the two into
//! one model, which the DG operator, the time steppers, the steady Newton
//! solver and the network layer use like any other.
//!
//! * [`SegmentLoss`]: the Young–Tsai / Seeley–Young lumped loss spread
//!   evenly over a vessel or a part of it (as svOneDSolver applies it to a
//!   stenosis segment), replacing the wall friction there.
//! * [`ExpansionLoss`]: a distributed Borda–Carnot loss acting where the
//!   lumen widens in the direction of the flow, for a smooth R0(z) stenosis
//!   inside one vessel.
//! * [`AnyLoss`]: one of these (or none), chosen at run time.
//! * [`LumpedStenosis`]: the whole Young–Tsai loss, inertance included, as
//!   a 0D [`TwoPort`] element joining two vessels of a network
//!   ([`crate::solver::network::NetworkBuilder::join_through`]).
//!
//! May import: the scalar, [`crate::error`], the numerics' balance-law
//! interface and the physics.

mod any_loss;
mod expansion;
mod segment;
mod two_port;
mod with_loss;

pub use any_loss::{AnyLoss, AnyLossPoint, LossKind};
pub use expansion::{DivergingRegion, ExpansionLoss, ExpansionPoint};
pub use segment::{SegmentLoss, SegmentPoint, YoungTsai};
pub use two_port::{LumpedStenosis, TwoPort};
pub use with_loss::{LossyPoint, WithLoss};

use crate::Real;
use crate::error::Error;
use crate::numerics::law::State;

#[cfg(doc)]
use crate::physics::model::Model;

/// What a loss may read of the vessel at one location (from the model's
/// reference geometry).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LossSite<T> {
    /// Axial position z.
    pub z: T,
    /// Reference area A0(z).
    pub reference_area: T,
    /// Reference radius R0(z).
    pub radius: T,
    /// dR0/dz.
    pub radius_derivative: T,
}

/// The whole vessel, as a loss sees it once at set-up
/// ([`PressureLoss::prepare`]).
pub struct LossVessel<'a, T> {
    /// Vessel length L.
    pub length: T,
    /// The model's fluid density ρ.
    pub density: T,
    /// The reference geometry at any z in [0, L].
    pub site: &'a dyn Fn(T) -> LossSite<T>,
}

/// A pressure loss: a sink s(A, Q, z) added to the right-hand side of the
/// momentum equation, ∂t Q + ∂z F_Q = S_Q + s, in the model's units
/// (s = -(A/ρ) ∂z p_loss, area times velocity per time).
///
/// A loss acts on the momentum equation only, so it conserves mass exactly;
/// it knows the reference geometry, not the numerics. A new loss is one
/// type implementing this trait.
pub trait PressureLoss<T: Real> {
    /// The loss's data at one quadrature point, computed once at set-up.
    type Point: Copy + core::fmt::Debug + Send + Sync + 'static;

    /// Short name for output ("young-tsai", "expansion", "none").
    fn name(&self) -> &str;

    /// Reads what the loss needs from the whole vessel (throat positions,
    /// the range it acts on) before any [`PressureLoss::point`] is asked
    /// for, and checks that it fits the vessel. Does nothing by default.
    fn prepare(&mut self, _vessel: &LossVessel<'_, T>) -> Result<(), Error> {
        Ok(())
    }

    /// The loss's data at one location.
    fn point(&self, site: &LossSite<T>) -> Self::Point;

    /// The momentum sink s at the state u = (A, Q). It must vanish at
    /// Q = 0 (a loss dissipates the energy of a flow), so that the model's
    /// states at rest stay steady with it.
    fn source(&self, u: &State<T>, p: &Self::Point) -> T;

    /// (∂s/∂A, ∂s/∂Q), for the steady Newton solver.
    fn source_derivatives(&self, u: &State<T>, p: &Self::Point) -> [T; 2];

    /// Whether the loss replaces the model's wall friction at this point
    /// (a lumped loss that already contains the lesion's viscous loss).
    fn replaces_wall_friction(&self, _p: &Self::Point) -> bool {
        false
    }

    /// Whether [`PressureLoss::replaces_wall_friction`] can be true
    /// anywhere (then the model must report its friction).
    fn may_replace_wall_friction(&self) -> bool {
        false
    }

    /// Whether the loss can act anywhere (`true` by default). `false`
    /// promises that [`PressureLoss::source`] and its derivatives are zero
    /// everywhere and that it replaces no friction (no loss: a [`WithLoss`]
    /// then skips the loss's pass over the points of a batch).
    fn acts(&self) -> bool {
        true
    }
}
