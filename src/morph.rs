//! Image morphing: both images warped to in-between points and cross-dissolved.
//!
//! At time t the points are P(t) = (1 - b(t))·Pa + b(t)·Pb with the warp ease b, and the frame is
//! (1 - d(t))·A' + d(t)·B' with the dissolve ease d, where A' and B' are A and B warped onto P(t)
//! through one triangulation (of the mean points) shared by every frame.

use crate::ease::Ease;
use crate::mesh::Mesh;
use crate::raster::{render, BlendSpace, Layer, Layers, MeshRaster, Sampling, Source};
use crate::warp::piecewise::triangle_maps;
use image::RgbaImage;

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

/// Two images of one size cannot be morphed.
#[derive(Debug, thiserror::Error)]
#[error("images differ in size: {a_w}x{a_h} and {b_w}x{b_h}")]
pub struct SizeMismatch {
    /// Width of A.
    pub a_w: u32,
    /// Height of A.
    pub a_h: u32,
    /// Width of B.
    pub b_w: u32,
    /// Height of B.
    pub b_h: u32,
}

/// A morph of image A (at t = 0) into image B (at t = 1).
pub struct Morph<'a> {
    a: Source<'a>,
    b: Source<'a>,
    mesh: Mesh,
    settings: MorphSettings,
}

impl<'a> Morph<'a> {
    /// A morph of `a` into `b` over `mesh` (its `points_a` in A, `points_b` in B). `alpha` says
    /// whether either input has an alpha channel.
    pub fn new(
        a: &'a RgbaImage,
        b: &'a RgbaImage,
        alpha: bool,
        mesh: Mesh,
        settings: MorphSettings,
    ) -> Result<Morph<'a>, SizeMismatch> {
        if a.dimensions() != b.dimensions() {
            return Err(SizeMismatch {
                a_w: a.width(),
                a_h: a.height(),
                b_w: b.width(),
                b_h: b.height(),
            });
        }
        Ok(Morph {
            a: Source::new(a, alpha),
            b: Source::new(b, alpha),
            mesh,
            settings,
        })
    }

    /// The mesh.
    pub fn mesh(&self) -> &Mesh {
        &self.mesh
    }

    /// The frame at time `t` in [0, 1]. t = 0 gives A and t = 1 gives B, byte for byte.
    pub fn frame_at(&self, t: f64) -> RgbaImage {
        let s = &self.settings;
        let bt = s.warp_ease.apply(t);
        let d = s.dissolve_ease.apply(t) as f32;
        let m = &self.mesh;
        let dst = m.points_at(bt);
        let (w, h) = self.a.image().dimensions();
        let raster = MeshRaster::new(&dst, &m.triangles, w as usize, h as usize);
        let maps_a = (d < 1.0).then(|| triangle_maps(&m.triangles, &dst, &m.points_a));
        let maps_b = (d > 0.0).then(|| triangle_maps(&m.triangles, &dst, &m.points_b));
        let layers = match (&maps_a, &maps_b) {
            (Some(ma), None) => Layers::One(Layer {
                source: &self.a,
                maps: ma,
            }),
            (None, Some(mb)) => Layers::One(Layer {
                source: &self.b,
                maps: mb,
            }),
            (Some(ma), Some(mb)) => Layers::Two(
                Layer {
                    source: &self.a,
                    maps: ma,
                },
                Layer {
                    source: &self.b,
                    maps: mb,
                },
                d,
                s.blend,
            ),
            (None, None) => unreachable!("d < 1 or d > 0"),
        };
        render(&raster, &layers, s.sampling)
    }
}
