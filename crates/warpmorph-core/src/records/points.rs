//! Point files: UTF-8 text, one point per line as `x y` (spaces, tabs or one comma between), `#`
//! starts a comment, blank lines are skipped, a byte-order mark at the start is ignored.
//! Coordinates are pixels with pixel centres at integers.

use crate::fmt::shorten;
use crate::geom::Point;

/// A point file that could not be used.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PointsError {
    /// The file could not be read.
    #[error("{file}: cannot read: {}", crate::fmt::io_reason(cause))]
    Io {
        /// The file.
        file: String,
        /// The cause.
        cause: std::io::Error,
    },
    /// A line is not two numbers.
    #[error("{file}:{line}: expected a point 'x y', found '{text}'")]
    Malformed {
        /// The file.
        file: String,
        /// 1-based line number.
        line: usize,
        /// The offending text (shortened when long).
        text: String,
    },
    /// A coordinate is NaN or infinite.
    #[error("{file}:{line}: coordinates must be finite numbers, found '{text}'")]
    NotFinite {
        /// The file.
        file: String,
        /// 1-based line number.
        line: usize,
        /// The offending text (shortened when long).
        text: String,
    },
    /// The same point twice in one file.
    #[error("{file}:{line}: point ({}, {}) repeats the point of line {first}", crate::fmt::Num(*x), crate::fmt::Num(*y))]
    Duplicate {
        /// The file.
        file: String,
        /// Line of the first occurrence.
        first: usize,
        /// Line of the repeat.
        line: usize,
        /// Its x.
        x: f64,
        /// Its y.
        y: f64,
    },
    /// No point at all (an empty file, or comments only).
    #[error("{file} has no points (one 'x y' per line; '#' starts a comment)")]
    Empty {
        /// The file.
        file: String,
    },
}

/// The points of one file, with the line each came from.
#[derive(Clone, Debug, PartialEq)]
pub struct PointFile {
    /// The name used in messages (the path as given).
    pub name: String,
    /// The points in file order.
    pub points: Vec<Point>,
    /// The 1-based line of each point.
    pub lines: Vec<usize>,
}

impl PointFile {
    /// Parses point-file text; `name` is used in messages. A text with no points is refused.
    pub fn parse(text: &str, name: &str) -> Result<PointFile, PointsError> {
        let f = PointFile::parse_from(text, name, 0)?;
        if f.points.is_empty() {
            return Err(PointsError::Empty {
                file: name.to_string(),
            });
        }
        Ok(f)
    }

    /// Parses point-file text, an empty list allowed.
    pub fn parse_any(text: &str, name: &str) -> Result<PointFile, PointsError> {
        PointFile::parse_from(text, name, 0)
    }

    /// Parses point-file text whose first line is line `skipped + 1` of its file (so messages
    /// name the file's own lines); an empty list is allowed.
    pub(crate) fn parse_from(
        text: &str,
        name: &str,
        skipped: usize,
    ) -> Result<PointFile, PointsError> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut out = PointFile {
            name: name.to_string(),
            points: Vec::new(),
            lines: Vec::new(),
        };
        let mut seen = std::collections::HashMap::new();
        for (i, raw) in text.lines().enumerate() {
            let line = skipped + i + 1;
            let body = raw.split('#').next().unwrap_or("").trim();
            if body.is_empty() {
                continue;
            }
            let malformed = || PointsError::Malformed {
                file: name.to_string(),
                line,
                text: shorten(raw),
            };
            let fields: Vec<&str> = if body.matches(',').count() == 1 {
                body.split(',').map(str::trim).collect()
            } else {
                body.split_whitespace().collect()
            };
            let [xs, ys] = fields[..] else {
                return Err(malformed());
            };
            let (Ok(x), Ok(y)) = (xs.parse::<f64>(), ys.parse::<f64>()) else {
                return Err(malformed());
            };
            if !x.is_finite() || !y.is_finite() {
                return Err(PointsError::NotFinite {
                    file: name.to_string(),
                    line,
                    text: shorten(raw),
                });
            }
            let key = ((x + 0.0).to_bits(), (y + 0.0).to_bits());
            if let Some(&first) = seen.get(&key) {
                return Err(PointsError::Duplicate {
                    file: name.to_string(),
                    first,
                    line,
                    x,
                    y,
                });
            }
            seen.insert(key, line);
            out.points.push(Point::new(x, y));
            out.lines.push(line);
        }
        Ok(out)
    }

    /// Scales the points with their image, from `from` to `to` pixels (pixel edges stay edges).
    pub fn rescale(&mut self, from: (u32, u32), to: (u32, u32)) {
        for p in &mut self.points {
            *p = rescale_point(*p, from, to);
        }
    }
}

