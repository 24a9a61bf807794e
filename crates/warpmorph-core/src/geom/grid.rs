//! Regular structures: a control grid of points, the triangulation of a regular lattice of nodes,
//! and the node positions along one axis.

use super::Point;

/// A control grid of `cols` x `rows` points, row-major (top row first, left to right): at
/// least 2 x 2 points, all finite.
///
/// ```
/// use warpmorph_core::{Grid, Point};
/// let g = Grid::regular(101, 51, 3, 2).unwrap();
/// assert_eq!((g.cols(), g.rows()), (3, 2));
/// assert_eq!(g.at(2, 1), Point::new(100.0, 50.0));
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    pub(crate) cols: usize,
    pub(crate) rows: usize,
    pub(crate) points: Vec<Point>,
}

/// Why points do not make a grid.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum InvalidGrid {
    /// Fewer than 2 points a side.
    #[error("a grid of {cols} x {rows} points: a grid needs at least 2 x 2")]
    TooSmall {
        /// Points per row.
        cols: usize,
        /// Rows.
        rows: usize,
    },
    /// A point count that is not columns times rows.
    #[error("a grid of {cols} x {rows} needs {} points, found {found}", cols * rows)]
    Count {
        /// Points per row.
        cols: usize,
        /// Rows.
        rows: usize,
        /// Points given.
        found: usize,
    },
    /// A coordinate that is not a finite number.
    #[error("grid point {index} is not finite ({x}, {y})")]
    NotFinite {
        /// Its index, row by row.
        index: usize,
        /// Its x.
        x: f64,
        /// Its y.
        y: f64,
    },
    /// Two grids of different sizes where one size is needed.
    #[error("grids of {}x{} and {}x{} points: they need one size", .a.0, .a.1, .b.0, .b.1)]
    Sizes {
        /// The first's columns and rows.
        a: (usize, usize),
        /// The second's.
        b: (usize, usize),
    },
}

impl Grid {
    /// The grid of `cols` x `rows` `points`, row by row.
    ///
    /// ```
    /// use warpmorph_core::geom::{Grid, Point};
    /// let p = |x, y| Point::new(x, y);
    /// let g = Grid::new(2, 2, vec![p(0.0, 0.0), p(9.0, 0.0), p(0.0, 9.0), p(9.0, 9.0)]).unwrap();
    /// assert_eq!(g.at(1, 1), p(9.0, 9.0));
    /// assert!(Grid::new(2, 2, vec![p(0.0, 0.0)]).is_err());
    /// assert!(Grid::new(2, 1, vec![p(0.0, 0.0), p(1.0, 0.0)]).is_err());
    /// assert!(Grid::new(2, 2, vec![p(f64::NAN, 0.0), p(9.0, 0.0), p(0.0, 9.0), p(9.0, 9.0)]).is_err());
    /// ```
    pub fn new(cols: usize, rows: usize, points: Vec<Point>) -> Result<Grid, InvalidGrid> {
        if cols < 2 || rows < 2 {
            return Err(InvalidGrid::TooSmall { cols, rows });
        }
        if cols.checked_mul(rows) != Some(points.len()) {
            return Err(InvalidGrid::Count {
                cols,
                rows,
                found: points.len(),
            });
        }
        if let Some((index, p)) = points
            .iter()
            .enumerate()
            .find(|(_, p)| !(p.x.is_finite() && p.y.is_finite()))
        {
            return Err(InvalidGrid::NotFinite {
                index,
                x: p.x,
                y: p.y,
            });
        }
        Ok(Grid { cols, rows, points })
    }

    /// The regular grid of `cols` x `rows` points over a `width` x `height` image: corners at
    /// the corner pixel centres.
    ///
    /// ```
    /// use warpmorph_core::geom::{Grid, Point};
    /// let g = Grid::regular(11, 5, 3, 2).unwrap();
    /// assert_eq!(g.at(1, 1), Point::new(5.0, 4.0));
    /// assert!(Grid::regular(11, 5, 1, 2).is_err());
    /// ```
    pub fn regular(width: u32, height: u32, cols: usize, rows: usize) -> Result<Grid, InvalidGrid> {
        if cols < 2 || rows < 2 {
            return Err(InvalidGrid::TooSmall { cols, rows });
        }
        let (w, h) = (
            width.saturating_sub(1) as f64,
            height.saturating_sub(1) as f64,
        );
        let points = (0..rows)
            .flat_map(|j| {
                (0..cols).map(move |i| {
                    Point::new(
                        w * i as f64 / (cols - 1) as f64,
                        h * j as f64 / (rows - 1) as f64,
                    )
                })
            })
            .collect();
        Ok(Grid { cols, rows, points })
    }

    /// Points per row.
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Rows.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// The points, row by row.
    pub fn points(&self) -> &[Point] {
        &self.points
    }

    /// The points, row by row, taken out.
    pub fn into_points(self) -> Vec<Point> {
        self.points
    }

