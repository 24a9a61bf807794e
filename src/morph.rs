//! Image morphing: both images warped to in-between points and cross-dissolved.
//!
//! At time t the points are P(t) = (1 - b(t))·Pa + b(t)·Pb with the warp ease b, and the frame is
//! (1 - d(t))·A' + d(t)·B' with the dissolve ease d, where A' and B' are A and B warped onto P(t)
//! through one triangulation (of the mean points) shared by every frame.

use crate::ease::Ease;
use crate::geom::Point;
use crate::mesh::Mesh;
use crate::raster::field::{render_fields, DenseField};
use crate::raster::{render, BlendSpace, Layer, Layers, MeshRaster, Painter, Sampling, Source};
use crate::warp::piecewise::triangle_maps;
use crate::warp::scattered::{Scattered, ScatteredMap};
use image::RgbaImage;

/// What moves the pixels of a morph.
#[derive(Clone, Debug)]
pub enum MorphMap {
    /// A triangle mesh (feature-point Delaunay, or a spline grid sampled finely): piecewise affine.
    Mesh(Mesh),
    /// Scattered points interpolated by TPS or MLS, evaluated every `grid_step` pixels.
    Scattered {
        /// Points in A.
        a: Vec<Point>,
        /// The same points in B.
        b: Vec<Point>,
        /// The interpolation.
        method: Scattered,
        /// Node spacing of the evaluated field (1 = exact per pixel).
        grid_step: usize,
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
    map: MorphMap,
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
        Morph::with_map(a, b, alpha, MorphMap::Mesh(mesh), settings)
    }

    /// A morph of `a` into `b` moved by `map`.
    pub fn with_map(
        a: &'a RgbaImage,
        b: &'a RgbaImage,
        alpha: bool,
        map: MorphMap,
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
            map,
            settings,
        })
    }

    /// What moves the pixels.
    pub fn map(&self) -> &MorphMap {
        &self.map
    }

    /// The frame at time `t` in [0, 1]. t = 0 gives A and t = 1 gives B, byte for byte.
    pub fn frame_at(&self, t: f64) -> RgbaImage {
        let s = &self.settings;
        let bt = s.warp_ease.apply(t);
        let d = s.dissolve_ease.apply(t) as f32;
        match &self.map {
            MorphMap::Mesh(m) => self.mesh_frame(m, bt, d),
            MorphMap::Scattered {
                a,
                b,
                method,
                grid_step,
            } => self.scattered_frame(a, b, *method, *grid_step, bt, d),
        }
    }

    fn scattered_frame(
        &self,
        pa: &[Point],
        pb: &[Point],
        method: Scattered,
        step: usize,
        bt: f64,
        d: f32,
    ) -> RgbaImage {
        // The ends are the inputs themselves (the fitted identity would only come close).
        if bt == 0.0 && d == 0.0 {
            return self.a.image().clone();
        }
        if bt == 1.0 && d == 1.0 {
            return self.b.image().clone();
        }
        let dst: Vec<Point> = pa.iter().zip(pb).map(|(p, q)| p.lerp(*q, bt)).collect();
        let (w, h) = self.a.image().dimensions();
        let field = |src: &[Point]| {
            // A fit can only fail where P(t) degenerates (all points on a line): hold still there.
            let map = ScatteredMap::fit(method, &dst, src).ok();
            DenseField::evaluate(w as usize, h as usize, step, |p| {
                map.as_ref().map_or(p, |m| m.apply(p))
            })
        };
        let s = &self.settings;
        if d == 0.0 {
            return render_fields(&Painter::one(&self.a, s.sampling), &field(pa), None);
        }
        if d == 1.0 {
            return render_fields(&Painter::one(&self.b, s.sampling), &field(pb), None);
        }
        let painter = Painter::two(&self.a, &self.b, d, s.blend, s.sampling);
        render_fields(&painter, &field(pa), Some(&field(pb)))
    }

    fn mesh_frame(&self, m: &Mesh, bt: f64, d: f32) -> RgbaImage {
        let s = &self.settings;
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
