//! The initial Hessians of the quasi-Newton solves, factored once: a·M + b·K over the free
//! nodes, with M the lumped masses and K the rest stiffness of the elastic energy (exact for
//! small strains), turned node by node with the material's rotation.

use super::cholesky::Cholesky;
use super::fem::Fem;
use crate::geom::{Point, Vec2};
use faer::sparse::Triplet;

/// A factored a·M + b·K.
pub(crate) struct Precond {
    /// Row of every node among the free ones (u32::MAX: fixed).
    row: Vec<u32>,
    free: usize,
    llt: Cholesky,
}

impl std::fmt::Debug for Precond {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Precond({} free nodes)", self.free)
    }
}

/// The rotation (cos, sin) of the material around each node at `x`: the polar part of the sum
/// of the deformation gradients of the elements that meet there (stiffness warping, Müller et
/// al. 2002: the rest stiffness turned node by node follows a body that bends and turns).
pub(crate) fn node_rotations(fem: &Fem, x: &[Point]) -> Vec<(f64, f64)> {
    let fs = fem.deformations(x);
    let mut acc = vec![[0.0f64; 2]; fem.rest.len()];
    for (e, f) in fem.elements.iter().zip(&fs) {
        let (mut a, mut b) = (0.0, 0.0);
        for q in f {
            // The angle of the polar part of F is atan2(F10 − F01, F00 + F11).
            a += q[0] + q[3];
            b += q[2] - q[1];
        }
        for &n in e {
            acc[n as usize][0] += a;
            acc[n as usize][1] += b;
        }
    }
    acc.iter()
        .map(|[a, b]| {
            let r = a.hypot(*b);
            if r > 0.0 {
                (a / r, b / r)
            } else {
                (1.0, 0.0)
            }
        })
        .collect()
}

impl Precond {
    /// a·M + b·K over the nodes with `fixed[n]` false; `None` when it is not positive definite
    /// (b·K alone, a = 0, with a body held by no pin).
    pub fn new(fem: &Fem, fixed: &[bool], a: f64, b: f64) -> Option<Precond> {
        let mut row = vec![u32::MAX; fem.rest.len()];
        let mut free = 0;
        for (k, r) in row.iter_mut().enumerate() {
            if !fixed[k] {
                *r = free;
                free += 1;
            }
        }
        let mut t: Vec<Triplet<usize, usize, f64>> = Vec::new();
        fem.rest_stiffness(&row, b, &mut t);
        for (k, &r) in row.iter().enumerate() {
            if r != u32::MAX {
                let r = r as usize;
                t.push(Triplet::new(2 * r, 2 * r, a * fem.mass[k]));
                t.push(Triplet::new(2 * r + 1, 2 * r + 1, a * fem.mass[k]));
            }
        }
        let llt = Cholesky::new(2 * free as usize, &t)?;
        Some(Precond {
            row,
            free: free as usize,
            llt,
        })
    }

    /// out = (a·M + b·K)⁻¹ g (0 at fixed nodes), K turned by each node's rotation `turn`
    /// (cos, sin; see [`node_rotations`]): R K Rᵀ, R block diagonal.
    pub fn apply(&self, g: &[Vec2], out: &mut [Vec2], turn: &[(f64, f64)]) {
        let mut rhs = faer::Mat::<f64>::zeros(2 * self.free, 1);
        for (k, &r) in self.row.iter().enumerate() {
            if r != u32::MAX {
                // Rᵀ g.
                let (c, s) = turn[k];
                let v = g[k];
                rhs[(2 * r as usize, 0)] = c * v.x + s * v.y;
                rhs[(2 * r as usize + 1, 0)] = -s * v.x + c * v.y;
            }
        }
        self.llt.solve_in_place(rhs.as_mut());
        for (k, &r) in self.row.iter().enumerate() {
            out[k] = if r == u32::MAX {
                Vec2::new(0.0, 0.0)
            } else {
                let (c, s) = turn[k];
                let (x, y) = (rhs[(2 * r as usize, 0)], rhs[(2 * r as usize + 1, 0)]);
                Vec2::new(c * x - s * y, s * x + c * y)
            };
        }
    }
}
