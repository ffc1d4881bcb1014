//! One model type for vessels that differ in physics: [`VesselModel`]
//! holds the classical or the extended model (or a user model) with any
//! geometry and, optionally, a stenosis pressure loss, so that the vessels
//! of one network (or the cases of one sweep) each choose their own physics
//! and still share one solver type.
//!
//! May import: the scalar, [`crate::error`] and the physics.

use std::sync::Arc;

use crate::Real;
use crate::error::Error;
use crate::physics::any_model::{AnyModel, ModelKind};
use crate::physics::closure::{Closure, PowerLawProfile};
use crate::physics::geometry::Geometry;
use crate::physics::loss::{AnyLoss, ExpansionLoss, SegmentLoss, WithLoss};
use crate::physics::model::{ClassicalModel, ExtendedModel};
use crate::physics::vessel::Vessel;
use crate::physics::wall::{SqrtAreaWall, WallLaw};

/// A geometry chosen at run time (any [`Geometry`] behind a shared
/// pointer).
pub type SharedGeometry<T> = Arc<dyn Geometry<T> + Send + Sync>;

/// The model of one vessel whose physics is chosen per vessel: classical
/// or extended ([`AnyModel`]), any geometry ([`SharedGeometry`]), with or
/// without a stenosis loss ([`AnyLoss`]). The wall law and the closure
/// are type parameters (by default the square-root law and the power-law
/// profile).
///
/// Build one with [`VesselModel::classical`], [`VesselModel::extended`] or
/// [`VesselModel::of_kind`], and add a loss with
/// [`VesselModel::with_loss`]. The run-time choice costs kernel time
/// against the concrete model types, about what [`AnyModel`]'s choice of
/// model costs (a match per call outside the model's own batches; the
/// batches choose once and read the model's part of the points in place,
/// [`BalanceLaw::flux_and_source_batch_in`]): about 1.3 times the concrete
/// `ExtendedModel`'s time per DOF and stage (`perf_report`'s
/// `vessel_model_ratio`, docs/performance.md).
///
/// [`BalanceLaw::flux_and_source_batch_in`]: crate::numerics::law::BalanceLaw::flux_and_source_batch_in
///
/// A network of classical vessels with one extended, stenotic vessel that
/// carries the separation loss (cgs units, the paper's 50 % stenosis):
///
/// ```
/// use bloodflow1d::prelude::*;
/// use bloodflow1d::physics::loss::ExpansionLoss;
/// use bloodflow1d::solver::network::NetworkBuilder;
/// let fluid = Fluid::new(1.055, 0.04)?;
/// let wall = SqrtAreaWall::thin_shell(0.06, 5.02e6, 0.5, 0.18, 0.0)?;
/// let profile = PowerLawProfile::from_gamma(9.0)?;
/// let straight = || -> Result<_, Error> {
///     Ok(VesselModel::classical(Vessel::new(Uniform::new(5.0, 0.18)?, wall, profile, fluid)?))
/// };
/// let narrowed = Vessel::new(PaperStenosis::new(6.0, 0.18, 0.5)?, wall, profile, fluid)?;
/// let loss = ExpansionLoss::of_closure(&narrowed.closure);
/// let stenotic = VesselModel::extended(narrowed).with_loss(loss)?;
///
/// let mut net = NetworkBuilder::new();
/// let a = net.add_vessel("proximal", SolverBuilder::new(straight()?)
///     .elements(10).inlet(BoundaryCondition::flow(2.0)));
/// let s = net.add_vessel("stenosis", SolverBuilder::new(stenotic).elements(60).degree(2));
/// let b = net.add_vessel("distal", SolverBuilder::new(straight()?)
///     .elements(10).outlet(BoundaryCondition::pressure(0.0)));
/// net.join([a.outlet(), s.inlet()]);
/// net.join([s.outlet(), b.inlet()]);
/// let mut solver = net.build()?;
/// SteadySolver::default().solve(&mut solver)?;
/// assert_eq!(solver.model(s.0)?.name(), "extended");
/// assert_eq!(solver.model(a.0)?.name(), "classical");
/// let drop = |v: usize, l: f64| -> Result<f64, Error> {
///     Ok(solver.evaluate(v, 0.0)?.pressure - solver.evaluate(v, l)?.pressure)
/// };
/// // the flow passes; the distal tube loses what the profile's friction
/// // K_R = 2 π ν (γ + 2) takes from a rigid tube, ρ K_R Q L / A0², to 1 %
/// assert!((solver.evaluate(b.0, 5.0)?.flow - 2.0).abs() < 1e-9);
/// let a0 = std::f64::consts::PI * 0.18 * 0.18;
/// let poiseuille = 1.055 * 22.0 * std::f64::consts::PI * 0.04 * 2.0 * 5.0 / (a0 * a0);
/// assert!((drop(b.0, 5.0)? / poiseuille - 1.0).abs() < 0.01);
/// // and the stenosis takes more than the two straight tubes together
/// assert!(drop(s.0, 6.0)? > drop(a.0, 5.0)? + drop(b.0, 5.0)?);
/// # Ok::<(), bloodflow1d::Error>(())
/// ```
pub type VesselModel<T = f64, W = SqrtAreaWall<T>, C = PowerLawProfile<T>> =
    WithLoss<AnyModel<T, SharedGeometry<T>, W, C>, AnyLoss<T>>;

