//! The hot path: bilinear sampling with clamped edges of opaque RGBA8 images along a span, one
//! image (warp) or two blended (morph). Used for the default settings; everything else goes
//! through the general sampler.
//!
//! Source positions are f32, computed per pixel as `start + k·step` (no drift along the row), the
//! four coordinates of both layers in one 4-lane register. There are two implementations: SSE2 (on
//! every x86-64 CPU) and a portable one doing the same IEEE operations in the same order, so both
//! give the same bytes (tested).

/// One layer of a span: its RGBA8 bytes and the source position of the span's first pixel and
/// its step per pixel.
#[derive(Clone, Copy, Debug)]
pub struct SpanSource<'a> {
    /// RGBA8 bytes, row-major.
    pub raw: &'a [u8],
    /// Source (x, y) of the first pixel.
    pub start: (f32, f32),
    /// Source step per destination pixel.
    pub step: (f32, f32),
}

/// Samples `out.len() / 4` pixels of `a` (and `b`, blended as `a + (b - a)·d`) into `out`.
/// Images are `w` x `h` with `w, h >= 2`.
pub fn span(a: SpanSource, b: Option<(SpanSource, f32)>, w: usize, h: usize, out: &mut [u8]) {
    assert!(w >= 2 && h >= 2 && a.raw.len() == w * h * 4);
    if let Some((b, _)) = &b {
        assert_eq!(b.raw.len(), w * h * 4);
    }
    #[cfg(target_arch = "x86_64")]
    {
        // SAFETY: SSE2 is part of x86-64; the image sizes were checked above.
        unsafe { sse::span(a, b, w, h, out) }
    }
    #[cfg(not(target_arch = "x86_64"))]
    portable::span(a, b, w, h, out)
}

/// The portable implementation, public so that tests can compare it with the SIMD one.
// max/min rather than clamp: they mirror SSE's maxps/minps exactly, NaN included.
#[allow(clippy::manual_clamp)]
pub mod portable {
    use super::SpanSource;

    #[inline(always)]
    fn lerp(a: [f32; 4], b: [f32; 4], t: f32) -> [f32; 4] {
        [
            a[0] + (b[0] - a[0]) * t,
            a[1] + (b[1] - a[1]) * t,
            a[2] + (b[2] - a[2]) * t,
            a[3] + (b[3] - a[3]) * t,
        ]
    }

    /// Position -> (clamped cell index, fraction) on one axis of length n.
    #[inline(always)]
    fn cell(p: f32, n: usize) -> (usize, f32) {
        let p = p.max(0.0).min((n - 1) as f32);
        let i = ((p as i32) as f32).min((n - 2) as f32);
        (i as usize, p - i)
    }

    #[inline(always)]
    fn bilinear(raw: &[u8], w: usize, h: usize, x: f32, y: f32) -> [f32; 4] {
        let ((ix, fx), (iy, fy)) = (cell(x, w), cell(y, h));
        let i = (iy * w + ix) * 4;
        let j = i + w * 4;
        let px = |k: usize| {
            [
                raw[k] as f32,
                raw[k + 1] as f32,
                raw[k + 2] as f32,
                raw[k + 3] as f32,
            ]
        };
        let top = lerp(px(i), px(i + 4), fx);
        let bottom = lerp(px(j), px(j + 4), fx);
        lerp(top, bottom, fy)
    }

