//! Directed line segments.

use super::Point;

/// A feature line: a directed segment from `p` to `q`.
///
/// ```
/// use warpmorph_core::{Point, Segment};
/// let s = Segment::new(Point::new(0.0, 0.0), Point::new(3.0, 4.0));
/// assert_eq!(s.length(), 5.0);
/// ```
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
