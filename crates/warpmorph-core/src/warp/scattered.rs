//! Scattered-point warps, thin-plate spline or moving least squares. The forward map is fitted
//! from the source points to the destination points; an image is drawn through the map fitted
//! the other way (destination to source), sampled at the nodes of a mesh over the destination.

use super::mls::{Mls, MlsKind};
use super::tps::{FitError, ThinPlate};
use crate::geom::Point;
use crate::map::{DenseMap, ImageMesh, Map, MapError, Plan, PlanRequest, Timed};
use rayon::prelude::*;
use std::fmt;
use std::str::FromStr;

/// A scattered-point interpolation method.
///
/// ```
/// use warpmorph_core::Scattered;
/// let m: Scattered = "mls-rigid".parse().unwrap();
/// assert_eq!(m.to_string(), "mls-rigid");
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Scattered {
    /// Thin-plate spline with smoothing λ (0 interpolates).
    Tps {
        /// λ.
        smooth: f64,
    },
    /// Moving least squares with weight exponent α.
    Mls {
        /// Affine, similarity or rigid.
        kind: MlsKind,
        /// α.
        alpha: f64,
    },
}

impl Scattered {
    /// The node spacing of its dense drawing ([`super::cubic`]): the thin-plate spline is
    /// smooth enough for twice the spacing of MLS.
    pub fn dense_step(&self) -> usize {
        match self {
            Scattered::Tps { .. } => super::cubic::SMOOTH_STEP,
            Scattered::Mls { .. } => super::cubic::STEP,
        }
    }

    /// A regular node spacing for a drawn field, in pixels: 4 for TPS (smooth), 2 for MLS
    /// (which bends sharply near its control points). Fields are sampled adaptively unless a
    /// step is asked for.
    pub fn default_step(&self) -> usize {
        match self {
            Scattered::Tps { .. } => 4,
            Scattered::Mls { .. } => 2,
        }
    }
}

/// A fitted scattered-point map.
#[derive(Clone, Debug)]
pub enum ScatteredMap {
    /// Thin-plate spline.
    Tps(ThinPlate),
    /// Moving least squares.
    Mls(Mls),
}

impl ScatteredMap {
    /// Fits `from[i] -> to[i]`.
    pub fn fit(method: Scattered, from: &[Point], to: &[Point]) -> Result<ScatteredMap, FitError> {
        Ok(match method {
            Scattered::Tps { smooth } => ScatteredMap::Tps(ThinPlate::fit(from, to, smooth)?),
            Scattered::Mls { kind, alpha } => ScatteredMap::Mls(Mls::new(from, to, kind, alpha)?),
        })
    }

    /// The mapped position of `p`.
    pub fn eval(&self, p: Point) -> Point {
        match self {
            ScatteredMap::Tps(t) => t.apply(p),
            ScatteredMap::Mls(m) => m.apply(p),
        }
    }
}

/// A scattered-point warp: `from[i]` goes to `to[i]`, the rest follows the method's field.
///
/// ```
/// use warpmorph_core::{Map, Point, Scattered, ScatteredWarp};
/// let from = vec![Point::new(0.0, 0.0), Point::new(10.0, 0.0), Point::new(0.0, 10.0), Point::new(10.0, 10.0)];
/// let to: Vec<Point> = from.iter().map(|p| Point::new(p.x + 2.0, p.y)).collect();
/// let tps = ScatteredWarp::new(from, to, Scattered::Tps { smooth: 0.0 }).unwrap();
/// let p = tps.apply(Point::new(5.0, 5.0)).unwrap();
/// assert!((p.x - 7.0).abs() < 1e-9 && (p.y - 5.0).abs() < 1e-9);
/// ```
#[derive(Clone, Debug)]
pub struct ScatteredWarp {
    from: Vec<Point>,
    to: Vec<Point>,
    method: Scattered,
    /// Fitted on first use: drawing an image needs only the inverse.
    forward: std::sync::OnceLock<Option<ScatteredMap>>,
    inverse: ScatteredMap,
}

/// Whether a point set spans an area: not all on one line (nor all at one place).
fn spans_area(p: &[Point]) -> bool {
    let Some(&a) = p.first() else { return false };
    let far = p
        .iter()
        .max_by(|x, y| x.distance(a).total_cmp(&y.distance(a)));
    let Some(&b) = far else { return false };
    let (ab, len) = (b - a, b.distance(a));
    len > 0.0
        && p.iter()
            .any(|&q| (q - a).cross(ab).abs() > 1e-9 * len * len.max(1.0))
}

/// A scattered warp that cannot be fitted: the method and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{method}: {source}")]
pub struct ScatteredError {
    /// The method.
    pub method: Scattered,
    /// Why.
    pub source: FitError,
}

