//! Rendering: runs of destination pixels ("spans") pulled from one or two source images and
//! blended. A span's source positions are linear along it (`start + k·step`), which covers both
//! drivers: a triangle mesh (one affine map per triangle) and a dense field interpolated between
//! grid nodes (linear along a row inside a cell).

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

    fn dims(&self) -> (usize, usize) {
        (self.image.width() as usize, self.image.height() as usize)
    }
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

/// Sampling settings.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Sampling {
    /// Reconstruction filter.
    pub filter: Filter,
    /// What is read beyond the source edge.
    pub edge: EdgeMode,
}

/// The source positions of a span: `start` for its first pixel, `step` per pixel after it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpanMap {
    /// Source (x, y) of the first pixel.
    pub start: (f64, f64),
    /// Source step per destination pixel.
    pub step: (f64, f64),
}

impl SpanMap {
    /// The span of row `y` from column `x0` under the destination-to-source map `m`.
    #[inline]
    pub fn of_affine(m: &Affine, x0: usize, y: usize) -> SpanMap {
        let [a, b, c, d, e, f] = m.m;
        let (x, yf) = (x0 as f64, y as f64);
        SpanMap {
            start: (a * x + b * yf + c, d * x + e * yf + f),
            step: (a, d),
        }
    }
}

/// Paints spans from one source, or two blended as `(1 - d)·a + d·b`. The kernel (filter, alpha,
/// the vector fast path) is chosen once here.
pub struct Painter<'a> {
    a: &'a Source<'a>,
    b: Option<(&'a Source<'a>, f32, BlendSpace)>,
    sampling: Sampling,
    premul: bool,
    fast: bool,
}

impl<'a> Painter<'a> {
    /// Paints from `a` alone.
    pub fn one(a: &'a Source<'a>, sampling: Sampling) -> Self {
        Painter::new(a, None, sampling)
    }

    /// Paints `(1 - d)·a + d·b`, mixed in `space`. Both sources must be of one size and kind.
    pub fn two(
        a: &'a Source<'a>,
        b: &'a Source<'a>,
        d: f32,
        space: BlendSpace,
        sampling: Sampling,
    ) -> Self {
        assert_eq!(a.dims(), b.dims(), "sources of one size");
        assert_eq!(
            a.premul.is_some(),
            b.premul.is_some(),
            "sources of one kind"
        );
        Painter::new(a, Some((b, d, space)), sampling)
    }

    fn new(
        a: &'a Source<'a>,
        b: Option<(&'a Source<'a>, f32, BlendSpace)>,
        sampling: Sampling,
    ) -> Self {
        let (w, h) = a.dims();
        let premul = a.premul.is_some();
        let fast = sampling.filter == Filter::Bilinear
            && sampling.edge == EdgeMode::Clamp
            && !premul
            && !matches!(b, Some((_, _, BlendSpace::Linear)))
            && w >= 2
            && h >= 2;
        Painter {
            a,
            b,
            sampling,
            premul,
            fast,
        }
    }

    /// The first source.
    pub fn first(&self) -> &Source<'a> {
        self.a
    }

    /// Whether a second source is blended in.
    pub fn blends(&self) -> bool {
        self.b.is_some()
    }

    /// Fills `out` (RGBA8, `out.len() / 4` pixels) along the span: `ma` in the first source,
    /// `mb` in the second (ignored without one).
    #[inline]
    pub fn paint(&self, ma: SpanMap, mb: SpanMap, out: &mut [u8]) {
        if self.fast {
            let (w, h) = self.a.dims();
            let src = |s: &'a Source<'a>, m: SpanMap| SpanSource {
                raw: s.image.as_raw(),
                start: (m.start.0 as f32, m.start.1 as f32),
                step: (m.step.0 as f32, m.step.1 as f32),
            };
            let b = self.b.map(|(b, d, _)| (src(b, mb), d));
            return fast::span(src(self.a, ma), b, w, h, out);
        }
        match (self.sampling.filter, self.premul) {
            (Filter::Nearest, false) => {
                self.general::<NearestK, _>(ma, mb, out, |s| OpaqueTexels(s.image.as_raw()))
            }
            (Filter::Bilinear, false) => {
                self.general::<BilinearK, _>(ma, mb, out, |s| OpaqueTexels(s.image.as_raw()))
            }
            (Filter::Bicubic, false) => {
                self.general::<BicubicK, _>(ma, mb, out, |s| OpaqueTexels(s.image.as_raw()))
            }
            (Filter::Nearest, true) => self.general::<NearestK, _>(ma, mb, out, premul_ref),
            (Filter::Bilinear, true) => self.general::<BilinearK, _>(ma, mb, out, premul_ref),
            (Filter::Bicubic, true) => self.general::<BicubicK, _>(ma, mb, out, premul_ref),
        }
    }

    #[inline(always)]
    fn general<K: Kernel, T: TexelRef>(
        &self,
        ma: SpanMap,
        mb: SpanMap,
        out: &mut [u8],
        texels: impl Fn(&'a Source<'a>) -> T,
    ) {
        let (w, h) = self.a.dims();
        let ta = texels(self.a);
        let sa = Sampler {
            texels: ta.get(),
            width: w,
            height: h,
            edge: self.sampling.edge,
        };
        let opaque = !self.premul;
        let (mut ax, mut ay) = ma.start;
        match self.b {
            None => {
                for px in out.chunks_exact_mut(4) {
                    px.copy_from_slice(&to_rgba8(K::sample(&sa, ax, ay), opaque));
                    ax += ma.step.0;
                    ay += ma.step.1;
                }
            }
            Some((b, d, space)) => {
                let tb = texels(b);
                let sb = Sampler {
                    texels: tb.get(),
                    ..sa
                };
                let (mut bx, mut by) = mb.start;
                for px in out.chunks_exact_mut(4) {
                    let va = K::sample(&sa, ax, ay);
                    let vb = K::sample(&sb, bx, by);
                    let v = match space {
                        BlendSpace::Srgb => [
                            va[0] + (vb[0] - va[0]) * d,
                            va[1] + (vb[1] - va[1]) * d,
                            va[2] + (vb[2] - va[2]) * d,
                            va[3] + (vb[3] - va[3]) * d,
                        ],
                        BlendSpace::Linear => srgb::blend_linear(va, vb, d),
                    };
                    px.copy_from_slice(&to_rgba8(v, opaque));
                    ax += ma.step.0;
                    ay += ma.step.1;
                    bx += mb.step.0;
                    by += mb.step.1;
                }
            }
        }
    }
}

