//! Moving-least-squares warps (Schaefer, McPhail and Warren, "Image deformation using moving least
//! squares", SIGGRAPH 2006): at every position v the best affine, similarity or rigid map of the
//! control points, weighted by w_i = 1 / |p_i - v|^(2α), is applied to v.
//!
//! In 2D a similarity is a complex multiplication, so the similarity and rigid fits are closed
//! forms: c = Σ w_i conj(p̂_i) q̂_i / Σ w_i |p̂_i|², f(v) = q* + (v - p*)·c (similarity) or
//! q* + (v - p*)·c/|c| (rigid). At a control point the map is exactly its target (no division by
//! zero, no NaN).

use super::lanes::{Chunks, MlsMoments, ON_POINT};
use super::tps::FitError;
use crate::geom::Point;

/// Which family of local maps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MlsKind {
    /// Local affine maps (may shear).
    Affine,
    /// Local similarities (rotation + uniform scale).
    Similarity,
    /// Local rotations (as rigid as possible).
    Rigid,
}

/// A moving-least-squares map from `p` to `q`.
#[derive(Clone, Debug)]
pub struct Mls {
    p: Vec<Point>,
    q: Vec<Point>,
    kind: MlsKind,
    alpha: f64,
    /// `p` with `q` in lanes, for α = 1.
    lanes: Chunks,
}

impl Mls {
    /// The map sending `from[i]` to `to[i]`, with weight exponent `alpha` (> 0; 1 is usual).
    pub fn new(from: &[Point], to: &[Point], kind: MlsKind, alpha: f64) -> Result<Mls, FitError> {
        if from.len() != to.len() {
            return Err(FitError::CountMismatch(from.len(), to.len()));
        }
        let need = if kind == MlsKind::Affine { 3 } else { 2 };
        if from.len() < need {
            return Err(FitError::TooFew {
                got: from.len(),
                need,
            });
        }
        if kind == MlsKind::Affine {
            // The points must span an area, or every local system is singular.
            let a = from[0];
            let spans = from
                .iter()
                .any(|p| from.iter().any(|q| (*p - a).cross(*q - a).abs() > 1e-9));
            if !spans {
                return Err(FitError::Singular);
            }
        }
        let xy = |v: &[Point]| v.iter().map(|p| (p.x, p.y)).collect::<Vec<_>>();
        Ok(Mls {
            lanes: Chunks::new(&xy(from), &xy(to)),
            p: from.to_vec(),
            q: to.to_vec(),
            kind,
            alpha,
        })
    }

    /// The mapped position of `v`.
    pub fn apply(&self, v: Point) -> Point {
        let m = if self.alpha == 1.0 {
            self.lanes.mls_moments(v.x, v.y)
        } else {
            self.moments(v)
        };
        match m {
            Some(m) => self.solve(m),
            None => self.on_point(v),
        }
    }

    /// The target of the first control point on `v`, where the weights are infinite.
    fn on_point(&self, v: Point) -> Point {
        let i = self
            .p
            .iter()
            .position(|p| (p.x - v.x).powi(2) + (p.y - v.y).powi(2) < ON_POINT)
            .unwrap_or(0);
        self.q[i]
    }

    /// The moments for any α, one point at a time (α = 1 runs four at a time in
    /// [`Chunks::mls_moments`]); `None` on a control point.
    fn moments(&self, v: Point) -> Option<MlsMoments> {
        // One pass over the points gathers raw weighted moments; the centred moments follow from
        // Σ w·p̂·q̂ = Σ w·p·q - (Σ w)·p*·q* (ample precision in f64 at image scales).
        let mut m = MlsMoments::default();
        for (p, q) in self.p.iter().zip(&self.q) {
            // Moments are taken relative to v, which keeps them small near v.
            let (ax, ay) = (v.x - p.x, v.y - p.y);
            let d2 = ax * ax + ay * ay;
            if d2 < ON_POINT {
                return None;
            }
            let w = d2.powf(-self.alpha);
            m.sw += w;
            m.px += w * ax;
            m.py += w * ay;
            m.qx += w * q.x;
            m.qy += w * q.y;
            m.pxx += w * ax * ax;
            m.pxy += w * ax * ay;
            m.pyy += w * ay * ay;
            m.pxqx += w * ax * q.x;
            m.pxqy += w * ax * q.y;
            m.pyqx += w * ay * q.x;
            m.pyqy += w * ay * q.y;
        }
        Some(m)
    }

