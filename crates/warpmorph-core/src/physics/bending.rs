//! The plate's bending energy on linear elements, Gaussian term included:
//!
//! E_bending = ∬ κ [½(V_uu + V_vv)² − (1 − σ)(V_uu V_vv − V_uv²)]
//!           = ∬ κ [½(V_uu² + V_vv²) + σ V_uu V_vv + (1 − σ) V_uv²].
//!
//! A linear element has no second derivatives, so the Hessian is recovered: each vertex gets the
//! gradient g_v of a quadratic fitted by least squares to the values on its one-ring (two-ring
//! at the boundary, where the one-ring is one-sided), and each face the gradient of the linear
//! interpolant of those, H_f = Σ_{v ∈ f} g_v ⊗ ∇φ_v (symmetrised). Then E_bending =
//! Σ_f A_f κ [½(H_uu² + H_vv²) + σ H_uu H_vv + (1 − σ) H_uv²], a quadratic form that is
//! positive semi-definite for −1 ≤ σ ≤ 1, zero on every linear field (so a rigid motion costs
//! nothing) and exact on every quadratic one (the fitted gradients are then exact and linear).
//! A mean of the faces' gradients instead errs by O(h) at the boundary, which puts an O(1) error
//! on the Hessian of the boundary's faces: 10 % of the energy of a 60 x 40 plate meshed at 1.5,
//! where σ acts (its term integrates to the boundary).

use super::laplace::{hat_gradients, Spokes};
use crate::geom::{Point, Vec2};

/// The gradient at vertex `v` of the quadratic fitted by least squares to the values at `v` and
/// its neighbours `nbr`, as coefficients of those values: Σ (w, c_w) with Σ c_w = 0 (`v` itself
/// included). `None` when the neighbours do not fix a quadratic well (fewer than six, or a
/// poorly conditioned fit). Exact for every quadratic field.
fn quadratic_gradient(points: &[Point], v: usize, nbr: &[u32]) -> Option<Vec<(u32, Vec2)>> {
    if nbr.len() < 6 {
        return None;
    }
    let o = points[v];
    let h = nbr
        .iter()
        .map(|&u| points[u as usize].distance(o))
        .fold(0.0f64, f64::max);
    if h <= 0.0 {
        return None;
    }
    // Rows (du, dv, du²/2, du dv, dv²/2) in units of h.
    let row = |u: u32| {
        let d = (points[u as usize] - o) * (1.0 / h);
        [d.x, d.y, d.x * d.x / 2.0, d.x * d.y, d.y * d.y / 2.0]
    };
    let mut ata = [[0.0f64; 5]; 5];
    for &u in nbr {
        let r = row(u);
        for i in 0..5 {
            for j in 0..5 {
                ata[i][j] += r[i] * r[j];
            }
        }
    }
    // (AᵀA)⁻¹'s first two rows (= its first two columns: it is symmetric), by Cholesky.
    let a = faer::Mat::<f64>::from_fn(5, 5, |i, j| ata[i][j]);
    let mut inv = faer::Mat::<f64>::from_fn(5, 2, |i, j| if i == j { 1.0 } else { 0.0 });
    super::cholesky::dense_spd_solve(a, &mut inv, 1e-8)?;
    let mut out = Vec::with_capacity(nbr.len() + 1);
    let mut own = Vec2::new(0.0, 0.0);
    for &u in nbr {
        let r = row(u);
        let (mut gx, mut gy) = (0.0, 0.0);
        for k in 0..5 {
            gx += inv[(k, 0)] * r[k];
            gy += inv[(k, 1)] * r[k];
        }
        // Back from units of h.
        let c = Vec2::new(gx / h, gy / h);
        own = own - c;
        out.push((u, c));
    }
    out.push((v as u32, own));
    Some(out)
}

/// Entries sorted by index with equal indices summed.
fn merged<T: Copy + std::ops::Add<Output = T>>(mut v: Vec<(u32, T)>) -> Vec<(u32, T)> {
    v.sort_unstable_by_key(|e| e.0);
    let mut out: Vec<(u32, T)> = Vec::with_capacity(v.len());
    for (j, x) in v {
        match out.last_mut() {
            Some(last) if last.0 == j => last.1 = last.1 + x,
            _ => out.push((j, x)),
        }
    }
    out
}

