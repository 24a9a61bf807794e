//! Dense fields drawn bicubically: a field (TPS, MLS) is evaluated exactly on a lattice of
//! nodes every [`STEP`] (MLS) or [`SMOOTH_STEP`] (TPS) pixels and read at every pixel through Catmull-Rom interpolation of
//! those nodes. Each cell's error is estimated by Richardson's rule: the same
//! interpolation on every other node (twice the spacing) errs about 2³ = 8 times as much, so
//! the two differ by about 7 times the fine one's error. Cells whose estimate exceeds
//! [`ESTIMATE_LIMIT`] (near control points, where MLS weights and the spline's r² ln r bend
//! sharply) are evaluated exactly at every pixel. On the sample fields the drawn map stays
//! within 0.08 px of the exact one at every pixel (benches/field_error.rs: 0.04–0.08 px at 512²
//! and 1024²), evaluating the field exactly at a sixteenth (MLS) or a sixty-fourth (TPS) of the
//! pixels plus the 0.3–2 % in cells over the limit.
//!
//! The positions are made a band of rows at a time ([`DenseMap`]): nothing image-sized but
//! the node lattice (1/16 or 1/64 of the pixels) is held.

use super::adaptive::{Field, FIELD_TOLERANCE};
use crate::geom::Point;
use crate::map::DenseMap;
use rayon::prelude::*;

/// Node spacing, pixels, for fields that bend sharply near their control points (MLS).
pub const STEP: usize = 4;

/// Node spacing for smooth fields (the thin-plate spline, whose kernel is C¹ with bounded
/// curvature away from the points): a quarter of the nodes.
pub const SMOOTH_STEP: usize = 8;

/// Node rings beyond the image on each side: the coarse interpolant's stencil (nodes every
/// 2·STEP) reaches two fine nodes out.
const RING: usize = 2;

/// A cell whose estimated error exceeds this many pixels is evaluated exactly at every pixel.
/// A fifth of the tolerance: the estimate is a model of the error, not a bound (measured: the
/// largest error left in the cells it passes is about twice the limit).
pub const ESTIMATE_LIMIT: f64 = FIELD_TOLERANCE / 5.0;

/// Catmull-Rom weights of the four nodes around a point a fraction `t` of the way between the
/// middle two.
fn catmull_rom(t: f64) -> [f64; 4] {
    let (t2, t3) = (t * t, t * t * t);
    [
        (-t3 + 2.0 * t2 - t) / 2.0,
        (3.0 * t3 - 5.0 * t2 + 2.0) / 2.0,
        (-3.0 * t3 + 4.0 * t2 + t) / 2.0,
        (t3 - t2) / 2.0,
    ]
}

/// A field's exact values on a node lattice, read at every pixel of a target (see the module
/// documentation).
pub struct CubicField<F> {
    field: F,
    /// Target size, pixels.
    size: (usize, usize),
    /// Nodes per lattice row.
    cols: usize,
    /// Node (i, j) at pixel ((i - RING)·STEP, (j - RING)·STEP), row by row.
    nodes: Vec<Point>,
    /// Node spacing, pixels.
    step: usize,
    /// Weights of the fine (step) and coarse (2·step) interpolants at each pixel offset.
    fine: Vec<[f64; 4]>,
    coarse: Vec<[f64; 4]>,
}

impl<F: Field> CubicField<F> {
    /// The lattice of `field` over a `width` x `height` target, nodes every `step` pixels
    /// ([`STEP`] or [`SMOOTH_STEP`]; evaluated in parallel, the same values whatever the thread
    /// count).
    pub fn new(field: F, (width, height): (u32, u32), step: usize) -> CubicField<F> {
        assert!(step >= 1, "a node spacing of at least one pixel");
        let (w, h) = (width.max(1) as usize, height.max(1) as usize);
        // The coarse stencil of the last pixel reaches node 2·((w - 1) / 8) + 6 <= (w - 1) / 4 + 6.
        let (cols, rows) = ((w - 1) / step + 7, (h - 1) / step + 7);
        let at = |i: usize| (i as f64 - RING as f64) * step as f64;
        let nodes = (0..cols * rows)
            .into_par_iter()
            .with_min_len(256)
            .map(|k| field.eval(Point::new(at(k % cols), at(k / cols))))
            .collect();
        CubicField {
            field,
            size: (w, h),
            cols,
            nodes,
            step,
            fine: (0..step)
                .map(|r| catmull_rom(r as f64 / step as f64))
                .collect(),
            coarse: (0..2 * step)
                .map(|r| catmull_rom(r as f64 / (2 * step) as f64))
                .collect(),
        }
    }

