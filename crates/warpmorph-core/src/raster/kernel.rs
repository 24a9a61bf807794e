//! The hot path: bilinear sampling with clamped edges of opaque RGBA8 images along a run of
//! pixels, one image (warp) or two blended (morph). Used for the default settings; everything else
//! goes through the general sampler.
//!
//! A run's source positions come either from a line (`start + k·step`: a span of one triangle)
//! or from a list (one position per pixel, filled by the caller: a whole row of a fine mesh, where
//! spans are a few pixels long and per-span set-up would dominate). Both give the same bytes for
//! the same positions.
//!
//! The arithmetic is fixed point, defined once (see [`portable`]) and done the same way by two
//! implementations that give the same bytes (tested): an SSE4.1 one, four pixels at a time, and a
//! portable one. Which one runs is decided once per process ([`Kernel::detect`]): SSE4.1 when the
//! CPU has it, unless the environment variable `WARPMORPH_KERNEL=portable` asks for the portable
//! twin (CI runs the tests both ways).
//!
//! 1. Source positions are f32 (on a line, `start + k·step` per pixel: no drift), clamped to the
//!    image and rounded to 1/256 px: `q = round(p·256)`, cell `i = min(q >> 8, n-2)`, fraction
//!    `f = q - 256·i` in `0..=256` (so the last row and column are reached exactly).
//! 2. Vertically, per channel of the two columns: `v = (top·(256-fy) + bottom·fy) >> 1`, at most
//!    32640 (16-bit lanes).
//! 3. Horizontally and across layers: each layer has a weight `T` (the two sum to 2¹⁴:
//!    `T_b = round(d·2¹⁴)`), split as `w1 = (T·fx + 128) >> 8`, `w0 = T - w1`; the result is
//!    `(Σ v_left·w0 + v_right·w1 + 2²⁰) >> 21`.
//!
//! Error against exact bilinear interpolation: the position is within 1/512 px on each axis and
//! the arithmetic loses under 1/100 level, so a result is within 1 level of the exactly rounded
//! value except across extreme (black-white within one pixel, diagonal) edges. Pixel centres of
//! the source come back exactly: `f = 0` gives `v = 128·top` and `128·top·2¹⁴ >> 21 = top`.

/// Source positions along a straight run: `start + k·step` for pixel `k`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Line {
    /// Source (x, y) of the first pixel.
    pub start: (f32, f32),
    /// Source step per destination pixel.
    pub step: (f32, f32),
}

/// Source positions listed per pixel.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Listed<'a> {
    /// Source x of each pixel.
    pub xs: &'a [f32],
    /// Source y of each pixel (as many as `xs`).
    pub ys: &'a [f32],
}

mod sealed {
    pub trait Sealed {}
    impl Sealed for super::Line {}
    impl Sealed for super::Listed<'_> {}
}

/// Where a run's pixels are read in a source: along a [`Line`] or at [`Listed`] positions
/// (sealed: the kernels rely on exactly these two).
pub(crate) trait Track: Copy + sealed::Sealed {
    /// Source position of pixel `k`.
    fn point(&self, k: usize) -> (f32, f32);

    /// Source positions of pixels `first..first + 4` (lanes past the run's end are 0).
    #[cfg(target_arch = "x86_64")]
    #[doc(hidden)]
    fn block(&self, first: usize) -> (std::arch::x86_64::__m128, std::arch::x86_64::__m128);
}

impl Track for Line {
    #[inline(always)]
    fn point(&self, k: usize) -> (f32, f32) {
        let kf = k as f32;
        (
            self.start.0 + kf * self.step.0,
            self.start.1 + kf * self.step.1,
        )
    }

    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn block(&self, first: usize) -> (std::arch::x86_64::__m128, std::arch::x86_64::__m128) {
        use std::arch::x86_64::*;
        // SAFETY: SSE2 is part of x86-64. `first + j` is an exact f32 (runs are far shorter
        // than 2^24 pixels), the same value as `k as f32` in `point`.
        unsafe {
            let k = _mm_add_ps(_mm_set1_ps(first as f32), _mm_setr_ps(0.0, 1.0, 2.0, 3.0));
            (
                _mm_add_ps(
                    _mm_set1_ps(self.start.0),
                    _mm_mul_ps(k, _mm_set1_ps(self.step.0)),
                ),
                _mm_add_ps(
                    _mm_set1_ps(self.start.1),
                    _mm_mul_ps(k, _mm_set1_ps(self.step.1)),
                ),
            )
        }
    }
}

