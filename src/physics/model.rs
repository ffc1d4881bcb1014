//! The physics: 1D blood-flow models in (A, Q) variables.
//!
//! Both models are written for the physical area A = π R^2 and volumetric
//! flow rate Q (the paper drops π; see docs/theory.md), in conservative form
//! ∂t u + ∂z F = S with u = (A, Q):
//!
//! * [`ClassicalModel`]:
//!   F = [Q, α Q^2/A + I(A)/ρ],
//!   S = [0, -K_R Q/A + S_geo(A)/ρ],
//!   with the tube law's flux potential I and geometric source S_geo
//!   (for the square-root law, S_geo = G A ∂z√A0).
//! * [`ExtendedModel`] (Canic et al.): α → α + α_c(z) in the flux,
//!   α_c = -(2/35)(R0')^2, plus the sources (Q^2/A) ∂z α_c and
//!   -(A/ρ) ∂z p2 = -s ν [(Q_z - U A_z) ∂z ln R0 + Q ∂z^2 ln R0]
//!   from the viscous pressure correction p2 = s ρ ν U ∂z ln R0
//!   (s = γ + 2 for the paper's profile), with p = p1 + p2 (the paper's
//!   wall traction) or p = p1 - p2 ([`WallTraction::Consistent`]).
//!
//! Eigenvalues (both, a = α + α_c): λ± = a U ± sqrt(c^2 + a (a - 1) U^2),
//! c^2 = (A/ρ) ∂p1/∂A. With constant R0 the two models coincide exactly.

use crate::Real;
use crate::numerics::law::{BalanceLaw, State, pointwise_batch_in};
use crate::physics::closure::Closure;
use crate::physics::geometry::Geometry;
use crate::physics::vessel::{Vessel, VesselPoint};
use crate::physics::wall::WallLaw;
use nalgebra::Matrix2;

/// A blood-flow model: a [`BalanceLaw`] in (A, Q) with a pressure.
///
/// The boundary conditions and outputs use these physical quantities; the
/// numerics use only the [`BalanceLaw`] part.
pub trait Model<T: Real>: BalanceLaw<T> {
    /// Short name used in output ("classical", "extended", ...).
    fn name(&self) -> &str;

    /// Pressure p(A, Q) at the point (for the extended model p1 + p2).
    fn pressure(&self, u: &State<T>, p: &Self::Point) -> T;

    /// (∂p/∂A, ∂p/∂Q).
    fn pressure_gradient(&self, u: &State<T>, p: &Self::Point) -> [T; 2];

    /// Reference area A0(z) (where the elastic pressure equals p_ext).
    fn reference_area(&self, p: &Self::Point) -> T;

    /// Reference radius R0(z).
    fn reference_radius(&self, p: &Self::Point) -> T;

    /// dR0/dz.
    fn reference_radius_derivative(&self, p: &Self::Point) -> T;

    /// Fluid density ρ.
    fn density(&self) -> T;

    /// The integral curve of family `family` (0: λ-, 1: λ+), dQ/dA =
    /// λ_family, from `start` to the area `a`, where the model has it in
    /// closed form (`None` by default: the curve is then followed
    /// numerically, [`crate::physics::characteristics::curve_to_area`]).
    fn integral_curve(
        &self,
        _family: usize,
        _start: &State<T>,
        _a: T,
        _p: &Self::Point,
    ) -> Option<State<T>> {
        None
    }

    /// The wall-friction part of the momentum source at `u` with its
    /// derivatives (∂/∂A, ∂/∂Q), -K_R Q/A for the shipped models; `None`
    /// (the default) for a model that does not separate it. A pressure loss
    /// that replaces the friction ([`crate::physics::loss`]) needs it.
    fn wall_friction(&self, _u: &State<T>, _p: &Self::Point) -> Option<(T, [T; 2])> {
        None
    }
}