/// A point of a `from`-sized image in the same place of the image scaled to `to` (pixel edges
/// stay edges, centres stay centres).
pub fn rescale_point(p: Point, from: (u32, u32), to: (u32, u32)) -> Point {
    let sx = to.0 as f64 / from.0 as f64;
    let sy = to.1 as f64 / from.1 as f64;
    Point::new((p.x + 0.5) * sx - 0.5, (p.y + 0.5) * sy - 0.5)
}

/// The points as point-file text.
pub fn points_text(points: &[Point]) -> String {
    points
        .iter()
        .map(|p| format!("{} {}\n", p.x, p.y))
        .collect()
}

/// One point of an edited file: its index among the original file's points (`None` for a new
/// one) and where it is now.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Edited {
    /// Index of the point in the original file, if it came from there.
    pub from: Option<usize>,
    /// Its position.
    pub at: Point,
}

/// A coordinate as written: rounded to 1/100 px, shortest form (`12`, `12.5`, `-0.25`).
pub fn coordinate_text(v: f64) -> String {
    let r = (v * 100.0).round() / 100.0;
    let r = if r == 0.0 { 0.0 } else { r };
    format!("{r}")
}

/// The text of a point file after an edit: `original` (its text) with the lines of kept points
/// kept as they were when the point did not move, or with new coordinates and their comment
/// kept when it moved, the lines of removed points dropped, every other line (comments, blank
/// lines) kept, and new points appended. `points` lists the kept points in their original
/// order, then the new ones. Line endings follow the original. With no edit the text comes back
/// byte for byte.
pub fn edited_text(original: &str, name: &str, points: &[Edited]) -> Result<String, PointsError> {
    let file = PointFile::parse_from(original, name, 0)?;
    let old: Vec<Vec<f64>> = file.points.iter().map(|p| vec![p.x, p.y]).collect();
    let new: Vec<(Option<usize>, Vec<f64>)> = points
        .iter()
        .map(|e| (e.from, vec![e.at.x, e.at.y]))
        .collect();
    Ok(edit_records(original, &file.lines, &old, &new))
}

