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
    /// More points than the method takes.
    #[error("{got} points: a thin-plate spline takes at most {limit} (its system is dense); thin the points and smooth the fit (--smooth), or use an mls method")]
    TooMany {
        /// Points given.
        got: usize,
        /// The limit.
        limit: usize,
    },
    /// The two sets differ in length.
    #[error("the two point sets have {0} and {1} points")]
    CountMismatch(usize, usize),
}

/// A fitted thin-plate spline map.
#[derive(Clone, Debug)]
pub struct ThinPlate {
    /// The normalised centres with their weights, in lanes.
    lanes: Chunks,
    affine: [(f64, f64); 3],
    shift: (f64, f64),
    scale: f64,
}

use super::lanes::{tps_kernel as kernel, Chunks};

/// Most points a thin-plate spline is fitted through: its system is dense (n² numbers, 290 MB
/// at this count) and its factorisation cubic in n (some 4 s here at 5000 points).
pub const MAX_TPS_POINTS: usize = 6000;

/// A Householder reflection `I - 2·v·vᵀ` (v of unit length, zero before its first row `k`).
struct Reflection {
    v: Vec<f64>,
    k: usize,
}

impl Reflection {
    /// `z ← H z`.
    fn apply(&self, z: &mut [f64]) {
        let d: f64 = self.v[self.k..]
            .iter()
            .zip(&z[self.k..])
            .map(|(a, b)| a * b)
            .sum();
        for (zi, vi) in z[self.k..].iter_mut().zip(&self.v[self.k..]) {
            *zi -= 2.0 * d * vi;
        }
    }

    /// `M ← H M H` for a symmetric `M`: with u = M v and β = vᵀ u, the rank-2 update
    /// M - 2 v uᵀ - 2 u vᵀ + 4 β v vᵀ.
    fn conjugate(&self, m: &mut faer::Mat<f64>) {
        let n = m.nrows();
        let mut u = vec![0.0; n];
        for j in self.k..n {
            let vj = self.v[j];
            for (ui, mij) in u.iter_mut().zip(m.col_as_slice(j)) {
                *ui += mij * vj;
            }
        }
        let beta: f64 = self.v.iter().zip(&u).map(|(a, b)| a * b).sum();
        for j in 0..n {
            let (uj, vj) = (u[j], self.v[j]);
            let col = m.col_as_slice_mut(j);
            for i in 0..n {
                col[i] += -2.0 * self.v[i] * uj - 2.0 * u[i] * vj + 4.0 * beta * self.v[i] * vj;
            }
        }
    }
}

/// The QR factorisation of the n x 3 matrix [1 x y] by Householder reflections: the
/// reflections and the 3 x 3 upper triangle R. `None` when the points do not span an area.
fn qr_of_affine(c: &[(f64, f64)]) -> Option<(Vec<Reflection>, [[f64; 3]; 3])> {
    let n = c.len();
    let mut cols: [Vec<f64>; 3] = [
        vec![1.0; n],
        c.iter().map(|p| p.0).collect(),
        c.iter().map(|p| p.1).collect(),
    ];
    let mut refl = Vec::with_capacity(3);
    let mut r = [[0.0; 3]; 3];
    for k in 0..3 {
        let norm = cols[k][k..].iter().map(|x| x * x).sum::<f64>().sqrt();
        // Each column of [1 x y] has norm about √n in normalised units; a column left with
        // next to nothing is a linear combination of the others.
        if norm <= 1e-9 * (n as f64).sqrt() {
            return None;
        }
        let alpha = if cols[k][k] > 0.0 { -norm } else { norm };
        let mut v = vec![0.0; n];
        v[k] = cols[k][k] - alpha;
        v[k + 1..].copy_from_slice(&cols[k][k + 1..]);
        let vn = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        v.iter_mut().for_each(|x| *x /= vn);
        let h = Reflection { v, k };
        for col in cols.iter_mut().skip(k) {
            h.apply(col);
        }
        for (j, col) in cols.iter().enumerate() {
            for (i, row) in r.iter_mut().enumerate().take(j + 1) {
                row[j] = col[i];
            }
        }
        refl.push(h);
    }
    Some((refl, r))
}

