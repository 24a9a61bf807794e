//! Kernel dispatch: a painter fills runs of destination pixels from one source image, or two
//! blended, choosing once — when it is made — between the fixed-point vector kernel (bilinear,
//! clamped edges, opaque sources, sRGB blend) and the general f64 sampler for every other
//! setting.

use super::kernel::{self, Kernel, Line, Listed, SpanSource};
use super::sample::{
    to_rgba8, EdgeMode, Filter, OpaqueTexels, PremulTexels, Rgbaf, Sampler, Texels,
};
use super::srgb;
use super::{BlendSpace, Sampling, Source};
use crate::geom::Affine;

/// The source positions of a span: `start` for its first pixel, `step` per pixel after it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct SpanMap {
    /// Source (x, y) of the first pixel.
    pub(crate) start: (f64, f64),
    /// Source step per destination pixel.
    pub(crate) step: (f64, f64),
}

impl SpanMap {
    /// The positions in the f32 form of the fast kernel.
    #[inline]
    pub(crate) fn line(&self) -> Line {
        Line {
            start: (self.start.0 as f32, self.start.1 as f32),
            step: (self.step.0 as f32, self.step.1 as f32),
        }
    }

    /// The span of row `y` from column `x0` under the destination-to-source map `m`.
    #[inline]
    pub(crate) fn of_affine(m: &Affine, x0: usize, y: usize) -> SpanMap {
        let [a, b, c, d, e, f] = m.m;
        let (x, yf) = (x0 as f64, y as f64);
        SpanMap {
            start: (a * x + b * yf + c, d * x + e * yf + f),
            step: (a, d),
        }
    }
}

/// Which sampler fills a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Path {
    /// The fixed-point kernel.
    Fast(Kernel),
    /// The general sampler, on opaque (straight = premultiplied) or premultiplied texels.
    General { premul: bool },
}

/// Paints spans from one source, or two blended as `(1 - d)·a + d·b`.
pub(crate) struct Painter<'a> {
    a: &'a Source<'a>,
    b: Option<(&'a Source<'a>, f32, BlendSpace)>,
    sampling: Sampling,
    path: Path,
}

impl<'a> Painter<'a> {
    /// Paints from `a` alone, or `(1 - d)·a + d·b` mixed in `space`. Premultiplied sampling is
    /// chosen when any source has a pixel that is not opaque, or when the edge mode reads
    /// transparent pixels beyond the edge; the fast kernel when the settings allow it.
    pub(crate) fn new(
        a: &'a Source<'a>,
        b: Option<(&'a Source<'a>, f32, BlendSpace)>,
        sampling: Sampling,
    ) -> Self {
        if let Some((b, _, _)) = &b {
            assert_eq!(a.dims(), b.dims(), "sources of one size");
        }
        let (w, h) = a.dims();
        let premul = sampling.edge == EdgeMode::Transparent
            || !a.is_opaque()
            || b.is_some_and(|(b, _, _)| !b.is_opaque());
        let fast = sampling.filter == Filter::Bilinear
            && sampling.edge == EdgeMode::Clamp
            && !premul
            && !matches!(b, Some((_, _, BlendSpace::Linear)))
            && w >= 2
            && h >= 2;
        let path = if fast {
            Path::Fast(Kernel::detect())
        } else {
            Path::General { premul }
        };
        Painter {
            a,
            b,
            sampling,
            path,
        }
    }