    /// The local map's value at v from the moments there.
    fn solve(&self, m: MlsMoments) -> Point {
        let MlsMoments {
            sw,
            px,
            py,
            qx,
            qy,
            pxx,
            pxy,
            pyy,
            pxqx,
            pxqy,
            pyqx,
            pyqy,
        } = m;
        let (px, py, qx, qy) = (px / sw, py / sw, qx / sw, qy / sw);
        // Centred: a11 = Σ w p̂x², b11 = Σ w p̂x q̂x, ...
        let a11 = pxx - sw * px * px;
        let a12 = pxy - sw * px * py;
        let a22 = pyy - sw * py * py;
        let b11 = pxqx - sw * px * qx;
        let b12 = pxqy - sw * px * qy;
        let b21 = pyqx - sw * py * qx;
        let b22 = pyqy - sw * py * qy;
        // v relative to p* (p was taken relative to v, so v itself sits at the origin).
        let (vx, vy) = (-px, -py);
        let (cr, ci, mu) = (b11 + b22, b12 - b21, a11 + a22);
        let similarity =
            |cr: f64, ci: f64| Point::new(qx + vx * cr - vy * ci, qy + vx * ci + vy * cr);
        match self.kind {
            MlsKind::Affine => {
                let det = a11 * a22 - a12 * a12;
                if det.abs() <= 1e-12 * (a11 * a22).abs().max(1e-300) {
                    // Locally collinear weights: fall back to the similarity fit.
                    return if mu > 0.0 {
                        similarity(cr / mu, ci / mu)
                    } else {
                        Point::new(qx, qy)
                    };
                }
                // f(v) = v̂ A⁻¹ B + q* with row vector v̂.
                let (i11, i12, i22) = (a22 / det, -a12 / det, a11 / det);
                let (ux, uy) = (vx * i11 + vy * i12, vx * i12 + vy * i22);
                Point::new(qx + ux * b11 + uy * b21, qy + ux * b12 + uy * b22)
            }
            MlsKind::Similarity => {
                if mu <= 0.0 {
                    return Point::new(qx, qy);
                }
                similarity(cr / mu, ci / mu)
            }
            MlsKind::Rigid => {
                // Moments stay far from overflow at image scales, so no hypot.
                let m = (cr * cr + ci * ci).sqrt();
                if m <= 0.0 {
                    return Point::new(qx + vx, qy + vy);
                }
                similarity(cr / m, ci / m)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ring() -> Vec<Point> {
        (0..12)
            .map(|i| {
                let a = i as f64 * std::f64::consts::FRAC_PI_6 + 0.1;
                Point::new(
                    200.0 + 80.0 * a.cos() + (i % 3) as f64 * 7.0,
                    150.0 + 60.0 * a.sin(),
                )
            })
            .collect()
    }

    #[test]
    fn rigid_mls_of_a_rotated_set_is_that_rotation() {
        let p = ring();
        let (c, s) = (0.3f64.cos(), 0.3f64.sin());
        let rot = |v: Point| Point::new(c * v.x - s * v.y + 17.0, s * v.x + c * v.y - 4.0);
        let q: Vec<Point> = p.iter().map(|&v| rot(v)).collect();
        for kind in [MlsKind::Rigid, MlsKind::Similarity, MlsKind::Affine] {
            let m = Mls::new(&p, &q, kind, 1.0).unwrap();
            for v in [
                Point::new(10.0, 20.0),
                Point::new(210.0, 160.0),
                Point::new(333.3, 77.7),
            ] {
                assert!(m.apply(v).distance(rot(v)) < 1e-6, "{kind:?}");
            }
        }
    }

    #[test]
    fn control_points_map_exactly_and_nearby_stays_finite() {
        let p = ring();
        let q: Vec<Point> = p.iter().map(|v| Point::new(v.x + 5.0, v.y * 1.1)).collect();
        for kind in [MlsKind::Rigid, MlsKind::Similarity, MlsKind::Affine] {
            let m = Mls::new(&p, &q, kind, 1.0).unwrap();
            for (a, b) in p.iter().zip(&q) {
                assert_eq!(m.apply(*a), *b);
                let near = m.apply(Point::new(a.x + 1e-8, a.y));
                assert!(near.is_finite() && near.distance(*b) < 1e-3, "{kind:?}");
            }
        }
    }
}