    /// See [`super::span`].
    pub fn span(a: SpanSource, b: Option<(SpanSource, f32)>, w: usize, h: usize, out: &mut [u8]) {
        let mut k = 0.0f32;
        for px in out.chunks_exact_mut(4) {
            let at = |s: &SpanSource| (s.start.0 + k * s.step.0, s.start.1 + k * s.step.1);
            let (ax, ay) = at(&a);
            let mut v = bilinear(a.raw, w, h, ax, ay);
            if let Some((b, d)) = &b {
                let (bx, by) = at(b);
                v = lerp(v, bilinear(b.raw, w, h, bx, by), *d);
            }
            for c in 0..4 {
                px[c] = (v[c].max(0.0).min(255.0) + 0.5) as u8;
            }
            k += 1.0;
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod sse {
    use super::SpanSource;
    use std::arch::x86_64::*;

    /// Two taps (a pixel and its right neighbour) as f32 lanes.
    #[inline(always)]
    unsafe fn pair(raw: *const u8) -> (__m128, __m128) {
        let z = _mm_setzero_si128();
        let v = _mm_unpacklo_epi8(_mm_loadl_epi64(raw as *const __m128i), z);
        (
            _mm_cvtepi32_ps(_mm_unpacklo_epi16(v, z)),
            _mm_cvtepi32_ps(_mm_unpackhi_epi16(v, z)),
        )
    }

    #[inline(always)]
    unsafe fn lerp(a: __m128, b: __m128, t: __m128) -> __m128 {
        _mm_add_ps(a, _mm_mul_ps(_mm_sub_ps(b, a), t))
    }

    #[inline(always)]
    unsafe fn bilinear(
        raw: *const u8,
        stride: usize,
        ix: i32,
        iy: i32,
        fx: __m128,
        fy: __m128,
    ) -> __m128 {
        let p = raw.add(iy as usize * stride + ix as usize * 4);
        let (p00, p10) = pair(p);
        let (p01, p11) = pair(p.add(stride));
        lerp(lerp(p00, p10, fx), lerp(p01, p11, fx), fy)
    }

    /// See [`super::span`].
    ///
    /// # Safety
    /// SSE2 available (always on x86-64); both images `w * h * 4` bytes with `w, h >= 2`.
    #[inline(never)]
    pub unsafe fn span(
        a: SpanSource,
        b: Option<(SpanSource, f32)>,
        w: usize,
        h: usize,
        out: &mut [u8],
    ) {
        let (bs, d) = match b {
            Some((b, d)) => (b, d),
            None => (a, 0.0),
        };
        let two = b.is_some();
        let start = _mm_set_ps(bs.start.1, bs.start.0, a.start.1, a.start.0);
        let step = _mm_set_ps(bs.step.1, bs.step.0, a.step.1, a.step.0);
        let (wf, hf) = ((w - 1) as f32, (h - 1) as f32);
        let hi = _mm_set_ps(hf, wf, hf, wf);
        let hi2 = _mm_set_ps(hf - 1.0, wf - 1.0, hf - 1.0, wf - 1.0);
        let zero = _mm_setzero_ps();
        let dv = _mm_set1_ps(d);
        let (lo255, half) = (_mm_set1_ps(255.0), _mm_set1_ps(0.5));
        let stride = w * 4;
        let mut k = zero;
        let one = _mm_set1_ps(1.0);
        for px in out.chunks_exact_mut(4) {
            // Lanes: [ax, ay, bx, by]. maxps(p, 0) is 0 for NaN p, like f32::max.
            let p = _mm_add_ps(start, _mm_mul_ps(k, step));
            let p = _mm_min_ps(_mm_max_ps(p, zero), hi);
            let cellf = _mm_min_ps(_mm_cvtepi32_ps(_mm_cvttps_epi32(p)), hi2);
            let f = _mm_sub_ps(p, cellf);
            let cell = _mm_cvttps_epi32(cellf);
            let ax = _mm_cvtsi128_si32(cell);
            let ay = _mm_cvtsi128_si32(_mm_shuffle_epi32(cell, 0x55));
            let mut v = bilinear(
                a.raw.as_ptr(),
                stride,
                ax,
                ay,
                _mm_shuffle_ps(f, f, 0x00),
                _mm_shuffle_ps(f, f, 0x55),
            );
            if two {
                let bx = _mm_cvtsi128_si32(_mm_shuffle_epi32(cell, 0xAA));
                let by = _mm_cvtsi128_si32(_mm_shuffle_epi32(cell, 0xFF));
                let vb = bilinear(
                    bs.raw.as_ptr(),
                    stride,
                    bx,
                    by,
                    _mm_shuffle_ps(f, f, 0xAA),
                    _mm_shuffle_ps(f, f, 0xFF),
                );
                v = lerp(v, vb, dv);
            }
            let v = _mm_add_ps(_mm_min_ps(_mm_max_ps(v, zero), lo255), half);
            let i = _mm_cvttps_epi32(v);
            let wds = _mm_packs_epi32(i, i);
            let bytes = (_mm_cvtsi128_si32(_mm_packus_epi16(wds, wds)) as u32).to_le_bytes();
            px.copy_from_slice(&bytes);
            k = _mm_add_ps(k, one);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn simd_and_portable_spans_give_the_same_bytes() {
        let (w, h) = (13usize, 9usize);
        let ra: Vec<u8> = (0..w * h * 4)
            .map(|i| ((i * 97 + 13) % 256) as u8)
            .collect();
        let rb: Vec<u8> = (0..w * h * 4).map(|i| ((i * 31 + 7) % 256) as u8).collect();
        let mut seed = 1u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 33) as f32 / (1u64 << 31) as f32) * 2.0 - 1.0
        };
        for _ in 0..2000 {
            let a = SpanSource {
                raw: &ra,
                start: (rnd() * 20.0 + 6.0, rnd() * 14.0 + 4.0),
                step: (rnd() * 1.5, rnd() * 1.5),
            };
            let b = SpanSource {
                raw: &rb,
                start: (rnd() * 20.0 + 6.0, rnd() * 14.0 + 4.0),
                step: (rnd(), rnd()),
            };
            let d = rnd().abs();
            let (mut o1, mut o2) = (vec![0u8; 4 * 17], vec![0u8; 4 * 17]);
            span(a, Some((b, d)), w, h, &mut o1);
            portable::span(a, Some((b, d)), w, h, &mut o2);
            assert_eq!(o1, o2);
            span(a, None, w, h, &mut o1);
            portable::span(a, None, w, h, &mut o2);
            assert_eq!(o1, o2);
        }
    }
}
