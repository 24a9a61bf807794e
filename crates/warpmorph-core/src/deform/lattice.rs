//! 2D grid (lattice) deformation: a point is located in its cell of the rest grid, and mapped by
//! bilinear interpolation of the moved cell's corners (the lecture's E = (1-u)A' + uB',
//! F = (1-u)C' + uD', P' = (1-v)F + vE).

use crate::geom::{Grid, InvalidGrid, Point};
use crate::map::{Map, Timed};

/// What a point no rest cell holds lies outside of.
pub const OUTSIDE_LATTICE: &str = "every cell of the rest lattice";

/// A rest grid and its moved copy, with an index of the rest cells for locating points.
///
/// ```
/// use warpmorph_core::{Grid, Lattice, Map, Point};
/// // The lecture's 2D grid example: P = (5.7, 11.6) in a cell of the rest grid.
/// let rest = Grid::regular(21, 21, 2, 2).unwrap();
/// let moved = rest.map_points(|p| Point::new(p.x + 0.5 * p.y, p.y)).unwrap();
/// let l = Lattice::new(rest, moved).unwrap();
/// let q = l.apply(Point::new(5.7, 11.6)).unwrap();
/// assert!((q.x - 11.5).abs() < 1e-12 && (q.y - 11.6).abs() < 1e-12);
/// ```
#[derive(Clone, Debug)]
pub struct Lattice {
    rest: Grid,
    moved: Grid,
    index: CellIndex,
}

/// Rest cells bucketed on a regular grid of their bounding boxes, so a point is tested only
/// against the cells whose box could hold it.
#[derive(Clone, Debug)]
struct CellIndex {
    origin: Point,
    size: (f64, f64),
    dims: (usize, usize),
    /// Cells (column, row) per bucket.
    buckets: Vec<Vec<(u32, u32)>>,
}

/// (u, v) of `p` in the quad a (0,0), b (1,0), c (0,1), d (1,1) by inverse bilinear
/// interpolation; `None` when p is outside it (with a small tolerance).
fn inverse_bilinear(p: Point, a: Point, b: Point, c: Point, d: Point) -> Option<(f64, f64)> {
    // p = a + u(b - a) + v(c - a) + uv(a - b - c + d). Newton from the centre converges in a few
    // steps for convex cells; axis-aligned cells are solved exactly in the first.
    let (mut u, mut v) = (0.5, 0.5);
    let e = (a - b) + (d - c);
    for _ in 0..20 {
        let q = a + (b - a) * u + (c - a) * v + e * (u * v);
        let r = p - q;
        // Jacobian columns: dq/du = (b - a) + e v, dq/dv = (c - a) + e u.
        let ju = (b - a) + e * v;
        let jv = (c - a) + e * u;
        let det = ju.cross(jv);
        if det.abs() < 1e-300 || !det.is_finite() {
            return None;
        }
        let du = r.cross(jv) / det;
        let dv = ju.cross(r) / det;
        u += du;
        v += dv;
        if du.abs() < 1e-14 && dv.abs() < 1e-14 {
            break;
        }
    }
    let tol = 1e-9;
    ((-tol..=1.0 + tol).contains(&u) && (-tol..=1.0 + tol).contains(&v))
        .then(|| (u.clamp(0.0, 1.0), v.clamp(0.0, 1.0)))
}

fn cell_corners(g: &Grid, i: usize, j: usize) -> [Point; 4] {
    [
        g.at(i, j),
        g.at(i + 1, j),
        g.at(i, j + 1),
        g.at(i + 1, j + 1),
    ]
}

fn bbox(c: &[Point; 4]) -> (Point, Point) {
    let lo = Point::new(
        c.iter().map(|p| p.x).fold(f64::INFINITY, f64::min),
        c.iter().map(|p| p.y).fold(f64::INFINITY, f64::min),
    );
    let hi = Point::new(
        c.iter().map(|p| p.x).fold(f64::NEG_INFINITY, f64::max),
        c.iter().map(|p| p.y).fold(f64::NEG_INFINITY, f64::max),
    );
    (lo, hi)
}

