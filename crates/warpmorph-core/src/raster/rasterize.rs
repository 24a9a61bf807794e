//! Scanline rasterisation of a triangle mesh onto pixel centres, exactly once per pixel.
//!
//! Vertices are snapped to a 1/256-pixel fixed-point grid, so every edge test is exact integer
//! arithmetic and a shared edge gives both of its triangles exactly opposite answers. A pixel centre
//! on an edge belongs to the triangle the centre would enter if moved by an infinitesimal step right
//! (then down): the classic top-left rule. Centres on the mesh's outer boundary whose step leaves
//! the mesh (the right and bottom sides of the default border rectangle, for instance) are owned by
//! the boundary edge they lie on, each edge taken half-open from its start vertex. Together: every
//! pixel centre of the closed mesh is visited exactly once when no triangle is folded over.

use crate::geom::Point;
use std::ops::{Add, Mul, Neg, Sub};

/// Sub-pixel resolution of vertex positions: 1/256 px.
const FIX: i64 = 1 << FIX_BITS;
const FIX_BITS: u32 = 8;

/// Rows per band. Fixed, so that the work split (and so the bytes) never depend on thread count.
pub(crate) const BAND_ROWS: usize = 32;

/// A triangle whose fixed-point coordinates all lie within ±2^24 (±65536 px) is drawn in
/// 64-bit arithmetic (its edge products stay below 2^52, exact in the f64 quotients of
/// [`floor_div`]); others in 128-bit arithmetic, row by row.
const NEAR: i128 = 1 << 24;

/// Vertices farther than 2^40 px from the grid's centre are moved along their ray from it onto
/// that circle (their edges then turn by less than the grid's size / 2^40 rad, so pixel
/// centres inside the grid are decided as before to within 1e-3 px), which keeps 128-bit edge
/// products exact.
const FAR: f64 = (1u64 << 40) as f64;

/// The integer types of exact edge arithmetic.
trait Int:
    Copy
    + Ord
    + std::fmt::Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Neg<Output = Self>
    + From<i32>
{
    /// `floor(a / b)` for `b > 0`.
    fn floor_div(a: Self, b: Self) -> Self;
    /// `a mod b` (the sign of a) for `b != 0`.
    fn rem(a: Self, b: Self) -> Self;
    /// `a / b`, truncated.
    fn div(a: Self, b: Self) -> Self;
    /// The value clamped into i64.
    fn clamp_i64(self) -> i64;
    /// From a fixed-point coordinate.
    fn from_fixed(v: i128) -> Self;
}

impl Int for i64 {
    #[inline]
    fn floor_div(a: i64, b: i64) -> i64 {
        floor_div(a, b)
    }
    #[inline]
    fn rem(a: i64, b: i64) -> i64 {
        a % b
    }
    #[inline]
    fn div(a: i64, b: i64) -> i64 {
        a / b
    }
    #[inline]
    fn clamp_i64(self) -> i64 {
        self
    }
    #[inline]
    fn from_fixed(v: i128) -> i64 {
        v as i64
    }
}

impl Int for i128 {
    fn floor_div(a: i128, b: i128) -> i128 {
        a.div_euclid(b)
    }
    fn rem(a: i128, b: i128) -> i128 {
        a % b
    }
    fn div(a: i128, b: i128) -> i128 {
        a / b
    }
    fn clamp_i64(self) -> i64 {
        self.clamp(i64::MIN as i128, i64::MAX as i128) as i64
    }
    fn from_fixed(v: i128) -> i128 {
        v
    }
}

#[derive(Clone, Copy, Debug)]
struct Edge<T> {
    ax: T,
    ay: T,
    dx: T,
    dy: T,
    /// 0 when centres on the edge are inside (the step enters the triangle), 1 otherwise.
    bias: T,
}

impl<T: Int> Edge<T> {
    fn new(a: (T, T), b: (T, T)) -> Edge<T> {
        let zero = T::from(0);
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let enters = dy < zero || (dy == zero && dx > zero);
        Edge {
            ax: a.0,
            ay: a.1,
            dx,
            dy,
            bias: T::from(if enters { 0 } else { 1 }),
        }
    }

