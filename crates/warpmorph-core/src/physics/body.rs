//! Body meshes: the interior of a drawing's filled outlines (holes kept) or of an image's opaque
//! region, triangulated by a quality constrained Delaunay refinement (spade's CDT `refine`), with
//! chosen points (handles, pins) inserted as vertices.

use crate::geom::Point;
use spade::handles::FixedVertexHandle;
use spade::{
    AngleLimit, ConstrainedDelaunayTriangulation, Point2, RefinementParameters, Triangulation,
};

/// Most triangles a body mesh may have.
pub const MAX_TRIANGLES: usize = 2_000_000;

/// Smallest angle the refinement keeps (degrees).
const ANGLE_LIMIT: f64 = 25.0;

/// A triangulated body.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyMesh {
    /// Vertex positions at rest.
    pub points: Vec<Point>,
    /// Triangles, counter-clockwise in y-down coordinates (positive signed area).
    pub triangles: Vec<[u32; 3]>,
    /// The vertex each chosen point became, in the order given.
    pub chosen: Vec<u32>,
}

/// Why a body cannot be meshed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum BodyError {
    /// Nothing to mesh.
    #[error("the body is empty: no filled outline (or no pixel with alpha above 0)")]
    Empty,
    /// The mesh would be too large.
    #[error("a mesh size of {size} would give about {estimate} triangles, more than {MAX_TRIANGLES}: give a larger --mesh-size")]
    TooFine {
        /// The mesh size asked for.
        size: f64,
        /// Estimated triangles.
        estimate: usize,
    },
    /// A mesh size that is not a positive number.
    #[error("the mesh size must be a positive number, got {0}")]
    Size(f64),
    /// A chosen point outside the body.
    #[error("point {index} ({x}, {y}) lies outside the body")]
    Outside {
        /// 1-based index among the chosen points.
        index: usize,
        /// Its x.
        x: f64,
        /// Its y.
        y: f64,
    },
    /// The triangulation failed (coordinates too large or not finite).
    #[error("the outlines cannot be triangulated: {0}")]
    Triangulation(String),
    /// A mesh whose parts do not fit together (its fields changed since it was made).
    #[error("a body mesh with {0}")]
    Malformed(String),
}

/// The signed area of a closed polygon (positive when clockwise on screen, y down).
fn signed_area(poly: &[Point]) -> f64 {
    let n = poly.len();
    (0..n)
        .map(|i| {
            let (p, q) = (poly[i], poly[(i + 1) % n]);
            p.x * q.y - q.x * p.y
        })
        .sum::<f64>()
        / 2.0
}

