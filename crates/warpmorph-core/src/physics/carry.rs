//! A deformed body mesh as a [`Map`]: a point moves with the rest triangle that holds it
//! (barycentric), a point just outside the body (a stroke's outer half, a curve bulging past its
//! flattened outline) with the affine map of the nearest triangle. Images are drawn through the
//! mesh itself (each deformed triangle pulls from its rest triangle).

use crate::geom::Point;
use crate::map::{Map, MapError, Plan, PlanRequest};

/// The map of a body mesh from its rest pose to a deformed one.
#[derive(Clone, Debug)]
pub struct Carry {
    rest: Vec<Point>,
    moved: Vec<Point>,
    triangles: Vec<[u32; 3]>,
    /// Rest triangles bucketed on a grid, for locating points (built on the first point: an
    /// image drawn through the mesh never needs it).
    grid: std::sync::OnceLock<Grid>,
}

#[derive(Clone, Debug)]
struct Grid {
    origin: Point,
    cell: f64,
    dims: (usize, usize),
    buckets: Vec<Vec<u32>>,
}

fn barycentric(t: [Point; 3], p: Point) -> Option<[f64; 3]> {
    let [a, b, c] = t;
    let d = (b - a).cross(c - a);
    if d.abs() <= 1e-300 {
        return None;
    }
    let l1 = (p - a).cross(c - a) / d;
    let l2 = (b - a).cross(p - a) / d;
    Some([1.0 - l1 - l2, l1, l2])
}

impl Carry {
    /// The map taking `rest` (the mesh's vertices at rest) to `moved`.
    pub fn new(
        rest: Vec<Point>,
        moved: Vec<Point>,
        triangles: Vec<[u32; 3]>,
    ) -> Result<Carry, crate::map::MapError> {
        crate::map::check_mesh(moved.len(), rest.len(), &triangles)?;
        if let Some(k) = rest.iter().position(|p| !p.is_finite()) {
            return Err(crate::map::MapError::BadPlan(format!(
                "rest vertex {k} that is not finite"
            )));
        }
        Ok(Carry {
            rest,
            moved,
            triangles,
            grid: std::sync::OnceLock::new(),
        })
    }

    fn grid(&self) -> &Grid {
        self.grid
            .get_or_init(|| Grid::new(&self.rest, &self.triangles))
    }

    fn through(&self, k: usize, l: [f64; 3]) -> Point {
        let d = self.triangles[k].map(|v| self.moved[v as usize]);
        Point::new(
            l[0] * d[0].x + l[1] * d[1].x + l[2] * d[2].x,
            l[0] * d[0].y + l[1] * d[1].y + l[2] * d[2].y,
        )
    }

    /// How many deformed triangles turn over.
    pub fn flipped(&self) -> usize {
        self.triangles
            .iter()
            .filter(|t| {
                let [a, b, c] = t.map(|i| self.moved[i as usize]);
                (b - a).cross(c - a) <= 0.0
            })
            .count()
    }
}

