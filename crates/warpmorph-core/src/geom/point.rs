//! [`Point`] (a position) and [`Vec2`] (a displacement) are different types: a point minus a point is
//! a vector, a point plus a vector is a point, and a point plus a point does not compile.

use std::ops::{Add, AddAssign, Mul, Neg, Sub};

/// A position in the plane.
///
/// ```
/// use warpmorph_core::{Point, Vec2};
/// let (p, q) = (Point::new(1.0, 2.0), Point::new(4.0, 6.0));
/// assert_eq!(q - p, Vec2::new(3.0, 4.0));
/// assert_eq!(p.distance(q), 5.0);
/// assert_eq!(p.lerp(q, 0.5), Point::new(2.5, 4.0));
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Point {
    /// Horizontal coordinate, growing to the right.
    pub x: f64,
    /// Vertical coordinate, growing downwards in image space.
    pub y: f64,
}

/// A displacement in the plane.
///
/// ```
/// use warpmorph_core::{Point, Vec2};
/// let v = Vec2::new(3.0, 4.0);
/// assert_eq!(v.length(), 5.0);
/// assert_eq!(Point::new(1.0, 1.0) + v * 2.0, Point::new(7.0, 9.0));
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Vec2 {
    /// Horizontal component.
    pub x: f64,
    /// Vertical component.
    pub y: f64,
}

impl Point {
    /// The point (x, y).
    pub const fn new(x: f64, y: f64) -> Self {
        Point { x, y }
    }

    /// The affine combination `(1 - t)·self + t·other`; exact at t = 0 and t = 1.
    pub fn lerp(self, other: Point, t: f64) -> Point {
        if t == 0.0 {
            return self;
        }
        if t == 1.0 {
            return other;
        }
        Point::new(
            self.x + (other.x - self.x) * t,
            self.y + (other.y - self.y) * t,
        )
    }

    /// The midpoint of `self` and `other`.
    pub fn midpoint(self, other: Point) -> Point {
        Point::new(0.5 * (self.x + other.x), 0.5 * (self.y + other.y))
    }

    /// Whether both coordinates are finite (neither NaN nor infinite).
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite()
    }

    /// Euclidean distance to `other`.
    pub fn distance(self, other: Point) -> f64 {
        (other - self).length()
    }

    /// This point as a vector from the origin.
    pub fn to_vec2(self) -> Vec2 {
        Vec2::new(self.x, self.y)
    }

    /// Where on the segment `a`-`b` the point nearest to `self` lies, as a fraction in [0, 1]
    /// of the way from `a` (0 for a segment of no length).
    pub fn segment_fraction(self, a: Point, b: Point) -> f64 {
        let ab = b - a;
        let l2 = ab.dot(ab);
        if l2 > 0.0 {
            ((self - a).dot(ab) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        }
    }

    /// The distance from `self` to the segment `a`-`b`.
    pub fn distance_to_segment(self, a: Point, b: Point) -> f64 {
        self.distance(a.lerp(b, self.segment_fraction(a, b)))
    }
}

impl Vec2 {
    /// The vector (x, y).
    pub const fn new(x: f64, y: f64) -> Self {
        Vec2 { x, y }
    }

    /// Dot product.
    pub fn dot(self, o: Vec2) -> f64 {
        self.x * o.x + self.y * o.y
    }

    /// The z component of the 3D cross product: positive when `o` turns counter-clockwise from
    /// `self` in a y-up frame (clockwise on screen, where y points down).
    pub fn cross(self, o: Vec2) -> f64 {
        self.x * o.y - self.y * o.x
    }

    /// Euclidean length.
    pub fn length(self) -> f64 {
        self.x.hypot(self.y)
    }
}

impl Sub for Point {
    type Output = Vec2;
    fn sub(self, o: Point) -> Vec2 {
        Vec2::new(self.x - o.x, self.y - o.y)
    }
}

impl Add<Vec2> for Point {
    type Output = Point;
    fn add(self, v: Vec2) -> Point {
        Point::new(self.x + v.x, self.y + v.y)
    }
}

impl Sub<Vec2> for Point {
    type Output = Point;
    fn sub(self, v: Vec2) -> Point {
        Point::new(self.x - v.x, self.y - v.y)
    }
}

impl AddAssign<Vec2> for Point {
    fn add_assign(&mut self, v: Vec2) {
        self.x += v.x;
        self.y += v.y;
    }
}

impl Add for Vec2 {
    type Output = Vec2;
    fn add(self, o: Vec2) -> Vec2 {
        Vec2::new(self.x + o.x, self.y + o.y)
    }
}

impl Sub for Vec2 {
    type Output = Vec2;
    fn sub(self, o: Vec2) -> Vec2 {
        Vec2::new(self.x - o.x, self.y - o.y)
    }
}

impl Mul<f64> for Vec2 {
    type Output = Vec2;
    fn mul(self, s: f64) -> Vec2 {
        Vec2::new(self.x * s, self.y * s)
    }
}

impl Neg for Vec2 {
    type Output = Vec2;
    fn neg(self) -> Vec2 {
        Vec2::new(-self.x, -self.y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lerp_is_exact_at_the_ends() {
        let a = Point::new(0.1, 0.7);
        let b = Point::new(3.3, -2.9);
        assert_eq!(a.lerp(b, 0.0), a);
        assert_eq!(a.lerp(b, 1.0), b);
        assert!((a.lerp(b, 0.5) - a.midpoint(b)).length() < 1e-12);
    }

    #[test]
    fn distances_to_segments_clamp_to_their_ends() {
        let (a, b) = (Point::new(0.0, 0.0), Point::new(10.0, 0.0));
        assert_eq!(Point::new(4.0, 3.0).segment_fraction(a, b), 0.4);
        assert_eq!(Point::new(4.0, 3.0).distance_to_segment(a, b), 3.0);
        assert_eq!(Point::new(13.0, 4.0).distance_to_segment(a, b), 5.0);
        assert_eq!(Point::new(3.0, 4.0).distance_to_segment(a, a), 5.0);
    }

    #[test]
    fn point_minus_point_is_a_vector() {
        let v = Point::new(4.0, 6.0) - Point::new(1.0, 2.0);
        assert_eq!(v, Vec2::new(3.0, 4.0));
        assert_eq!(v.length(), 5.0);
        assert_eq!(Vec2::new(1.0, 0.0).cross(Vec2::new(0.0, 1.0)), 1.0);
    }
}
