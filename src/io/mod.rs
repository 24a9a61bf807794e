//! Files: parsers and writers only. Point and grid files, images (decoded with limits), frame
//! sequences written atomically, GIF. Depends on nothing of the crate but [`crate::geom`].

pub mod animated;
pub mod atomic;
pub mod grid;
pub mod image;
pub mod lines;
pub mod points;
pub mod sequence;

use std::io::Read;
use std::path::Path;

/// The path as messages name it: `-` is standard input.
pub(crate) fn display_name(path: &Path) -> String {
    if path.as_os_str() == "-" {
        "standard input".to_string()
    } else {
        path.display().to_string()
    }
}

/// Reads a UTF-8 text file, or standard input for `-`.
pub(crate) fn read_text(path: &Path) -> std::io::Result<String> {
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
pub(crate) fn read_bytes(path: &Path) -> std::io::Result<Vec<u8>> {
    if path.as_os_str() == "-" {
        let mut v = Vec::new();
        std::io::stdin().lock().read_to_end(&mut v)?;
        return Ok(v);
    }
    std::fs::read(path)
}

/// An I/O error as a short phrase, without the OS error number.
pub(crate) fn io_reason(e: &std::io::Error) -> String {
    use std::io::ErrorKind as K;
    // A message of our own (not an OS error) says more than its kind.
    if e.raw_os_error().is_none() && e.get_ref().is_some() {
        return e.to_string();
    }
    match e.kind() {
        K::NotFound => "no such file".to_string(),
        K::PermissionDenied => "permission denied".to_string(),
        K::IsADirectory => "it is a directory".to_string(),
        K::NotADirectory => "a part of the path is not a directory".to_string(),
        K::AlreadyExists => "it already exists".to_string(),
        K::StorageFull => "no space left on the device".to_string(),
        K::ReadOnlyFilesystem => "the file system is read-only".to_string(),
        _ => {
            let s = e.to_string();
            match s.find(" (os error") {
                Some(i) => s[..i].to_string(),
                None => s,
            }
        }
    }
}

/// Whether `bytes` of memory can be had now: checked before a large buffer is made, because an
/// allocation that fails later aborts the process instead of returning an error.
pub(crate) fn can_allocate(bytes: u64) -> bool {
    usize::try_from(bytes)
        .ok()
        .is_some_and(|n| Vec::<u8>::new().try_reserve_exact(n).is_ok())
}

/// `bytes` written short for a message: "3.2 GB".
pub(crate) fn gigabytes(bytes: u64) -> String {
    format!("{:.1} GB", bytes as f64 / 1e9)
}
