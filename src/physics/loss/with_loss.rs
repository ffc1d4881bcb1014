//! A model with a pressure loss in its momentum equation.

use nalgebra::Matrix2;

use super::{LossSite, LossVessel, PressureLoss};
use crate::Real;
use crate::error::Error;
use crate::numerics::law::{BalanceLaw, State};
use crate::physics::delegate;
use crate::physics::model::Model;

/// A [`Model`] whose momentum equation carries the sink of a
/// [`PressureLoss`]: same flux, wave speeds, pressure and characteristics,
/// source S + (0, s). Where the loss replaces the wall friction, the
/// model's friction ([`Model::wall_friction`]) is taken out.
///
/// ```
/// use bloodflow1d::prelude::*;
/// use bloodflow1d::physics::loss::{ExpansionLoss, WithLoss};
/// let vessel = Vessel::new(
///     PaperStenosis::new(6.0_f64, 0.18, 0.5)?,
///     SqrtAreaWall::thin_shell(0.06, 5.02e6, 0.5, 0.18, 0.0)?,
///     PowerLawProfile::from_gamma(9.0)?,
///     Fluid::new(1.055, 0.04)?,
/// )?;
/// let loss = ExpansionLoss::of_closure(&vessel.closure);
/// let model = WithLoss::new(ExtendedModel::new(vessel.clone()), loss)?;
/// let mut solver = SolverBuilder::new(model)
///     .elements(100)
///     .degree(2)
///     .inlet(BoundaryCondition::poiseuille_peak_velocity(45.0))
///     .outlet(BoundaryCondition::pressure(0.0))
///     .build()?;
/// SteadySolver::default().solve(&mut solver)?;
/// let with_loss = solver.evaluate(0.0)?.pressure;
///
/// let mut plain = SolverBuilder::new(ExtendedModel::new(vessel))
///     .elements(100)
///     .degree(2)
///     .inlet(BoundaryCondition::poiseuille_peak_velocity(45.0))
///     .outlet(BoundaryCondition::pressure(0.0))
///     .build()?;
/// SteadySolver::default().solve(&mut plain)?;
/// // the separation loss raises the pressure needed to drive the flow
/// assert!(with_loss > 1.2 * plain.evaluate(0.0)?.pressure);
/// # Ok::<(), bloodflow1d::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct WithLoss<M, L> {
    model: M,
    loss: L,
}

/// The data of a [`WithLoss`] model at one point: the model's and the
/// loss's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LossyPoint<P, Q> {
    /// The model's point data.
    pub model: P,
    /// The loss's point data.
    pub loss: Q,
}

impl<M, L> WithLoss<M, L> {
    /// Adds `loss` to `model`'s momentum equation. The loss first reads the
    /// vessel ([`PressureLoss::prepare`]); fails if it does not fit the
    /// vessel, or if it replaces the wall friction of a model that does not
    /// say what its friction is ([`Model::wall_friction`] is `None`).
    pub fn new<T: Real>(model: M, mut loss: L) -> Result<Self, Error>
    where
        M: Model<T>,
        L: PressureLoss<T>,
    {
        let site = |z: T| site_of(&model, z, &model.point(z));
        let length = model.length();
        loss.prepare(&LossVessel {
            length,
            density: model.density(),
            site: &site,
        })?;
        let me = Self { model, loss };
        // A replaced friction must be known: ask the model at rest.
        if me.loss.may_replace_wall_friction() {
            let p = me.model.point(T::zero());
            let u = State::new(me.model.reference_area(&p), T::zero());
            if me.model.wall_friction(&u, &p).is_none() {
                return Err(Error::Configuration(format!(
                    "the {} loss replaces the wall friction, but the model `{}` does not \
                     report its friction (Model::wall_friction); keep the friction or \
                     implement wall_friction for the model",
                    me.loss.name(),
                    me.model.name()
                )));
            }
        }
        Ok(me)
    }

    /// The model without the loss.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// The loss.
    pub fn loss(&self) -> &L {
        &self.loss
    }

    /// The model and the loss.
    pub fn into_parts(self) -> (M, L) {
        (self.model, self.loss)
    }
}

/// What the loss sees of the model at z (whose point data are `p`).
fn site_of<T: Real, M: Model<T>>(model: &M, z: T, p: &M::Point) -> LossSite<T> {
    LossSite {
        z,
        reference_area: model.reference_area(p),
        radius: model.reference_radius(p),
        radius_derivative: model.reference_radius_derivative(p),
    }
}

impl<M, L> WithLoss<M, L> {
    /// The loss's sink minus the friction it replaces.
    #[inline]
    fn extra<T: Real>(&self, u: &State<T>, p: &LossyPoint<M::Point, L::Point>) -> T
    where
        M: Model<T>,
        L: PressureLoss<T>,
    {
        let s = self.loss.source(u, &p.loss);
        if self.loss.replaces_wall_friction(&p.loss) {
            s - self.friction(u, p).0
        } else {
            s
        }
    }

    #[inline]
    fn friction<T: Real>(&self, u: &State<T>, p: &LossyPoint<M::Point, L::Point>) -> (T, [T; 2])
    where
        M: Model<T>,
        L: PressureLoss<T>,
    {
        // `new` checked that the model reports its friction.
        self.model
            .wall_friction(u, &p.model)
            .unwrap_or((T::zero(), [T::zero(); 2]))
    }
}