impl<T: Real, W: WallLaw<T>, C: Closure<T>>
    WithLoss<AnyModel<T, SharedGeometry<T>, W, C>, AnyLoss<T>>
{
    /// The model of `kind` on `vessel`, without a loss.
    pub fn of_kind<G: Geometry<T> + Send + Sync + 'static>(
        kind: ModelKind,
        vessel: Vessel<T, G, W, C>,
    ) -> Self {
        Self::lossless(kind.build(share_geometry(vessel)))
    }

    /// The classical model on `vessel`, without a loss.
    pub fn classical<G: Geometry<T> + Send + Sync + 'static>(vessel: Vessel<T, G, W, C>) -> Self {
        Self::lossless(AnyModel::Classical(ClassicalModel::new(share_geometry(
            vessel,
        ))))
    }

    /// The extended model (the paper's wall traction) on `vessel`, without
    /// a loss.
    pub fn extended<G: Geometry<T> + Send + Sync + 'static>(vessel: Vessel<T, G, W, C>) -> Self {
        Self::lossless(AnyModel::Extended(ExtendedModel::new(share_geometry(
            vessel,
        ))))
    }

    /// The same model with `loss` in its momentum equation (replacing any
    /// loss it had); fails as [`WithLoss::new`] does when the loss does not
    /// fit the vessel.
    pub fn with_loss(self, loss: impl Into<AnyLoss<T>>) -> Result<Self, Error> {
        WithLoss::new(self.into_parts().0, loss.into())
    }

    /// The vessel data (`None` for a custom model, whose data are its own).
    pub fn vessel(&self) -> Option<&Vessel<T, SharedGeometry<T>, W, C>> {
        self.model().vessel()
    }

    fn lossless(model: AnyModel<T, SharedGeometry<T>, W, C>) -> Self {
        WithLoss::new(model, AnyLoss::None)
            .expect("no loss always fits: AnyLoss::None prepares nothing and keeps the friction")
    }
}

/// The vessel with its geometry behind a shared pointer.
fn share_geometry<T: Real, G: Geometry<T> + Send + Sync + 'static, W, C>(
    vessel: Vessel<T, G, W, C>,
) -> Vessel<T, SharedGeometry<T>, W, C> {
    Vessel {
        geometry: Arc::new(vessel.geometry),
        wall: vessel.wall,
        closure: vessel.closure,
        fluid: vessel.fluid,
    }
}

