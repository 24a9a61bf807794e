//! Filling per-pixel source positions along a line, four at a time.

use super::kernel::{Line, Track};

/// The positions `line.point(k)` into `xs`, `ys` (the same values, four at a time).
#[inline]
pub(crate) fn fill(xs: &mut [f32], ys: &mut [f32], line: Line) {
    let n = xs.len();
    let ys = &mut ys[..n];
    let mut k = 0;
    #[cfg(target_arch = "x86_64")]
    // SAFETY: SSE2 is part of x86-64; each store writes xs[k..k + 4] and ys[k..k + 4] with
    // k + 4 <= n = xs.len() = ys.len().
    unsafe {
        use std::arch::x86_64::*;
        let (sx, sy) = (_mm_set1_ps(line.start.0), _mm_set1_ps(line.start.1));
        let (dx, dy) = (_mm_set1_ps(line.step.0), _mm_set1_ps(line.step.1));
        let mut kv = _mm_setr_ps(0.0, 1.0, 2.0, 3.0);
        while k + 4 <= n {
            debug_assert!(k + 4 <= xs.len() && k + 4 <= ys.len());
            _mm_storeu_ps(xs.as_mut_ptr().add(k), _mm_add_ps(sx, _mm_mul_ps(kv, dx)));
            _mm_storeu_ps(ys.as_mut_ptr().add(k), _mm_add_ps(sy, _mm_mul_ps(kv, dy)));
            kv = _mm_add_ps(kv, _mm_set1_ps(4.0));
            k += 4;
        }
    }
    for k in k..n {
        (xs[k], ys[k]) = line.point(k);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn filled_positions_are_the_lines_points() {
        let line = Line {
            start: (3.25, -1.5),
            step: (0.37, 1.01),
        };
        for n in [0, 1, 3, 4, 9, 33] {
            let (mut xs, mut ys) = (vec![0.0; n], vec![0.0; n]);
            fill(&mut xs, &mut ys, line);
            for k in 0..n {
                assert_eq!((xs[k], ys[k]), line.point(k));
            }
        }
    }
}
