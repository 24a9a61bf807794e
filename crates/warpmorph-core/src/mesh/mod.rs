//! Correspondences to a triangle mesh: spade's Delaunay triangulation, validated, one topology
//! shared by both point sets.

mod correspondence;

pub use correspondence::{
    border_points, border_points_in, Correspondence, CorrespondenceError, BORDER_NAMES,
};

use crate::geom::{orient, Orientation, Point};
use spade::{DelaunayTriangulation, Point2, Triangulation};
use std::collections::HashMap;

/// Why a set of points cannot be triangulated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MeshError {
    /// Fewer than three points.
    #[error("{count} point(s) given; a mesh needs at least 3")]
    TooFew {
        /// How many there were.
        count: usize,
    },
    /// A coordinate is NaN or infinite.
    #[error("point {index} is not finite")]
    NotFinite {
        /// Index of the point.
        index: usize,
    },
    /// A coordinate is too large for exact geometric predicates (beyond 2^201).
    #[error("point {index} lies too far out (coordinates beyond 3e60)")]
    TooFar {
        /// Index of the point.
        index: usize,
    },
    /// Two points share a position.
    #[error("points {first} and {second} have the same position")]
    SamePosition {
        /// Index of the first point.
        first: usize,
        /// Index of the second point.
        second: usize,
    },
    /// Every point lies on one line: no triangle has area.
    #[error("all {count} points lie on one line; a mesh needs points that span an area")]
    Collinear {
        /// How many points.
        count: usize,
    },
    /// The two point sets have different lengths.
    #[error("the two point sets have {a} and {b} points")]
    CountMismatch {
        /// Length of the first set.
        a: usize,
        /// Length of the second set.
        b: usize,
    },
    /// A triangle names a point that is not there.
    #[error("triangle {triangle:?} names a point beyond the {points} points")]
    Index {
        /// The triangle.
        triangle: [u32; 3],
        /// How many points there are.
        points: usize,
    },
}

/// Which point set of a correspondence an error is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PointSet {
    /// The first set (image A, or a warp's source).
    A,
    /// The second set (image B, or a warp's destination).
    B,
    /// Their mean (the morph's triangulation).
    Mean,
}

/// A mesh error and the point set it came from.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{set:?} points: {error}")]
pub struct SetError {
    /// The set that failed.
    pub set: PointSet,
    /// What is wrong with it.
    pub error: MeshError,
}

fn in_set<T>(set: PointSet, r: Result<T, MeshError>) -> Result<T, SetError> {
    r.map_err(|error| SetError { set, error })
}

/// Delaunay triangles of `points` (indices into `points`), each with positive signed area
/// (clockwise on screen), in spade's deterministic order.
pub fn delaunay(points: &[Point]) -> Result<Vec<[u32; 3]>, MeshError> {
    if points.len() < 3 {
        return Err(MeshError::TooFew {
            count: points.len(),
        });
    }
    if let Some(index) = points.iter().position(|p| !p.is_finite()) {
        return Err(MeshError::NotFinite { index });
    }
    let too_far = |v: f64| v.abs() > spade::MAX_ALLOWED_VALUE;
    if let Some(index) = points.iter().position(|p| too_far(p.x) || too_far(p.y)) {
        return Err(MeshError::TooFar { index });
    }
    // Spade refuses magnitudes below 2^-142; at image scales they are zero.
    let flush = |v: f64| {
        if v.abs() < spade::MIN_ALLOWED_VALUE {
            0.0
        } else {
            v
        }
    };
    let points: Vec<Point> = points
        .iter()
        .map(|p| Point::new(flush(p.x), flush(p.y)))
        .collect();
    let points = &points[..];
    let mut seen: HashMap<(u64, u64), usize> = HashMap::new();
    for (i, p) in points.iter().enumerate() {
        // +0.0 and -0.0 are one position.
        let key = ((p.x + 0.0).to_bits(), (p.y + 0.0).to_bits());
        if let Some(&first) = seen.get(&key) {
            return Err(MeshError::SamePosition { first, second: i });
        }
        seen.insert(key, i);
    }
    let verts: Vec<Point2<f64>> = points.iter().map(|p| Point2::new(p.x, p.y)).collect();
    let dt = DelaunayTriangulation::<Point2<f64>>::bulk_load_stable(verts)
        .expect("coordinates were checked against spade's limits");
    debug_assert_eq!(dt.num_vertices(), points.len());
    if dt.num_inner_faces() == 0 {
        return Err(MeshError::Collinear {
            count: points.len(),
        });
    }
    Ok(dt
        .inner_faces()
        .map(|f| {
            let [a, b, c] = f.vertices().map(|v| v.fix().index() as u32);
            let tri = [points[a as usize], points[b as usize], points[c as usize]];
            if orient(tri) == Orientation::Negative {
                [a, c, b]
            } else {
                [a, b, c]
            }
        })
        .collect())
}

