//! The lattice driver: a plan whose destination mesh is a regular lattice of integer nodes split
//! as [`crate::geom::lattice_triangles`] splits it (a sampled field: TPS, MLS) needs no general
//! rasteriser and no per-triangle maps. Which triangle owns a pixel follows from the node
//! coordinates alone, by the same fill rule the mesh rasteriser applies (tested pixel by pixel);
//! a span's source positions come straight from its triangle's three nodes (legs along the axes,
//! so no inversion); and each row is one run of listed positions for the kernel.

use super::fill::fill;
use super::listed::Rows;
use super::painter::{Painter, SpanMap};
use super::rasterize::BAND_ROWS;
use crate::geom::Point;
use image::RgbaImage;
use rayon::prelude::*;

/// The node columns and rows of a lattice plan, when `dst` is one that this driver can draw:
/// `cols` x `rows` nodes (at least 2 each) at integer positions, the same x in every row and the
/// same y in every column, increasing, from pixel 0 to the image's last pixel on both axes.
pub(crate) fn lattice_axes(
    dst: &[crate::geom::Point],
    (cols, rows): (usize, usize),
    (w, h): (usize, usize),
) -> Option<(Vec<i64>, Vec<i64>)> {
    if cols < 2 || rows < 2 || dst.len() != cols * rows {
        return None;
    }
    let int = |v: f64| (v.fract() == 0.0 && v.abs() < 1e9).then_some(v as i64);
    let xs: Vec<i64> = dst[..cols]
        .iter()
        .map(|p| int(p.x))
        .collect::<Option<_>>()?;
    let ys: Vec<i64> = (0..rows)
        .map(|j| int(dst[j * cols].y))
        .collect::<Option<_>>()?;
    let increasing = |v: &[i64]| v.windows(2).all(|p| p[0] < p[1]);
    let spans =
        xs[0] == 0 && ys[0] == 0 && xs[cols - 1] == w as i64 - 1 && ys[rows - 1] == h as i64 - 1;
    let regular = (0..rows).all(|j| {
        (0..cols).all(|i| {
            let p = dst[j * cols + i];
            p.x == xs[i] as f64 && p.y == ys[j] as f64
        })
    });
    (increasing(&xs) && increasing(&ys) && spans && regular).then_some((xs, ys))
}

/// The spans of row `y` in cell row `j`: (triangle, x0, x1) in order. Cell i owns x in
/// [xs[i], xs[i + 1]) (the last cell its right edge too); inside it the upper triangle (index
/// 2c) owns (x - x0)·h >= (y - y0)·w, the lower one (2c + 1) the rest. The last row belongs to
/// the lower triangles: cell 0 owns [xs[0], xs[1]], cell i > 0 (xs[i], xs[i + 1]]. Pixels on the
/// image's right and bottom edges are the mesh's boundary pixels, which the mesh rasteriser
/// visits one at a time: they are single-pixel spans here too (a span's first position is
/// computed, the rest stepped, so the split matters to the bytes).
fn row_spans(xs: &[i64], ys: &[i64], j: usize, y: i64, out: &mut Vec<(usize, usize, usize)>) {
    out.clear();
    let cols = xs.len();
    let last_row = y == ys[ys.len() - 1];
    let (y0, y1) = (ys[j], ys[j + 1]);
    for i in 0..cols - 1 {
        let c = j * (cols - 1) + i;
        let (x0, x1) = (xs[i], xs[i + 1]);
        if last_row {
            let start = if i == 0 { x0 } else { x0 + 1 };
            for x in start..=x1 {
                out.push((2 * c + 1, x as usize, x as usize + 1));
            }
            continue;
        }
        // First x with (x - x0)·(y1 - y0) >= (y - y0)·(x1 - x0); the last cell stops short of
        // its right edge, a boundary pixel of its own.
        let (num, den) = ((y - y0) * (x1 - x0), y1 - y0);
        let xd = (x0 + (num + den - 1) / den).min(x1);
        if xd > x0 {
            out.push((2 * c + 1, x0 as usize, xd as usize));
        }
        if x1 > xd {
            out.push((2 * c, xd as usize, x1 as usize));
        }
        if i + 2 == cols {
            out.push((2 * c, x1 as usize, x1 as usize + 1));
        }
    }
}

/// A triangle's affine map: its origin node's source position and the slopes along x and y.
type TriangleMap = (Point, (f64, f64), (f64, f64));

