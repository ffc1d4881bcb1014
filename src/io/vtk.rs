//! Legacy-VTK ASCII output (opens in ParaView and VisIt).

use std::io::Write;

use crate::Real;
use crate::error::Error;

/// A 2D structured grid in the plane z = 0: `dimensions` (n_i, n_j) points,
/// index i fastest, at `points` (x, y); point data as 2D vectors (written as
/// (v_x, v_y, 0)) and scalars, each `(name, values)` with one value per
/// point.
#[derive(Debug, Clone, Copy)]
pub struct StructuredGrid<'a, T> {
    /// A one-line description (the file's title).
    pub title: &'a str,
    /// (n_i, n_j).
    pub dimensions: (usize, usize),
    /// The points, i fastest.
    pub points: &'a [(T, T)],
    /// Vector point data.
    pub vectors: &'a [(&'a str, &'a [(T, T)])],
    /// Scalar point data.
    pub scalars: &'a [(&'a str, &'a [T])],
}

impl<T: Real> StructuredGrid<'_, T> {
    /// Writes the grid.
    ///
    /// ```
    /// use bloodflow1d::io::vtk::StructuredGrid;
    /// let points = [(0.0, 0.0), (0.0, 1.0), (1.0, 0.0), (1.0, 1.0)];
    /// let speed = [0.0, 1.0, 2.0, 3.0];
    /// let grid = StructuredGrid {
    ///     title: "example",
    ///     dimensions: (2, 2),
    ///     points: &points,
    ///     vectors: &[],
    ///     scalars: &[("speed", &speed)],
    /// };
    /// let path = std::env::temp_dir().join("bloodflow1d-doc-grid.vtk");
    /// grid.write(&path)?;
    /// assert!(std::fs::read_to_string(&path)?.contains("DIMENSIONS 2 2 1"));
    /// # Ok::<(), bloodflow1d::Error>(())
    /// ```
    pub fn write(&self, path: impl AsRef<std::path::Path>) -> Result<(), Error> {
        let n = self.dimensions.0 * self.dimensions.1;
        let lengths = self
            .vectors
            .iter()
            .map(|(_, v)| v.len())
            .chain(self.scalars.iter().map(|(_, v)| v.len()));
        if self.points.len() != n || lengths.clone().any(|l| l != n) {
            return Err(Error::Configuration(format!(
                "VTK grid of {} x {} points with {} points and data of lengths {:?}",
                self.dimensions.0,
                self.dimensions.1,
                self.points.len(),
                lengths.collect::<Vec<_>>()
            )));
        }
        let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
        writeln!(out, "# vtk DataFile Version 3.0")?;
        writeln!(out, "{}", self.title)?;
        writeln!(out, "ASCII")?;
        writeln!(out, "DATASET STRUCTURED_GRID")?;
        writeln!(
            out,
            "DIMENSIONS {} {} 1",
            self.dimensions.0, self.dimensions.1
        )?;
        writeln!(out, "POINTS {n} double")?;
        for (x, y) in self.points {
            writeln!(out, "{x:e} {y:e} 0")?;
        }
        writeln!(out, "POINT_DATA {n}")?;
        for (name, values) in self.vectors {
            writeln!(out, "VECTORS {name} double")?;
            for (x, y) in *values {
                writeln!(out, "{x:e} {y:e} 0")?;
            }
        }
        for (name, values) in self.scalars {
            writeln!(out, "SCALARS {name} double 1")?;
            writeln!(out, "LOOKUP_TABLE default")?;
            for v in *values {
                writeln!(out, "{v:e}")?;
            }
        }
        out.flush()?;
        Ok(())
    }
}
