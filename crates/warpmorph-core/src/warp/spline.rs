//! Spline control-grid (mesh) warps: a grid of control points is interpolated by a uniform
//! Catmull-Rom surface S(u, v) (C1, through every control point, linear end conditions), giving a
//! smooth map from grid parameters to the plane. A source grid and a destination grid of one size
//! define the warp S_dst(u, v) -> S_src(u, v), rendered as a fine triangle mesh sampled from both
//! surfaces (so the one piecewise-affine engine draws it, seam-free).

use crate::geom::{lattice_triangles, Grid, InvalidGrid, Point};
use crate::map::{Map, MapError, Plan, PlanRequest, Timed};
use crate::mesh::Mesh;

/// How far, in pixels, the triangle mesh that draws a spline grid warp may stray from the exact
/// spline by default (the mesh is refined until it does not).
pub const GRID_MESH_TOLERANCE: f64 = 0.1;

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

/// Derivatives of the Catmull-Rom weights.
#[inline]
fn weight_slopes(s: f64) -> [f64; 4] {
    let s2 = s * s;
    [
        0.5 * (-3.0 * s2 + 4.0 * s - 1.0),
        0.5 * (9.0 * s2 - 10.0 * s),
        0.5 * (-9.0 * s2 + 8.0 * s + 1.0),
        0.5 * (3.0 * s2 - 2.0 * s),
    ]
}

/// A grid point, with the grid extended linearly by one point on every side.
fn extended(g: &Grid, i: isize, j: isize) -> Point {
    let (c, r) = (g.cols() as isize, g.rows() as isize);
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
        let (c, r) = (grid.cols() as isize, grid.rows() as isize);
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
        // Truncation is floor once clamped at 0 (and needs no libm call).
        let i = (u as isize).clamp(0, g.cols() as isize - 2);
        let j = (v as isize).clamp(0, g.rows() as isize - 2);
        let (wu, wv) = (weights(u - i as f64), weights(v - j as f64));
        let stride = g.cols() + 2;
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

    /// S and its partial derivatives dS/du, dS/dv at (u, v).
    fn eval_with_slopes(&self, u: f64, v: f64) -> (Point, [f64; 4]) {
        let g = &self.grid;
        let i = (u as isize).clamp(0, g.cols() as isize - 2);
        let j = (v as isize).clamp(0, g.rows() as isize - 2);
        let (fu, fv) = (u - i as f64, v - j as f64);
        let (wu, wv, du, dv) = (
            weights(fu),
            weights(fv),
            weight_slopes(fu),
            weight_slopes(fv),
        );
        let stride = g.cols() + 2;
        let (mut p, mut d) = ((0.0, 0.0), [0.0; 4]);
        for b in 0..4 {
            let row = &self.ext[(j as usize + b) * stride + i as usize..][..4];
            let (mut rx, mut ry, mut sx, mut sy) = (0.0, 0.0, 0.0, 0.0);
            for a in 0..4 {
                rx += wu[a] * row[a].x;
                ry += wu[a] * row[a].y;
                sx += du[a] * row[a].x;
                sy += du[a] * row[a].y;
            }
            p.0 += wv[b] * rx;
            p.1 += wv[b] * ry;
            d[0] += wv[b] * sx;
            d[1] += wv[b] * sy;
            d[2] += dv[b] * rx;
            d[3] += dv[b] * ry;
        }
        (Point::new(p.0, p.1), d)
    }

    /// The parameters (u, v) with S(u, v) = p, by Newton's method from the cell the grid's
    /// corners place p in; `None` when p lies outside the surface's parameter rectangle.
    pub fn invert(&self, p: Point) -> Option<(f64, f64)> {
        let g = &self.grid;
        let (umax, vmax) = ((g.cols() - 1) as f64, (g.rows() - 1) as f64);
        // Starting guesses: the cells whose control quad holds p (or the nearest cell centre).
        let mut starts = Vec::new();
        for j in 0..g.rows() - 1 {
            for i in 0..g.cols() - 1 {
                let c = [
                    g.at(i, j),
                    g.at(i + 1, j),
                    g.at(i, j + 1),
                    g.at(i + 1, j + 1),
                ];
                let cx = 0.25 * (c[0].x + c[1].x + c[2].x + c[3].x);
                let cy = 0.25 * (c[0].y + c[1].y + c[2].y + c[3].y);
                starts.push(((p.x - cx).powi(2) + (p.y - cy).powi(2), i, j));
            }
        }
        starts.sort_by(|a, b| a.0.total_cmp(&b.0));
        for &(_, i, j) in starts.iter().take(4) {
            let (mut u, mut v) = (i as f64 + 0.5, j as f64 + 0.5);
            for _ in 0..30 {
                let (q, d) = self.eval_with_slopes(u, v);
                let (rx, ry) = (p.x - q.x, p.y - q.y);
                let det = d[0] * d[3] - d[2] * d[1];
                if det.abs() < 1e-300 || !det.is_finite() {
                    break;
                }
                let du = (rx * d[3] - ry * d[2]) / det;
                let dv = (ry * d[0] - rx * d[1]) / det;
                u = (u + du).clamp(-0.5, umax + 0.5);
                v = (v + dv).clamp(-0.5, vmax + 0.5);
                if du.abs() < 1e-12 && dv.abs() < 1e-12 {
                    break;
                }
            }
            let tol = 1e-9;
            if self.eval(u, v).distance(p) < 1e-6
                && (-tol..=umax + tol).contains(&u)
                && (-tol..=vmax + tol).contains(&v)
            {
                return Some((u.clamp(0.0, umax), v.clamp(0.0, vmax)));
            }
        }
        None
    }
}

