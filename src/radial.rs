//! Radial reconstruction: 2D (r, z) velocity data from a 1D solution.
//!
//! The 1D models carry only cross-sectional means. With the closure's
//! profile φ (u_z = U φ(r/R)) and the continuity equation of the
//! axisymmetric flow,
//!
//!   (1/r) ∂r(r u_r) + ∂z u_z = 0,   u_r(0) = 0,
//!
//! the radial velocity follows in closed form ([`KinematicReconstruction`]):
//! with ξ = r/R and M(ξ) = ∫_0^ξ s φ(s) ds (the closure's profile moment),
//!
//!   u_r = -(R ∂zU) M(ξ)/ξ + U ∂zR (ξ^2 φ(ξ) - 2 M(ξ))/ξ.
//!
//! At the wall (M(1) = 1/2, φ(1) = 0) this is u_r(R) = -(R ∂zU/2 + U ∂zR)
//! = -(∂zQ)/(2πR), which equals ∂R/∂t = (∂A/∂t)/(2πR) wherever the 1D mass
//! equation ∂A/∂t + ∂Q/∂z = 0 holds. With [`FlowDivergence::MassEquation`]
//! (the default) ∂Q/∂z is taken as -∂A/∂t of the discrete solution, so the
//! reconstructed field moves the wall exactly as the 1D solution does.
//!
//! Nothing here depends on units: lengths, velocities and pressures come out
//! in the units of the 1D solution.

use std::io::Write;

use crate::Real;
use crate::closure::Closure;
use crate::error::{Error, ParameterError};

/// The 1D solution at one cross-section.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Section<T> {
    /// Axial position.
    pub z: T,
    /// Area A.
    pub area: T,
    /// Flow rate Q.
    pub flow: T,
    /// ∂A/∂z.
    pub area_z: T,
    /// ∂Q/∂z.
    pub flow_z: T,
    /// ∂A/∂t.
    pub area_t: T,
    /// Reference radius R0(z) of the vessel.
    pub reference_radius: T,
    /// dR0/dz.
    pub reference_radius_z: T,
}

impl<T: Real> Section<T> {
    /// Lumen radius R = sqrt(A/π).
    pub fn radius(&self) -> T {
        (self.area / T::PI()).sqrt()
    }
    /// Mean velocity U = Q/A.
    pub fn velocity(&self) -> T {
        self.flow / self.area
    }
    /// Wall velocity ∂R/∂t = (∂A/∂t)/(2πR).
    pub fn wall_velocity(&self) -> T {
        self.area_t / (T::of(2.0) * T::PI() * self.radius())
    }
}

/// Which ∂Q/∂z the reconstruction uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FlowDivergence {
    /// ∂Q/∂z = -∂A/∂t (the 1D mass equation): u_r(R) = ∂R/∂t exactly.
    #[default]
    MassEquation,
    /// ∂Q/∂z of the 1D solution itself.
    Solution,
}

/// The kinematic (continuity-based) reconstruction; see the
/// [module docs](self).
///
/// ```
/// use bloodflow1d::closure::PowerLawProfile;
/// use bloodflow1d::radial::{KinematicReconstruction, Section};
/// let recon = KinematicReconstruction::new(PowerLawProfile::from_gamma(2.0_f64).unwrap());
/// // a section that is filling: ∂A/∂t > 0, steady mean velocity
/// let s = Section { z: 0.0, area: 0.1, flow: 2.0, area_z: 0.0, flow_z: -0.3, area_t: 0.3,
///     reference_radius: 0.18, reference_radius_z: 0.0 };
/// let (uz_axis, ur_axis) = recon.velocity(&s, 0.0).unwrap();
/// assert_eq!(ur_axis, 0.0);
/// assert!((uz_axis - 2.0 * s.velocity()).abs() < 1e-12); // Poiseuille: peak = 2 U
/// let (_, ur_wall) = recon.velocity(&s, s.radius()).unwrap();
/// assert!((ur_wall - s.wall_velocity()).abs() < 1e-14);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KinematicReconstruction<C> {
    closure: C,
    divergence: FlowDivergence,
}

impl<C> KinematicReconstruction<C> {
    /// Reconstruction with the profile of `closure`, ∂Q/∂z from the mass equation.
    pub fn new(closure: C) -> Self {
        Self {
            closure,
            divergence: FlowDivergence::MassEquation,
        }
    }

    /// Chooses where ∂Q/∂z comes from.
    pub fn with_divergence(mut self, divergence: FlowDivergence) -> Self {
        self.divergence = divergence;
        self
    }