impl BodyMesh {
    /// The vertex nearest `p` (the first of equals) and its distance; `None` when no vertex
    /// lies at a finite distance (no vertex, or `p` not finite).
    pub fn nearest(&self, p: Point) -> Option<(u32, f64)> {
        let (k, d) = self
            .points
            .iter()
            .enumerate()
            .map(|(k, q)| (k as u32, q.distance(p)))
            .fold((0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
        (d < f64::INFINITY).then_some((k, d))
    }

    /// Refuses a mesh whose parts do not fit together: a vertex that is not finite, a
    /// triangle or chosen vertex beyond the vertices.
    pub fn check(&self) -> Result<(), BodyError> {
        let n = self.points.len();
        if let Some(k) = self.points.iter().position(|p| !p.is_finite()) {
            return Err(BodyError::Malformed(format!("vertex {k} not finite")));
        }
        if let Some(t) = self
            .triangles
            .iter()
            .find(|t| t.iter().any(|&i| i as usize >= n))
        {
            return Err(BodyError::Malformed(format!(
                "triangle {t:?} among {n} vertices"
            )));
        }
        if let Some(c) = self.chosen.iter().find(|&&c| c as usize >= n) {
            return Err(BodyError::Malformed(format!(
                "chosen vertex {c} among {n} vertices"
            )));
        }
        Ok(())
    }

    /// The interior of closed `polygons` (by the even-odd rule, so holes are kept) meshed with
    /// edges of about `size`, `chosen` points inserted as vertices (each must lie inside).
    pub fn from_polygons(
        polygons: &[Vec<Point>],
        size: f64,
        chosen: &[Point],
    ) -> Result<BodyMesh, BodyError> {
        if !(size.is_finite() && size > 0.0) {
            return Err(BodyError::Size(size));
        }
        let polygons: Vec<&Vec<Point>> = polygons
            .iter()
            .filter(|p| p.len() >= 3 && signed_area(p).abs() > 1e-12)
            .collect();
        if polygons.is_empty() {
            return Err(BodyError::Empty);
        }
        // Estimate the triangle count from the area before refining.
        let area: f64 = polygons.iter().map(|p| signed_area(p).abs()).sum();
        let tri_area = size * size * 3f64.sqrt() / 4.0;
        let estimate = (area / tri_area * 1.2) as usize;
        if estimate > MAX_TRIANGLES {
            return Err(BodyError::TooFine { size, estimate });
        }
        let mut vertices: Vec<Point2<f64>> = Vec::new();
        let mut edges = Vec::new();
        for poly in &polygons {
            let base = vertices.len();
            let n = poly.len();
            vertices.extend(poly.iter().map(|p| Point2::new(p.x, p.y)));
            edges.extend((0..n).map(|i| [base + i, base + (i + 1) % n]));
        }
        // Outlines that cross (overlapping shapes, a self-intersecting path) are split where
        // they cross.
        let mut crossing = Vec::new();
        let mut cdt: ConstrainedDelaunayTriangulation<Point2<f64>> =
            ConstrainedDelaunayTriangulation::try_bulk_load_cdt(vertices, edges, |e| {
                crossing.push(e)
            })
            .map_err(|e| BodyError::Triangulation(e.to_string()))?;
        for [a, b] in crossing {
            let (a, b) = (
                FixedVertexHandle::from_index(a),
                FixedVertexHandle::from_index(b),
            );
            if a != b {
                cdt.add_constraint_and_split(a, b, |p| p);
            }
        }
        for p in chosen {
            cdt.insert(Point2::new(p.x, p.y))
                .map_err(|e| BodyError::Triangulation(e.to_string()))?;
        }
        let params = RefinementParameters::<f64>::new()
            .with_angle_limit(AngleLimit::from_deg(ANGLE_LIMIT))
            .with_max_allowed_area(tri_area * 2.0)
            .with_min_required_area(tri_area / 64.0)
            .exclude_outer_faces(true)
            .with_max_additional_vertices(estimate * 2 + 10_000);
        let result = cdt.refine(params);
        let outer: std::collections::HashSet<_> = result.excluded_faces.iter().copied().collect();
        // Keep the inner faces and the vertices they use, in vertex order.
        let mut keep = vec![u32::MAX; cdt.num_vertices()];
        let mut triangles = Vec::new();
        for f in cdt.inner_faces() {
            if outer.contains(&f.fix()) {
                continue;
            }
            let v = f.vertices().map(|v| v.fix().index());
            triangles.push(v);
            for i in v {
                keep[i] = 0;
            }
        }
        if triangles.is_empty() {
            return Err(BodyError::Empty);
        }
        let mut points = Vec::new();
        for (i, v) in cdt.vertices().enumerate() {
            if keep[i] == 0 {
                keep[i] = points.len() as u32;
                let p = v.position();
                points.push(Point::new(p.x, p.y));
            }
        }
        let mut triangles: Vec<[u32; 3]> =
            triangles.into_iter().map(|t| t.map(|i| keep[i])).collect();
        for t in &mut triangles {
            let [a, b, c] = t.map(|i| points[i as usize]);
            if (b - a).cross(c - a) < 0.0 {
                t.swap(1, 2);
            }
        }
        let mut ids = Vec::with_capacity(chosen.len());
        for (k, p) in chosen.iter().enumerate() {
            let outside = || BodyError::Outside {
                index: k + 1,
                x: p.x,
                y: p.y,
            };
            let v = cdt
                .locate_vertex(Point2::new(p.x, p.y))
                .map(|v| v.fix())
                .ok_or_else(outside)?;
            let id = keep[FixedVertexHandle::index(&v)];
            if id == u32::MAX {
                return Err(outside());
            }
            ids.push(id);
        }
        Ok(BodyMesh {
            points,
            triangles,
            chosen: ids,
        })
    }

    /// The body of an image of `width` x `height` (pixel centres at integers): its region of
    /// pixels with alpha above 0 (`alpha`, row by row; `None`: the whole frame), traced on cells
    /// of about half the mesh size so that every such pixel is covered.
    pub fn from_image(
        width: u32,
        height: u32,
        alpha: Option<&[u8]>,
        size: f64,
        chosen: &[Point],
    ) -> Result<BodyMesh, BodyError> {
        let polygons = image_polygons(width, height, alpha, size);
        BodyMesh::from_polygons(&polygons, size, chosen)
    }

    /// Each vertex's neighbours (sorted), from the triangles.
    pub fn neighbours(&self) -> Vec<Vec<u32>> {
        let mut nb = vec![Vec::new(); self.points.len()];
        for t in &self.triangles {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                nb[a as usize].push(b);
                nb[b as usize].push(a);
            }
        }
        for v in &mut nb {
            v.sort_unstable();
            v.dedup();
        }
        nb
    }

    /// The mesh's edges, each once (i < j), in order.
    pub fn edges(&self) -> Vec<[u32; 2]> {
        let mut e: Vec<[u32; 2]> = self
            .triangles
            .iter()
            .flat_map(|t| {
                (0..3).map(move |k| {
                    let (a, b) = (t[k], t[(k + 1) % 3]);
                    [a.min(b), a.max(b)]
                })
            })
            .collect();
        e.sort_unstable();
        e.dedup();
        e
    }
}

/// The outlines of an image's body for a mesh of `size`: the frame through the corner pixel
/// centres when `alpha` is `None` (opaque), else the region of pixels with alpha above 0
/// traced on cells of half the mesh size.
pub fn image_polygons(width: u32, height: u32, alpha: Option<&[u8]>, size: f64) -> Vec<Vec<Point>> {
    let (w, h) = (width as f64 - 1.0, height as f64 - 1.0);
    match alpha {
        None => vec![vec![
            Point::new(0.0, 0.0),
            Point::new(w.max(1e-3), 0.0),
            Point::new(w.max(1e-3), h.max(1e-3)),
            Point::new(0.0, h.max(1e-3)),
        ]],
        Some(a) => alpha_outlines(width, height, a, (size / 2.0).clamp(1.0, 64.0)),
    }
}

/// Closed outlines around the cells (of `cell` pixels) that hold a pixel with alpha above 0, in
/// pixel-centre coordinates: each cell covers its pixels' squares.
fn alpha_outlines(width: u32, height: u32, alpha: &[u8], cell: f64) -> Vec<Vec<Point>> {
    let c = cell.round().max(1.0) as usize;
    let (w, h) = (width as usize, height as usize);
    let (cw, ch) = (w.div_ceil(c), h.div_ceil(c));
    let mut filled = vec![false; cw * ch];
    for y in 0..h {
        for x in 0..w {
            if alpha[y * w + x] > 0 {
                filled[(y / c) * cw + x / c] = true;
            }
        }
    }
    // Cells that touch only at a corner are joined (one more cell filled), so that every
    // outline is a simple polygon and no two share a corner.
    loop {
        let mut changed = false;
        for j in 0..ch.saturating_sub(1) {
            for i in 0..cw.saturating_sub(1) {
                let (a, b) = (filled[j * cw + i], filled[j * cw + i + 1]);
                let (c2, d) = (filled[(j + 1) * cw + i], filled[(j + 1) * cw + i + 1]);
                if (a && d && !b && !c2) || (b && c2 && !a && !d) {
                    filled[j * cw + i] = true;
                    filled[j * cw + i + 1] = true;
                    changed = true;
                }
            }
        }
        if !changed {
            break;
        }
    }
    let on = |i: isize, j: isize| {
        i >= 0
            && j >= 0
            && (i as usize) < cw
            && (j as usize) < ch
            && filled[j as usize * cw + i as usize]
    };
    // Directed boundary edges between cell corners, filled cell on the right (y down):
    // a loop runs clockwise on screen around filled cells.
    let mut next: std::collections::BTreeMap<(usize, usize), Vec<(usize, usize)>> =
        Default::default();
    for j in 0..ch as isize {
        for i in 0..cw as isize {
            if !on(i, j) {
                continue;
            }
            let (x, y) = (i as usize, j as usize);
            if !on(i, j - 1) {
                next.entry((x, y)).or_default().push((x + 1, y));
            }
            if !on(i + 1, j) {
                next.entry((x + 1, y)).or_default().push((x + 1, y + 1));
            }
            if !on(i, j + 1) {
                next.entry((x + 1, y + 1)).or_default().push((x, y + 1));
            }
            if !on(i - 1, j) {
                next.entry((x, y + 1)).or_default().push((x, y));
            }
        }
    }
    let corner = |(x, y): (usize, usize)| {
        Point::new(
            ((x * c) as f64).min(w as f64) - 0.5,
            ((y * c) as f64).min(h as f64) - 0.5,
        )
    };
    let mut loops = Vec::new();
    while let Some((&start, _)) = next.iter().next() {
        let mut lp = vec![start];
        let mut at = start;
        loop {
            let outs = next
                .get_mut(&at)
                .expect("a boundary edge leaves every loop vertex");
            let to = outs.pop().expect("an edge");
            if outs.is_empty() {
                next.remove(&at);
            }
            if to == start {
                break;
            }
            lp.push(to);
            at = to;
        }
        // Drop the corners where the outline runs straight on.
        let n = lp.len();
        let pts: Vec<Point> = (0..n)
            .filter(|&k| {
                let (a, b, d) = (lp[(k + n - 1) % n], lp[k], lp[(k + 1) % n]);
                let (ax, ay) = (b.0 as isize - a.0 as isize, b.1 as isize - a.1 as isize);
                let (bx, by) = (d.0 as isize - b.0 as isize, d.1 as isize - b.1 as isize);
                ax * by - ay * bx != 0
            })
            .map(|k| corner(lp[k]))
            .collect();
        if pts.len() >= 3 {
            loops.push(pts);
        }
    }
    loops
}

/// Boundary edges of every body as directed vertex pairs, each with its body's interior on its
/// left in y-down coordinates (the winding of the body mesh's triangles, whose signed areas are
/// positive): `(b − a) × (p − a) > 0` for a point p inside.
pub(crate) fn boundary_edges(triangles: &[[u32; 3]]) -> Vec<[u32; 2]> {
    let mut count: std::collections::HashMap<(u32, u32), u32> = Default::default();
    for t in triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            *count.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    let mut out = Vec::new();
    for t in triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if count[&(a.min(b), a.max(b))] == 1 {
                out.push([a, b]);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_square_with_a_hole_is_meshed_around_the_hole() {
        let sq = |o: f64, s: f64| {
            vec![
                Point::new(o, o),
                Point::new(o + s, o),
                Point::new(o + s, o + s),
                Point::new(o, o + s),
            ]
        };
        let m = BodyMesh::from_polygons(
            &[sq(0.0, 100.0), sq(40.0, 20.0)],
            8.0,
            &[Point::new(10.0, 10.0)],
        )
        .unwrap();
        let area: f64 = m
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| m.points[i as usize]);
                (b - a).cross(c - a) / 2.0
            })
            .sum();
        assert!((area - (10000.0 - 400.0)).abs() < 1e-6, "{area}");
        assert!(m.triangles.iter().all(|t| {
            let [a, b, c] = t.map(|i| m.points[i as usize]);
            (b - a).cross(c - a) > 0.0
        }));
        assert_eq!(m.points[m.chosen[0] as usize], Point::new(10.0, 10.0));
        // No triangle inside the hole.
        let inside_hole = m.triangles.iter().any(|t| {
            let c = t
                .iter()
                .map(|&i| m.points[i as usize])
                .fold(Point::new(0.0, 0.0), |s, p| {
                    Point::new(s.x + p.x / 3.0, s.y + p.y / 3.0)
                });
            c.x > 40.0 && c.x < 60.0 && c.y > 40.0 && c.y < 60.0
        });
        assert!(!inside_hole);
        assert!(matches!(
            BodyMesh::from_polygons(&[sq(0.0, 100.0)], 8.0, &[Point::new(150.0, 10.0)]),
            Err(BodyError::Outside { index: 1, .. })
        ));
    }

    #[test]
    fn an_image_region_covers_every_pixel_with_alpha() {
        let (w, h) = (40u32, 30u32);
        let alpha: Vec<u8> = (0..w * h)
            .map(|i| {
                let (x, y) = ((i % w) as f64, (i / w) as f64);
                if (x - 20.0).hypot(y - 15.0) < 10.0 {
                    255
                } else {
                    0
                }
            })
            .collect();
        let m = BodyMesh::from_image(w, h, Some(&alpha), 4.0, &[]).unwrap();
        let map = crate::warp::PiecewiseAffine::new(crate::mesh::Mesh {
            points_a: m.points.clone(),
            points_b: m.points.clone(),
            triangles: m.triangles.clone(),
        });
        use crate::map::Map;
        for (i, a) in alpha.iter().enumerate() {
            if *a > 0 {
                let p = Point::new((i as u32 % w) as f64, (i as u32 / w) as f64);
                assert!(map.apply(p).is_some(), "{p:?} not covered");
            }
        }
    }
}
