//! Polyline deformation: a polyline is drawn through the object; each point is registered to
//! its nearest segment by the relative position r along it (the lecture's r = d2/d1) and its
//! signed distance from it; after the polyline moves, the point goes to the same relative place:
//! A' + r(B' - A') + offset·N', N' the unit normal of the moved segment. Suits serpentine shapes.

use crate::geom::{Point, Vec2};
use crate::map::{Map, Timed};

/// A rest polyline and its moved copy (same number of vertices, at least 2).
///
/// ```
/// use warpmorph_core::{Map, Point, PolylineDeform};
/// let rest = vec![Point::new(0.0, 0.0), Point::new(10.0, 0.0)];
/// let moved = vec![Point::new(0.0, 5.0), Point::new(10.0, 5.0)];
/// let bend = PolylineDeform::new(rest, moved).unwrap();
/// let p = bend.apply(Point::new(4.0, 1.0)).unwrap();
/// assert!((p.x - 4.0).abs() < 1e-9 && (p.y - 6.0).abs() < 1e-9);
/// ```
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
    /// A vertex that is not finite.
    #[error("point {0} of the polyline is not finite")]
    NotFinite(usize),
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
        if let Some(i) = rest.iter().chain(&moved).position(|p| !p.is_finite()) {
            return Err(PolylineError::NotFinite(i % rest.len() + 1));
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
            let r = p.segment_fraction(w[0], w[1]);
            let foot = w[0] + d * r;
            let dist = p.distance(foot);
            if dist < best.3 {
                best = (k, r, (p - foot).dot(normal(d)), dist);
            }
        }
        (best.0, best.1, best.2)
    }

    /// Where segment `k`'s frame takes `p`: the same relative position along the moved
    /// segment (not clamped, so the frame continues past the segment's ends) and the same
    /// signed offset along its normal.
    fn through_segment(&self, k: usize, p: Point) -> Point {
        let (a, b) = (self.rest[k], self.rest[k + 1]);
        let d = b - a;
        let r = (p - a).dot(d) / d.dot(d);
        let offset = (p - (a + d * r)).dot(normal(d));
        let (ma, mb) = (self.moved[k], self.moved[k + 1]);
        let md = mb - ma;
        if md.length() == 0.0 {
            return ma;
        }
        ma + md * r + normal(md) * offset
    }

    /// The deformed position of `p`: the lecture's registration to the nearest segment (its
    /// relative position r and offset, carried to the moved segment), blended with the other
    /// segments whose distance is within twice the nearest one's, by weights
    /// (1 - (d_k - d_min) / d_min)², so the map is continuous across the joints (no crack or
    /// wedge where the nearest segment changes) and is the nearest segment's alone elsewhere.
    /// Beyond the polyline's ends the end segments' frames continue straight on.
    pub fn deform(&self, p: Point) -> Point {
        let n = self.rest.len() - 1;
        let mut dist = [0.0f64; 64];
        let mut dist_vec;
        let dist: &mut [f64] = if n <= 64 {
            &mut dist[..n]
        } else {
            dist_vec = vec![0.0; n];
            &mut dist_vec
        };
        for (k, w) in self.rest.windows(2).enumerate() {
            dist[k] = p.distance_to_segment(w[0], w[1]);
        }
        let dmin = dist.iter().copied().fold(f64::INFINITY, f64::min);
        let (mut sx, mut sy, mut sw) = (0.0, 0.0, 0.0);
        for (k, &dk) in dist.iter().enumerate() {
            let w = if dmin > 0.0 {
                let f = 1.0 - (dk - dmin) / dmin;
                if f > 0.0 {
                    f * f
                } else {
                    0.0
                }
            } else if dk == 0.0 {
                1.0
            } else {
                0.0
            };
            if w > 0.0 {
                let q = self.through_segment(k, p);
                sx += w * q.x;
                sy += w * q.y;
                sw += w;
            }
        }
        Point::new(sx / sw, sy / sw)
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
