//! The lecture's user-defined distortions, each a forward map of points: 2D grid (lattice)
//! deformation, free-form deformation, polyline deformation, picking and pulling. A chain applies
//! them in order. Every deformer is evaluable at a time t in [0, 1] (rest at 0, full at 1).
//!
//! Images are deformed through a fine triangle mesh laid over them: its vertices are moved by the
//! chain and the mesh is drawn by the one piecewise-affine raster engine (pulling every pixel from
//! the rest image), so an identity chain returns the image bit for bit.

pub mod ffd;
pub mod lattice;
pub mod polyline;
pub mod pull;

use crate::geom::Point;
use crate::mesh::Mesh;
use crate::raster::Sampling;
use crate::warp::PiecewiseAffine;
use image::RgbaImage;

pub use ffd::{Ffd, Frame};
pub use lattice::Lattice;
pub use polyline::PolylineDeform;
pub use pull::Pull;

/// One deformer.
#[derive(Clone, Debug)]
pub enum Deformer {
    /// 2D grid deformation.
    Lattice(Lattice),
    /// Free-form deformation.
    Ffd(Ffd),
    /// Polyline deformation.
    Polyline(PolylineDeform),
    /// Picking and pulling (acts on vertices and their graph).
    Pull(Pull),
}

/// Why a chain cannot deform a set of vertices.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DeformError {
    /// A point is outside the lattice.
    #[error("deformer {index} (lattice): {source}")]
    Lattice {
        /// 1-based position in the chain.
        index: usize,
        /// The point.
        source: lattice::OutsideLattice,
    },
    /// A pull failed.
    #[error("deformer {index} (pull): {source}")]
    Pull {
        /// 1-based position in the chain.
        index: usize,
        /// Why.
        source: pull::PullError,
    },
}

impl Deformer {
    /// The image of `p` under a pointwise deformer (a pull, a vertex map, returns `p`);
    /// `index` is the deformer's 1-based place in its chain, for messages.
    fn map_point(&self, p: Point, index: usize) -> Result<Point, DeformError> {
        Ok(match self {
            Deformer::Lattice(l) => l
                .apply(p)
                .map_err(|source| DeformError::Lattice { index, source })?,
            Deformer::Ffd(f) => f.apply(p),
            Deformer::Polyline(pl) => pl.apply(p),
            Deformer::Pull(_) => p,
        })
    }

    /// Whether this deformer moves nothing (control points at rest, or a zero pull).
    pub fn is_identity(&self) -> bool {
        match self {
            Deformer::Lattice(l) => l.is_identity(),
            Deformer::Ffd(f) => f.is_identity(),
            Deformer::Polyline(p) => p.is_identity(),
            Deformer::Pull(p) => p.by.x == 0.0 && p.by.y == 0.0,
        }
    }

    /// This deformer a fraction `t` of the way from rest.
    pub fn at(&self, t: f64) -> Deformer {
        match self {
            Deformer::Lattice(l) => Deformer::Lattice(l.at(t)),
            Deformer::Ffd(f) => Deformer::Ffd(f.at(t)),
            Deformer::Polyline(p) => Deformer::Polyline(p.at(t)),
            Deformer::Pull(p) => Deformer::Pull(p.at_time(t)),
        }
    }
}

/// Deformers applied one after another.
#[derive(Clone, Debug, Default)]
pub struct Chain(pub Vec<Deformer>);

impl Chain {
    /// The chain a fraction `t` of the way from rest.
    pub fn at(&self, t: f64) -> Chain {
        Chain(self.0.iter().map(|d| d.at(t)).collect())
    }

    /// Moves `vertices` (with their graph `neighbours`, which pulls walk).
    pub fn apply(
        &self,
        vertices: &[Point],
        neighbours: &[Vec<u32>],
    ) -> Result<Vec<Point>, DeformError> {
        let mut v = vertices.to_vec();
        for (k, d) in self.0.iter().enumerate() {
            let index = k + 1;
            // An undisplaced deformer is exactly the identity (its sums would only come close).
            if d.is_identity() {
                continue;
            }
            if let Deformer::Pull(pull) = d {
                let d = pull
                    .displacements(&v, neighbours)
                    .map_err(|source| DeformError::Pull { index, source })?;
                v.iter_mut().zip(d).for_each(|(p, dp)| *p += dp);
            } else {
                for p in &mut v {
                    *p = d.map_point(*p, index)?;
                }
            }
        }
        Ok(v)
    }

