//! Picking and pulling: a seed vertex is displaced by D, and a vertex i steps away moves by
//! S(i)·D with S(i) = 1 - (i/(n+1))^k (range n, k >= 0: k = 1 linear, k > 1 more elastic);
//! vertices farther than n steps stay. Steps are graph distance along the edges of a shape or the
//! rings of an image mesh; the Euclidean variant uses S(d) = 1 - (d/r)^k for a vertex at distance
//! d < r from the seed (and 0 beyond), so it reaches zero at the radius r.
//!
//! A pull acts on a vertex graph ([`Map::apply_vertices`]); a lone point (with no graph) is
//! moved as if it were a vertex of an image mesh with nodes [`RING_SPACING`] pixels apart around
//! the pick: ring i is the square of half-side i·spacing.

use crate::geom::{Point, Vec2};
use crate::map::{Map, MapError, Timed};
use std::collections::VecDeque;

/// Spacing of the square rings of a pull evaluated at a lone point (the image mesh's node
/// spacing for pulls).
pub const RING_SPACING: f64 = 4.0;

/// The falloff S(i) = 1 - (i/(n+1))^k for i <= n, 0 beyond.
pub fn falloff(i: usize, n: usize, k: f64) -> f64 {
    if i > n {
        return 0.0;
    }
    if k == 0.0 {
        // x^0 = 1 for x > 0: only the seed moves in full (0^0 = 1 by convention gives S(0) = 0,
        // which would leave the seed still; the seed always moves by D).
        return if i == 0 { 1.0 } else { 0.0 };
    }
    1.0 - (i as f64 / (n as f64 + 1.0)).powf(k)
}

/// A pull that cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PullError {
    /// k below zero.
    #[error("the falloff power k must be >= 0, got {}", crate::fmt::Num(*.0))]
    NegativePower(f64),
    /// A number that is not finite.
    #[error("the pull's numbers must be finite")]
    NotFinite,
    /// A range below zero.
    #[error("the range must be 0 or more (0 moves the picked vertex alone), got {}", crate::fmt::Num(*.0))]
    NegativeRange(f64),
}

/// A pick-and-pull: seed, displacement, range and power.
///
/// ```
/// use warpmorph_core::{Map, Point, Pull, Vec2};
/// let pull = Pull::new(Point::new(8.0, 8.0), Vec2::new(0.0, -3.0), 4.0, 1.0, true).unwrap();
/// assert_eq!(pull.apply(Point::new(8.0, 8.0)), Some(Point::new(8.0, 5.0)));
/// assert_eq!(pull.apply(Point::new(30.0, 30.0)), Some(Point::new(30.0, 30.0)));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pull {
    /// The picked point (the nearest vertex is the seed).
    pub at: Point,
    /// Displacement of the seed.
    pub by: Vec2,
    /// Range n (graph steps), or radius in pixels for the Euclidean variant.
    pub range: f64,
    /// Power k >= 0.
    pub power: f64,
    /// Euclidean distance from the seed instead of graph steps.
    pub euclidean: bool,
}

impl Pull {
    /// Checks the parameters.
    pub fn new(
        at: Point,
        by: Vec2,
        range: f64,
        power: f64,
        euclidean: bool,
    ) -> Result<Pull, PullError> {
        if !(at.is_finite() && by.x.is_finite() && by.y.is_finite() && range.is_finite()) {
            return Err(PullError::NotFinite);
        }
        if power.is_nan() || power < 0.0 {
            return Err(PullError::NegativePower(power));
        }
        if range < 0.0 {
            return Err(PullError::NegativeRange(range));
        }
        Ok(Pull {
            at,
            by,
            range,
            power,
            euclidean,
        })
    }

