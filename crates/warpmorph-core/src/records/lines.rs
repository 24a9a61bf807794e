//! Line files: the feature lines of a Beier–Neely warp, one segment `x1 y1 x2 y2` a line (from
//! (x1, y1) to (x2, y2); spaces, tabs or commas between), `#` starts a comment, blank lines are
//! skipped, a byte-order mark is ignored: the rules of point files. Pixels, centres at integers.

use crate::fmt::shorten;
use crate::geom::Point;

pub use crate::geom::Segment;

/// A line file that could not be used.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LinesError {
    /// The file could not be read.
    #[error("{file}: cannot read: {}", crate::fmt::io_reason(cause))]
    Io {
        /// The file.
        file: String,
        /// The cause.
        cause: std::io::Error,
    },
    /// A line is not four numbers.
    #[error("{file}:{line}: expected a segment 'x1 y1 x2 y2', found '{text}'")]
    Malformed {
        /// The file.
        file: String,
        /// 1-based line number.
        line: usize,
        /// The offending text.
        text: String,
    },
    /// A coordinate is NaN or infinite.
    #[error("{file}:{line}: coordinates must be finite numbers, found '{text}'")]
    NotFinite {
        /// The file.
        file: String,
        /// 1-based line number.
        line: usize,
        /// The offending text.
        text: String,
    },
    /// Both ends at one place.
    #[error("{file}:{line}: the segment has zero length (both ends at one point): '{text}'")]
    ZeroLength {
        /// The file.
        file: String,
        /// 1-based line number.
        line: usize,
        /// The offending text.
        text: String,
    },
    /// No segment at all.
    #[error("{file} has no lines (one 'x1 y1 x2 y2' per line; '#' starts a comment)")]
    Empty {
        /// The file.
        file: String,
    },
    /// Two files with different counts.
    #[error(
        "{a} has {na} lines but {b} has {nb}; both must list the same features in the same order"
    )]
    CountMismatch {
        /// The first file.
        a: String,
        /// Its count.
        na: usize,
        /// The second file.
        b: String,
        /// Its count.
        nb: usize,
    },
}

/// The segments of one file, with the line each came from.
#[derive(Clone, Debug, PartialEq)]
pub struct LineFile {
    /// The name used in messages.
    pub name: String,
    /// The segments in file order.
    pub segments: Vec<Segment>,
    /// The 1-based line of each.
    pub lines: Vec<usize>,
}

impl LineFile {
    /// Parses line-file text; `name` is used in messages.
    pub fn parse(text: &str, name: &str) -> Result<LineFile, LinesError> {
        let out = LineFile::parse_any(text, name)?;
        if out.segments.is_empty() {
            return Err(LinesError::Empty {
                file: name.to_string(),
            });
        }
        Ok(out)
    }

    /// Parses line-file text, an empty list allowed.
    pub fn parse_any(text: &str, name: &str) -> Result<LineFile, LinesError> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut out = LineFile {
            name: name.to_string(),
            segments: Vec::new(),
            lines: Vec::new(),
        };
        for (i, raw) in text.lines().enumerate() {
            let line = i + 1;
            let body = raw.split('#').next().unwrap_or("").trim();
            if body.is_empty() {
                continue;
            }
            let err = |kind: fn(String, usize, String) -> LinesError| {
                kind(name.to_string(), line, shorten(raw))
            };
            let fields: Vec<&str> = body
                .split(|c: char| c == ',' || c.is_whitespace())
                .filter(|f| !f.is_empty())
                .collect();
            let nums: Option<Vec<f64>> = fields.iter().map(|f| f.parse::<f64>().ok()).collect();
            let Some([x1, y1, x2, y2]) = nums.and_then(|n| <[f64; 4]>::try_from(n).ok()) else {
                return Err(err(|file, line, text| LinesError::Malformed {
                    file,
                    line,
                    text,
                }));
            };
            if ![x1, y1, x2, y2].iter().all(|v| v.is_finite()) {
                return Err(err(|file, line, text| LinesError::NotFinite {
                    file,
                    line,
                    text,
                }));
            }
            if x1 == x2 && y1 == y2 {
                return Err(err(|file, line, text| LinesError::ZeroLength {
                    file,
                    line,
                    text,
                }));
            }
            out.segments
                .push(Segment::new(Point::new(x1, y1), Point::new(x2, y2)));
            out.lines.push(line);
        }
        Ok(out)
    }
}

/// The text of a line file after an edit (see [`super::points::edited_text`]): `segments` holds
/// the kept segments (by original index, in order) then the new ones.
pub fn edited_lines_text(
    original: &str,
    name: &str,
    segments: &[(Option<usize>, Segment)],
) -> Result<String, LinesError> {
    let file = LineFile::parse_any(original, name)?;
    let v = |s: &Segment| vec![s.p.x, s.p.y, s.q.x, s.q.y];
    let old: Vec<Vec<f64>> = file.segments.iter().map(v).collect();
    let new: Vec<(Option<usize>, Vec<f64>)> = segments.iter().map(|(f, s)| (*f, v(s))).collect();
    Ok(super::points::edit_records(
        original,
        &file.lines,
        &old,
        &new,
    ))
}

/// Segments as line-file text.
pub fn lines_text(segments: &[Segment]) -> String {
    segments
        .iter()
        .map(|s| format!("{} {} {} {}\n", s.p.x, s.p.y, s.q.x, s.q.y))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn separators_comments_and_errors() {
        let f = LineFile::parse("\u{feff}# eyes\n1 2 3 4\n\n5,6, 7,8 # mouth\n", "l.txt").unwrap();
        assert_eq!(f.segments.len(), 2);
        assert_eq!(f.segments[1].q, Point::new(7.0, 8.0));
        assert_eq!(f.lines, vec![2, 4]);
        let e = |t: &str| LineFile::parse(t, "l.txt").unwrap_err().to_string();
        assert_eq!(
            e("1 2 3 4\n1 2 3\n"),
            "l.txt:2: expected a segment 'x1 y1 x2 y2', found '1 2 3'"
        );
        assert_eq!(
            e("1 2 1 2\n"),
            "l.txt:1: the segment has zero length (both ends at one point): '1 2 1 2'"
        );
        assert!(e("1 2 nan 4\n").starts_with("l.txt:1: coordinates must be finite"));
        assert!(e("# nothing\n").starts_with("l.txt has no lines"));
        let text = lines_text(&f.segments);
        assert_eq!(LineFile::parse(&text, "x").unwrap().segments, f.segments);
    }
}