impl ScatteredWarp {
    /// Fits the warp both ways (the forward map for points, its inverse for drawing).
    pub fn new(
        from: Vec<Point>,
        to: Vec<Point>,
        method: Scattered,
    ) -> Result<ScatteredWarp, ScatteredError> {
        let err = |source| ScatteredError { method, source };
        let inverse = ScatteredMap::fit(method, &to, &from).map_err(err)?;
        // The forward fit has the same conditions on the source points: checked now, fitted
        // when first needed.
        if matches!(
            method,
            Scattered::Tps { .. }
                | Scattered::Mls {
                    kind: MlsKind::Affine,
                    ..
                }
        ) && !spans_area(&from)
        {
            return Err(err(FitError::Singular));
        }
        Ok(ScatteredWarp {
            from,
            to,
            method,
            forward: std::sync::OnceLock::new(),
            inverse,
        })
    }

    /// The method.
    pub fn method(&self) -> Scattered {
        self.method
    }

    /// The map fitted from destination to source, which draws images.
    pub fn inverse(&self) -> &ScatteredMap {
        &self.inverse
    }
}

/// The plan of a field fitted from destination to source: a regular mesh of nodes `step`
/// pixels apart over the target, each reading where `inverse` sends it.
pub fn field_plan(inverse: &dyn super::adaptive::Field, target: (u32, u32), step: usize) -> Plan {
    let mesh = ImageMesh::new(target.0 as usize, target.1 as usize, step.max(1));
    let src = mesh.points.par_iter().map(|&p| inverse.eval(p)).collect();
    Plan {
        dst: mesh.points,
        src,
        triangles: mesh.triangles,
        lattice: Some((mesh.cols, mesh.rows)),
    }
}

impl Map for ScatteredWarp {
    fn apply(&self, p: Point) -> Option<Point> {
        if self.is_identity() {
            return Some(p);
        }
        let forward = self
            .forward
            .get_or_init(|| ScatteredMap::fit(self.method, &self.from, &self.to).ok());
        let q = forward.as_ref()?.eval(p);
        q.is_finite().then_some(q)
    }
    fn kind(&self) -> &'static str {
        match self.method {
            Scattered::Tps { .. } => "tps",
            Scattered::Mls { .. } => "mls",
        }
    }
    fn is_identity(&self) -> bool {
        self.from == self.to
    }
    /// The inverse fit sampled on an adaptive mesh over the target, within
    /// [`super::adaptive::FIELD_TOLERANCE`] of the exact field; with `request.step`, on nodes
    /// that many pixels apart instead.
    /// Within [`super::adaptive::FIELD_TOLERANCE`] of the exact field at every pixel (see
    /// [`super::cubic`]), unless a `--grid-step` asks for the regular mesh.
    fn dense(&self, request: &PlanRequest) -> Option<Box<dyn DenseMap + '_>> {
        if self.is_identity() || request.step.is_some() {
            return None;
        }
        Some(Box::new(super::cubic::CubicField::new(
            &self.inverse,
            request.target,
            self.method.dense_step(),
        )))
    }
    fn plan(&self, request: &PlanRequest) -> Result<Plan, MapError> {
        if self.is_identity() {
            return crate::map::forward_plan(&crate::map::Identity, request);
        }
        Ok(match request.step {
            Some(step) => field_plan(&self.inverse, request.target, step),
            None => super::adaptive::adaptive_plans(
                &[&self.inverse],
                &self.to,
                request.target,
                super::adaptive::FIELD_TOLERANCE,
            )
            .pop()
            .expect("one plan"),
        })
    }
}

impl Timed for ScatteredWarp {
    type Output = ScatteredWarp;
    /// The warp to the points a fraction `t` of the way; where those points degenerate (all on
    /// a line), the identity.
    fn at(&self, t: f64) -> ScatteredWarp {
        let to: Vec<Point> = self
            .from
            .iter()
            .zip(&self.to)
            .map(|(a, b)| a.lerp(*b, t))
            .collect();
        ScatteredWarp::new(self.from.clone(), to, self.method).unwrap_or_else(|_| ScatteredWarp {
            to: self.from.clone(),
            ..self.clone()
        })
    }
}

/// The morph of two point sets by a scattered-point interpolation: at time t the points are
/// P(t) = (1 - t)·a + t·b, and each side is drawn through the map fitted from P(t) back onto its
/// own points: a dense field within [`super::adaptive::FIELD_TOLERANCE`] of the exact one, or
/// sampled on nodes `step` pixels apart when a step is given.
#[derive(Clone, Debug)]
pub struct ScatteredMorph {
    a: Vec<Point>,
    b: Vec<Point>,
    method: Scattered,
    step: Option<usize>,
}