impl SplineSurface {
    /// [`SplineSurface::eval`] at every `(u, v)` of `us` x `vs`, row by row (v outer), with the
    /// same arithmetic in the same order (so the same values), the u-blends of each control row
    /// computed once per `u` rather than once per point.
    pub fn eval_grid(&self, us: &[f64], vs: &[f64]) -> Vec<Point> {
        let g = &self.grid;
        let stride = g.cols() + 2;
        let ext_rows = g.rows() + 2;
        // blends[iu * ext_rows + r] = Σ_a wu_a · ext[r][i + a]: the inner sum of eval.
        let mut cols = Vec::with_capacity(us.len());
        let mut blends = Vec::with_capacity(us.len() * ext_rows);
        for &u in us {
            let i = (u as isize).clamp(0, g.cols() as isize - 2) as usize;
            let wu = weights(u - i as f64);
            cols.push(i);
            for r in 0..ext_rows {
                let row = &self.ext[r * stride + i..][..4];
                let (mut rx, mut ry) = (0.0, 0.0);
                for (p, wua) in row.iter().zip(&wu) {
                    rx += wua * p.x;
                    ry += wua * p.y;
                }
                blends.push((rx, ry));
            }
        }
        let mut out = Vec::with_capacity(us.len() * vs.len());
        for &v in vs {
            let j = (v as isize).clamp(0, g.rows() as isize - 2) as usize;
            let wv = weights(v - j as f64);
            for iu in 0..us.len() {
                let column = &blends[iu * ext_rows + j..][..4];
                let (mut x, mut y) = (0.0, 0.0);
                for ((rx, ry), wvb) in column.iter().zip(&wv) {
                    x += wvb * rx;
                    y += wvb * ry;
                }
                out.push(Point::new(x, y));
            }
        }
        out
    }
}

/// The parameter samples of a fine mesh over a grid: `sub` per cell along each axis.
fn parameters(cols: usize, rows: usize, sub: usize) -> (Vec<f64>, Vec<f64>) {
    let nu = (cols - 1) * sub + 1;
    let nv = (rows - 1) * sub + 1;
    (
        (0..nu).map(|iu| iu as f64 / sub as f64).collect(),
        (0..nv).map(|jv| jv as f64 / sub as f64).collect(),
    )
}

