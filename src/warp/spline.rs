//! Spline control-grid (mesh) warps: a grid of control points is interpolated by a uniform
//! Catmull-Rom surface S(u, v) (C1, through every control point, linear end conditions), giving a
//! smooth map from grid parameters to the plane. A source grid and a destination grid of one size
//! define the warp S_dst(u, v) -> S_src(u, v), rendered as a fine triangle mesh sampled from both
//! surfaces (so the one piecewise-affine engine draws it, seam-free).

use crate::geom::Point;
use crate::io::grid::Grid;
use crate::mesh::Mesh;

/// Catmull-Rom weights of the 4 control values around parameter s in [0, 1].
#[inline]
fn weights(s: f64) -> [f64; 4] {
    let (s2, s3) = (s * s, s * s * s);
    [
        0.5 * (-s3 + 2.0 * s2 - s),
        0.5 * (3.0 * s3 - 5.0 * s2 + 2.0),
        0.5 * (-3.0 * s3 + 4.0 * s2 + s),
        0.5 * (s3 - s2),
    ]
}

/// A grid point, with the grid extended linearly by one point on every side.
fn extended(g: &Grid, i: isize, j: isize) -> Point {
    let (c, r) = (g.cols as isize, g.rows as isize);
    let clamp_ext = |k: isize, n: isize| -> (isize, isize) {
        // (index inside, how far outside): k = -1 -> (0, -1), k = n -> (n - 1, +1).
        if k < 0 {
            (0, k)
        } else if k >= n {
            (n - 1, k - (n - 1))
        } else {
            (k, 0)
        }
    };
    let (ii, di) = clamp_ext(i, c);
    let (jj, dj) = clamp_ext(j, r);
    let base = g.at(ii as usize, jj as usize);
    // Linear extrapolation: P(-1) = 2 P(0) - P(1), applied per axis.
    let mut p = base;
    if di != 0 {
        let inner = g.at((ii - di.signum()) as usize, jj as usize);
        p += (base - inner) * di.abs() as f64;
    }
    if dj != 0 {
        let inner = g.at(ii as usize, (jj - dj.signum()) as usize);
        p += (base - inner) * dj.abs() as f64;
    }
    p
}

/// The Catmull-Rom surface through a control grid.
#[derive(Clone, Debug)]
pub struct SplineSurface {
    grid: Grid,
    /// The grid with one extrapolated point on every side, (cols + 2) x (rows + 2).
    ext: Vec<Point>,
}

impl SplineSurface {
    /// The surface through `grid`.
    pub fn new(grid: Grid) -> Self {
        let (c, r) = (grid.cols as isize, grid.rows as isize);
        let ext = (-1..=r)
            .flat_map(|j| (-1..=c).map(move |i| (i, j)))
            .map(|(i, j)| extended(&grid, i, j))
            .collect();
        SplineSurface { grid, ext }
    }

    /// The control grid.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// S(u, v) for u in [0, cols - 1], v in [0, rows - 1]; S(i, j) is grid point (i, j).
    pub fn eval(&self, u: f64, v: f64) -> Point {
        let g = &self.grid;
        let i = (u.floor() as isize).clamp(0, g.cols as isize - 2);
        let j = (v.floor() as isize).clamp(0, g.rows as isize - 2);
        let (wu, wv) = (weights(u - i as f64), weights(v - j as f64));
        let stride = g.cols + 2;
        let (mut x, mut y) = (0.0, 0.0);
        for (b, wvb) in wv.iter().enumerate() {
            // Extended row j + b holds grid row j - 1 + b; its column i + a holds i - 1 + a.
            let row = &self.ext[(j as usize + b) * stride + i as usize..][..4];
            let (mut rx, mut ry) = (0.0, 0.0);
            for (p, wua) in row.iter().zip(&wu) {
                rx += wua * p.x;
                ry += wua * p.y;
            }
            x += wvb * rx;
            y += wvb * ry;
        }
        Point::new(x, y)
    }
}

