//! The radial-momentum reconstruction (the paper's method, section 3,
//! "Revisiting the radial momentum equation"), in a dimensionally
//! consistent form.
//!
//! Of the steady axisymmetric radial momentum equation the paper keeps the
//! radial convection u_r ∂r u_r, the axial convection u_z ∂z u_r with its
//! scaling ∂z u_r ≈ u_r ∂z ln R0 (u_r = U_r(z) ũ_r, U_r ∝ R0), the radial
//! viscous terms, and the radial pressure gradient. The pressure the axial
//! balance carries (p = p1 + p2) and the elastic pressure the wall carries
//! (p1) differ by the viscous pressure correction p2 = s ρ ν U ∂z ln R0
//! (s the closure's wall-shear factor, γ + 2 for the power law); the paper
//! spreads that difference evenly over the radius, ∂p/∂r = -p2/R. In
//! physical variables:
//!
//!   ν (u_r'' + u_r'/r - u_r/r^2) - u_r u_r' - u_z(r) (∂z ln R0) u_r
//!       + σ s ν U (∂z ln R0)/R = 0,
//!   u_r(0) = 0,  u_r(R) = ∂R/∂t,
//!
//! with u_z = U φ(r/R) from the closure and σ = 1 for the paper's wall
//! traction, -1 for [`WallTraction::Consistent`] (where p = p1 - p2). In
//! x = r/R and v = u_r/V with a velocity scale V this reads
//!
//!   v'' + v'/x - v/x^2 - Re_r v v' - β(x) v + F = 0,
//!   Re_r = V R/ν,  β(x) = R^2 u_z(x) ∂z ln R0/ν,  F = σ s U R ∂z ln R0/V,
//!
//! solved by second-order central differences on a uniform grid in x and
//! Newton's method (a tridiagonal solve with partial pivoting), starting
//! from the kinematic reconstruction. The result does not depend on V.
//!
//! On a converging section (∂z ln R0 < 0) β is negative and the
//! linearised operator v'' + v'/x - v/x^2 - β v is of Helmholtz type: it is
//! singular where -β passes an eigenvalue, j_{1,k}^2 for constant β (the
//! zeros of the Bessel function J1: 3.83^2, 7.02^2, ...). Near such a
//! resonance the forced problem has no determined solution; the solver
//! then returns [`Error::RadialResonance`] instead of a field.
//!
//! Computations are carried out in f64. See docs/theory.md, section 12.

use super::kinematic::{FlowDivergence, velocity as kinematic_velocity};
use super::linalg::{SymmetricTridiagonal, solve_tridiagonal, uniform_interpolate};
use super::{Profile, Reconstruction, Section};
use crate::Real;
use crate::error::{Error, ParameterError, check, check_at_least};
use crate::physics::closure::Closure;
use crate::physics::model::WallTraction;

/// First zero of the Bessel function J1: j_{1,1}^2 is the first eigenvalue
/// of -(v'' + v'/x - v/x^2) with v(0) = v(1) = 0, the scale of the
/// resonance margin.
const J1_FIRST_ZERO: f64 = 3.831_705_970_207_512;

/// The consistent radial-momentum reconstruction; see the
/// [module docs](self).
///
/// ```
/// use bloodflow1d::physics::closure::PowerLawProfile;
/// use bloodflow1d::radial::{MomentumReconstruction, Section};
/// let m = MomentumReconstruction::new(PowerLawProfile::from_gamma(9.0).unwrap(), 0.04, 6.0)
///     .unwrap();
/// // a steady diverging section of the paper's 50 % case (CGS)
/// let r: f64 = 0.1277;
/// let a = std::f64::consts::PI * r * r;
/// let s = Section { z: 2.82, area: a, flow: 2.29, area_z: 0.0, flow_z: 0.0, area_t: 0.0,
///     reference_radius: 0.1276, reference_radius_z: 0.25 };
/// let p = m.solve(&s).unwrap();
/// assert!(p.iterations <= 10 && p.resonances_passed == 0);
/// assert_eq!(p.radial[0], 0.0);
/// assert_eq!(*p.radial.last().unwrap(), 0.0); // the wall is at rest
/// // the radial pressure gradient drives an outward flow
/// let peak = p.radial.iter().cloned().fold(0.0, f64::max);
/// assert!(peak > 1.0 && peak < 5.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MomentumReconstruction<C> {
    closure: C,
    kinematic_viscosity: f64,
    length_scale: f64,
    intervals: usize,
    tolerance: f64,
    max_iterations: usize,
    traction: WallTraction,
    resonance_margin: f64,
}

