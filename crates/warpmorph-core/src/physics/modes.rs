//! The lowest natural frequency of the bodies at rest (the smallest ω² of K₀ v = ω² M v over
//! the free nodes, rigid motions of unpinned bodies excluded), by shifted inverse iteration on
//! one factor of the rest stiffness. It sets the default substep count: a step resolves the
//! slowest mode well when ω₁h ≤ 0.4 (the trapezoidal rule then lengthens its period by
//! (ω₁h)²/12 ≈ 1.3 %).

use super::fem::Fem;
use super::precond::Precond;
use crate::geom::{Point, Vec2};

/// ω₁ (radians per second), or None when there is nothing elastic to move.
pub(crate) fn lowest_frequency(
    fem: &Fem,
    fixed: &[bool],
    body: &[u32],
    bodies: usize,
) -> Option<f64> {
    let n = fem.rest.len();
    // A shift far below the stiffest local mode keeps free bodies' factor definite.
    let mut diag = vec![0.0; n];
    for (k, e) in fem.elements.iter().enumerate() {
        for qp in &fem.quad[k] {
            for (&i, g) in e.iter().zip(&qp.grad) {
                diag[i as usize] += qp.weight * g.dot(*g);
            }
        }
    }
    let stiffest = (0..n)
        .filter(|&k| !fixed[k])
        .map(|k| (fem.energy.mu + fem.energy.lam) * diag[k] / fem.mass[k])
        .fold(0.0, f64::max);
    if stiffest <= 0.0 {
        return None;
    }
    let shift = 1e-7 * stiffest;
    let pre = Precond::new(fem, fixed, shift, 1.0)?;
    let turn = vec![(1.0, 0.0); n];
    let rigid = rigid_modes(fem, fixed, body, bodies);
    let project = |v: &mut [Vec2]| {
        for r in &rigid {
            let c: f64 = (0..n).map(|k| fem.mass[k] * r[k].dot(v[k])).sum();
            for k in 0..n {
                v[k] = v[k] - r[k] * c;
            }
        }
    };
    let (x0, x1) = fem
        .rest
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |a, p| {
            (a.0.min(p.x), a.1.max(p.x))
        });
    let span = (x1 - x0).max(1e-12);
    let mut v: Vec<Vec2> = (0..n)
        .map(|k| {
            if fixed[k] {
                return Vec2::new(0.0, 0.0);
            }
            let s = (fem.rest[k].x - x0) / span;
            Vec2::new(0.3 * (3.0 * s).sin(), s * s + 0.1)
        })
        .collect();
    project(&mut v);
    let mut omega2 = f64::NAN;
    for _ in 0..60 {
        let mv: Vec<Vec2> = (0..n).map(|k| v[k] * fem.mass[k]).collect();
        let mut w = vec![Vec2::new(0.0, 0.0); n];
        pre.apply(&mv, &mut w, &turn);
        project(&mut w);
        let mut kw = vec![Vec2::new(0.0, 0.0); n];
        fem.hessian_times(&fem.rest, &w, &mut kw);
        let wkw: f64 = (0..n).filter(|&k| !fixed[k]).map(|k| w[k].dot(kw[k])).sum();
        let wmw: f64 = (0..n).map(|k| fem.mass[k] * w[k].dot(w[k])).sum();
        if wmw.is_nan() || wmw <= 0.0 {
            return None;
        }
        let next = wkw / wmw;
        let norm = wmw.sqrt();
        v = w.iter().map(|q| *q * (1.0 / norm)).collect();
        let done = (next - omega2).abs() <= 1e-5 * next.abs();
        omega2 = next;
        if done {
            break;
        }
    }
    (omega2 > 0.0).then(|| omega2.sqrt())
}

/// The rigid motions (two translations and the turn about the centre of mass) of every body
/// with no fixed node, M-orthonormal.
fn rigid_modes(fem: &Fem, fixed: &[bool], body: &[u32], bodies: usize) -> Vec<Vec<Vec2>> {
    let n = fem.rest.len();
    let mut held = vec![false; bodies];
    for k in 0..n {
        held[body[k] as usize] |= fixed[k];
    }
    let mut out: Vec<Vec<Vec2>> = Vec::new();
    for b in (0..bodies as u32).filter(|&b| !held[b as usize]) {
        let (mut m, mut cx, mut cy) = (0.0, 0.0, 0.0);
        for k in (0..n).filter(|&k| body[k] == b) {
            m += fem.mass[k];
            cx += fem.mass[k] * fem.rest[k].x;
            cy += fem.mass[k] * fem.rest[k].y;
        }
        if m <= 0.0 {
            continue;
        }
        let (cx, cy) = (cx / m, cy / m);
        let zero = Vec2::new(0.0, 0.0);
        let mode = |f: &dyn Fn(Point) -> Vec2| -> Vec<Vec2> {
            (0..n)
                .map(|k| if body[k] == b { f(fem.rest[k]) } else { zero })
                .collect()
        };
        let candidates = [
            mode(&|_| Vec2::new(1.0, 0.0)),
            mode(&|_| Vec2::new(0.0, 1.0)),
            mode(&|p| Vec2::new(-(p.y - cy), p.x - cx)),
        ];
        for mut r in candidates {
            for q in &out {
                let c: f64 = (0..n).map(|k| fem.mass[k] * q[k].dot(r[k])).sum();
                for k in 0..n {
                    r[k] = r[k] - q[k] * c;
                }
            }
            let norm: f64 = (0..n)
                .map(|k| fem.mass[k] * r[k].dot(r[k]))
                .sum::<f64>()
                .sqrt();
            if norm > 0.0 {
                out.push(r.iter().map(|v| *v * (1.0 / norm)).collect());
            }
        }
    }
    out
}
