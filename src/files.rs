//! Reading input files through a size bound, for the readers of every
//! layer (model files, tables).
//!
//! May import: nothing of the crate.

/// The text of a regular file of at most `max` bytes, read through a
/// bound (a device or a pipe reports no size: `/dev/zero` would be read
/// until memory runs out). The error says why, for the caller to place.
pub(crate) fn read_bounded(path: &std::path::Path, max: u64) -> Result<String, String> {
    use std::io::Read;
    let file = std::fs::File::open(path).map_err(|e| format!("cannot be read: {e}"))?;
    let meta = file
        .metadata()
        .map_err(|e| format!("cannot be read: {e}"))?;
    if !meta.is_file() {
        return Err("is not a regular file".into());
    }
    let mut text = String::new();
    file.take(max + 1)
        .read_to_string(&mut text)
        .map_err(|e| format!("cannot be read: {e}"))?;
    if text.len() as u64 > max {
        return Err(format!(
            "is larger than the {max} bytes such a file may have"
        ));
    }
    Ok(text)
}
