//! The cotangent Laplacian of a triangle mesh as spokes (per vertex, its one-ring's edges with
//! their cotangent weights) in compressed rows, and lumped vertex areas. Built from the triangles
//! by a counting sort: no per-vertex allocation (a vector per vertex made this 5 ms of a
//! 10 000-vertex rubber setup).

use crate::geom::Point;

/// Per vertex, its neighbours in increasing order with the cotangent weight of each edge,
/// w_ij = (cot α + cot β) / 2 (α, β: the angles facing the edge).
#[derive(Clone, Debug, PartialEq)]
pub struct Spokes {
    /// Vertex i's spokes are `start[i]..start[i + 1]` of `nbr` and `w`.
    pub start: Vec<u32>,
    /// Neighbours, increasing within each vertex's range.
    pub nbr: Vec<u32>,
    /// Cotangent weights.
    pub w: Vec<f64>,
}

/// cot of the angle at `o` in the triangle (o, a, b) (0 for a degenerate one).
fn cot(o: Point, a: Point, b: Point) -> f64 {
    let (u, v) = (a - o, b - o);
    let cross = u.cross(v).abs();
    if cross <= 1e-300 {
        return 0.0;
    }
    u.dot(v) / cross
}

impl Spokes {
    /// The cotangent spokes of the mesh (`points.len()` vertices).
    pub fn cotangent(points: &[Point], triangles: &[[u32; 3]]) -> Spokes {
        let n = points.len();
        // Every triangle gives each of its vertices two half-edges.
        let mut start = vec![0u32; n + 1];
        for t in triangles {
            for &v in t {
                start[v as usize + 1] += 2;
            }
        }
        for i in 0..n {
            start[i + 1] += start[i];
        }
        let mut cursor: Vec<u32> = start[..n].to_vec();
        let mut entries = vec![(0u32, 0.0f64); start[n] as usize];
        for t in triangles {
            for k in 0..3 {
                let (o, a, b) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
                let c = cot(points[o as usize], points[a as usize], points[b as usize]) / 2.0;
                for (from, to) in [(a, b), (b, a)] {
                    entries[cursor[from as usize] as usize] = (to, c);
                    cursor[from as usize] += 1;
                }
            }
        }
        // Sort each row and sum an edge's two halves (a + b = b + a: the order of equal keys
        // does not change a bit).
        let mut out = Spokes {
            start: Vec::with_capacity(n + 1),
            nbr: Vec::with_capacity(entries.len() / 2 + n),
            w: Vec::with_capacity(entries.len() / 2 + n),
        };
        out.start.push(0);
        for i in 0..n {
            let row = &mut entries[start[i] as usize..start[i + 1] as usize];
            row.sort_unstable_by_key(|e| e.0);
            let first = out.nbr.len();
            for &(j, c) in row.iter() {
                if out.nbr.len() > first && out.nbr.last() == Some(&j) {
                    *out.w.last_mut().unwrap() += c;
                } else {
                    out.nbr.push(j);
                    out.w.push(c);
                }
            }
            out.start.push(out.nbr.len() as u32);
        }
        out
    }

    /// Number of vertices.
    pub fn len(&self) -> usize {
        self.start.len() - 1
    }

    /// The range of vertex `i`'s spokes in `nbr` and `w`.
    #[inline]
    pub fn range(&self, i: usize) -> std::ops::Range<usize> {
        self.start[i] as usize..self.start[i + 1] as usize
    }

    /// Vertex `i`'s spokes: (neighbour, weight).
    pub fn of(&self, i: usize) -> impl Iterator<Item = (u32, f64)> + '_ {
        let r = self.range(i);
        self.nbr[r.clone()]
            .iter()
            .copied()
            .zip(self.w[r].iter().copied())
    }

    /// Row `i` of the Laplacian L (L_ii = Σ w, L_ij = −w), columns increasing, into `row`.
    pub(crate) fn laplacian_row(&self, i: usize, row: &mut Vec<(u32, f64)>) {
        row.clear();
        let r = self.range(i);
        let at = self.nbr[r.clone()].partition_point(|&j| (j as usize) < i);
        let (nbr, w) = (&self.nbr[r.clone()], &self.w[r]);
        let pair = |k: usize| (nbr[k], -w[k]);
        row.extend((0..at).map(pair));
        row.push((i as u32, w.iter().sum()));
        row.extend((at..nbr.len()).map(pair));
    }
}

/// A linear element's area and the (constant) gradients ∇φ of its three vertices' hat
/// functions: the perpendicular of the opposite edge over twice the signed area. `None` for a
/// degenerate triangle.
pub(crate) fn hat_gradients(p: [Point; 3]) -> Option<(f64, [crate::geom::Vec2; 3])> {
    let [a, b, c] = p;
    let d = (b - a).cross(c - a);
    if d.abs() <= 1e-300 {
        return None;
    }
    let grad = |o: Point, q: Point| crate::geom::Vec2::new((o.y - q.y) / d, (q.x - o.x) / d);
    Some((d.abs() / 2.0, [grad(b, c), grad(c, a), grad(a, b)]))
}

/// Lumped vertex areas: a third of each adjacent triangle's.
pub fn lumped_mass(points: &[Point], triangles: &[[u32; 3]]) -> Vec<f64> {
    let mut m = vec![0.0; points.len()];
    for t in triangles {
        let [a, b, c] = t.map(|i| points[i as usize]);
        let area = (b - a).cross(c - a).abs() / 2.0;
        for &i in t {
            m[i as usize] += area / 3.0;
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_spokes_of_a_square_are_its_cotangent_weights() {
        // A unit square cut along its diagonal 0-2: the diagonal faces two right angles
        // (cot 0), each side one 45° angle (cot 1, so w = 1/2).
        let p = [
            Point::new(0.0, 0.0),
            Point::new(1.0, 0.0),
            Point::new(1.0, 1.0),
            Point::new(0.0, 1.0),
        ];
        let s = Spokes::cotangent(&p, &[[0, 1, 2], [0, 2, 3]]);
        assert_eq!(s.len(), 4);
        let row0: Vec<(u32, f64)> = s.of(0).collect();
        assert_eq!(row0.len(), 3);
        assert_eq!(row0[0].0, 1);
        assert!((row0[0].1 - 0.5).abs() < 1e-15);
        assert_eq!(row0[1].0, 2);
        assert!(row0[1].1.abs() < 1e-15);
        assert_eq!(row0[2].0, 3);
        let mut row = Vec::new();
        s.laplacian_row(2, &mut row);
        assert_eq!(row.iter().map(|e| e.0).collect::<Vec<_>>(), [0, 1, 2, 3]);
        assert!((row[2].1 - 1.0).abs() < 1e-15 && (row[1].1 + 0.5).abs() < 1e-15);
        let m = lumped_mass(&p, &[[0, 1, 2], [0, 2, 3]]);
        assert!((m.iter().sum::<f64>() - 1.0).abs() < 1e-15);
    }
}
