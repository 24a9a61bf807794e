//! Contacts between bodies, as position corrections of an XPBD substep (in a fixed order: the
//! same bytes whatever the thread count):
//!
//! - vertex against vertex: two particles of different bodies closer than twice the contact
//!   radius r are pushed apart along the line between them;
//! - vertex against edge: a particle closer than r to a boundary edge of another body, or behind
//!   it after crossing it within the substep, is pushed out along the edge's outward normal, the
//!   edge's ends taking their share by the barycentric weight of the nearest point (the
//!   constraint C = n·(p − q) − r ≥ 0 with q = (1 − t)e₀ + t e₁). Without it a vertex meeting a
//!   long edge between its ends passes through.

use crate::geom::{Point, Vec2};

/// The particles' state that contacts read and move.
pub(crate) struct Particles<'a> {
    /// Positions.
    pub x: &'a mut [Point],
    /// Inverse masses (0: pinned).
    pub inv_mass: &'a [f64],
    /// Body of each particle.
    pub body: &'a [u32],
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

/// Which particles may touch another body, and which bodies may: a particle whose path in the
/// substep comes within `grow` of another body's box (the box of where that body's particles were at the substep's start and
/// are now, grown by `grow`), a body whose box meets another's. Bodies far apart then cost one
/// box test per particle instead of a grid search.
pub(crate) struct Near {
    /// Per particle.
    pub particle: Vec<bool>,
    /// Per body.
    pub body: Vec<bool>,
}

/// [`Near`] of the particles `p` (at `prev` when the substep began).
pub(crate) fn near_other_bodies(p: &Particles, prev: &[Point], grow: f64) -> Near {
    let bodies = p.body.iter().copied().max().map_or(0, |b| b as usize + 1);
    let mut boxes = vec![
        (
            Point::new(f64::INFINITY, f64::INFINITY),
            Point::new(f64::NEG_INFINITY, f64::NEG_INFINITY)
        );
        bodies
    ];
    for ((q, o), &b) in p.x.iter().zip(prev).zip(p.body) {
        let (lo, hi) = &mut boxes[b as usize];
        for c in [q, o] {
            *lo = Point::new(lo.x.min(c.x - grow), lo.y.min(c.y - grow));
            *hi = Point::new(hi.x.max(c.x + grow), hi.y.max(c.y + grow));
        }
    }
    let meets = |a: usize, b: usize| {
        let ((la, ha), (lb, hb)) = (boxes[a], boxes[b]);
        la.x <= hb.x && lb.x <= ha.x && la.y <= hb.y && lb.y <= ha.y
    };
    // Per body, the others whose boxes meet its box.
    let others: Vec<Vec<usize>> = (0..bodies)
        .map(|a| (0..bodies).filter(|&b| b != a && meets(a, b)).collect())
        .collect();
    // A particle's path in the substep (from where it was to where it is) against the boxes.
    let particle =
        p.x.iter()
            .zip(prev)
            .zip(p.body)
            .map(|((q, o), &b)| {
                others[b as usize].iter().any(|&c| {
                    let (lo, hi) = boxes[c];
                    q.x.min(o.x) <= hi.x
                        && q.x.max(o.x) >= lo.x
                        && q.y.min(o.y) <= hi.y
                        && q.y.max(o.y) >= lo.y
                })
            })
            .collect();
    Near {
        particle,
        body: others.iter().map(|o| !o.is_empty()).collect(),
    }
}

/// Vertex-vertex contacts of radius `r`.
pub(crate) fn vertex_vertex(p: &mut Particles, near: &Near, r: f64) {
    let near = &near.particle;
    let cell = 2.0 * r;
    let key = |q: Point| ((q.x / cell).floor() as i64, (q.y / cell).floor() as i64);
    let mut grid: std::collections::HashMap<(i64, i64), Vec<u32>> = Default::default();
    for (k, q) in p.x.iter().enumerate() {
        if near[k] {
            grid.entry(key(*q)).or_default().push(k as u32);
        }
    }
    for a in (0..p.x.len()).filter(|&a| near[a]) {
        let (ci, cj) = key(p.x[a]);
        for dj in -1..=1 {
            for di in -1..=1 {
                let Some(list) = grid.get(&(ci + di, cj + dj)) else {
                    continue;
                };
                for &b in list {
                    let b = b as usize;
                    if b <= a || p.body[a] == p.body[b] {
                        continue;
                    }
                    let (wa, wb) = (p.inv_mass[a], p.inv_mass[b]);
                    if wa + wb == 0.0 {
                        continue;
                    }
                    let d = p.x[a] - p.x[b];
                    let len = d.length();
                    if len >= 2.0 * r || len <= 1e-12 {
                        continue;
                    }
                    let push = (2.0 * r - len) / (wa + wb);
                    let g = d * (1.0 / len);
                    p.x[a] += g * (push * wa);
                    p.x[b] = p.x[b] - g * (push * wb);
                }
            }
        }
    }
}