/// The classical (established) 1D model with variable R0(z), including
/// the geometric source term. See the [module docs](self).
///
/// ```
/// use bloodflow1d::prelude::*;
/// let vessel = Vessel::new(
///     Uniform::new(10.0_f64, 0.5).unwrap(),
///     SqrtAreaWall::new(1.0e5, 0.0).unwrap(),
///     PowerLawProfile::poiseuille(),
///     Fluid::new(1.06, 0.035).unwrap(),
/// ).unwrap();
/// let model = ClassicalModel::new(vessel);
/// let p = model.point(5.0);
/// let a0 = model.reference_area(&p);
/// assert!(model.pressure(&State::new(a0, 0.0), &p).abs() < 1e-9);
/// let [lm, lp] = model.eigenvalues(&State::new(a0, 0.0), &p);
/// assert!((lm + lp).abs() < 1e-12 && lp > 0.0);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ClassicalModel<T, G, W, C> {
    vessel: Vessel<T, G, W, C>,
    alpha: T,
    friction: T,
    inv_density: T,
}

/// The extended 1D model of Canic, Guo, Wang, Yue and Zheng for stenotic
/// arteries. See the [module docs](self).
///
/// ```
/// use bloodflow1d::prelude::*;
/// let vessel = Vessel::new(
///     PaperStenosis::new(6.0, 0.18, 0.5).unwrap(),
///     SqrtAreaWall::thin_shell(0.06, 5.02e6, 0.5, 0.18, 0.0).unwrap(),
///     PowerLawProfile::from_gamma(9.0).unwrap(),
///     Fluid::new(1.055, 0.04).unwrap(),
/// ).unwrap();
/// let model = ExtendedModel::new(vessel);
/// // the Coriolis correction is largest on the stenosis flanks and small
/// let worst = (0..600).map(|i| model.point(0.01 * i as f64).alpha_correction.abs())
///     .fold(0.0, f64::max);
/// assert!(worst > 1e-3 && worst < 0.05);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ExtendedModel<T, G, W, C> {
    vessel: Vessel<T, G, W, C>,
    alpha: T,
    friction: T,
    traction: WallTraction,
    /// ±s, the signed coefficient of p2 = ±s ρ ν U ∂z ln R0.
    shear: T,
    /// ±s ν, the signed coefficient of the viscous pressure source.
    shear_viscosity: T,
    inv_density: T,
}

/// Which viscous stresses at the inclined wall the extended model keeps
/// in its normal load, and so the sign of the viscous pressure correction
/// p2 = s ρ ν U ∂z ln R0 (docs/theory.md, section 5).
///
/// ```
/// use bloodflow1d::prelude::*;
/// let vessel = Vessel::new(
///     PaperStenosis::new(6.0, 0.18, 0.5).unwrap(),
///     SqrtAreaWall::thin_shell(0.06, 5.02e6, 0.5, 0.18, 0.0).unwrap(),
///     PowerLawProfile::from_gamma(9.0).unwrap(),
///     Fluid::new(1.055, 0.04).unwrap(),
/// ).unwrap();
/// let paper = ExtendedModel::new(vessel.clone());
/// let consistent = ExtendedModel::new(vessel).with_wall_traction(WallTraction::Consistent);
/// let p = paper.point(2.8); // diverging: ∂z ln R0 > 0
/// let u = State::new(0.06_f64, 2.29);
/// let p1 = paper.vessel().wall.pressure(u[0], &p.wall);
/// // p2 enters with opposite signs
/// let (a, b) = (paper.pressure(&u, &p) - p1, consistent.pressure(&u, &p) - p1);
/// assert!(a > 0.0 && (a + b).abs() < 1e-9 * a);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum WallTraction {
    /// The paper's model: of the viscous stress at the wall it keeps the
    /// shear part -μ ∂r u_z ∂z R and drops 2μ ∂r u_r, so p = p1 + p2.
    #[default]
    Paper,
    /// Both viscous terms of that order: at a no-slip wall
    /// ∂r u_r = ∂r u_z ∂z R, so the normal load is p + τ_w ∂z R
    /// (τ_w = -μ ∂r u_z the wall shear stress) and p = p1 - p2.
    Consistent,
}

impl WallTraction {
    /// The sign σ of p2 in p = p1 + σ p2 (1 for the paper's, -1 for the
    /// consistent traction).
    pub fn sign<T: Real>(self) -> T {
        match self {
            Self::Paper => T::one(),
            Self::Consistent => -T::one(),
        }
    }
}