impl<T> From<SegmentLoss<T>> for AnyLoss<T> {
    fn from(loss: SegmentLoss<T>) -> Self {
        AnyLoss::Segment(loss)
    }
}

impl<T> From<ExpansionLoss<T>> for AnyLoss<T> {
    fn from(loss: ExpansionLoss<T>) -> Self {
        AnyLoss::Expansion(loss)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numerics::law::{BalanceLaw, State};
    use crate::physics::fluid::Fluid;
    use crate::physics::geometry::PaperStenosis;
    use crate::physics::loss::{PressureLoss, YoungTsai};
    use crate::physics::model::Model;
    use nalgebra::Matrix2;

    fn vessel() -> Vessel<f64, PaperStenosis<f64>, SqrtAreaWall<f64>, PowerLawProfile<f64>> {
        Vessel::new(
            PaperStenosis::new(6.0, 0.18, 0.5).unwrap(),
            SqrtAreaWall::thin_shell(0.06, 5.02e6, 0.5, 0.18, 0.0).unwrap(),
            PowerLawProfile::from_gamma(9.0).unwrap(),
            Fluid::new(1.055, 0.04).unwrap(),
        )
        .unwrap()
    }

    /// Without a loss, a vessel model is its concrete model to the bit, point
    /// by point and in batches.
    #[test]
    fn lossless_model_is_the_concrete_model() {
        let concrete = ExtendedModel::new(vessel());
        let wrapped: VesselModel = VesselModel::extended(vessel());
        let (mut us, mut dus, mut ps, mut qs) = (vec![], vec![], vec![], vec![]);
        for i in 0..=60 {
            let z = 0.1 * f64::from(i);
            let (p, q) = (concrete.point(z), wrapped.point(z));
            let u = State::new(0.9 * concrete.reference_area(&p), 3.0 + 0.1 * z);
            let du = State::new(0.01, -0.2);
            assert_eq!(concrete.flux(&u, &p), wrapped.flux(&u, &q));
            assert_eq!(concrete.source(&u, &du, &p), wrapped.source(&u, &du, &q));
            assert_eq!(concrete.eigenvalues(&u, &p), wrapped.eigenvalues(&u, &q));
            assert_eq!(concrete.pressure(&u, &p), wrapped.pressure(&u, &q));
            us.push(u);
            dus.push(du);
            ps.push(p);
            qs.push(q);
        }
        let n = us.len();
        let (mut fa, mut sa) = (vec![State::zeros(); n], vec![State::zeros(); n]);
        let (mut fb, mut sb) = (vec![State::zeros(); n], vec![State::zeros(); n]);
        concrete.flux_and_source_batch(&us, &dus, &ps, &mut fa, &mut sa);
        wrapped.flux_and_source_batch(&us, &dus, &qs, &mut fb, &mut sb);
        let bits = |v: &[State<f64>]| -> Vec<[u64; 2]> {
            v.iter().map(|x| [x[0].to_bits(), x[1].to_bits()]).collect()
        };
        let (a, b) = ((bits(&fa), bits(&sa)), (bits(&fb), bits(&sb)));
        assert_eq!(a, b);
    }

    /// With a loss that acts, and with each choice of model (a custom one
    /// too), the batches give bitwise the point-by-point values, and the
    /// batch admissibility test finds the first bad state.
    #[test]
    fn batches_with_a_loss_are_the_pointwise_values() {
        let custom: crate::physics::any_model::CustomModel<f64, SqrtAreaWall<f64>> =
            Arc::new(ClassicalModel::new(vessel()));
        let models: [VesselModel; 3] = [
            VesselModel::classical(vessel()),
            VesselModel::extended(vessel()),
            WithLoss::new(AnyModel::Custom(custom), AnyLoss::None).unwrap(),
        ];
        for plain in models {
            let lossy = plain
                .with_loss(ExpansionLoss::of_closure(&vessel().closure))
                .unwrap();
            let (mut us, mut dus, mut ps) = (vec![], vec![], vec![]);
            for i in 0..=60 {
                let z = 0.1 * f64::from(i);
                let p = lossy.point(z);
                us.push(State::new(0.9 * lossy.reference_area(&p), 3.0 + 0.1 * z));
                dus.push(State::new(0.01 * z, -0.2));
                ps.push(p);
            }
            let n = us.len();
            let (mut f, mut s) = (vec![State::zeros(); n], vec![State::zeros(); n]);
            lossy.flux_and_source_batch(&us, &dus, &ps, &mut f, &mut s);
            let mut acted = false;
            for i in 0..n {
                let (fi, si) = lossy.flux_and_source(&us[i], &dus[i], &ps[i]);
                assert_eq!(
                    [f[i][0].to_bits(), f[i][1].to_bits()],
                    [fi[0].to_bits(), fi[1].to_bits()]
                );
                assert_eq!(
                    [s[i][0].to_bits(), s[i][1].to_bits()],
                    [si[0].to_bits(), si[1].to_bits()]
                );
                let model_only = lossy.model().source(&us[i], &dus[i], &ps[i].model);
                acted |= si[1] != model_only[1];
            }
            assert!(acted, "{}: the loss acts somewhere", lossy.name());
            assert_eq!(lossy.first_inadmissible(&us, &ps), None);
            us[17][0] = -1.0;
            us[40][0] = 0.0;
            assert_eq!(lossy.first_inadmissible(&us, &ps), Some(17));
        }
    }

    type Inner = ClassicalModel<f64, PaperStenosis<f64>, SqrtAreaWall<f64>, PowerLawProfile<f64>>;

    /// The scalar of the delegation lists (`delegate::law_methods!`).
    type T = f64;

    /// A user model whose own batch differs from its pointwise values by a
    /// marker (so a test sees which one ran).
    struct Marked(Inner);

    const MARK: f64 = 1e6;

    macro_rules! via_inner {
        ($($(#[$attr:meta])* fn $name:ident(&self $(, $arg:ident: $ty:ty)* $(; $p:ident)?) $(-> $ret:ty)?;)*) => {
            $(fn $name(&self $(, $arg: $ty)* $(, $p: &Self::Point)?) $(-> $ret)? {
                self.0.$name($($arg,)* $($p)?)
            })*
        };
    }

    impl BalanceLaw<f64> for Marked {
        type Point = <Inner as BalanceLaw<f64>>::Point;
        fn point(&self, z: f64) -> Self::Point {
            self.0.point(z)
        }
        fn source(&self, u: &State<f64>, du: &State<f64>, p: &Self::Point) -> State<f64> {
            self.0.source(u, du, p)
        }
        crate::physics::delegate::law_methods!(via_inner);
        fn flux_and_source_batch(
            &self,
            u: &[State<f64>],
            du: &[State<f64>],
            p: &[Self::Point],
            flux: &mut [State<f64>],
            source: &mut [State<f64>],
        ) {
            for i in 0..u.len() {
                (flux[i], source[i]) = self.0.flux_and_source(&u[i], &du[i], &p[i]);
                source[i][0] += MARK;
            }
        }
    }

    impl Model<f64> for Marked {
        crate::physics::delegate::model_methods!(via_inner);
        fn wall_friction(&self, u: &State<f64>, p: &Self::Point) -> Option<(f64, [f64; 2])> {
            self.0.wall_friction(u, p)
        }
    }

    /// Inside a loss wrapper a user model's own batch still runs (on
    /// copied chunks of its points, more than one chunk here).
    #[test]
    fn a_user_models_own_batch_runs_inside_the_loss_wrapper() {
        let lossy = WithLoss::new(Marked(ClassicalModel::new(vessel())), AnyLoss::None).unwrap();
        let n = 150;
        let p: Vec<_> = (0..n)
            .map(|i| lossy.point(6.0 * i as f64 / n as f64))
            .collect();
        let u: Vec<_> = p
            .iter()
            .map(|p| State::new(lossy.reference_area(p), 2.0))
            .collect();
        let du = vec![State::zeros(); n];
        let (mut f, mut s) = (vec![State::zeros(); n], vec![State::zeros(); n]);
        lossy.flux_and_source_batch(&u, &du, &p, &mut f, &mut s);
        for i in 0..n {
            let (_, si) = lossy.flux_and_source(&u[i], &du[i], &p[i]);
            assert_eq!(s[i][0], si[0] + MARK, "point {i}");
            assert_eq!(s[i][1], si[1], "point {i}");
        }
    }

    /// A Young–Tsai loss over part of the vessel that replaces the wall
    /// friction there: the batch is the pointwise values, the equilibrium
    /// batch the model's own (without the loss).
    #[test]
    fn a_friction_replacing_loss_and_the_equilibrium_batch() {
        let model: VesselModel = VesselModel::classical(vessel());
        let lesion = SegmentLoss::new(YoungTsai::new(0.36, 0.18, 2.0).unwrap(), &vessel().fluid)
            .over(2.0, 4.0)
            .unwrap();
        let lossy = model.with_loss(lesion).unwrap();
        let n = 121;
        let p: Vec<_> = (0..n).map(|i| lossy.point(0.05 * i as f64)).collect();
        let u: Vec<_> = p
            .iter()
            .map(|p| State::new(0.95 * lossy.reference_area(p), 2.5))
            .collect();
        let du = vec![State::new(0.003, 0.0); n];
        let (mut f, mut s) = (vec![State::zeros(); n], vec![State::zeros(); n]);
        lossy.flux_and_source_batch(&u, &du, &p, &mut f, &mut s);
        let (mut ef, mut es) = (vec![State::zeros(); n], vec![State::zeros(); n]);
        lossy.equilibrium_flux_and_source_batch(&u, &du, &p, &mut ef, &mut es);
        let mut replaced = 0;
        for i in 0..n {
            let (fi, si) = lossy.flux_and_source(&u[i], &du[i], &p[i]);
            assert_eq!((f[i], s[i]), (fi, si), "point {i}");
            let (efi, esi) = lossy
                .model()
                .equilibrium_flux_and_source(&u[i], &du[i], &p[i].model);
            assert_eq!((ef[i], es[i]), (efi, esi), "point {i}");
            if lossy.wall_friction(&u[i], &p[i]) == Some((0.0, [0.0; 2])) {
                replaced += 1;
                assert_ne!(si, lossy.model().source(&u[i], &du[i], &p[i].model));
            }
        }
        // every point in [2, 4], the loss's range, and none outside
        let inside = (0..n).filter(|&i| (2.0..=4.0).contains(&(0.05 * i as f64)));
        assert_eq!(replaced, inside.count());
        assert!(replaced >= 39);
    }

    /// The separation loss adds a momentum sink behind the throat (where
    /// the vessel widens and the flow is forward) and nothing upstream.
    #[test]
    fn with_loss_adds_the_sink_downstream_of_the_throat() {
        let plain: VesselModel = VesselModel::of_kind(ModelKind::Classical, vessel());
        let lossy = plain
            .clone()
            .with_loss(ExpansionLoss::of_closure(&vessel().closure))
            .unwrap();
        assert_eq!(lossy.loss().name(), "expansion");
        let du = State::new(0.0, 0.0);
        let at = |z: f64| {
            let (p, q) = (plain.point(z), lossy.point(z));
            let u = State::new(plain.reference_area(&p), 5.0);
            lossy.source(&u, &du, &q)[1] - plain.source(&u, &du, &p)[1]
        };
        assert_eq!(at(2.0), 0.0);
        assert!(at(3.3) < 0.0, "sink behind the throat: {}", at(3.3));
        // a second loss replaces the first
        let replaced = lossy.with_loss(AnyLoss::None).unwrap();
        assert_eq!(replaced.loss().name(), "none");
    }
}
