//! What the harness shows a reader: the tables of a mission ([`tables`]), the figures
//! ([`figures`]), one CSV writer ([`csv`]) and the files they go to.

pub mod csv;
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

/// A progress bar of `len` steps drawn with the indicatif `template` when `show`, else a hidden
/// one (the studies, the sweep and the mechanism experiments share it).
#[must_use]
pub fn progress_bar(len: u64, show: bool, template: &str) -> indicatif::ProgressBar {
    let bar = if show {
        indicatif::ProgressBar::new(len)
    } else {
        indicatif::ProgressBar::hidden()
    };
    if let Ok(style) = indicatif::ProgressStyle::with_template(template) {
        bar.set_style(style);
    }
    bar
}
