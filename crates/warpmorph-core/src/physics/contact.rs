//! Contacts as penalty energies inside the implicit step, and Coulomb friction after it.
//!
//! - the ground line y = g and the walls x = l, x = r: a node beyond one stores ½ k d², d its
//!   depth;
//! - bodies: a boundary node of one body inside another stores ½ k |p − q|², q the nearest point
//!   of the other body's boundary (the inside told by the angle-weighted pseudo-normal of the
//!   nearest feature, so a node near a corner is judged right); the boundary segment's two nodes
//!   take the reaction by the barycentric weight of q.
//!
//! Both energies are zero on the surface and have continuous gradients, so the quasi-Newton
//! solve sees smooth forces. The stiffness k is a multiple of the sheet's E·t (newtons per
//! metre): a node's depth is then its share of the contact pressure over k, a fixed fraction of
//! the mesh size for a given strain, at every mesh size.
//!
//! Friction acts on the velocities after each step (Coulomb): a contact whose tangential
//! velocity the friction impulse μ·N·h can stop sticks (its slip in the step is undone), others
//! slide with that impulse taken off.

use crate::geom::{Point, Vec2};
use rayon::prelude::*;

/// Where contacts act and how hard.
#[derive(Clone, Debug)]
pub(crate) struct Contact {
    /// Penalty stiffness, N/m.
    pub stiffness: f64,
    /// Coulomb friction coefficient.
    pub friction: f64,
    /// The ground line y (metres), if any.
    pub ground: Option<f64>,
    /// Walls at x = left and x = right (metres), if any.
    pub walls: Option<(f64, f64)>,
    /// How far from a node another body's boundary is looked for (metres).
    pub reach: f64,
    /// Boundary segments (node pairs, interior on the left in y-down coordinates).
    segments: Vec<[u32; 2]>,
    /// The body of each segment.
    segment_body: Vec<u32>,
    /// The boundary nodes, each with its (up to two) segments.
    nodes: Vec<(u32, [u32; 2])>,
    /// Body of every node.
    body: Vec<u32>,
    /// Whether there are two bodies or more.
    several: bool,
}

/// A contact found at a state: the node, its partner and the push.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Touch {
    /// The node pushed.
    pub node: u32,
    /// The boundary segment of another body and the weight t of the nearest point on it
    /// (None: the ground or a wall).
    pub on: Option<(u32, u32, f64)>,
    /// Unit direction of the push on the node.
    pub normal: Vec2,
    /// The push, newtons.
    pub force: f64,
}

const NONE: u32 = u32::MAX;

impl Contact {
    /// The contacts of bodies `body` (by node) bounded by `segments` (from the P2 mesh's
    /// boundary, interior on the left).
    pub fn new(
        segments: Vec<[u32; 2]>,
        body: Vec<u32>,
        stiffness: f64,
        friction: f64,
        reach: f64,
    ) -> Contact {
        let mut by_node: std::collections::BTreeMap<u32, [u32; 2]> = Default::default();
        for (k, s) in segments.iter().enumerate() {
            for n in s {
                let e = by_node.entry(*n).or_insert([NONE, NONE]);
                if e[0] == NONE {
                    e[0] = k as u32;
                } else if e[1] == NONE {
                    e[1] = k as u32;
                }
            }
        }
        let segment_body = segments.iter().map(|s| body[s[0] as usize]).collect();
        let several = body.iter().any(|&b| b != body[0]);
        Contact {
            stiffness,
            friction,
            ground: None,
            walls: None,
            reach,
            nodes: by_node.into_iter().collect(),
            segments,
            segment_body,
            body,
            several,
        }
    }

    /// Whether any contact can act: a ground, walls, or two bodies or more.
    pub fn active(&self) -> bool {
        self.ground.is_some() || self.walls.is_some() || self.several
    }

    /// `p` moved onto the ground and between the walls where it lies beyond them.
    pub fn clamp(&self, mut p: Point) -> Point {
        if let Some(g) = self.ground {
            p.y = p.y.min(g);
        }
        if let Some((l, r)) = self.walls {
            p.x = p.x.clamp(l, r);
        }
        p
    }