/// The affine maps of one cell row's triangles, from the source positions of the lattice's
/// nodes: for each triangle (index 2c + {0, 1} of cell c in the row, as `lattice_triangles`
/// numbers them), its first node's source position and its slopes along x and y. Legs run
/// along the axes, so no triangle is inverted.
#[derive(Default)]
struct RowMaps {
    /// Per triangle of the row.
    maps: Vec<TriangleMap>,
    /// The cell row they are of.
    row: Option<usize>,
}

impl RowMaps {
    fn fill(&mut self, src: &[Point], xs: &[i64], ys: &[i64], j: usize) {
        if self.row == Some(j) {
            return;
        }
        let cols = xs.len();
        let h = (ys[j + 1] - ys[j]) as f64;
        self.maps.clear();
        let slope = |a: usize, b: usize, len: f64| {
            ((src[b].x - src[a].x) / len, (src[b].y - src[a].y) / len)
        };
        for i in 0..cols - 1 {
            let w = (xs[i + 1] - xs[i]) as f64;
            let k = j * cols + i;
            let (r, d, rd) = (k + 1, k + cols, k + cols + 1);
            // Upper triangle k, r, rd: x runs k -> r, y runs r -> rd; lower k, rd, d: x runs
            // d -> rd, y runs k -> d.
            self.maps.push((src[k], slope(k, r, w), slope(r, rd, h)));
            self.maps.push((src[k], slope(d, rd, w), slope(k, d, h)));
        }
        self.row = Some(j);
    }

    /// The source positions of the span of triangle `tri` (of this row) from column `x0` of row
    /// `y`.
    #[inline]
    fn span(&self, xs: &[i64], ys: &[i64], j: usize, tri: usize, x0: usize, y: i64) -> SpanMap {
        let cols = xs.len();
        let local = tri - 2 * j * (cols - 1);
        let (o, ex, ey) = self.maps[local];
        let i = local / 2;
        let (u, v) = ((x0 as i64 - xs[i]) as f64, (y - ys[j]) as f64);
        SpanMap {
            start: (o.x + u * ex.0 + v * ey.0, o.y + u * ex.1 + v * ey.1),
            step: ex,
        }
    }
}

/// Whether triangle `tri`'s three nodes read where they lie.
fn identity_triangle(src: &[Point], dst_x: &[i64], dst_y: &[i64], tri: usize) -> bool {
    let cols = dst_x.len();
    let c = tri / 2;
    let (i, j) = (c % (cols - 1), c / (cols - 1));
    let k = j * cols + i;
    let nodes = if tri % 2 == 0 {
        [(k, i, j), (k + 1, i + 1, j), (k + cols + 1, i + 1, j + 1)]
    } else {
        [
            (k, i, j),
            (k + cols + 1, i + 1, j + 1),
            (k + cols, i, j + 1),
        ]
    };
    nodes
        .iter()
        .all(|&(n, a, b)| src[n] == Point::new(dst_x[a] as f64, dst_y[b] as f64))
}

