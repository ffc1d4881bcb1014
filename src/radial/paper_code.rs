//! The radial ODE that the paper's published MATLAB code solves
//! (`RadialVelocity_corrected.m` in the paper's repository), reproduced so
//! that its figure can be regenerated and compared with the consistent
//! [`MomentumReconstruction`](super::MomentumReconstruction).
//!
//! For x in [x0, R] (x0 = 1e-4, R the lumen radius) and y = u_r/U_r the code
//! integrates
//!
//!   y'' = (y Re/U_r - R0/x) y' + (2 y Re u_z (1 - x^2/R^2)/(R0 U_r)
//!         - 4 u_z/R) R0' - R0 y/x^2,
//!   y(x0) = 0,  y(R) = 0,
//!
//! with its own choices, all kept here as parameters with the code's values
//! as defaults:
//!
//! * Re = 0.1, a fixed number, not the flow's Reynolds number;
//! * u_z = (3/2) U and U_r = (3/2) U R0/L with U = Q/A and L the vessel
//!   length: a peak-to-mean factor of 3/2 (the planar-channel value; a
//!   tube's Poiseuille profile has 2);
//! * the wall at rest, y(R) = 0, whatever ∂R/∂t is;
//! * the domain starts at x0 = 1e-4 (cm), where y = 0; this type returns
//!   u_r = 0 for r < x0.
//!
//! The equation is not dimensionally consistent (R0 multiplies y' and y/x^2
//! where the Laplacian has 1; the other terms mix units), so its result
//! depends on the unit of length: it reproduces the paper's figure only
//! for sections in CGS units (cm, s).
//!
//! The code solves with MATLAB's bvp4c (101 points, RelTol 1e-6); here the
//! equation is solved in s = ln x by Chebyshev collocation (spectrally
//! accurate: the solution behaves like x and x^(-R0) near x0, both smooth
//! in s) and Newton's method with a dense LU, starting from y = 0 as the
//! code does.

use faer::Mat;
use faer::linalg::solvers::Solve;

use super::linalg::{chebyshev_differentiation, chebyshev_interpolate, chebyshev_points};
use super::{Profile, Reconstruction, Section};
use crate::Real;
use crate::error::{Error, ParameterError, check, check_at_least};
use crate::physics::closure::Closure;

/// The paper code's radial ODE; see the [module docs](self).
///
/// ```
/// use bloodflow1d::physics::closure::PowerLawProfile;
/// use bloodflow1d::radial::{PaperCodeReconstruction, Reconstruction, Section};
/// let code = PaperCodeReconstruction::new(PowerLawProfile::from_gamma(9.0).unwrap(), 6.0)
///     .unwrap();
/// // the 50 % case at z = 2.16 cm (converging), CGS
/// let r: f64 = 0.1356;
/// let a = std::f64::consts::PI * r * r;
/// let s = Section { z: 2.16, area: a, flow: 2.29, area_z: 0.0, flow_z: 0.0, area_t: 0.0,
///     reference_radius: 0.1351, reference_radius_z: -0.4745 };
/// let radii: Vec<f64> = (0..=20).map(|j| r * j as f64 / 20.0).collect();
/// let p = code.profile(&s, &radii).unwrap();
/// assert_eq!(p.radial[0], 0.0);
/// assert!(p.radial[20].abs() < 1e-12);
/// // inward flow, a few cm/s
/// let low = p.radial.iter().cloned().fold(0.0, f64::min);
/// assert!(low < -1.0 && low > -10.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperCodeReconstruction<C> {
    closure: C,
    length: f64,
    reynolds: f64,
    peak_factor: f64,
    start: f64,
    points: usize,
    max_iterations: usize,
}

impl<C> PaperCodeReconstruction<C> {
    /// The code's equation with vessel length L > 0 (in U_r) and the code's
    /// settings: Re = 0.1, peak-to-mean factor 3/2, x0 = 1e-4. The closure
    /// only gives the axial profile u_z(r) of the output.
    pub fn new(closure: C, length: f64) -> Result<Self, ParameterError> {
        Ok(Self {
            closure,
            length: check("length", length, "a positive length", |l| l > 0.0)?,
            reynolds: 0.1,
            peak_factor: 1.5,
            start: 1e-4,
            points: 64,
            max_iterations: 30,
        })
    }

    /// The code's fixed Reynolds number (default 0.1).
    pub fn with_reynolds(mut self, reynolds: f64) -> Result<Self, ParameterError> {
        self.reynolds = check("reynolds", reynolds, "a positive number", |r| r > 0.0)?;
        Ok(self)
    }

    /// The peak-to-mean factor of u_z and U_r (default 3/2).
    pub fn with_peak_factor(mut self, factor: f64) -> Result<Self, ParameterError> {
        self.peak_factor = check("peak_factor", factor, "a positive factor", |f| f > 0.0)?;
        Ok(self)
    }

    /// Where the domain starts, x0 > 0 (default 1e-4, in the length unit of
    /// the sections).
    pub fn with_start(mut self, x0: f64) -> Result<Self, ParameterError> {
        self.start = check("start", x0, "a positive radius", |x| x > 0.0)?;
        Ok(self)
    }

    /// The degree of the Chebyshev collocation (at least 8, default 64).
    pub fn with_points(mut self, n: usize) -> Result<Self, ParameterError> {
        self.points = check_at_least("points", n, 8, "a collocation degree of at least 8")?;
        Ok(self)
    }

