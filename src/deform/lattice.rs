//! 2D grid (lattice) deformation: a point is located in its cell of the rest grid, and mapped by
//! bilinear interpolation of the moved cell's corners (the lecture's E = (1-u)A' + uB',
//! F = (1-u)C' + uD', P' = (1-v)F + vE).

use crate::geom::Point;
use crate::io::grid::Grid;

/// A rest grid and its moved copy.
#[derive(Clone, Debug)]
pub struct Lattice {
    rest: Grid,
    moved: Grid,
}

/// A point the lattice cannot place.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("point ({x}, {y}) lies outside every cell of the rest lattice")]
pub struct OutsideLattice {
    /// Its x.
    pub x: f64,
    /// Its y.
    pub y: f64,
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
        if det.abs() < 1e-300 {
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

impl Lattice {
    /// A lattice from its rest and moved grids (of one size: checked by the caller's reader).
    pub fn new(rest: Grid, moved: Grid) -> Lattice {
        assert_eq!((rest.cols, rest.rows), (moved.cols, moved.rows));
        Lattice { rest, moved }
    }

    /// Whether the moved grid equals the rest grid.
    pub fn is_identity(&self) -> bool {
        self.rest == self.moved
    }

    /// The rest grid.
    pub fn rest(&self) -> &Grid {
        &self.rest
    }

    /// The lattice a fraction `t` of the way from rest to moved.
    pub fn at(&self, t: f64) -> Lattice {
        let mut moved = self.rest.clone();
        for (m, (r, q)) in moved
            .points
            .iter_mut()
            .zip(self.rest.points.iter().zip(&self.moved.points))
        {
            *m = r.lerp(*q, t);
        }
        Lattice {
            rest: self.rest.clone(),
            moved,
        }
    }

    /// The cell (i, j) of the rest grid holding `p`, with p's (u, v) in it.
    pub fn locate(&self, p: Point) -> Option<(usize, usize, f64, f64)> {
        let g = &self.rest;
        for j in 0..g.rows - 1 {
            for i in 0..g.cols - 1 {
                let (a, b, c, d) = (
                    g.at(i, j),
                    g.at(i + 1, j),
                    g.at(i, j + 1),
                    g.at(i + 1, j + 1),
                );
                // Cheap rejection by bounding box.
                let (x0, x1) = (
                    a.x.min(b.x).min(c.x).min(d.x),
                    a.x.max(b.x).max(c.x).max(d.x),
                );
                let (y0, y1) = (
                    a.y.min(b.y).min(c.y).min(d.y),
                    a.y.max(b.y).max(c.y).max(d.y),
                );
                if p.x < x0 - 1e-9 || p.x > x1 + 1e-9 || p.y < y0 - 1e-9 || p.y > y1 + 1e-9 {
                    continue;
                }
                if let Some((u, v)) = inverse_bilinear(p, a, b, c, d) {
                    return Some((i, j, u, v));
                }
            }
        }
        None
    }

    /// The deformed position of `p`.
    pub fn apply(&self, p: Point) -> Result<Point, OutsideLattice> {
        let (i, j, u, v) = self.locate(p).ok_or(OutsideLattice { x: p.x, y: p.y })?;
        let m = &self.moved;
        let top = m.at(i, j).lerp(m.at(i + 1, j), u);
        let bottom = m.at(i, j + 1).lerp(m.at(i + 1, j + 1), u);
        Ok(top.lerp(bottom, v))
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
        let l = Lattice::new(rest, moved);
        let p = l.apply(Point::new(5.7, 11.6)).unwrap();
        let comb = |p: Point, wp: f64, q: Point, wq: f64| {
            Point::new(wp * p.x + wq * q.x, wp * p.y + wq * q.y)
        };
        let e = comb(a2, 0.3, b2, 0.7);
        let f = comb(c2, 0.3, d2, 0.7);
        let want = comb(f, 0.4, e, 0.6);
        assert!(p.distance(want) < 1e-12, "{p:?} vs {want:?}");
        // And the undisplaced lattice is the identity.
        let same = Lattice::new(l.rest().clone(), l.rest().clone());
        assert!(
            same.apply(Point::new(5.7, 11.6))
                .unwrap()
                .distance(Point::new(5.7, 11.6))
                < 1e-12
        );
    }

    #[test]
    fn skewed_rest_cells_are_inverted_and_outside_points_refused() {
        let mut rest = Grid::regular(101, 101, 3, 3);
        rest.points[4] += Vec2::new(12.0, -7.0);
        let mut moved = rest.clone();
        for p in &mut moved.points {
            *p += Vec2::new(3.0, 4.0);
        }
        let l = Lattice::new(rest, moved);
        for q in [
            Point::new(10.0, 20.0),
            Point::new(62.0, 43.0),
            Point::new(99.0, 99.0),
        ] {
            assert!(l.apply(q).unwrap().distance(q + Vec2::new(3.0, 4.0)) < 1e-9);
        }
        assert_eq!(
            l.apply(Point::new(120.0, 5.0)),
            Err(OutsideLattice { x: 120.0, y: 5.0 })
        );
    }
}
