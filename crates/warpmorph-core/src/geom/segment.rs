//! Directed line segments.

use super::Point;

/// A feature line: a directed segment from `p` to `q`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// Its start.
    pub p: Point,
    /// Its end.
    pub q: Point,
}

impl Segment {
    /// The segment from `p` to `q`.
    pub fn new(p: Point, q: Point) -> Segment {
        Segment { p, q }
    }

    /// Its length.
    pub fn length(&self) -> f64 {
        self.p.distance(self.q)
    }
}