/// A radial-velocity profile from [`MomentumReconstruction::solve`].
#[derive(Debug, Clone, PartialEq)]
pub struct MomentumProfile<T> {
    /// Radii r_j = (j/n) R, j = 0..n.
    pub r: Vec<T>,
    /// u_r(r_j).
    pub radial: Vec<T>,
    /// Newton iterations taken.
    pub iterations: usize,
    /// Final scaled residual (see [`MomentumReconstruction::solve`]).
    pub residual: f64,
    /// Residual before each iteration and after the last.
    pub history: Vec<f64>,
    /// How many resonances of the linearised operator the section has
    /// passed (0 on diverging and gently converging sections).
    pub resonances_passed: usize,
    /// Distance of the linearised operator from its nearest resonance:
    /// its eigenvalue nearest to zero divided by j_{1,1}^2 (1 or more far
    /// from any resonance; the solution is amplified by about its inverse).
    pub resonance_margin: f64,
}

impl<C> MomentumReconstruction<C> {
    /// The reconstruction for a fluid of kinematic viscosity ν > 0, with the
    /// length scale L of the velocity scale V = R U/L (the vessel length;
    /// it only scales the unknown). Defaults: 200 grid intervals in r,
    /// tolerance 1e-12, 30 iterations, the paper's wall traction, resonance
    /// margin 0.02.
    pub fn new(
        closure: C,
        kinematic_viscosity: f64,
        length_scale: f64,
    ) -> Result<Self, ParameterError> {
        let nu = check(
            "kinematic_viscosity",
            kinematic_viscosity,
            "a positive viscosity (the radial momentum equation is viscous)",
            |n| n > 0.0,
        )?;
        let l = check("length_scale", length_scale, "a positive length", |l| {
            l > 0.0
        })?;
        Ok(Self {
            closure,
            kinematic_viscosity: nu,
            length_scale: l,
            intervals: 200,
            tolerance: 1e-12,
            max_iterations: 30,
            traction: WallTraction::Paper,
            resonance_margin: 0.02,
        })
    }

    /// Number of grid intervals in r (at least 4).
    pub fn with_intervals(mut self, n: usize) -> Result<Self, ParameterError> {
        self.intervals = check_at_least("intervals", n, 4, "at least 4 grid intervals")?;
        Ok(self)
    }

    /// Newton tolerance on the scaled residual, and the iteration limit.
    pub fn with_newton(
        mut self,
        tolerance: f64,
        max_iterations: usize,
    ) -> Result<Self, ParameterError> {
        self.tolerance = check("tolerance", tolerance, "a positive tolerance", |t| t > 0.0)?;
        self.max_iterations =
            check_at_least("max_iterations", max_iterations, 1, "at least 1 iteration")?;
        Ok(self)
    }

    /// The wall traction of the 1D model the sections come from: it sets
    /// the sign of the radial pressure gradient (default
    /// [`WallTraction::Paper`]).
    pub fn with_wall_traction(mut self, traction: WallTraction) -> Self {
        self.traction = traction;
        self
    }

    /// The smallest resonance margin ([`MomentumProfile::resonance_margin`])
    /// at which a solution is returned; closer to a resonance
    /// [`Error::RadialResonance`] is (default 0.02).
    pub fn with_resonance_margin(mut self, margin: f64) -> Result<Self, ParameterError> {
        self.resonance_margin = check("margin", margin, "a margin >= 0", |m| m >= 0.0)?;
        Ok(self)
    }