    /// y = u_r/U_r at the collocation points in s = ln x (from x = R down to
    /// x = x0), with U_r and the points. Fails if R <= x0.
    fn solve<T: Real>(&self, s: &Section<T>) -> Result<(Vec<f64>, Vec<f64>, f64), Error> {
        let radius = s.radius().as_f64();
        if radius <= self.start {
            return Err(ParameterError::new(
                "radius",
                radius,
                "a lumen radius above the start x0 of the code's domain",
            )
            .into());
        }
        let u = s.velocity().as_f64();
        let r0 = s.reference_radius.as_f64();
        let dr0 = s.reference_radius_z.as_f64();
        let uz = self.peak_factor * u;
        let ur = self.peak_factor * u * r0 / self.length;
        let n = self.points;
        let t = chebyshev_points(n);
        if ur == 0.0 {
            return Ok((t, vec![0.0; n + 1], ur));
        }
        let (s0, s1) = (self.start.ln(), radius.ln());
        let x: Vec<f64> = t
            .iter()
            .map(|&tk| (s0 + 0.5 * (tk + 1.0) * (s1 - s0)).exp())
            .collect();
        let m = n + 1;
        let scale = 2.0 / (s1 - s0);
        let d1: Vec<f64> = chebyshev_differentiation(&t)
            .iter()
            .map(|v| v * scale)
            .collect();
        let mut d2 = vec![0.0; m * m];
        for i in 0..m {
            for k in 0..m {
                d2[i * m + k] = (0..m).map(|j| d1[i * m + j] * d1[j * m + k]).sum();
            }
        }
        let c1 = self.reynolds / ur;
        let c2 = 2.0 * self.reynolds * uz / (r0 * ur);
        let c3 = 4.0 * uz / radius;
        let apply = |d: &[f64], y: &[f64], i: usize| (0..m).map(|j| d[i * m + j] * y[j]).sum();
        // x^2 times the code's equation, in s = ln x
        let residual = |y: &[f64], g: &mut [f64]| {
            for i in 0..m {
                let (ys, yss): (f64, f64) = (apply(&d1, y, i), apply(&d2, y, i));
                let shape = 1.0 - x[i] * x[i] / (radius * radius);
                g[i] = yss
                    - ys
                    - (x[i] * c1 * y[i] - r0) * ys
                    - x[i] * x[i] * dr0 * (c2 * shape * y[i] - c3)
                    + r0 * y[i];
            }
            // y(x0) = 0 (t = -1, the last point) and y(R) = 0 (t = 1, the first)
            g[0] = y[0];
            g[m - 1] = y[m - 1];
        };
        let mut y = vec![0.0; m];
        let mut g = vec![0.0; m];
        let mut change = f64::INFINITY;
        for _ in 0..self.max_iterations {
            residual(&y, &mut g);
            let ys: Vec<f64> = (0..m).map(|i| apply(&d1, &y, i)).collect();
            let jac = Mat::<f64>::from_fn(m, m, |i, k| {
                if i == 0 || i == m - 1 {
                    return if i == k { 1.0 } else { 0.0 };
                }
                let shape = 1.0 - x[i] * x[i] / (radius * radius);
                let mut v = d2[i * m + k] - d1[i * m + k] - (x[i] * c1 * y[i] - r0) * d1[i * m + k];
                if i == k {
                    v += -x[i] * c1 * ys[i] - x[i] * x[i] * dr0 * c2 * shape + r0;
                }
                v
            });
            let rhs = Mat::<f64>::from_fn(m, 1, |i, _| -g[i]);
            let delta = jac.partial_piv_lu().solve(&rhs);
            let (mut dmax, mut ymax) = (0.0f64, 0.0f64);
            for i in 0..m {
                y[i] += delta[(i, 0)];
                dmax = dmax.max(delta[(i, 0)].abs());
                ymax = ymax.max(y[i].abs());
            }
            // y = u_r/U_r is of order one where the section drives a radial
            // flow; on a straight section it is zero up to rounding
            change = dmax / ymax.max(1.0);
            if !change.is_finite() {
                break;
            }
            if change <= 1e-13 {
                return Ok((t, y, ur));
            }
        }
        Err(Error::RadialNotConverged {
            z: s.z.as_f64(),
            iterations: self.max_iterations,
            residual: change,
        })
    }
}

impl<T: Real, C: Closure<T>> Reconstruction<T> for PaperCodeReconstruction<C> {
    fn name(&self) -> &'static str {
        "paper-code"
    }

    fn profile(&self, s: &Section<T>, r: &[T]) -> Result<Profile<T>, Error> {
        s.check_radii(r)?;
        let (t, y, ur) = self.solve(s)?;
        let radius = s.radius().as_f64();
        let (s0, s1) = (self.start.ln(), radius.ln());
        Ok(Profile::with_closure_axial(&self.closure, s, r, |x| {
            let x = x.as_f64().min(radius);
            if x <= self.start {
                return T::zero();
            }
            let tau = 2.0 * (x.ln() - s0) / (s1 - s0) - 1.0;
            T::of(ur * chebyshev_interpolate(&t, &y, tau.clamp(-1.0, 1.0)))
        }))
    }
}
