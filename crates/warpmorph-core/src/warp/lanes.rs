//! Sums over control points, four at a time: the inner loops of the thin-plate spline and of
//! moving least squares, laid out so the compiler vectorises them.
//!
//! The control points are stored in chunks of four (padded with copies of the last point that
//! carry no weight). Each lane accumulates its own partial sums and the four are added in a fixed
//! order at the end, so a result depends only on the points, never on the CPU: the AVX2 build of
//! a loop (chosen at run time) performs the same operations in the same order as the portable
//! one (no fused multiply-add), and gives the same bits.

/// An (x, y) pair.
#[cfg(test)]
type Pair = (f64, f64);

/// Four control points (or their weights), one per lane.
pub(crate) type Quad = [f64; 4];

/// Control points split into lanes: `x[c][l]`, `y[c][l]` for chunk `c`, lane `l`, and per-lane
/// values `a`, `b` (weights or targets) and `on` (1 for a real point, 0 for padding).
#[derive(Clone, Debug, Default)]
pub(crate) struct Chunks {
    pub x: Vec<Quad>,
    pub y: Vec<Quad>,
    pub a: Vec<Quad>,
    pub b: Vec<Quad>,
    pub on: Vec<Quad>,
    /// Whether this CPU runs the AVX2 build of the loops.
    avx2: bool,
}

impl Chunks {
    /// Points `(x, y)` with values `(a, b)`; padding repeats the last point with value 0.
    pub fn new(points: &[(f64, f64)], values: &[(f64, f64)]) -> Chunks {
        assert_eq!(points.len(), values.len());
        let n = points.len().div_ceil(4);
        let mut c = Chunks {
            avx2: has_avx2(),
            ..Chunks::default()
        };
        let last = points.last().copied().unwrap_or((0.0, 0.0));
        for k in 0..n {
            let (mut x, mut y, mut a, mut b, mut on) =
                ([0.0; 4], [0.0; 4], [0.0; 4], [0.0; 4], [0.0; 4]);
            for l in 0..4 {
                let i = k * 4 + l;
                let (p, v, o) = match points.get(i) {
                    Some(&p) => (p, values[i], 1.0),
                    None => (last, (0.0, 0.0), 0.0),
                };
                (x[l], y[l], a[l], b[l], on[l]) = (p.0, p.1, v.0, v.1, o);
            }
            c.x.push(x);
            c.y.push(y);
            c.a.push(a);
            c.b.push(b);
            c.on.push(on);
        }
        c
    }

    /// The points and values back, padding dropped.
    #[cfg(test)]
    pub fn unpack(&self) -> (Vec<Pair>, Vec<Pair>) {
        let mut out = (Vec::new(), Vec::new());
        for k in 0..self.x.len() {
            for l in 0..4 {
                if self.on[k][l] == 1.0 {
                    out.0.push((self.x[k][l], self.y[k][l]));
                    out.1.push((self.a[k][l], self.b[k][l]));
                }
            }
        }
        out
    }

    /// Σ (a_i, b_i)·U(|p - c_i|²) with the thin-plate kernel U = r² ln r.
    pub fn tps_sum(&self, px: f64, py: f64) -> (f64, f64) {
        #[cfg(target_arch = "x86_64")]
        if self.avx2 {
            // SAFETY: `avx2` is set only where the CPU was detected to have AVX2.
            return unsafe { tps_sum_avx2(self, px, py) };
        }
        tps_sum(self, px, py)
    }

    /// The twelve weighted moments of moving least squares at `v` with weights 1/|p_i - v|²
    /// (see [`MlsMoments`]); `None` when `v` is (within 1e-9) on a control point.
    pub fn mls_moments(&self, vx: f64, vy: f64) -> Option<MlsMoments> {
        #[cfg(target_arch = "x86_64")]
        if self.avx2 {
            // SAFETY: as above.
            return unsafe { mls_moments_avx2(self, vx, vy) };
        }
        mls_moments(self, vx, vy)
    }
}

fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// ln 2, split so that e·LN2_HI is exact for every exponent e of an f64.
const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);