    /// Solves for u_r(r) on the grid r_j = (j/n) R. The residual is the max
    /// norm of the discrete equations (multiplied by the grid spacing
    /// squared, i.e. in units of v = u_r/V) divided by max(1, max |v|).
    pub fn solve<T: Real>(&self, s: &Section<T>) -> Result<MomentumProfile<T>, Error>
    where
        C: Closure<T>,
    {
        let n = self.intervals;
        let radius = s.radius().as_f64();
        let u = s.velocity().as_f64();
        let wall = s.wall_velocity().as_f64();
        let dln = (s.reference_radius_z / s.reference_radius).as_f64();
        let nu = self.kinematic_viscosity;
        let shear = self.closure.wall_shear_factor().as_f64();
        let sigma = self.traction.sign::<f64>();
        let r: Vec<T> = super::field::wall_following_radii(s.radius(), n + 1);
        let h = 1.0 / n as f64;
        let x = |j: usize| j as f64 * h;
        let beta: Vec<f64> = (0..=n)
            .map(|j| {
                let uz = u * self.closure.profile(T::of(x(j))).as_f64();
                radius * radius * uz * dln / nu
            })
            .collect();
        let Resonance {
            passed,
            nearest,
            margin,
        } = resonance(&beta, h);
        if margin < self.resonance_margin {
            return Err(Error::RadialResonance {
                z: s.z.as_f64(),
                mode: nearest,
                beta_axis: beta[0],
                margin,
            });
        }
        let forcing_scale = shear * u.abs() * radius * dln.abs() / 8.0;
        let scale = (radius * u.abs() / self.length_scale)
            .max(wall.abs())
            .max(forcing_scale);
        if scale == 0.0 || !scale.is_finite() {
            return Ok(MomentumProfile {
                radial: vec![T::zero(); n + 1],
                r,
                iterations: 0,
                residual: 0.0,
                history: vec![0.0],
                resonances_passed: passed,
                resonance_margin: margin,
            });
        }
        let re = scale * radius / nu;
        let forcing = sigma * shear * u * radius * dln / scale;
        // start from the kinematic profile (the same wall velocity)
        let mut v: Vec<f64> = r
            .iter()
            .map(|&rj| {
                kinematic_velocity(&self.closure, FlowDivergence::MassEquation, s, rj)
                    .1
                    .as_f64()
                    / scale
            })
            .collect();
        v[0] = 0.0;
        v[n] = wall / scale;
        let residual_of = |v: &[f64], f: &mut Vec<f64>| {
            f.clear();
            for j in 1..n {
                let (a, b, c) = (v[j - 1], v[j], v[j + 1]);
                let (lo, di, up) = linear_stencil(&beta, h, j);
                f.push(lo * a + di * b + up * c - re * h * b * (c - a) / 2.0 + h * h * forcing);
            }
            // v is in units of the radial velocity scale V: on a section
            // that drives almost no radial flow, v is tiny and the residual
            // is measured against V itself
            let vmax = v.iter().fold(1.0f64, |m, x| m.max(x.abs()));
            let fmax = f.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            fmax / vmax
        };
        let m = n - 1;
        let (mut f, mut base) = (Vec::with_capacity(m), vec![0.0; n + 1]);
        let (mut lower, mut diag, mut upper, mut delta) =
            (vec![0.0; m], vec![0.0; m], vec![0.0; m], vec![0.0; m]);
        let mut res = residual_of(&v, &mut f);
        let mut history = vec![res];
        let mut iterations = 0;
        while res > self.tolerance {
            if iterations == self.max_iterations || !res.is_finite() {
                return Err(Error::RadialNotConverged {
                    z: s.z.as_f64(),
                    iterations,
                    residual: res,
                });
            }
            for j in 1..n {
                let (a, b, c) = (v[j - 1], v[j], v[j + 1]);
                let (lo, di, up) = linear_stencil(&beta, h, j);
                let row = j - 1;
                lower[row] = lo + re * h * b / 2.0;
                diag[row] = di - re * h * (c - a) / 2.0;
                upper[row] = up - re * h * b / 2.0;
                delta[row] = -f[row];
            }
            // lower[0] and upper[m - 1] are outside the matrix
            if solve_tridiagonal(&mut lower[1..], &mut diag, &mut upper[..m - 1], &mut delta)
                .is_none()
            {
                return Err(Error::RadialNotConverged {
                    z: s.z.as_f64(),
                    iterations,
                    residual: res,
                });
            }
            // Damped Newton: halve the step until the residual decreases.
            base.copy_from_slice(&v);
            let mut step = 1.0;
            loop {
                for j in 1..n {
                    v[j] = base[j] + step * delta[j - 1];
                }
                let trial = residual_of(&v, &mut f);
                if trial < res || step < 1e-4 {
                    res = trial;
                    break;
                }
                step *= 0.5;
            }
            iterations += 1;
            history.push(res);
            // a full step below rounding of v: converged whatever the
            // residual's own rounding noise
            let vmax = v.iter().fold(1.0f64, |m, x| m.max(x.abs()));
            let dmax = delta.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            if step == 1.0 && dmax <= 1e-13 * vmax {
                break;
            }
        }
        Ok(MomentumProfile {
            radial: v.iter().map(|x| T::of(x * scale)).collect(),
            r,
            iterations,
            residual: res,
            history,
            resonances_passed: passed,
            resonance_margin: margin,
        })
    }
}