impl<T: Real, G: Geometry<T>, W: WallLaw<T>, C: Closure<T>> ClassicalModel<T, G, W, C> {
    /// The classical model of a vessel.
    pub fn new(vessel: Vessel<T, G, W, C>) -> Self {
        Self {
            alpha: vessel.closure.alpha(),
            friction: vessel.friction_coefficient(),
            inv_density: T::one() / vessel.fluid.density(),
            vessel,
        }
    }
    /// The vessel.
    pub fn vessel(&self) -> &Vessel<T, G, W, C> {
        &self.vessel
    }
}

impl<T: Real, G: Geometry<T>, W: WallLaw<T>, C: Closure<T>> ExtendedModel<T, G, W, C> {
    /// The extended model of a vessel (with the paper's wall traction,
    /// [`WallTraction::Paper`]).
    pub fn new(vessel: Vessel<T, G, W, C>) -> Self {
        Self {
            alpha: vessel.closure.alpha(),
            friction: vessel.friction_coefficient(),
            traction: WallTraction::Paper,
            shear: T::zero(),
            shear_viscosity: T::zero(),
            inv_density: T::one() / vessel.fluid.density(),
            vessel,
        }
        .with_wall_traction(WallTraction::Paper)
    }

    /// Chooses the wall traction (the sign of p2).
    pub fn with_wall_traction(mut self, traction: WallTraction) -> Self {
        let s = self.vessel.closure.wall_shear_factor();
        let sign = traction.sign::<T>();
        self.traction = traction;
        self.shear = sign * s;
        self.shear_viscosity = sign * s * self.vessel.fluid.kinematic_viscosity();
        self
    }

    /// The wall traction in use.
    pub fn wall_traction(&self) -> WallTraction {
        self.traction
    }
    /// The vessel.
    pub fn vessel(&self) -> &Vessel<T, G, W, C> {
        &self.vessel
    }
}

/// Flux, Jacobian and eigenvalues shared by both models, with the momentum
/// coefficient `a` (α or α + α_c).
mod common {
    use super::*;

    #[inline(always)]
    pub fn flux<T: Real, W: WallLaw<T>>(
        wall: &W,
        inv_rho: T,
        a: T,
        u: &State<T>,
        p: &W::Point,
    ) -> State<T> {
        let (area, q) = (u[0], u[1]);
        let vel = q / area;
        State::new(q, a * q * vel + wall.flux_potential(area, p) * inv_rho)
    }

    /// Flux and eigenvalues with one division and the tube law's shared
    /// evaluation; bitwise equal to `flux` and `eigenvalues` separately.
    #[inline(always)]
    pub fn flux_and_eigenvalues<T: Real, W: WallLaw<T>>(
        wall: &W,
        inv_rho: T,
        a: T,
        u: &State<T>,
        p: &W::Point,
    ) -> (State<T>, [T; 2]) {
        let (area, q) = (u[0], u[1]);
        let vel = q / area;
        let (potential, stiffness) = wall.flux_potential_and_area_stiffness(area, p);
        let c2 = stiffness * inv_rho;
        let root = (c2 + a * (a - T::one()) * vel * vel).sqrt();
        (
            State::new(q, a * q * vel + potential * inv_rho),
            [a * vel - root, a * vel + root],
        )
    }

    /// (∂S/∂A, ∂S/∂Q) of the source shared by both models.
    #[inline(always)]
    pub fn source_derivatives<T: Real, W: WallLaw<T>>(
        wall: &W,
        inv_rho: T,
        friction: T,
        area: T,
        q: T,
        p: &W::Point,
    ) -> (T, T) {
        (
            friction * q / (area * area) + wall.geometric_source_derivative(area, p) * inv_rho,
            -friction / area,
        )
    }

    /// The source shared by both models, -K_R Q/A + S_geo/ρ.
    #[inline(always)]
    pub fn source<T: Real, W: WallLaw<T>>(
        wall: &W,
        inv_rho: T,
        friction: T,
        area: T,
        velocity: T,
        p: &W::Point,
    ) -> T {
        -friction * velocity + wall.geometric_source(area, p) * inv_rho
    }

    #[inline(always)]
    pub fn sound_speed_sq<T: Real, W: WallLaw<T>>(
        wall: &W,
        inv_rho: T,
        area: T,
        p: &W::Point,
    ) -> T {
        wall.area_stiffness(area, p) * inv_rho
    }

