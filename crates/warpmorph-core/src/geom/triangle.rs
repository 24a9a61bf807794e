//! Triangles, orientation and barycentric coordinates.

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

/// The barycentric coordinates `(l0, l1, l2)` of `p` in `t` (`p = l0·t0 + l1·t1 + l2·t2`,
/// summing to 1), or `None` for a degenerate triangle.
pub fn barycentric(t: Triangle, p: Point) -> Option<[f64; 3]> {
    let area = signed_area2(t);
    if area == 0.0 || !area.is_finite() {
        return None;
    }
    let l1 = signed_area2([t[0], p, t[2]]) / area;
    let l2 = signed_area2([t[0], t[1], p]) / area;
    Some([1.0 - l1 - l2, l1, l2])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn barycentric_coordinates_rebuild_the_point() {
        let t = [
            Point::new(1.0, 1.0),
            Point::new(9.0, 2.0),
            Point::new(3.0, 8.0),
        ];
        let p = Point::new(4.0, 4.0);
        let l = barycentric(t, p).unwrap();
        let q = Point::new(
            l[0] * t[0].x + l[1] * t[1].x + l[2] * t[2].x,
            l[0] * t[0].y + l[1] * t[1].y + l[2] * t[2].y,
        );
        assert!(q.distance(p) < 1e-12);
        assert_eq!(barycentric(t, t[1]).unwrap(), [0.0, 1.0, 0.0]);
        let flat = [
            Point::new(0.0, 0.0),
            Point::new(1.0, 1.0),
            Point::new(2.0, 2.0),
        ];
        assert!(barycentric(flat, p).is_none());
    }
}
