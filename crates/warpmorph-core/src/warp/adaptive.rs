//! Adaptive sampling of dense fields (TPS, MLS): a quadtree over the destination whose cells
//! are split until the field, drawn linearly on each cell's two triangles, stays within a
//! tolerance of the exact field at the cell's edge midpoints and centre (where linear
//! interpolation errs most). Flat regions get cells of 32 px, bends get cells down to one
//! pixel, so the drawn map keeps a stated accuracy at a fraction of a dense sampling's cost.

use super::scattered::ScatteredMap;
use crate::geom::Point;
use crate::map::Plan;
use rayon::prelude::*;

/// How far (pixels) a drawn TPS or MLS field may stray from the exact one by default.
pub const FIELD_TOLERANCE: f64 = 0.1;

/// Side of the quadtree's root cells, pixels.
const ROOT: u32 = 32;

/// A cell is split when its measured error exceeds this share of the tolerance: the error
/// inside a cell can exceed the one at its midpoints (measured: the largest per-pixel error
/// stays under the tolerance with this margin, see benches/field_error.rs).
const MARGIN: f64 = 0.8;

/// A cell erring at most this many limits is split into children taken without measuring
/// them (linear interpolation errs as the square of the cell's size: a child errs about a
/// quarter of its parent), unless a control point lies within a cell's size of it: there the
/// fields bend too sharply (TPS's r² ln r, MLS's weights) for that rule.
const TRUST: f64 = 2.0;

/// Most fields sampled on one mesh (a morph's two).
const MAX_FIELDS: usize = 2;

/// Values of up to [`MAX_FIELDS`] fields at one point.
type Values = [Point; MAX_FIELDS];

/// A leaf cell `[x0, x1] x [y0, y1]` (pixel centres) and each field's values at its corners
/// (x0y0, x1y0, x1y1, x0y1).
struct Leaf {
    corners: [(u32, u32); 4],
    values: [Values; 4],
}

/// A dense field from destination to source positions, drawn by an adaptive mesh.
pub trait Field: Sync {
    /// Where the destination point `p` reads in the source.
    fn eval(&self, p: Point) -> Point;
}

impl<F: Field + ?Sized> Field for &F {
    fn eval(&self, p: Point) -> Point {
        (**self).eval(p)
    }
}

impl Field for ScatteredMap {
    fn eval(&self, p: Point) -> Point {
        ScatteredMap::eval(self, p)
    }
}

/// Whether a field may bend sharply in or near a box `[x0, x1] x [y0, y1]` (within the box's
/// own size of it): there a cell's children are always measured.
pub type SharpNear<'a> = &'a (dyn Fn([f64; 4]) -> bool + Sync);

fn eval_all(maps: &[&dyn Field], p: Point) -> Values {
    let mut v = [p; MAX_FIELDS];
    for (slot, m) in v.iter_mut().zip(maps) {
        *slot = m.eval(p);
    }
    v
}

struct Refiner<'a> {
    maps: &'a [&'a dyn Field],
    sharp: SharpNear<'a>,
    /// Whether the fields have kinks where `sharp` says (check quarter points there).
    kinks: bool,
    /// Squared limit on the error.
    limit2: f64,
    /// The root tile's corner and the values at its pixel centres evaluated so far, row by row
    /// over (ROOT + 1)².
    origin: (u32, u32),
    cache: Vec<Option<Values>>,
    leaves: Vec<Leaf>,
}