    /// The first source.
    pub(crate) fn first(&self) -> &Source<'a> {
        self.a
    }

    /// Whether a second source is blended in.
    pub(crate) fn blends(&self) -> bool {
        self.b.is_some()
    }

    /// Whether runs can be painted from listed positions ([`Painter::paint_listed`]).
    pub(crate) fn lists(&self) -> bool {
        matches!(self.path, Path::Fast(_))
    }

    /// This painter with the general sampler forced (to test the fast one against it).
    #[cfg(test)]
    pub(crate) fn general(mut self) -> Self {
        self.path = Path::General { premul: false };
        self
    }

    /// This painter with the fast kernel `k` (where it takes the fast path at all).
    #[cfg(test)]
    pub(crate) fn with_kernel(mut self, k: Kernel) -> Self {
        if let Path::Fast(_) = self.path {
            self.path = Path::Fast(k);
        }
        self
    }

    /// Fills `out` (RGBA8, `out.len() / 4` pixels) from per-pixel source positions: `a` in the
    /// first source, `b` in the second (ignored without one). Only when [`Painter::lists`]; the
    /// bytes equal [`Painter::paint`]'s for the same positions.
    #[inline]
    pub(crate) fn paint_listed(&self, a: Listed, b: Listed, out: &mut [u8]) {
        let Path::Fast(k) = self.path else {
            panic!("listed positions take the fast kernel only");
        };
        let (w, h) = self.a.dims();
        let a = kernel::RunSource {
            raw: self.a.image().as_raw(),
            track: a,
        };
        let b = self.b.map(|(s, d, _)| {
            (
                kernel::RunSource {
                    raw: s.image().as_raw(),
                    track: b,
                },
                d,
            )
        });
        k.span(a, b, w, h, out)
    }

    /// Fills `out` (RGBA8, `out.len() / 4` pixels) along the span: `ma` in the first source,
    /// `mb` in the second (ignored without one).
    #[inline]
    pub(crate) fn paint(&self, ma: SpanMap, mb: SpanMap, out: &mut [u8]) {
        match self.path {
            Path::Fast(k) => {
                let (w, h) = self.a.dims();
                let src = |s: &'a Source<'a>, m: SpanMap| SpanSource {
                    raw: s.image().as_raw(),
                    track: m.line(),
                };
                let b = self.b.map(|(b, d, _)| (src(b, mb), d));
                k.span(src(self.a, ma), b, w, h, out)
            }
            Path::General { premul: false } => {
                let opaque = |s: &'a Source<'a>| OpaqueTexels(s.image().as_raw());
                match self.sampling.filter {
                    Filter::Nearest => self.general_run::<NearestK, _>(ma, mb, out, opaque),
                    Filter::Bilinear => self.general_run::<BilinearK, _>(ma, mb, out, opaque),
                    Filter::Bicubic => self.general_run::<BicubicK, _>(ma, mb, out, opaque),
                }
            }
            Path::General { premul: true } => match self.sampling.filter {
                Filter::Nearest => self.general_run::<NearestK, _>(ma, mb, out, premul_ref),
                Filter::Bilinear => self.general_run::<BilinearK, _>(ma, mb, out, premul_ref),
                Filter::Bicubic => self.general_run::<BicubicK, _>(ma, mb, out, premul_ref),
            },
        }
    }

    #[inline(always)]
    fn general_run<K: Kernel1, T: TexelRef>(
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
        let opaque = !matches!(self.path, Path::General { premul: true });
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
    s.premultiplied()
}

/// One reconstruction filter of the general sampler.
trait Kernel1: Sync {
    fn sample<T: Texels>(s: &Sampler<T>, x: f64, y: f64) -> Rgbaf;
}
struct NearestK;
struct BilinearK;
struct BicubicK;
impl Kernel1 for NearestK {
    #[inline(always)]
    fn sample<T: Texels>(s: &Sampler<T>, x: f64, y: f64) -> Rgbaf {
        s.nearest(x, y)
    }
}
impl Kernel1 for BilinearK {
    #[inline(always)]
    fn sample<T: Texels>(s: &Sampler<T>, x: f64, y: f64) -> Rgbaf {
        s.bilinear(x, y)
    }
}
impl Kernel1 for BicubicK {
    #[inline(always)]
    fn sample<T: Texels>(s: &Sampler<T>, x: f64, y: f64) -> Rgbaf {
        s.bicubic(x, y)
    }
}