/// The points centred on their mean and scaled to unit RMS radius, with the mean and scale.
fn normalised(from: &[Point]) -> (Vec<(f64, f64)>, (f64, f64), f64) {
    let n = from.len();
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
    let c = from
        .iter()
        .map(|p| ((p.x - cx) * scale, (p.y - cy) * scale))
        .collect();
    (c, (cx, cy), scale)
}

/// γ of Q₂ᵀ(K + λI)Q₂·γ = Q₂ᵀf in place of `rhs` (k x 2), by Cholesky of the bending block
/// `m[3.., 3..]` (k x k, positive definite unless the points are degenerate).
fn solve_bending(
    m: &mut faer::Mat<f64>,
    rhs: &mut faer::Mat<f64>,
    k: usize,
) -> Result<(), FitError> {
    use faer::dyn_stack::{MemBuffer, MemStack};
    use faer::linalg::cholesky::llt;
    use faer::reborrow::{Reborrow, ReborrowMut};
    let par = faer::Par::Seq;
    let mut b = m.as_mut().submatrix_mut(3, 3, k, k);
    let mut mem = MemBuffer::new(
        llt::factor::cholesky_in_place_scratch::<f64>(k, par, Default::default())
            .or(llt::solve::solve_in_place_scratch::<f64>(k, 2, par)),
    );
    llt::factor::cholesky_in_place(
        b.rb_mut(),
        Default::default(),
        par,
        MemStack::new(&mut mem),
        Default::default(),
    )
    .map_err(|_| FitError::Singular)?;
    llt::solve::solve_in_place(b.rb(), rhs.as_mut(), par, MemStack::new(&mut mem));
    Ok(())
}