/// Adds the bending stiffness K (E_bending = ½ Vᵀ K V for each component of V) to `rows`
/// (row i: entries (column, value), unsorted, duplicates to be summed).
pub(crate) fn add_bending(
    points: &[Point],
    triangles: &[[u32; 3]],
    kappa: f64,
    sigma: f64,
    rows: &mut [Vec<(u32, f64)>],
) {
    let n = points.len();
    let faces: Vec<Option<(f64, [Vec2; 3])>> = triangles
        .iter()
        .map(|t| hat_gradients(t.map(|i| points[i as usize])))
        .collect();
    // g_v = Σ_w c_vw V_w: per vertex, the gradient of a quadratic fitted to its one-ring (its
    // two-ring where the one-ring does not fix one: the boundary, low degree).
    let ring = Spokes::cotangent(points, triangles);
    let mut two = Vec::new();
    let coeff: Vec<Vec<(u32, Vec2)>> = (0..n)
        .map(|v| {
            let one = &ring.nbr[ring.range(v)];
            quadratic_gradient(points, v, one).unwrap_or_else(|| {
                two.clear();
                for &u in one {
                    two.extend_from_slice(&ring.nbr[ring.range(u as usize)]);
                }
                two.extend_from_slice(one);
                two.sort_unstable();
                two.dedup();
                two.retain(|&u| u as usize != v);
                quadratic_gradient(points, v, &two).unwrap_or_default()
            })
        })
        .collect();
    for (t, f) in triangles.iter().zip(&faces) {
        let Some((a, g)) = f else { continue };
        // H_uu, H_vv, H_uv of this face as Σ_w (huu_w, hvv_w, huv_w) V_w.
        let mut h: Vec<(u32, [f64; 3])> = Vec::with_capacity(24);
        for (&v, gv) in t.iter().zip(g) {
            for &(w, c) in &coeff[v as usize] {
                h.push((w, [c.x * gv.x, c.y * gv.y, (c.x * gv.y + c.y * gv.x) / 2.0]));
            }
        }
        let h = merged(
            h.into_iter()
                .map(|(w, x)| (w, Triple(x)))
                .collect::<Vec<_>>(),
        );
        // K += 2 κ A_f Bᵀ Q B with Q = [[½, σ/2, 0], [σ/2, ½, 0], [0, 0, 1 − σ]].
        let s = 2.0 * kappa * a;
        for &(i, Triple(hi)) in &h {
            for &(j, Triple(hj)) in &h {
                let q = 0.5 * (hi[0] * hj[0] + hi[1] * hj[1])
                    + 0.5 * sigma * (hi[0] * hj[1] + hi[1] * hj[0])
                    + (1.0 - sigma) * hi[2] * hj[2];
                rows[i as usize].push((j, s * q));
            }
        }
    }
}

/// Three coefficients added componentwise.
#[derive(Clone, Copy, Debug)]
struct Triple([f64; 3]);

impl std::ops::Add for Triple {
    type Output = Triple;
    fn add(self, o: Triple) -> Triple {
        Triple([self.0[0] + o.0[0], self.0[1] + o.0[1], self.0[2] + o.0[2]])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::BodyMesh;

    /// ½ Vᵀ K V.
    fn energy(rows: &[Vec<(u32, f64)>], v: &[f64]) -> f64 {
        rows.iter()
            .enumerate()
            .map(|(i, r)| {
                r.iter()
                    .map(|&(j, k)| v[i] * k * v[j as usize])
                    .sum::<f64>()
            })
            .sum::<f64>()
            / 2.0
    }

    #[test]
    fn quadratic_fields_bend_as_the_integral_says_and_linear_ones_not_at_all() {
        // A 60 x 40 plate meshed at 1.5: V = a u² + b v² + c uv has the constant Hessian
        // (2a, 2b, c), so E = κ·area·[½(4a² + 4b²) + σ·4ab + (1 − σ)c²]: exactly, as the fitted
        // gradients are exact.
        let sq = vec![
            Point::new(0.0, 0.0),
            Point::new(60.0, 0.0),
            Point::new(60.0, 40.0),
            Point::new(0.0, 40.0),
        ];
        let m = BodyMesh::from_polygons(&[sq], 1.5, &[]).unwrap();
        let n = m.points.len();
        let (kappa, area) = (1.7, 2400.0);
        for sigma in [-0.6, 0.0, 0.3, 0.5] {
            let mut rows = vec![Vec::new(); n];
            add_bending(&m.points, &m.triangles, kappa, sigma, &mut rows);
            let linear: Vec<f64> = m
                .points
                .iter()
                .map(|p| 3.0 * p.x - 2.0 * p.y + 7.0)
                .collect();
            assert!(energy(&rows, &linear).abs() < 1e-9, "a linear field bends");
            for (a, b, c) in [
                (0.01, 0.0, 0.0),
                (0.01, 0.01, 0.0),
                (0.01, -0.01, 0.0),
                (0.0, 0.0, 0.02),
            ] {
                // Centred, so the values stay small.
                let v: Vec<f64> = m
                    .points
                    .iter()
                    .map(|p| {
                        let (u, w) = (p.x - 30.0, p.y - 20.0);
                        a * u * u + b * w * w + c * u * w
                    })
                    .collect();
                let want = kappa
                    * area
                    * (0.5 * (4.0 * a * a + 4.0 * b * b)
                        + sigma * 4.0 * a * b
                        + (1.0 - sigma) * c * c);
                let got = energy(&rows, &v);
                assert!(
                    (got - want).abs() <= 1e-6 * want,
                    "sigma {sigma}, ({a}, {b}, {c}): {got} against {want}"
                );
            }
        }
    }
}
