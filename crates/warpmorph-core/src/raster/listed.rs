//! Listed rows: for fine meshes, whose spans are a few pixels long, a band's per-pixel source
//! positions are filled span by span and then sampled in long runs, so the kernel's set-up is
//! paid per run rather than per span. The bytes are those of painting span by span.

use super::kernel::Listed;
use super::painter::Painter;

/// A set of pixel indices, one bit each.
#[derive(Default)]
pub(crate) struct Bits(Vec<u64>);

impl Bits {
    pub(crate) fn clear(&mut self, n: usize) {
        self.0.clear();
        self.0.resize(n.div_ceil(64), 0);
    }

    /// Adds `i..j`.
    #[inline]
    pub(crate) fn mark(&mut self, i: usize, j: usize) {
        let (mut i, words) = (i, &mut self.0);
        while i < j {
            let (w, b) = (i / 64, i % 64);
            let n = (64 - b).min(j - i);
            words[w] |= (u64::MAX >> (64 - n)) << b;
            i += n;
        }
    }

    /// The runs `i..j` of consecutive members, in order.
    pub(crate) fn runs(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        let n = self.0.len() * 64;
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
            let j = seek(i, false);
            at = j;
            Some((i, j))
        })
    }
}

/// A band's source positions per pixel (both layers) and which pixels are to be sampled.
#[derive(Default)]
pub(crate) struct Rows {
    pub(crate) xa: Vec<f32>,
    pub(crate) ya: Vec<f32>,
    pub(crate) xb: Vec<f32>,
    pub(crate) yb: Vec<f32>,
    pub(crate) covered: Bits,
}

impl Rows {
    pub(crate) fn clear(&mut self, pixels: usize) {
        for v in [&mut self.xa, &mut self.ya, &mut self.xb, &mut self.yb] {
            v.resize(pixels, 0.0);
        }
        self.covered.clear(pixels);
    }

    /// Paints every run of covered pixels into `chunk` (whole rows of the grid, so a run may
    /// go on from one row into the next).
    pub(crate) fn paint(&self, painter: &Painter, chunk: &mut [u8]) {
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
}