    /// The edge function at fixed-point p: positive on the triangle's side.
    fn eval(&self, px: T, py: T) -> T {
        self.dx * (py - self.ay) - self.dy * (px - self.ax)
    }
}

/// A triangle's edges (positively wound) and its rows, clipped to the grid.
#[derive(Clone, Debug)]
struct Tri<T> {
    edges: [Edge<T>; 3],
    y0: i64,
    y1: i64,
}

/// A triangle as the rasteriser keeps it.
#[derive(Clone, Debug)]
enum Slot {
    /// Degenerate or not finite: covers nothing.
    None,
    /// Near the grid: 64-bit, rows stepped incrementally.
    Near(Tri<i64>),
    /// Far out: 128-bit, each row computed directly.
    Far(Box<Tri<i128>>),
}

impl Slot {
    fn rows(&self) -> Option<(i64, i64)> {
        match self {
            Slot::None => None,
            Slot::Near(t) => Some((t.y0, t.y1)),
            Slot::Far(t) => Some((t.y0, t.y1)),
        }
    }
}

/// A destination mesh prepared for rasterisation into a `width` x `height` pixel grid.
#[derive(Clone, Debug)]
pub(crate) struct MeshRaster {
    width: usize,
    height: usize,
    tris: Vec<Slot>,
    /// Triangle indices crossing each band, in index order.
    bands: Vec<Vec<u32>>,
    /// Boundary pixels (y, x, triangle) not reached by the fill rule, sorted.
    extra: Vec<(u32, u32, u32)>,
}

/// Rounds half away from zero (what `f64::round` does, without the libm call that baseline
/// x86-64 needs for it); exact for |v| < 2^52.
fn round_half_away(v: f64) -> i64 {
    let t = v as i64;
    let f = v - t as f64;
    t + (f >= 0.5) as i64 - (f <= -0.5) as i64
}

/// `p` in fixed point, rounded half away from zero.
#[cfg(test)]
fn fix(p: Point) -> (i64, i64) {
    (
        round_half_away(p.x * FIX as f64),
        round_half_away(p.y * FIX as f64),
    )
}

/// `p` in fixed point for a grid centred on `centre`: `None` when not finite; far vertices are
/// moved in first (see [`FAR`]).
fn fix_wide(p: Point, centre: Point) -> Option<(i128, i128)> {
    if !p.is_finite() {
        return None;
    }
    let d = p - centre;
    let len = d.length();
    let p = if len > FAR {
        centre + d * (FAR / len)
    } else {
        p
    };
    Some((
        round_half_away(p.x * FIX as f64) as i128,
        round_half_away(p.y * FIX as f64) as i128,
    ))
}

/// `floor(a / b)` for `b > 0` and `|a|, b < 2^52`. The f64 quotient is within one of the
/// exact one (a 64-bit integer division is several times slower on common CPUs); the remainder
/// decides the last step, so the result is exact.
#[inline]
fn floor_div(a: i64, b: i64) -> i64 {
    debug_assert!(b > 0 && a.unsigned_abs() < 1 << 52 && b < 1 << 52);
    let q = (a as f64 / b as f64) as i64;
    let r = a - q * b;
    if r < 0 {
        q - 1
    } else if r >= b {
        q + 1
    } else {
        q
    }
}

fn ceil_div<T: Int>(a: T, b: T) -> T {
    -T::floor_div(-a, b)
}

