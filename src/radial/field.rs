//! A 2D velocity field sampled from a reconstruction, with CSV and VTK
//! output.

use super::{Reconstruction, Section};
use crate::Real;
use crate::error::{Error, ParameterError};

/// A reconstruction that turns resonances into NaN profiles and keeps the
/// errors.
struct Skipping<'a, 'b, R> {
    inner: &'a R,
    gaps: std::cell::RefCell<&'b mut Vec<Error>>,
}

impl<T: Real, R: Reconstruction<T>> Reconstruction<T> for Skipping<'_, '_, R> {
    fn name(&self) -> &'static str {
        self.inner.name()
    }
    fn profile(&self, s: &Section<T>, r: &[T]) -> Result<super::Profile<T>, Error> {
        match self.inner.profile(s, r) {
            Err(e @ Error::RadialResonance { .. }) => {
                self.gaps.borrow_mut().push(e);
                Ok(super::Profile {
                    r: r.to_vec(),
                    axial: vec![T::nan(); r.len()],
                    radial: vec![T::nan(); r.len()],
                })
            }
            other => other,
        }
    }
}

/// The radii r_j = (j/(nr-1)) R, j = 0..nr-1 (the last exactly R).
pub fn wall_following_radii<T: Real>(radius: T, nr: usize) -> Vec<T> {
    (0..nr)
        .map(|j| {
            if j == nr - 1 {
                radius
            } else {
                radius * T::of_usize(j) / T::of_usize(nr - 1)
            }
        })
        .collect()
}

/// A 2D velocity field on an nz × nr grid that follows the wall:
/// r_ij = (j/(nr-1)) R(z_i).
///
/// ```
/// use bloodflow1d::physics::closure::PowerLawProfile;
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
    /// points each; `pressure[i]` belongs to `sections[i]`. The first
    /// section at which the reconstruction fails stops it with that error
    /// (a field is never returned with unconverged stations).
    pub fn from_sections(
        recon: &impl Reconstruction<T>,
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
            let radii = wall_following_radii(s.radius(), nr);
            let p = recon.profile(s, &radii)?;
            f.r.extend_from_slice(&p.r);
            f.axial.extend_from_slice(&p.axial);
            f.radial.extend_from_slice(&p.radial);
        }
        Ok(f)
    }

    /// [`RadialField::from_sections`], except that a section at which the
    /// reconstruction meets a resonance ([`Error::RadialResonance`]) is
    /// kept with NaN velocities instead of stopping the field; those
    /// errors are returned beside it (any other error still stops it).
    ///
    /// ```
    /// use bloodflow1d::physics::closure::PowerLawProfile;
    /// use bloodflow1d::radial::{MomentumReconstruction, RadialField, Section};
    /// let m = MomentumReconstruction::new(PowerLawProfile::from_gamma(9.0).unwrap(), 0.04, 6.0)
    ///     .unwrap();
    /// let s = Section { z: 0.0, area: 0.1, flow: 1.0, area_z: 0.0, flow_z: 0.0,
    ///     area_t: 0.0, reference_radius: 0.18, reference_radius_z: 0.0 };
    /// let (field, gaps) = RadialField::from_sections_skipping_resonances(&m, &[s], &[0.0], 5)
    ///     .unwrap();
    /// assert!(gaps.is_empty() && field.radial.iter().all(|u| *u == 0.0));
    /// ```
    pub fn from_sections_skipping_resonances(
        recon: &impl Reconstruction<T>,
        sections: &[Section<T>],
        pressure: &[T],
        nr: usize,
    ) -> Result<(Self, Vec<Error>), Error> {
        let mut gaps = Vec::new();
        let skipping = Skipping {
            inner: recon,
            gaps: std::cell::RefCell::new(&mut gaps),
        };
        let field = Self::from_sections(&skipping, sections, pressure, nr)?;
        Ok((field, gaps))
    }

    /// z of every grid point, radial index fastest.
    fn point_z(&self) -> Vec<T> {
        self.z
            .iter()
            .flat_map(|&z| std::iter::repeat_n(z, self.nr))
            .collect()
    }

    /// Writes CSV with header `z,r,u_z,u_r`, one row per grid point.
    pub fn write_csv(&self, path: impl AsRef<std::path::Path>) -> Result<(), Error> {
        crate::io::csv::write_columns(
            path,
            &["z", "r", "u_z", "u_r"],
            &[&self.point_z(), &self.r, &self.axial, &self.radial],
        )
    }

    /// Writes a legacy-VTK ASCII structured grid (opens in ParaView): points
    /// (z, r, 0) with the radial index fastest (DIMENSIONS nr nz 1), point
    /// data `velocity` = (u_z, u_r, 0) and `pressure`.
    pub fn write_vtk(&self, path: impl AsRef<std::path::Path>) -> Result<(), Error> {
        let points: Vec<(T, T)> = self
            .point_z()
            .into_iter()
            .zip(self.r.iter().copied())
            .collect();
        let velocity: Vec<(T, T)> = self
            .axial
            .iter()
            .copied()
            .zip(self.radial.iter().copied())
            .collect();
        let pressure: Vec<T> = self
            .pressure
            .iter()
            .flat_map(|&p| std::iter::repeat_n(p, self.nr))
            .collect();
        crate::io::vtk::StructuredGrid {
            title: "bloodflow1d radial reconstruction (x = z, y = r)",
            dimensions: (self.nr, self.nz),
            points: &points,
            vectors: &[("velocity", &velocity)],
            scalars: &[("pressure", &pressure)],
        }
        .write(path)
    }
}
