//! Rendering a destination mesh: each pixel is pulled from one or two source images through its
//! triangle's inverse affine map, and the two are blended.

use super::fast::{self, SpanSource};
use super::rasterize::{MeshRaster, BAND_ROWS};
use super::sample::{
    to_rgba8, EdgeMode, Filter, OpaqueTexels, PremulTexels, Rgbaf, Sampler, Texels,
};
use super::srgb;
use crate::geom::Affine;
use image::RgbaImage;
use rayon::prelude::*;

/// A source image prepared for sampling.
pub struct Source<'a> {
    image: &'a RgbaImage,
    premul: Option<PremulTexels>,
}

impl<'a> Source<'a> {
    /// Prepares `image`; `with_alpha` premultiplies it (needed whenever any input has alpha, so
    /// that both layers of a blend are of one kind).
    pub fn new(image: &'a RgbaImage, with_alpha: bool) -> Self {
        Source {
            image,
            premul: with_alpha.then(|| PremulTexels::new(image)),
        }
    }

    /// The image itself.
    pub fn image(&self) -> &RgbaImage {
        self.image
    }
}

/// One warped image: its source and, per destination triangle, the map from destination to source.
pub struct Layer<'a> {
    /// The image read from.
    pub source: &'a Source<'a>,
    /// Destination-to-source map of each triangle.
    pub maps: &'a [Affine],
}

/// How two layers are mixed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BlendSpace {
    /// Mix the 8-bit sRGB values (what most tools do).
    #[default]
    Srgb,
    /// Mix in linear light.
    Linear,
}

/// What is drawn through the mesh.
pub enum Layers<'a> {
    /// One warped image.
    One(Layer<'a>),
    /// `(1 - d)·first + d·second`.
    Two(Layer<'a>, Layer<'a>, f32, BlendSpace),
}

/// Sampling settings.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Sampling {
    /// Reconstruction filter.
    pub filter: Filter,
    /// What is read beyond the source edge.
    pub edge: EdgeMode,
}

trait Kernel: Sync {
    fn sample<T: Texels>(s: &Sampler<T>, x: f64, y: f64) -> Rgbaf;
}
struct NearestK;
struct BilinearK;
struct BicubicK;
impl Kernel for NearestK {
    #[inline(always)]
    fn sample<T: Texels>(s: &Sampler<T>, x: f64, y: f64) -> Rgbaf {
        s.nearest(x, y)
    }
}
impl Kernel for BilinearK {
    #[inline(always)]
    fn sample<T: Texels>(s: &Sampler<T>, x: f64, y: f64) -> Rgbaf {
        s.bilinear(x, y)
    }
}
impl Kernel for BicubicK {
    #[inline(always)]
    fn sample<T: Texels>(s: &Sampler<T>, x: f64, y: f64) -> Rgbaf {
        s.bicubic(x, y)
    }
}

/// Renders `layers` through `raster` into a new image of the raster's size. Pixels outside the
/// mesh are transparent. The result does not depend on the number of threads.
pub fn render(raster: &MeshRaster, layers: &Layers, sampling: Sampling) -> RgbaImage {
    let (w, h) = (raster.width(), raster.height());
    let mut out = RgbaImage::new(w as u32, h as u32);
    render_into(raster, layers, sampling, &mut out);
    out
}

/// [`render`] into an existing image of the raster's size (its uncovered pixels are left alone).
pub fn render_into(raster: &MeshRaster, layers: &Layers, sampling: Sampling, out: &mut RgbaImage) {
    assert_eq!(
        (out.width() as usize, out.height() as usize),
        (raster.width(), raster.height())
    );
    let premul = match layers {
        Layers::One(l) => l.source.premul.is_some(),
        Layers::Two(a, b, ..) => {
            assert_eq!(a.source.premul.is_some(), b.source.premul.is_some());
            a.source.premul.is_some()
        }
    };
    let (sw, sh) = match layers {
        Layers::One(l) => l.source.image.dimensions(),
        Layers::Two(a, ..) => a.source.image.dimensions(),
    };
    let fast_blend = !matches!(layers, Layers::Two(_, _, _, BlendSpace::Linear));
    if sampling.filter == Filter::Bilinear
        && sampling.edge == EdgeMode::Clamp
        && !premul
        && fast_blend
        && sw >= 2
        && sh >= 2
    {
        return fast_bands(raster, layers, out);
    }
    render_general(raster, layers, sampling, premul, out)
}