    /// The contacts at `x`, in a fixed order (ground and walls by node, then bodies by node).
    pub fn touches(&self, x: &[Point]) -> Vec<Touch> {
        let mut out = Vec::new();
        let k = self.stiffness;
        for (n, p) in x.iter().enumerate() {
            let mut push = |normal: Vec2, depth: f64| {
                out.push(Touch {
                    node: n as u32,
                    on: None,
                    normal,
                    force: k * depth,
                })
            };
            if let Some(g) = self.ground {
                if p.y > g {
                    push(Vec2::new(0.0, -1.0), p.y - g);
                }
            }
            if let Some((l, r)) = self.walls {
                if p.x < l {
                    push(Vec2::new(1.0, 0.0), l - p.x);
                }
                if p.x > r {
                    push(Vec2::new(-1.0, 0.0), p.x - r);
                }
            }
        }
        if self.several {
            out.extend(self.inside(x));
        }
        out
    }

    /// The penalty energy at `x`; its gradient added into `grad`.
    pub fn energy_gradient(&self, x: &[Point], grad: &mut [Vec2]) -> f64 {
        let k = self.stiffness;
        let mut e = 0.0;
        for (n, p) in x.iter().enumerate() {
            if let Some(g) = self.ground {
                if p.y > g {
                    let d = p.y - g;
                    e += 0.5 * k * d * d;
                    grad[n].y += k * d;
                }
            }
            if let Some((l, r)) = self.walls {
                if p.x < l {
                    let d = l - p.x;
                    e += 0.5 * k * d * d;
                    grad[n].x -= k * d;
                } else if p.x > r {
                    let d = p.x - r;
                    e += 0.5 * k * d * d;
                    grad[n].x += k * d;
                }
            }
        }
        if self.several {
            for t in self.inside(x) {
                let d = t.force / k;
                e += 0.5 * k * d * d;
                // ∂/∂p of ½k|p − q|² is k(p − q) = −force·normal; the segment takes the rest.
                let f = t.normal * t.force;
                let n = t.node as usize;
                grad[n] = grad[n] - f;
                if let Some((a, b, w)) = t.on {
                    grad[a as usize] = grad[a as usize] + f * (1.0 - w);
                    grad[b as usize] = grad[b as usize] + f * w;
                }
            }
        }
        e
    }