/// The pixel run of row `y` inside a triangle with `edges`, clipped to a grid `width` wide,
/// computed directly from the edge functions.
fn row_span<T: Int>(edges: &[Edge<T>; 3], y: i64, width: usize) -> Option<(usize, usize)> {
    let fix = T::from(FIX as i32);
    let zero = T::from(0);
    let py = T::from_fixed(y as i128) * fix;
    let (mut lo, mut hi) = (0i64, width as i64 - 1);
    for e in edges {
        // eval(x) = c - dy·FIX·x must be >= bias.
        let c = e.dx * (py - e.ay) + e.dy * e.ax;
        if e.dy == zero {
            if c < e.bias {
                return None;
            }
        } else if e.dy < zero {
            lo = lo.max(ceil_div(e.bias - c, -e.dy * fix).clamp_i64());
        } else {
            hi = hi.min(T::floor_div(c - e.bias, e.dy * fix).clamp_i64());
        }
    }
    debug_assert!(edges.iter().all(|e| lo > hi || {
        let (l, h) = (
            T::from_fixed(lo as i128) * fix,
            T::from_fixed(hi as i128) * fix,
        );
        e.eval(l, py) >= e.bias && e.eval(h, py) >= e.bias
    }));
    (lo <= hi).then(|| (lo as usize, hi as usize + 1))
}

impl MeshRaster {
    /// Prepares `triangles` (indices into `points`, destination positions) for a pixel grid.
    /// Triangles may come in either orientation; degenerate ones, and ones with a vertex that
    /// is not finite, cover nothing.
    pub(crate) fn new(
        points: &[Point],
        triangles: &[[u32; 3]],
        width: usize,
        height: usize,
    ) -> Self {
        let centre = Point::new(width as f64 / 2.0, height as f64 / 2.0);
        let fixed: Vec<Option<(i128, i128)>> =
            points.iter().map(|&p| fix_wide(p, centre)).collect();
        let mut tris = Vec::with_capacity(triangles.len());
        let mut oriented = Vec::with_capacity(triangles.len());
        let rows = |ys: [i128; 3]| {
            let f = FIX as i128;
            let lo = ys.iter().min().expect("three").div_euclid(f) + 1;
            let lo = if ys.iter().min().expect("three").rem_euclid(f) == 0 {
                lo - 1
            } else {
                lo
            };
            let hi = ys.iter().max().expect("three").div_euclid(f);
            (
                lo.clamp(0, height as i128) as i64,
                hi.clamp(-1, height as i128 - 1) as i64,
            )
        };
        for &[i, j, k] in triangles {
            let (Some(a), Some(b), Some(c)) =
                (fixed[i as usize], fixed[j as usize], fixed[k as usize])
            else {
                tris.push(Slot::None);
                oriented.push(None);
                continue;
            };
            let area = (b.0 - a.0) * (c.1 - a.1) - (b.1 - a.1) * (c.0 - a.0);
            let idx = match area.signum() {
                1 => [i, j, k],
                -1 => [i, k, j],
                _ => {
                    tris.push(Slot::None);
                    oriented.push(None);
                    continue;
                }
            };
            let p = idx.map(|v| fixed[v as usize].expect("checked"));
            let (y0, y1) = rows([p[0].1, p[1].1, p[2].1]);
            let near = p.iter().all(|q| q.0.abs() < NEAR && q.1.abs() < NEAR);
            tris.push(if near {
                let q = p.map(|q| (q.0 as i64, q.1 as i64));
                Slot::Near(Tri {
                    edges: [
                        Edge::new(q[0], q[1]),
                        Edge::new(q[1], q[2]),
                        Edge::new(q[2], q[0]),
                    ],
                    y0,
                    y1,
                })
            } else {
                Slot::Far(Box::new(Tri {
                    edges: [
                        Edge::new(p[0], p[1]),
                        Edge::new(p[1], p[2]),
                        Edge::new(p[2], p[0]),
                    ],
                    y0,
                    y1,
                }))
            });
            oriented.push(Some(idx));
        }

        let n_bands = height.div_ceil(BAND_ROWS);
        let mut bands = vec![Vec::new(); n_bands];
        for (t, tri) in tris.iter().enumerate() {
            if let Some((y0, y1)) = tri.rows() {
                if y0 > y1 {
                    continue;
                }
                let (b0, b1) = (y0 as usize / BAND_ROWS, y1 as usize / BAND_ROWS);
                for band in &mut bands[b0..=b1] {
                    band.push(t as u32);
                }
            }
        }

        let mut raster = MeshRaster {
            width,
            height,
            tris,
            bands,
            extra: Vec::new(),
        };
        let boundary = boundary_edges(points.len(), &oriented);
        raster.extra = raster.boundary_pixels(&fixed, &boundary);
        raster
    }

