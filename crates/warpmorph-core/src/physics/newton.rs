//! Newton's method for the static equilibrium: each direction from preconditioned conjugate
//! gradients on the Hessian at the iterate (truncated: stopped at a relative residual that
//! shrinks as the gradient does, or at a direction of negative curvature), then a backtracking
//! line search on the energy (Armijo). Large deformations (a soft bar hanging far from its
//! rest shape) converge in tens of iterations where a quasi-Newton method on the rest
//! stiffness takes thousands.

use super::lbfgs::{backtrack, dot, free, residual, Goal, Line, Outcome};
use crate::geom::{Point, Vec2};

/// The Hessian at x (first) times v (third), into the fourth; the second is the gradient at x.
pub(crate) type HessianTimes<'a> = &'a dyn Fn(&[Point], &[Vec2], &[Vec2], &mut [Vec2]);

/// An approximate inverse Hessian at x (first) applied to the second, into the third.
pub(crate) type Precondition<'a> = &'a dyn Fn(&[Point], &[Vec2], &mut [Vec2]);

/// What a Newton minimisation needs of its problem.
pub(crate) struct Problem<'a> {
    /// The objective's value at x, its gradient written into the second argument.
    pub objective: &'a mut dyn FnMut(&[Point], &mut [Vec2]) -> f64,
    /// The Hessian's action.
    pub hessian_times: HessianTimes<'a>,
    /// The preconditioner.
    pub precondition: Precondition<'a>,
}

/// Minimises the problem's objective from `x`, in place; nodes with `inv_mass` 0 are fixed.
/// `goal.max_move` and `goal.history` are not used.
pub(crate) fn minimize(x: &mut [Point], p: Problem, inv_mass: &[f64], goal: Goal) -> Outcome {
    let n = x.len();
    let zero = Vec2::new(0.0, 0.0);
    let mut g = vec![zero; n];
    let mut f = (p.objective)(x, &mut g);
    free(&mut g, inv_mass);
    let mut out = Outcome {
        evaluations: 1,
        residual: residual(&g, inv_mass),
        ..Outcome::default()
    };
    let (mut d, mut r, mut z, mut dir, mut hp) = (
        vec![zero; n],
        vec![zero; n],
        vec![zero; n],
        vec![zero; n],
        vec![zero; n],
    );
    let mut trial = x.to_vec();
    let mut gt = vec![zero; n];
    while out.residual > goal.tolerance && out.iterations < goal.max_iterations {
        out.iterations += 1;
        // Truncated PCG on H d = −g.
        d.fill(zero);
        for (ri, gi) in r.iter_mut().zip(&g) {
            *ri = -*gi;
        }
        let g_norm = dot(&g, &g).sqrt();
        let eta = (g_norm / (1.0 + g_norm)).sqrt().min(0.5) * g_norm;
        (p.precondition)(x, &r, &mut z);
        free(&mut z, inv_mass);
        dir.copy_from_slice(&z);
        let mut rz = dot(&r, &z);
        for cg in 0..250 {
            (p.hessian_times)(x, &g, &dir, &mut hp);
            free(&mut hp, inv_mass);
            let curvature = dot(&dir, &hp);
            if curvature.is_nan() || curvature <= 0.0 {
                if cg == 0 {
                    d.copy_from_slice(&z);
                }
                break;
            }
            let a = rz / curvature;
            for ((di, ri), (pi, hi)) in d.iter_mut().zip(r.iter_mut()).zip(dir.iter().zip(&hp)) {
                *di = *di + *pi * a;
                *ri = *ri - *hi * a;
            }
            if dot(&r, &r).sqrt() <= eta {
                break;
            }
            (p.precondition)(x, &r, &mut z);
            free(&mut z, inv_mass);
            let next = dot(&r, &z);
            let b = next / rz;
            rz = next;
            for (pi, zi) in dir.iter_mut().zip(&z) {
                *pi = *zi + *pi * b;
            }
        }
        let mut slope = dot(&g, &d);
        if slope.is_nan() || slope >= 0.0 {
            // Not a descent direction: the preconditioned gradient.
            for (ri, gi) in r.iter_mut().zip(&g) {
                *ri = -*gi;
            }
            (p.precondition)(x, &r, &mut d);
            free(&mut d, inv_mass);
            slope = dot(&g, &d);
            if slope.is_nan() || slope >= 0.0 {
                break;
            }
        }
        let line = Line {
            x: &*x,
            d: &d,
            f,
            slope,
            residual: out.residual,
        };
        let (found, evaluations) = backtrack(
            p.objective,
            &line,
            1.0,
            inv_mass,
            &goal,
            (&mut trial, &mut gt),
        );
        out.evaluations += evaluations;
        let Some(ft) = found else {
            break;
        };
        x.copy_from_slice(&trial);
        std::mem::swap(&mut g, &mut gt);
        f = ft;
        out.residual = residual(&g, inv_mass);
    }
    out.converged = out.residual <= goal.tolerance;
    out
}
