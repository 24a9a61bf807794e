//! Triangles and orientation.

use super::Point;

/// Three vertices.
pub type Triangle = [Point; 3];

/// Twice the signed area of a triangle: positive when its vertices run clockwise on screen
/// (y down), which is counter-clockwise in a y-up frame.
pub fn signed_area2(t: Triangle) -> f64 {
    (t[1] - t[0]).cross(t[2] - t[0])
}

/// The turning direction of a triangle's vertices.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Orientation {
    /// Positive signed area.
    Positive,
    /// Negative signed area.
    Negative,
    /// Zero area: the vertices are collinear.
    Degenerate,
}

/// The orientation of triangle `t`.
pub fn orient(t: Triangle) -> Orientation {
    let a = signed_area2(t);
    if a > 0.0 {
        Orientation::Positive
    } else if a < 0.0 {
        Orientation::Negative
    } else {
        Orientation::Degenerate
    }
}
