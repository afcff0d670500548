//! The PNG checks the figure tests share (included by path by each test binary that needs
//! them: a file in a subfolder of `tests/` is not a test binary of its own).

use std::path::Path;

/// The file at `path` starts with the PNG signature.
pub(crate) fn is_png(path: &Path) -> bool {
    std::fs::read(path).is_ok_and(|bytes| bytes.starts_with(b"\x89PNG\r\n\x1a\n"))
}

/// A PNG's width and height (its IHDR chunk) and its size in bytes; panics unless the file
/// is a PNG.
pub(crate) fn png_shape(path: &Path) -> (u32, u32, usize) {
    let bytes = std::fs::read(path).expect("the figure was written");
    assert!(is_png(path), "{} is not a PNG", path.display());
    let word = |at: usize| u32::from_be_bytes(bytes[at..at + 4].try_into().expect("4 bytes"));
    (word(16), word(20), bytes.len())
}
