//! Point files and the correspondences built from two of them.
//!
//! Format: UTF-8 text, one point per line as `x y` (spaces, tabs or one comma between), `#` starts
//! a comment, blank lines are skipped. Coordinates are pixels with pixel centres at integers.

use crate::geom::Point;
use crate::mesh::{MeshError, PointSet};
use std::fmt;
use std::path::Path;

/// A point file that could not be used.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PointsError {
    /// The file could not be read.
    #[error("{file}: cannot read: {source}")]
    Io {
        /// The file.
        file: String,
        /// The cause.
        source: std::io::Error,
    },
    /// A line is not two numbers.
    #[error("{file}:{line}: expected a point 'x y', found '{text}'")]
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
    /// The same point twice in one file.
    #[error("{file}:{line}: point ({x}, {y}) repeats the point of line {first}")]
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
    /// The two files disagree on the number of points.
    #[error(
        "{a} has {na} points but {b} has {nb}: both files need the same points in the same order"
    )]
    CountMismatch {
        /// First file.
        a: String,
        /// Its count.
        na: usize,
        /// Second file.
        b: String,
        /// Its count.
        nb: usize,
    },
    /// A point lies beyond the image.
    #[error("{file}:{line}: point ({x}, {y}) lies outside the {width}x{height} image (x must be in [-0.5, {xmax}], y in [-0.5, {ymax}])", xmax = *width as f64 - 0.5, ymax = *height as f64 - 0.5)]
    Outside {
        /// The file.
        file: String,
        /// 1-based line number.
        line: usize,
        /// Its x.
        x: f64,
        /// Its y.
        y: f64,
        /// Image width.
        width: u32,
        /// Image height.
        height: u32,
    },
    /// The points cannot be triangulated.
    #[error("{0}")]
    Mesh(String),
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

fn parse_number(s: &str) -> Option<f64> {
    // Rust's parser also accepts "inf" and "nan"; those are reported as not finite by the caller.
    s.parse::<f64>().ok()
}

