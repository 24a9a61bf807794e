//! Quadratic (6-node) triangles over a body mesh: the elastic energy, its gradient and its
//! Hessian's action, lumped masses, and the sparse rest stiffness, in SI units.
//!
//! Each triangle of the body mesh is a P2 element: its three corners (the mesh's vertices) and
//! a node at the middle of each edge (shared by the two triangles of the edge). Quadratic
//! elements bend without locking: a cantilever two elements deep deflects within a percent of
//! beam theory, where linear triangles need ten times as many elements to come close. The
//! energy is integrated with the 3-point rule (exact for the gradients' products); masses are
//! lumped by HRZ scaling of the consistent mass (corners 1/19, edge nodes 16/57 of a triangle's
//! mass), so the corner nodes carry mass too.

use super::material::{Energy, M2};
use crate::geom::{Point, Vec2};
use faer::sparse::Triplet;
use rayon::prelude::*;

/// One quadrature point of an element: the rest gradients of its six shape functions and the
/// rest area it stands for.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Qp {
    pub grad: [Vec2; 6],
    pub weight: f64,
}

/// The P2 discretization of a body mesh.
#[derive(Clone, Debug)]
pub(crate) struct Fem {
    /// Rest positions, metres: the mesh's vertices (in order), then one node per edge.
    pub rest: Vec<Point>,
    /// Elements: corners c0, c1, c2 then the edge nodes of (c0 c1), (c1 c2), (c2 c0).
    pub elements: Vec<[u32; 6]>,
    /// The three quadrature points of every element.
    pub quad: Vec<[Qp; 3]>,
    /// Lumped mass of every node, kg.
    pub mass: Vec<f64>,
    /// The energy's constants.
    pub energy: Energy,
    /// Per element and quadrature point, the inverse of the plastic deformation (identity while
    /// the material is elastic): the elastic part of F is F · Fp⁻¹.
    pub plastic: Vec<[M2; 3]>,
}

/// Barycentric coordinates of the 3-point rule (degree 2).
const QP: [[f64; 3]; 3] = [
    [2.0 / 3.0, 1.0 / 6.0, 1.0 / 6.0],
    [1.0 / 6.0, 2.0 / 3.0, 1.0 / 6.0],
    [1.0 / 6.0, 1.0 / 6.0, 2.0 / 3.0],
];

const IDENTITY: M2 = [1.0, 0.0, 0.0, 1.0];

/// F = Σ x_i ⊗ ∇N_i over an element's nodes.
#[inline]
fn deformation(x: &[Point], e: &[u32; 6], q: &Qp) -> M2 {
    nodal_gradient(e, q, |n| x[n].to_vec2())
}

/// Σ v_i ⊗ ∇N_i over an element's nodes, of the nodal vectors `v(node)`: the gradient of a
/// displacement, a velocity or positions at a quadrature point.
#[inline]
fn nodal_gradient(e: &[u32; 6], q: &Qp, v: impl Fn(usize) -> Vec2) -> M2 {
    let mut f = [0.0; 4];
    for (&n, g) in e.iter().zip(&q.grad) {
        let p = v(n as usize);
        f[0] += p.x * g.x;
        f[1] += p.x * g.y;
        f[2] += p.y * g.x;
        f[3] += p.y * g.y;
    }
    f
}

/// a · b for 2 x 2 matrices.
#[inline]
fn mul(a: &M2, b: &M2) -> M2 {
    [
        a[0] * b[0] + a[1] * b[2],
        a[0] * b[1] + a[1] * b[3],
        a[2] * b[0] + a[3] * b[2],
        a[2] * b[1] + a[3] * b[3],
    ]
}

/// a · bᵀ.
#[inline]
fn mul_t(a: &M2, b: &M2) -> M2 {
    [
        a[0] * b[0] + a[1] * b[1],
        a[0] * b[2] + a[1] * b[3],
        a[2] * b[0] + a[3] * b[1],
        a[2] * b[2] + a[3] * b[3],
    ]
}

