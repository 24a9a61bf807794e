//! Rendering: runs of destination pixels ("spans") pulled from one or two source images and
//! blended. A span's source positions are linear along it (`start + k·step`), which covers both
//! drivers: a triangle mesh (one affine map per triangle) and a dense field interpolated between
//! grid nodes (linear along a row inside a cell).

use super::fast::{self, Line, Listed, SpanSource};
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
    /// The positions in the f32 form of the fast kernels.
    #[inline]
    pub fn line(&self) -> Line {
        Line {
            start: (self.start.0 as f32, self.start.1 as f32),
            step: (self.step.0 as f32, self.step.1 as f32),
        }
    }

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

    /// Whether runs can be painted from listed positions ([`Painter::paint_listed`]).
    pub fn lists(&self) -> bool {
        self.fast
    }

    /// Fills `out` (RGBA8, `out.len() / 4` pixels) from per-pixel source positions: `a` in the
    /// first source, `b` in the second (ignored without one). Only when [`Painter::lists`]; the
    /// bytes equal [`Painter::paint`]'s for the same positions.
    #[inline]
    pub fn paint_listed(&self, a: Listed, b: Listed, out: &mut [u8]) {
        assert!(self.fast, "listed positions take the fast kernel only");
        let (w, h) = self.a.dims();
        let a = fast::RunSource {
            raw: self.a.image.as_raw(),
            track: a,
        };
        let b = self.b.map(|(s, d, _)| {
            let raw = s.image.as_raw();
            (fast::RunSource { raw, track: b }, d)
        });
        fast::span(a, b, w, h, out)
    }

    /// Fills `out` (RGBA8, `out.len() / 4` pixels) along the span: `ma` in the first source,
    /// `mb` in the second (ignored without one).
    #[inline]
    pub fn paint(&self, ma: SpanMap, mb: SpanMap, out: &mut [u8]) {
        if self.fast {
            let (w, h) = self.a.dims();
            let src = |s: &'a Source<'a>, m: SpanMap| SpanSource {
                raw: s.image.as_raw(),
                track: m.line(),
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

/// Below this many pixels per triangle (spans of some 30 pixels or fewer), a fine mesh is drawn
/// row by row from listed positions rather than span by span.
const LISTED_BELOW: usize = 1024;

fn mesh_bands(
    raster: &MeshRaster,
    painter: &Painter,
    maps_a: &[Affine],
    maps_b: &[Affine],
    out: &mut RgbaImage,
) {
    let listed = painter.lists() && raster.pixels_per_triangle() < LISTED_BELOW;
    mesh_bands_by(raster, painter, maps_a, maps_b, out, listed)
}

/// [`mesh_bands`] span by span, or (`listed`, only with [`Painter::lists`]) from listed positions
/// row by row: the same bytes either way.
fn mesh_bands_by(
    raster: &MeshRaster,
    painter: &Painter,
    maps_a: &[Affine],
    maps_b: &[Affine],
    out: &mut RgbaImage,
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

/// The positions `line.point(k)` into `xs`, `ys` (the same values, four at a time).
#[inline]
fn fill(xs: &mut [f32], ys: &mut [f32], line: Line) {
    let n = xs.len();
    let ys = &mut ys[..n];
    let mut k = 0;
    #[cfg(target_arch = "x86_64")]
    // SAFETY: SSE2 is part of x86-64; the stores stay inside the slices (k + 4 <= n).
    unsafe {
        use std::arch::x86_64::*;
        let (sx, sy) = (_mm_set1_ps(line.start.0), _mm_set1_ps(line.start.1));
        let (dx, dy) = (_mm_set1_ps(line.step.0), _mm_set1_ps(line.step.1));
        let mut kv = _mm_setr_ps(0.0, 1.0, 2.0, 3.0);
        while k + 4 <= n {
            _mm_storeu_ps(xs.as_mut_ptr().add(k), _mm_add_ps(sx, _mm_mul_ps(kv, dx)));
            _mm_storeu_ps(ys.as_mut_ptr().add(k), _mm_add_ps(sy, _mm_mul_ps(kv, dy)));
            kv = _mm_add_ps(kv, _mm_set1_ps(4.0));
            k += 4;
        }
    }
    for k in k..n {
        (xs[k], ys[k]) = fast::Track::point(&line, k);
    }
}

/// A set of pixel indices, one bit each.
#[derive(Default)]
struct Bits(Vec<u64>);

impl Bits {
    fn clear(&mut self, n: usize) {
        self.0.clear();
        self.0.resize(n.div_ceil(64), 0);
    }

    /// Adds `i..j`.
    #[inline]
    fn mark(&mut self, i: usize, j: usize) {
        let (mut i, words) = (i, &mut self.0);
        while i < j {
            let (w, b) = (i / 64, i % 64);
            let n = (64 - b).min(j - i);
            words[w] |= (u64::MAX >> (64 - n)) << b;
            i += n;
        }
    }

    /// The runs `i..j` of consecutive members, in order.
    fn runs(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        let n = self.0.len() * 64;
        let bit = move |i: usize| self.0[i / 64] >> (i % 64) & 1 == 1;
        // The next index at or after `i` whose bit is `want`, or n.
        let seek = move |mut i: usize, want: bool| {
            while i < n {
                let word = if want {
                    self.0[i / 64]
                } else {
                    !self.0[i / 64]
                } >> (i % 64);
                if word != 0 {
                    return i + word.trailing_zeros() as usize;
                }
                i = (i / 64 + 1) * 64;
            }
            n
        };
        let mut at = 0;
        std::iter::from_fn(move || {
            let i = seek(at, true);
            if i >= n {
                return None;
            }
            debug_assert!(bit(i));
            let j = seek(i, false);
            at = j;
            Some((i, j))
        })
    }
}

/// A band's source positions per pixel (both layers) and which pixels are to be sampled.
#[derive(Default)]
struct Rows {
    xa: Vec<f32>,
    ya: Vec<f32>,
    xb: Vec<f32>,
    yb: Vec<f32>,
    covered: Bits,
}

impl Rows {
    fn clear(&mut self, pixels: usize) {
        for v in [&mut self.xa, &mut self.ya, &mut self.xb, &mut self.yb] {
            v.resize(pixels, 0.0);
        }
        self.covered.clear(pixels);
    }

    /// Paints every run of covered pixels into `chunk` (whole rows of the grid, so a run may
    /// go on from one row into the next).
    fn paint(&self, painter: &Painter, chunk: &mut [u8]) {
        for (i, j) in self.covered.runs() {
            let (a, b) = (
                Listed {
                    xs: &self.xa[i..j],
                    ys: &self.ya[i..j],
                },
                Listed {
                    xs: &self.xb[i..j],
                    ys: &self.yb[i..j],
                },
            );
            painter.paint_listed(a, b, &mut chunk[i * 4..j * 4]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bit_runs_are_the_marked_ranges_merged() {
        let mut rng = crate::testutil::Lcg::new(11);
        for _ in 0..200 {
            let n = 1 + (rng.unit() * 300.0) as usize;
            let (mut bits, mut want) = (Bits::default(), vec![false; n]);
            bits.clear(n);
            for _ in 0..(rng.unit() * 8.0) as usize {
                let i = (rng.unit() * n as f64) as usize;
                let j = (i + (rng.unit() * 90.0) as usize).min(n);
                bits.mark(i, j);
                want[i..j].iter_mut().for_each(|c| *c = true);
            }
            let mut got = vec![false; n];
            let mut last_end = None;
            for (i, j) in bits.runs() {
                assert!(
                    i < j && j <= n && last_end.is_none_or(|e| e < i),
                    "runs merged, in order"
                );
                got[i..j].iter_mut().for_each(|c| *c = true);
                last_end = Some(j);
            }
            assert_eq!(got, want);
        }
    }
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
        let (sa, sb) = (Source::new(&a, false), Source::new(&b, false));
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
            let maps = crate::warp::piecewise::triangle_maps(&tris, &dst, &src);
            let identity = vec![Affine::IDENTITY; tris.len()];
            let raster = MeshRaster::new(&dst, &tris, w as usize, h as usize);
            let painters = [
                (Painter::one(&sa, Sampling::default()), &maps, &maps),
                (Painter::one(&sa, Sampling::default()), &identity, &identity),
                (
                    Painter::two(&sa, &sb, 0.6, BlendSpace::Srgb, Sampling::default()),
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
}
