//! Numerical fluxes F*(u_L, u_R) at element interfaces.
//!
//! Each is a central flux {F} = (F(u_L) + F(u_R))/2 plus a dissipation built
//! from a wave-speed estimate taken from the balance law's eigenvalues.
//! Consistency F*(u, u) = F(u) holds for all of them.

use crate::Real;
use crate::numerics::law::{BalanceLaw, State, difference_step};
use nalgebra::Matrix2;

/// A numerical flux for a two-component balance law `L`.
///
/// The trait is generic over the law (not its methods), so that it is
/// object-safe: `Box<dyn NumericalFlux<T, L>>` chooses a flux at run time.
pub trait NumericalFlux<T: Real, L: BalanceLaw<T>> {
    /// Name used in output.
    fn name(&self) -> &str;

    /// F*(u_L, u_R) at an interface with coefficients `p`, and the largest
    /// wave speed |λ| seen there (used for the CFL condition).
    fn flux(&self, law: &L, left: &State<T>, right: &State<T>, p: &L::Point) -> (State<T>, T);

    /// F* and the largest wave speed at many interfaces at once:
    /// `flux[i]`, `speed[i]` for the traces `left[i]`, `right[i]` at `p[i]`
    /// (all slices of one length). The DG operator calls it once per
    /// right-hand side with every interior interface, so that the per-interface
    /// arithmetic runs in one loop the compiler can vectorise. The default
    /// loops over [`NumericalFlux::flux`].
    #[inline(always)]
    fn flux_batch(
        &self,
        law: &L,
        left: &[State<T>],
        right: &[State<T>],
        p: &[L::Point],
        flux: &mut [State<T>],
        speed: &mut [T],
    ) {
        let n = flux.len();
        let (left, right, p, speed) = (&left[..n], &right[..n], &p[..n], &mut speed[..n]);
        for i in 0..n {
            (flux[i], speed[i]) = self.flux(law, &left[i], &right[i], &p[i]);
        }
    }

    /// (∂F*/∂u_L, ∂F*/∂u_R) for Newton's method. The default uses central
    /// differences; [`LocalLaxFriedrichs`] overrides it analytically.
    fn flux_jacobian(
        &self,
        law: &L,
        left: &State<T>,
        right: &State<T>,
        p: &L::Point,
    ) -> (Matrix2<T>, Matrix2<T>) {
        let mut jl = Matrix2::zeros();
        let mut jr = Matrix2::zeros();
        for c in 0..2 {
            for (side, j) in [(0, &mut jl), (1, &mut jr)] {
                let base = if side == 0 { left } else { right };
                let h = difference_step(base, c);
                let (mut lp, mut rp, mut lm, mut rm) = (*left, *right, *left, *right);
                if side == 0 {
                    lp[c] += h;
                    lm[c] -= h;
                } else {
                    rp[c] += h;
                    rm[c] -= h;
                }
                let d = (self.flux(law, &lp, &rp, p).0 - self.flux(law, &lm, &rm, p).0) / (h + h);
                j[(0, c)] = d[0];
                j[(1, c)] = d[1];
            }
        }
        (jl, jr)
    }
}

macro_rules! delegate_flux {
    ($($pointer:ty),*) => {$(
        impl<T: Real, L: BalanceLaw<T>, F: NumericalFlux<T, L> + ?Sized> NumericalFlux<T, L> for $pointer {
            fn name(&self) -> &str {
                (**self).name()
            }
            #[inline(always)]
            fn flux(&self, law: &L, left: &State<T>, right: &State<T>, p: &L::Point) -> (State<T>, T) {
                (**self).flux(law, left, right, p)
            }
            #[inline(always)]
            fn flux_batch(
                &self,
                law: &L,
                left: &[State<T>],
                right: &[State<T>],
                p: &[L::Point],
                flux: &mut [State<T>],
                speed: &mut [T],
            ) {
                (**self).flux_batch(law, left, right, p, flux, speed)
            }
            fn flux_jacobian(
                &self,
                law: &L,
                left: &State<T>,
                right: &State<T>,
                p: &L::Point,
            ) -> (Matrix2<T>, Matrix2<T>) {
                (**self).flux_jacobian(law, left, right, p)
            }
        }
    )*};
}

// `&F` and `Box<F>`, so that `Box<dyn NumericalFlux<T, L>>` chooses a flux
// at run time (one virtual call per batch of interfaces).
delegate_flux!(&F, Box<F>);