    /// The image of one point under a pointwise chain (pulls, which need a vertex graph, are
    /// skipped: call [`Chain::apply`] for chains that hold one).
    pub fn map_point(&self, p: Point) -> Result<Point, DeformError> {
        let mut q = p;
        for (k, d) in self.0.iter().enumerate() {
            if !d.is_identity() {
                q = d.map_point(q, k + 1)?;
            }
        }
        Ok(q)
    }

    /// Whether the chain is a pointwise map (no pull), so its error between vertices can be
    /// measured.
    fn pointwise(&self) -> bool {
        !self.0.iter().any(|d| matches!(d, Deformer::Pull(_)))
    }
}

/// A regular mesh over a `width` x `height` image: nodes every `step` pixels (last row and column
/// included), two triangles per cell, and each node's 8 neighbours (so pull rings are squares).
pub struct ImageMesh {
    /// Node positions.
    pub points: Vec<Point>,
    /// Triangles.
    pub triangles: Vec<[u32; 3]>,
    /// 8-neighbourhoods.
    pub neighbours: Vec<Vec<u32>>,
    cols: usize,
}

fn axis(n: usize, step: usize) -> Vec<f64> {
    let mut v: Vec<f64> = (0..n).step_by(step.max(1)).map(|x| x as f64).collect();
    if *v.last().unwrap() != (n - 1) as f64 {
        v.push((n - 1) as f64);
    }
    v
}

impl ImageMesh {
    /// The mesh of nodes every `step` pixels.
    pub fn new(width: usize, height: usize, step: usize) -> ImageMesh {
        let (xs, ys) = (axis(width, step), axis(height, step));
        let (nc, nr) = (xs.len(), ys.len());
        let points = ys
            .iter()
            .flat_map(|&y| xs.iter().map(move |&x| Point::new(x, y)))
            .collect();
        let mut triangles = Vec::new();
        for j in 0..nr.saturating_sub(1) {
            for i in 0..nc.saturating_sub(1) {
                let k = (j * nc + i) as u32;
                let (r, d, rd) = (k + 1, k + nc as u32, k + nc as u32 + 1);
                triangles.push([k, r, rd]);
                triangles.push([k, rd, d]);
            }
        }
        let mut neighbours = vec![Vec::new(); nc * nr];
        for j in 0..nr as isize {
            for i in 0..nc as isize {
                let list = &mut neighbours[j as usize * nc + i as usize];
                for (di, dj) in [
                    (-1, -1),
                    (0, -1),
                    (1, -1),
                    (-1, 0),
                    (1, 0),
                    (-1, 1),
                    (0, 1),
                    (1, 1),
                ] {
                    let (a, b) = (i + di, j + dj);
                    if a >= 0 && b >= 0 && a < nc as isize && b < nr as isize {
                        list.push((b as usize * nc + a as usize) as u32);
                    }
                }
            }
        }
        ImageMesh {
            points,
            triangles,
            neighbours,
            cols: nc,
        }
    }

    /// Largest distance between the chain at each cell centre and the mean of the chain at the
    /// cell's corners: how far the drawn mesh strays from the exact map.
    pub(crate) fn error(&self, chain: &Chain, moved: &[Point]) -> f64 {
        let nc = self.cols;
        let nr = self.points.len() / nc;
        let mut worst: f64 = 0.0;
        for j in 0..nr.saturating_sub(1) {
            for i in 0..nc.saturating_sub(1) {
                let ks = [
                    j * nc + i,
                    j * nc + i + 1,
                    (j + 1) * nc + i,
                    (j + 1) * nc + i + 1,
                ];
                let c = self.points[ks[0]].midpoint(self.points[ks[3]]);
                let Ok(exact) = chain.map_point(c) else {
                    continue;
                };
                let m = ks.map(|k| moved[k]);
                let mean = Point::new(
                    0.25 * (m[0].x + m[1].x + m[2].x + m[3].x),
                    0.25 * (m[0].y + m[1].y + m[2].y + m[3].y),
                );
                worst = worst.max(mean.distance(exact));
            }
        }
        worst
    }
}