    /// The closure.
    pub fn closure(&self) -> &C {
        &self.closure
    }
}

impl<C> KinematicReconstruction<C> {
    /// (u_z, u_r) at radius r in [0, R] of the section.
    pub fn velocity<T: Real>(&self, s: &Section<T>, r: T) -> Result<(T, T), ParameterError>
    where
        C: Closure<T>,
    {
        let radius = s.radius();
        if !(r >= T::zero() && r <= radius * (T::one() + T::resolvable(1e-12))) {
            return Err(ParameterError::new(
                "r",
                r.as_f64(),
                "a radius in [0, R] of the section",
            ));
        }
        let xi = (r / radius).min(T::one());
        let u = s.velocity();
        let flow_z = match self.divergence {
            FlowDivergence::MassEquation => -s.area_t,
            FlowDivergence::Solution => s.flow_z,
        };
        let u_z_mean = (flow_z - u * s.area_z) / s.area;
        let radius_z = s.area_z / (T::of(2.0) * T::PI() * radius);
        let phi = self.closure.profile(xi);
        let axial = u * phi;
        if xi == T::zero() {
            return Ok((axial, T::zero()));
        }
        let m = self.closure.profile_moment(xi);
        let radial =
            (-radius * u_z_mean * m + u * radius_z * (xi * xi * phi - T::of(2.0) * m)) / xi;
        Ok((axial, radial))
    }
}

/// The radial-momentum reconstruction (the paper's method, section 3,
/// "Revisiting the radial momentum equation"), in a dimensionally
/// consistent form.
///
/// The paper keeps, of the radial momentum equation, the radial convection
/// u_r ∂r u_r, the axial convection u_z ∂z u_r with its scaling
/// ∂z u_r ≈ u_r ∂z ln R0 (u_r = U_r(z) ũ_r with U_r ∝ R0), and the radial
/// viscous terms; the radial pressure gradient is dropped (the 1D pressure
/// is uniform over the section). Written consistently,
///
///   ν (u_r'' + u_r'/r - u_r/r^2) - u_r u_r' - u_z(r) (∂z ln R0) u_r = 0,
///   u_r(0) = 0,  u_r(R) = ∂R/∂t,
///
/// with u_z = U φ(r/R) from the closure. In x = r/R and v = u_r/V with the
/// paper's radial velocity scale V = R U/L (L a length scale, the vessel
/// length by default) this reads
///
///   v'' + v'/x - v/x^2 - Re_r v v' - β(x) v = 0,
///   Re_r = V R/ν,  β(x) = R^2 u_z(x) ∂z ln R0 / ν,
///
/// solved by second-order central differences on a uniform grid in x and
/// Newton's method (dense LU from faer). The equation is homogeneous in
/// u_r: the wall motion ∂R/∂t is its only driver, so in a steady state the
/// solution is u_r ≡ 0 (the printed ODE of the paper has an additional term
/// that does not follow from the retained terms; see docs/theory.md).
///
/// Computations are carried out in f64.
///
/// ```
/// use bloodflow1d::closure::PowerLawProfile;
/// use bloodflow1d::radial::{MomentumReconstruction, Section};
/// let m = MomentumReconstruction::new(PowerLawProfile::from_gamma(9.0).unwrap(), 0.04, 6.0)
///     .unwrap();
/// // a diverging, expanding section (CGS): dR/dt = 0.1 cm/s
/// let r: f64 = 0.12;
/// let a = std::f64::consts::PI * r * r;
/// let s = Section { z: 2.8, area: a, flow: 50.0 * a, area_z: 0.0, flow_z: 0.0,
///     area_t: 0.1 * 2.0 * std::f64::consts::PI * r,
///     reference_radius: r, reference_radius_z: 0.05 };
/// let p = m.solve(&s).unwrap();
/// assert!(p.residual <= 1e-12 && p.iterations <= 10);
/// assert_eq!(p.radial[0], 0.0);
/// assert!((p.radial.last().unwrap() - 0.1).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MomentumReconstruction<C> {
    closure: C,
    kinematic_viscosity: f64,
    length_scale: f64,
    intervals: usize,
    tolerance: f64,
    max_iterations: usize,
}

/// A radial-velocity profile from [`MomentumReconstruction`].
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
}

