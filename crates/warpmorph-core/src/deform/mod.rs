//! The lecture's user-defined distortions, each a forward [`Map`] of points: 2D grid (lattice)
//! deformation, free-form deformation, polyline deformation, picking and pulling. A [`Chain`]
//! applies maps in order; every one is [`Timed`] (rest at t = 0, full at 1).
//!
//! Images are deformed through the default plan of a map: a fine mesh laid over the image, its
//! vertices moved by the chain, drawn by the one raster engine pulling every pixel from the rest
//! image (see [`crate::map`]).

pub mod ffd;
pub mod lattice;
pub mod polyline;
pub mod pull;

use crate::geom::Point;
use crate::map::{Map, MapError, Timed};

pub use ffd::{Ffd, FfdError, Frame};
pub use lattice::Lattice;
pub use polyline::{PolylineDeform, PolylineError};
pub use pull::{Pull, PullError};

/// A map that can take its place in a [`Chain`]: any [`Map`] that is [`Timed`] into its own
/// kind.
pub trait Deformer: Map {
    /// This deformer a fraction `t` of the way from rest.
    fn at_boxed(&self, t: f64) -> Box<dyn Deformer>;
}

impl<T: Map + Timed<Output = T> + 'static> Deformer for T {
    fn at_boxed(&self, t: f64) -> Box<dyn Deformer> {
        Box::new(self.at(t))
    }
}

/// Deformers applied one after another, in order.
///
/// ```
/// use warpmorph_core::{Chain, Map, Point, Pull, Vec2};
/// let right = Pull::new(Point::new(0.0, 0.0), Vec2::new(2.0, 0.0), 100.0, 1.0, true).unwrap();
/// let down = Pull::new(Point::new(2.0, 0.0), Vec2::new(0.0, 1.0), 100.0, 1.0, true).unwrap();
/// let chain = Chain::new().with(right).with(down);
/// assert_eq!(chain.apply(Point::new(0.0, 0.0)), Some(Point::new(2.0, 1.0)));
/// ```
#[derive(Default)]
pub struct Chain(pub Vec<Box<dyn Deformer>>);

impl std::fmt::Debug for Chain {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list()
            .entries(self.0.iter().map(|d| d.kind()))
            .finish()
    }
}

impl Chain {
    /// An empty chain (the identity).
    pub fn new() -> Chain {
        Chain(Vec::new())
    }

    /// The chain with `d` appended.
    pub fn with(mut self, d: impl Deformer + 'static) -> Chain {
        self.0.push(Box::new(d));
        self
    }

    /// Appends `d`.
    pub fn push(&mut self, d: Box<dyn Deformer>) {
        self.0.push(d);
    }

    /// The deformers, in order.
    pub fn deformers(&self) -> &[Box<dyn Deformer>] {
        &self.0
    }

    fn wrap(k: usize, d: &dyn Deformer) -> impl FnOnce(MapError) -> MapError + '_ {
        move |e| MapError::InChain {
            index: k + 1,
            kind: d.kind(),
            source: Box::new(e),
        }
    }
}

impl Map for Chain {
    fn apply(&self, p: Point) -> Option<Point> {
        let mut q = p;
        for d in &self.0 {
            // An undisplaced deformer is exactly the identity (its sums would only come close).
            if !d.is_identity() {
                q = d.apply(q)?;
            }
        }
        Some(q)
    }
    fn kind(&self) -> &'static str {
        "chain"
    }
    fn apply_all(&self, pts: &mut [Point]) -> Result<(), MapError> {
        for (k, d) in self.0.iter().enumerate() {
            if !d.is_identity() {
                d.apply_all(pts).map_err(Chain::wrap(k, &**d))?;
            }
        }
        Ok(())
    }
    fn apply_vertices(&self, pts: &mut [Point], neighbours: &[Vec<u32>]) -> Result<(), MapError> {
        for (k, d) in self.0.iter().enumerate() {
            if !d.is_identity() {
                d.apply_vertices(pts, neighbours)
                    .map_err(Chain::wrap(k, &**d))?;
            }
        }
        Ok(())
    }
    fn follows_graph(&self) -> bool {
        self.0.iter().any(|d| d.follows_graph())
    }
    fn is_identity(&self) -> bool {
        self.0.iter().all(|d| d.is_identity())
    }
    fn plan(&self, request: &crate::map::PlanRequest) -> Result<crate::map::Plan, MapError> {
        // One map alone draws through its own plan (a warp's exact mesh, say).
        let moving: Vec<(usize, &Box<dyn Deformer>)> = self
            .0
            .iter()
            .enumerate()
            .filter(|(_, d)| !d.is_identity())
            .collect();
        match moving[..] {
            [] => crate::map::forward_plan(&crate::map::Identity, request),
            [(k, one)] => one.plan(request).map_err(Chain::wrap(k, &**one)),
            _ => crate::map::forward_plan(self, request),
        }
    }
}

impl Timed for Chain {
    type Output = Chain;
    /// The chain a fraction `t` of the way from rest.
    fn at(&self, t: f64) -> Chain {
        Chain(self.0.iter().map(|d| d.at_boxed(t)).collect())
    }
}

/// How many triangles of a plan turn over (or collapse) between source and destination: where
/// the map folds the image over itself.
pub fn folded_triangles(plan: &crate::map::Plan) -> usize {
    let area = |t: &[u32; 3], p: &[Point]| crate::geom::signed_area2(t.map(|i| p[i as usize]));
    plan.triangles
        .iter()
        .filter(|t| {
            let (r, m) = (area(t, &plan.src), area(t, &plan.dst));
            m == 0.0 || r.signum() != m.signum()
        })
        .count()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Vec2;
    use crate::map::ImageMesh;

    #[test]
    fn pull_rings_on_the_image_mesh_are_squares() {
        let mesh = ImageMesh::new(41, 41, 4);
        let pull = Pull::new(Point::new(20.0, 20.0), Vec2::new(0.0, 8.0), 3.0, 1.0, false).unwrap();
        let d = pull
            .displacements(&mesh.points, &mesh.neighbours())
            .unwrap();
        for (p, di) in mesh.points.iter().zip(&d) {
            let ring = ((p.x - 20.0).abs().max((p.y - 20.0).abs()) / 4.0) as usize;
            assert!(
                (di.y - 8.0 * pull::falloff(ring, 3, 1.0)).abs() < 1e-12,
                "{p:?}"
            );
            // A lone point at a node moves as that node of the mesh does.
            assert!(pull.apply(*p).unwrap().distance(*p + *di) < 1e-12, "{p:?}");
        }
    }

    #[test]
    fn a_chain_names_the_deformer_that_fails() {
        let rest = crate::geom::Grid::regular(11, 11, 2, 2).unwrap();
        let mut moved = rest.clone();
        moved.points[0] += Vec2::new(1.0, 1.0);
        let chain = Chain::new()
            .with(Pull::new(Point::new(0.0, 0.0), Vec2::new(1.0, 0.0), 2.0, 1.0, true).unwrap())
            .with(Lattice::new(rest, moved).unwrap());
        let mut pts = vec![Point::new(5.0, 5.0), Point::new(50.0, 5.0)];
        let e = chain.apply_all(&mut pts).unwrap_err().to_string();
        assert_eq!(
            e,
            "deformer 2 (lattice): point (50, 5) lies outside every cell of the rest lattice"
        );
        assert!(chain.at(0.0).is_identity());
    }
}