    #[inline(always)]
    pub fn jacobian<T: Real, W: WallLaw<T>>(
        wall: &W,
        inv_rho: T,
        a: T,
        u: &State<T>,
        p: &W::Point,
    ) -> Matrix2<T> {
        let vel = u[1] / u[0];
        let c2 = sound_speed_sq(wall, inv_rho, u[0], p);
        Matrix2::new(
            T::zero(),
            T::one(),
            c2 - a * vel * vel,
            T::of(2.0) * a * vel,
        )
    }

    #[inline(always)]
    pub fn eigenvalues<T: Real, W: WallLaw<T>>(
        wall: &W,
        inv_rho: T,
        a: T,
        u: &State<T>,
        p: &W::Point,
    ) -> [T; 2] {
        let vel = u[1] / u[0];
        let c2 = sound_speed_sq(wall, inv_rho, u[0], p);
        let root = (c2 + a * (a - T::one()) * vel * vel).sqrt();
        [a * vel - root, a * vel + root]
    }

    /// With λ = U ± c (α = 1 at the point), dQ/dA = λ gives
    /// dU/dA = ± c/A: U changes by ± ∫ c/a da, closed form where the wall
    /// law has it.
    #[inline]
    pub fn integral_curve<T: Real, W: WallLaw<T>>(
        wall: &W,
        inv_rho: T,
        alpha: T,
        family: usize,
        start: &State<T>,
        a: T,
        p: &W::Point,
    ) -> Option<State<T>> {
        if alpha != T::one() {
            return None;
        }
        let i = wall.wave_speed_integral(start[0], a, inv_rho, p)?;
        let sign = if family == 0 { -T::one() } else { T::one() };
        Some(State::new(a, a * (start[1] / start[0] + sign * i)))
    }

    #[inline(always)]
    pub fn admissible<T: Real>(u: &State<T>) -> bool {
        u[0] > T::zero() && u[0].is_finite() && u[1].is_finite()
    }

    /// [`admissible`] over a batch without a branch per point: x * 0 is NaN
    /// exactly when x is infinite or NaN, a non-positive area adds a NaN,
    /// and NaN is sticky, so independent lane sums (which the compiler
    /// vectorises) are all zero exactly when every state is admissible.
    /// Only then is the first offender looked for point by point.
    #[inline(always)]
    pub fn first_inadmissible<T: Real>(u: &[State<T>]) -> Option<usize> {
        const LANES: usize = 8;
        let (zero, nan) = (T::zero(), T::nan());
        let mut acc = [zero; LANES];
        let chunks = u.chunks_exact(LANES);
        let rest = chunks.remainder();
        for chunk in chunks {
            for l in 0..LANES {
                let (a, q) = (chunk[l][0], chunk[l][1]);
                acc[l] += a * zero + q * zero + if a > zero { zero } else { nan };
            }
        }
        let clean = acc.iter().all(|&x| x == zero) && rest.iter().all(admissible);
        if clean {
            None
        } else {
            u.iter().position(|x| !admissible(x))
        }
    }
}

/// The area A < `rest` of the subcritical steady flow with total pressure
/// p1(A) + k q²/(2 A²) = θ (k = ρ α), by Newton's method safeguarded by a
/// bracket: f(A) = p1(A) + k q²/(2A²) - θ is positive at the area at rest
/// and f' > 0 on the subcritical branch. `None` if the flow is too fast
/// for a subcritical state with this total pressure.
fn moving_area<T: Real, W: WallLaw<T>>(
    wall: &W,
    k: T,
    theta: T,
    flow: T,
    rest: T,
    p: &W::Point,
) -> Option<T> {
    let half = T::of(0.5);
    let kq2 = k * flow * flow;
    let (mut lo, mut hi) = (T::zero(), rest);
    let mut area = rest;
    for _ in 0..200 {
        let f = wall.pressure(area, p) + half * kq2 / (area * area) - theta;
        let df = wall.pressure_derivative(area, p) - kq2 / (area * area * area);
        if df <= T::zero() || f < T::zero() {
            // supercritical, or past the root: the root is to the right
            lo = area;
        } else {
            hi = area;
        }
        let newton = area - f / df;
        let next = if df > T::zero() && newton > lo && newton < hi {
            newton
        } else {
            half * (lo + hi)
        };
        if (next - area).abs() <= T::of(4.0) * T::epsilon() * area {
            return (df > T::zero()).then_some(next);
        }
        if hi - lo <= T::of(4.0) * T::epsilon() * hi {
            return None;
        }
        area = next;
    }
    None
}

