//! The lattice driver: a plan whose destination mesh is a regular lattice of integer nodes split
//! as [`crate::geom::lattice_triangles`] splits it (a sampled field: TPS, MLS) needs no general
//! rasteriser. Which triangle owns a pixel follows from the node coordinates alone, by the same
//! fill rule the mesh rasteriser applies, so both drivers give the same bytes (tested), and each
//! row is one run of listed positions for the kernel.

use super::fill::fill;
use super::listed::Rows;
use super::painter::{Painter, SpanMap};
use super::rasterize::BAND_ROWS;
use crate::geom::Affine;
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

/// Draws a lattice plan (see [`lattice_axes`]) into `out`, the same bytes as the mesh driver.
pub(crate) fn lattice_bands(
    xs: &[i64],
    ys: &[i64],
    painter: &Painter,
    maps_a: &[Affine],
    maps_b: &[Affine],
    out: &mut RgbaImage,
) {
    let w = out.width() as usize;
    let stride = w * 4;
    let src = painter.first().image();
    let same_size = src.dimensions() == out.dimensions();
    let src_raw = src.as_raw();
    let identity: Vec<bool> = if painter.blends() || !same_size {
        Vec::new()
    } else {
        maps_a.iter().map(|m| *m == Affine::IDENTITY).collect()
    };
    let copies = |tri: usize| !identity.is_empty() && identity[tri];
    let listed = painter.lists();
    let buf: &mut [u8] = out.as_mut();
    buf.par_chunks_mut(stride * BAND_ROWS)
        .enumerate()
        .for_each_init(
            || (Rows::default(), Vec::new()),
            |(rows, spans), (band, chunk)| {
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
                            let line = SpanMap::of_affine(&maps_a[tri], x0, yu).line();
                            fill(&mut rows.xa[i..k], &mut rows.ya[i..k], line);
                            if painter.blends() {
                                let line = SpanMap::of_affine(&maps_b[tri], x0, yu).line();
                                fill(&mut rows.xb[i..k], &mut rows.yb[i..k], line);
                            }
                            rows.covered.mark(i, k);
                        } else {
                            let ma = SpanMap::of_affine(&maps_a[tri], x0, yu);
                            let mb = SpanMap::of_affine(&maps_b[tri], x0, yu);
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
    use crate::geom::{axis_nodes, lattice_triangles, Point};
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
            for (k, (first, blend, sampling, a, b)) in [
                (&sa, None, Sampling::default(), &ma, &ma),
                (
                    &sa,
                    Some((&sa, 0.3, BlendSpace::Srgb)),
                    Sampling::default(),
                    &ma,
                    &mb,
                ),
                (
                    &sb,
                    None,
                    Sampling {
                        filter: Filter::Bicubic,
                        edge: EdgeMode::Reflect,
                    },
                    &ma,
                    &ma,
                ),
                (&sa, None, Sampling::default(), &identity, &identity),
                (
                    &sa,
                    None,
                    Sampling {
                        filter: Filter::Nearest,
                        edge: EdgeMode::Clamp,
                    },
                    &mb,
                    &mb,
                ),
            ]
            .into_iter()
            .enumerate()
            {
                let p = Painter::new(first, blend, sampling);
                let blank =
                    image::RgbaImage::from_pixel(w as u32, h as u32, image::Rgba([1, 2, 3, 4]));
                let (mut by_mesh, mut by_lattice) = (blank.clone(), blank);
                mesh_bands(&raster, &p, a, b, &mut by_mesh);
                lattice_bands(&axes.0, &axes.1, &p, a, b, &mut by_lattice);
                assert!(
                    by_mesh == by_lattice,
                    "case {case} ({w}x{h}, step {step}), painter {k}"
                );
            }
        }
    }
}
