//! The dense driver: a map given as a source position for every destination pixel (a
//! [`DenseMap`]) is read band by band, in parallel, into the listed positions the fast kernel
//! samples in long runs (or pixel by pixel through the general sampler), so no mesh is
//! rasterised and no image-sized table of positions is held. The bytes do not depend on the
//! thread count: each band's positions depend on its rows alone.

use super::listed::Rows;
use super::painter::{Painter, SpanMap};
use super::rasterize::BAND_ROWS;
use crate::map::DenseMap;
use image::RgbaImage;
use rayon::prelude::*;

/// Draws through `a` (positions in the painter's first source) and `b` (in its second, read
/// only when the painter blends) into `out`. Pixels whose position is not finite are left as
/// they are.
pub(crate) fn dense_bands(
    painter: &Painter,
    a: &dyn DenseMap,
    b: &dyn DenseMap,
    out: &mut RgbaImage,
) {
    let w = out.width() as usize;
    let stride = w * 4;
    if stride == 0 {
        return;
    }
    let listed = painter.lists();
    let blends = painter.blends();
    let buf: &mut [u8] = out.as_mut();
    buf.par_chunks_mut(stride * BAND_ROWS)
        .enumerate()
        .for_each_init(Rows::default, |rows, (band, chunk)| {
            let (y0, n) = (band * BAND_ROWS, chunk.len() / stride);
            rows.clear(n * w);
            a.fill_rows(w, y0, n, &mut rows.xa, &mut rows.ya);
            if blends {
                b.fill_rows(w, y0, n, &mut rows.xb, &mut rows.yb);
            }
            let finite = |i: usize| {
                rows.xa[i].is_finite()
                    && rows.ya[i].is_finite()
                    && (!blends || (rows.xb[i].is_finite() && rows.yb[i].is_finite()))
            };
            let mut i = 0;
            while i < n * w {
                // Runs of finite positions.
                while i < n * w && !finite(i) {
                    i += 1;
                }
                let start = i;
                while i < n * w && finite(i) {
                    i += 1;
                }
                if start < i {
                    rows.covered.mark(start, i);
                }
            }
            if listed {
                rows.paint(painter, chunk);
                return;
            }
            let at = |x: &[f32], y: &[f32], i: usize| SpanMap {
                start: (x[i] as f64, y[i] as f64),
                step: (0.0, 0.0),
            };
            for (s, e) in rows.covered.runs() {
                for i in s..e {
                    let ma = at(&rows.xa, &rows.ya, i);
                    let mb = if blends {
                        at(&rows.xb, &rows.yb, i)
                    } else {
                        ma
                    };
                    painter.paint(ma, mb, &mut chunk[i * 4..i * 4 + 4]);
                }
            }
        });
}