macro_rules! impl_model_common {
    () => {
        #[inline]
        fn flux(&self, u: &State<T>, p: &Self::Point) -> State<T> {
            let a = self.momentum_coefficient(p);
            common::flux(&self.vessel.wall, self.inv_density, a, u, &p.wall)
        }

        fn flux_jacobian(&self, u: &State<T>, p: &Self::Point) -> Matrix2<T> {
            let a = self.momentum_coefficient(p);
            common::jacobian(&self.vessel.wall, self.inv_density, a, u, &p.wall)
        }

        #[inline]
        fn eigenvalues(&self, u: &State<T>, p: &Self::Point) -> [T; 2] {
            let a = self.momentum_coefficient(p);
            common::eigenvalues(&self.vessel.wall, self.inv_density, a, u, &p.wall)
        }

        /// The inviscid steady flows of the classical model with the
        /// closure's α: Q = q and p1(A, z) + ρ α q²/(2 A²) = θ (the total
        /// pressure) on the subcritical branch (α U² < c²). With q = 0
        /// these are the vessel at rest, p1 = θ, a steady state of both
        /// models with friction and of every extended term (each carries Q
        /// or ∂z Q); with q ≠ 0 they balance the inviscid part of the
        /// classical model ([`BalanceLaw::equilibrium_flux_and_source`]).
        #[inline]
        fn equilibrium(&self, theta: T, flow: T, p: &Self::Point) -> Option<(State<T>, State<T>)> {
            let wall = &self.vessel.wall;
            let rest = wall.area(theta, &p.wall)?;
            let area = if flow == T::zero() {
                rest
            } else {
                moving_area(
                    wall,
                    self.alpha * self.vessel.fluid.density(),
                    theta,
                    flow,
                    rest,
                    &p.wall,
                )?
            };
            let kinetic =
                self.alpha * self.vessel.fluid.density() * flow * flow / (area * area * area);
            let slope = wall.pressure_derivative(area, &p.wall) - kinetic;
            (area > T::zero() && slope > T::zero()).then(|| {
                (
                    State::new(area, flow),
                    State::new(T::one() / slope, T::zero()),
                )
            })
        }

        fn equilibrium_parameter(&self, u: &State<T>, p: &Self::Point) -> Option<T> {
            let velocity = u[1] / u[0];
            let kinetic =
                T::of(0.5) * self.alpha * self.vessel.fluid.density() * velocity * velocity;
            Some(self.vessel.wall.pressure(u[0], &p.wall) + kinetic)
        }

        fn has_moving_equilibria(&self) -> bool {
            true
        }

        /// The inviscid classical model with the closure's α: the flux
        /// [Q, α Q²/A + I/ρ] and the geometric source S_geo/ρ.
        #[inline]
        fn equilibrium_flux_and_source(
            &self,
            u: &State<T>,
            _du: &State<T>,
            p: &Self::Point,
        ) -> (State<T>, State<T>) {
            let wall = &self.vessel.wall;
            (
                common::flux(wall, self.inv_density, self.alpha, u, &p.wall),
                State::new(
                    T::zero(),
                    wall.geometric_source(u[0], &p.wall) * self.inv_density,
                ),
            )
        }

        type Point = VesselPoint<T, W::Point>;

        fn point(&self, z: T) -> Self::Point {
            self.vessel.point(z)
        }

        fn point_from_left(&self, z: T) -> Self::Point {
            self.vessel.point_from_left(z)
        }

        fn breakpoints(&self) -> Vec<T> {
            self.vessel.breakpoints()
        }

        fn length(&self) -> T {
            self.vessel.length()
        }

        fn is_admissible(&self, u: &State<T>, _p: &Self::Point) -> bool {
            common::admissible(u)
        }

        #[inline(always)]
        fn first_inadmissible(&self, u: &[State<T>], _p: &[Self::Point]) -> Option<usize> {
            common::first_inadmissible(u)
        }

        #[inline(always)]
        fn first_inadmissible_in<Q>(
            &self,
            u: &[State<T>],
            _p: &[Q],
            _point: impl Fn(&Q) -> &Self::Point,
        ) -> Option<usize> {
            common::first_inadmissible(u)
        }

        /// The point-by-point loop on the records' points, in place.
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
            let at = |u: &State<T>, du: &State<T>, q: &Q| self.flux_and_source(u, du, point(q));
            pointwise_batch_in(u, du, p, at, flux, source);
        }

        /// The point-by-point loop on the records' points, in place.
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
            let at = |u: &State<T>, du: &State<T>, q: &Q| {
                self.equilibrium_flux_and_source(u, du, point(q))
            };
            pointwise_batch_in(u, du, p, at, flux, source);
        }
    };
}

