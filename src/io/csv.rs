//! CSV tables written at full precision.

use std::io::Write;

use crate::Real;
use crate::error::Error;

/// Writes columns of equal length as CSV under `header` (one name per
/// column), each value in scientific notation at full precision.
///
/// ```
/// let path = std::env::temp_dir().join("bloodflow1d-doc-columns.csv");
/// bloodflow1d::io::csv::write_columns(&path, &["t", "p"], &[&[0.0, 0.5], &[1.0, 2.0]])?;
/// assert_eq!(std::fs::read_to_string(&path)?, "t,p\n0e0,1e0\n5e-1,2e0\n");
/// # Ok::<(), bloodflow1d::Error>(())
/// ```
pub fn write_columns<T: Real>(
    path: impl AsRef<std::path::Path>,
    header: &[&str],
    columns: &[&[T]],
) -> Result<(), Error> {
    let rows = columns.first().map_or(0, |c| c.len());
    if header.len() != columns.len() || columns.iter().any(|c| c.len() != rows) {
        return Err(Error::Configuration(format!(
            "CSV table with {} names for {} columns of lengths {:?}",
            header.len(),
            columns.len(),
            columns.iter().map(|c| c.len()).collect::<Vec<_>>()
        )));
    }
    let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(out, "{}", header.join(","))?;
    for r in 0..rows {
        for (k, c) in columns.iter().enumerate() {
            if k > 0 {
                write!(out, ",")?;
            }
            write!(out, "{:e}", c[r])?;
        }
        writeln!(out)?;
    }
    out.flush()?;
    Ok(())
}
