//! The default plan of a map: a regular mesh laid over the source image, its vertices moved by
//! the forward map, fine enough that the drawn map stays within a tolerance of the exact one.

use super::{lattice_interpolation_error, Map, MapError, Plan, PlanRequest};
use crate::geom::{axis_nodes, lattice_triangles, Point};

/// Most vertices a plan may have (some 4 million: a mesh step of 1 px over a 2048² image).
pub const MAX_PLAN_VERTICES: usize = 1 << 22;

/// A regular mesh over a `width` x `height` image: nodes every `step` pixels (the last row and
/// column included), two triangles per cell; as a graph, each node's neighbours are its 8
/// surrounding nodes (so pull rings on it are squares).
#[derive(Clone, Debug)]
pub struct ImageMesh {
    /// Node positions, row by row.
    pub points: Vec<Point>,
    /// Triangles.
    pub triangles: Vec<[u32; 3]>,
    /// Nodes per row.
    pub cols: usize,
    /// Rows of nodes.
    pub rows: usize,
}

impl ImageMesh {
    /// The mesh of nodes every `step` pixels.
    pub fn new(width: usize, height: usize, step: usize) -> ImageMesh {
        let (xs, ys) = (axis_nodes(width, step), axis_nodes(height, step));
        let (cols, rows) = (xs.len(), ys.len());
        let points = ys
            .iter()
            .flat_map(|&y| xs.iter().map(move |&x| Point::new(x, y)))
            .collect();
        ImageMesh {
            points,
            triangles: lattice_triangles(cols, rows),
            cols,
            rows,
        }
    }

    /// How many nodes the mesh of `step` over `width` x `height` has.
    pub fn vertex_count(width: usize, height: usize, step: usize) -> usize {
        let n = |len: usize| {
            if len <= 1 {
                2
            } else {
                (len - 1).div_ceil(step.max(1)) + 1
            }
        };
        n(width).saturating_mul(n(height))
    }

    /// The 8-neighbour lists of the nodes.
    pub fn neighbours(&self) -> Vec<Vec<u32>> {
        let (nc, nr) = (self.cols as isize, self.rows as isize);
        let mut out = vec![Vec::new(); self.points.len()];
        for j in 0..nr {
            for i in 0..nc {
                let list = &mut out[(j * nc + i) as usize];
                for dj in -1..=1 {
                    for di in -1..=1 {
                        let (a, b) = (i + di, j + dj);
                        if (di, dj) != (0, 0) && a >= 0 && b >= 0 && a < nc && b < nr {
                            list.push((b * nc + a) as u32);
                        }
                    }
                }
            }
        }
        out
    }

    /// The nodes moved by `map` (pulls walk the 8-neighbour graph).
    pub fn moved(&self, map: &(impl Map + ?Sized)) -> Result<Vec<Point>, MapError> {
        let mut v = self.points.clone();
        if map.is_identity() {
            return Ok(v);
        }
        if map.follows_graph() {
            map.apply_vertices(&mut v, &self.neighbours())?;
        } else {
            map.apply_all(&mut v)?;
        }
        Ok(v)
    }
}

/// The mesh over the source that draws `map`, and its moved vertices.
///
/// With `request.step`, nodes that many pixels apart. Otherwise the error against the exact map
/// is measured at 16 and 8 px; if it shrinks like h² (a smooth map), the step is predicted from
/// it so that the drawn map stays within `request.tolerance` (16 px at most, 1 at least); if it
/// does not (the map jumps, say at an FFD frame edge with moved border control points, or a
/// polyline's joint), or the map follows a graph (a pull), 4 px. An automatic step is widened
/// rather than exceed [`MAX_PLAN_VERTICES`]; a given one that would exceed it is refused.
pub fn image_mesh_for(
    map: &(impl Map + ?Sized),
    request: &PlanRequest,
) -> Result<(ImageMesh, Vec<Point>), MapError> {
    let (w, h) = (request.source.0 as usize, request.source.1 as usize);
    let fits = |s: usize| ImageMesh::vertex_count(w, h, s) <= MAX_PLAN_VERTICES;
    let smallest = (1..)
        .find(|&s| fits(s))
        .expect("a coarse enough step exists");
    let build = |s: usize| -> Result<(ImageMesh, Vec<Point>), MapError> {
        let mesh = ImageMesh::new(w, h, s);
        let moved = mesh.moved(map)?;
        Ok((mesh, moved))
    };
    if let Some(s) = request.step {
        if !fits(s.max(1)) {
            return Err(MapError::TooManyVertices {
                limit: MAX_PLAN_VERTICES,
            });
        }
        return build(s.max(1));
    }
    if map.is_identity() {
        return build(16.max(smallest));
    }
    if map.follows_graph() {
        return build(4.max(smallest));
    }
    let error = |m: &ImageMesh, v: &[Point]| {
        lattice_interpolation_error((m.cols, m.rows), &m.points, v, |p| map.apply(p))
    };
    let (m16, v16) = build(16.max(smallest))?;
    let e16 = error(&m16, &v16);
    if e16 <= request.tolerance || smallest >= 16 {
        return Ok((m16, v16));
    }
    let (m8, v8) = build(8.max(smallest))?;
    let e8 = error(&m8, &v8);
    if e8 <= request.tolerance || smallest >= 8 {
        return Ok((m8, v8));
    }
    if e8 > e16 / 2.5 {
        return build(4.max(smallest));
    }
    let predicted = 8.0 * (request.tolerance / e8).sqrt();
    let s = [4usize, 2, 1]
        .into_iter()
        .find(|&s| s as f64 <= predicted)
        .unwrap_or(1);
    build(s.max(smallest))
}

/// The default [`Map::plan`]: the image mesh of [`image_mesh_for`], drawn from its rest
/// positions to its moved ones.
pub fn forward_plan(map: &(impl Map + ?Sized), request: &PlanRequest) -> Result<Plan, MapError> {
    let (mesh, moved) = image_mesh_for(map, request)?;
    Ok(Plan {
        dst: moved,
        src: mesh.points,
        triangles: mesh.triangles,
        lattice: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vertex_counts_match_the_mesh() {
        for (w, h, s) in [(50, 40, 4), (1, 7, 3), (17, 17, 16), (100, 3, 1)] {
            assert_eq!(
                ImageMesh::new(w, h, s).points.len(),
                ImageMesh::vertex_count(w, h, s)
            );
        }
    }
}
