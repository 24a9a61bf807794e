//! The piecewise-affine map of a triangle mesh: inside each destination triangle, the affine map
//! that sends it onto its source triangle.

use crate::geom::{Affine, Point};
use crate::mesh::Mesh;
use crate::raster::{render, Layer, Layers, MeshRaster, Sampling, Source};
use image::RgbaImage;

/// A piecewise-affine warp from `mesh.points_a` (source) to `mesh.points_b` (destination).
#[derive(Clone, Debug)]
pub struct PiecewiseAffine {
    mesh: Mesh,
}

/// Per-triangle maps from destination triangles (`dst`) onto source triangles (`src`).
/// Degenerate destination triangles cover no pixel and get the identity.
pub fn triangle_maps(triangles: &[[u32; 3]], dst: &[Point], src: &[Point]) -> Vec<Affine> {
    triangles
        .iter()
        .map(|t| {
            let d = t.map(|i| dst[i as usize]);
            let s = t.map(|i| src[i as usize]);
            Affine::from_triangles(d, s).unwrap_or(Affine::IDENTITY)
        })
        .collect()
}

impl PiecewiseAffine {
    /// The warp of a mesh whose `points_a` are source and `points_b` destination positions.
    pub fn new(mesh: Mesh) -> Self {
        PiecewiseAffine { mesh }
    }

    /// The mesh.
    pub fn mesh(&self) -> &Mesh {
        &self.mesh
    }

    /// The warp a fraction `t` of the way: destination points `(1 - t)·a + t·b`, so t = 0 is the
    /// identity and t = 1 the whole warp.
    pub fn at(&self, t: f64) -> PiecewiseAffine {
        PiecewiseAffine {
            mesh: Mesh {
                points_b: self.mesh.points_at(t),
                ..self.mesh.clone()
            },
        }
    }

    /// Warps `image` (which the source points refer to) into an image of the same size.
    pub fn apply(&self, image: &RgbaImage, has_alpha: bool, sampling: Sampling) -> RgbaImage {
        let m = &self.mesh;
        let (w, h) = (image.width() as usize, image.height() as usize);
        let raster = MeshRaster::new(&m.points_b, &m.triangles, w, h);
        let maps = triangle_maps(&m.triangles, &m.points_b, &m.points_a);
        let source = Source::new(image, has_alpha);
        render(
            &raster,
            &Layers::One(Layer {
                source: &source,
                maps: &maps,
            }),
            sampling,
        )
    }
}