/// The thin-plate kernel r² ln r written with r² (0 at r = 0), branch-free so that it
/// vectorises: the exponent is taken from the bits, the mantissa m ∈ [√½, √2) gives
/// ln m = 2 atanh(s), s = (m - 1)/(m + 1), |s| ≤ 0.172, by its series to s¹⁷ (error < 1e-15;
/// within two ulps of the library's ln).
#[inline(always)]
pub(crate) fn tps_kernel(r2: f64) -> f64 {
    const MANTISSA: u64 = (1 << 52) - 1;
    const ONE: u64 = 1023 << 52;
    // 2^52 as an f64: OR-ing a small integer into its mantissa and subtracting gives it.
    const MAGIC: u64 = 0x4330_0000_0000_0000;
    let bits = r2.to_bits();
    let m = f64::from_bits((bits & MANTISSA) | ONE);
    let e = f64::from_bits((bits >> 52) | MAGIC) - (4_503_599_627_370_496.0 + 1023.0);
    let big = m > std::f64::consts::SQRT_2;
    let m = if big { m * 0.5 } else { m };
    let e = if big { e + 1.0 } else { e };
    let s = (m - 1.0) / (m + 1.0);
    let z = s * s;
    let mut series = 1.0 / 17.0;
    for c in [15.0, 13.0, 11.0, 9.0, 7.0, 5.0, 3.0, 1.0] {
        series = 1.0 / c + z * series;
    }
    let ln = e * LN2_HI + (e * LN2_LO + 2.0 * s * series);
    // Zero, subnormal (where the bit trick does not hold; r² ln r is below 1e-305 there) and
    // NaN all give 0, as U(0) = 0.
    if r2 >= f64::MIN_POSITIVE {
        0.5 * r2 * ln
    } else {
        0.0
    }
}

fn tps_sum(c: &Chunks, px: f64, py: f64) -> (f64, f64) {
    let (mut ox, mut oy) = ([0.0f64; 4], [0.0f64; 4]);
    for k in 0..c.x.len() {
        let (x, y, a, b) = (&c.x[k], &c.y[k], &c.a[k], &c.b[k]);
        for l in 0..4 {
            let (dx, dy) = (px - x[l], py - y[l]);
            let u = tps_kernel(dx * dx + dy * dy);
            ox[l] += a[l] * u;
            oy[l] += b[l] * u;
        }
    }
    (
        (ox[0] + ox[1]) + (ox[2] + ox[3]),
        (oy[0] + oy[1]) + (oy[2] + oy[3]),
    )
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn tps_sum_avx2(c: &Chunks, px: f64, py: f64) -> (f64, f64) {
    use std::arch::x86_64::*;
    let (vx, vy) = (_mm256_set1_pd(px), _mm256_set1_pd(py));
    let (mut ox, mut oy) = (_mm256_setzero_pd(), _mm256_setzero_pd());
    for k in 0..c.x.len() {
        let dx = _mm256_sub_pd(vx, _mm256_loadu_pd(c.x[k].as_ptr()));
        let dy = _mm256_sub_pd(vy, _mm256_loadu_pd(c.y[k].as_ptr()));
        let u = avx2::tps_kernel(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)));
        ox = _mm256_add_pd(ox, _mm256_mul_pd(_mm256_loadu_pd(c.a[k].as_ptr()), u));
        oy = _mm256_add_pd(oy, _mm256_mul_pd(_mm256_loadu_pd(c.b[k].as_ptr()), u));
    }
    let (ox, oy) = (avx2::lanes(ox), avx2::lanes(oy));
    (
        (ox[0] + ox[1]) + (ox[2] + ox[3]),
        (oy[0] + oy[1]) + (oy[2] + oy[3]),
    )
}

/// The AVX2 forms of the portable arithmetic above, operation for operation.
#[cfg(target_arch = "x86_64")]
mod avx2 {
    use std::arch::x86_64::*;

    #[inline(always)]
    pub(super) unsafe fn lanes(v: __m256d) -> [f64; 4] {
        let mut out = [0.0; 4];
        _mm256_storeu_pd(out.as_mut_ptr(), v);
        out
    }

