//! Scattered-point warps, thin-plate spline or moving least squares, rendered through a dense
//! inverse field: the map is fitted from destination points to source points and evaluated at
//! nodes every `grid_step` pixels (1 = every pixel, exact), with bilinear interpolation between.

use super::mls::{Mls, MlsKind};
use super::tps::{FitError, ThinPlate};
use crate::geom::Point;
use crate::raster::field::{render_fields, DenseField};
use crate::raster::{Painter, Sampling, Source};
use image::RgbaImage;
use std::fmt;
use std::str::FromStr;

/// A scattered-point interpolation method.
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
    pub fn apply(&self, p: Point) -> Point {
        match self {
            ScatteredMap::Tps(t) => t.apply(p),
            ScatteredMap::Mls(m) => m.apply(p),
        }
    }
}

/// The inverse field of a warp whose `src` points land on `dst`: fitted dst -> src, sampled every
/// `step` pixels.
pub fn inverse_field(
    method: Scattered,
    src: &[Point],
    dst: &[Point],
    width: usize,
    height: usize,
    step: usize,
) -> Result<DenseField, FitError> {
    let map = ScatteredMap::fit(method, dst, src)?;
    Ok(DenseField::evaluate(width, height, step, |p| map.apply(p)))
}

/// Warps `image` so that `src` points land on `dst` points. Equal point sets return the input
/// bit for bit.
pub fn warp_scattered(
    image: &RgbaImage,
    has_alpha: bool,
    method: Scattered,
    src: &[Point],
    dst: &[Point],
    step: usize,
    sampling: Sampling,
) -> Result<RgbaImage, FitError> {
    if src == dst {
        ScatteredMap::fit(method, dst, src)?;
        return Ok(image.clone());
    }
    let (w, h) = (image.width() as usize, image.height() as usize);
    let field = inverse_field(method, src, dst, w, h, step)?;
    let source = Source::new(image, has_alpha);
    Ok(render_fields(
        &Painter::one(&source, sampling),
        &field,
        None,
    ))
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