    /// Pixels on the mesh boundary that the fill rule leaves out. `boundary` holds the edges
    /// (u, v, triangle) used by one triangle only, directed with that triangle's positive winding.
    fn boundary_pixels(
        &self,
        fixed: &[Option<(i128, i128)>],
        boundary: &[(u32, u32, u32)],
    ) -> Vec<(u32, u32, u32)> {
        let mut by_end: std::collections::HashMap<u32, (u32, u32)> =
            boundary.iter().map(|&(u, v, _)| (v, (u, v))).collect();
        by_end.shrink_to_fit();
        let mut out = Vec::new();
        let at = |v: u32| fixed[v as usize].expect("boundary edges are of drawable triangles");
        for &(u, v, t) in boundary {
            let (a, b) = (at(u), at(v));
            let prev = by_end.get(&u).map(|&(pu, _)| at(pu));
            let near = [Some(a), Some(b), prev]
                .iter()
                .flatten()
                .all(|q| q.0.abs() < NEAR && q.1.abs() < NEAR);
            if near {
                let n = |q: (i128, i128)| (q.0 as i64, q.1 as i64);
                edge_pixels(
                    n(a),
                    n(b),
                    prev.map(n),
                    self.width,
                    self.height,
                    t,
                    &mut out,
                );
            } else {
                edge_pixels(a, b, prev, self.width, self.height, t, &mut out);
            }
        }
        out.sort_unstable();
        out.dedup_by_key(|e| (e.0, e.1));
        out
    }

    /// Width of the pixel grid.
    pub(crate) fn width(&self) -> usize {
        self.width
    }

    /// Mean number of pixels of the grid per drawable triangle: a measure of how long the spans
    /// are (about the square root of it).
    pub(crate) fn pixels_per_triangle(&self) -> usize {
        let n = self
            .tris
            .iter()
            .filter(|t| !matches!(t, Slot::None))
            .count()
            .max(1);
        self.width * self.height / n
    }

    /// Number of bands of [`BAND_ROWS`] rows.
    #[cfg(test)]
    pub(crate) fn band_count(&self) -> usize {
        self.bands.len()
    }

    /// Calls `span(triangle, y, x0, x1)` for every run of pixels `x0..x1` (exclusive) of row `y`
    /// inside band `band` that `triangle` owns, triangles in index order (each from its top row
    /// down), then the boundary pixels.
    #[inline(always)]
    pub(crate) fn for_each_span(
        &self,
        band: usize,
        mut span: impl FnMut(usize, usize, usize, usize),
    ) {
        let r0 = band * BAND_ROWS;
        let r1 = (r0 + BAND_ROWS).min(self.height);
        for &t in &self.bands[band] {
            match &self.tris[t as usize] {
                Slot::Near(tri) => {
                    let ya = tri.y0.max(r0 as i64);
                    let yb = tri.y1.min(r1 as i64 - 1);
                    if ya > yb {
                        continue;
                    }
                    let mut walk = RowWalk::new(tri, ya, self.width);
                    for y in ya..=yb {
                        if let Some((x0, x1)) = walk.span() {
                            debug_assert_eq!(Some((x0, x1)), row_span(&tri.edges, y, self.width));
                            span(t as usize, y as usize, x0, x1);
                        }
                        walk.step();
                    }
                }
                Slot::Far(tri) => {
                    for y in tri.y0.max(r0 as i64)..=tri.y1.min(r1 as i64 - 1) {
                        if let Some((x0, x1)) = row_span(&tri.edges, y, self.width) {
                            span(t as usize, y as usize, x0, x1);
                        }
                    }
                }
                Slot::None => {}
            }
        }
        let start = self.extra.partition_point(|e| (e.0 as usize) < r0);
        for &(y, x, t) in self.extra[start..]
            .iter()
            .take_while(|e| (e.0 as usize) < r1)
        {
            span(t as usize, y as usize, x as usize, x as usize + 1);
        }
    }
}