    /// [`super::tps_kernel`] on four lanes.
    #[inline(always)]
    pub(super) unsafe fn tps_kernel(r2: __m256d) -> __m256d {
        let bits = _mm256_castpd_si256(r2);
        let m = _mm256_castsi256_pd(_mm256_or_si256(
            _mm256_and_si256(bits, _mm256_set1_epi64x(((1u64 << 52) - 1) as i64)),
            _mm256_set1_epi64x((1023u64 << 52) as i64),
        ));
        let e = _mm256_sub_pd(
            _mm256_castsi256_pd(_mm256_or_si256(
                _mm256_srli_epi64::<52>(bits),
                _mm256_set1_epi64x(0x4330_0000_0000_0000),
            )),
            _mm256_set1_pd(4_503_599_627_370_496.0 + 1023.0),
        );
        let big = _mm256_cmp_pd::<_CMP_GT_OQ>(m, _mm256_set1_pd(std::f64::consts::SQRT_2));
        let m = _mm256_blendv_pd(m, _mm256_mul_pd(m, _mm256_set1_pd(0.5)), big);
        let e = _mm256_blendv_pd(e, _mm256_add_pd(e, _mm256_set1_pd(1.0)), big);
        let one = _mm256_set1_pd(1.0);
        let s = _mm256_div_pd(_mm256_sub_pd(m, one), _mm256_add_pd(m, one));
        let z = _mm256_mul_pd(s, s);
        let mut series = _mm256_set1_pd(1.0 / 17.0);
        for c in [15.0, 13.0, 11.0, 9.0, 7.0, 5.0, 3.0, 1.0] {
            series = _mm256_add_pd(_mm256_set1_pd(1.0 / c), _mm256_mul_pd(z, series));
        }
        let ln = _mm256_add_pd(
            _mm256_mul_pd(e, _mm256_set1_pd(super::LN2_HI)),
            _mm256_add_pd(
                _mm256_mul_pd(e, _mm256_set1_pd(super::LN2_LO)),
                _mm256_mul_pd(_mm256_mul_pd(_mm256_set1_pd(2.0), s), series),
            ),
        );
        let k = _mm256_mul_pd(_mm256_mul_pd(_mm256_set1_pd(0.5), r2), ln);
        let keep = _mm256_cmp_pd::<_CMP_GE_OQ>(r2, _mm256_set1_pd(f64::MIN_POSITIVE));
        _mm256_and_pd(k, keep)
    }
}

/// Sums of moving least squares at v: Σw, Σw·p̂, Σw·q, the second moments Σw·p̂p̂ᵀ and the
/// cross moments Σw·p̂qᵀ, with p̂ = v - p and w = 1/|p - v|².
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct MlsMoments {
    pub sw: f64,
    pub px: f64,
    pub py: f64,
    pub qx: f64,
    pub qy: f64,
    pub pxx: f64,
    pub pxy: f64,
    pub pyy: f64,
    pub pxqx: f64,
    pub pxqy: f64,
    pub pyqx: f64,
    pub pyqy: f64,
}

impl MlsMoments {
    /// The sums of four lanes' partial sums, added in a fixed order.
    fn from_lanes(s: [[f64; 4]; 12]) -> MlsMoments {
        let mut t = [0.0; 12];
        for (t, v) in t.iter_mut().zip(s) {
            *t = (v[0] + v[1]) + (v[2] + v[3]);
        }
        MlsMoments {
            sw: t[0],
            px: t[1],
            py: t[2],
            qx: t[3],
            qy: t[4],
            pxx: t[5],
            pxy: t[6],
            pyy: t[7],
            pxqx: t[8],
            pxqy: t[9],
            pyqx: t[10],
            pyqy: t[11],
        }
    }
}

/// Lanes closer than this (squared) to v mean v is on a control point.
pub(crate) const ON_POINT: f64 = 1e-18;