/// Texels held by value (opaque views) or borrowed (premultiplied copies).
trait TexelRef {
    type Target: Texels;
    fn get(&self) -> &Self::Target;
}

impl<'b> TexelRef for OpaqueTexels<'b> {
    type Target = OpaqueTexels<'b>;
    fn get(&self) -> &Self::Target {
        self
    }
}

impl TexelRef for &PremulTexels {
    type Target = PremulTexels;
    fn get(&self) -> &Self::Target {
        self
    }
}

fn premul_ref<'a>(s: &'a Source<'a>) -> &'a PremulTexels {
    s.premul.as_ref().expect("premultiplied source")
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

/// One warped image of a mesh render: its source and, per destination triangle, the map from
/// destination to source.
pub struct Layer<'a> {
    /// The image read from.
    pub source: &'a Source<'a>,
    /// Destination-to-source map of each triangle.
    pub maps: &'a [Affine],
}

/// What is drawn through the mesh.
pub enum Layers<'a> {
    /// One warped image.
    One(Layer<'a>),
    /// `(1 - d)·first + d·second`.
    Two(Layer<'a>, Layer<'a>, f32, BlendSpace),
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
    let (painter, maps_a, maps_b) = match layers {
        Layers::One(l) => (Painter::one(l.source, sampling), l.maps, l.maps),
        Layers::Two(a, b, d, space) => (
            Painter::two(a.source, b.source, *d, *space, sampling),
            a.maps,
            b.maps,
        ),
    };
    mesh_bands(raster, &painter, maps_a, maps_b, out);
}

fn mesh_bands(
    raster: &MeshRaster,
    painter: &Painter,
    maps_a: &[Affine],
    maps_b: &[Affine],
    out: &mut RgbaImage,
) {
    let stride = raster.width() * 4;
    let src = painter.first().image();
    let same_size = src.width() as usize * 4 == stride;
    let (src_raw, src_h) = (src.as_raw(), src.height() as usize);
    let buf: &mut [u8] = out.as_mut();
    buf.par_chunks_mut(stride * BAND_ROWS)
        .enumerate()
        .for_each(|(band, chunk)| {
            let y_base = band * BAND_ROWS;
            raster.for_each_span(band, |tri, y, x0, x1| {
                let row = &mut chunk[(y - y_base) * stride..][..stride];
                let px = &mut row[x0 * 4..x1 * 4];
                if !painter.blends() && maps_a[tri] == Affine::IDENTITY && same_size && y < src_h {
                    // An identity triangle copies its bytes: exact, alpha and hidden colour included.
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
            let (pa, ma, mb) = match &layers {
                Layers::One(l) => (Painter::one(l.source, Sampling::default()), l.maps, l.maps),
                Layers::Two(a, b, d, s) => (
                    Painter::two(a.source, b.source, *d, *s, Sampling::default()),
                    a.maps,
                    b.maps,
                ),
            };
            assert!(pa.fast, "the default settings take the fast path");
            let slow = Painter { fast: false, ..pa };
            let mut general = RgbaImage::new(w, h);
            mesh_bands(&raster, &slow, ma, mb, &mut general);
            let r = crate::diff::compare(&general, &fast, 1).unwrap();
            assert_eq!(r.differing, 0, "{r:?}");
        }
    }
}