impl Grid {
    fn new(rest: &[Point], triangles: &[[u32; 3]]) -> Grid {
        let (mut lo, mut hi) = (
            Point::new(f64::INFINITY, f64::INFINITY),
            Point::new(f64::NEG_INFINITY, f64::NEG_INFINITY),
        );
        for p in rest {
            (lo.x, lo.y, hi.x, hi.y) = (lo.x.min(p.x), lo.y.min(p.y), hi.x.max(p.x), hi.y.max(p.y));
        }
        let n = triangles.len().max(1) as f64;
        let (w, h) = ((hi.x - lo.x).max(1e-9), (hi.y - lo.y).max(1e-9));
        let cell = (w * h / n).sqrt().max(1e-9) * 2.0;
        let dims = (
            ((w / cell).ceil() as usize).clamp(1, 4096),
            ((h / cell).ceil() as usize).clamp(1, 4096),
        );
        let mut buckets = vec![Vec::new(); dims.0 * dims.1];
        let at = |v: f64, o: f64, k: usize| (((v - o) / cell).floor().max(0.0) as usize).min(k - 1);
        for (k, t) in triangles.iter().enumerate() {
            let ps = t.map(|i| rest[i as usize]);
            let (x0, x1) = (
                ps.iter().map(|p| p.x).fold(f64::INFINITY, f64::min),
                ps.iter().map(|p| p.x).fold(f64::NEG_INFINITY, f64::max),
            );
            let (y0, y1) = (
                ps.iter().map(|p| p.y).fold(f64::INFINITY, f64::min),
                ps.iter().map(|p| p.y).fold(f64::NEG_INFINITY, f64::max),
            );
            for j in at(y0, lo.y, dims.1)..=at(y1, lo.y, dims.1) {
                for i in at(x0, lo.x, dims.0)..=at(x1, lo.x, dims.0) {
                    buckets[j * dims.0 + i].push(k as u32);
                }
            }
        }
        Grid {
            origin: lo,
            cell,
            dims,
            buckets,
        }
    }
}

impl crate::map::Timed for Carry {
    type Output = Carry;
    /// The mesh a fraction `t` of the way from rest to its pose.
    fn at(&self, t: f64) -> Carry {
        let moved = self
            .rest
            .iter()
            .zip(&self.moved)
            .map(|(a, b)| a.lerp(*b, t))
            .collect();
        Carry {
            moved,
            ..self.clone()
        }
    }
}

impl Map for Carry {
    fn apply(&self, p: Point) -> Option<Point> {
        if !p.is_finite() {
            return None;
        }
        let g = self.grid();
        let (dx, dy) = g.dims;
        let fi = ((p.x - g.origin.x) / g.cell).floor();
        let fj = ((p.y - g.origin.y) / g.cell).floor();
        let ci = fi.clamp(0.0, (dx - 1) as f64) as isize;
        let cj = fj.clamp(0.0, (dy - 1) as f64) as isize;
        // Rings of buckets around the point's, until a triangle holds it or the nearest is
        // certainly found (one ring beyond the first candidate).
        let mut best: Option<(f64, usize, [f64; 3])> = None;
        let mut found_ring = None;
        for ring in 0..(dx.max(dy) as isize + 1) {
            if let Some(r) = found_ring {
                if ring > r + 1 {
                    break;
                }
            }
            for j in (cj - ring)..=(cj + ring) {
                for i in (ci - ring)..=(ci + ring) {
                    if (j - cj).abs() != ring && (i - ci).abs() != ring {
                        continue;
                    }
                    if i < 0 || j < 0 || i as usize >= dx || j as usize >= dy {
                        continue;
                    }
                    for &k in &g.buckets[j as usize * dx + i as usize] {
                        let t = self.triangles[k as usize].map(|v| self.rest[v as usize]);
                        let Some(l) = barycentric(t, p) else { continue };
                        let worst = l.iter().copied().fold(f64::INFINITY, f64::min);
                        if worst >= -1e-12 {
                            return Some(self.through(k as usize, l));
                        }
                        // Distance outside, in units of the triangle: the most negative weight.
                        let score = -worst;
                        if best.is_none_or(|b| score < b.0 || (score == b.0 && (k as usize) < b.1))
                        {
                            best = Some((score, k as usize, l));
                        }
                    }
                }
            }
            if best.is_some() && found_ring.is_none() {
                found_ring = Some(ring);
            }
        }
        best.map(|(_, k, l)| self.through(k, l))
    }
    fn kind(&self) -> &'static str {
        "body mesh"
    }
    fn is_identity(&self) -> bool {
        self.rest == self.moved
    }
    /// The mesh itself.
    fn plan(&self, _request: &PlanRequest) -> Result<Plan, MapError> {
        Ok(Plan {
            dst: self.moved.clone(),
            src: self.rest.clone(),
            triangles: self.triangles.clone(),
            lattice: None,
        })
    }
}
