//! Polyline deformation: a polyline is drawn through the object; each point is registered to
//! its nearest segment by the relative position r along it (the lecture's r = d2/d1) and its
//! signed distance from it; after the polyline moves, the point goes to the same relative place:
//! A' + r(B' - A') + offset·N', N' the unit normal of the moved segment. Suits serpentine shapes.

use crate::geom::{Point, Vec2};
use crate::map::{Map, Timed};

/// A rest polyline and its moved copy (same number of vertices, at least 2).
#[derive(Clone, Debug)]
pub struct PolylineDeform {
    rest: Vec<Point>,
    moved: Vec<Point>,
}

/// A polyline that cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PolylineError {
    /// Fewer than two vertices.
    #[error("a polyline needs at least 2 points, this one has {0}")]
    TooShort(usize),
    /// Rest and moved differ in length.
    #[error("the rest polyline has {0} points but the moved one has {1}")]
    CountMismatch(usize, usize),
    /// A segment of zero length.
    #[error("segment {0} of the rest polyline has zero length")]
    ZeroSegment(usize),
}

fn normal(v: Vec2) -> Vec2 {
    let l = v.length();
    Vec2::new(-v.y / l, v.x / l)
}

impl PolylineDeform {
    /// The deformation from `rest` to `moved`.
    pub fn new(rest: Vec<Point>, moved: Vec<Point>) -> Result<Self, PolylineError> {
        if rest.len() < 2 {
            return Err(PolylineError::TooShort(rest.len()));
        }
        if rest.len() != moved.len() {
            return Err(PolylineError::CountMismatch(rest.len(), moved.len()));
        }
        if let Some(i) = rest.windows(2).position(|w| w[0] == w[1]) {
            return Err(PolylineError::ZeroSegment(i + 1));
        }
        Ok(PolylineDeform { rest, moved })
    }

    /// The nearest rest segment of `p`, its relative position r in [0, 1] and signed offset.
    pub fn register(&self, p: Point) -> (usize, f64, f64) {
        let mut best = (0usize, 0.0f64, 0.0f64, f64::INFINITY);
        for (k, w) in self.rest.windows(2).enumerate() {
            let d = w[1] - w[0];
            let r = ((p - w[0]).dot(d) / d.dot(d)).clamp(0.0, 1.0);
            let foot = w[0] + d * r;
            let dist = p.distance(foot);
            if dist < best.3 {
                best = (k, r, (p - foot).dot(normal(d)), dist);
            }
        }
        (best.0, best.1, best.2)
    }

    /// The deformed position of `p`.
    pub fn deform(&self, p: Point) -> Point {
        let (k, r, offset) = self.register(p);
        let (a, b) = (self.moved[k], self.moved[k + 1]);
        let d = b - a;
        if d.length() == 0.0 {
            return a;
        }
        let foot = a + d * r;
        let rest_d = self.rest[k + 1] - self.rest[k];
        // Beyond the polyline's ends the along-segment part continues straight on.
        let along = (p - self.rest[k]).dot(rest_d) / rest_d.dot(rest_d);
        let extra = if (k == 0 && along < 0.0) || (k + 2 == self.rest.len() && along > 1.0) {
            d * (along - r)
        } else {
            Vec2::new(0.0, 0.0)
        };
        foot + normal(d) * offset + extra
    }
}

impl Map for PolylineDeform {
    fn apply(&self, p: Point) -> Option<Point> {
        Some(self.deform(p))
    }
    fn kind(&self) -> &'static str {
        "polyline"
    }
    /// Whether the moved polyline equals the rest one.
    fn is_identity(&self) -> bool {
        self.rest == self.moved
    }
}

impl Timed for PolylineDeform {
    type Output = PolylineDeform;
    /// The deformation a fraction `t` of the way.
    fn at(&self, t: f64) -> PolylineDeform {
        PolylineDeform {
            rest: self.rest.clone(),
            moved: self
                .rest
                .iter()
                .zip(&self.moved)
                .map(|(r, m)| r.lerp(*m, t))
                .collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line() -> Vec<Point> {
        vec![
            Point::new(0.0, 0.0),
            Point::new(50.0, 0.0),
            Point::new(100.0, 10.0),
            Point::new(150.0, 0.0),
        ]
    }

    #[test]
    fn an_unmoved_polyline_is_the_identity() {
        let d = PolylineDeform::new(line(), line()).unwrap();
        for p in [
            Point::new(20.0, 7.0),
            Point::new(120.0, -9.0),
            Point::new(-10.0, 3.0),
            Point::new(170.0, 2.0),
        ] {
            assert!(d.deform(p).distance(p) < 1e-9, "{p:?}");
        }
    }

    #[test]
    fn points_keep_their_relative_place_on_a_bent_polyline() {
        let rest = vec![Point::new(0.0, 0.0), Point::new(100.0, 0.0)];
        let moved = vec![Point::new(0.0, 0.0), Point::new(0.0, 50.0)];
        let d = PolylineDeform::new(rest, moved).unwrap();
        // r = 0.3 along, 10 units to the left of the segment (its normal), stays so.
        let q = d.deform(Point::new(30.0, 10.0));
        assert!(q.distance(Point::new(-10.0, 15.0)) < 1e-9, "{q:?}");
        assert_eq!(
            PolylineDeform::new(vec![Point::new(1.0, 1.0)], vec![]).unwrap_err(),
            PolylineError::TooShort(1)
        );
    }
}