/// Two corresponding point sets and one triangulation over their indices: the sets of one
/// length, every coordinate finite, every triangle's indices within the sets.
///
/// ```
/// use warpmorph_core::{Mesh, Point};
/// let a = vec![Point::new(0.0, 0.0), Point::new(8.0, 0.0), Point::new(0.0, 8.0), Point::new(8.0, 8.0)];
/// let b = vec![Point::new(1.0, 0.0), Point::new(8.0, 1.0), Point::new(0.0, 7.0), Point::new(7.0, 7.0)];
/// let m = Mesh::for_morph(a, b).unwrap();
/// assert_eq!(m.triangles().len(), 2);
/// assert_eq!(m.points_at(0.5)[0], Point::new(0.5, 0.0));
/// ```
#[derive(Clone, Debug)]
pub struct Mesh {
    pub(crate) points_a: Vec<Point>,
    pub(crate) points_b: Vec<Point>,
    pub(crate) triangles: Vec<[u32; 3]>,
}

impl Mesh {
    /// The mesh of point sets `a` and `b` (one length) and `triangles` over their indices, as
    /// given (no triangulation is made; see [`Mesh::for_morph`] and [`Mesh::for_warp`]).
    ///
    /// ```
    /// use warpmorph_core::geom::Point;
    /// use warpmorph_core::mesh::Mesh;
    /// let p = vec![Point::new(0.0, 0.0), Point::new(4.0, 0.0), Point::new(0.0, 4.0)];
    /// assert!(Mesh::new(p.clone(), p.clone(), vec![[0, 1, 2]]).is_ok());
    /// assert!(Mesh::new(p.clone(), p[..2].to_vec(), vec![[0, 1, 2]]).is_err());
    /// assert!(Mesh::new(p.clone(), p, vec![[0, 1, 3]]).is_err());
    /// ```
    pub fn new(
        points_a: Vec<Point>,
        points_b: Vec<Point>,
        triangles: Vec<[u32; 3]>,
    ) -> Result<Mesh, MeshError> {
        check_lengths(&points_a, &points_b)?;
        for set in [&points_a, &points_b] {
            if let Some(index) = set
                .iter()
                .position(|p| !(p.x.is_finite() && p.y.is_finite()))
            {
                return Err(MeshError::NotFinite { index });
            }
        }
        let n = points_a.len();
        if let Some(t) = triangles
            .iter()
            .find(|t| t.iter().any(|&i| i as usize >= n))
        {
            return Err(MeshError::Index {
                triangle: *t,
                points: n,
            });
        }
        Ok(Mesh {
            points_a,
            points_b,
            triangles,
        })
    }

    /// Positions in the first image (the source of a warp).
    pub fn points_a(&self) -> &[Point] {
        &self.points_a
    }

    /// Positions in the second image (the destination of a warp).
    pub fn points_b(&self) -> &[Point] {
        &self.points_b
    }

    /// Triangles, positively oriented in the set that was triangulated.
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// The two point sets and the triangles, taken out.
    pub fn into_parts(self) -> (Vec<Point>, Vec<Point>, Vec<[u32; 3]>) {
        (self.points_a, self.points_b, self.triangles)
    }

    /// The mesh with `points_b` replaced by `b` (of the same length).
    pub fn with_points_b(self, b: Vec<Point>) -> Result<Mesh, MeshError> {
        Mesh::new(self.points_a, b, self.triangles)
    }

    /// The morph mesh: Delaunay of the mean of the two sets, so the topology is the same at every t.
    /// Errors name the set that failed: A, B, or their mean.
    pub fn for_morph(a: Vec<Point>, b: Vec<Point>) -> Result<Mesh, SetError> {
        in_set(PointSet::A, check_lengths(&a, &b))?;
        in_set(PointSet::A, delaunay(&a))?;
        in_set(PointSet::B, delaunay(&b))?;
        let mean: Vec<Point> = a.iter().zip(&b).map(|(p, q)| p.midpoint(*q)).collect();
        let triangles = in_set(PointSet::Mean, delaunay(&mean))?;
        Ok(Mesh {
            points_a: a,
            points_b: b,
            triangles,
        })
    }

    /// The triangles shared by the segments of a multi-key morph: Delaunay of the mean of all
    /// the sets (one topology over every segment). Each set must be triangulable itself; the
    /// error's set is [`PointSet::Mean`] when only the mean fails.
    pub fn key_triangles(sets: &[Vec<Point>]) -> Result<Vec<[u32; 3]>, (usize, MeshError)> {
        let n = sets.first().map_or(0, Vec::len);
        for (i, s) in sets.iter().enumerate() {
            if s.len() != n {
                return Err((i, MeshError::CountMismatch { a: n, b: s.len() }));
            }
            delaunay(s).map_err(|e| (i, e))?;
        }
        let k = sets.len() as f64;
        let mean: Vec<Point> = (0..n)
            .map(|j| {
                let (x, y) = sets
                    .iter()
                    .fold((0.0, 0.0), |(x, y), s| (x + s[j].x, y + s[j].y));
                Point::new(x / k, y / k)
            })
            .collect();
        delaunay(&mean).map_err(|e| (sets.len(), e))
    }