/// The mesh an image is deformed through: `step` pixels apart if given. Otherwise the error
/// against the exact map is measured at 16 and 8 px; if it shrinks like h² (a smooth map), the
/// step is predicted from it so the error stays within `tolerance` pixels (16 px at most, 1 at
/// least); if it does not (the map jumps, say at an FFD frame edge with moved border control
/// points, or a polyline's joint), or the chain holds a pull (a vertex map), 4 px.
pub fn image_mesh(
    chain: &Chain,
    width: usize,
    height: usize,
    step: Option<usize>,
    tolerance: f64,
) -> Result<(ImageMesh, Vec<Point>), DeformError> {
    let build = |s: usize| -> Result<(ImageMesh, Vec<Point>), DeformError> {
        let mesh = ImageMesh::new(width, height, s);
        let moved = chain.apply(&mesh.points, &mesh.neighbours)?;
        Ok((mesh, moved))
    };
    if let Some(s) = step {
        return build(s.max(1));
    }
    if !chain.pointwise() {
        return build(4);
    }
    let (m16, v16) = build(16)?;
    let e16 = m16.error(chain, &v16);
    if e16 <= tolerance {
        return Ok((m16, v16));
    }
    let (m8, v8) = build(8)?;
    let e8 = m8.error(chain, &v8);
    if e8 <= tolerance {
        return Ok((m8, v8));
    }
    if e8 > e16 / 2.5 {
        return build(4);
    }
    let predicted = 8.0 * (tolerance / e8).sqrt();
    let s = [4usize, 2, 1]
        .into_iter()
        .find(|&s| s as f64 <= predicted)
        .unwrap_or(1);
    build(s)
}

/// How far the mesh `mesh` with vertices `moved` strays from `chain` between its vertices: the
/// largest distance at a cell centre between the exact map and the mean of the cell's corners.
pub fn mesh_error(mesh: &ImageMesh, chain: &Chain, moved: &[Point]) -> f64 {
    mesh.error(chain, moved)
}

/// How many mesh triangles turn over (or collapse) between rest and deformed positions: where
/// the deformation folds the image over itself.
pub fn folded_triangles(mesh: &ImageMesh, moved: &[Point]) -> usize {
    let area = |t: &[u32; 3], p: &[Point]| {
        let [a, b, c] = t.map(|i| p[i as usize]);
        (b - a).cross(c - a)
    };
    mesh.triangles
        .iter()
        .filter(|t| {
            let (r, m) = (area(t, &mesh.points), area(t, moved));
            m == 0.0 || r.signum() != m.signum()
        })
        .count()
}

/// Deforms `image` by `chain`: every pixel of the result is pulled from where the chain came
/// from. Pixels the deformed mesh does not cover are transparent.
pub fn deform_image(
    image: &RgbaImage,
    alpha: bool,
    mesh: &ImageMesh,
    moved: &[Point],
    sampling: Sampling,
) -> RgbaImage {
    let warp = PiecewiseAffine::new(Mesh {
        points_a: mesh.points.clone(),
        points_b: moved.to_vec(),
        triangles: mesh.triangles.clone(),
    });
    warp.apply(image, alpha, sampling)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Vec2;

    #[test]
    fn identity_chains_return_the_image_bit_for_bit() {
        let img = RgbaImage::from_fn(50, 40, |x, y| {
            image::Rgba([x as u8 * 5, y as u8 * 6, 3, (x * y % 256) as u8])
        });
        let f = Frame::new(
            Point::new(5.0, 5.0),
            Vec2::new(40.0, 0.0),
            Vec2::new(0.0, 30.0),
        )
        .unwrap();
        let chain = Chain(vec![
            Deformer::Ffd(Ffd::new(f, 3, 3, Ffd::rest_lattice(&f, 3, 3))),
            Deformer::Pull(
                Pull::new(Point::new(20.0, 20.0), Vec2::new(0.0, 0.0), 5.0, 1.0, false).unwrap(),
            ),
        ]);
        let (mesh, moved) = image_mesh(&chain, 50, 40, None, 0.25).unwrap();
        assert!(deform_image(&img, true, &mesh, &moved, Sampling::default()) == img);
        // Full deformations at t = 0 are the rest state too.
        let mut bent = Ffd::rest_lattice(&f, 3, 3);
        bent[5] += Vec2::new(6.0, 2.0);
        let chain = Chain(vec![Deformer::Ffd(Ffd::new(f, 3, 3, bent))]).at(0.0);
        let (mesh, moved) = image_mesh(&chain, 50, 40, None, 0.25).unwrap();
        assert!(deform_image(&img, true, &mesh, &moved, Sampling::default()) == img);
    }

    #[test]
    fn pull_rings_on_the_image_mesh_are_squares() {
        let mesh = ImageMesh::new(41, 41, 4);
        let pull = Pull::new(Point::new(20.0, 20.0), Vec2::new(0.0, 8.0), 3.0, 1.0, false).unwrap();
        let d = pull.displacements(&mesh.points, &mesh.neighbours).unwrap();
        for (p, di) in mesh.points.iter().zip(&d) {
            let ring = ((p.x - 20.0).abs().max((p.y - 20.0).abs()) / 4.0) as usize;
            assert!(
                (di.y - 8.0 * pull::falloff(ring, 3, 1.0)).abs() < 1e-12,
                "{p:?}"
            );
        }
    }
}
