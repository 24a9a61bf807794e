//! Two corresponding point sets with where each point came from (a file and line, or a border
//! point), so that a mesh that cannot be built is explained in the user's own terms.

use super::{MeshError, PointSet, SetError};
use crate::geom::Point;
use crate::records::points::PointFile;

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

/// The 4 corners and 4 edge midpoints of a `width` x `height` image, at pixel centres.
pub fn border_points(width: u32, height: u32) -> [Point; 8] {
    border_points_in(
        Point::new(0.0, 0.0),
        Point::new(width as f64 - 1.0, height as f64 - 1.0),
    )
}

/// The 4 corners and 4 edge midpoints of the rectangle from `min` to `max`.
pub fn border_points_in(min: Point, max: Point) -> [Point; 8] {
    let (cx, cy) = (0.5 * (min.x + max.x), 0.5 * (min.y + max.y));
    [
        Point::new(min.x, min.y),
        Point::new(cx, min.y),
        Point::new(max.x, min.y),
        Point::new(max.x, cy),
        Point::new(max.x, max.y),
        Point::new(cx, max.y),
        Point::new(min.x, max.y),
        Point::new(min.x, cy),
    ]
}

/// A correspondence that cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CorrespondenceError {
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
    /// Two points fall on one position.
    #[error("{set}: {first} and {second} fall on the same position")]
    SamePosition {
        /// The point set (a file, or the mean of two).
        set: String,
        /// The first point, described.
        first: String,
        /// The second point, described.
        second: String,
    },
    /// Too few points for a mesh.
    #[error("{set}: {count} point(s); at least 3 are needed")]
    TooFew {
        /// The point set.
        set: String,
        /// How many.
        count: usize,
    },
    /// Every point on one line.
    #[error("{set}: all {count} points lie on one line; a mesh needs points that span an area")]
    Collinear {
        /// The point set.
        set: String,
        /// How many.
        count: usize,
    },
    /// A point the triangulation cannot take.
    #[error("{set}: {point} {why}")]
    Unusable {
        /// The point set.
        set: String,
        /// The point, described.
        point: String,
        /// What is wrong with it.
        why: &'static str,
    },
    /// Any other mesh error of a set.
    #[error("{set}: {error}")]
    Mesh {
        /// The point set.
        set: String,
        /// What is wrong.
        error: super::MeshError,
    },
    /// A point file whose points and line numbers do not pair up.
    #[error("{file}: {points} points but {lines} line numbers")]
    Lines {
        /// The file.
        file: String,
        /// Its points.
        points: usize,
        /// Its line numbers.
        lines: usize,
    },
}

#[derive(Clone, Debug, PartialEq)]
enum Origin {
    User(usize),
    Border(&'static str),
}

/// Two corresponding point sets (A and B) with where each point came from, for messages.
#[derive(Clone, Debug, PartialEq)]
pub struct Correspondence {
    /// Points in A (a warp's source).
    pub a: Vec<Point>,
    /// Points in B (a warp's destination), in the same order.
    pub b: Vec<Point>,
    origin: Vec<Origin>,
    names: [String; 2],
    lines: [Vec<usize>; 2],
}

impl Correspondence {
    /// Pairs two point files, which must hold the same number of points.
    pub fn new(a: PointFile, b: PointFile) -> Result<Correspondence, CorrespondenceError> {
        for f in [&a, &b] {
            if f.lines.len() != f.points.len() {
                return Err(CorrespondenceError::Lines {
                    file: f.name.clone(),
                    points: f.points.len(),
                    lines: f.lines.len(),
                });
            }
        }
        if a.points.len() != b.points.len() {
            return Err(CorrespondenceError::CountMismatch {
                a: a.name,
                na: a.points.len(),
                b: b.name,
                nb: b.points.len(),
            });
        }
        Ok(Correspondence {
            origin: (0..a.points.len()).map(Origin::User).collect(),
            a: a.points,
            b: b.points,
            names: [a.name, b.name],
            lines: [a.lines, b.lines],
        })
    }

    /// The names of the two files.
    pub fn names(&self) -> [&str; 2] {
        [&self.names[0], &self.names[1]]
    }

    /// How many of the points came from the files (they come first).
    pub fn user_points(&self) -> usize {
        self.origin
            .iter()
            .filter(|o| matches!(o, Origin::User(_)))
            .count()
    }

