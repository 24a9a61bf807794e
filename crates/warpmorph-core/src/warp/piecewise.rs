//! The piecewise-affine map of a triangle mesh: inside each source triangle, the affine map that
//! sends it onto its destination triangle.

use crate::geom::{barycentric, Point};
use crate::map::{Map, MapError, Plan, PlanRequest, Timed};
use crate::mesh::Mesh;
use std::sync::OnceLock;

/// A piecewise-affine warp from `mesh.points_a` (source) to `mesh.points_b` (destination).
///
/// ```
/// use warpmorph_core::{Map, Mesh, PiecewiseAffine, Point};
/// let from = vec![Point::new(0.0, 0.0), Point::new(10.0, 0.0), Point::new(0.0, 10.0)];
/// let to = vec![Point::new(0.0, 0.0), Point::new(20.0, 0.0), Point::new(0.0, 10.0)];
/// let warp = PiecewiseAffine::new(Mesh::for_warp(from, to).unwrap());
/// let p = warp.apply(Point::new(2.0, 2.0)).unwrap();
/// assert!(p.distance(Point::new(4.0, 2.0)) < 1e-12);
/// ```
#[derive(Clone, Debug)]
pub struct PiecewiseAffine {
    mesh: Mesh,
    locator: OnceLock<Locator>,
}

/// Source triangles bucketed by their bounding boxes on a regular grid, for locating points.
#[derive(Clone, Debug)]
struct Locator {
    origin: Point,
    cell: f64,
    dims: (usize, usize),
    buckets: Vec<Vec<u32>>,
}

impl Locator {
    fn new(points: &[Point], triangles: &[[u32; 3]]) -> Locator {
        let (mut lo, mut hi) = (
            Point::new(f64::INFINITY, f64::INFINITY),
            Point::new(f64::NEG_INFINITY, f64::NEG_INFINITY),
        );
        for p in points {
            lo = Point::new(lo.x.min(p.x), lo.y.min(p.y));
            hi = Point::new(hi.x.max(p.x), hi.y.max(p.y));
        }
        let side = (triangles.len() as f64).sqrt().ceil().clamp(1.0, 1024.0) as usize;
        let cell = ((hi.x - lo.x).max(hi.y - lo.y) / side as f64).max(1e-300);
        let dims = (side, side);
        let mut loc = Locator {
            origin: lo,
            cell,
            dims,
            buckets: vec![Vec::new(); side * side],
        };
        for (k, t) in triangles.iter().enumerate() {
            let v = t.map(|i| points[i as usize]);
            let (bl, bh) = (
                Point::new(
                    v[0].x.min(v[1].x).min(v[2].x),
                    v[0].y.min(v[1].y).min(v[2].y),
                ),
                Point::new(
                    v[0].x.max(v[1].x).max(v[2].x),
                    v[0].y.max(v[1].y).max(v[2].y),
                ),
            );
            let (i0, j0) = loc.bucket(bl);
            let (i1, j1) = loc.bucket(bh);
            for j in j0..=j1 {
                for i in i0..=i1 {
                    loc.buckets[j * side + i].push(k as u32);
                }
            }
        }
        loc
    }

    fn bucket(&self, p: Point) -> (usize, usize) {
        let f = |v: f64, o: f64, n: usize| {
            let k = ((v - o) / self.cell).floor();
            if k.is_nan() || k < 0.0 {
                0
            } else {
                (k as usize).min(n - 1)
            }
        };
        (
            f(p.x, self.origin.x, self.dims.0),
            f(p.y, self.origin.y, self.dims.1),
        )
    }
}

impl PiecewiseAffine {
    /// The warp of a mesh whose `points_a` are source and `points_b` destination positions.
    pub fn new(mesh: Mesh) -> Self {
        PiecewiseAffine {
            mesh,
            locator: OnceLock::new(),
        }
    }

    /// The mesh.
    pub fn mesh(&self) -> &Mesh {
        &self.mesh
    }
}

impl Map for PiecewiseAffine {
    /// The destination of `p` through the source triangle holding it (the first of several,
    /// where the mesh folds); `None` outside the mesh.
    fn apply(&self, p: Point) -> Option<Point> {
        let m = &self.mesh;
        let loc = self
            .locator
            .get_or_init(|| Locator::new(&m.points_a, &m.triangles));
        if !p.is_finite() {
            return None;
        }
        if p.x < loc.origin.x || p.y < loc.origin.y {
            return None;
        }
        let (i, j) = loc.bucket(p);
        const SLACK: f64 = -1e-12;
        for &k in &loc.buckets[j * loc.dims.0 + i] {
            let t = m.triangles[k as usize];
            let Some(l) = barycentric(t.map(|v| m.points_a[v as usize]), p) else {
                continue;
            };
            if l.iter().all(|&w| w >= SLACK) {
                let d = t.map(|v| m.points_b[v as usize]);
                return Some(Point::new(
                    l[0] * d[0].x + l[1] * d[1].x + l[2] * d[2].x,
                    l[0] * d[0].y + l[1] * d[1].y + l[2] * d[2].y,
                ));
            }
        }
        None
    }
    fn kind(&self) -> &'static str {
        "triangles"
    }
    fn domain(&self) -> &'static str {
        "the triangle mesh of the source points"
    }
    fn is_identity(&self) -> bool {
        self.mesh.points_a == self.mesh.points_b
    }
    /// The mesh itself: exact.
    fn plan(&self, _request: &PlanRequest) -> Result<Plan, MapError> {
        Ok(Plan {
            dst: self.mesh.points_b.clone(),
            src: self.mesh.points_a.clone(),
            triangles: self.mesh.triangles.clone(),
            lattice: None,
        })
    }
}

impl Timed for PiecewiseAffine {
    type Output = PiecewiseAffine;
    /// The warp a fraction `t` of the way: destination points `(1 - t)·a + t·b`, so t = 0 is the
    /// identity and t = 1 the whole warp.
    fn at(&self, t: f64) -> PiecewiseAffine {
        PiecewiseAffine::new(Mesh {
            points_b: self.mesh.points_at(t),
            ..self.mesh.clone()
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_go_to_the_same_place_in_their_destination_triangle() {
        let src = vec![
            Point::new(0.0, 0.0),
            Point::new(10.0, 0.0),
            Point::new(0.0, 10.0),
            Point::new(10.0, 10.0),
            Point::new(4.0, 5.0),
        ];
        let dst: Vec<Point> = src
            .iter()
            .map(|p| Point::new(p.x * 2.0 + 1.0, p.y + 0.5 * p.x))
            .collect();
        let w = PiecewiseAffine::new(Mesh::for_warp(src.clone(), dst.clone()).unwrap());
        for (s, d) in src.iter().zip(&dst) {
            assert!(w.apply(*s).unwrap().distance(*d) < 1e-9);
        }
        let q = w.apply(Point::new(7.0, 3.0)).unwrap();
        assert!(q.distance(Point::new(15.0, 6.5)) < 1e-9, "{q:?}");
        assert_eq!(w.apply(Point::new(11.0, 3.0)), None);
        assert!(w.at(0.0).is_identity());
    }
}