/// A fine triangle mesh sampling two grid surfaces (of one size) at the same (u, v): `points_a`
/// on `src`, `points_b` on `dst`, `sub` samples per grid cell along each axis (at least 1).
///
/// ```
/// use warpmorph_core::geom::Grid;
/// use warpmorph_core::warp::spline::sampled_mesh;
/// let g = Grid::regular(64, 64, 3, 3).unwrap();
/// let mesh = sampled_mesh(&g, &g, 4).unwrap();
/// assert_eq!(mesh.points_a().len(), 9 * 9);
/// assert!(sampled_mesh(&g, &Grid::regular(64, 64, 2, 2).unwrap(), 4).is_err());
/// ```
pub fn sampled_mesh(src: &Grid, dst: &Grid, sub: usize) -> Result<Mesh, InvalidGrid> {
    src.check_same_size(dst)?;
    Ok(sampled_mesh_same(src, dst, sub.max(1)))
}

/// [`sampled_mesh`] of grids known to be of one size.
pub(crate) fn sampled_mesh_same(src: &Grid, dst: &Grid, sub: usize) -> Mesh {
    let (sa, sb) = (
        SplineSurface::new(src.clone()),
        SplineSurface::new(dst.clone()),
    );
    let (us, vs) = parameters(src.cols(), src.rows(), sub);
    let nu = us.len();
    let (mut points_a, mut points_b) = (sa.eval_grid(&us, &vs), sb.eval_grid(&us, &vs));
    // Grid nodes are taken as given: exact, and shared by both when the grids agree there.
    for j in 0..src.rows() {
        for i in 0..src.cols() {
            let k = j * sub * nu + i * sub;
            points_a[k] = src.at(i, j);
            points_b[k] = dst.at(i, j);
        }
    }
    Mesh {
        points_a,
        points_b,
        triangles: lattice_triangles(nu, vs.len()),
    }
}

/// How far the fine mesh of `sub` samples per cell strays from both spline surfaces: the
/// [`crate::map::interpolation_error`] of its triangles against each surface, in parameter
/// space.
pub fn mesh_error(src: &Grid, dst: &Grid, sub: usize) -> f64 {
    let surfaces = [
        SplineSurface::new(src.clone()),
        SplineSurface::new(dst.clone()),
    ];
    cell_errors(&surfaces, sub)
        .into_iter()
        .fold(0.0, |m, c| m.max(c.2))
}

/// Whether a grid's points are an affine function of their (column, row): then its surface is
/// that affine map (Catmull-Rom reproduces linear functions, and so do its linear end
/// conditions), which every mesh follows exactly.
fn is_affine(g: &Grid) -> bool {
    let (o, u, v) = (g.at(0, 0), g.at(1, 0) - g.at(0, 0), g.at(0, 1) - g.at(0, 0));
    let scale = g
        .points()
        .iter()
        .fold(1.0f64, |m, p| m.max(p.x.abs()).max(p.y.abs()));
    (0..g.rows()).all(|j| {
        (0..g.cols()).all(|i| {
            let want = o + u * i as f64 + v * j as f64;
            g.at(i, j).distance(want) <= 1e-12 * scale
        })
    })
}

/// [`mesh_error`] of each grid cell and surface: ((column, row), surface, error). An affine
/// surface's cells are exactly 0 (and not measured).
fn cell_errors(surfaces: &[SplineSurface; 2], sub: usize) -> Vec<((usize, usize), usize, f64)> {
    let g = surfaces[0].grid();
    let flat = surfaces.each_ref().map(|s| is_affine(s.grid()));
    let mut out = Vec::with_capacity((g.cols() - 1) * (g.rows() - 1) * 2);
    for j in 0..g.rows() - 1 {
        for i in 0..g.cols() - 1 {
            for (k, s) in surfaces.iter().enumerate() {
                let e = if flat[k] {
                    0.0
                } else {
                    cell_error(s, (i, j), sub)
                };
                out.push(((i, j), k, e));
            }
        }
    }
    out
}