impl PointFile {
    /// Reads and parses a point file.
    pub fn read(path: &Path) -> Result<PointFile, PointsError> {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| PointsError::Io {
            file: name.clone(),
            source,
        })?;
        PointFile::parse(&text, &name)
    }

    /// Parses point-file text; `name` is used in messages.
    pub fn parse(text: &str, name: &str) -> Result<PointFile, PointsError> {
        let mut out = PointFile {
            name: name.to_string(),
            points: Vec::new(),
            lines: Vec::new(),
        };
        let mut seen = std::collections::HashMap::new();
        for (i, raw) in text.lines().enumerate() {
            let line = i + 1;
            let body = raw.split('#').next().unwrap_or("").trim();
            if body.is_empty() {
                continue;
            }
            let malformed = || PointsError::Malformed {
                file: name.to_string(),
                line,
                text: raw.trim().to_string(),
            };
            let fields: Vec<&str> = if body.matches(',').count() == 1 {
                body.split(',').map(str::trim).collect()
            } else {
                body.split_whitespace().collect()
            };
            let [xs, ys] = fields[..] else {
                return Err(malformed());
            };
            let (Some(x), Some(y)) = (parse_number(xs), parse_number(ys)) else {
                return Err(malformed());
            };
            if !x.is_finite() || !y.is_finite() {
                return Err(PointsError::NotFinite {
                    file: name.to_string(),
                    line,
                    text: raw.trim().to_string(),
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

    /// Refuses points outside the `width` x `height` image (beyond its outer pixel edges).
    pub fn check_inside(&self, width: u32, height: u32) -> Result<(), PointsError> {
        let (xmax, ymax) = (width as f64 - 0.5, height as f64 - 0.5);
        for (p, &line) in self.points.iter().zip(&self.lines) {
            if !(-0.5..=xmax).contains(&p.x) || !(-0.5..=ymax).contains(&p.y) {
                return Err(PointsError::Outside {
                    file: self.name.clone(),
                    line,
                    x: p.x,
                    y: p.y,
                    width,
                    height,
                });
            }
        }
        Ok(())
    }

    /// Scales the points with their image, from `from` to `to` pixels (pixel edges stay edges).
    pub fn rescale(&mut self, from: (u32, u32), to: (u32, u32)) {
        let sx = to.0 as f64 / from.0 as f64;
        let sy = to.1 as f64 / from.1 as f64;
        for p in &mut self.points {
            *p = Point::new((p.x + 0.5) * sx - 0.5, (p.y + 0.5) * sy - 0.5);
        }
    }
}

/// The names of the 8 border points, in the order [`border_points`] gives them.
pub const BORDER_NAMES: [&str; 8] = [
    "top-left",
    "top",
    "top-right",
    "right",
    "bottom-right",
    "bottom",
    "bottom-left",
    "left",
];

/// The 4 corners and 4 edge midpoints of a `width` x `height` frame, at pixel centres.
pub fn border_points(width: u32, height: u32) -> [Point; 8] {
    let (w, h) = (width as f64 - 1.0, height as f64 - 1.0);
    let (cx, cy) = (w / 2.0, h / 2.0);
    [
        Point::new(0.0, 0.0),
        Point::new(cx, 0.0),
        Point::new(w, 0.0),
        Point::new(w, cy),
        Point::new(w, h),
        Point::new(cx, h),
        Point::new(0.0, h),
        Point::new(0.0, cy),
    ]
}

#[derive(Clone, Debug)]
enum Origin {
    User(usize),
    Border(&'static str),
}

/// Two corresponding point sets (A and B) with where each point came from, for messages.
#[derive(Clone, Debug)]
pub struct Correspondence {
    /// Points in A.
    pub a: Vec<Point>,
    /// Points in B, in the same order.
    pub b: Vec<Point>,
    origin: Vec<Origin>,
    files: [PointFile; 2],
}

impl Correspondence {
    /// Pairs two point files, which must hold the same number of points.
    pub fn new(a: PointFile, b: PointFile) -> Result<Correspondence, PointsError> {
        if a.points.len() != b.points.len() {
            return Err(PointsError::CountMismatch {
                a: a.name,
                na: a.points.len(),
                b: b.name,
                nb: b.points.len(),
            });
        }
        Ok(Correspondence {
            a: a.points.clone(),
            b: b.points.clone(),
            origin: (0..a.points.len()).map(Origin::User).collect(),
            files: [a, b],
        })
    }

    /// Adds the 8 border points of the frame to both sets (a border point that a user point
    /// already occupies in either set is left out).
    pub fn with_border(mut self, width: u32, height: u32) -> Correspondence {
        for (p, name) in border_points(width, height).into_iter().zip(BORDER_NAMES) {
            if self.a.contains(&p) || self.b.contains(&p) {
                continue;
            }
            self.a.push(p);
            self.b.push(p);
            self.origin.push(Origin::Border(name));
        }
        self
    }

    /// A description of point `i` for messages: its lines in both files, or its border name.
    pub fn describe(&self, i: usize) -> String {
        match &self.origin[i] {
            Origin::User(k) => format!(
                "point {} ({}:{}, {}:{})",
                k + 1,
                self.files[0].name,
                self.files[0].lines[*k],
                self.files[1].name,
                self.files[1].lines[*k]
            ),
            Origin::Border(name) => format!("the {name} border point"),
        }
    }

    /// A mesh error of the set `which` ("A", "B", the mean...) told in terms of the files.
    pub fn explain(&self, e: &MeshError, which: PointSet) -> PointsError {
        let set = match which {
            PointSet::A => self.files[0].name.clone(),
            PointSet::B => self.files[1].name.clone(),
            PointSet::Mean => format!(
                "the mean of {} and {}",
                self.files[0].name, self.files[1].name
            ),
        };
        PointsError::Mesh(match e {
            MeshError::SamePosition { first, second } => format!(
                "{set}: {} and {} fall on the same position",
                self.describe(*first),
                self.describe(*second)
            ),
            MeshError::TooFew { count } => {
                format!("{set}: {count} point(s); at least 3 are needed")
            }
            MeshError::Collinear { count } => format!(
                "{set}: all {count} points lie on one line; a mesh needs points that span an area"
            ),
            other => format!("{set}: {other}"),
        })
    }
}

impl fmt::Display for PointFile {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for p in &self.points {
            writeln!(f, "{} {}", p.x, p.y)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn separators_comments_and_blank_lines() {
        let f = PointFile::parse("# header\n1 2\n\n3.5,\t4 # note\n  5\t-6e1\n", "p.txt").unwrap();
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
    }

    #[test]
    fn border_points_follow_the_convention() {
        let b = border_points(512, 256);
        assert_eq!(b[0], Point::new(0.0, 0.0));
        assert_eq!(b[1], Point::new(255.5, 0.0));
        assert_eq!(b[4], Point::new(511.0, 255.0));
        assert_eq!(b[7], Point::new(0.0, 127.5));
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
