//! Thin-plate spline warps: the smoothest map (least bending energy) sending each `from` point to
//! its `to` point; with smoothing λ > 0 it approximates instead of interpolating.
//!
//! Solved in f64 on normalised coordinates (centred, unit RMS radius), so it meets its control
//! points to ~1e-9 px at λ = 0 (scikit-image's float32 solve misses them by ~0.05 px).

use crate::geom::Point;

/// Why a scattered-point map cannot be fitted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FitError {
    /// Fewer points than the map needs.
    #[error("{got} point(s) given; this method needs at least {need}")]
    TooFew {
        /// Points given.
        got: usize,
        /// Points needed.
        need: usize,
    },
    /// The linear system is singular: the points are collinear or coincide.
    #[error("the points all lie on one line (or coincide), so the system is singular")]
    Singular,
    /// The two sets differ in length.
    #[error("the two point sets have {0} and {1} points")]
    CountMismatch(usize, usize),
}

/// A fitted thin-plate spline map.
#[derive(Clone, Debug)]
pub struct ThinPlate {
    centers: Vec<(f64, f64)>,
    weights: Vec<(f64, f64)>,
    affine: [(f64, f64); 3],
    shift: (f64, f64),
    scale: f64,
}

/// The radial basis r² ln r, written with r² (0 at r = 0).
#[inline]
fn kernel(r2: f64) -> f64 {
    if r2 <= 0.0 {
        0.0
    } else {
        0.5 * r2 * r2.ln()
    }
}

/// Solves `a x = b` for two right-hand sides by Gaussian elimination with partial pivoting.
/// `a` is n x n row-major. `None` when singular.
pub(crate) fn solve(mut a: Vec<f64>, mut b: Vec<(f64, f64)>, n: usize) -> Option<Vec<(f64, f64)>> {
    let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
    for col in 0..n {
        let piv =
            (col..n).max_by(|&i, &j| a[i * n + col].abs().total_cmp(&a[j * n + col].abs()))?;
        if a[piv * n + col].abs() <= 1e-12 * scale {
            return None;
        }
        if piv != col {
            for k in 0..n {
                a.swap(piv * n + k, col * n + k);
            }
            b.swap(piv, col);
        }
        let d = a[col * n + col];
        for row in col + 1..n {
            let f = a[row * n + col] / d;
            if f == 0.0 {
                continue;
            }
            for k in col..n {
                a[row * n + k] -= f * a[col * n + k];
            }
            b[row].0 -= f * b[col].0;
            b[row].1 -= f * b[col].1;
        }
    }
    let mut x = vec![(0.0, 0.0); n];
    for row in (0..n).rev() {
        let (mut sx, mut sy) = b[row];
        for k in row + 1..n {
            sx -= a[row * n + k] * x[k].0;
            sy -= a[row * n + k] * x[k].1;
        }
        let d = a[row * n + row];
        x[row] = (sx / d, sy / d);
    }
    x.iter()
        .all(|v| v.0.is_finite() && v.1.is_finite())
        .then_some(x)
}

impl ThinPlate {
    /// Fits the spline with `from[i] -> to[i]`; `smooth` is λ (0 interpolates), in the units of
    /// the normalised problem (points centred and scaled to unit RMS radius).
    pub fn fit(from: &[Point], to: &[Point], smooth: f64) -> Result<ThinPlate, FitError> {
        let n = from.len();
        if n != to.len() {
            return Err(FitError::CountMismatch(n, to.len()));
        }
        if n < 3 {
            return Err(FitError::TooFew { got: n, need: 3 });
        }
        let (cx, cy) = from.iter().fold((0.0, 0.0), |(x, y), p| {
            (x + p.x / n as f64, y + p.y / n as f64)
        });
        let rms = (from
            .iter()
            .map(|p| (p.x - cx).powi(2) + (p.y - cy).powi(2))
            .sum::<f64>()
            / n as f64)
            .sqrt()
            .max(1e-12);
        let scale = 1.0 / rms;
        let c: Vec<(f64, f64)> = from
            .iter()
            .map(|p| ((p.x - cx) * scale, (p.y - cy) * scale))
            .collect();
        let m = n + 3;
        let mut a = vec![0.0; m * m];
        for i in 0..n {
            for j in 0..n {
                let (dx, dy) = (c[i].0 - c[j].0, c[i].1 - c[j].1);
                a[i * m + j] = kernel(dx * dx + dy * dy) + if i == j { smooth } else { 0.0 };
            }
            let p = [1.0, c[i].0, c[i].1];
            for (k, v) in p.iter().enumerate() {
                a[i * m + n + k] = *v;
                a[(n + k) * m + i] = *v;
            }
        }
        let mut b: Vec<(f64, f64)> = to.iter().map(|p| (p.x, p.y)).collect();
        b.extend([(0.0, 0.0); 3]);
        let x = solve(a, b, m).ok_or(FitError::Singular)?;
        Ok(ThinPlate {
            centers: c,
            weights: x[..n].to_vec(),
            affine: [x[n], x[n + 1], x[n + 2]],
            shift: (cx, cy),
            scale,
        })
    }