/// [`mesh_error`] of grid cell `(i, j)` of one surface: its `sub` x `sub` sub-cells split as
/// [`sampled_mesh`] splits them, measured at the probes of
/// [`crate::map::lattice_interpolation_error`] (the same numbers: tested). The vertices and the
/// edge and diagonal midpoints together are the lattice of half the spacing, evaluated
/// row-separably ([`SplineSurface::eval_grid`]); the centroids one by one.
fn cell_error(s: &SplineSurface, (i, j): (usize, usize), sub: usize) -> f64 {
    let n = 2 * sub + 1;
    let f = (2 * sub) as f64;
    let us: Vec<f64> = (0..n).map(|a| i as f64 + a as f64 / f).collect();
    let vs: Vec<f64> = (0..n).map(|b| j as f64 + b as f64 / f).collect();
    let g = s.eval_grid(&us, &vs);
    let at = |a: usize, b: usize| g[b * n + a];
    let mut worst = 0.0f64;
    let mut probe = |exact: Point, ks: &[(usize, usize)]| {
        let w = 1.0 / ks.len() as f64;
        let (mut x, mut y) = (0.0, 0.0);
        for &(a, b) in ks {
            let p = at(a, b);
            x += w * p.x;
            y += w * p.y;
        }
        let d = exact - Point::new(x, y);
        worst = worst.max(d.dot(d));
    };
    let third = 1.0 / 3.0;
    let c = |a: usize, b: usize, da: f64, db: f64| {
        s.eval(us[2 * a] + da / sub as f64, vs[2 * b] + db / sub as f64)
    };
    for jv in 0..sub {
        for iu in 0..sub {
            let (a, b) = (2 * iu, 2 * jv);
            let (k, r, d, rd) = ((a, b), (a + 2, b), (a, b + 2), (a + 2, b + 2));
            if jv == 0 {
                probe(at(a + 1, b), &[k, r]);
            }
            if iu == 0 {
                probe(at(a, b + 1), &[k, d]);
            }
            probe(at(a + 2, b + 1), &[r, rd]);
            probe(at(a + 1, b + 2), &[d, rd]);
            probe(at(a + 1, b + 1), &[k, rd]);
            probe(c(iu, jv, 2.0 * third, third), &[k, r, rd]);
            probe(c(iu, jv, third, 2.0 * third), &[k, rd, d]);
        }
    }
    worst.sqrt()
}

/// Cells whose coarse error is at least this fraction of the largest are checked at the
/// predicted count: the h² law holds per cell to within some 15 % (a cell's error scales with its
/// own curvature), so no cell further below can end up the worst.
const WORST_CELLS: f64 = 0.75;

/// Samples per grid cell so that the mesh stays within `tolerance` pixels of both spline
/// surfaces. The error is measured once per cell at one sample every 32 px of the longest cell
/// edge and the count predicted by the h² law of linear interpolation; the prediction is then
/// measured (and raised until it holds) on the cells that could be the worst.
pub fn subdivisions(src: &Grid, dst: &Grid, tolerance: f64) -> usize {
    let mut longest: f64 = 1.0;
    for g in [src, dst] {
        for j in 0..g.rows() {
            for i in 0..g.cols() {
                if i + 1 < g.cols() {
                    longest = longest.max(g.at(i, j).distance(g.at(i + 1, j)));
                }
                if j + 1 < g.rows() {
                    longest = longest.max(g.at(i, j).distance(g.at(i, j + 1)));
                }
            }
        }
    }
    let coarse = ((longest / 32.0).ceil().min(256.0) as usize).max(1);
    let surfaces = [
        SplineSurface::new(src.clone()),
        SplineSurface::new(dst.clone()),
    ];
    let cells = cell_errors(&surfaces, coarse);
    let e = cells.iter().fold(0.0f64, |m, c| m.max(c.2));
    if e <= tolerance {
        return coarse;
    }
    // The cells that could be the worst, most likely first: a check stops at the first cell
    // over the tolerance. At `sub` samples a cell's error is predicted at (coarse / sub)² of
    // its coarse error; cells predicted under 80 % of the tolerance would need the h² law to
    // miss by more than its 15 %, so only the others (and always the worst) are measured.
    let mut worst: Vec<_> = cells.iter().filter(|c| c.2 >= WORST_CELLS * e).collect();
    worst.sort_by(|a, b| b.2.total_cmp(&a.2));
    let exceeds = |sub: usize| {
        let shrink = (coarse as f64 / sub as f64).powi(2);
        worst
            .iter()
            .enumerate()
            .take_while(|(n, c)| *n == 0 || c.2 * shrink >= 0.8 * tolerance)
            .any(|(_, &&(cell, k, _))| cell_error(&surfaces[k], cell, sub) > tolerance)
    };
    let mut sub = ((coarse as f64 * (e / tolerance).sqrt()).ceil().min(256.0) as usize).max(coarse);
    while sub < 256 && exceeds(sub) {
        sub += 1;
    }
    sub
}