/// The text of a file of records (points, segments: numbers on a line, `#` comments) after an
/// edit, as [`edited_text`] describes: `lines` holds the 1-based line of each original record,
/// `old` its numbers, `records` the kept (by original index, in order) then new records.
pub(crate) fn edit_records(
    original: &str,
    lines: &[usize],
    old: &[Vec<f64>],
    records: &[(Option<usize>, Vec<f64>)],
) -> String {
    let eol = if original.contains("\r\n") {
        "\r\n"
    } else {
        "\n"
    };
    let at_line: std::collections::HashMap<usize, usize> =
        lines.iter().enumerate().map(|(i, l)| (l - 1, i)).collect();
    let kept: std::collections::HashMap<usize, &Vec<f64>> = records
        .iter()
        .filter_map(|(from, v)| from.map(|i| (i, v)))
        .collect();
    let text = |v: &[f64]| {
        v.iter()
            .map(|x| coordinate_text(*x))
            .collect::<Vec<_>>()
            .join(" ")
    };
    let mut out = String::with_capacity(original.len() + 16 * records.len());
    for (line, raw) in original.split_inclusive('\n').enumerate() {
        match at_line.get(&line) {
            None => out.push_str(raw),
            Some(i) => match kept.get(i) {
                None => {}
                Some(v) if **v == old[*i] => out.push_str(raw),
                Some(v) => {
                    let body = raw.trim_end_matches(['\r', '\n']);
                    out.push_str(&text(v));
                    if let Some(c) = body.find('#') {
                        out.push_str("  ");
                        out.push_str(&body[c..]);
                    }
                    out.push_str(&raw[body.len()..]);
                }
            },
        }
    }
    let new: Vec<&Vec<f64>> = records
        .iter()
        .filter(|(f, _)| f.is_none())
        .map(|(_, v)| v)
        .collect();
    if !new.is_empty() && !out.is_empty() && !out.ends_with('\n') {
        out.push_str(eol);
    }
    for v in new {
        out.push_str(&text(v));
        out.push_str(eol);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edits_keep_comments_and_unedited_files_come_back_byte_for_byte() {
        let text = "# face\r\n10 20  # left eye\r\n\r\n30,40\r\n50 60 # chin\r\n";
        let f = PointFile::parse(text, "a.txt").unwrap();
        let same: Vec<Edited> = f
            .points
            .iter()
            .enumerate()
            .map(|(i, p)| Edited {
                from: Some(i),
                at: *p,
            })
            .collect();
        assert_eq!(edited_text(text, "a.txt", &same).unwrap(), text);
        // Move the first, drop the second, keep the third, add one.
        let edit = [
            Edited {
                from: Some(0),
                at: Point::new(11.5, 20.0),
            },
            Edited {
                from: Some(2),
                at: f.points[2],
            },
            Edited {
                from: None,
                at: Point::new(7.0, 8.25),
            },
        ];
        assert_eq!(
            edited_text(text, "a.txt", &edit).unwrap(),
            "# face\r\n11.5 20  # left eye\r\n\r\n50 60 # chin\r\n7 8.25\r\n"
        );
        assert_eq!(
            edited_text(
                "1 1\n2 2",
                "b.txt",
                &[
                    Edited {
                        from: Some(1),
                        at: Point::new(2.0, 2.0)
                    },
                    Edited {
                        from: None,
                        at: Point::new(3.0, 3.0)
                    }
                ]
            )
            .unwrap(),
            "2 2\n3 3\n"
        );
        assert_eq!(coordinate_text(0.1 + 0.2), "0.3");
        assert_eq!(coordinate_text(-0.001), "0");
    }
    #[test]
    fn separators_comments_blank_lines_and_a_bom() {
        let f = PointFile::parse(
            "\u{feff}# header\n1 2\n\n3.5,\t4 # note\n  5\t-6e1\n",
            "p.txt",
        )
        .unwrap();
        assert_eq!(
            f.points,
            vec![
                Point::new(1.0, 2.0),
                Point::new(3.5, 4.0),
                Point::new(5.0, -60.0)
            ]
        );
        assert_eq!(f.lines, vec![2, 4, 5]);
    }

    #[test]
    fn errors_name_file_line_and_text() {
        let e = PointFile::parse("1 2\n3 x\n", "p.txt")
            .unwrap_err()
            .to_string();
        assert_eq!(e, "p.txt:2: expected a point 'x y', found '3 x'");
        let e = PointFile::parse("1 2 3\n", "p.txt")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("p.txt:1:"), "{e}");
        let e = PointFile::parse("1 nan\n", "p.txt")
            .unwrap_err()
            .to_string();
        assert!(e.contains("finite") && e.starts_with("p.txt:1:"), "{e}");
        let e = PointFile::parse("1 2\n0 0\n1.0 2.0\n", "p.txt")
            .unwrap_err()
            .to_string();
        assert_eq!(e, "p.txt:3: point (1, 2) repeats the point of line 1");
        let e = PointFile::parse("# nothing\n\n", "p.txt")
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "p.txt has no points (one 'x y' per line; '#' starts a comment)"
        );
        let long = format!("1 {}", "9".repeat(10_000));
        let e = PointFile::parse(&long, "p.txt").unwrap_err().to_string();
        assert!(e.len() < 200, "{e}");
    }

    #[test]
    fn rescaling_keeps_pixel_edges_and_centres_consistent() {
        let mut f = PointFile::parse("-0.5 -0.5\n99.5 49.5\n", "p").unwrap();
        f.rescale((100, 50), (200, 100));
        assert_eq!(
            f.points,
            vec![Point::new(-0.5, -0.5), Point::new(199.5, 99.5)]
        );
    }
}
