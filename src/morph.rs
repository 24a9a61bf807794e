//! Image morphing: both images warped to in-between points and cross-dissolved.
//!
//! At time t the points are P(t) = (1 - b(t))·Pa + b(t)·Pb with the warp ease b, and the frame is
//! (1 - d(t))·A' + d(t)·B' with the dissolve ease d, where A' and B' are A and B warped onto P(t)
//! through one triangulation (of the mean points) shared by every frame.

use crate::ease::Ease;
use crate::geom::Point;
use crate::map::{ImageMesh, Plan, Timed};
use crate::mesh::{border_points, Mesh, SetError};
use crate::raster::{draw_blend, draw_layer, BlendSpace, DestMesh, Layer, Sampling, Source};
use crate::warp::scattered::{Scattered, ScatteredMap};
use image::RgbaImage;
use rayon::prelude::*;

/// What moves the pixels of a morph.
#[derive(Clone, Debug)]
pub enum MorphMap {
    /// A triangle mesh (feature-point Delaunay, or a spline grid sampled finely): piecewise
    /// affine, `points_a` in A and `points_b` in B.
    Mesh(Mesh),
    /// Scattered points interpolated by TPS or MLS, the fields sampled at nodes `step` pixels
    /// apart (default [`Scattered::default_step`]).
    Scattered {
        /// Points in A.
        a: Vec<Point>,
        /// The same points in B.
        b: Vec<Point>,
        /// The interpolation.
        method: Scattered,
        /// Node spacing of the drawn fields (1 = exact at every pixel).
        step: Option<usize>,
    },
}

/// How a morph is rendered.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MorphSettings {
    /// b(t): how the points move.
    pub warp_ease: Ease,
    /// d(t): how the colours mix.
    pub dissolve_ease: Ease,
    /// Filter and edge mode.
    pub sampling: Sampling,
    /// Where colours are mixed.
    pub blend: BlendSpace,
}

impl Default for MorphSettings {
    fn default() -> Self {
        MorphSettings {
            warp_ease: Ease::Linear,
            dissolve_ease: Ease::Linear,
            sampling: Sampling::default(),
            blend: BlendSpace::Srgb,
        }
    }
}

/// Why a morph cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MorphError {
    /// The images differ in size.
    #[error("the images differ in size: {}x{} and {}x{}", .a.0, .a.1, .b.0, .b.1)]
    SizeMismatch {
        /// Width and height of A.
        a: (u32, u32),
        /// Of B.
        b: (u32, u32),
    },
    /// The points cannot be triangulated.
    #[error(transparent)]
    Mesh(#[from] SetError),
}

/// A morph of image A (at t = 0) into image B (at t = 1).
pub struct Morph {
    a: Source<'static>,
    b: Source<'static>,
    map: MorphMap,
    settings: MorphSettings,
}

impl Morph {
    /// A morph of `a` into `b` (of one size) moved by `map`.
    pub fn new(
        a: RgbaImage,
        b: RgbaImage,
        map: MorphMap,
        settings: MorphSettings,
    ) -> Result<Morph, MorphError> {
        if a.dimensions() != b.dimensions() {
            return Err(MorphError::SizeMismatch {
                a: a.dimensions(),
                b: b.dimensions(),
            });
        }
        Ok(Morph {
            a: Source::owned(a),
            b: Source::owned(b),
            map,
            settings,
        })
    }

    /// The classic morph: corresponding feature points in A and B (same count, same order),
    /// the 8 border points of the frame added to both, one Delaunay triangulation of their mean.
    pub fn from_points(
        a: RgbaImage,
        b: RgbaImage,
        points_a: &[Point],
        points_b: &[Point],
        settings: MorphSettings,
    ) -> Result<Morph, MorphError> {
        let (w, h) = a.dimensions();
        let (mut pa, mut pb) = (points_a.to_vec(), points_b.to_vec());
        for p in border_points(w, h) {
            if !pa.contains(&p) && !pb.contains(&p) {
                pa.push(p);
                pb.push(p);
            }
        }
        let mesh = Mesh::for_morph(pa, pb)?;
        Morph::new(a, b, MorphMap::Mesh(mesh), settings)
    }

    /// What moves the pixels.
    pub fn map(&self) -> &MorphMap {
        &self.map
    }

    /// Width and height of the frames.
    pub fn size(&self) -> (u32, u32) {
        self.a.image().dimensions()
    }

    /// Image B as the morph holds it (of A's size): the frame at t = 1, byte for byte.
    pub fn target(&self) -> &RgbaImage {
        self.b.image()
    }

    /// Whether either input has a pixel that is not opaque.
    pub fn has_alpha(&self) -> bool {
        !self.a.is_opaque() || !self.b.is_opaque()
    }