/// Row j of the linear part of the discrete equations (multiplied by h^2),
/// v'' + v'/x - v/x^2 - β v by central differences on x_j = j h: the
/// coefficients of (v_{j-1}, v_j, v_{j+1}).
fn linear_stencil(beta: &[f64], h: f64, j: usize) -> (f64, f64, f64) {
    let x = j as f64 * h;
    (
        1.0 - h / (2.0 * x),
        -2.0 - h * h / (x * x) - h * h * beta[j],
        1.0 + h / (2.0 * x),
    )
}

/// The linearised operator of the discrete problem about v = 0, rows
/// j = 1..n-1 scaled to operator units (divided by h^2), made symmetric by
/// the diagonal similarity that the positive products of its
/// off-diagonals allow.
fn linearised_operator(beta: &[f64], h: f64) -> SymmetricTridiagonal {
    let n = beta.len() - 1;
    let h2 = h * h;
    let d = (1..n).map(|j| linear_stencil(beta, h, j).1 / h2).collect();
    let e = (1..n - 1)
        .map(|j| {
            let upper = linear_stencil(beta, h, j).2;
            let lower = linear_stencil(beta, h, j + 1).0;
            (upper * lower).sqrt() / h2
        })
        .collect();
    SymmetricTridiagonal { d, e }
}

/// Where the linearised operator stands among its resonances.
struct Resonance {
    /// How many eigenvalues are positive (each crossed zero as -β grew).
    passed: usize,
    /// The number (1, 2, ...) of the resonance nearest to the operator.
    nearest: usize,
    /// The eigenvalue nearest to zero, in units of j_{1,1}^2.
    margin: f64,
}

fn resonance(beta: &[f64], h: f64) -> Resonance {
    let op = linearised_operator(beta, h);
    let below = op.count_below(0.0);
    let passed = op.d.len() - below;
    // the largest negative and the smallest positive eigenvalue
    let under = (below > 0).then(|| op.eigenvalue(below - 1).abs());
    let over = (passed > 0).then(|| op.eigenvalue(below).abs());
    let (nearest, distance) = match (under, over) {
        (Some(u), Some(o)) if o < u => (passed, o),
        (Some(u), _) => (passed + 1, u),
        (None, Some(o)) => (passed, o),
        (None, None) => (1, f64::INFINITY),
    };
    Resonance {
        passed,
        nearest,
        margin: distance / (J1_FIRST_ZERO * J1_FIRST_ZERO),
    }
}

impl<T: Real, C: Closure<T>> Reconstruction<T> for MomentumReconstruction<C> {
    fn name(&self) -> &'static str {
        "momentum"
    }

    /// Solves on the grid of [`MomentumReconstruction::solve`] and
    /// interpolates to `r` (four-point Lagrange); u_z is the closure's.
    fn profile(&self, s: &Section<T>, r: &[T]) -> Result<Profile<T>, Error> {
        s.check_radii(r)?;
        let p = self.solve(s)?;
        let values: Vec<f64> = p.radial.iter().map(|x| x.as_f64()).collect();
        let radius = s.radius();
        Ok(Profile::with_closure_axial(&self.closure, s, r, |x| {
            T::of(uniform_interpolate(
                &values,
                (x / radius).min(T::one()).as_f64(),
            ))
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// With constant β = -k^2 the resonances sit where k is a zero of J1.
    #[test]
    fn resonances_of_constant_beta_are_the_bessel_zeros() {
        let n = 400;
        let h = 1.0 / n as f64;
        for (k, zero) in [
            (1usize, 3.831_705_970_207_512f64),
            (2, 7.015_586_669_815_619),
        ] {
            let below = vec![-(zero * 0.99).powi(2); n + 1];
            let above = vec![-(zero * 1.01).powi(2); n + 1];
            let (b, a) = (resonance(&below, h), resonance(&above, h));
            assert_eq!((b.passed, b.nearest), (k - 1, k));
            assert_eq!((a.passed, a.nearest), (k, k));
            // the discrete operator is second order: within h^2 of the zero
            let at = resonance(&vec![-zero * zero; n + 1], h);
            assert!(at.margin < 1e-3, "{}", at.margin);
        }
        let r = resonance(&vec![0.0; n + 1], h);
        assert_eq!((r.passed, r.nearest), (0, 1));
        assert!((r.margin - 1.0).abs() < 1e-4, "{}", r.margin);
    }
}