impl<C> MomentumReconstruction<C> {
    /// The reconstruction for a fluid of kinematic viscosity ν > 0, with the
    /// length scale L of the velocity scale V = R U/L (the vessel length).
    /// Defaults: 200 grid intervals in r, tolerance 1e-12, 20 iterations.
    pub fn new(
        closure: C,
        kinematic_viscosity: f64,
        length_scale: f64,
    ) -> Result<Self, ParameterError> {
        let nu = crate::error::check(
            "kinematic_viscosity",
            kinematic_viscosity,
            "a positive viscosity (the radial momentum equation is viscous)",
            |n| n > 0.0,
        )?;
        let l = crate::error::check("length_scale", length_scale, "a positive length", |l| {
            l > 0.0
        })?;
        Ok(Self {
            closure,
            kinematic_viscosity: nu,
            length_scale: l,
            intervals: 200,
            tolerance: 1e-12,
            max_iterations: 20,
        })
    }

    /// Number of grid intervals in r (at least 4).
    pub fn with_intervals(mut self, n: usize) -> Result<Self, ParameterError> {
        if n < 4 {
            return Err(ParameterError::new(
                "intervals",
                n as f64,
                "at least 4 grid intervals",
            ));
        }
        self.intervals = n;
        Ok(self)
    }

    /// Newton tolerance on the scaled residual, and the iteration limit.
    pub fn with_newton(
        mut self,
        tolerance: f64,
        max_iterations: usize,
    ) -> Result<Self, ParameterError> {
        self.tolerance =
            crate::error::check("tolerance", tolerance, "a positive tolerance", |t| t > 0.0)?;
        if max_iterations == 0 {
            return Err(ParameterError::new(
                "max_iterations",
                0.0,
                "at least 1 iteration",
            ));
        }
        self.max_iterations = max_iterations;
        Ok(self)
    }