    /// The mapped position of `p`.
    pub fn apply(&self, p: Point) -> Point {
        let (x, y) = (
            (p.x - self.shift.0) * self.scale,
            (p.y - self.shift.1) * self.scale,
        );
        let [a0, ax, ay] = self.affine;
        let (mut ox, mut oy) = (a0.0 + ax.0 * x + ay.0 * y, a0.1 + ax.1 * x + ay.1 * y);
        for (c, w) in self.centers.iter().zip(&self.weights) {
            let (dx, dy) = (x - c.0, y - c.1);
            let u = kernel(dx * dx + dy * dy);
            ox += w.0 * u;
            oy += w.1 * u;
        }
        Point::new(ox, oy)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pts() -> (Vec<Point>, Vec<Point>) {
        let mut g = crate::testutil::Lcg::new(7);
        let mut r = || g.unit();
        let from: Vec<Point> = (0..70)
            .map(|_| Point::new(r() * 1000.0, r() * 1000.0))
            .collect();
        let to = from
            .iter()
            .map(|p| Point::new(p.x + (r() - 0.5) * 40.0, p.y + (r() - 0.5) * 40.0))
            .collect();
        (from, to)
    }

    #[test]
    fn interpolates_its_control_points_within_1e_6_px() {
        let (from, to) = pts();
        let t = ThinPlate::fit(&from, &to, 0.0).unwrap();
        let worst = from
            .iter()
            .zip(&to)
            .map(|(f, q)| t.apply(*f).distance(*q))
            .fold(0.0, f64::max);
        assert!(worst < 1e-6, "{worst}");
    }

    #[test]
    fn reproduces_affine_maps_and_smooths_with_lambda() {
        let (from, _) = pts();
        let to: Vec<Point> = from
            .iter()
            .map(|p| Point::new(2.0 * p.x - 0.5 * p.y + 3.0, p.y + 1.0))
            .collect();
        let t = ThinPlate::fit(&from, &to, 0.0).unwrap();
        let q = t.apply(Point::new(123.0, 456.0));
        assert!(q.distance(Point::new(2.0 * 123.0 - 228.0 + 3.0, 457.0)) < 1e-6);
        let (from, to) = pts();
        let exact = ThinPlate::fit(&from, &to, 0.0).unwrap();
        let smooth = ThinPlate::fit(&from, &to, 10.0).unwrap();
        let miss = |t: &ThinPlate| {
            from.iter()
                .zip(&to)
                .map(|(f, q)| t.apply(*f).distance(*q))
                .sum::<f64>()
        };
        assert!(miss(&smooth) > 100.0 * miss(&exact).max(1e-9));
    }

    #[test]
    fn collinear_points_are_singular() {
        let from: Vec<Point> = (0..5)
            .map(|i| Point::new(i as f64, 2.0 * i as f64))
            .collect();
        assert_eq!(
            ThinPlate::fit(&from, &from, 0.0).unwrap_err(),
            FitError::Singular
        );
        assert!(matches!(
            ThinPlate::fit(&from[..2], &from[..2], 0.0),
            Err(FitError::TooFew { .. })
        ));
    }
}
