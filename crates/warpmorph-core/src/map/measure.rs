//! How far a drawn mesh strays from the map it stands for.

use crate::geom::Point;

/// The largest distance between a mesh's piecewise-linear interpolation and the exact map it
/// samples: `values[i]` is the map at `domain[i]`, and inside each triangle the mesh takes the
/// affine combination of its vertices' values. The distance is measured where linear
/// interpolation of a smooth map errs most, at each triangle's three edge midpoints and its
/// centroid, against `exact` there (points where `exact` is undefined are skipped). This is the
/// map the raster engine draws, triangle by triangle, so the bound holds for what is rendered.
pub fn interpolation_error(
    domain: &[Point],
    values: &[Point],
    triangles: &[[u32; 3]],
    exact: impl Fn(Point) -> Option<Point>,
) -> f64 {
    let mut worst = 0.0f64;
    let mut probe = |weights: [f64; 3], t: &[u32; 3]| {
        let mix = |pts: &[Point]| {
            let [a, b, c] = t.map(|i| pts[i as usize]);
            Point::new(
                weights[0] * a.x + weights[1] * b.x + weights[2] * c.x,
                weights[0] * a.y + weights[1] * b.y + weights[2] * c.y,
            )
        };
        if let Some(e) = exact(mix(domain)) {
            let d = e - mix(values);
            worst = worst.max(d.dot(d));
        }
    };
    const THIRD: f64 = 1.0 / 3.0;
    for t in triangles {
        probe([0.5, 0.5, 0.0], t);
        probe([0.0, 0.5, 0.5], t);
        probe([0.5, 0.0, 0.5], t);
        probe([THIRD, THIRD, THIRD], t);
    }
    worst.sqrt()
}

/// The error of what the raster engine draws at every pixel centre of a `width` x `height`
/// image: for each pixel inside triangles of `domain`, the distance between a triangle's linear
/// interpolation of `values` and `exact` there, the largest over the triangles that hold it (a
/// pixel on a shared edge may be drawn by either); `None` for a pixel no triangle covers. Row
/// by row.
pub fn pixel_errors(
    (width, height): (usize, usize),
    domain: &[Point],
    values: &[Point],
    triangles: &[[u32; 3]],
    exact: impl Fn(Point) -> Point,
) -> Vec<Option<f64>> {
    let mut out = vec![None; width * height];
    for t in triangles {
        let d = t.map(|i| domain[i as usize]);
        let v = t.map(|i| values[i as usize]);
        let lo = |f: fn(&Point) -> f64| d.iter().map(f).fold(f64::INFINITY, f64::min);
        let hi = |f: fn(&Point) -> f64| d.iter().map(f).fold(f64::NEG_INFINITY, f64::max);
        let (x0, x1) = (lo(|p| p.x).ceil().max(0.0), hi(|p| p.x).floor());
        let (y0, y1) = (lo(|p| p.y).ceil().max(0.0), hi(|p| p.y).floor());
        if !(x0 <= x1 && y0 <= y1) {
            continue;
        }
        for y in y0 as usize..=(y1 as usize).min(height.saturating_sub(1)) {
            for x in x0 as usize..=(x1 as usize).min(width.saturating_sub(1)) {
                let q = Point::new(x as f64, y as f64);
                let Some(l) = crate::geom::barycentric(d, q) else {
                    continue;
                };
                if l.iter().any(|&w| w < -1e-12) {
                    continue;
                }
                let drawn = Point::new(
                    l[0] * v[0].x + l[1] * v[1].x + l[2] * v[2].x,
                    l[0] * v[0].y + l[1] * v[1].y + l[2] * v[2].y,
                );
                let e = drawn.distance(exact(q));
                let slot = &mut out[y * width + x];
                *slot = Some(slot.map_or(e, |o: f64| o.max(e)));
            }
        }
    }
    out
}

/// [`interpolation_error`] of a lattice of `cols` x `rows` nodes (row by row) triangulated as
/// [`crate::geom::lattice_triangles`] does: the same probes, each edge midpoint visited once.
pub fn lattice_interpolation_error(
    (cols, rows): (usize, usize),
    domain: &[Point],
    values: &[Point],
    exact: impl Fn(Point) -> Option<Point>,
) -> f64 {
    let mut worst = 0.0f64;
    let mut probe = |ks: &[usize], w: f64| {
        let mix = |pts: &[Point]| {
            let (mut x, mut y) = (0.0, 0.0);
            for &k in ks {
                x += w * pts[k].x;
                y += w * pts[k].y;
            }
            Point::new(x, y)
        };
        if let Some(e) = exact(mix(domain)) {
            let d = e - mix(values);
            worst = worst.max(d.dot(d));
        }
    };
    const THIRD: f64 = 1.0 / 3.0;
    for j in 0..rows.saturating_sub(1) {
        for i in 0..cols.saturating_sub(1) {
            let k = j * cols + i;
            let (r, d, rd) = (k + 1, k + cols, k + cols + 1);
            if j == 0 {
                probe(&[k, r], 0.5);
            }
            if i == 0 {
                probe(&[k, d], 0.5);
            }
            probe(&[r, rd], 0.5);
            probe(&[d, rd], 0.5);
            probe(&[k, rd], 0.5);
            probe(&[k, r, rd], THIRD);
            probe(&[k, rd, d], THIRD);
        }
    }
    worst.sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn affine_maps_are_interpolated_exactly_and_curved_ones_are_measured() {
        let domain = vec![
            Point::new(0.0, 0.0),
            Point::new(4.0, 0.0),
            Point::new(0.0, 4.0),
            Point::new(4.0, 4.0),
        ];
        let tris = [[0, 1, 3], [0, 3, 2]];
        let affine = |p: Point| Point::new(2.0 * p.x + p.y + 1.0, p.y - 3.0);
        let values: Vec<Point> = domain.iter().map(|&p| affine(p)).collect();
        let e = interpolation_error(&domain, &values, &tris, |p| Some(affine(p)));
        assert!(e < 1e-12, "{e}");
        // f(x, y) = (x, y + x·y/4) is linear along the cell's edges, so its error is at the
        // diagonal's midpoint (2, 2): exact y = 3, interpolated (0 + 8)/2 = 4.
        let bend = |p: Point| Point::new(p.x, p.y + p.x * p.y / 4.0);
        let values: Vec<Point> = domain.iter().map(|&p| bend(p)).collect();
        let e = interpolation_error(&domain, &values, &tris, |p| Some(bend(p)));
        assert!((e - 1.0).abs() < 1e-12, "{e}");
        // The lattice form probes the same points.
        let g = crate::geom::Grid::regular(9, 7, 4, 3).unwrap();
        let t = crate::geom::lattice_triangles(4, 3);
        let curve = |p: Point| Point::new(p.x + 0.1 * p.y * p.y, p.y + 0.05 * p.x * p.y);
        let v: Vec<Point> = g.points.iter().map(|&p| curve(p)).collect();
        let a = interpolation_error(&g.points, &v, &t, |p| Some(curve(p)));
        let b = lattice_interpolation_error((4, 3), &g.points, &v, |p| Some(curve(p)));
        assert_eq!(a, b);
    }
}
