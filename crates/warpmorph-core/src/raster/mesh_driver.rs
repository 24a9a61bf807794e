//! The mesh driver: a destination triangle mesh rasterised band by band (in parallel, with
//! bytes that do not depend on the thread count), each triangle's pixels pulled through its
//! affine destination-to-source map by a [`Painter`].

use super::fill::fill;
use super::listed::Rows;
use super::painter::{Painter, SpanMap};
use super::rasterize::{MeshRaster, BAND_ROWS};
use crate::geom::Affine;
use rayon::prelude::*;

/// Below this many pixels per triangle (spans of some 30 pixels or fewer), a fine mesh is drawn
/// row by row from listed positions rather than span by span.
const LISTED_BELOW: usize = 1024;

/// Draws the mesh into `out` (of the raster's size): `maps_a` per triangle into the painter's
/// first source, `maps_b` into its second. Pixels outside the mesh are left alone.
pub(crate) fn mesh_bands(
    raster: &MeshRaster,
    painter: &Painter,
    maps_a: &[Affine],
    maps_b: &[Affine],
    out: &mut image::RgbaImage,
) {
    let listed = painter.lists() && raster.pixels_per_triangle() < LISTED_BELOW;
    mesh_bands_by(raster, painter, maps_a, maps_b, out, listed)
}