/// The affine part a of each coordinate from R·a = (Qᵀf)[..3] - M[..3, 3..]·γ.
fn affine_part(
    g: &[Vec<f64>; 2],
    m: &faer::Mat<f64>,
    rhs: &faer::Mat<f64>,
    r: &[[f64; 3]; 3],
) -> [(f64, f64); 3] {
    let k = rhs.nrows();
    let mut affine = [(0.0, 0.0); 3];
    for (side, gs) in g.iter().enumerate() {
        let mut t = [0.0; 3];
        for (row, tr) in t.iter_mut().enumerate() {
            let mut v = gs[row];
            for i in 0..k {
                v -= m[(row, 3 + i)] * rhs[(i, side)];
            }
            *tr = v;
        }
        let mut a = [0.0; 3];
        for row in (0..3).rev() {
            let mut v = t[row];
            for col in row + 1..3 {
                v -= r[row][col] * a[col];
            }
            a[row] = v / r[row][row];
        }
        for (aff, av) in affine.iter_mut().zip(a) {
            if side == 0 {
                aff.0 = av;
            } else {
                aff.1 = av;
            }
        }
    }
    affine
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
        if n > MAX_TPS_POINTS {
            return Err(FitError::TooMany {
                got: n,
                limit: MAX_TPS_POINTS,
            });
        }
        let (c, (cx, cy), scale) = normalised(from);
        // The system [K + λI, P; Pᵀ, 0]·[w; a] = [f; 0] with P = [1 x y] = Q·R. Its weights
        // lie in the null space of Pᵀ, spanned by the last n - 3 columns Q₂ of Q, where
        // Q₂ᵀ(K + λI)Q₂ is positive definite (the spline's bending energy): w = Q₂γ with
        // Q₂ᵀ(K + λI)Q₂·γ = Q₂ᵀf by Cholesky, then R·a = Q₁ᵀ(f - (K + λI)w).
        let (refl, r) = qr_of_affine(&c).ok_or(FitError::Singular)?;
        let mut m = faer::Mat::<f64>::from_fn(n, n, |i, j| {
            let (dx, dy) = (c[i].0 - c[j].0, c[i].1 - c[j].1);
            kernel(dx * dx + dy * dy) + if i == j { smooth } else { 0.0 }
        });
        // M = QᵀKQ = H₃H₂H₁·K·H₁H₂H₃.
        for h in &refl {
            h.conjugate(&mut m);
        }
        let mut g: [Vec<f64>; 2] = [
            to.iter().map(|p| p.x).collect(),
            to.iter().map(|p| p.y).collect(),
        ];
        for gi in g.iter_mut() {
            for h in &refl {
                h.apply(gi);
            }
        }
        let k = n - 3;
        let mut rhs = faer::Mat::<f64>::from_fn(k, 2, |i, j| g[j][3 + i]);
        if k > 0 {
            solve_bending(&mut m, &mut rhs, k)?;
        }
        let affine = affine_part(&g, &m, &rhs, &r);
        // w = Q·[0; γ].
        let mut w: [Vec<f64>; 2] = [vec![0.0; n], vec![0.0; n]];
        for (side, ws) in w.iter_mut().enumerate() {
            for i in 0..k {
                ws[3 + i] = rhs[(i, side)];
            }
            for h in refl.iter().rev() {
                h.apply(ws);
            }
        }
        let weights: Vec<(f64, f64)> = w[0].iter().zip(&w[1]).map(|(&x, &y)| (x, y)).collect();
        let ok = weights.iter().all(|p| p.0.is_finite() && p.1.is_finite())
            && affine.iter().all(|p| p.0.is_finite() && p.1.is_finite());
        if !ok {
            return Err(FitError::Singular);
        }
        Ok(ThinPlate {
            lanes: Chunks::new(&c, &weights),
            affine,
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
        let (sx, sy) = self.lanes.tps_sum(x, y);
        Point::new(
            a0.0 + ax.0 * x + ay.0 * y + sx,
            a0.1 + ax.1 * x + ay.1 * y + sy,
        )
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

    /// The fit solves the bordered system itself: (K + λI)·w + P·a = f and Pᵀ·w = 0, checked
    /// row by row in the fit's normalised coordinates (independent of how it was solved).
    #[test]
    fn solves_the_bordered_system_for_any_smoothing() {
        let (from, to) = pts();
        for smooth in [0.0, 0.5, 1e3] {
            let t = ThinPlate::fit(&from, &to, smooth).unwrap();
            let (c, weights) = t.lanes.unpack();
            let [a0, ax, ay] = t.affine;
            let mut worst: f64 = 0.0;
            for (i, ci) in c.iter().enumerate() {
                let (mut sx, mut sy) = (
                    a0.0 + ax.0 * ci.0 + ay.0 * ci.1,
                    a0.1 + ax.1 * ci.0 + ay.1 * ci.1,
                );
                for (j, cj) in c.iter().enumerate() {
                    let (dx, dy) = (ci.0 - cj.0, ci.1 - cj.1);
                    let k = kernel(dx * dx + dy * dy) + if i == j { smooth } else { 0.0 };
                    sx += k * weights[j].0;
                    sy += k * weights[j].1;
                }
                worst = worst.max((sx - to[i].x).abs()).max((sy - to[i].y).abs());
            }
            assert!(worst < 1e-7, "λ = {smooth}: residual {worst}");
            for side in 0..2 {
                let pick = |w: &(f64, f64)| if side == 0 { w.0 } else { w.1 };
                let sums = weights.iter().zip(&c).fold([0.0f64; 3], |s, (w, ci)| {
                    [s[0] + pick(w), s[1] + pick(w) * ci.0, s[2] + pick(w) * ci.1]
                });
                let size = weights.iter().map(|w| pick(w).abs()).sum::<f64>();
                assert!(
                    sums.iter().all(|s| s.abs() <= 1e-9 * size.max(1.0)),
                    "{sums:?}"
                );
            }
        }
        // Infinite smoothing leaves the least-squares affine fit; nothing overflows.
        let t = ThinPlate::fit(&from, &to, 1e300).unwrap();
        assert!(t
            .lanes
            .unpack()
            .1
            .iter()
            .all(|w| w.0.abs() < 1e-200 && w.1.abs() < 1e-200));
        let q = t.apply(Point::new(500.0, 500.0));
        assert!(q.x.is_finite() && (q.x - 500.0).abs() < 20.0, "{q:?}");
    }

    #[test]
    fn too_many_points_are_refused_before_any_allocation() {
        let from: Vec<Point> = (0..MAX_TPS_POINTS + 1)
            .map(|i| Point::new((i % 100) as f64, (i / 100) as f64))
            .collect();
        assert!(matches!(
            ThinPlate::fit(&from, &from, 0.0),
            Err(FitError::TooMany { got, limit }) if got == MAX_TPS_POINTS + 1 && limit == MAX_TPS_POINTS
        ));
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