    /// The frame at time `t` in [0, 1] drawn into `out` (of the frames' size; pixels the mesh
    /// does not cover are left as they are). t = 0 gives A and t = 1 gives B, byte for byte.
    pub fn frame_into(&self, t: f64, out: &mut RgbaImage) {
        let s = &self.settings;
        let bt = s.warp_ease.apply(t);
        let d = s.dissolve_ease.apply(t) as f32;
        match &self.map {
            MorphMap::Mesh(m) => {
                // The ends are the inputs themselves when the mesh holds the frame's corners (as
                // with border points): drawn through a mesh that folds over, the identity would
                // leave the folded triangles' gaps.
                let (w, h) = (out.width() as f64 - 1.0, out.height() as f64 - 1.0);
                let framed = |pts: &[Point]| {
                    [(0.0, 0.0), (w, 0.0), (w, h), (0.0, h)]
                        .iter()
                        .all(|&(x, y)| pts.contains(&Point::new(x, y)))
                };
                if bt == 0.0 && d == 0.0 && framed(&m.points_a) {
                    out.copy_from_slice(self.a.image());
                    return;
                }
                if bt == 1.0 && d == 1.0 && framed(&m.points_b) {
                    out.copy_from_slice(self.b.image());
                    return;
                }
                let dst = m.points_at(bt);
                let mesh = DestMesh {
                    dst: &dst,
                    triangles: &m.triangles,
                    lattice: None,
                };
                self.layers(mesh, &m.points_a, &m.points_b, d, out);
            }
            MorphMap::Scattered { a, b, method, step } => {
                // The ends are the inputs themselves (the fitted identity would only come close).
                if bt == 0.0 && d == 0.0 {
                    out.copy_from_slice(self.a.image());
                    return;
                }
                if bt == 1.0 && d == 1.0 {
                    out.copy_from_slice(self.b.image());
                    return;
                }
                let dst: Vec<Point> = a.iter().zip(b).map(|(p, q)| p.lerp(*q, bt)).collect();
                if step.is_none() {
                    // Both fields on one adaptive mesh, within FIELD_TOLERANCE of the exact ones.
                    let fa = (d < 1.0).then(|| ScatteredMap::fit(*method, &dst, a).ok());
                    let fb = (d > 0.0).then(|| ScatteredMap::fit(*method, &dst, b).ok());
                    if !matches!(fa, Some(None)) && !matches!(fb, Some(None)) {
                        let maps: Vec<&ScatteredMap> = [fa.as_ref(), fb.as_ref()]
                            .into_iter()
                            .flatten()
                            .flatten()
                            .collect();
                        let mut plans = crate::warp::adaptive::adaptive_plans(
                            &maps,
                            &dst,
                            out.dimensions(),
                            crate::warp::adaptive::FIELD_TOLERANCE,
                        )
                        .into_iter();
                        let sa = if fa.is_some() {
                            plans.next().expect("A's plan")
                        } else {
                            Plan::default()
                        };
                        let sb = if fb.is_some() {
                            plans.next().expect("B's plan")
                        } else {
                            Plan::default()
                        };
                        let shared = if fa.is_some() { &sa } else { &sb };
                        let mesh = DestMesh {
                            dst: &shared.dst,
                            triangles: &shared.triangles,
                            lattice: None,
                        };
                        self.layers(mesh, &sa.src, &sb.src, d, out);
                        return;
                    }
                }
                let nodes = ImageMesh::new(
                    out.width() as usize,
                    out.height() as usize,
                    step.unwrap_or(method.default_step()),
                );
                let field = |src: &[Point]| -> Vec<Point> {
                    // A fit can only fail where P(t) degenerates (all points on a line): hold
                    // still there.
                    let map = ScatteredMap::fit(*method, &dst, src).ok();
                    nodes
                        .points
                        .par_iter()
                        .map(|&p| map.as_ref().map_or(p, |m| m.eval(p)))
                        .collect()
                };
                let sa = if d < 1.0 { field(a) } else { Vec::new() };
                let sb = if d > 0.0 { field(b) } else { Vec::new() };
                let mesh = DestMesh {
                    dst: &nodes.points,
                    triangles: &nodes.triangles,
                    lattice: Some((nodes.cols, nodes.rows)),
                };
                self.layers(mesh, &sa, &sb, d, out);
            }
        }
    }

    /// Draws A through `src_a` and B through `src_b` (each only where its weight is not 0).
    fn layers(
        &self,
        mesh: DestMesh,
        src_a: &[Point],
        src_b: &[Point],
        d: f32,
        out: &mut RgbaImage,
    ) {
        let s = &self.settings;
        let la = Layer {
            source: &self.a,
            src: src_a,
        };
        let lb = Layer {
            source: &self.b,
            src: src_b,
        };
        if d == 0.0 {
            draw_layer(la, mesh, s.sampling, out);
        } else if d == 1.0 {
            draw_layer(lb, mesh, s.sampling, out);
        } else {
            draw_blend(la, lb, mesh, (d, s.blend), s.sampling, out);
        }
    }
}

impl Timed for Morph {
    type Output = RgbaImage;
    /// The frame at time `t` in [0, 1]; pixels the mesh does not cover are transparent.
    fn at(&self, t: f64) -> RgbaImage {
        let (w, h) = self.size();
        let mut out = RgbaImage::new(w, h);
        self.frame_into(t, &mut out);
        out
    }
}