impl Refiner<'_> {
    fn at(&mut self, x: u32, y: u32) -> Values {
        let i = ((y - self.origin.1) * (ROOT + 1) + (x - self.origin.0)) as usize;
        let maps = self.maps;
        *self.cache[i].get_or_insert_with(|| eval_all(maps, Point::new(x as f64, y as f64)))
    }

    /// The fields at `p`, through the cache when `p` is a pixel centre (a child cell's corner
    /// to be).
    fn at_point(&mut self, p: Point) -> Values {
        if p.x.fract() == 0.0 && p.y.fract() == 0.0 {
            self.at(p.x as u32, p.y as u32)
        } else {
            eval_all(self.maps, p)
        }
    }

    /// Refines the cell `[x0, x1] x [y0, y1]` into leaves. `trusted`: the parent's error
    /// showed that this cell's is within the limit (linear interpolation errs as the square
    /// of the cell's size, so a child of a cell erring at most 2 limits errs about half one).
    fn refine(&mut self, x0: u32, y0: u32, x1: u32, y1: u32, depth: u32, trusted: bool) {
        let c = [
            self.at(x0, y0),
            self.at(x1, y0),
            self.at(x1, y1),
            self.at(x0, y1),
        ];
        let small = x1 - x0 <= 1 && y1 - y0 <= 1;
        if !small && !trusted && depth < 16 {
            let (fx0, fy0, fx1, fy1) = (x0 as f64, y0 as f64, x1 as f64, y1 as f64);
            let (mx, my) = ((fx0 + fx1) / 2.0, (fy0 + fy1) / 2.0);
            // The drawn value at each check point: linear along the edges, and on the diagonal
            // x0y0-x1y1 that splits the cell in two triangles at the centre.
            let checks = [
                (Point::new(mx, my), 0, 2),
                (Point::new(mx, fy0), 0, 1),
                (Point::new(fx1, my), 1, 2),
                (Point::new(mx, fy1), 2, 3),
                (Point::new(fx0, my), 3, 0),
            ];
            let mut worst = 0.0f64;
            for (p, a, b) in checks {
                let exact = self.at_point(p);
                for (k, e) in exact.iter().enumerate().take(self.maps.len()) {
                    let drawn = c[a][k].midpoint(c[b][k]);
                    let (dx, dy) = (e.x - drawn.x, e.y - drawn.y);
                    let err = dx * dx + dy * dy;
                    // Not finite (a field blowing up): as bad as can be.
                    worst = worst.max(if err.is_finite() { err } else { f64::INFINITY });
                }
                if worst > TRUST * TRUST * self.limit2 {
                    break;
                }
            }
            // Fields with kinks (feature lines): a kink crossing the cell can hide between the
            // midpoints, so cells at a kink are also checked at their quarter points.
            if self.kinks && worst <= self.limit2 && (self.sharp)([fx0, fy0, fx1, fy1]) {
                for (s, t) in [(0.25, 0.25), (0.75, 0.25), (0.25, 0.75), (0.75, 0.75)] {
                    let p = Point::new(fx0 + s * (fx1 - fx0), fy0 + t * (fy1 - fy0));
                    let exact = eval_all(self.maps, p);
                    for (k, e) in exact.iter().enumerate().take(self.maps.len()) {
                        // Linear on the cell's triangles (0, 1, 2) and (0, 2, 3).
                        let (c0, c1, c2, c3) = (c[0][k], c[1][k], c[2][k], c[3][k]);
                        let drawn = if s >= t {
                            Point::new(
                                c0.x * (1.0 - s) + c1.x * (s - t) + c2.x * t,
                                c0.y * (1.0 - s) + c1.y * (s - t) + c2.y * t,
                            )
                        } else {
                            Point::new(
                                c0.x * (1.0 - t) + c2.x * s + c3.x * (t - s),
                                c0.y * (1.0 - t) + c2.y * s + c3.y * (t - s),
                            )
                        };
                        let (dx, dy) = (e.x - drawn.x, e.y - drawn.y);
                        let err = dx * dx + dy * dy;
                        worst = worst.max(if err.is_finite() { err } else { f64::INFINITY });
                    }
                }
            }
            if worst > self.limit2 {
                let (hx, hy) = (fx1 - fx0, fy1 - fy0);
                let near = (self.sharp)([fx0 - hx, fy0 - hy, fx1 + hx, fy1 + hy]);
                let trust = !near && worst <= TRUST * TRUST * self.limit2;
                let (sx, sy) = ((x0 + x1) / 2, (y0 + y1) / 2);
                let xs: &[(u32, u32)] = if x1 - x0 > 1 {
                    &[(x0, sx), (sx, x1)]
                } else {
                    &[(x0, x1)]
                };
                let ys: &[(u32, u32)] = if y1 - y0 > 1 {
                    &[(y0, sy), (sy, y1)]
                } else {
                    &[(y0, y1)]
                };
                for &(ya, yb) in ys {
                    for &(xa, xb) in xs {
                        self.refine(xa, ya, xb, yb, depth + 1, trust);
                    }
                }
                return;
            }
        }
        self.leaves.push(Leaf {
            corners: [(x0, y0), (x1, y0), (x1, y1), (x0, y1)],
            values: c,
        });
    }
}