/// Local Lax–Friedrichs (Rusanov) flux, the paper's choice:
///
/// F* = {F} - (s/2) (u_R - u_L),  s = max(|λ±(u_L)|, |λ±(u_R)|).
///
/// ```
/// use bloodflow1d::prelude::*;
/// # let vessel = Vessel::new(Uniform::new(1.0, 0.3).unwrap(),
/// #     SqrtAreaWall::new(1.0e5, 0.0).unwrap(), PowerLawProfile::poiseuille(),
/// #     Fluid::new(1.0, 0.0).unwrap()).unwrap();
/// let model = ClassicalModel::new(vessel);
/// let p = model.point(0.5);
/// let u = State::new(0.3, 1.0);
/// let (f, _) = LocalLaxFriedrichs.flux(&model, &u, &u, &p);
/// assert_eq!(f, model.flux(&u, &p));
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LocalLaxFriedrichs;

impl<T: Real, L: BalanceLaw<T>> NumericalFlux<T, L> for LocalLaxFriedrichs {
    fn name(&self) -> &str {
        "local-lax-friedrichs"
    }

    #[inline(always)]
    fn flux(&self, law: &L, left: &State<T>, right: &State<T>, p: &L::Point) -> (State<T>, T) {
        let (fl, [a, b]) = law.flux_and_eigenvalues(left, p);
        let (fr, [c, d]) = law.flux_and_eigenvalues(right, p);
        let s = a.abs().max(b.abs()).max(c.abs()).max(d.abs());
        let half = T::of(0.5);
        ((fl + fr) * half - (right - left) * (half * s), s)
    }

    /// ½ (J(u_L) + s I) - ½ (u_R - u_L) ∇_L s and ½ (J(u_R) - s I) -
    /// ½ (u_R - u_L) ∇_R s, where ∇ s is the gradient of the eigenvalue that
    /// attains the maximum (by central differences of the eigenvalues).
    fn flux_jacobian(
        &self,
        law: &L,
        left: &State<T>,
        right: &State<T>,
        p: &L::Point,
    ) -> (Matrix2<T>, Matrix2<T>) {
        let el = law.eigenvalues(left, p);
        let er = law.eigenvalues(right, p);
        let candidates = [(0, 0, el[0]), (0, 1, el[1]), (1, 0, er[0]), (1, 1, er[1])];
        let (side, which, lam) =
            candidates.into_iter().fold(
                candidates[0],
                |m, c| if c.2.abs() > m.2.abs() { c } else { m },
            );
        let s = lam.abs();
        let half = T::of(0.5);
        let id = Matrix2::identity() * s;
        let mut jl = (law.flux_jacobian(left, p) + id) * half;
        let mut jr = (law.flux_jacobian(right, p) - id) * half;
        let base = if side == 0 { left } else { right };
        let jump = right - left;
        for c in 0..2 {
            let h = difference_step(base, c);
            let (mut up, mut dn) = (*base, *base);
            up[c] += h;
            dn[c] -= h;
            let ds = (law.eigenvalues(&up, p)[which].abs() - law.eigenvalues(&dn, p)[which].abs())
                / (h + h);
            let target = if side == 0 { &mut jl } else { &mut jr };
            target[(0, c)] -= half * jump[0] * ds;
            target[(1, c)] -= half * jump[1] * ds;
        }
        (jl, jr)
    }
}

/// Harten–Lax–van Leer flux with Davis wave-speed estimates
/// s_L = min(λ-(u_L), λ-(u_R)), s_R = max(λ+(u_L), λ+(u_R)):
///
/// F* = F(u_L) if s_L >= 0; F(u_R) if s_R <= 0; otherwise
/// (s_R F_L - s_L F_R + s_L s_R (u_R - u_L)) / (s_R - s_L).
///
/// Less dissipative than [`LocalLaxFriedrichs`] for subsonic blood flow.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Hll;

impl<T: Real, L: BalanceLaw<T>> NumericalFlux<T, L> for Hll {
    fn name(&self) -> &str {
        "hll"
    }

    #[inline(always)]
    fn flux(&self, law: &L, left: &State<T>, right: &State<T>, p: &L::Point) -> (State<T>, T) {
        let [a, b] = law.eigenvalues(left, p);
        let [c, d] = law.eigenvalues(right, p);
        let sl = a.min(c);
        let sr = b.max(d);
        let s = sl.abs().max(sr.abs());
        if sl >= T::zero() {
            (law.flux(left, p), s)
        } else if sr <= T::zero() {
            (law.flux(right, p), s)
        } else {
            let fl = law.flux(left, p);
            let fr = law.flux(right, p);
            (
                (fl * sr - fr * sl + (right - left) * (sl * sr)) / (sr - sl),
                s,
            )
        }
    }
}