    /// The grid with every point moved by `f` (refused if a moved point is not finite).
    pub fn map_points(&self, f: impl Fn(Point) -> Point) -> Result<Grid, InvalidGrid> {
        Grid::new(
            self.cols,
            self.rows,
            self.points.iter().map(|&p| f(p)).collect(),
        )
    }

    /// The point in column `i`, row `j` (panics outside the grid, as indexing does).
    pub fn at(&self, i: usize, j: usize) -> Point {
        self.points[j * self.cols + i]
    }

    /// Whether the grid's outer points lie on the outer pixel centres of a `w` x `h` image (so a
    /// warp through it covers the whole frame).
    pub fn on_border(&self, w: u32, h: u32) -> bool {
        let (r, b) = (w.saturating_sub(1) as f64, h.saturating_sub(1) as f64);
        (0..self.rows).all(|j| self.at(0, j).x == 0.0 && self.at(self.cols - 1, j).x == r)
            && (0..self.cols).all(|i| self.at(i, 0).y == 0.0 && self.at(i, self.rows - 1).y == b)
    }

    /// Whether `other` has this grid's columns and rows.
    pub fn same_size(&self, other: &Grid) -> bool {
        (self.cols, self.rows) == (other.cols, other.rows)
    }

    /// Refuses `other` unless it has this grid's columns and rows.
    pub fn check_same_size(&self, other: &Grid) -> Result<(), InvalidGrid> {
        if self.same_size(other) {
            Ok(())
        } else {
            Err(InvalidGrid::Sizes {
                a: (self.cols, self.rows),
                b: (other.cols, other.rows),
            })
        }
    }

    /// The grid a fraction `t` of the way to `other` (of the same size), point by point; exactly
    /// `self` at t = 0 and `other` at t = 1.
    ///
    /// ```
    /// use warpmorph_core::geom::Grid;
    /// let (a, b) = (Grid::regular(11, 11, 2, 2).unwrap(), Grid::regular(21, 11, 2, 2).unwrap());
    /// assert_eq!(a.lerp(&b, 0.5).unwrap().at(1, 0).x, 15.0);
    /// assert!(a.lerp(&Grid::regular(11, 11, 3, 2).unwrap(), 0.5).is_err());
    /// ```
    pub fn lerp(&self, other: &Grid, t: f64) -> Result<Grid, InvalidGrid> {
        self.check_same_size(other)?;
        Ok(self.lerp_same(other, t))
    }

    /// [`Grid::lerp`] of grids known to be of one size.
    pub(crate) fn lerp_same(&self, other: &Grid, t: f64) -> Grid {
        Grid {
            cols: self.cols,
            rows: self.rows,
            points: self
                .points
                .iter()
                .zip(&other.points)
                .map(|(a, b)| a.lerp(*b, t))
                .collect(),
        }
    }
}

/// The triangles of a regular lattice of `cols` x `rows` nodes numbered row by row: two per
/// cell, split along the diagonal from its top-left to its bottom-right node.
pub fn lattice_triangles(cols: usize, rows: usize) -> Vec<[u32; 3]> {
    let mut out = Vec::with_capacity(cols.saturating_sub(1) * rows.saturating_sub(1) * 2);
    for j in 0..rows.saturating_sub(1) {
        for i in 0..cols.saturating_sub(1) {
            let k = (j * cols + i) as u32;
            let (r, d, rd) = (k + 1, k + cols as u32, k + cols as u32 + 1);
            out.push([k, r, rd]);
            out.push([k, rd, d]);
        }
    }
    out
}

/// Node positions `0, step, 2·step, …` along an axis of `n` pixels, the last pixel `n - 1`
/// always included. An axis of one pixel has the nodes -0.5 and 0.5 (its pixel's edges), so that
/// a lattice over it still spans an area.
pub fn axis_nodes(n: usize, step: usize) -> Vec<f64> {
    if n <= 1 {
        return vec![-0.5, 0.5];
    }
    let last = n - 1;
    let mut v: Vec<f64> = (0..=last).step_by(step.max(1)).map(|x| x as f64).collect();
    if *v.last().expect("at least node 0") != last as f64 {
        v.push(last as f64);
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn regular_grids_span_the_pixel_centres() {
        let g = Grid::regular(101, 51, 3, 2).unwrap();
        assert_eq!(g.at(2, 1), Point::new(100.0, 50.0));
        assert_eq!(g.at(1, 0), Point::new(50.0, 0.0));
        assert_eq!(g.lerp(&g, 0.3).unwrap(), g);
    }

    #[test]
    fn lattice_triangles_cover_each_cell_twice_and_axes_end_on_the_last_pixel() {
        let t = lattice_triangles(3, 2);
        assert_eq!(t, vec![[0, 1, 4], [0, 4, 3], [1, 2, 5], [1, 5, 4]]);
        assert_eq!(axis_nodes(10, 4), vec![0.0, 4.0, 8.0, 9.0]);
        assert_eq!(axis_nodes(9, 4), vec![0.0, 4.0, 8.0]);
        assert_eq!(axis_nodes(1, 4), vec![-0.5, 0.5]);
    }
}