/// Trait methods that are the model's own, one signature a line: the
/// arguments are passed on by name, the point `p` (after the `;`) as the
/// model's part of it.
macro_rules! via_model {
    ($($(#[$attr:meta])* fn $name:ident(&self $(, $arg:ident: $ty:ty)* $(; $p:ident)?) $(-> $ret:ty)?;)*) => {
        $(
            $(#[$attr])*
            fn $name(&self $(, $arg: $ty)* $(, $p: &Self::Point)?) $(-> $ret)? {
                self.model.$name($($arg,)* $(&$p.model)?)
            }
        )*
    };
}

impl<T: Real, M: Model<T>, L: PressureLoss<T>> BalanceLaw<T> for WithLoss<M, L> {
    type Point = LossyPoint<M::Point, L::Point>;

    fn point(&self, z: T) -> Self::Point {
        let model = self.model.point(z);
        let loss = self.loss.point(&site_of(&self.model, z, &model));
        LossyPoint { model, loss }
    }
    fn point_from_left(&self, z: T) -> Self::Point {
        let model = self.model.point_from_left(z);
        let loss = self.loss.point(&site_of(&self.model, z, &model));
        LossyPoint { model, loss }
    }
    delegate::law_methods!(via_model);
    #[inline]
    fn source(&self, u: &State<T>, du: &State<T>, p: &Self::Point) -> State<T> {
        let mut s = self.model.source(u, du, &p.model);
        s[1] += self.extra(u, p);
        s
    }
    fn source_jacobian(
        &self,
        u: &State<T>,
        du: &State<T>,
        p: &Self::Point,
    ) -> (Matrix2<T>, Matrix2<T>) {
        let (mut ju, jg) = self.model.source_jacobian(u, du, &p.model);
        let [da, dq] = self.loss.source_derivatives(u, &p.loss);
        ju[(1, 0)] += da;
        ju[(1, 1)] += dq;
        if self.loss.replaces_wall_friction(&p.loss) {
            let (_, [fa, fq]) = self.friction(u, p);
            ju[(1, 0)] -= fa;
            ju[(1, 1)] -= fq;
        }
        (ju, jg)
    }
    #[inline]
    fn flux_and_source(
        &self,
        u: &State<T>,
        du: &State<T>,
        p: &Self::Point,
    ) -> (State<T>, State<T>) {
        let (f, mut s) = self.model.flux_and_source(u, du, &p.model);
        s[1] += self.extra(u, p);
        (f, s)
    }
    /// The model's own batch on the model's part of the points (so that
    /// its per-point loop stays free of the loss and vectorises), then the
    /// loss, point by point, where it can act ([`PressureLoss::acts`]).
    /// Always inlined: the DG kernel's instruction-set dispatch compiles
    /// only what is inlined into it for the wider vectors.
    #[inline(always)]
    fn flux_and_source_batch(
        &self,
        u: &[State<T>],
        du: &[State<T>],
        p: &[Self::Point],
        flux: &mut [State<T>],
        source: &mut [State<T>],
    ) {
        self.flux_and_source_batch_in(u, du, p, |q| q, flux, source);
    }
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
        let n = u.len();
        let p = &p[..n];
        self.model
            .flux_and_source_batch_in(u, du, p, |q| &point(q).model, flux, source);
        if !self.loss.acts() {
            return;
        }
        for ((s, u), q) in source[..n].iter_mut().zip(u).zip(p) {
            s[1] += self.extra(u, point(q));
        }
    }
    /// The model's test on the model's part of the points.
    #[inline(always)]
    fn first_inadmissible(&self, u: &[State<T>], p: &[Self::Point]) -> Option<usize> {
        self.model.first_inadmissible_in(u, p, |q| &q.model)
    }
    #[inline(always)]
    fn first_inadmissible_in<Q>(
        &self,
        u: &[State<T>],
        p: &[Q],
        point: impl Fn(&Q) -> &Self::Point,
    ) -> Option<usize> {
        self.model.first_inadmissible_in(u, p, |q| &point(q).model)
    }
    /// The model's batch of its part without the loss (the members the
    /// well-balanced scheme fits are the model's).
    #[inline(always)]
    fn equilibrium_flux_and_source_batch(
        &self,
        u: &[State<T>],
        du: &[State<T>],
        p: &[Self::Point],
        flux: &mut [State<T>],
        source: &mut [State<T>],
    ) {
        self.equilibrium_flux_and_source_batch_in(u, du, p, |q| q, flux, source);
    }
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
        self.model.equilibrium_flux_and_source_batch_in(
            u,
            du,
            p,
            |q| &point(q).model,
            flux,
            source,
        );
    }
}

impl<T: Real, M: Model<T>, L: PressureLoss<T>> Model<T> for WithLoss<M, L> {
    delegate::model_methods!(via_model);
    fn wall_friction(&self, u: &State<T>, p: &Self::Point) -> Option<(T, [T; 2])> {
        if self.loss.replaces_wall_friction(&p.loss) {
            Some((T::zero(), [T::zero(); 2]))
        } else {
            self.model.wall_friction(u, &p.model)
        }
    }
}