/// The plans of `maps` (fields from the destination to sources, with control points
/// `centres` in the destination) over a `target` image, on one adaptive mesh refined until
/// every field is within `tolerance` pixels at the check points (each plan's `src` is its
/// field; `dst`, `triangles` are shared). Cells are 32 px at most. The same bytes whatever the
/// thread count.
pub fn adaptive_plans(
    maps: &[&ScatteredMap],
    centres: &[Point],
    target: (u32, u32),
    tolerance: f64,
) -> Vec<Plan> {
    let fields: Vec<&dyn Field> = maps.iter().map(|m| *m as &dyn Field).collect();
    let near = |[x0, y0, x1, y1]: [f64; 4]| {
        centres
            .iter()
            .any(|c| c.x >= x0 && c.x <= x1 && c.y >= y0 && c.y <= y1)
    };
    adaptive_field_plans(&fields, &near, false, target, tolerance)
}

/// [`adaptive_plans`] of any fields, `sharp` saying where they may bend sharply, `kinks`
/// whether they have kinks there (their gradient jumps, as a feature-line field's does along
/// each line).
pub fn adaptive_field_plans(
    maps: &[&dyn Field],
    sharp: SharpNear,
    kinks: bool,
    target: (u32, u32),
    tolerance: f64,
) -> Vec<Plan> {
    assert!(
        maps.len() <= MAX_FIELDS,
        "at most {MAX_FIELDS} fields on one mesh"
    );
    let (w, h) = (target.0.max(1) - 1, target.1.max(1) - 1);
    if w == 0 || h == 0 {
        // A one-pixel-wide image: nodes at every pixel.
        return maps
            .iter()
            .map(|m| super::scattered::field_plan(*m, target, 1))
            .collect();
    }
    let limit = tolerance.max(1e-6) * MARGIN;
    let tiles: Vec<(u32, u32, u32, u32)> = (0..h)
        .step_by(ROOT as usize)
        .flat_map(|y| {
            (0..w)
                .step_by(ROOT as usize)
                .map(move |x| (x, y, (x + ROOT).min(w), (y + ROOT).min(h)))
        })
        .collect();
    let leaves: Vec<Vec<Leaf>> = tiles
        .par_iter()
        .map(|&(x0, y0, x1, y1)| {
            let mut r = Refiner {
                maps,
                sharp,
                kinks,
                limit2: limit * limit,
                origin: (x0, y0),
                cache: vec![None; ((ROOT + 1) * (ROOT + 1)) as usize],
                leaves: Vec::new(),
            };
            r.refine(x0, y0, x1, y1, 0, false);
            r.leaves
        })
        .collect();
    // Shared vertices once, numbered in leaf order (deterministic).
    let stride = w as usize + 1;
    let mut index = vec![u32::MAX; stride * (h as usize + 1)];
    let mut dst = Vec::new();
    let mut srcs: Vec<Vec<Point>> = vec![Vec::new(); maps.len()];
    let mut triangles = Vec::new();
    for leaf in leaves.iter().flatten() {
        let mut ids = [0u32; 4];
        for (corner, (c, id)) in leaf.corners.iter().zip(&mut ids).enumerate() {
            let slot = &mut index[c.1 as usize * stride + c.0 as usize];
            if *slot == u32::MAX {
                *slot = dst.len() as u32;
                dst.push(Point::new(c.0 as f64, c.1 as f64));
                for (k, s) in srcs.iter_mut().enumerate() {
                    s.push(leaf.values[corner][k]);
                }
            }
            *id = *slot;
        }
        triangles.push([ids[0], ids[1], ids[2]]);
        triangles.push([ids[0], ids[2], ids[3]]);
    }
    srcs.into_iter()
        .map(|src| Plan {
            dst: dst.clone(),
            src,
            triangles: triangles.clone(),
            lattice: None,
        })
        .collect()
}