impl Track for Listed<'_> {
    #[inline(always)]
    fn point(&self, k: usize) -> (f32, f32) {
        (self.xs[k], self.ys[k])
    }

    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn block(&self, first: usize) -> (std::arch::x86_64::__m128, std::arch::x86_64::__m128) {
        use std::arch::x86_64::*;
        // SAFETY: SSE2 is part of x86-64; loads stay inside the slices (a short last block is
        // copied out first).
        unsafe {
            if first + 4 <= self.xs.len() && first + 4 <= self.ys.len() {
                debug_assert!(first + 4 <= self.xs.len().min(self.ys.len()));
                (
                    _mm_loadu_ps(self.xs.as_ptr().add(first)),
                    _mm_loadu_ps(self.ys.as_ptr().add(first)),
                )
            } else {
                let (mut x, mut y) = ([0.0f32; 4], [0.0f32; 4]);
                let n = self
                    .xs
                    .len()
                    .min(self.ys.len())
                    .saturating_sub(first)
                    .min(4);
                if n > 0 {
                    x[..n].copy_from_slice(&self.xs[first..first + n]);
                    y[..n].copy_from_slice(&self.ys[first..first + n]);
                }
                (_mm_loadu_ps(x.as_ptr()), _mm_loadu_ps(y.as_ptr()))
            }
        }
    }
}

/// One layer of a run: the source's RGBA8 bytes and where the run reads them.
#[derive(Clone, Copy, Debug)]
pub(crate) struct RunSource<'a, T> {
    /// RGBA8 bytes, row-major.
    pub raw: &'a [u8],
    /// Source positions of the run's pixels.
    pub track: T,
}

/// A layer read along a straight span.
pub(crate) type SpanSource<'a> = RunSource<'a, Line>;

/// Sum of the layer weights.
const TOTAL: i32 = 1 << 14;
/// Final shift: 7 bits of the vertical stage plus 14 of the weights.
const SHIFT: u32 = 21;

/// The weights of the two layers for a blend factor `d` of the second layer (none: the first
/// layer alone).
fn layer_totals(d: Option<f32>) -> (i32, i32) {
    let Some(d) = d else { return (TOTAL, 0) };
    let db = (d.clamp(0.0, 1.0) * TOTAL as f32).round_ties_even() as i32;
    (TOTAL - db, db)
}

/// Which implementation of the kernel runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Kernel {
    /// Four pixels at a time with SSE4.1 (only ever made when the CPU has it).
    #[cfg(target_arch = "x86_64")]
    Sse41,
    /// The portable definition.
    Portable,
}

impl Kernel {
    /// The kernel of this process, decided on first use: SSE4.1 when the CPU has it and
    /// `WARPMORPH_KERNEL` is not `portable`.
    pub(crate) fn detect() -> Kernel {
        static CHOICE: std::sync::OnceLock<Kernel> = std::sync::OnceLock::new();
        *CHOICE.get_or_init(|| {
            let forced = std::env::var("WARPMORPH_KERNEL").is_ok_and(|v| v == "portable");
            #[cfg(target_arch = "x86_64")]
            if !forced && std::is_x86_feature_detected!("sse4.1") {
                return Kernel::Sse41;
            }
            let _ = forced;
            Kernel::Portable
        })
    }

    /// Samples `out.len() / 4` pixels of `a` (and `b`, blended as `a + (b - a)·d`) into
    /// `out`. Images are `w` x `h` with `w, h >= 2`; listed tracks hold at least
    /// `out.len() / 4` positions.
    #[inline]
    pub(crate) fn span<T: Track>(
        self,
        a: RunSource<T>,
        b: Option<(RunSource<T>, f32)>,
        w: usize,
        h: usize,
        out: &mut [u8],
    ) {
        assert!(w >= 2 && h >= 2 && a.raw.len() == w * h * 4);
        if let Some((b, _)) = &b {
            assert_eq!(b.raw.len(), w * h * 4);
        }
        match self {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `Sse41` is only made where SSE4.1 was detected; the image sizes were
            // checked above.
            Kernel::Sse41 => unsafe { sse41::span(a, b, w, h, out) },
            Kernel::Portable => portable::span(a, b, w, h, out),
        }
    }
}

