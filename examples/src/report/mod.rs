//! What the harness shows a reader: the tables of a mission ([`tables`]), the figures
//! ([`figures`]), `summary.json` ([`summary`]) and the files they go to.

pub mod figures;
pub mod tables;

use std::path::Path;

use crate::error::{Error, Result};

/// Writes `contents` to `dir/name`, creating `dir`.
///
/// # Errors
/// [`Error::Io`] with the path.
pub fn write(dir: &Path, name: &str, contents: &str) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let path = dir.join(name);
    std::fs::write(&path, contents).map_err(|e| Error::io(path, e))
}

pub mod summary;