/// A fine triangle mesh sampling two grid surfaces at the same (u, v): `points_a` on `src`,
/// `points_b` on `dst`, `sub` samples per grid cell along each axis.
pub fn sampled_mesh(src: &Grid, dst: &Grid, sub: usize) -> Mesh {
    assert_eq!((src.cols, src.rows), (dst.cols, dst.rows));
    let (sa, sb) = (
        SplineSurface::new(src.clone()),
        SplineSurface::new(dst.clone()),
    );
    let nu = (src.cols - 1) * sub + 1;
    let nv = (src.rows - 1) * sub + 1;
    let mut points_a = Vec::with_capacity(nu * nv);
    let mut points_b = Vec::with_capacity(nu * nv);
    for jv in 0..nv {
        for iu in 0..nu {
            let (u, v) = (iu as f64 / sub as f64, jv as f64 / sub as f64);
            // Grid nodes are taken as given: exact, and shared by both when the grids agree there.
            let on_node = iu % sub == 0 && jv % sub == 0;
            if on_node {
                points_a.push(src.at(iu / sub, jv / sub));
                points_b.push(dst.at(iu / sub, jv / sub));
            } else {
                points_a.push(sa.eval(u, v));
                points_b.push(sb.eval(u, v));
            }
        }
    }
    let mut triangles = Vec::with_capacity((nu - 1) * (nv - 1) * 2);
    for jv in 0..nv - 1 {
        for iu in 0..nu - 1 {
            let k = (jv * nu + iu) as u32;
            let (r, d, rd) = (k + 1, k + nu as u32, k + nu as u32 + 1);
            triangles.push([k, r, rd]);
            triangles.push([k, rd, d]);
        }
    }
    Mesh {
        points_a,
        points_b,
        triangles,
    }
}

/// The largest distance, over both surfaces, between the surface at the centre of each sub-cell
/// and the mean of that sub-cell's corners: how far the fine mesh strays from the spline.
pub fn mesh_error(src: &Grid, dst: &Grid, sub: usize) -> f64 {
    let surfaces = [
        SplineSurface::new(src.clone()),
        SplineSurface::new(dst.clone()),
    ];
    let mut worst: f64 = 0.0;
    let f = sub as f64;
    for s in &surfaces {
        let g = s.grid();
        for jv in 0..(g.rows - 1) * sub {
            for iu in 0..(g.cols - 1) * sub {
                let (u, v) = (iu as f64 / f, jv as f64 / f);
                let c = [
                    s.eval(u, v),
                    s.eval(u + 1.0 / f, v),
                    s.eval(u, v + 1.0 / f),
                    s.eval(u + 1.0 / f, v + 1.0 / f),
                ];
                let mean = Point::new(
                    0.25 * (c[0].x + c[1].x + c[2].x + c[3].x),
                    0.25 * (c[0].y + c[1].y + c[2].y + c[3].y),
                );
                worst = worst.max(mean.distance(s.eval(u + 0.5 / f, v + 0.5 / f)));
            }
        }
    }
    worst
}

/// Samples per grid cell so that the mesh stays within `tolerance` pixels of both spline
/// surfaces: the error is measured once at one sample every 32 px of the longest cell edge, and
/// the count scaled by the h² law of linear interpolation (with a 15 % margin).
pub fn subdivisions(src: &Grid, dst: &Grid, tolerance: f64) -> usize {
    let mut longest: f64 = 1.0;
    for g in [src, dst] {
        for j in 0..g.rows {
            for i in 0..g.cols {
                if i + 1 < g.cols {
                    longest = longest.max(g.at(i, j).distance(g.at(i + 1, j)));
                }
                if j + 1 < g.rows {
                    longest = longest.max(g.at(i, j).distance(g.at(i, j + 1)));
                }
            }
        }
    }
    let coarse = ((longest / 32.0).ceil() as usize).clamp(1, 256);
    let e = mesh_error(src, dst, coarse);
    if e <= tolerance {
        return coarse;
    }
    ((coarse as f64 * (e / tolerance).sqrt() * 1.15).ceil() as usize).clamp(coarse, 256)
}