/// The pixels of the boundary edge `a` -> `b` (of triangle `t`, `prev` the start of the
/// boundary edge that ends at `a`) that the fill rule leaves out and the edge owns, pushed as
/// (y, x, t); only rows and columns inside the `w` x `h` grid are visited.
fn edge_pixels<T: Int>(
    a: (T, T),
    b: (T, T),
    prev: Option<(T, T)>,
    w: usize,
    h: usize,
    t: u32,
    out: &mut Vec<(u32, u32, u32)>,
) {
    let (zero, one) = (T::from(0), T::from(1));
    let fix = T::from(FIX as i32);
    let edge = Edge::new(a, b);
    let leaves_mid = edge.bias == one;
    // Does the step from the start vertex leave the mesh?
    let leaves_start = match prev {
        Some(pu) => {
            let prev = Edge::new(pu, a);
            let turn = prev.dx * edge.dy - prev.dy * edge.dx;
            let (lp, le) = (prev.bias == one, edge.bias == one);
            if turn >= zero {
                lp || le
            } else {
                lp && le
            }
        }
        None => leaves_mid,
    };
    let (wi, hi) = (w as i64, h as i64);
    let mut visit = |px: i64, py: i64| {
        if px < 0 || py < 0 || px >= wi || py >= hi {
            return;
        }
        let (fx, fy) = (
            T::from_fixed(px as i128) * fix,
            T::from_fixed(py as i128) * fix,
        );
        if (fx, fy) == b {
            return;
        }
        let leaves = if (fx, fy) == a {
            leaves_start
        } else {
            leaves_mid
        };
        if leaves {
            out.push((py as u32, px as u32, t));
        }
    };
    if edge.dy == zero {
        if T::rem(a.1, fix) == zero {
            let (lo, up) = (a.0.min(b.0), a.0.max(b.0));
            let x0 = ceil_div(lo, fix).clamp_i64().max(0);
            let x1 = T::floor_div(up, fix).clamp_i64().min(wi - 1);
            let y = T::div(a.1, fix).clamp_i64();
            for px in x0..=x1 {
                visit(px, y);
            }
        }
    } else {
        let (lo, up) = (a.1.min(b.1), a.1.max(b.1));
        let y0 = ceil_div(lo, fix).clamp_i64().max(0);
        let y1 = T::floor_div(up, fix).clamp_i64().min(hi - 1);
        for py in y0..=y1 {
            // Solve eval(x, py) == 0 for an integer pixel x.
            let num = edge.dx * (T::from_fixed(py as i128) * fix - edge.ay) + edge.dy * edge.ax;
            let den = edge.dy * fix;
            if T::rem(num, den) == zero {
                visit(T::div(num, den).clamp_i64(), py);
            }
        }
    }
}

/// One edge's bound on a row, stepped from row to row without division.
///
/// Row `y`'s pixels `x` inside the edge satisfy `c(y) - dy·FIX·x >= bias` with
/// `c(y) = dx·(y·FIX - ay) + dy·ax`. For `dy > 0` that is `x <= floor(N / m)` and for `dy < 0`
/// `x >= -floor(N / m)`, with `N = c - bias` and `m = |dy|·FIX`; `N` grows by `dx·FIX` per row,
/// so `floor(N / m)` is kept as quotient and remainder and stepped by adding.
#[derive(Clone, Copy, Debug)]
struct EdgeWalk {
    /// floor(N / m).
    q: i64,
    /// N - q·m, in 0..m.
    r: i64,
    m: i64,
    /// floor(dx·FIX / m) and its remainder.
    qs: i64,
    rs: i64,
}

