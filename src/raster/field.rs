//! Dense inverse maps: a destination-to-source position evaluated at grid nodes every `step`
//! pixels (step 1 = at every pixel, exact) and interpolated bilinearly between them. Inside a node
//! cell the interpolated position is linear along a row, so each cell row is one span for the
//! painter, the same kernels as the mesh rasteriser uses.

use super::rasterize::BAND_ROWS;
use super::render::{Painter, SpanMap};
use crate::geom::Point;
use image::RgbaImage;
use rayon::prelude::*;

/// A destination-to-source map sampled at grid nodes of a `width` x `height` image.
#[derive(Clone, Debug)]
pub struct DenseField {
    width: usize,
    height: usize,
    xs: Vec<usize>,
    ys: Vec<usize>,
    pos: Vec<Point>,
}

fn nodes(n: usize, step: usize) -> Vec<usize> {
    let mut v: Vec<usize> = (0..n).step_by(step).collect();
    if *v.last().unwrap() != n - 1 {
        v.push(n - 1);
    }
    if v.len() == 1 {
        v.push(0);
    }
    v
}

impl DenseField {
    /// Evaluates `map` (destination pixel -> source position) at nodes `step` pixels apart (the
    /// last row and column always included), in parallel.
    pub fn evaluate(
        width: usize,
        height: usize,
        step: usize,
        map: impl Fn(Point) -> Point + Sync,
    ) -> DenseField {
        let (xs, ys) = (nodes(width, step.max(1)), nodes(height, step.max(1)));
        let pos = ys
            .par_iter()
            .flat_map_iter(|&y| {
                let m = &map;
                xs.iter().map(move |&x| m(Point::new(x as f64, y as f64)))
            })
            .collect();
        DenseField {
            width,
            height,
            xs,
            ys,
            pos,
        }
    }

    /// The node positions (x, y) with their mapped source positions.
    pub fn nodes(&self) -> impl Iterator<Item = (Point, Point)> + '_ {
        self.ys.iter().enumerate().flat_map(move |(j, &y)| {
            self.xs.iter().enumerate().map(move |(i, &x)| {
                (
                    Point::new(x as f64, y as f64),
                    self.pos[j * self.xs.len() + i],
                )
            })
        })
    }

    /// The interpolated source position of destination pixel (x, y).
    pub fn at(&self, x: usize, y: usize) -> Point {
        let (i, tx) = locate(&self.xs, x);
        let (j, ty) = locate(&self.ys, y);
        let nx = self.xs.len();
        let p = |i: usize, j: usize| self.pos[j * nx + i];
        let top = p(i, j).lerp(p(i + 1, j), tx);
        let bottom = p(i, j + 1).lerp(p(i + 1, j + 1), tx);
        top.lerp(bottom, ty)
    }

    fn row_ends(&self, j: usize, ty: f64, i: usize) -> (Point, Point) {
        let nx = self.xs.len();
        let p = |i: usize, j: usize| self.pos[j * nx + i];
        (
            p(i, j).lerp(p(i, j + 1), ty),
            p(i + 1, j).lerp(p(i + 1, j + 1), ty),
        )
    }
}

/// The cell of `v` among sorted `nodes` and its fraction in it.
fn locate(nodes: &[usize], v: usize) -> (usize, f64) {
    let i = nodes
        .partition_point(|&n| n <= v)
        .saturating_sub(1)
        .min(nodes.len() - 2);
    let (a, b) = (nodes[i], nodes[i + 1]);
    (
        i,
        if b > a {
            (v - a) as f64 / (b - a) as f64
        } else {
            0.0
        },
    )
}

/// Renders through one field (`fb` absent) or two blended, with `painter` (whose sources have
/// the fields' size).
pub fn render_fields(painter: &Painter, fa: &DenseField, fb: Option<&DenseField>) -> RgbaImage {
    let (w, h) = (fa.width, fa.height);
    if let Some(fb) = fb {
        assert_eq!(
            (fb.xs.len(), fb.ys.len(), fb.width, fb.height),
            (fa.xs.len(), fa.ys.len(), w, h)
        );
    }
    let mut out = RgbaImage::new(w as u32, h as u32);
    let stride = w * 4;
    let buf: &mut [u8] = out.as_mut();
    buf.par_chunks_mut(stride * BAND_ROWS)
        .enumerate()
        .for_each(|(band, chunk)| {
            for (r, row) in chunk.chunks_exact_mut(stride).enumerate() {
                let y = band * BAND_ROWS + r;
                let (j, ty) = locate(&fa.ys, y);
                for i in 0..fa.xs.len() - 1 {
                    let (x0, x1) = (fa.xs[i], fa.xs[i + 1]);
                    // Each cell owns [x0, x1); the last one also owns its right edge.
                    let end = if i + 2 == fa.xs.len() { x1 + 1 } else { x1 };
                    if end <= x0 {
                        continue;
                    }
                    let span = |f: &DenseField| {
                        let (p0, p1) = f.row_ends(j, ty, i);
                        let n = (x1 - x0).max(1) as f64;
                        SpanMap {
                            start: (p0.x, p0.y),
                            step: ((p1.x - p0.x) / n, (p1.y - p0.y) / n),
                        }
                    };
                    let ma = span(fa);
                    let mb = fb.map(span).unwrap_or(ma);
                    painter.paint(ma, mb, &mut row[x0 * 4..end * 4]);
                }
            }
        });
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::raster::{Sampling, Source};

    #[test]
    fn interpolation_is_exact_at_nodes_and_linear_between() {
        let f = DenseField::evaluate(21, 11, 5, |p| Point::new(p.x * 2.0 + 1.0, p.y * p.y));
        for (node, mapped) in f.nodes() {
            assert_eq!(f.at(node.x as usize, node.y as usize), mapped);
        }
        assert_eq!(f.at(7, 0), Point::new(15.0, 0.0));
        assert_eq!(f.at(20, 10), Point::new(41.0, 100.0));
    }

    #[test]
    fn an_integer_shift_field_moves_pixels_exactly() {
        let img = RgbaImage::from_fn(30, 20, |x, y| {
            image::Rgba([x as u8 * 8, y as u8 * 12, 77, 255])
        });
        let src = Source::new(&img, false);
        let painter = Painter::one(&src, Sampling::default());
        for step in [1, 4, 7] {
            let f = DenseField::evaluate(30, 20, step, |p| Point::new(p.x + 3.0, p.y - 2.0));
            let out = render_fields(&painter, &f, None);
            for y in 2..20u32 {
                for x in 0..27u32 {
                    assert_eq!(
                        out.get_pixel(x, y),
                        img.get_pixel(x + 3, y - 2),
                        "step {step} ({x},{y})"
                    );
                }
            }
        }
    }
}