impl Fem {
    /// The discretization of the triangles `triangles` over `points` (metres; counter-clockwise
    /// on screen, positive signed area in y-down coordinates) in a material of constants
    /// `energy` and mass per area `areal_density` (kg/m²).
    pub fn new(
        points: &[Point],
        triangles: &[[u32; 3]],
        energy: Energy,
        areal_density: f64,
    ) -> Fem {
        let mut rest = points.to_vec();
        let mut edge: std::collections::HashMap<(u32, u32), u32> = Default::default();
        let mut elements = Vec::with_capacity(triangles.len());
        for t in triangles {
            let mut mid = [0u32; 3];
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                let key = (a.min(b), a.max(b));
                mid[k] = *edge.entry(key).or_insert_with(|| {
                    rest.push(points[a as usize].midpoint(points[b as usize]));
                    (rest.len() - 1) as u32
                });
            }
            elements.push([t[0], t[1], t[2], mid[0], mid[1], mid[2]]);
        }
        let mut mass = vec![0.0; rest.len()];
        let quad = elements
            .iter()
            .map(|e| {
                let [a, b, c] = [0, 1, 2].map(|k| points[e[k] as usize]);
                let area2 = (b - a).cross(c - a);
                let m = areal_density * area2.abs() / 2.0;
                for (k, &n) in e.iter().enumerate() {
                    mass[n as usize] += m * if k < 3 { 1.0 / 19.0 } else { 16.0 / 57.0 };
                }
                // ∇L_i = perp of the opposite edge / (2A).
                let gl = [
                    Vec2::new(b.y - c.y, c.x - b.x) * (1.0 / area2),
                    Vec2::new(c.y - a.y, a.x - c.x) * (1.0 / area2),
                    Vec2::new(a.y - b.y, b.x - a.x) * (1.0 / area2),
                ];
                QP.map(|l| {
                    let corner = |i: usize| gl[i] * (4.0 * l[i] - 1.0);
                    let edge = |i: usize, j: usize| (gl[i] * l[j] + gl[j] * l[i]) * 4.0;
                    Qp {
                        grad: [
                            corner(0),
                            corner(1),
                            corner(2),
                            edge(0, 1),
                            edge(1, 2),
                            edge(2, 0),
                        ],
                        weight: area2.abs() / 6.0,
                    }
                })
            })
            .collect();
        Fem {
            plastic: vec![[IDENTITY; 3]; elements.len()],
            rest,
            elements,
            quad,
            mass,
            energy,
        }
    }

    /// The elastic energy at `x` (joules).
    pub fn energy(&self, x: &[Point]) -> f64 {
        let per: Vec<f64> = (0..self.elements.len())
            .into_par_iter()
            .with_min_len(256)
            .map(|k| {
                let e = &self.elements[k];
                (0..3)
                    .map(|q| {
                        let qp = &self.quad[k][q];
                        let f = mul(&deformation(x, e, qp), &self.plastic[k][q]);
                        qp.weight * self.energy.density(&f)
                    })
                    .sum::<f64>()
            })
            .collect();
        per.iter().sum()
    }

    /// The energy at `x` and its gradient, added into `grad` (newtons, one per node).
    pub fn energy_gradient(&self, x: &[Point], grad: &mut [Vec2]) -> f64 {
        let per: Vec<(f64, [Vec2; 6])> = (0..self.elements.len())
            .into_par_iter()
            .with_min_len(256)
            .map(|k| {
                let e = &self.elements[k];
                let mut g = [Vec2::new(0.0, 0.0); 6];
                let mut energy = 0.0;
                for q in 0..3 {
                    let qp = &self.quad[k][q];
                    let fp = &self.plastic[k][q];
                    let f = mul(&deformation(x, e, qp), fp);
                    energy += qp.weight * self.energy.density(&f);
                    // ∂Ψ/∂F of F·Fp⁻¹ is P·Fp⁻ᵀ.
                    let p = mul_t(&self.energy.stress(&f), fp);
                    for (gi, d) in g.iter_mut().zip(&qp.grad) {
                        gi.x += qp.weight * (p[0] * d.x + p[1] * d.y);
                        gi.y += qp.weight * (p[2] * d.x + p[3] * d.y);
                    }
                }
                (energy, g)
            })
            .collect();
        self.gather(&per, grad)
    }

    /// Adds each element's six node vectors into `out` at its nodes, in element order (the
    /// same sums whatever the thread count), and returns the sum of the elements' values.
    fn gather(&self, per: &[(f64, [Vec2; 6])], out: &mut [Vec2]) -> f64 {
        let mut total = 0.0;
        for ((value, g), e) in per.iter().zip(&self.elements) {
            total += value;
            for (&n, gi) in e.iter().zip(g) {
                out[n as usize] = out[n as usize] + *gi;
            }
        }
        total
    }

    /// The action of the energy's Hessian at `x` on `dx`, added into `out`.
    pub fn hessian_times(&self, x: &[Point], dx: &[Vec2], out: &mut [Vec2]) {
        let per: Vec<[Vec2; 6]> = (0..self.elements.len())
            .into_par_iter()
            .with_min_len(256)
            .map(|k| {
                let e = &self.elements[k];
                let mut g = [Vec2::new(0.0, 0.0); 6];
                for q in 0..3 {
                    let qp = &self.quad[k][q];
                    let fp = &self.plastic[k][q];
                    let f = mul(&deformation(x, e, qp), fp);
                    let df = nodal_gradient(e, qp, |n| dx[n]);
                    let dp = mul_t(&self.energy.stress_derivative(&f, &mul(&df, fp)), fp);
                    for (gi, d) in g.iter_mut().zip(&qp.grad) {
                        gi.x += qp.weight * (dp[0] * d.x + dp[1] * d.y);
                        gi.y += qp.weight * (dp[2] * d.x + dp[3] * d.y);
                    }
                }
                g
            })
            .collect();
        let per: Vec<(f64, [Vec2; 6])> = per.into_iter().map(|g| (0.0, g)).collect();
        self.gather(&per, out);
    }

    /// The lower triangle of the rest stiffness (the energy's Hessian at the rest shape), over
    /// the unknowns `2·row[n] + axis` of the nodes with `row[n] != u32::MAX`, scaled by `scale`.
    pub fn rest_stiffness(
        &self,
        row: &[u32],
        scale: f64,
        out: &mut Vec<Triplet<usize, usize, f64>>,
    ) {
        for (k, e) in self.elements.iter().enumerate() {
            for q in 0..3 {
                let qp = &self.quad[k][q];
                for (j, dj) in e.iter().zip(&qp.grad) {
                    let cj = row[*j as usize];
                    if cj == u32::MAX {
                        continue;
                    }
                    for b in 0..2 {
                        // The stress of the unit displacement of node j along axis b.
                        let df = if b == 0 {
                            [dj.x, dj.y, 0.0, 0.0]
                        } else {
                            [0.0, 0.0, dj.x, dj.y]
                        };
                        let dp = self.energy.stress_derivative(&IDENTITY, &df);
                        for (i, di) in e.iter().zip(&qp.grad) {
                            let ci = row[*i as usize];
                            if ci == u32::MAX {
                                continue;
                            }
                            let gx = dp[0] * di.x + dp[1] * di.y;
                            let gy = dp[2] * di.x + dp[3] * di.y;
                            let col = 2 * cj as usize + b;
                            for (a, v) in [gx, gy].into_iter().enumerate() {
                                let r = 2 * ci as usize + a;
                                if r >= col {
                                    out.push(Triplet::new(r, col, scale * qp.weight * v));
                                }
                            }
                        }
                    }
                }
            }
        }
    }

    /// The size of energy changes lost in rounding (joules): 10⁻¹⁴ of (μ + λ') times the
    /// body's area, the scale of the elastic energy's terms.
    pub fn energy_noise(&self) -> f64 {
        let area: f64 = self.quad.iter().flatten().map(|q| q.weight).sum();
        1e-14 * (self.energy.mu + self.energy.lam) * area
    }

    /// The elastic deformation gradients F·Fp⁻¹ at `x`, by element and quadrature point.
    pub fn deformations(&self, x: &[Point]) -> Vec<[M2; 3]> {
        (0..self.elements.len())
            .into_par_iter()
            .with_min_len(256)
            .map(|k| {
                let e = &self.elements[k];
                std::array::from_fn(|q| {
                    mul(&deformation(x, e, &self.quad[k][q]), &self.plastic[k][q])
                })
            })
            .collect()
    }

    /// The stiffness-proportional Rayleigh damping of velocities `v` about the state whose
    /// elastic deformation gradients are `at` ([`Fem::deformations`]): the dissipation
    /// D = ½ β Σ w ε̇ : C₀ : ε̇ of the strain rate ε̇ = sym(Fᵀ Ḟ) (zero for a rigid motion of the
    /// state, so a turning body is not slowed), with C₀ the small-strain elasticity of the
    /// energy (2μ, λ). Returns D; adds ∂D/∂vᵢ into `grad`.
    pub fn viscous(&self, at: &[[M2; 3]], v: &[Vec2], beta: f64, grad: &mut [Vec2]) -> f64 {
        let (mu, lambda) = (self.energy.mu, self.energy.lam - self.energy.mu);
        let per: Vec<(f64, [Vec2; 6])> = (0..self.elements.len())
            .into_par_iter()
            .with_min_len(256)
            .map(|k| {
                let e = &self.elements[k];
                let mut g = [Vec2::new(0.0, 0.0); 6];
                let mut d = 0.0;
                for (q, qp) in self.quad[k].iter().enumerate() {
                    let f = &at[k][q];
                    let fd = mul(&nodal_gradient(e, qp, |n| v[n]), &self.plastic[k][q]);
                    // Fᵀ Ḟ, its symmetric part ε̇ and the stress σ = 2μ ε̇ + λ tr ε̇ I.
                    let a = [
                        f[0] * fd[0] + f[2] * fd[2],
                        f[0] * fd[1] + f[2] * fd[3],
                        f[1] * fd[0] + f[3] * fd[2],
                        f[1] * fd[1] + f[3] * fd[3],
                    ];
                    let off = 0.5 * (a[1] + a[2]);
                    let tr = a[0] + a[3];
                    let s = [
                        2.0 * mu * a[0] + lambda * tr,
                        2.0 * mu * off,
                        2.0 * mu * off,
                        2.0 * mu * a[3] + lambda * tr,
                    ];
                    d += 0.5 * beta * qp.weight * (s[0] * a[0] + 2.0 * s[1] * off + s[3] * a[3]);
                    // ∂D/∂Ḟ = β F σ, then by Fp⁻ᵀ and the shape gradients.
                    let p = mul_t(&mul(f, &s), &self.plastic[k][q]);
                    for (gi, dn) in g.iter_mut().zip(&qp.grad) {
                        gi.x += beta * qp.weight * (p[0] * dn.x + p[1] * dn.y);
                        gi.y += beta * qp.weight * (p[2] * dn.x + p[3] * dn.y);
                    }
                }
                (d, g)
            })
            .collect();
        self.gather(&per, grad)
    }

    /// The triangles that draw the body: each element split into four at its edge nodes, over
    /// every node (corners and edge nodes).
    pub fn drawing_triangles(&self) -> Vec<[u32; 3]> {
        self.elements
            .iter()
            .flat_map(|e| {
                [
                    [e[0], e[3], e[5]],
                    [e[3], e[1], e[4]],
                    [e[5], e[4], e[2]],
                    [e[3], e[4], e[5]],
                ]
            })
            .collect()
    }

    /// The boundary of the body as segments between nodes (each boundary edge of the mesh as
    /// its two halves), interior on the left in y-down coordinates.
    pub fn boundary_segments(&self) -> Vec<[u32; 2]> {
        let mut count: std::collections::HashMap<(u32, u32), u32> = Default::default();
        for e in &self.elements {
            for k in 0..3 {
                let (a, b) = (e[k], e[(k + 1) % 3]);
                *count.entry((a.min(b), a.max(b))).or_default() += 1;
            }
        }
        let mut out = Vec::new();
        for e in &self.elements {
            for k in 0..3 {
                let (a, b, m) = (e[k], e[(k + 1) % 3], e[3 + k]);
                if count[&(a.min(b), a.max(b))] == 1 {
                    out.push([a, m]);
                    out.push([m, b]);
                }
            }
        }
        out
    }

    /// Plastic flow after a step: where the elastic stretch F·Fp⁻¹ exceeds 1 + `yield` along a
    /// principal direction, the excess becomes rest shape (the body stays drawn out: it drips);
    /// compression stays elastic.
    pub fn flow(&mut self, x: &[Point], yield_strain: f64) {
        let limit = 1.0 + yield_strain;
        let (elements, quad, plastic) = (&self.elements, &self.quad, &self.plastic);
        let updates: Vec<(usize, usize, M2)> = (0..elements.len())
            .into_par_iter()
            .with_min_len(256)
            .flat_map_iter(|k| {
                let e = &elements[k];
                (0..3).filter_map(move |q| {
                    let fp = &plastic[k][q];
                    let fe = mul(&deformation(x, e, &quad[k][q]), fp);
                    // Principal stretches of Fe: square roots of the eigenvalues of FeᵀFe.
                    let c = [
                        fe[0] * fe[0] + fe[2] * fe[2],
                        fe[0] * fe[1] + fe[2] * fe[3],
                        fe[1] * fe[1] + fe[3] * fe[3],
                    ];
                    let (tr, dt) = (c[0] + c[2], c[0] * c[2] - c[1] * c[1]);
                    let disc = (tr * tr / 4.0 - dt).max(0.0).sqrt();
                    let s_max = (tr / 2.0 + disc).sqrt();
                    if s_max <= limit {
                        return None;
                    }
                    // The eigenvector of the largest stretch, in rest (material) directions.
                    let l1 = tr / 2.0 + disc;
                    let v = if c[1].abs() > 1e-300 {
                        Vec2::new(l1 - c[2], c[1])
                    } else if c[0] >= c[2] {
                        Vec2::new(1.0, 0.0)
                    } else {
                        Vec2::new(0.0, 1.0)
                    };
                    let v = v * (1.0 / v.length());
                    // Fe' = Fe·(I + (limit/s − 1) v vᵀ) keeps the stretch at the limit along v;
                    // Fp⁻¹ takes the same factor.
                    let k2 = limit / s_max - 1.0;
                    let shrink = [
                        1.0 + k2 * v.x * v.x,
                        k2 * v.x * v.y,
                        k2 * v.x * v.y,
                        1.0 + k2 * v.y * v.y,
                    ];
                    Some((k, q, mul(fp, &shrink)))
                })
            })
            .collect();
        for (k, q, fp) in updates {
            self.plastic[k][q] = fp;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::material::Material;

    fn square() -> (Vec<Point>, Vec<[u32; 3]>) {
        let p = vec![
            Point::new(0.0, 0.0),
            Point::new(1.0, 0.0),
            Point::new(1.0, 1.0),
            Point::new(0.0, 1.0),
        ];
        (p, vec![[0, 1, 2], [0, 2, 3]])
    }

    #[test]
    fn rigid_motions_cost_nothing_and_masses_sum_to_the_body() {
        let (p, t) = square();
        let fem = Fem::new(&p, &t, Material::default().energy_constants(), 2.0);
        assert_eq!(fem.rest.len(), 4 + 5);
        assert!((fem.mass.iter().sum::<f64>() - 2.0).abs() < 1e-12);
        let (s, c) = 0.7f64.sin_cos();
        let moved: Vec<Point> = fem
            .rest
            .iter()
            .map(|q| Point::new(3.0 + c * q.x - s * q.y, -1.0 + s * q.x + c * q.y))
            .collect();
        assert!(fem.energy(&moved).abs() < 1e-6);
        let mut g = vec![Vec2::new(0.0, 0.0); moved.len()];
        fem.energy_gradient(&moved, &mut g);
        assert!(g.iter().all(|v| v.length() < 1e-6), "{g:?}");
    }

    #[test]
    fn the_gradient_and_hessian_are_the_energys_derivatives() {
        let (p, t) = square();
        let fem = Fem::new(&p, &t, Material::default().energy_constants(), 1.0);
        let x: Vec<Point> = fem
            .rest
            .iter()
            .enumerate()
            .map(|(i, q)| Point::new(q.x * 1.1 + 0.01 * i as f64, q.y * 0.95 + 0.02 * q.x))
            .collect();
        let mut g = vec![Vec2::new(0.0, 0.0); x.len()];
        fem.energy_gradient(&x, &mut g);
        let h = 1e-7;
        for n in [0, 3, 5, 8] {
            let mut xp = x.clone();
            xp[n].y += h;
            let mut xm = x.clone();
            xm[n].y -= h;
            let num = (fem.energy(&xp) - fem.energy(&xm)) / (2.0 * h);
            assert!((num - g[n].y).abs() < 1e-4 * g[n].y.abs().max(1.0), "{n}");
        }
        let dx: Vec<Vec2> = (0..x.len())
            .map(|i| Vec2::new(0.3 - 0.1 * i as f64, 0.05 * i as f64))
            .collect();
        let mut hd = vec![Vec2::new(0.0, 0.0); x.len()];
        fem.hessian_times(&x, &dx, &mut hd);
        let shifted = |s: f64| -> Vec<Vec2> {
            let xs: Vec<Point> = x.iter().zip(&dx).map(|(p, d)| *p + *d * s).collect();
            let mut gs = vec![Vec2::new(0.0, 0.0); x.len()];
            fem.energy_gradient(&xs, &mut gs);
            gs
        };
        let (gp, gm) = (shifted(1e-6), shifted(-1e-6));
        for n in 0..x.len() {
            let num = (gp[n] - gm[n]) * (1.0 / 2e-6);
            assert!(
                (num - hd[n]).length() < 1e-3 * hd[n].length().max(1.0),
                "{n}"
            );
        }
    }
}