/// The general path (any filter, edge mode, alpha, blend), which [`render_into`] bypasses for
/// the default settings.
fn render_general(
    raster: &MeshRaster,
    layers: &Layers,
    sampling: Sampling,
    premul: bool,
    out: &mut RgbaImage,
) {
    match (sampling.filter, premul) {
        (Filter::Nearest, false) => run::<NearestK, false>(raster, layers, sampling.edge, out),
        (Filter::Nearest, true) => run::<NearestK, true>(raster, layers, sampling.edge, out),
        (Filter::Bilinear, false) => run::<BilinearK, false>(raster, layers, sampling.edge, out),
        (Filter::Bilinear, true) => run::<BilinearK, true>(raster, layers, sampling.edge, out),
        (Filter::Bicubic, false) => run::<BicubicK, false>(raster, layers, sampling.edge, out),
        (Filter::Bicubic, true) => run::<BicubicK, true>(raster, layers, sampling.edge, out),
    }
}

fn run<K: Kernel, const PREMUL: bool>(
    raster: &MeshRaster,
    layers: &Layers,
    edge: EdgeMode,
    out: &mut RgbaImage,
) {
    if PREMUL {
        match layers {
            Layers::One(l) => bands::<K, _>(raster, out, edge, &[(l, premul_of(l))], None),
            Layers::Two(a, b, d, space) => bands::<K, _>(
                raster,
                out,
                edge,
                &[(a, premul_of(a)), (b, premul_of(b))],
                Some((*d, *space)),
            ),
        }
    } else {
        match layers {
            Layers::One(l) => {
                let t = OpaqueTexels(l.source.image.as_raw());
                bands::<K, _>(raster, out, edge, &[(l, &t)], None)
            }
            Layers::Two(a, b, d, space) => {
                let ta = OpaqueTexels(a.source.image.as_raw());
                let tb = OpaqueTexels(b.source.image.as_raw());
                bands::<K, _>(raster, out, edge, &[(a, &ta), (b, &tb)], Some((*d, *space)))
            }
        }
    }
}

fn premul_of<'a>(l: &'a Layer) -> &'a PremulTexels {
    l.source.premul.as_ref().expect("premultiplied source")
}

fn bands<K: Kernel, T: Texels>(
    raster: &MeshRaster,
    out: &mut RgbaImage,
    edge: EdgeMode,
    layers: &[(&Layer, &T)],
    blend: Option<(f32, BlendSpace)>,
) {
    let w = raster.width();
    let samplers: Vec<(Sampler<T>, &Layer)> = layers
        .iter()
        .map(|&(l, t)| {
            let img = l.source.image;
            let s = Sampler {
                texels: t,
                width: img.width() as usize,
                height: img.height() as usize,
                edge,
            };
            (s, l)
        })
        .collect();
    let stride = w * 4;
    let buf: &mut [u8] = out.as_mut();
    buf.par_chunks_mut(stride * BAND_ROWS)
        .enumerate()
        .for_each(|(band, chunk)| {
            let y_base = band * BAND_ROWS;
            raster.for_each_span(band, |tri, y, x0, x1| {
                let row = &mut chunk[(y - y_base) * stride..][..stride];
                match (&samplers[..], blend) {
                    ([(s, l)], _) => span_one::<K, T>(s, l, tri, y, x0, x1, row),
                    ([(sa, la), (sb, lb)], Some((d, space))) => {
                        span_two::<K, T>([sa, sb], [la, lb], d, space, tri, y, x0, x1, row)
                    }
                    _ => unreachable!("one layer, or two with a blend"),
                }
            });
        });
}

/// The default case, bilinear with clamped edges on opaque images: the vector span kernel.
fn fast_bands<'a>(raster: &MeshRaster, layers: &'a Layers<'a>, out: &mut RgbaImage) {
    let stride = raster.width() * 4;
    let (one, two, d) = match layers {
        Layers::One(l) => (l, None, 0.0),
        Layers::Two(a, b, d, _) => (a, Some(b), *d),
    };
    let (w, h) = one.source.image.dimensions();
    let (w, h) = (w as usize, h as usize);
    let buf: &mut [u8] = out.as_mut();
    buf.par_chunks_mut(stride * BAND_ROWS)
        .enumerate()
        .for_each(|(band, chunk)| {
            let y_base = band * BAND_ROWS;
            raster.for_each_span(band, |tri, y, x0, x1| {
                let row = &mut chunk[(y - y_base) * stride..][..stride];
                let out = &mut row[x0 * 4..x1 * 4];
                let src = |l: &'a Layer<'a>| -> SpanSource<'a> {
                    let m = &l.maps[tri];
                    let (sx, sy, dx, dy) = row_start(m, x0, y);
                    SpanSource {
                        raw: l.source.image.as_raw(),
                        start: (sx as f32, sy as f32),
                        step: (dx as f32, dy as f32),
                    }
                };
                match two {
                    None if one.maps[tri] == Affine::IDENTITY && w * 4 == stride && y < h => {
                        // An identity triangle copies its bytes exactly.
                        out.copy_from_slice(
                            &one.source.image.as_raw()[(y * w + x0) * 4..(y * w + x1) * 4],
                        );
                    }
                    None => fast::span(src(one), None, w, h, out),
                    Some(b) => fast::span(src(one), Some((src(b), d)), w, h, out),
                }
            });
        });
}

