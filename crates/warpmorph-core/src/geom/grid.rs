//! Regular structures: a control grid of points, the triangulation of a regular lattice of nodes,
//! and the node positions along one axis.

use super::Point;

/// A control grid of `cols` x `rows` points, row-major (top row first, left to right).
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    /// Points per row (at least 2).
    pub cols: usize,
    /// Rows (at least 2).
    pub rows: usize,
    /// The points, row by row.
    pub points: Vec<Point>,
}

impl Grid {
    /// The regular grid over a `width` x `height` image: corners at the corner pixel centres.
    /// Needs `cols, rows >= 2`.
    pub fn regular(width: u32, height: u32, cols: usize, rows: usize) -> Grid {
        assert!(cols >= 2 && rows >= 2, "a grid has at least 2 x 2 points");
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
        Grid { cols, rows, points }
    }

    /// The point in column `i`, row `j`.
    pub fn at(&self, i: usize, j: usize) -> Point {
        self.points[j * self.cols + i]
    }

    /// Whether the grid's outer points lie on the outer pixel centres of a `w` x `h` image (so a
    /// warp through it covers the whole frame).
    pub fn on_border(&self, w: u32, h: u32) -> bool {
        let (r, b) = ((w - 1) as f64, (h - 1) as f64);
        (0..self.rows).all(|j| self.at(0, j).x == 0.0 && self.at(self.cols - 1, j).x == r)
            && (0..self.cols).all(|i| self.at(i, 0).y == 0.0 && self.at(i, self.rows - 1).y == b)
    }

    /// Whether `other` has this grid's columns and rows.
    pub fn same_size(&self, other: &Grid) -> bool {
        (self.cols, self.rows) == (other.cols, other.rows)
    }

    /// The grid a fraction `t` of the way to `other` (of the same size), point by point; exactly
    /// `self` at t = 0 and `other` at t = 1.
    pub fn lerp(&self, other: &Grid, t: f64) -> Grid {
        assert!(self.same_size(other), "grids of one size");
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
        let g = Grid::regular(101, 51, 3, 2);
        assert_eq!(g.at(2, 1), Point::new(100.0, 50.0));
        assert_eq!(g.at(1, 0), Point::new(50.0, 0.0));
        assert_eq!(g.lerp(&g, 0.3), g);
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