    /// Boundary nodes inside another body: each with the nearest point of that body's
    /// boundary within `reach`.
    fn inside(&self, x: &[Point]) -> Vec<Touch> {
        let cell = self.reach.max(1e-12);
        let key = |p: Point| ((p.x / cell).floor() as i64, (p.y / cell).floor() as i64);
        // Segments by the cells their boxes cover, sorted for lookup.
        let mut grid: Vec<((i64, i64), u32)> = Vec::with_capacity(2 * self.segments.len());
        for (s, [a, b]) in self.segments.iter().enumerate() {
            let (p, q) = (x[*a as usize], x[*b as usize]);
            let (lo, hi) = (
                key(Point::new(p.x.min(q.x), p.y.min(q.y))),
                key(Point::new(p.x.max(q.x), p.y.max(q.y))),
            );
            for i in lo.0..=hi.0 {
                for j in lo.1..=hi.1 {
                    grid.push(((i, j), s as u32));
                }
            }
        }
        grid.sort_unstable();
        let outward = |s: u32| {
            let [a, b] = self.segments[s as usize];
            let d = x[b as usize] - x[a as usize];
            let l = d.length().max(1e-300);
            Vec2::new(d.y / l, -d.x / l)
        };
        self.nodes
            .par_iter()
            .with_min_len(64)
            .filter_map(|&(n, _)| {
                let p = x[n as usize];
                let own = self.body[n as usize];
                let c = key(p);
                let mut best: Option<(f64, u32, f64, Point)> = None;
                for i in c.0 - 1..=c.0 + 1 {
                    for j in c.1 - 1..=c.1 + 1 {
                        let start = grid.partition_point(|e| e.0 < (i, j));
                        for &(kk, s) in &grid[start..] {
                            if kk != (i, j) {
                                break;
                            }
                            if self.segment_body[s as usize] == own {
                                continue;
                            }
                            let [a, b] = self.segments[s as usize];
                            let (pa, pb) = (x[a as usize], x[b as usize]);
                            let t = p.segment_fraction(pa, pb).clamp(0.0, 1.0);
                            let q = pa.lerp(pb, t);
                            let d2 = (p - q).dot(p - q);
                            if d2 <= self.reach * self.reach
                                && best.is_none_or(|(bd, bs, _, _)| d2 < bd || (d2 == bd && s < bs))
                            {
                                best = Some((d2, s, t, q));
                            }
                        }
                    }
                }
                let (d2, s, t, q) = best?;
                // The pseudo-normal of the nearest feature: the segment's, or at an end the
                // sum of the normals of the segments meeting there.
                let [a, b] = self.segments[s as usize];
                let normal = if t <= 0.0 || t >= 1.0 {
                    let end = if t <= 0.0 { a } else { b };
                    let at = self
                        .nodes
                        .binary_search_by_key(&end, |e| e.0)
                        .map(|k| self.nodes[k].1)
                        .unwrap_or([s, NONE]);
                    at.iter()
                        .filter(|&&m| m != NONE)
                        .fold(Vec2::new(0.0, 0.0), |acc, &m| acc + outward(m))
                } else {
                    outward(s)
                };
                let away = p - q;
                if away.dot(normal) >= 0.0 || d2 == 0.0 {
                    return None;
                }
                let d = d2.sqrt();
                Some(Touch {
                    node: n,
                    on: Some((a, b, t)),
                    normal: away * (-1.0 / d),
                    force: self.stiffness * d,
                })
            })
            .collect()
    }

    /// Coulomb friction after a step of `h` seconds: `x`, `v` and `a` the step's result,
    /// `inv_mass` by node (0: fixed). A contact whose relative tangential velocity the impulse
    /// μ·N·h can stop sticks: that velocity goes (and, against the ground or a wall, the node's
    /// tangential acceleration); others lose the impulse. Positions move by h/2 times the
    /// velocity change, as the step that made them (xₙ₊₁ = xₙ + h(vₙ + vₙ₊₁)/2) would have.
    pub fn friction(
        &self,
        x: &mut [Point],
        v: &mut [Vec2],
        a: &mut [Vec2],
        inv_mass: &[f64],
        h: f64,
    ) {
        if self.friction <= 0.0 {
            return;
        }
        for t in self.touches(x) {
            let n = t.node as usize;
            let tangent = Vec2::new(-t.normal.y, t.normal.x);
            // The relative tangential velocity and the inverse effective mass along it.
            let (vr, w) = match t.on {
                None => (v[n].dot(tangent), inv_mass[n]),
                Some((p, q, s)) => {
                    let (p, q) = (p as usize, q as usize);
                    let vq = v[p] * (1.0 - s) + v[q] * s;
                    let w = inv_mass[n] + (1.0 - s) * (1.0 - s) * inv_mass[p] + s * s * inv_mass[q];
                    ((v[n] - vq).dot(tangent), w)
                }
            };
            if w == 0.0 || vr == 0.0 {
                continue;
            }
            let most = self.friction * t.force * h;
            let stick = vr.abs() <= most * w;
            let impulse = if stick { -vr / w } else { -most * vr.signum() };
            let mut kick = |k: usize, share: f64| {
                let dv = tangent * (impulse * share * inv_mass[k]);
                v[k] = v[k] + dv;
                x[k] += dv * (0.5 * h);
            };
            kick(n, 1.0);
            match t.on {
                Some((p, q, s)) => {
                    kick(p as usize, -(1.0 - s));
                    kick(q as usize, -s);
                }
                None if stick => {
                    let along = a[n].dot(tangent);
                    a[n] = a[n] - tangent * along;
                }
                None => {}
            }
        }
    }
}