impl ScatteredMorph {
    /// The morph of `a` (in A) into `b` (the same points in B) by `method`; both directions
    /// are fitted here, so points that cannot be fitted are refused now.
    ///
    /// ```
    /// use warpmorph_core::geom::Point;
    /// use warpmorph_core::warp::{Scattered, ScatteredMorph};
    /// let a = vec![Point::new(0.0, 0.0), Point::new(9.0, 0.0), Point::new(0.0, 9.0), Point::new(9.0, 9.0)];
    /// let b = vec![Point::new(1.0, 0.0), Point::new(9.0, 1.0), Point::new(0.0, 8.0), Point::new(8.0, 8.0)];
    /// assert!(ScatteredMorph::new(a.clone(), b, Scattered::Tps { smooth: 0.0 }, None).is_ok());
    /// assert!(ScatteredMorph::new(a, Vec::new(), Scattered::Tps { smooth: 0.0 }, None).is_err());
    /// ```
    pub fn new(
        a: Vec<Point>,
        b: Vec<Point>,
        method: Scattered,
        step: Option<usize>,
    ) -> Result<ScatteredMorph, ScatteredError> {
        ScatteredWarp::new(a.clone(), b.clone(), method)?;
        Ok(ScatteredMorph { a, b, method, step })
    }
}

impl crate::morph::MorphGeometry for ScatteredMorph {
    fn kind(&self) -> &'static str {
        match self.method {
            Scattered::Tps { .. } => "tps",
            Scattered::Mls { .. } => "mls",
        }
    }

    fn plan(
        &self,
        t: f64,
        size: (u32, u32),
        need: crate::morph::Need,
    ) -> Result<crate::raster::PairPlan<'_>, MapError> {
        use crate::raster::{Drawing, PairPlan};
        use std::borrow::Cow;
        let (a, b, method) = (&self.a, &self.b, self.method);
        let dst: Vec<Point> = a.iter().zip(b).map(|(p, q)| p.lerp(*q, t)).collect();
        if self.step.is_none() {
            // Each field read at every pixel, within FIELD_TOLERANCE of the exact one.
            let fa = need.a.then(|| ScatteredMap::fit(method, &dst, a).ok());
            let fb = need.b.then(|| ScatteredMap::fit(method, &dst, b).ok());
            if !matches!(fa, Some(None)) && !matches!(fb, Some(None)) {
                let dense = |m: ScatteredMap| -> Drawing<'static> {
                    Drawing::Dense(Box::new(super::cubic::CubicField::new(
                        m,
                        size,
                        method.dense_step(),
                    )))
                };
                return Ok(PairPlan::Apart {
                    a: fa.flatten().map(dense),
                    b: fb.flatten().map(dense),
                    seen: None,
                });
            }
        }
        let nodes = ImageMesh::new(
            size.0 as usize,
            size.1 as usize,
            self.step.unwrap_or(method.default_step()),
        );
        let field = |src: &[Point]| -> Vec<Point> {
            // A fit can only fail where P(t) degenerates (all points on a line): hold still
            // there.
            let map = ScatteredMap::fit(method, &dst, src).ok();
            nodes
                .points
                .par_iter()
                .map(|&p| map.as_ref().map_or(p, |m| m.eval(p)))
                .collect()
        };
        let src_a = if need.a { field(a) } else { Vec::new() };
        let src_b = if need.b { field(b) } else { Vec::new() };
        Ok(PairPlan::Shared {
            lattice: Some((nodes.cols, nodes.rows)),
            dst: Cow::Owned(nodes.points),
            triangles: Cow::Owned(nodes.triangles),
            src_a: Cow::Owned(src_a),
            src_b: Cow::Owned(src_b),
        })
    }
}

impl FromStr for Scattered {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let mls = |kind| Scattered::Mls { kind, alpha: 1.0 };
        Ok(match s {
            "tps" => Scattered::Tps { smooth: 0.0 },
            "mls-affine" => mls(MlsKind::Affine),
            "mls-similarity" => mls(MlsKind::Similarity),
            "mls-rigid" => mls(MlsKind::Rigid),
            _ => return Err(format!("unknown scattered method '{s}'")),
        })
    }
}

impl fmt::Display for Scattered {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Scattered::Tps { .. } => "tps",
            Scattered::Mls {
                kind: MlsKind::Affine,
                ..
            } => "mls-affine",
            Scattered::Mls {
                kind: MlsKind::Similarity,
                ..
            } => "mls-similarity",
            Scattered::Mls {
                kind: MlsKind::Rigid,
                ..
            } => "mls-rigid",
        })
    }
}