/// Source positions along a row, stepped incrementally: (x, y) then (x + a, y + d), ...
#[inline(always)]
fn row_start(m: &Affine, x0: usize, y: usize) -> (f64, f64, f64, f64) {
    let [a, b, c, d, e, f] = m.m;
    let (x, yf) = (x0 as f64, y as f64);
    (a * x + b * yf + c, d * x + e * yf + f, a, d)
}

#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn span_one<K: Kernel, T: Texels>(
    s: &Sampler<T>,
    l: &Layer,
    tri: usize,
    y: usize,
    x0: usize,
    x1: usize,
    row: &mut [u8],
) {
    let m = &l.maps[tri];
    if *m == Affine::IDENTITY && s.width * 4 == row.len() && y < s.height {
        // An identity triangle copies its source bytes: exact, alpha and hidden colour included.
        let src = l.source.image.as_raw();
        row[x0 * 4..x1 * 4].copy_from_slice(&src[(y * s.width + x0) * 4..(y * s.width + x1) * 4]);
        return;
    }
    let (mut sx, mut sy, dx, dy) = row_start(m, x0, y);
    for px in row[x0 * 4..x1 * 4].chunks_exact_mut(4) {
        let v = K::sample(s, sx, sy);
        px.copy_from_slice(&to_rgba8(v, T::OPAQUE));
        sx += dx;
        sy += dy;
    }
}

#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn span_two<K: Kernel, T: Texels>(
    s: [&Sampler<T>; 2],
    l: [&Layer; 2],
    d: f32,
    space: BlendSpace,
    tri: usize,
    y: usize,
    x0: usize,
    x1: usize,
    row: &mut [u8],
) {
    let (mut ax, mut ay, adx, ady) = row_start(&l[0].maps[tri], x0, y);
    let (mut bx, mut by, bdx, bdy) = row_start(&l[1].maps[tri], x0, y);
    for px in row[x0 * 4..x1 * 4].chunks_exact_mut(4) {
        let va = K::sample(s[0], ax, ay);
        let vb = K::sample(s[1], bx, by);
        let v = match space {
            BlendSpace::Srgb => [
                va[0] + (vb[0] - va[0]) * d,
                va[1] + (vb[1] - va[1]) * d,
                va[2] + (vb[2] - va[2]) * d,
                va[3] + (vb[3] - va[3]) * d,
            ],
            BlendSpace::Linear => srgb::blend_linear(va, vb, d),
        };
        px.copy_from_slice(&to_rgba8(v, T::OPAQUE));
        ax += adx;
        ay += ady;
        bx += bdx;
        by += bdy;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Point;
    use crate::mesh::delaunay;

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
        let maps_a = crate::warp::piecewise::triangle_maps(&tris, &dst, &src_a);
        let maps_b = crate::warp::piecewise::triangle_maps(&tris, &dst, &src_b);
        let raster = MeshRaster::new(&dst, &tris, w as usize, h as usize);
        let (sa, sb) = (Source::new(&a, false), Source::new(&b, false));
        let la = || Layer {
            source: &sa,
            maps: &maps_a,
        };
        let lb = || Layer {
            source: &sb,
            maps: &maps_b,
        };
        for layers in [
            Layers::One(la()),
            Layers::Two(la(), lb(), 0.35, BlendSpace::Srgb),
        ] {
            let fast = render(&raster, &layers, Sampling::default());
            let mut general = RgbaImage::new(w, h);
            render_general(&raster, &layers, Sampling::default(), false, &mut general);
            let r = crate::diff::compare(&general, &fast, 1).unwrap();
            assert_eq!(r.differing, 0, "{r:?}");
        }
    }
}