/// The portable implementation, the definition of the arithmetic.
// max/min rather than clamp: they mirror SSE's maxps/minps exactly, NaN included.
#[allow(clippy::manual_clamp)]
pub(crate) mod portable {
    use super::{layer_totals, RunSource, Track, SHIFT};

    /// Position -> (clamped cell index, fraction in 0..=256) on an axis of length `n`.
    #[inline(always)]
    fn cell(p: f32, n: usize) -> (usize, i32) {
        let p = p.max(0.0).min((n - 1) as f32);
        let q = (p * 256.0).round_ties_even() as i32;
        let i = (q >> 8).min(n as i32 - 2);
        (i as usize, q - (i << 8))
    }

    /// One layer's contribution (before the final shift) at source position `(x, y)`.
    #[inline(always)]
    fn layer(raw: &[u8], w: usize, h: usize, (x, y): (f32, f32), total: i32) -> [i32; 4] {
        let ((ix, fx), (iy, fy)) = (cell(x, w), cell(y, h));
        let top = (iy * w + ix) * 4;
        let bottom = top + w * 4;
        let w1 = (total * fx + 128) >> 8;
        let w0 = total - w1;
        let v = |c: usize| {
            let (t, b) = (raw[top + c] as i32, raw[bottom + c] as i32);
            (t * (256 - fy) + b * fy) >> 1
        };
        let mut r = [0; 4];
        for (c, r) in r.iter_mut().enumerate() {
            *r = v(c) * w0 + v(c + 4) * w1;
        }
        r
    }