/// Cells (column, row) that turn over between the two grids: whichever diagonal splits the
/// cell, one of its two triangles flips (or collapses) in `dst`. A cell that merely becomes
/// concave keeps one split unflipped and is not reported.
pub fn folded_cells(src: &Grid, dst: &Grid) -> Vec<(usize, usize)> {
    let area = |a: Point, b: Point, c: Point| (b - a).cross(c - a);
    let splits = |g: &Grid, i: usize, j: usize| -> [[f64; 2]; 2] {
        let (p00, p10, p11, p01) = (
            g.at(i, j),
            g.at(i + 1, j),
            g.at(i + 1, j + 1),
            g.at(i, j + 1),
        );
        [
            [area(p00, p10, p11), area(p00, p11, p01)],
            [area(p00, p10, p01), area(p10, p11, p01)],
        ]
    };
    let mut out = Vec::new();
    for j in 0..src.rows - 1 {
        for i in 0..src.cols - 1 {
            let (s, d) = (splits(src, i, j), splits(dst, i, j));
            let flips =
                |k: usize| (0..2).any(|t| d[k][t] == 0.0 || d[k][t].signum() != s[k][t].signum());
            if flips(0) && flips(1) {
                out.push((i, j));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Vec2;

    fn bumped() -> Grid {
        let mut g = Grid::regular(201, 151, 5, 4);
        g.points[6] += Vec2::new(9.0, -6.0);
        g.points[13] += Vec2::new(-7.0, 5.0);
        g
    }

    #[test]
    fn the_surface_passes_through_its_control_points() {
        let g = bumped();
        let s = SplineSurface::new(g.clone());
        for j in 0..g.rows {
            for i in 0..g.cols {
                assert!(s.eval(i as f64, j as f64).distance(g.at(i, j)) < 1e-9);
            }
        }
    }

    #[test]
    fn a_regular_grid_is_a_linear_map() {
        let g = Grid::regular(201, 151, 5, 4);
        let s = SplineSurface::new(g);
        for (u, v) in [(0.3, 0.2), (1.5, 2.7), (3.99, 0.01), (2.25, 1.75)] {
            let p = s.eval(u, v);
            assert!(
                p.distance(Point::new(50.0 * u, 50.0 * v)) < 1e-9,
                "{u},{v}: {p:?}"
            );
        }
    }

    #[test]
    fn the_surface_is_c1_across_cell_boundaries() {
        // First differences on both sides of every interior cell boundary agree to O(h²).
        let s = SplineSurface::new(bumped());
        let h = 1e-4;
        for k in 1..4 {
            for v in [0.3, 1.6, 2.2] {
                let u = k as f64;
                let left = (s.eval(u, v) - s.eval(u - h, v)) * (1.0 / h);
                let right = (s.eval(u + h, v) - s.eval(u, v)) * (1.0 / h);
                assert!(
                    (left - right).length() < 1e-2,
                    "u={u} v={v}: {left:?} vs {right:?}"
                );
            }
        }
        for k in 1..3 {
            let v = k as f64;
            let up = (s.eval(1.4, v) - s.eval(1.4, v - h)) * (1.0 / h);
            let down = (s.eval(1.4, v + h) - s.eval(1.4, v)) * (1.0 / h);
            assert!((up - down).length() < 1e-2);
        }
    }

    #[test]
    fn folds_are_found_by_cell() {
        let g = Grid::regular(101, 101, 3, 3);
        assert!(folded_cells(&g, &bumped_small(&g, 10.0)).is_empty());
        // Push the centre point past its right neighbour's column: the two left cells stay,
        // the right cells turn over.
        let f = bumped_small(&g, 60.0);
        let cells = folded_cells(&g, &f);
        assert!(
            cells.contains(&(1, 0)) && cells.contains(&(1, 1)),
            "{cells:?}"
        );
    }

    fn bumped_small(g: &Grid, dx: f64) -> Grid {
        let mut f = g.clone();
        f.points[4] += Vec2::new(dx, 0.0);
        f
    }
}
