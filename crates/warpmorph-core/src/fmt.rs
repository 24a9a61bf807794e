//! Numbers, text, paths and I/O errors as messages show them: short, one line.

use std::fmt;

/// A number as a message shows it: the shortest form that reads back to the same value, in
/// scientific notation when it would be long (1e300 is `1e300`, not 301 digits).
#[derive(Clone, Copy, Debug)]
pub struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0;
        let a = v.abs();
        if v.is_finite() && a != 0.0 && !(1e-5..1e16).contains(&a) {
            write!(f, "{v:e}")
        } else {
            write!(f, "{v}")
        }
    }
}

/// At most this many characters of a user's text are echoed in a message.
const ECHO: usize = 60;

/// `text` trimmed and cut to a readable length for a one-line message.
pub fn shorten(text: &str) -> String {
    shorten_to(text, ECHO)
}

/// `text` trimmed and cut after `limit` characters (with an ellipsis).
pub fn shorten_to(text: &str, limit: usize) -> String {
    let t = text.trim();
    match t.char_indices().nth(limit) {
        Some((i, _)) => format!("{}…", &t[..i]),
        None => t.to_string(),
    }
}

/// The path as messages name it: `-` is standard input.
pub fn display_name(path: &std::path::Path) -> String {
    if path.as_os_str() == "-" {
        "standard input".to_string()
    } else {
        path.display().to_string()
    }
}

/// An I/O error as a short phrase, without the OS error number.
pub fn io_reason(e: &std::io::Error) -> String {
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

/// `bytes` written short for a message: "3.2 GB".
pub fn gigabytes(bytes: u64) -> String {
    format!("{:.1} GB", bytes as f64 / 1e9)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_numbers_are_written_short() {
        assert_eq!(Num(1e308).to_string(), "1e308");
        assert_eq!(Num(1e-45).to_string(), "1e-45");
        assert_eq!(Num(12.5).to_string(), "12.5");
        assert_eq!(Num(-0.25).to_string(), "-0.25");
        assert_eq!(Num(f64::NAN).to_string(), "NaN");
    }
}