/// A spline-grid warp: the content at S_from(u, v) goes to S_to(u, v), both Catmull-Rom
/// surfaces through control grids of one size.
///
/// ```
/// use warpmorph_core::{Grid, Map, Point, SplineWarp};
/// let from = Grid::regular(101, 101, 3, 3).unwrap();
/// let to = from.map_points(|p| Point::new(p.x + 5.0, p.y)).unwrap();
/// let warp = SplineWarp::new(from, to).unwrap();
/// let p = warp.apply(Point::new(40.0, 60.0)).unwrap();
/// assert!((p.x - 45.0).abs() < 1e-9 && (p.y - 60.0).abs() < 1e-9);
/// ```
#[derive(Clone, Debug)]
pub struct SplineWarp {
    from: SplineSurface,
    to: SplineSurface,
}

/// Two grids that cannot make a warp.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("the grids are {}x{} and {}x{}: a spline warp needs grids of one size", .from.0, .from.1, .to.0, .to.1)]
pub struct GridSizes {
    /// Columns and rows of the first.
    pub from: (usize, usize),
    /// Of the second.
    pub to: (usize, usize),
}

impl SplineWarp {
    /// The warp from grid `from` to grid `to`.
    pub fn new(from: Grid, to: Grid) -> Result<SplineWarp, GridSizes> {
        if !from.same_size(&to) {
            return Err(GridSizes {
                from: (from.cols(), from.rows()),
                to: (to.cols(), to.rows()),
            });
        }
        Ok(SplineWarp {
            from: SplineSurface::new(from),
            to: SplineSurface::new(to),
        })
    }

    /// The source grid.
    pub fn from_grid(&self) -> &Grid {
        self.from.grid()
    }

    /// The destination grid.
    pub fn to_grid(&self) -> &Grid {
        self.to.grid()
    }

    /// Cells that turn over between the grids (see [`folded_cells`]).
    pub fn folded_cells(&self) -> Vec<(usize, usize)> {
        folded_cells(self.from.grid(), self.to.grid())
    }

    /// The fine mesh that draws the warp within `tolerance` pixels of both surfaces
    /// (`points_a` on the source surface, `points_b` on the destination one).
    pub fn mesh(&self, tolerance: f64) -> Mesh {
        let (f, t) = (self.from.grid(), self.to.grid());
        sampled_mesh_same(f, t, subdivisions(f, t, tolerance))
    }
}

impl Map for SplineWarp {
    fn apply(&self, p: Point) -> Option<Point> {
        let (u, v) = self.from.invert(p)?;
        Some(self.to.eval(u, v))
    }
    fn kind(&self) -> &'static str {
        "mesh"
    }
    fn domain(&self) -> &'static str {
        "the source control grid"
    }
    fn is_identity(&self) -> bool {
        self.from.grid() == self.to.grid()
    }
    /// The sampled mesh, refined to the request's tolerance (at most
    /// [`GRID_MESH_TOLERANCE`]), or `step` samples per cell when given.
    fn plan(&self, request: &PlanRequest) -> Result<Plan, MapError> {
        let (f, t) = (self.from.grid(), self.to.grid());
        let sub = match request.step {
            Some(s) => s.clamp(1, 256),
            None => subdivisions(f, t, request.tolerance.min(GRID_MESH_TOLERANCE)),
        };
        let m = sampled_mesh_same(f, t, sub);
        Ok(Plan {
            dst: m.points_b,
            src: m.points_a,
            triangles: m.triangles,
            lattice: None,
        })
    }
}

impl Timed for SplineWarp {
    type Output = SplineWarp;
    /// The warp to the grid a fraction `t` of the way from the source grid to the destination
    /// one (the spline is linear in its control points, so this is the in-between surface).
    fn at(&self, t: f64) -> SplineWarp {
        let to = self.from.grid().lerp_same(self.to.grid(), t);
        SplineWarp {
            from: self.from.clone(),
            to: SplineSurface::new(to),
        }
    }
}