impl CellIndex {
    fn new(g: &Grid) -> CellIndex {
        let cells = (g.cols() - 1) * (g.rows() - 1);
        let boxes: Vec<(Point, Point)> = (0..g.rows() - 1)
            .flat_map(|j| (0..g.cols() - 1).map(move |i| (i, j)))
            .map(|(i, j)| bbox(&cell_corners(g, i, j)))
            .collect();
        let lo = Point::new(
            boxes.iter().map(|b| b.0.x).fold(f64::INFINITY, f64::min),
            boxes.iter().map(|b| b.0.y).fold(f64::INFINITY, f64::min),
        );
        let hi = Point::new(
            boxes
                .iter()
                .map(|b| b.1.x)
                .fold(f64::NEG_INFINITY, f64::max),
            boxes
                .iter()
                .map(|b| b.1.y)
                .fold(f64::NEG_INFINITY, f64::max),
        );
        let side = (cells as f64).sqrt().ceil().clamp(1.0, 512.0) as usize;
        let size = (
            ((hi.x - lo.x) / side as f64).max(1e-300),
            ((hi.y - lo.y) / side as f64).max(1e-300),
        );
        let mut index = CellIndex {
            origin: lo,
            size,
            dims: (side, side),
            buckets: vec![Vec::new(); side * side],
        };
        for (k, (blo, bhi)) in boxes.iter().enumerate() {
            let (i0, j0) = index.bucket(*blo);
            let (i1, j1) = index.bucket(*bhi);
            let (i, j) = ((k % (g.cols() - 1)) as u32, (k / (g.cols() - 1)) as u32);
            for bj in j0..=j1 {
                for bi in i0..=i1 {
                    index.buckets[bj * side + bi].push((i, j));
                }
            }
        }
        index
    }

    fn bucket(&self, p: Point) -> (usize, usize) {
        let f = |v: f64, o: f64, s: f64, n: usize| {
            let k = ((v - o) / s).floor();
            if k.is_nan() || k < 0.0 {
                0
            } else {
                (k as usize).min(n - 1)
            }
        };
        (
            f(p.x, self.origin.x, self.size.0, self.dims.0),
            f(p.y, self.origin.y, self.size.1, self.dims.1),
        )
    }
}

impl Lattice {
    /// A lattice from its rest and moved grids (of one size).
    ///
    /// ```
    /// use warpmorph_core::deform::Lattice;
    /// use warpmorph_core::geom::{Grid, Point};
    /// use warpmorph_core::map::Map;
    /// let rest = Grid::regular(11, 11, 2, 2).unwrap();
    /// let moved = rest.map_points(|p| Point::new(2.0 * p.x, p.y)).unwrap();
    /// let lattice = Lattice::new(rest.clone(), moved).unwrap();
    /// assert_eq!(lattice.apply(Point::new(5.0, 5.0)), Some(Point::new(10.0, 5.0)));
    /// assert!(Lattice::new(rest, Grid::regular(11, 11, 3, 3).unwrap()).is_err());
    /// ```
    pub fn new(rest: Grid, moved: Grid) -> Result<Lattice, InvalidGrid> {
        rest.check_same_size(&moved)?;
        let index = CellIndex::new(&rest);
        Ok(Lattice { rest, moved, index })
    }

    /// The rest grid.
    pub fn rest(&self) -> &Grid {
        &self.rest
    }

    /// The moved grid.
    pub fn moved(&self) -> &Grid {
        &self.moved
    }

    /// The cell (i, j) of the rest grid holding `p`, with p's (u, v) in it; of several, the
    /// first in row order.
    pub fn locate(&self, p: Point) -> Option<(usize, usize, f64, f64)> {
        if !p.is_finite() {
            return None;
        }
        let (bi, bj) = self.index.bucket(p);
        let mut best: Option<(usize, usize, f64, f64)> = None;
        for &(i, j) in &self.index.buckets[bj * self.index.dims.0 + bi] {
            let (i, j) = (i as usize, j as usize);
            if best.is_some_and(|b| (b.1, b.0) < (j, i)) {
                continue;
            }
            let c = cell_corners(&self.rest, i, j);
            let (lo, hi) = bbox(&c);
            if p.x < lo.x - 1e-9 || p.x > hi.x + 1e-9 || p.y < lo.y - 1e-9 || p.y > hi.y + 1e-9 {
                continue;
            }
            if let Some((u, v)) = inverse_bilinear(p, c[0], c[1], c[2], c[3]) {
                best = Some((i, j, u, v));
            }
        }
        best
    }
}

impl Map for Lattice {
    fn apply(&self, p: Point) -> Option<Point> {
        let (i, j, u, v) = self.locate(p)?;
        let m = &self.moved;
        let top = m.at(i, j).lerp(m.at(i + 1, j), u);
        let bottom = m.at(i, j + 1).lerp(m.at(i + 1, j + 1), u);
        Some(top.lerp(bottom, v))
    }
    fn kind(&self) -> &'static str {
        "lattice"
    }
    fn domain(&self) -> &'static str {
        OUTSIDE_LATTICE
    }
    fn is_identity(&self) -> bool {
        self.rest == self.moved
    }
}