/// Vertex-edge contacts of radius `r` against the bodies' boundary edges `edges` (from
/// [`boundary_edges`]), `prev` the positions at the start of the substep: a vertex closer than r
/// to an edge (or behind it) now, that was in front of it (or less than r behind) at the start,
/// is put back at r in front. A vertex that crossed an edge within the substep is caught however
/// fast it went; one that was inside another body already is left to the vertex-vertex push
/// (projecting it out across the body would throw it).
pub(crate) fn vertex_edge(
    p: &mut Particles,
    prev: &[Point],
    near: &Near,
    edges: &[[u32; 2]],
    r: f64,
) {
    if edges.is_empty() {
        return;
    }
    // Edges bucketed on a grid by the box of where they were and are, grown by r; a vertex
    // meets the edges of the cells its own path touches. Only a body's boundary vertices can
    // meet another body (an inner one is behind them).
    // Cells of about twice the mean edge (a longer edge goes into every cell its box meets).
    let mean = edges
        .iter()
        .map(|&[a, b]| p.x[a as usize].distance(p.x[b as usize]))
        .sum::<f64>()
        / edges.len() as f64;
    let cell = (2.0 * mean).max(2.0 * r).max(1e-9);
    let key = |v: f64| (v / cell).floor() as i64;
    let bbox = |pts: [Point; 4], grow: f64| {
        let (mut lo, mut hi) = (pts[0], pts[0]);
        for q in &pts[1..] {
            lo = Point::new(lo.x.min(q.x), lo.y.min(q.y));
            hi = Point::new(hi.x.max(q.x), hi.y.max(q.y));
        }
        (
            (key(lo.x - grow), key(lo.y - grow)),
            (key(hi.x + grow), key(hi.y + grow)),
        )
    };
    let mut grid: std::collections::HashMap<(i64, i64), Vec<u32>> = Default::default();
    for (k, &[a, b]) in edges.iter().enumerate() {
        let (a, b) = (a as usize, b as usize);
        if !near.body[p.body[a] as usize] {
            continue;
        }
        let ((x0, y0), (x1, y1)) = bbox([p.x[a], p.x[b], prev[a], prev[b]], r);
        for cy in y0..=y1 {
            for cx in x0..=x1 {
                grid.entry((cx, cy)).or_default().push(k as u32);
            }
        }
    }
    let mut candidates: Vec<u32> = Vec::new();
    let mut on_boundary = vec![false; p.x.len()];
    for &[a, b] in edges {
        on_boundary[a as usize] = true;
        on_boundary[b as usize] = true;
    }
    for v in 0..p.x.len() {
        if !near.particle[v] || !on_boundary[v] {
            continue;
        }
        let ((x0, y0), (x1, y1)) = bbox([p.x[v], prev[v], p.x[v], prev[v]], 0.0);
        candidates.clear();
        for cy in y0..=y1 {
            for cx in x0..=x1 {
                if let Some(list) = grid.get(&(cx, cy)) {
                    candidates.extend_from_slice(list);
                }
            }
        }
        if candidates.is_empty() {
            continue;
        }
        candidates.sort_unstable();
        candidates.dedup();
        // Of the edges of other bodies it meets, the one it is least far behind (or nearest in
        // front of): (edge, t, outward normal, outward distance).
        let mut best: Option<(usize, f64, Vec2, f64)> = None;
        for &k in &candidates {
            let [a, b] = edges[k as usize];
            let (a, b) = (a as usize, b as usize);
            if p.body[a] == p.body[v] {
                continue;
            }
            let Some((t, n, s)) = against(p.x[a], p.x[b], p.x[v]) else {
                continue;
            };
            if s >= r || t <= 0.0 || t >= 1.0 {
                // Far in front, or beyond an end (the vertex-vertex contact's).
                continue;
            }
            let before = against(prev[a], prev[b], prev[v]).map_or(f64::NEG_INFINITY, |e| e.2);
            if before <= -r {
                continue;
            }
            if best.is_none_or(|b| s > b.3) {
                best = Some((k as usize, t, n, s));
            }
        }
        let Some((k, t, n, s)) = best else { continue };
        let [a, b] = edges[k];
        let (a, b) = (a as usize, b as usize);
        let (wv, wa, wb) = (p.inv_mass[v], p.inv_mass[a], p.inv_mass[b]);
        let w = wv + (1.0 - t) * (1.0 - t) * wa + t * t * wb;
        if w == 0.0 {
            continue;
        }
        let lambda = (r - s) / w;
        p.x[v] += n * (lambda * wv);
        p.x[a] = p.x[a] - n * (lambda * wa * (1.0 - t));
        p.x[b] = p.x[b] - n * (lambda * wb * t);
    }
}

