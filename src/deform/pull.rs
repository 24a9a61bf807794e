//! Picking and pulling: a seed vertex is displaced by D, and a vertex i steps away moves by
//! S(i)·D with S(i) = 1 - (i/(n+1))^k (range n, k >= 0: k = 1 linear, k > 1 more elastic);
//! vertices farther than n steps stay. Steps are graph distance along the edges of a shape or the
//! rings of an image mesh; the Euclidean variant uses S(d) = 1 - (d/r)^k for a vertex at distance
//! d < r from the seed (and 0 beyond), so it reaches zero at the radius r.

use crate::geom::{Point, Vec2};
use std::collections::VecDeque;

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
    1.0 - (i as f64 / (n + 1) as f64).powf(k)
}

/// A pull that cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PullError {
    /// k below zero.
    #[error("the falloff power k must be >= 0, got {0}")]
    NegativePower(f64),
    /// No vertex to pull.
    #[error("there is no vertex to pull")]
    Empty,
}

/// A pick-and-pull: seed, displacement, range and power.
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
        if power.is_nan() || power < 0.0 {
            return Err(PullError::NegativePower(power));
        }
        Ok(Pull {
            at,
            by,
            range: range.max(0.0),
            power,
            euclidean,
        })
    }

    /// The pull a fraction `t` of the way (D scaled by t).
    pub fn at_time(&self, t: f64) -> Pull {
        Pull {
            by: self.by * t,
            ..*self
        }
    }

    /// Displacements of every vertex of a graph (`neighbours[v]` lists v's neighbours).
    pub fn displacements(
        &self,
        vertices: &[Point],
        neighbours: &[Vec<u32>],
    ) -> Result<Vec<Vec2>, PullError> {
        let seed = vertices
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.distance(self.at).total_cmp(&b.1.distance(self.at)))
            .ok_or(PullError::Empty)?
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