    /// The nodes' column values of lattice rows `j0, j0 + stride, …` (four of them) weighted
    /// by `wy`, for the columns `i = first, first + stride, …`, into `out[i]`.
    fn vertical(&self, j0: usize, stride: usize, wy: &[f64; 4], out: &mut [Point]) {
        let c = self.cols;
        let row = |k: usize| &self.nodes[(j0 + k * stride) * c..(j0 + k * stride + 1) * c];
        let (r0, r1, r2, r3) = (row(0), row(1), row(2), row(3));
        for (i, o) in out.iter_mut().enumerate().step_by(stride) {
            o.x = wy[0] * r0[i].x + wy[1] * r1[i].x + wy[2] * r2[i].x + wy[3] * r3[i].x;
            o.y = wy[0] * r0[i].y + wy[1] * r1[i].y + wy[2] * r2[i].y + wy[3] * r3[i].y;
        }
    }

    /// One cell row's positions (pixel rows `step·cy ..`, at most `step` of them): `rows[r]` gets
    /// row r's positions; cells whose estimate is over the limit evaluated exactly.
    fn cell_row(&self, cy: usize, scratch: &mut Scratch, rows: &mut [Vec<Point>]) {
        let (w, h) = self.size;
        let cells = w.div_ceil(self.step);
        scratch.estimate.clear();
        scratch.estimate.resize(cells, 0.0);
        scratch.v4.resize(self.cols, Point::new(0.0, 0.0));
        scratch.v8.resize(self.cols, Point::new(0.0, 0.0));
        let n = (h - cy * self.step).min(self.step);
        for (r, line) in rows.iter_mut().enumerate().take(n) {
            let y = cy * self.step + r;
            // Fine: lattice rows cy + 1 .. cy + 4 (pixels 4(cy - 1) .. 4(cy + 2)).
            self.vertical(cy + 1, 1, &self.fine[y % self.step], &mut scratch.v4);
            // Coarse: every other lattice row from 2·(y / 8) (pixel 8(y / 8 - 1)).
            let c8 = y / (2 * self.step);
            self.vertical(
                2 * c8,
                2,
                &self.coarse[y % (2 * self.step)],
                &mut scratch.v8,
            );
            line.resize(w, Point::new(0.0, 0.0));
            let (v4, v8) = (&scratch.v4, &scratch.v8);
            for (cx, (cell, slot)) in line
                .chunks_mut(self.step)
                .zip(scratch.estimate.iter_mut())
                .enumerate()
            {
                // The fine stencil is the cell's; the coarse one its pair of cells'.
                let f = [v4[cx + 1], v4[cx + 2], v4[cx + 3], v4[cx + 4]];
                let b = 2 * (cx / 2);
                let c = [v8[b], v8[b + 2], v8[b + 4], v8[b + 6]];
                let half = (cx % 2) * self.step;
                let mut worst = *slot;
                for (r, p) in cell.iter_mut().enumerate() {
                    let (wf, wc) = (&self.fine[r], &self.coarse[half + r]);
                    let fx = wf[0] * f[0].x + wf[1] * f[1].x + wf[2] * f[2].x + wf[3] * f[3].x;
                    let fy = wf[0] * f[0].y + wf[1] * f[1].y + wf[2] * f[2].y + wf[3] * f[3].y;
                    let gx = wc[0] * c[0].x + wc[1] * c[1].x + wc[2] * c[2].x + wc[3] * c[3].x;
                    let gy = wc[0] * c[0].y + wc[1] * c[1].y + wc[2] * c[2].y + wc[3] * c[3].y;
                    let e = (fx - gx) * (fx - gx) + (fy - gy) * (fy - gy);
                    // Not finite (a field blowing up): as bad as can be.
                    worst = if e.is_finite() {
                        worst.max(e)
                    } else {
                        f64::INFINITY
                    };
                    *p = Point::new(fx, fy);
                }
                *slot = worst;
            }
        }
        // Richardson: the coarse interpolant errs about 8 times the fine one, so their
        // difference is about 7 times the fine one's error.
        let limit2 = (7.0 * ESTIMATE_LIMIT) * (7.0 * ESTIMATE_LIMIT);
        for (cx, &e) in scratch.estimate.iter().enumerate() {
            if e > limit2 {
                for (r, line) in rows.iter_mut().enumerate().take(n) {
                    let y = (cy * self.step + r) as f64;
                    for (x, p) in line
                        .iter_mut()
                        .enumerate()
                        .skip(cx * self.step)
                        .take(self.step)
                    {
                        *p = self.field.eval(Point::new(x as f64, y));
                    }
                }
            }
        }
    }
}