/// Draws a lattice plan (see [`lattice_axes`]) into `out`: `src_a` are the nodes' source
/// positions in the painter's first source, `src_b` in its second.
pub(crate) fn lattice_bands(
    xs: &[i64],
    ys: &[i64],
    painter: &Painter,
    src_a: &[Point],
    src_b: &[Point],
    out: &mut RgbaImage,
) {
    let w = out.width() as usize;
    let stride = w * 4;
    let src = painter.first().image();
    let same_size = src.dimensions() == out.dimensions();
    let src_raw = src.as_raw();
    let triangles = 2 * (xs.len() - 1) * (ys.len() - 1);
    let identity: Vec<bool> = if painter.blends() || !same_size {
        Vec::new()
    } else {
        (0..triangles)
            .map(|t| identity_triangle(src_a, xs, ys, t))
            .collect()
    };
    let copies = |tri: usize| !identity.is_empty() && identity[tri];
    let listed = painter.lists();
    let buf: &mut [u8] = out.as_mut();
    buf.par_chunks_mut(stride * BAND_ROWS)
        .enumerate()
        .for_each_init(
            || {
                (
                    Rows::default(),
                    Vec::new(),
                    RowMaps::default(),
                    RowMaps::default(),
                )
            },
            |(rows, spans, maps_a, maps_b), (band, chunk)| {
                let y_base = band * BAND_ROWS;
                if listed {
                    rows.clear(chunk.len() / 4);
                }
                let mut j = 0;
                for (r, row) in chunk.chunks_exact_mut(stride).enumerate() {
                    let y = (y_base + r) as i64;
                    while j + 2 < ys.len() && ys[j + 1] <= y {
                        j += 1;
                    }
                    maps_a.fill(src_a, xs, ys, j);
                    if painter.blends() {
                        maps_b.fill(src_b, xs, ys, j);
                    }
                    row_spans(xs, ys, j, y, spans);
                    for &(tri, x0, x1) in spans.iter() {
                        let yu = y as usize;
                        if copies(tri) {
                            row[x0 * 4..x1 * 4].copy_from_slice(
                                &src_raw[yu * stride + x0 * 4..yu * stride + x1 * 4],
                            );
                            continue;
                        }
                        if listed {
                            let first = r * w;
                            let (i, k) = (first + x0, first + x1);
                            let line = maps_a.span(xs, ys, j, tri, x0, y).line();
                            fill(&mut rows.xa[i..k], &mut rows.ya[i..k], line);
                            if painter.blends() {
                                let line = maps_b.span(xs, ys, j, tri, x0, y).line();
                                fill(&mut rows.xb[i..k], &mut rows.yb[i..k], line);
                            }
                            rows.covered.mark(i, k);
                        } else {
                            let ma = maps_a.span(xs, ys, j, tri, x0, y);
                            let mb = if painter.blends() {
                                maps_b.span(xs, ys, j, tri, x0, y)
                            } else {
                                ma
                            };
                            painter.paint(ma, mb, &mut row[x0 * 4..x1 * 4]);
                        }
                    }
                }
                if listed {
                    rows.paint(painter, chunk);
                }
            },
        );
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::{axis_nodes, lattice_triangles, Affine};
    use crate::raster::mesh_driver::mesh_bands;
    use crate::raster::rasterize::MeshRaster;
    use crate::raster::{triangle_maps, BlendSpace, EdgeMode, Filter, Sampling, Source};

    #[test]
    fn every_pixel_has_the_owner_the_mesh_rasteriser_gives_it() {
        for (w, h, step) in [
            (9usize, 7usize, 4usize),
            (10, 10, 3),
            (17, 5, 16),
            (3, 3, 1),
            (512, 512, 4),
        ] {
            let (xs, ys) = (axis_nodes(w, step), axis_nodes(h, step));
            let dst: Vec<Point> = ys
                .iter()
                .flat_map(|&y| xs.iter().map(move |&x| Point::new(x, y)))
                .collect();
            let tris = lattice_triangles(xs.len(), ys.len());
            let raster = MeshRaster::new(&dst, &tris, w, h);
            let mut mesh_owner = vec![usize::MAX; w * h];
            for b in 0..raster.band_count() {
                raster.for_each_span(b, |t, y, x0, x1| {
                    for x in x0..x1 {
                        mesh_owner[y * w + x] = t;
                    }
                });
            }
            let (ax, ay) = lattice_axes(&dst, (xs.len(), ys.len()), (w, h)).unwrap();
            let mut spans = Vec::new();
            let mut j = 0;
            for y in 0..h as i64 {
                while j + 2 < ay.len() && ay[j + 1] <= y {
                    j += 1;
                }
                row_spans(&ax, &ay, j, y, &mut spans);
                let mut seen = vec![usize::MAX; w];
                for &(t, x0, x1) in &spans {
                    seen[x0..x1].iter_mut().for_each(|s| *s = t);
                }
                for x in 0..w {
                    assert_eq!(
                        seen[x],
                        mesh_owner[y as usize * w + x],
                        "{w}x{h} step {step}: pixel ({x}, {y})"
                    );
                }
            }
        }
    }

    #[test]
    fn span_positions_are_the_triangles_affine_maps() {
        let (xs, ys) = (vec![0i64, 5, 9], vec![0i64, 3, 7]);
        let dst: Vec<Point> = ys
            .iter()
            .flat_map(|&y| xs.iter().map(move |&x| Point::new(x as f64, y as f64)))
            .collect();
        let src: Vec<Point> = dst
            .iter()
            .map(|p| Point::new(p.x * 1.3 + p.y * p.y * 0.1, p.y - 0.2 * p.x * p.x))
            .collect();
        let tris = lattice_triangles(3, 3);
        let maps = triangle_maps(&tris, &dst, &src);
        let mut rm = RowMaps::default();
        for (t, m) in maps.iter().enumerate() {
            let j = t / 4;
            rm.fill(&src, &xs, &ys, j);
            for (x0, y) in [(0usize, 0i64), (5, 3), (7, 4), (2, 6)] {
                let s = rm.span(&xs, &ys, j, t, x0, y);
                let e = SpanMap::of_affine(m, x0, y as usize);
                assert!(
                    (s.start.0 - e.start.0).abs() < 1e-9 && (s.start.1 - e.start.1).abs() < 1e-9
                );
                assert!((s.step.0 - e.step.0).abs() < 1e-12 && (s.step.1 - e.step.1).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn lattice_and_mesh_drivers_give_the_same_bytes() {
        let mut rng = crate::testutil::Lcg::new(31);
        for case in 0..40 {
            // One large lattice, where stepped and recomputed positions part often enough to
            // tell a span split wrongly.
            let (w, h, step) = if case == 0 {
                (512, 512, 4)
            } else {
                (
                    2 + (rng.unit() * 70.0) as usize,
                    2 + (rng.unit() * 70.0) as usize,
                    1 + (rng.unit() * 9.0) as usize,
                )
            };
            let (xs, ys) = (axis_nodes(w, step), axis_nodes(h, step));
            let dst: Vec<Point> = ys
                .iter()
                .flat_map(|&y| xs.iter().map(move |&x| Point::new(x, y)))
                .collect();
            let tris = lattice_triangles(xs.len(), ys.len());
            let src_a: Vec<Point> = dst
                .iter()
                .map(|p| Point::new(p.x * 0.9 + (p.y * 0.2).sin() * 3.0, p.y * 0.8137 - 1.0))
                .collect();
            let src_b: Vec<Point> = dst.iter().map(|p| Point::new(p.x + 0.37, p.y)).collect();
            let img = image::RgbaImage::from_fn(w as u32, h as u32, |x, y| {
                image::Rgba([(x * 7) as u8, (y * 5) as u8, ((x * y) % 251) as u8, 255])
            });
            let alpha = image::RgbaImage::from_fn(w as u32, h as u32, |x, y| {
                image::Rgba([(x * 7) as u8, (y * 5) as u8, 9, ((x + y) * 20 % 256) as u8])
            });
            let (sa, sb) = (Source::new(&img), Source::new(&alpha));
            let (ma, mb) = (
                triangle_maps(&tris, &dst, &src_a),
                triangle_maps(&tris, &dst, &src_b),
            );
            let axes = lattice_axes(&dst, (xs.len(), ys.len()), (w, h)).expect("a lattice");
            let raster = MeshRaster::new(&dst, &tris, w, h);
            let identity = vec![Affine::IDENTITY; tris.len()];
            let nearest = Sampling {
                filter: Filter::Nearest,
                edge: EdgeMode::Clamp,
            };
            let bicubic = Sampling {
                filter: Filter::Bicubic,
                edge: EdgeMode::Reflect,
            };
            let blend = Some((&sa, 0.3, BlendSpace::Srgb));
            let plain = Sampling::default();
            let cases = [
                (&sa, None, plain, (&src_a, &src_a), (&ma, &ma)),
                (&sa, blend, plain, (&src_a, &src_b), (&ma, &mb)),
                (&sb, None, bicubic, (&src_a, &src_a), (&ma, &ma)),
                (&sa, None, plain, (&dst, &dst), (&identity, &identity)),
                (&sa, None, nearest, (&src_b, &src_b), (&mb, &mb)),
            ];
            for (k, (first, blend, sampling, nodes, maps)) in cases.into_iter().enumerate() {
                let p = Painter::new(first, blend, sampling);
                let blank =
                    image::RgbaImage::from_pixel(w as u32, h as u32, image::Rgba([1, 2, 3, 4]));
                let (mut by_mesh, mut by_lattice) = (blank.clone(), blank);
                mesh_bands(&raster, &p, maps.0, maps.1, &mut by_mesh);
                lattice_bands(&axes.0, &axes.1, &p, nodes.0, nodes.1, &mut by_lattice);
                // Positions from the nodes and from the inverted triangle maps agree to ~1e-12
                // px: one level at most where a value rounds the other way, and no pixel left
                // out or drawn twice.
                let r = crate::diff::compare(&by_mesh, &by_lattice, 1).unwrap();
                assert_eq!(
                    r.differing, 0,
                    "case {case} ({w}x{h}, step {step}), painter {k}: {r:?}"
                );
                if k == 3 {
                    assert!(by_mesh == by_lattice, "identity copies");
                }
            }
        }
    }
}