/// [`mesh_bands`] span by span, or (`listed`, only with [`Painter::lists`]) from listed
/// positions row by row: the same bytes either way.
pub(crate) fn mesh_bands_by(
    raster: &MeshRaster,
    painter: &Painter,
    maps_a: &[Affine],
    maps_b: &[Affine],
    out: &mut image::RgbaImage,
    listed: bool,
) {
    let stride = raster.width() * 4;
    let src = painter.first().image();
    let same_size = src.width() as usize * 4 == stride;
    let (src_raw, src_h) = (src.as_raw(), src.height() as usize);
    // An identity triangle of a single warp copies its bytes: exact, alpha and hidden colour
    // included.
    let identity: Vec<bool> = if painter.blends() || !same_size {
        Vec::new()
    } else {
        maps_a.iter().map(|m| *m == Affine::IDENTITY).collect()
    };
    let copies = |tri: usize, y: usize| !identity.is_empty() && identity[tri] && y < src_h;
    let buf: &mut [u8] = out.as_mut();
    if listed {
        // Fill the band's positions span by span, then sample it in long runs.
        let w = raster.width();
        buf.par_chunks_mut(stride * BAND_ROWS)
            .enumerate()
            .for_each_init(Rows::default, |rows, (band, chunk)| {
                let y_base = band * BAND_ROWS;
                rows.clear(chunk.len() / 4);
                raster.for_each_span(
                    band,
                    // Inlined into the walk: a call per span of ~5 pixels cost 6 % of a mesh warp.
                    #[inline(always)]
                    |tri, y, x0, x1| {
                        let first = (y - y_base) * w;
                        if copies(tri, y) {
                            chunk[(first + x0) * 4..(first + x1) * 4].copy_from_slice(
                                &src_raw[y * stride + x0 * 4..y * stride + x1 * 4],
                            );
                            return;
                        }
                        let (i, j) = (first + x0, first + x1);
                        let line = SpanMap::of_affine(&maps_a[tri], x0, y).line();
                        fill(&mut rows.xa[i..j], &mut rows.ya[i..j], line);
                        if painter.blends() {
                            let line = SpanMap::of_affine(&maps_b[tri], x0, y).line();
                            fill(&mut rows.xb[i..j], &mut rows.yb[i..j], line);
                        }
                        rows.covered.mark(i, j);
                    },
                );
                rows.paint(painter, chunk);
            });
        return;
    }
    buf.par_chunks_mut(stride * BAND_ROWS)
        .enumerate()
        .for_each(|(band, chunk)| {
            let y_base = band * BAND_ROWS;
            raster.for_each_span(band, |tri, y, x0, x1| {
                let row = &mut chunk[(y - y_base) * stride..][..stride];
                let px = &mut row[x0 * 4..x1 * 4];
                if copies(tri, y) {
                    px.copy_from_slice(&src_raw[y * stride + x0 * 4..y * stride + x1 * 4]);
                    return;
                }
                let ma = SpanMap::of_affine(&maps_a[tri], x0, y);
                let mb = SpanMap::of_affine(&maps_b[tri], x0, y);
                painter.paint(ma, mb, px);
            });
        });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Point;
    use crate::mesh::delaunay;
    use crate::raster::{triangle_maps, BlendSpace, Sampling, Source};
    use image::RgbaImage;

    #[test]
    fn the_fast_path_agrees_with_the_general_sampler() {
        let (w, h) = (70u32, 50u32);
        let a = RgbaImage::from_fn(w, h, |x, y| {
            image::Rgba([(x * 3) as u8, (y * 5) as u8, ((x * y) % 251) as u8, 255])
        });
        let b = RgbaImage::from_fn(w, h, |x, y| {
            image::Rgba([((x + y) * 2) as u8, 90, (x * 7 % 256) as u8, 255])
        });
        let mut dst = vec![
            Point::new(0.0, 0.0),
            Point::new(69.0, 0.0),
            Point::new(0.0, 49.0),
            Point::new(69.0, 49.0),
        ];
        for i in 0..30 {
            dst.push(Point::new(
                3.0 + (i * 37 % 63) as f64 + 0.3,
                2.0 + (i * 17 % 45) as f64 + 0.7,
            ));
        }
        let tris = delaunay(&dst).unwrap();
        let src_a: Vec<Point> = dst
            .iter()
            .map(|p| Point::new(p.x * 0.93 + 2.1, p.y * 1.04 - 1.3))
            .collect();
        let src_b: Vec<Point> = dst
            .iter()
            .map(|p| Point::new(p.x + (p.y * 0.2).sin() * 3.0, p.y))
            .collect();
        let maps_a = triangle_maps(&tris, &dst, &src_a);
        let maps_b = triangle_maps(&tris, &dst, &src_b);
        let raster = MeshRaster::new(&dst, &tris, w as usize, h as usize);
        let (sa, sb) = (Source::new(&a), Source::new(&b));
        for blend in [None, Some((&sb, 0.35f32, BlendSpace::Srgb))] {
            let p = Painter::new(&sa, blend, Sampling::default());
            assert!(p.lists(), "the default settings take the fast path");
            let mut fast = RgbaImage::new(w, h);
            mesh_bands(&raster, &p, &maps_a, &maps_b, &mut fast);
            let slow = Painter::new(&sa, blend, Sampling::default()).general();
            let mut general = RgbaImage::new(w, h);
            mesh_bands(&raster, &slow, &maps_a, &maps_b, &mut general);
            let r = crate::diff::compare(&general, &fast, 1).unwrap();
            assert_eq!(r.differing, 0, "{r:?}");
        }
    }

    #[test]
    fn listed_positions_and_spans_give_the_same_bytes() {
        let (w, h) = (90u32, 64u32);
        let mut rng = crate::testutil::Lcg::new(21);
        let mut img = || {
            let v: Vec<u8> = (0..w * h)
                .flat_map(|_| {
                    [0, 0, 0]
                        .map(|_: u8| (rng.unit() * 256.0) as u8)
                        .into_iter()
                        .chain([255])
                })
                .collect();
            RgbaImage::from_raw(w, h, v).unwrap()
        };
        let (a, b) = (img(), img());
        let (sa, sb) = (Source::new(&a), Source::new(&b));
        for corners in [true, false] {
            let mut dst: Vec<Point> = if corners {
                vec![
                    Point::new(0.0, 0.0),
                    Point::new(89.0, 0.0),
                    Point::new(0.0, 63.0),
                    Point::new(89.0, 63.0),
                ]
            } else {
                Vec::new()
            };
            for _ in 0..60 {
                dst.push(Point::new(5.0 + rng.unit() * 80.0, 5.0 + rng.unit() * 55.0));
            }
            let tris = delaunay(&dst).unwrap();
            let src: Vec<Point> = dst
                .iter()
                .map(|p| Point::new(p.x + (p.y * 0.3).sin() * 4.0, p.y * 0.97 + 1.0))
                .collect();
            let maps = triangle_maps(&tris, &dst, &src);
            let identity = vec![Affine::IDENTITY; tris.len()];
            let raster = MeshRaster::new(&dst, &tris, w as usize, h as usize);
            let s = Sampling::default();
            let painters = [
                (Painter::new(&sa, None, s), &maps, &maps),
                (Painter::new(&sa, None, s), &identity, &identity),
                (
                    Painter::new(&sa, Some((&sb, 0.6, BlendSpace::Srgb)), s),
                    &maps,
                    &identity,
                ),
            ];
            for (painter, ma, mb) in &painters {
                let blank = RgbaImage::from_pixel(w, h, image::Rgba([7, 8, 9, 10]));
                let (mut spans, mut listed) = (blank.clone(), blank);
                mesh_bands_by(&raster, painter, ma, mb, &mut spans, false);
                mesh_bands_by(&raster, painter, ma, mb, &mut listed, true);
                assert!(spans == listed, "corners {corners}");
                // Without the corners some pixels stay as they were.
                let kept = spans.pixels().filter(|p| p.0 == [7, 8, 9, 10]).count();
                assert_eq!(kept == 0, corners);
            }
        }
    }

    #[test]
    fn both_kernels_blend_an_image_with_itself_into_itself() {
        use crate::raster::kernel::Kernel;
        let (w, h) = (75u32, 41u32);
        let mut rng = crate::testutil::Lcg::new(4);
        let raw: Vec<u8> = (0..w * h)
            .flat_map(|_| {
                [0u8; 3]
                    .map(|_| (rng.unit() * 256.0) as u8)
                    .into_iter()
                    .chain([255])
            })
            .collect();
        let img = RgbaImage::from_raw(w, h, raw).unwrap();
        let mut pts = vec![
            Point::new(0.0, 0.0),
            Point::new(74.0, 0.0),
            Point::new(0.0, 40.0),
            Point::new(74.0, 40.0),
        ];
        for _ in 0..40 {
            pts.push(Point::new(1.0 + rng.unit() * 72.0, 1.0 + rng.unit() * 38.0));
        }
        let tris = delaunay(&pts).unwrap();
        let id = vec![Affine::IDENTITY; tris.len()];
        let raster = MeshRaster::new(&pts, &tris, w as usize, h as usize);
        let src = Source::new(&img);
        let mut kernels = vec![Kernel::Portable];
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("sse4.1") {
            kernels.push(Kernel::Sse41);
        }
        for k in kernels {
            for listed in [false, true] {
                let p = Painter::new(
                    &src,
                    Some((&src, 0.5, BlendSpace::Srgb)),
                    Sampling::default(),
                )
                .with_kernel(k);
                let mut out = RgbaImage::new(w, h);
                mesh_bands_by(&raster, &p, &id, &id, &mut out, listed);
                assert!(out == img, "{k:?}, listed {listed}");
            }
        }
    }
}