/// Per-band working space.
#[derive(Default)]
struct Scratch {
    v4: Vec<Point>,
    v8: Vec<Point>,
    estimate: Vec<f64>,
}

impl<F: Field> DenseMap for CubicField<F> {
    fn fill_rows(&self, width: usize, y0: usize, rows: usize, xs: &mut [f32], ys: &mut [f32]) {
        assert_eq!(width, self.size.0, "a dense field is made for one width");
        let mut scratch = Scratch::default();
        let mut lines: Vec<Vec<Point>> =
            (0..self.step).map(|_| Vec::with_capacity(width)).collect();
        let end = (y0 + rows).min(self.size.1);
        if y0 >= end {
            return;
        }
        for cy in y0 / self.step..=(end - 1) / self.step {
            self.cell_row(cy, &mut scratch, &mut lines);
            for (r, line) in lines.iter().enumerate() {
                let y = cy * self.step + r;
                if y < y0 || y >= end {
                    continue;
                }
                let o = (y - y0) * width;
                for (k, p) in line.iter().enumerate() {
                    xs[o + k] = p.x as f32;
                    ys[o + k] = p.y as f32;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::warp::mls::MlsKind;
    use crate::warp::scattered::{Scattered, ScatteredMap};

    /// The dense positions of `f` over a `w` x `h` target, in bands of `band` rows.
    fn positions<F: Field>(
        f: &CubicField<F>,
        (w, h): (usize, usize),
        band: usize,
    ) -> Vec<(f32, f32)> {
        let mut out = Vec::new();
        for y0 in (0..h).step_by(band) {
            let n = band.min(h - y0);
            let (mut xs, mut ys) = (vec![0.0; n * w], vec![0.0; n * w]);
            f.fill_rows(w, y0, n, &mut xs, &mut ys);
            out.extend(xs.into_iter().zip(ys));
        }
        out
    }

    struct Affine;
    impl Field for Affine {
        fn eval(&self, p: Point) -> Point {
            Point::new(1.1 * p.x - 0.2 * p.y + 3.5, 0.3 * p.x + 0.9 * p.y - 7.25)
        }
    }

    #[test]
    fn an_affine_field_is_reproduced() {
        let (w, h) = (37, 23);
        let f = CubicField::new(&Affine, (w as u32, h as u32), STEP);
        for (i, (x, y)) in positions(&f, (w, h), 32).into_iter().enumerate() {
            let e = Affine.eval(Point::new((i % w) as f64, (i / w) as f64));
            assert!((x as f64 - e.x).abs() < 1e-4 && (y as f64 - e.y).abs() < 1e-4);
        }
    }

    #[test]
    fn every_pixel_is_within_the_tolerance_of_the_exact_field_in_any_bands() {
        let mut rng = crate::testutil::Lcg::new(5);
        let (w, h) = (203usize, 141usize);
        let from: Vec<Point> = (0..25)
            .map(|_| Point::new(rng.unit() * w as f64, rng.unit() * h as f64))
            .collect();
        let to: Vec<Point> = from
            .iter()
            .map(|p| {
                Point::new(
                    p.x + 24.0 * (rng.unit() - 0.5),
                    p.y + 24.0 * (rng.unit() - 0.5),
                )
            })
            .collect();
        for method in [
            Scattered::Tps { smooth: 0.0 },
            Scattered::Mls {
                kind: MlsKind::Rigid,
                alpha: 1.0,
            },
        ] {
            let exact = ScatteredMap::fit(method, &to, &from).unwrap();
            let step = if matches!(method, Scattered::Tps { .. }) {
                SMOOTH_STEP
            } else {
                STEP
            };
            let f = CubicField::new(&exact, (w as u32, h as u32), step);
            let all = positions(&f, (w, h), 32);
            // Bands of any height give the same positions.
            assert_eq!(positions(&f, (w, h), 5), all, "{method}");
            let mut worst = 0.0f64;
            for (i, &(x, y)) in all.iter().enumerate() {
                let e = exact.eval(Point::new((i % w) as f64, (i / w) as f64));
                worst = worst.max(e.distance(Point::new(x as f64, y as f64)));
            }
            assert!(worst <= FIELD_TOLERANCE, "{method}: {worst}");
        }
    }
}
