//! A 2x3 affine map of the plane.

use super::{Point, Vec2};

/// The affine map `p -> (a·x + b·y + c, d·x + e·y + f)`.
///
/// Composition order: `m.then(n)` applies `m` first, then `n`.
///
/// ```
/// use warpmorph_core::{Affine, Point, Vec2};
/// let shift = Affine::translate(Vec2::new(2.0, 0.0));
/// let scale = Affine::new([2.0, 0.0, 0.0, 0.0, 2.0, 0.0]);
/// // `then` applies the receiver first.
/// let both = shift.then(&scale);
/// assert_eq!(both.apply(Point::new(1.0, 1.0)), Point::new(6.0, 2.0));
/// assert_eq!(both.inverse().unwrap().apply(Point::new(6.0, 2.0)), Point::new(1.0, 1.0));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Affine {
    /// Coefficients `[a, b, c, d, e, f]`, row by row.
    pub m: [f64; 6],
}

impl Affine {
    /// The identity map.
    pub const IDENTITY: Affine = Affine {
        m: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0],
    };

    /// The map from its six coefficients, row by row.
    pub const fn new(m: [f64; 6]) -> Self {
        Affine { m }
    }

    /// A translation by `v`.
    pub fn translate(v: Vec2) -> Self {
        Affine::new([1.0, 0.0, v.x, 0.0, 1.0, v.y])
    }

    /// Applies the map to a point.
    #[inline]
    pub fn apply(&self, p: Point) -> Point {
        let [a, b, c, d, e, f] = self.m;
        Point::new(a * p.x + b * p.y + c, d * p.x + e * p.y + f)
    }

    /// Applies the linear part to a vector.
    pub fn apply_vec(&self, v: Vec2) -> Vec2 {
        let [a, b, _, d, e, _] = self.m;
        Vec2::new(a * v.x + b * v.y, d * v.x + e * v.y)
    }

    /// The determinant of the linear part.
    pub fn determinant(&self) -> f64 {
        self.m[0] * self.m[4] - self.m[1] * self.m[3]
    }

    /// The inverse map, or `None` when the map is singular (or not finite).
    pub fn inverse(&self) -> Option<Affine> {
        let [a, b, c, d, e, f] = self.m;
        let det = self.determinant();
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let inv = 1.0 / det;
        let (ia, ib, id, ie) = (e * inv, -b * inv, -d * inv, a * inv);
        let out = Affine::new([ia, ib, -(ia * c + ib * f), id, ie, -(id * c + ie * f)]);
        out.m.iter().all(|v| v.is_finite()).then_some(out)
    }

    /// `self` followed by `next`.
    pub fn then(&self, next: &Affine) -> Affine {
        let [a, b, c, d, e, f] = self.m;
        let [na, nb, nc, nd, ne, nf] = next.m;
        Affine::new([
            na * a + nb * d,
            na * b + nb * e,
            na * c + nb * f + nc,
            nd * a + ne * d,
            nd * b + ne * e,
            nd * c + ne * f + nf,
        ])
    }

    /// The unique affine map sending triangle `from` onto triangle `to` (vertex i to vertex i),
    /// or `None` when `from` is degenerate. Equal triangles give exactly [`Affine::IDENTITY`].
    pub fn from_triangles(from: [Point; 3], to: [Point; 3]) -> Option<Affine> {
        if from == to {
            return (super::triangle::signed_area2(from) != 0.0).then_some(Affine::IDENTITY);
        }
        // Map the unit frame to each triangle, then compose one with the other's inverse.
        let frame = |t: [Point; 3]| {
            let u = t[1] - t[0];
            let v = t[2] - t[0];
            Affine::new([u.x, v.x, t[0].x, u.y, v.y, t[0].y])
        };
        let inv = frame(from).inverse()?;
        Some(inv.then(&frame(to)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Point, b: Point) -> bool {
        (a - b).length() < 1e-9
    }

    #[test]
    fn triangle_map_sends_vertices_to_vertices() {
        let s = [
            Point::new(1.0, 2.0),
            Point::new(10.5, 3.0),
            Point::new(4.0, 12.25),
        ];
        let d = [
            Point::new(-3.0, 0.5),
            Point::new(7.0, 9.0),
            Point::new(2.0, 20.0),
        ];
        let m = Affine::from_triangles(s, d).unwrap();
        for i in 0..3 {
            assert!(close(m.apply(s[i]), d[i]));
        }
        let back = m.inverse().unwrap();
        for i in 0..3 {
            assert!(close(back.apply(d[i]), s[i]));
        }
    }

    #[test]
    fn equal_triangles_give_the_exact_identity_and_degenerate_ones_none() {
        let s = [
            Point::new(0.3, 0.1),
            Point::new(5.0, 1.0),
            Point::new(2.0, 7.0),
        ];
        assert_eq!(Affine::from_triangles(s, s), Some(Affine::IDENTITY));
        let flat = [
            Point::new(0.0, 0.0),
            Point::new(1.0, 1.0),
            Point::new(2.0, 2.0),
        ];
        assert_eq!(Affine::from_triangles(flat, s), None);
        assert_eq!(Affine::new([1.0, 2.0, 0.0, 2.0, 4.0, 0.0]).inverse(), None);
    }

    #[test]
    fn composition_order_is_self_then_next() {
        let scale = Affine::new([2.0, 0.0, 0.0, 0.0, 2.0, 0.0]);
        let shift = Affine::translate(Vec2::new(1.0, 0.0));
        assert_eq!(
            scale.then(&shift).apply(Point::new(1.0, 1.0)),
            Point::new(3.0, 2.0)
        );
        assert_eq!(
            shift.then(&scale).apply(Point::new(1.0, 1.0)),
            Point::new(4.0, 2.0)
        );
    }
}
