//! Limited-memory BFGS on node positions, with a prefactored initial Hessian (Liu, Bouaziz and
//! Kavan 2017: "Quasi-Newton methods for real-time simulation of hyperelastic materials"), a
//! backtracking line search (Armijo), and a stop on the residual: the largest unbalanced force
//! of a node divided by its mass (an acceleration), not a fixed iteration count.

use crate::geom::{Point, Vec2};
use std::collections::VecDeque;

/// What a minimisation is asked to reach.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Goal {
    /// Stop when every free node's |∂Φ/∂xᵢ| / mᵢ is at most this (m/s²).
    pub tolerance: f64,
    /// Give up after this many iterations (the result is then not converged).
    pub max_iterations: usize,
    /// Pairs (s, y) kept.
    pub history: usize,
    /// The largest distance a node may move in one iteration (metres): contacts are looked
    /// for near the nodes, so a step may not jump over a body.
    pub max_move: f64,
    /// Changes of the objective up to this size are lost in rounding (near the minimum the
    /// line search then asks for a smaller gradient instead of a decrease).
    pub noise: f64,
}

/// How a minimisation went.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Outcome {
    /// Iterations (directions tried).
    pub iterations: usize,
    /// Evaluations of the objective and its gradient.
    pub evaluations: usize,
    /// The residual reached (m/s²).
    pub residual: f64,
    /// Whether it is within the tolerance.
    pub converged: bool,
}

/// Σ a·b.
pub(crate) fn dot(a: &[Vec2], b: &[Vec2]) -> f64 {
    a.iter().zip(b).map(|(p, q)| p.dot(*q)).sum()
}

/// The residual of `g`: the largest |gᵢ| · inv_mass[i].
pub(crate) fn residual(g: &[Vec2], inv_mass: &[f64]) -> f64 {
    g.iter()
        .zip(inv_mass)
        .map(|(v, w)| v.length() * w)
        .fold(0.0, f64::max)
}

/// A line from `x` along `d`, where the objective is `f`, its slope `slope` (negative) and
/// the residual `residual`.
pub(crate) struct Line<'a> {
    pub x: &'a [Point],
    pub d: &'a [Vec2],
    pub f: f64,
    pub slope: f64,
    pub residual: f64,
}

/// Zero at the fixed nodes (`inv_mass` 0).
pub(crate) fn free(g: &mut [Vec2], inv_mass: &[f64]) {
    for (v, w) in g.iter_mut().zip(inv_mass) {
        if *w == 0.0 {
            *v = Vec2::new(0.0, 0.0);
        }
    }
}

/// Backtracking along `line` from `step`, halved up to 30 times: the first point where
/// Armijo's decrease holds or (near convergence, where the change is lost in rounding: within
/// `goal.noise`) the gradient is smaller, written with its gradient into `at`; its objective
/// (None: no such point), and the evaluations spent.
pub(crate) fn backtrack(
    objective: &mut dyn FnMut(&[Point], &mut [Vec2]) -> f64,
    line: &Line,
    mut step: f64,
    inv_mass: &[f64],
    goal: &Goal,
    at: (&mut [Point], &mut [Vec2]),
) -> (Option<f64>, usize) {
    let (trial, gt) = at;
    for k in 0..30 {
        for ((t, p), di) in trial.iter_mut().zip(line.x).zip(line.d) {
            *t = *p + *di * step;
        }
        let ft = objective(trial, gt);
        free(gt, inv_mass);
        let decrease = ft - line.f;
        let flat = decrease.abs() <= goal.noise + 1e-14 * line.f.abs();
        if ft.is_finite()
            && (decrease <= 1e-4 * step * line.slope
                || (flat && residual(gt, inv_mass) < line.residual))
        {
            return (Some(ft), k + 1);
        }
        step *= 0.5;
    }
    (None, 30)
}

/// Minimises `objective` (its value, its gradient written into the second argument) from `x`,
/// in place. Nodes with `inv_mass` 0 are fixed: their gradient is ignored. `precondition(g,
/// out)` applies the inverse of the initial Hessian to `g` (zero at fixed nodes).
pub(crate) fn minimize(
    x: &mut [Point],
    objective: &mut dyn FnMut(&[Point], &mut [Vec2]) -> f64,
    precondition: &dyn Fn(&[Vec2], &mut [Vec2]),
    inv_mass: &[f64],
    goal: Goal,
) -> Outcome {
    let n = x.len();
    let zero = Vec2::new(0.0, 0.0);
    let mut g = vec![zero; n];
    let mut f = objective(x, &mut g);
    free(&mut g, inv_mass);
    let mut out = Outcome {
        evaluations: 1,
        residual: residual(&g, inv_mass),
        ..Outcome::default()
    };
    let mut pairs: VecDeque<(Vec<Vec2>, Vec<Vec2>, f64)> = VecDeque::with_capacity(goal.history);
    let mut d = vec![zero; n];
    let mut q = vec![zero; n];
    let mut trial = x.to_vec();
    let mut gt = vec![zero; n];
    let mut alphas = vec![0.0; goal.history];
    while out.residual > goal.tolerance && out.iterations < goal.max_iterations {
        out.iterations += 1;
        // The two-loop recursion: d = −H·g.
        q.copy_from_slice(&g);
        for (k, (s, y, rho)) in pairs.iter().enumerate().rev() {
            let a = rho * dot(s, &q);
            alphas[k] = a;
            for (qi, yi) in q.iter_mut().zip(y) {
                *qi = *qi - *yi * a;
            }
        }
        precondition(&q, &mut d);
        for (k, (s, y, rho)) in pairs.iter().enumerate() {
            let b = rho * dot(y, &d);
            for (di, si) in d.iter_mut().zip(s) {
                *di = *di + *si * (alphas[k] - b);
            }
        }
        for di in d.iter_mut() {
            *di = -*di;
        }
        free(&mut d, inv_mass);
        let mut slope = dot(&g, &d);
        if slope >= 0.0 {
            // Not a descent direction (a stale pair): start the history again.
            pairs.clear();
            precondition(&g, &mut d);
            for di in d.iter_mut() {
                *di = -*di;
            }
            free(&mut d, inv_mass);
            slope = dot(&g, &d);
            if slope >= 0.0 {
                break;
            }
        }
        let longest = d.iter().map(|v| v.length()).fold(0.0, f64::max);
        let step = if longest > goal.max_move {
            goal.max_move / longest
        } else {
            1.0
        };
        let line = Line {
            x: &*x,
            d: &d,
            f,
            slope,
            residual: out.residual,
        };
        let (found, evaluations) = backtrack(
            objective,
            &line,
            step,
            inv_mass,
            &goal,
            (&mut trial, &mut gt),
        );
        out.evaluations += evaluations;
        let Some(ft) = found else {
            break;
        };
        let s: Vec<Vec2> = trial.iter().zip(x.iter()).map(|(a, b)| *a - *b).collect();
        let y: Vec<Vec2> = gt.iter().zip(&g).map(|(a, b)| *a - *b).collect();
        let sy = dot(&s, &y);
        if sy > 1e-12 * dot(&y, &y).sqrt() * dot(&s, &s).sqrt() {
            if pairs.len() == goal.history {
                pairs.pop_front();
            }
            pairs.push_back((s, y, 1.0 / sy));
        }
        x.copy_from_slice(&trial);
        std::mem::swap(&mut g, &mut gt);
        f = ft;
        out.residual = residual(&g, inv_mass);
    }
    out.converged = out.residual <= goal.tolerance;
    out
}