impl EdgeWalk {
    #[inline]
    fn new(n: i64, m: i64, step: i64) -> EdgeWalk {
        let (q, qs) = (floor_div(n, m), floor_div(step, m));
        EdgeWalk {
            q,
            r: n - q * m,
            m,
            qs,
            rs: step - qs * m,
        }
    }

    #[inline]
    fn step(&mut self) {
        self.q += self.qs;
        self.r += self.rs;
        if self.r >= self.m {
            self.r -= self.m;
            self.q += 1;
        }
    }
}

/// A triangle's pixel runs row by row, from its first row down.
struct RowWalk {
    /// Bounds from the edges: `(walk, true)` bounds the left end, `(walk, false)` the right.
    bounds: [(EdgeWalk, bool); 3],
    count: usize,
    /// Horizontal edges: `c(y)` and its step per row, and the bias. Only their own row can fail.
    flat: [(i64, i64, i64); 3],
    flats: usize,
    width: i64,
}

impl RowWalk {
    #[inline]
    fn new(tri: &Tri<i64>, y: i64, width: usize) -> RowWalk {
        let py = y * FIX;
        let blank = EdgeWalk::new(0, 1, 0);
        let mut w = RowWalk {
            bounds: [(blank, false); 3],
            count: 0,
            flat: [(0, 0, 0); 3],
            flats: 0,
            width: width as i64,
        };
        for e in &tri.edges {
            let c = e.dx * (py - e.ay) + e.dy * e.ax;
            if e.dy == 0 {
                w.flat[w.flats] = (c, e.dx * FIX, e.bias);
                w.flats += 1;
            } else {
                let walk = EdgeWalk::new(c - e.bias, e.dy.abs() * FIX, e.dx * FIX);
                w.bounds[w.count] = (walk, e.dy < 0);
                w.count += 1;
            }
        }
        w
    }

    /// The current row's run `x0..x1`, clipped to the grid.
    #[inline]
    fn span(&self) -> Option<(usize, usize)> {
        if self.flat[..self.flats].iter().any(|&(c, _, bias)| c < bias) {
            return None;
        }
        let (mut lo, mut hi) = (0i64, self.width - 1);
        for &(e, left) in &self.bounds[..self.count] {
            if left {
                lo = lo.max(-e.q);
            } else {
                hi = hi.min(e.q);
            }
        }
        (lo <= hi).then(|| (lo as usize, hi as usize + 1))
    }

    #[inline]
    fn step(&mut self) {
        for (e, _) in &mut self.bounds[..self.count] {
            e.step();
        }
        for f in &mut self.flat[..self.flats] {
            f.0 += f.1;
        }
    }
}

/// Edges used by exactly one (non-degenerate) triangle, as (u, v, triangle) in the triangle's
/// winding. Edges are bucketed by their lower vertex (a counting sort), so this is linear in the
/// number of triangles.
fn boundary_edges(n_points: usize, oriented: &[Option<[u32; 3]>]) -> Vec<(u32, u32, u32)> {
    let mut start = vec![0u32; n_points + 1];
    for idx in oriented.iter().flatten() {
        for e in 0..3 {
            start[idx[e].min(idx[(e + 1) % 3]) as usize + 1] += 1;
        }
    }
    for i in 0..n_points {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut slots = vec![(0u32, 0u32, 0u32); start[n_points] as usize];
    for (t, idx) in oriented.iter().enumerate() {
        let Some(idx) = idx else { continue };
        for e in 0..3 {
            let (u, v) = (idx[e], idx[(e + 1) % 3]);
            let lo = u.min(v) as usize;
            slots[fill[lo] as usize] = (u, v, t as u32);
            fill[lo] += 1;
        }
    }
    let mut out = Vec::new();
    for lo in 0..n_points {
        let bucket = &slots[start[lo] as usize..start[lo + 1] as usize];
        for (k, &(u, v, t)) in bucket.iter().enumerate() {
            let other = u.max(v);
            let shared = bucket
                .iter()
                .enumerate()
                .any(|(m, &(a, b, _))| m != k && a.max(b) == other);
            if !shared {
                out.push((u, v, t));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests;
