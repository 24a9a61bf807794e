//! warpmorph's files: images decoded with limits, the point, grid and line files read from disk
//! (their formats are `warpmorph-core`'s), frame sequences written atomically, GIF, APNG and
//! video. The one place where warpmorph touches the file system.

pub mod animated;
pub mod atomic;
pub mod checkpoints;
pub mod image;
pub mod inputs;
pub mod records;
pub mod sequence;

pub use image::{load, save, Encoding, Loaded};
pub use records::ReadRecord;

use std::io::Read;
use std::path::Path;

/// Reads a UTF-8 text file, or standard input for `-`.
///
/// ```
/// let dir = tempfile::tempdir().unwrap();
/// let path = dir.path().join("t.txt");
/// std::fs::write(&path, [0x61, 0xff]).unwrap();
/// let e = warpmorph_io::read_text(&path).unwrap_err();
/// assert!(e.to_string().contains("not UTF-8"));
/// ```
pub fn read_text(path: &Path) -> std::io::Result<String> {
    let bytes = read_bytes(path)?;
    String::from_utf8(bytes).map_err(|e| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!(
                "not UTF-8 text (invalid byte at offset {})",
                e.utf8_error().valid_up_to()
            ),
        )
    })
}

/// Reads a file's bytes, or standard input for `-`.
///
/// ```
/// let dir = tempfile::tempdir().unwrap();
/// let path = dir.path().join("b.bin");
/// std::fs::write(&path, [1, 2, 3]).unwrap();
/// assert_eq!(warpmorph_io::read_bytes(&path).unwrap(), vec![1, 2, 3]);
/// ```
pub fn read_bytes(path: &Path) -> std::io::Result<Vec<u8>> {
    if path.as_os_str() == "-" {
        let mut v = Vec::new();
        std::io::stdin().lock().read_to_end(&mut v)?;
        return Ok(v);
    }
    std::fs::read(path)
}

impl From<image::ImageIoError> for warpmorph_core::Error {
    fn from(e: image::ImageIoError) -> Self {
        warpmorph_core::Error::other(e)
    }
}

impl From<sequence::SequenceError> for warpmorph_core::Error {
    fn from(e: sequence::SequenceError) -> Self {
        warpmorph_core::Error::other(e)
    }
}