/// The wall's and the friction's part of the momentum source (the whole
/// source of the classical model), shared by both models.
macro_rules! impl_wall_source {
    ($model:ident) => {
        impl<T: Real, G: Geometry<T>, W: WallLaw<T>, C: Closure<T>> $model<T, G, W, C> {
            #[inline(always)]
            fn wall_source(&self, area: T, vel: T, p: &VesselPoint<T, W::Point>) -> T {
                let (wall, rho_inv) = (&self.vessel.wall, self.inv_density);
                common::source(wall, rho_inv, self.friction, area, vel, &p.wall)
            }

            #[inline(always)]
            fn wall_source_derivatives(
                &self,
                area: T,
                q: T,
                p: &VesselPoint<T, W::Point>,
            ) -> (T, T) {
                let (wall, rho_inv) = (&self.vessel.wall, self.inv_density);
                common::source_derivatives(wall, rho_inv, self.friction, area, q, &p.wall)
            }
        }
    };
}

impl_wall_source!(ClassicalModel);
impl_wall_source!(ExtendedModel);

impl<T: Real, G, W: WallLaw<T>, C> ClassicalModel<T, G, W, C> {
    /// The momentum-flux coefficient α of the flux and the wave speeds.
    #[inline(always)]
    fn momentum_coefficient(&self, _p: &VesselPoint<T, W::Point>) -> T {
        self.alpha
    }
}

impl<T: Real, G, W: WallLaw<T>, C> ExtendedModel<T, G, W, C> {
    /// α + α_c(z): the flux's and the wave speeds' coefficient.
    #[inline(always)]
    fn momentum_coefficient(&self, p: &VesselPoint<T, W::Point>) -> T {
        self.alpha + p.alpha_correction
    }
}

impl<T: Real, G: Geometry<T>, W: WallLaw<T>, C: Closure<T>> BalanceLaw<T>
    for ClassicalModel<T, G, W, C>
{
    impl_model_common!();

    #[inline]
    fn source(&self, u: &State<T>, _du: &State<T>, p: &Self::Point) -> State<T> {
        let (area, q) = (u[0], u[1]);
        let vel = q / area;
        State::new(T::zero(), self.wall_source(area, vel, p))
    }

    fn source_jacobian(
        &self,
        u: &State<T>,
        _du: &State<T>,
        p: &Self::Point,
    ) -> (Matrix2<T>, Matrix2<T>) {
        let (area, q) = (u[0], u[1]);
        let (ds_da, ds_dq) = self.wall_source_derivatives(area, q, p);
        (
            Matrix2::new(T::zero(), T::zero(), ds_da, ds_dq),
            Matrix2::zeros(),
        )
    }
}