/// Where `q` is against the edge `ea` → `eb`: the parameter t of its foot on the edge's line,
/// the outward unit normal, and the outward distance (negative behind the edge).
fn against(ea: Point, eb: Point, q: Point) -> Option<(f64, Vec2, f64)> {
    let d = eb - ea;
    let len2 = d.dot(d);
    if len2 <= 1e-24 {
        return None;
    }
    let len = len2.sqrt();
    let n = Vec2::new(d.y / len, -d.x / len);
    Some(((q - ea).dot(d) / len2, n, (q - ea).dot(n)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_vertex_in_front_of_or_just_behind_an_edge_is_put_at_the_radius() {
        // A pinned edge (10, 0) → (0, 0) of body 0, its interior at y < 0 ((b − a) × (p − a) =
        // −10·p.y > 0), and a free vertex of body 1 that was at y = `from` when the substep
        // began: in front closer than r, or behind after crossing (however far), it goes to
        // y = r; farther in front, or inside since before, it stays. (Vertex 2 is a one-point
        // body: its degenerate edge [2, 2] only marks it as on a boundary.)
        for (from, at, want) in [
            (3.0, 0.4, 1.0),
            (3.0, -0.3, 1.0),
            (30.0, -40.0, 1.0),
            (-0.5, -0.6, 1.0),
            (-6.0, -5.0, -5.0),
            (3.0, 1.5, 1.5),
        ] {
            let mut x = vec![
                Point::new(10.0, 0.0),
                Point::new(0.0, 0.0),
                Point::new(4.0, at),
            ];
            let prev = [x[0], x[1], Point::new(4.0, from)];
            let mut p = Particles {
                x: &mut x,
                inv_mass: &[0.0, 0.0, 1.0],
                body: &[0, 0, 1],
            };
            let near = near_other_bodies(&p, &prev, 1.0);
            vertex_edge(&mut p, &prev, &near, &[[0, 1], [2, 2]], 1.0);
            assert!((x[2].y - want).abs() < 1e-12, "{from} -> {at}: {:?}", x[2]);
            assert_eq!(x[2].x, 4.0);
        }
        // A free edge takes its share: the push splits by the barycentric weight, and the
        // constraint (linearised at the edge's normal before the push) holds after one
        // projection: the vertex is r above the edge's point below it.
        let mut x = vec![
            Point::new(10.0, 0.0),
            Point::new(0.0, 0.0),
            Point::new(2.5, 0.2),
        ];
        let prev = x.clone();
        let mut p = Particles {
            x: &mut x,
            inv_mass: &[1.0, 1.0, 1.0],
            body: &[0, 0, 1],
        };
        let near = near_other_bodies(&p, &prev, 1.0);
        vertex_edge(&mut p, &prev, &near, &[[0, 1], [2, 2]], 1.0);
        let (ea, eb, q) = (x[0], x[1], x[2]);
        assert_eq!(q.x, 2.5);
        let below = ea.y + (eb.y - ea.y) * (q.x - ea.x) / (eb.x - ea.x);
        assert!((q.y - below - 1.0).abs() < 1e-12, "{x:?}");
        assert!(ea.y > eb.y, "the end nearer the vertex moves more: {x:?}");
        // The boundary of two triangles: four edges, each with the interior on its left.
        let pts = [
            Point::new(0.0, 0.0),
            Point::new(4.0, 0.0),
            Point::new(4.0, 4.0),
            Point::new(0.0, 4.0),
        ];
        let tris = [[0, 1, 2], [0, 2, 3]];
        for t in tris {
            let [a, b, c] = t.map(|i| pts[i as usize]);
            assert!((b - a).cross(c - a) > 0.0);
        }
        let edges = boundary_edges(&tris);
        assert_eq!(edges.len(), 4);
        let centre = Point::new(2.0, 2.0);
        for [a, b] in edges {
            let (pa, pb) = (pts[a as usize], pts[b as usize]);
            assert!((pb - pa).cross(centre - pa) > 0.0, "{a} {b}");
        }
    }
}