    /// The warp mesh: Delaunay of the destination set `b`, which is what gets rasterised.
    /// Errors name the set that failed: A (source) or B (destination).
    pub fn for_warp(a: Vec<Point>, b: Vec<Point>) -> Result<Mesh, SetError> {
        in_set(PointSet::A, check_lengths(&a, &b))?;
        in_set(PointSet::A, delaunay(&a))?;
        let triangles = in_set(PointSet::B, delaunay(&b))?;
        Ok(Mesh {
            points_a: a,
            points_b: b,
            triangles,
        })
    }

    /// The in-between positions `(1 - s)·a + s·b`; exactly `a` at s = 0 and `b` at s = 1.
    pub fn points_at(&self, s: f64) -> Vec<Point> {
        self.points_a
            .iter()
            .zip(&self.points_b)
            .map(|(p, q)| p.lerp(*q, s))
            .collect()
    }

    /// Triangles whose orientation differs between the two sets, or that collapse in one of them:
    /// where the mesh folds over itself during the morph.
    pub fn fold_overs(&self) -> Vec<[u32; 3]> {
        self.triangles
            .iter()
            .copied()
            .filter(|t| {
                let get = |ps: &[Point]| t.map(|i| ps[i as usize]);
                let (oa, ob) = (orient(get(&self.points_a)), orient(get(&self.points_b)));
                oa != ob || oa == Orientation::Degenerate
            })
            .collect()
    }
}

fn check_lengths(a: &[Point], b: &[Point]) -> Result<(), MeshError> {
    if a.len() != b.len() {
        return Err(MeshError::CountMismatch {
            a: a.len(),
            b: b.len(),
        });
    }
    Ok(())
}

/// A triangle mesh morphs piecewise affinely: at time t both images are drawn through the mesh
/// at [`Mesh::points_at`], A reading at `points_a` and B at `points_b`, in one pass.
impl crate::morph::MorphGeometry for Mesh {
    fn kind(&self) -> &'static str {
        "triangles"
    }

    fn plan(
        &self,
        t: f64,
        _size: (u32, u32),
        _need: crate::morph::Need,
    ) -> Result<crate::raster::PairPlan<'_>, crate::map::MapError> {
        use std::borrow::Cow;
        Ok(crate::raster::PairPlan::Shared {
            dst: Cow::Owned(self.points_at(t)),
            triangles: Cow::Borrowed(&self.triangles),
            lattice: None,
            src_a: Cow::Borrowed(&self.points_a),
            src_b: Cow::Borrowed(&self.points_b),
        })
    }

    /// The ends are the inputs themselves when the mesh holds the frame's corners (as with
    /// border points): drawn through a mesh that folds over, the identity would leave the folded
    /// triangles' gaps.
    fn ends_are_inputs(&self, (w, h): (u32, u32)) -> (bool, bool) {
        let (w, h) = (w as f64 - 1.0, h as f64 - 1.0);
        let framed = |pts: &[Point]| {
            [(0.0, 0.0), (w, 0.0), (w, h), (0.0, h)]
                .iter()
                .all(|&(x, y)| pts.contains(&Point::new(x, y)))
        };
        (framed(&self.points_a), framed(&self.points_b))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_with_centre_gives_four_positive_triangles() {
        let p = vec![
            Point::new(0.0, 0.0),
            Point::new(10.0, 0.0),
            Point::new(10.0, 10.0),
            Point::new(0.0, 10.0),
            Point::new(5.0, 5.0),
        ];
        let t = delaunay(&p).unwrap();
        assert_eq!(t.len(), 4);
        for tri in t {
            assert_eq!(orient(tri.map(|i| p[i as usize])), Orientation::Positive);
        }
    }

    #[test]
    fn bad_sets_are_named() {
        let l = |v: &[(f64, f64)]| v.iter().map(|&(x, y)| Point::new(x, y)).collect::<Vec<_>>();
        assert_eq!(
            delaunay(&l(&[(0., 0.), (1., 1.)])),
            Err(MeshError::TooFew { count: 2 })
        );
        assert_eq!(
            delaunay(&l(&[(0., 0.), (1., 1.), (2., 2.), (3., 3.)])),
            Err(MeshError::Collinear { count: 4 })
        );
        assert_eq!(
            delaunay(&l(&[(0., 0.), (1., 0.), (0., 1.), (1., 0.)])),
            Err(MeshError::SamePosition {
                first: 1,
                second: 3
            })
        );
        assert_eq!(
            delaunay(&l(&[(0., 0.), (f64::NAN, 0.), (0., 1.)])),
            Err(MeshError::NotFinite { index: 1 })
        );
    }

    #[test]
    fn a_swapped_pair_is_a_fold_over() {
        let a = vec![
            Point::new(0.0, 0.0),
            Point::new(10.0, 0.0),
            Point::new(0.0, 10.0),
            Point::new(10.0, 10.0),
        ];
        let mut b = a.clone();
        b.swap(1, 2);
        let m = Mesh::for_warp(a.clone(), a.clone()).unwrap();
        assert!(m.fold_overs().is_empty());
        let m = Mesh { points_b: b, ..m };
        assert!(!m.fold_overs().is_empty());
    }
}