impl<T: Real, G: Geometry<T>, W: WallLaw<T>, C: Closure<T>> BalanceLaw<T>
    for ExtendedModel<T, G, W, C>
{
    impl_model_common!();

    #[inline]
    fn source(&self, u: &State<T>, du: &State<T>, p: &Self::Point) -> State<T> {
        let (area, q) = (u[0], u[1]);
        let vel = q / area;
        let viscous_pressure =
            self.shear_viscosity * ((du[1] - vel * du[0]) * p.dln_radius + q * p.d2ln_radius);
        // The classical part first, so that with constant R0 (all extra terms
        // exactly zero) both models produce identical numbers.
        State::new(
            T::zero(),
            self.wall_source(area, vel, p) + p.alpha_correction_derivative * q * vel
                - viscous_pressure,
        )
    }

    fn source_jacobian(
        &self,
        u: &State<T>,
        du: &State<T>,
        p: &Self::Point,
    ) -> (Matrix2<T>, Matrix2<T>) {
        let (area, q) = (u[0], u[1]);
        let vel = q / area;
        let k = self.shear_viscosity;
        let (mut ds_da, mut ds_dq) = self.wall_source_derivatives(area, q, p);
        // (Q^2/A) dα_c/dz
        ds_da -= p.alpha_correction_derivative * vel * vel;
        ds_dq += T::of(2.0) * p.alpha_correction_derivative * vel;
        // -s ν [(Q_z - (Q/A) A_z) ∂z ln R0 + Q ∂z^2 ln R0]
        ds_da -= k * (q * du[0] / (area * area)) * p.dln_radius;
        ds_dq -= k * (-du[0] / area * p.dln_radius + p.d2ln_radius);
        (
            Matrix2::new(T::zero(), T::zero(), ds_da, ds_dq),
            self.source_gradient_matrix(u, p),
        )
    }

    fn source_uses_gradient(&self) -> bool {
        true
    }

    fn source_gradient_matrix(&self, u: &State<T>, p: &Self::Point) -> Matrix2<T> {
        // -s ν ∂z ln R0 (Q_z - U A_z)
        let k = self.shear_viscosity * p.dln_radius;
        Matrix2::new(T::zero(), T::zero(), k * u[1] / u[0], -k)
    }

    #[inline]
    fn flux_and_eigenvalues(&self, u: &State<T>, p: &Self::Point) -> (State<T>, [T; 2]) {
        let a = self.momentum_coefficient(p);
        common::flux_and_eigenvalues(&self.vessel.wall, self.inv_density, a, u, &p.wall)
    }
}

macro_rules! impl_model_physics {
    () => {
        fn integral_curve(
            &self,
            family: usize,
            start: &State<T>,
            a: T,
            p: &Self::Point,
        ) -> Option<State<T>> {
            let (wall, alpha) = (&self.vessel.wall, self.momentum_coefficient(p));
            common::integral_curve(wall, self.inv_density, alpha, family, start, a, &p.wall)
        }
        fn reference_area(&self, p: &Self::Point) -> T {
            self.vessel.wall.reference_area(&p.wall)
        }
        fn reference_radius(&self, p: &Self::Point) -> T {
            p.geometry.radius
        }
        fn reference_radius_derivative(&self, p: &Self::Point) -> T {
            p.geometry.radius_derivative
        }
        fn density(&self) -> T {
            self.vessel.fluid.density()
        }
        fn wall_friction(&self, u: &State<T>, _p: &Self::Point) -> Option<(T, [T; 2])> {
            let (area, q) = (u[0], u[1]);
            let k = self.friction;
            Some((-k * q / area, [k * q / (area * area), -k / area]))
        }
    };
}

impl<T: Real, G: Geometry<T>, W: WallLaw<T>, C: Closure<T>> Model<T>
    for ClassicalModel<T, G, W, C>
{
    fn name(&self) -> &str {
        "classical"
    }
    fn pressure(&self, u: &State<T>, p: &Self::Point) -> T {
        self.vessel.wall.pressure(u[0], &p.wall)
    }
    fn pressure_gradient(&self, u: &State<T>, p: &Self::Point) -> [T; 2] {
        [
            self.vessel.wall.pressure_derivative(u[0], &p.wall),
            T::zero(),
        ]
    }
    impl_model_physics!();
}

impl<T: Real, G: Geometry<T>, W: WallLaw<T>, C: Closure<T>> Model<T> for ExtendedModel<T, G, W, C> {
    fn name(&self) -> &str {
        match self.traction {
            WallTraction::Paper => "extended",
            WallTraction::Consistent => "extended-consistent",
        }
    }
    fn pressure(&self, u: &State<T>, p: &Self::Point) -> T {
        let f = &self.vessel.fluid;
        self.vessel.wall.pressure(u[0], &p.wall)
            + self.shear * f.density() * f.kinematic_viscosity() * u[1] / u[0] * p.dln_radius
    }
    fn pressure_gradient(&self, u: &State<T>, p: &Self::Point) -> [T; 2] {
        let f = &self.vessel.fluid;
        let k = self.shear * f.density() * f.kinematic_viscosity() * p.dln_radius;
        [
            self.vessel.wall.pressure_derivative(u[0], &p.wall) - k * u[1] / (u[0] * u[0]),
            k / u[0],
        ]
    }
    impl_model_physics!();
}