    /// Solves for u_r(r) at the section. The residual is the max norm of the
    /// discrete equations (multiplied by the grid spacing squared, i.e. in
    /// units of v) divided by max |v|; it is 0 for the trivial solution.
    pub fn solve<T: Real>(&self, s: &Section<T>) -> Result<MomentumProfile<T>, Error>
    where
        C: Closure<T>,
    {
        use faer::Mat;
        use faer::linalg::solvers::Solve;

        let n = self.intervals;
        let radius = s.radius().as_f64();
        let u = s.velocity().as_f64();
        let wall = s.wall_velocity().as_f64();
        let dln = (s.reference_radius_z / s.reference_radius).as_f64();
        let nu = self.kinematic_viscosity;
        let scale = (radius * u.abs() / self.length_scale).max(wall.abs());
        let r: Vec<T> = (0..=n)
            .map(|j| {
                if j == n {
                    s.radius()
                } else {
                    s.radius() * T::of_usize(j) / T::of_usize(n)
                }
            })
            .collect();
        if scale == 0.0 || !scale.is_finite() {
            return Ok(MomentumProfile {
                radial: vec![T::zero(); n + 1],
                r,
                iterations: 0,
                residual: 0.0,
                history: vec![0.0],
            });
        }
        let h = 1.0 / n as f64;
        let re = scale * radius / nu;
        let beta: Vec<f64> = (0..=n)
            .map(|j| {
                let uz = u * self.closure.profile(T::of(j as f64 * h)).as_f64();
                radius * radius * uz * dln / nu
            })
            .collect();
        // v_0 = 0, v_n = wall/scale; unknowns v_1..v_{n-1}; linear initial guess
        let vn = wall / scale;
        let mut v: Vec<f64> = (0..=n).map(|j| vn * j as f64 * h).collect();
        let residual_of = |v: &[f64], f: &mut Vec<f64>| {
            f.clear();
            for j in 1..n {
                let x = j as f64 * h;
                let (a, b, c) = (v[j - 1], v[j], v[j + 1]);
                f.push(
                    (c - 2.0 * b + a) + h * (c - a) / (2.0 * x)
                        - h * h * b / (x * x)
                        - re * h * b * (c - a) / 2.0
                        - h * h * beta[j] * b,
                );
            }
            let vmax = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let fmax = f.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            if vmax > 0.0 { fmax / vmax } else { fmax }
        };
        let mut f = Vec::with_capacity(n);
        let mut history = Vec::new();
        let mut res = residual_of(&v, &mut f);
        history.push(res);
        let mut iterations = 0;
        while res > self.tolerance {
            if iterations == self.max_iterations || !res.is_finite() {
                return Err(Error::RadialNotConverged {
                    z: s.z.as_f64(),
                    iterations,
                    residual: res,
                });
            }
            let m = n - 1;
            let mut jac = Mat::<f64>::zeros(m, m);
            for j in 1..n {
                let x = j as f64 * h;
                let (a, b, c) = (v[j - 1], v[j], v[j + 1]);
                let row = j - 1;
                if j > 1 {
                    jac[(row, row - 1)] = 1.0 - h / (2.0 * x) + re * h * b / 2.0;
                }
                jac[(row, row)] = -2.0 - h * h / (x * x) - re * h * (c - a) / 2.0 - h * h * beta[j];
                if j < n - 1 {
                    jac[(row, row + 1)] = 1.0 + h / (2.0 * x) - re * h * b / 2.0;
                }
            }
            let rhs = Mat::<f64>::from_fn(m, 1, |i, _| -f[i]);
            let delta = jac.partial_piv_lu().solve(&rhs);
            // Damped Newton: halve the step until the residual decreases.
            let base = v.clone();
            let mut step = 1.0;
            loop {
                for j in 1..n {
                    v[j] = base[j] + step * delta[(j - 1, 0)];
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
        }
        Ok(MomentumProfile {
            radial: v.iter().map(|x| T::of(x * scale)).collect(),
            r,
            iterations,
            residual: res,
            history,
        })
    }
}

/// A 2D velocity field on an nz × nr grid that follows the wall:
/// r_ij = (j/(nr-1)) R(z_i).
///
/// ```
/// use bloodflow1d::closure::PowerLawProfile;
/// use bloodflow1d::radial::{KinematicReconstruction, RadialField, Section};
/// let recon = KinematicReconstruction::new(PowerLawProfile::poiseuille());
/// let sections: Vec<Section<f64>> = (0..3)
///     .map(|i| Section { z: i as f64, area: 0.1, flow: 1.0, area_z: 0.0, flow_z: 0.0,
///         area_t: 0.0, reference_radius: 0.18, reference_radius_z: 0.0 })
///     .collect();
/// let field = RadialField::from_sections(&recon, &sections, &[0.0; 3], 5).unwrap();
/// assert_eq!(field.axial.len(), 15);
/// assert!(field.radial.iter().all(|u| *u == 0.0)); // straight, steady: parallel flow
/// let path = std::env::temp_dir().join("bloodflow1d-doc-field.vtk");
/// field.write_vtk(&path).unwrap();
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct RadialField<T> {
    /// Number of axial stations.
    pub nz: usize,
    /// Number of radial points per station (axis and wall included).
    pub nr: usize,
    /// Axial positions z_i.
    pub z: Vec<T>,
    /// Lumen radius R(z_i).
    pub radius: Vec<T>,
    /// Pressure p(z_i) (uniform over the section in the 1D model).
    pub pressure: Vec<T>,
    /// r_ij, stored [i * nr + j].
    pub r: Vec<T>,
    /// u_z(r_ij, z_i), stored [i * nr + j].
    pub axial: Vec<T>,
    /// u_r(r_ij, z_i), stored [i * nr + j].
    pub radial: Vec<T>,
}

impl<T: Real> RadialField<T> {
    /// Reconstructs the field at the given sections with `nr >= 2` radial
    /// points each; `pressure[i]` belongs to `sections[i]`.
    pub fn from_sections<C: Closure<T>>(
        recon: &KinematicReconstruction<C>,
        sections: &[Section<T>],
        pressure: &[T],
        nr: usize,
    ) -> Result<Self, Error> {
        if nr < 2 {
            return Err(ParameterError::new("nr", nr as f64, "at least 2 radial points").into());
        }
        if pressure.len() != sections.len() {
            return Err(ParameterError::new(
                "pressure.len()",
                pressure.len() as f64,
                "one pressure per section",
            )
            .into());
        }
        let nz = sections.len();
        let mut f = Self {
            nz,
            nr,
            z: sections.iter().map(|s| s.z).collect(),
            radius: sections.iter().map(|s| s.radius()).collect(),
            pressure: pressure.to_vec(),
            r: Vec::with_capacity(nz * nr),
            axial: Vec::with_capacity(nz * nr),
            radial: Vec::with_capacity(nz * nr),
        };
        for s in sections {
            let radius = s.radius();
            for j in 0..nr {
                let r = if j == nr - 1 {
                    radius
                } else {
                    radius * T::of_usize(j) / T::of_usize(nr - 1)
                };
                let (uz, ur) = recon.velocity(s, r)?;
                f.r.push(r);
                f.axial.push(uz);
                f.radial.push(ur);
            }
        }
        Ok(f)
    }

    /// Writes CSV with header `z,r,u_z,u_r`, one row per grid point.
    pub fn write_csv(&self, path: impl AsRef<std::path::Path>) -> Result<(), Error> {
        let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
        writeln!(out, "z,r,u_z,u_r")?;
        for i in 0..self.nz {
            for j in 0..self.nr {
                let k = i * self.nr + j;
                writeln!(
                    out,
                    "{:e},{:e},{:e},{:e}",
                    self.z[i], self.r[k], self.axial[k], self.radial[k]
                )?;
            }
        }
        out.flush()?;
        Ok(())
    }

    /// Writes a legacy-VTK ASCII structured grid (opens in ParaView): points
    /// (z, r, 0) with the radial index fastest (DIMENSIONS nr nz 1), point
    /// data `velocity` = (u_z, u_r, 0) and `pressure`.
    pub fn write_vtk(&self, path: impl AsRef<std::path::Path>) -> Result<(), Error> {
        let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
        let n = self.nz * self.nr;
        writeln!(out, "# vtk DataFile Version 3.0")?;
        writeln!(out, "bloodflow1d radial reconstruction (x = z, y = r)")?;
        writeln!(out, "ASCII")?;
        writeln!(out, "DATASET STRUCTURED_GRID")?;
        writeln!(out, "DIMENSIONS {} {} 1", self.nr, self.nz)?;
        writeln!(out, "POINTS {n} double")?;
        for i in 0..self.nz {
            for j in 0..self.nr {
                writeln!(out, "{:e} {:e} 0", self.z[i], self.r[i * self.nr + j])?;
            }
        }
        writeln!(out, "POINT_DATA {n}")?;
        writeln!(out, "VECTORS velocity double")?;
        for k in 0..n {
            writeln!(out, "{:e} {:e} 0", self.axial[k], self.radial[k])?;
        }
        writeln!(out, "SCALARS pressure double 1")?;
        writeln!(out, "LOOKUP_TABLE default")?;
        for i in 0..self.nz {
            for _ in 0..self.nr {
                writeln!(out, "{:e}", self.pressure[i])?;
            }
        }
        out.flush()?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::closure::PowerLawProfile;

    /// The closed form against a direct quadrature of -(1/r)∫ s ∂z u_z ds,
    /// with ∂z u_z by central differences of u_z at fixed r.
    #[test]
    fn closed_form_matches_quadrature_of_continuity() {
        let recon = KinematicReconstruction::new(PowerLawProfile::from_gamma(9.0).unwrap())
            .with_divergence(FlowDivergence::Solution);
        let pi = std::f64::consts::PI;
        // a smooth field A(z), Q(z)
        let area = |z: f64| pi * (0.2 + 0.05 * z.sin()).powi(2);
        let flow = |z: f64| 2.0 + 0.3 * z.cos();
        let section = |z: f64| {
            let h = 1e-6;
            Section {
                z,
                area: area(z),
                flow: flow(z),
                area_z: (area(z + h) - area(z - h)) / (2.0 * h),
                flow_z: (flow(z + h) - flow(z - h)) / (2.0 * h),
                area_t: 0.0,
                reference_radius: 0.2,
                reference_radius_z: 0.0,
            }
        };
        let z = 0.7;
        let s = section(z);
        let uz = |z: f64, r: f64| {
            let s = section(z);
            let xi = r / s.radius();
            s.velocity() * recon.closure().profile(xi)
        };
        for frac in [0.2, 0.5, 0.8, 0.95] {
            let r = frac * s.radius();
            let n = 4000;
            let mut integral = 0.0;
            for k in 0..n {
                let rho = (k as f64 + 0.5) / n as f64 * r;
                let d = (uz(z + 1e-5, rho) - uz(z - 1e-5, rho)) / 2e-5;
                integral += rho * d * r / n as f64;
            }
            let expected = -integral / r;
            let (_, ur) = recon.velocity(&s, r).unwrap();
            assert!(
                (ur - expected).abs() < 1e-5 * expected.abs().max(1e-3),
                "r/R = {frac}: {ur} vs {expected}"
            );
        }
    }

    #[test]
    fn radius_outside_the_lumen_is_rejected() {
        let recon = KinematicReconstruction::new(PowerLawProfile::<f64>::poiseuille());
        let s = Section {
            z: 0.0,
            area: 1.0,
            flow: 1.0,
            area_z: 0.0,
            flow_z: 0.0,
            area_t: 0.0,
            reference_radius: 1.0,
            reference_radius_z: 0.0,
        };
        assert_eq!(recon.velocity(&s, 2.0).unwrap_err().parameter, "r");
        assert!(recon.velocity(&s, -0.1).is_err());
    }
}