    /// See [`super::Kernel::span`].
    pub(crate) fn span<T: Track>(
        a: RunSource<T>,
        b: Option<(RunSource<T>, f32)>,
        w: usize,
        h: usize,
        out: &mut [u8],
    ) {
        let (ta, tb) = layer_totals(b.as_ref().map(|(_, d)| *d));
        for (k, px) in out.chunks_exact_mut(4).enumerate() {
            let mut v = layer(a.raw, w, h, a.track.point(k), ta);
            if let Some((b, _)) = &b {
                let vb = layer(b.raw, w, h, b.track.point(k), tb);
                for c in 0..4 {
                    v[c] += vb[c];
                }
            }
            for c in 0..4 {
                px[c] = ((v[c] + (1 << (SHIFT - 1))) >> SHIFT).clamp(0, 255) as u8;
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod sse41 {
    use super::{layer_totals, RunSource, Track, SHIFT};
    use std::arch::x86_64::*;

    /// Per layer, constants of the run.
    struct Layer<T> {
        raw: *const u8,
        len: usize,
        track: T,
        total: __m128i,
    }

    /// Per image, constants of the run.
    struct Limits {
        x_hi: __m128,
        y_hi: __m128,
        x_cell: __m128i,
        y_cell: __m128i,
        stride: __m128i,
    }

    /// One layer's four-pixel block: byte offsets of the top-left taps, the vertical fractions
    /// doubled into both 16-bit halves, and the horizontal weights `w0 | w1 << 16`.
    #[derive(Clone, Copy)]
    struct Block {
        offset: [i32; 4],
        fy: __m128i,
        wx: __m128i,
    }

    /// Cell indices and fractions of four positions on an axis (see `portable::cell`).
    #[inline]
    #[target_feature(enable = "sse4.1")]
    unsafe fn cells(p: __m128, hi: __m128, last_cell: __m128i) -> (__m128i, __m128i) {
        let p = _mm_min_ps(_mm_max_ps(p, _mm_setzero_ps()), hi);
        let q = _mm_cvtps_epi32(_mm_mul_ps(p, _mm_set1_ps(256.0)));
        let i = _mm_min_epi32(_mm_srai_epi32::<8>(q), last_cell);
        (i, _mm_sub_epi32(q, _mm_slli_epi32::<8>(i)))
    }

    #[inline]
    #[target_feature(enable = "sse4.1")]
    unsafe fn block<T: Track>(l: &Layer<T>, first: usize, lim: &Limits) -> Block {
        let (x, y) = l.track.block(first);
        let (ix, fx) = cells(x, lim.x_hi, lim.x_cell);
        let (iy, fy) = cells(y, lim.y_hi, lim.y_cell);
        let offset = _mm_add_epi32(_mm_mullo_epi32(iy, lim.stride), _mm_slli_epi32::<2>(ix));
        let o = [
            _mm_cvtsi128_si32(offset),
            _mm_extract_epi32::<1>(offset),
            _mm_extract_epi32::<2>(offset),
            _mm_extract_epi32::<3>(offset),
        ];
        let w1 = _mm_srai_epi32::<8>(_mm_add_epi32(
            _mm_mullo_epi32(l.total, fx),
            _mm_set1_epi32(128),
        ));
        let w0 = _mm_sub_epi32(l.total, w1);
        Block {
            offset: o,
            fy: _mm_or_si128(fy, _mm_slli_epi32::<16>(fy)),
            wx: _mm_or_si128(w0, _mm_slli_epi32::<16>(w1)),
        }
    }

    /// One pixel of one layer: `fy` and `wx` already broadcast to every lane.
    #[inline]
    #[target_feature(enable = "sse4.1")]
    unsafe fn tap(
        raw: *const u8,
        len: usize,
        offset: i32,
        stride: usize,
        fy: __m128i,
        wx: __m128i,
    ) -> __m128i {
        // SAFETY: `cells` clamps the cell to ix <= w - 2 and iy <= h - 2, so the offset
        // (iy·w + ix)·4 is non-negative and the two 8-byte rows read from it, at `offset` and
        // `offset + stride`, end at most at (iy + 1)·w·4 + stride <= h·w·4 = len.
        debug_assert!(offset >= 0 && offset as usize + stride + 8 <= len);
        let p = raw.add(offset as usize);
        // 16-bit words r0 g0 b0 a0 r1 g1 b1 a1 of the two taps of each row.
        let t = _mm_cvtepu8_epi16(_mm_loadl_epi64(p as *const __m128i));
        let b = _mm_cvtepu8_epi16(_mm_loadl_epi64(p.add(stride) as *const __m128i));
        // t·256 + (b - t)·fy is at most 65280: exact in wrapping 16-bit arithmetic.
        let v = _mm_add_epi16(
            _mm_slli_epi16::<8>(t),
            _mm_mullo_epi16(_mm_sub_epi16(b, t), fy),
        );
        // Words r0 r1 g0 g1 b0 b1 a0 a1 for the horizontal multiply-add.
        let pairs = _mm_setr_epi8(0, 1, 8, 9, 2, 3, 10, 11, 4, 5, 12, 13, 6, 7, 14, 15);
        _mm_madd_epi16(_mm_shuffle_epi8(_mm_srli_epi16::<1>(v), pairs), wx)
    }

    macro_rules! broadcast {
        ($v:expr, $j:literal) => {
            _mm_shuffle_epi32::<{ $j * 0x55 }>($v)
        };
    }

    /// The four pixels of one layer's block.
    #[inline]
    #[target_feature(enable = "sse4.1")]
    unsafe fn taps(raw: *const u8, len: usize, stride: usize, bl: &Block) -> [__m128i; 4] {
        // The rows below are read when the next destination row comes (a mesh is drawn row
        // by row): asking for them now hides most of the cache misses. A prefetch never faults.
        _mm_prefetch::<_MM_HINT_T0>(
            raw.wrapping_add(bl.offset[3] as usize + 3 * stride) as *const i8
        );
        macro_rules! tap_at {
            ($j:literal) => {
                tap(
                    raw,
                    len,
                    bl.offset[$j],
                    stride,
                    broadcast!(bl.fy, $j),
                    broadcast!(bl.wx, $j),
                )
            };
        }
        [tap_at!(0), tap_at!(1), tap_at!(2), tap_at!(3)]
    }

    /// See [`super::span`].
    ///
    /// # Safety
    /// SSE4.1 available; both images `w * h * 4` bytes with `w, h >= 2`.
    #[target_feature(enable = "sse4.1")]
    pub unsafe fn span<T: Track>(
        a: RunSource<T>,
        b: Option<(RunSource<T>, f32)>,
        w: usize,
        h: usize,
        out: &mut [u8],
    ) {
        let (ta, tb) = layer_totals(b.as_ref().map(|(_, d)| *d));
        let la = Layer {
            raw: a.raw.as_ptr(),
            len: a.raw.len(),
            track: a.track,
            total: _mm_set1_epi32(ta),
        };
        let lb = b.as_ref().map(|(s, _)| Layer {
            raw: s.raw.as_ptr(),
            len: s.raw.len(),
            track: s.track,
            total: _mm_set1_epi32(tb),
        });
        let stride = w * 4;
        let lim = Limits {
            x_hi: _mm_set1_ps((w - 1) as f32),
            y_hi: _mm_set1_ps((h - 1) as f32),
            x_cell: _mm_set1_epi32(w as i32 - 2),
            y_cell: _mm_set1_epi32(h as i32 - 2),
            stride: _mm_set1_epi32(stride as i32),
        };
        match &lb {
            Some(lb) => blocks::<true, T>(&la, lb, &lim, stride, out),
            None => blocks::<false, T>(&la, &la, &lim, stride, out),
        }
    }

    /// The run in blocks of four pixels (the last one stored in part), software-pipelined: the
    /// next block's offsets and weights are computed before this block's taps are read.
    #[inline]
    #[target_feature(enable = "sse4.1")]
    unsafe fn blocks<const TWO: bool, T: Track>(
        la: &Layer<T>,
        lb: &Layer<T>,
        lim: &Limits,
        stride: usize,
        out: &mut [u8],
    ) {
        let round = _mm_set1_epi32(1 << (SHIFT - 1));
        let n = out.len() / 4;
        let mut ba = block(la, 0, lim);
        let mut bb = if TWO { block(lb, 0, lim) } else { ba };
        for first in (0..n).step_by(4) {
            let na = block(la, first + 4, lim);
            let nb = if TWO { block(lb, first + 4, lim) } else { na };
            let mut v = taps(la.raw, la.len, stride, &ba);
            if TWO {
                let vb = taps(lb.raw, lb.len, stride, &bb);
                for j in 0..4 {
                    v[j] = _mm_add_epi32(v[j], vb[j]);
                }
            }
            for x in v.iter_mut() {
                *x = _mm_srai_epi32::<{ SHIFT as i32 }>(_mm_add_epi32(*x, round));
            }
            let bytes = _mm_packus_epi16(_mm_packs_epi32(v[0], v[1]), _mm_packs_epi32(v[2], v[3]));
            let dst = &mut out[first * 4..];
            if dst.len() >= 16 {
                // SAFETY: the 16 bytes stored lie inside `dst` (checked just above).
                _mm_storeu_si128(dst.as_mut_ptr() as *mut __m128i, bytes);
            } else {
                let mut part = [0u8; 16];
                _mm_storeu_si128(part.as_mut_ptr() as *mut __m128i, bytes);
                let len = dst.len();
                dst.copy_from_slice(&part[..len]);
            }
            (ba, bb) = (na, nb);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::Lcg;

    /// The vector kernel where the CPU has one (the test compares it with the portable one
    /// even when the environment forces the portable kernel for the rest).
    fn simd() -> Kernel {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("sse4.1") {
            return Kernel::Sse41;
        }
        Kernel::Portable
    }

    fn random_image(w: usize, h: usize, rng: &mut Lcg) -> Vec<u8> {
        (0..w * h * 4).map(|_| (rng.unit() * 256.0) as u8).collect()
    }

    fn line(raw: &[u8], start: (f32, f32), step: (f32, f32)) -> SpanSource<'_> {
        RunSource {
            raw,
            track: Line { start, step },
        }
    }

    #[test]
    fn simd_and_portable_runs_give_the_same_bytes() {
        let (w, h) = (13usize, 9usize);
        let mut rng = Lcg::new(1);
        let (ra, rb) = (random_image(w, h, &mut rng), random_image(w, h, &mut rng));
        let mut rnd = || rng.unit() as f32 * 2.0 - 1.0;
        for n in 0..2000 {
            let mut a = line(
                &ra,
                (rnd() * 20.0 + 6.0, rnd() * 14.0 + 4.0),
                (rnd() * 1.5, rnd() * 1.5),
            );
            let b = line(
                &rb,
                (rnd() * 20.0 + 6.0, rnd() * 14.0 + 4.0),
                (rnd(), rnd()),
            );
            // Include the ends of the blend and some NaN / infinite positions.
            let d = match n % 10 {
                0 => 0.0,
                1 => 1.0,
                _ => rnd().abs(),
            };
            match n % 97 {
                3 => a.track.start.0 = f32::NAN,
                5 => a.track.step = (f32::INFINITY, -1.0),
                _ => {}
            }
            let len = 1 + n % 23;
            let (mut o1, mut o2) = (vec![0u8; 4 * len], vec![0u8; 4 * len]);
            simd().span(a, Some((b, d)), w, h, &mut o1);
            portable::span(a, Some((b, d)), w, h, &mut o2);
            assert_eq!(o1, o2);
            simd().span(a, None, w, h, &mut o1);
            portable::span(a, None, w, h, &mut o2);
            assert_eq!(o1, o2);

            // The same positions listed give the same bytes as the line.
            let pts = |s: &SpanSource| -> (Vec<f32>, Vec<f32>) {
                (0..len).map(|k| s.track.point(k)).unzip()
            };
            let ((xa, ya), (xb, yb)) = (pts(&a), pts(&b));
            let la = RunSource {
                raw: &ra[..],
                track: Listed { xs: &xa, ys: &ya },
            };
            let lb = RunSource {
                raw: &rb[..],
                track: Listed { xs: &xb, ys: &yb },
            };
            let mut o3 = vec![0u8; 4 * len];
            simd().span(a, Some((b, d)), w, h, &mut o1);
            simd().span(la, Some((lb, d)), w, h, &mut o2);
            portable::span(la, Some((lb, d)), w, h, &mut o3);
            assert_eq!(o1, o2);
            assert_eq!(o1, o3);
        }
    }

    /// Against exact bilinear interpolation in f64 (at the f32 positions): within 1 level on a
    /// smooth image, and pixel centres exactly on any image.
    #[test]
    fn fixed_point_is_within_a_level_of_exact_bilinear() {
        let (w, h) = (17usize, 11usize);
        let mut rng = Lcg::new(7);
        // Gradients of at most ~40 levels per pixel.
        let smooth: Vec<u8> = (0..w * h * 4)
            .map(|i| {
                let (p, c) = (i / 4, i % 4);
                let (x, y) = ((p % w) as f64, (p / w) as f64);
                (127.5 + 120.0 * (0.3 * x + 0.2 * y + c as f64).sin()) as u8
            })
            .collect();
        let exact = |raw: &[u8], x: f32, y: f32, c: usize| {
            let x = (x as f64).clamp(0.0, (w - 1) as f64);
            let y = (y as f64).clamp(0.0, (h - 1) as f64);
            let (ix, iy) = ((x as usize).min(w - 2), (y as usize).min(h - 2));
            let (fx, fy) = (x - ix as f64, y - iy as f64);
            let p = |i: usize, j: usize| raw[(j * w + i) * 4 + c] as f64;
            let top = p(ix, iy) * (1.0 - fx) + p(ix + 1, iy) * fx;
            let bottom = p(ix, iy + 1) * (1.0 - fx) + p(ix + 1, iy + 1) * fx;
            top * (1.0 - fy) + bottom * fy
        };
        let mut worst = 0.0f64;
        for _ in 0..3000 {
            let (x, y) = (
                rng.unit() as f32 * (w + 2) as f32 - 1.0,
                rng.unit() as f32 * (h + 2) as f32 - 1.0,
            );
            let mut px = [0u8; 4];
            Kernel::detect().span(line(&smooth, (x, y), (0.0, 0.0)), None, w, h, &mut px);
            for (c, &v) in px.iter().enumerate() {
                worst = worst.max((v as f64 - exact(&smooth, x, y, c)).abs());
            }
        }
        assert!(worst < 1.0, "smooth image: {worst} levels from exact");
        let noisy = random_image(w, h, &mut rng);
        for j in 0..h {
            let mut row = vec![0u8; w * 4];
            Kernel::detect().span(
                line(&noisy, (0.0, j as f32), (1.0, 0.0)),
                None,
                w,
                h,
                &mut row,
            );
            assert_eq!(row, noisy[j * w * 4..(j + 1) * w * 4]);
        }
    }
}