    /// Adds the 8 border points of a `width` x `height` image to both sets.
    pub fn with_border(self, width: u32, height: u32) -> Correspondence {
        self.with_border_points(border_points(width, height))
    }

    /// Adds border points (in [`BORDER_NAMES`] order) to both sets; one that a user point
    /// already occupies in either set is left out.
    pub fn with_border_points(self, points: [Point; 8]) -> Correspondence {
        self.with_border_where(points, |_| true)
    }

    /// Adds the border points that `keep` accepts and neither set already holds (a
    /// multi-key morph keeps the same ones in every segment).
    pub fn with_border_where(
        mut self,
        points: [Point; 8],
        keep: impl Fn(Point) -> bool,
    ) -> Correspondence {
        for (p, name) in points.into_iter().zip(BORDER_NAMES) {
            if self.a.contains(&p) || self.b.contains(&p) || !keep(p) {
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
                self.names[0],
                self.lines[0][*k],
                self.names[1],
                self.lines[1][*k]
            ),
            Origin::Border(name) => format!("the {name} border point"),
        }
    }

    /// A mesh error told in terms of the files.
    pub fn explain(&self, e: &SetError) -> CorrespondenceError {
        let set = match e.set {
            PointSet::A => self.names[0].clone(),
            PointSet::B => self.names[1].clone(),
            PointSet::Mean => format!("the mean of {} and {}", self.names[0], self.names[1]),
        };
        match e.error {
            MeshError::SamePosition { first, second } => CorrespondenceError::SamePosition {
                set,
                first: self.describe(first),
                second: self.describe(second),
            },
            MeshError::TooFew { count } => CorrespondenceError::TooFew { set, count },
            MeshError::Collinear { count } => CorrespondenceError::Collinear { set, count },
            MeshError::CountMismatch { a, b } => CorrespondenceError::CountMismatch {
                a: self.names[0].clone(),
                na: a,
                b: self.names[1].clone(),
                nb: b,
            },
            MeshError::NotFinite { index } => CorrespondenceError::Unusable {
                set,
                point: self.describe(index),
                why: "is not finite",
            },
            MeshError::TooFar { index } => CorrespondenceError::Unusable {
                set,
                point: self.describe(index),
                why: "lies too far out (coordinates beyond 3e60)",
            },
            ref error => CorrespondenceError::Mesh {
                set,
                error: error.clone(),
            },
        }
    }

    /// The morph mesh of these points (Delaunay of the mean), errors in the files' terms.
    pub fn morph_mesh(&self) -> Result<super::Mesh, CorrespondenceError> {
        super::Mesh::for_morph(self.a.clone(), self.b.clone()).map_err(|e| self.explain(&e))
    }

    /// The warp mesh of these points (Delaunay of B, the destination), errors in the files'
    /// terms.
    pub fn warp_mesh(&self) -> Result<super::Mesh, CorrespondenceError> {
        super::Mesh::for_warp(self.a.clone(), self.b.clone()).map_err(|e| self.explain(&e))
    }

    /// One description per fold-over triangle of `mesh` (built from these points): the
    /// triangle's points, described.
    pub fn fold_overs(&self, mesh: &super::Mesh) -> Vec<String> {
        mesh.fold_overs()
            .iter()
            .map(|t| {
                let names: Vec<String> = t.iter().map(|&i| self.describe(i as usize)).collect();
                names.join(", ")
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn border_points_follow_the_convention() {
        let b = border_points(512, 256);
        assert_eq!(b[0], Point::new(0.0, 0.0));
        assert_eq!(b[1], Point::new(255.5, 0.0));
        assert_eq!(b[4], Point::new(511.0, 255.0));
        assert_eq!(b[7], Point::new(0.0, 127.5));
    }

    #[test]
    fn mesh_errors_name_the_files_and_lines() {
        let a = PointFile::parse("0 0\n10 0\n0 10\n", "a.txt").unwrap();
        let b = PointFile::parse("0 0\n10 0\n10 0.5\n", "b.txt").unwrap();
        let c = Correspondence::new(a.clone(), a.clone()).unwrap();
        assert!(c.warp_mesh().is_ok());
        let mut b2 = b.clone();
        b2.points[2] = Point::new(10.0, 0.0);
        b2.points[1] = Point::new(5.0, 0.0);
        let c = Correspondence::new(a, b2).unwrap();
        let e = c.warp_mesh().unwrap_err().to_string();
        assert!(e.starts_with("b.txt: all 3 points lie on one line"), "{e}");
    }
}