    /// Displacements of every vertex of a graph (`neighbours[v]` lists v's neighbours).
    pub fn displacements(
        &self,
        vertices: &[Point],
        neighbours: &[Vec<u32>],
    ) -> Result<Vec<Vec2>, MapError> {
        let seed = vertices
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.distance(self.at).total_cmp(&b.1.distance(self.at)))
            .ok_or(MapError::NothingToPull)?
            .0;
        let mut out = vec![Vec2::new(0.0, 0.0); vertices.len()];
        if self.euclidean {
            let origin = vertices[seed];
            for (o, v) in out.iter_mut().zip(vertices) {
                let d = v.distance(origin);
                if d < self.range || d == 0.0 {
                    let s = if self.power == 0.0 {
                        (d == 0.0) as u8 as f64
                    } else {
                        1.0 - (d / self.range).powf(self.power)
                    };
                    *o = self.by * s;
                }
            }
            return Ok(out);
        }
        let n = self.range as usize;
        let mut steps = vec![usize::MAX; vertices.len()];
        let mut queue = VecDeque::from([seed]);
        steps[seed] = 0;
        while let Some(v) = queue.pop_front() {
            if steps[v] >= n {
                continue;
            }
            for &w in &neighbours[v] {
                let w = w as usize;
                if steps[w] == usize::MAX {
                    steps[w] = steps[v] + 1;
                    queue.push_back(w);
                }
            }
        }
        for (o, &i) in out.iter_mut().zip(&steps) {
            if i != usize::MAX {
                *o = self.by * falloff(i, n, self.power);
            }
        }
        Ok(out)
    }
}

impl Map for Pull {
    /// A lone point, as a vertex of square rings [`RING_SPACING`] apart around the pick (or by
    /// its distance from the pick, for the Euclidean variant).
    fn apply(&self, p: Point) -> Option<Point> {
        let d = p - self.at;
        let s = if self.euclidean {
            let r = d.length();
            if r == 0.0 {
                1.0
            } else if r < self.range && self.power > 0.0 {
                1.0 - (r / self.range).powf(self.power)
            } else {
                0.0
            }
        } else {
            let ring = (d.x.abs().max(d.y.abs()) / RING_SPACING).round();
            if ring > self.range {
                0.0
            } else {
                falloff(ring as usize, self.range as usize, self.power)
            }
        };
        Some(p + self.by * s)
    }
    fn kind(&self) -> &'static str {
        "pull"
    }
    fn apply_vertices(&self, pts: &mut [Point], neighbours: &[Vec<u32>]) -> Result<(), MapError> {
        let d = self.displacements(pts, neighbours)?;
        pts.iter_mut().zip(d).for_each(|(p, dp)| *p += dp);
        Ok(())
    }
    fn follows_graph(&self) -> bool {
        true
    }
    fn is_identity(&self) -> bool {
        self.by.x == 0.0 && self.by.y == 0.0
    }
}

impl Timed for Pull {
    type Output = Pull;
    /// The pull a fraction `t` of the way (D scaled by t).
    fn at(&self, t: f64) -> Pull {
        Pull {
            by: self.by * t,
            ..*self
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_falloff_matches_the_lecture_at_every_ring() {
        // A chain 0 - 1 - 2 - ... - 9, seed 0, range 4, k = 2.
        let verts: Vec<Point> = (0..10).map(|i| Point::new(i as f64, 0.0)).collect();
        let nb: Vec<Vec<u32>> = (0..10u32)
            .map(|i| {
                [i.checked_sub(1), (i < 9).then_some(i + 1)]
                    .into_iter()
                    .flatten()
                    .collect()
            })
            .collect();
        let p = Pull::new(Point::new(0.2, 0.0), Vec2::new(0.0, 10.0), 4.0, 2.0, false).unwrap();
        let d = p.displacements(&verts, &nb).unwrap();
        for (i, di) in d.iter().enumerate() {
            let want = if i <= 4 {
                10.0 * (1.0 - (i as f64 / 5.0).powi(2))
            } else {
                0.0
            };
            assert!((di.y - want).abs() < 1e-12, "ring {i}: {} vs {want}", di.y);
        }
        assert_eq!(falloff(3, 4, 1.0), 1.0 - 3.0 / 5.0);
        assert!(Pull::new(Point::new(0.0, 0.0), Vec2::new(1.0, 0.0), 3.0, -1.0, false).is_err());
    }
}