/// Cells (column, row) that turn over between the two grids: whichever diagonal splits the
/// cell, one of its two triangles flips (or collapses) in `dst`. A cell that merely becomes
/// concave keeps one split unflipped and is not reported.
pub fn folded_cells(src: &Grid, dst: &Grid) -> Vec<(usize, usize)> {
    let area = |a: Point, b: Point, c: Point| crate::geom::signed_area2([a, b, c]);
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
    for j in 0..src.rows() - 1 {
        for i in 0..src.cols() - 1 {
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

    #[test]
    fn grid_evaluation_equals_pointwise_evaluation_exactly() {
        let mut g = Grid::regular(300, 200, 5, 4).unwrap();
        let mut rng = crate::testutil::Lcg::new(9);
        for p in &mut g.points {
            *p = Point::new(
                p.x + rng.unit() * 30.0 - 15.0,
                p.y + rng.unit() * 30.0 - 15.0,
            );
        }
        let s = SplineSurface::new(g);
        // Inside, on cell boundaries, at the ends and a little beyond them.
        let us: Vec<f64> = (0..=53).map(|k| k as f64 * 0.0777 - 0.1).collect();
        let vs: Vec<f64> = (0..=31).map(|k| k as f64 / 10.0).collect();
        let grid = s.eval_grid(&us, &vs);
        for (jv, &v) in vs.iter().enumerate() {
            for (iu, &u) in us.iter().enumerate() {
                let (a, b) = (grid[jv * us.len() + iu], s.eval(u, v));
                assert!(a.x.to_bits() == b.x.to_bits() && a.y.to_bits() == b.y.to_bits());
            }
        }
    }

    fn bumped() -> Grid {
        let mut g = Grid::regular(201, 151, 5, 4).unwrap();
        g.points[6] += Vec2::new(9.0, -6.0);
        g.points[13] += Vec2::new(-7.0, 5.0);
        g
    }

    #[test]
    fn an_affine_grid_is_found_and_its_mesh_is_exact() {
        let g = Grid::regular(300, 200, 5, 4).unwrap();
        assert!(is_affine(&g));
        let sheared = Grid {
            points: g
                .points
                .iter()
                .map(|p| Point::new(p.x + 0.3 * p.y, p.y * 0.7 + 5.0))
                .collect(),
            ..g.clone()
        };
        assert!(is_affine(&sheared));
        let s = SplineSurface::new(sheared);
        assert!(cell_error(&s, (1, 1), 3) < 1e-9);
        assert!(!is_affine(&bumped()));
    }

    #[test]
    fn the_fast_cell_measure_is_the_lattice_measure() {
        use crate::map::lattice_interpolation_error;
        let mut g = Grid::regular(300, 200, 5, 4).unwrap();
        let mut rng = crate::testutil::Lcg::new(13);
        for p in &mut g.points {
            *p = Point::new(
                p.x + rng.unit() * 40.0 - 20.0,
                p.y + rng.unit() * 40.0 - 20.0,
            );
        }
        let s = SplineSurface::new(g);
        for (cell, sub) in [((0, 0), 3), ((2, 1), 5), ((3, 2), 1)] {
            let f = sub as f64;
            let domain: Vec<Point> = (0..=sub)
                .flat_map(|jv| (0..=sub).map(move |iu| (iu, jv)))
                .map(|(iu, jv)| {
                    Point::new(cell.0 as f64 + iu as f64 / f, cell.1 as f64 + jv as f64 / f)
                })
                .collect();
            let values: Vec<Point> = domain.iter().map(|p| s.eval(p.x, p.y)).collect();
            let want = lattice_interpolation_error((sub + 1, sub + 1), &domain, &values, |p| {
                Some(s.eval(p.x, p.y))
            });
            let got = cell_error(&s, cell, sub);
            assert!((got - want).abs() < 1e-9 * want.max(1.0), "{got} vs {want}");
        }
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
        let g = Grid::regular(201, 151, 5, 4).unwrap();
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
        let g = Grid::regular(101, 101, 3, 3).unwrap();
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