fn mls_moments(c: &Chunks, vx: f64, vy: f64) -> Option<MlsMoments> {
    let mut s = [[0.0f64; 4]; 12];
    let mut near = [f64::INFINITY; 4];
    for k in 0..c.x.len() {
        let (x, y, qx, qy, on) = (&c.x[k], &c.y[k], &c.a[k], &c.b[k], &c.on[k]);
        for l in 0..4 {
            let (ax, ay) = (vx - x[l], vy - y[l]);
            let d2 = ax * ax + ay * ay;
            // As minpd: the second operand unless the first is less.
            near[l] = if near[l] < d2 { near[l] } else { d2 };
            let w = on[l] / d2;
            let (wx, wy) = (w * ax, w * ay);
            let terms = [
                w,
                wx,
                wy,
                w * qx[l],
                w * qy[l],
                wx * ax,
                wx * ay,
                wy * ay,
                wx * qx[l],
                wx * qy[l],
                wy * qx[l],
                wy * qy[l],
            ];
            for (acc, t) in s.iter_mut().zip(terms) {
                acc[l] += t;
            }
        }
    }
    if near.iter().any(|&d| d < ON_POINT) {
        return None;
    }
    Some(MlsMoments::from_lanes(s))
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn mls_moments_avx2(c: &Chunks, vx: f64, vy: f64) -> Option<MlsMoments> {
    use std::arch::x86_64::*;
    let (px, py) = (_mm256_set1_pd(vx), _mm256_set1_pd(vy));
    let mut s = [_mm256_setzero_pd(); 12];
    let mut near = _mm256_set1_pd(f64::INFINITY);
    for k in 0..c.x.len() {
        let ax = _mm256_sub_pd(px, _mm256_loadu_pd(c.x[k].as_ptr()));
        let ay = _mm256_sub_pd(py, _mm256_loadu_pd(c.y[k].as_ptr()));
        let (qx, qy) = (
            _mm256_loadu_pd(c.a[k].as_ptr()),
            _mm256_loadu_pd(c.b[k].as_ptr()),
        );
        let d2 = _mm256_add_pd(_mm256_mul_pd(ax, ax), _mm256_mul_pd(ay, ay));
        near = _mm256_min_pd(near, d2);
        let w = _mm256_div_pd(_mm256_loadu_pd(c.on[k].as_ptr()), d2);
        let (wx, wy) = (_mm256_mul_pd(w, ax), _mm256_mul_pd(w, ay));
        let terms = [
            w,
            wx,
            wy,
            _mm256_mul_pd(w, qx),
            _mm256_mul_pd(w, qy),
            _mm256_mul_pd(wx, ax),
            _mm256_mul_pd(wx, ay),
            _mm256_mul_pd(wy, ay),
            _mm256_mul_pd(wx, qx),
            _mm256_mul_pd(wx, qy),
            _mm256_mul_pd(wy, qx),
            _mm256_mul_pd(wy, qy),
        ];
        for (acc, t) in s.iter_mut().zip(terms) {
            *acc = _mm256_add_pd(*acc, t);
        }
    }
    if avx2::lanes(near).iter().any(|&d| d < ON_POINT) {
        return None;
    }
    let mut out = [[0.0; 4]; 12];
    for (o, v) in out.iter_mut().zip(s) {
        *o = avx2::lanes(v);
    }
    Some(MlsMoments::from_lanes(out))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_kernel_matches_the_library_ln_within_two_ulps() {
        let mut r2 = 1e-300f64;
        while r2 < 1e300 {
            for f in [1.0, 1.1, 1.414, 1.41422, 1.7, 1.99999] {
                let v = r2 * f;
                let exact = 0.5 * v * v.ln();
                let got = tps_kernel(v);
                assert!(
                    (got - exact).abs() <= 4.0 * f64::EPSILON * exact.abs(),
                    "{v}: {got} vs {exact}"
                );
            }
            r2 *= 7.3;
        }
        assert_eq!(tps_kernel(0.0), 0.0);
        assert_eq!(tps_kernel(1.0), 0.0);
        assert_eq!(tps_kernel(f64::NAN), 0.0);
    }

    #[test]
    fn the_avx2_and_portable_loops_give_the_same_bits() {
        let pts: Vec<(f64, f64)> = (0..13)
            .map(|i| ((i as f64 * 1.37).sin() * 3.0, (i as f64 * 0.71).cos() * 2.0))
            .collect();
        let vals: Vec<(f64, f64)> = (0..13).map(|i| (i as f64 * 0.1 - 0.5, 0.3)).collect();
        let c = Chunks::new(&pts, &vals);
        for j in 0..50 {
            let (x, y) = (j as f64 * 0.13 - 3.0, 1.0 - j as f64 * 0.05);
            let p = tps_sum(&c, x, y);
            assert_eq!(p, c.tps_sum(x, y));
            // Debug prints every digit of every moment.
            let m = format!("{:?}", mls_moments(&c, x, y));
            assert_eq!(m, format!("{:?}", c.mls_moments(x, y)));
        }
        assert!(c.mls_moments(pts[12].0, pts[12].1).is_none());
    }
}