impl Timed for Lattice {
    type Output = Lattice;
    /// The lattice a fraction `t` of the way from rest to moved.
    fn at(&self, t: f64) -> Lattice {
        Lattice {
            rest: self.rest.clone(),
            moved: self.rest.lerp_same(&self.moved, t),
            index: self.index.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Vec2;

    /// The lecture's worked example: A=(5,12), B=(6,12), C=(5,11), D=(6,11), P=(5.7,11.6) gives
    /// E = 0.3A' + 0.7B', F = 0.3C' + 0.7D', P' = 0.4F + 0.6E.
    #[test]
    fn the_lectures_grid_example_comes_out_exactly() {
        let (a, b, c, d) = (
            Point::new(5.0, 12.0),
            Point::new(6.0, 12.0),
            Point::new(5.0, 11.0),
            Point::new(6.0, 11.0),
        );
        // Grid rows run from C D (y = 11) to A B (y = 12).
        let rest = Grid {
            cols: 2,
            rows: 2,
            points: vec![c, d, a, b],
        };
        let (a2, b2, c2, d2) = (
            Point::new(4.5, 12.8),
            Point::new(6.9, 12.2),
            Point::new(5.2, 10.6),
            Point::new(6.4, 11.3),
        );
        let moved = Grid {
            cols: 2,
            rows: 2,
            points: vec![c2, d2, a2, b2],
        };
        let l = Lattice::new(rest, moved).unwrap();
        let p = l.apply(Point::new(5.7, 11.6)).unwrap();
        let comb = |p: Point, wp: f64, q: Point, wq: f64| {
            Point::new(wp * p.x + wq * q.x, wp * p.y + wq * q.y)
        };
        let e = comb(a2, 0.3, b2, 0.7);
        let f = comb(c2, 0.3, d2, 0.7);
        let want = comb(f, 0.4, e, 0.6);
        assert!(p.distance(want) < 1e-12, "{p:?} vs {want:?}");
        // And the undisplaced lattice is the identity.
        let same = Lattice::new(l.rest().clone(), l.rest().clone()).unwrap();
        assert!(
            same.apply(Point::new(5.7, 11.6))
                .unwrap()
                .distance(Point::new(5.7, 11.6))
                < 1e-12
        );
    }

    #[test]
    fn skewed_rest_cells_are_inverted_and_outside_points_refused() {
        let mut rest = Grid::regular(101, 101, 3, 3).unwrap();
        rest.points[4] += Vec2::new(12.0, -7.0);
        let mut moved = rest.clone();
        for p in &mut moved.points {
            *p += Vec2::new(3.0, 4.0);
        }
        let l = Lattice::new(rest, moved).unwrap();
        for q in [
            Point::new(10.0, 20.0),
            Point::new(62.0, 43.0),
            Point::new(99.0, 99.0),
        ] {
            assert!(l.apply(q).unwrap().distance(q + Vec2::new(3.0, 4.0)) < 1e-9);
        }
        assert_eq!(l.apply(Point::new(120.0, 5.0)), None);
        assert_eq!(
            l.at(0.0).apply(Point::new(62.0, 43.0)),
            Some(Point::new(62.0, 43.0))
        );
    }

    #[test]
    fn the_index_finds_the_cell_a_linear_scan_finds() {
        let mut g = Grid::regular(300, 200, 12, 9).unwrap();
        let mut rng = crate::testutil::Lcg::new(2);
        for p in g.points.iter_mut() {
            *p += Vec2::new(rng.unit() * 6.0 - 3.0, rng.unit() * 6.0 - 3.0);
        }
        let l = Lattice::new(g.clone(), g.clone()).unwrap();
        for _ in 0..2000 {
            let p = Point::new(rng.unit() * 320.0 - 10.0, rng.unit() * 220.0 - 10.0);
            let scan = (0..g.rows - 1)
                .flat_map(|j| (0..g.cols - 1).map(move |i| (i, j)))
                .find_map(|(i, j)| {
                    let c = cell_corners(&g, i, j);
                    let (lo, hi) = bbox(&c);
                    if p.x < lo.x - 1e-9
                        || p.x > hi.x + 1e-9
                        || p.y < lo.y - 1e-9
                        || p.y > hi.y + 1e-9
                    {
                        return None;
                    }
                    inverse_bilinear(p, c[0], c[1], c[2], c[3]).map(|(u, v)| (i, j, u, v))
                });
            assert_eq!(l.locate(p), scan, "{p:?}");
        }
    }
}
