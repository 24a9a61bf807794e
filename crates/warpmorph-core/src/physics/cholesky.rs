//! A sparse Cholesky factor (faer's, on one thread whatever the pool: a sparse solve on two
//! threads can be many times slower than on one), made from compressed columns built in order
//! (no triplet sort). faer chooses between its simplicial and supernodal factorizations; on the
//! 10 000-vertex bench mesh forcing the supernodal one factors 16 % faster but solves 45 %
//! slower (`physics_1t/factor_10k` 22 against 26 ms, `iteration_10k` 2.1 against 1.45 ms, same
//! runs), and a rubber pose solves a dozen times per factorization, so the choice stays faer's.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LltRef, SymbolicCholesky,
    SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMat, SparseColMatRef, SymbolicSparseColMatRef, Triplet};
use faer::{Conj, MatMut, Par, Side};

/// L Lᵀ of a symmetric positive definite matrix.
pub(crate) struct Cholesky {
    symbolic: SymbolicCholesky<usize>,
    values: Vec<f64>,
}

impl std::fmt::Debug for Cholesky {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "Cholesky({} x {})",
            self.symbolic.nrows(),
            self.symbolic.nrows()
        )
    }
}

impl Cholesky {
    /// The factor of the `n` x `n` matrix whose lower triangle holds `lower` (row ≥ column;
    /// duplicates are summed), or `None` when it is not positive definite.
    pub(crate) fn new(n: usize, lower: &[Triplet<usize, usize, f64>]) -> Option<Cholesky> {
        let a = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, lower).ok()?;
        Cholesky::of(a.as_ref())
    }

    /// The factor of the `n` x `n` matrix given by its lower triangle in compressed columns:
    /// column j's rows `row_idx[col_ptr[j]..col_ptr[j + 1]]` (increasing, from j) and `values`.
    pub(crate) fn from_lower(
        n: usize,
        col_ptr: &[usize],
        row_idx: &[usize],
        values: &[f64],
    ) -> Option<Cholesky> {
        let symbolic = SymbolicSparseColMatRef::new_checked(n, n, col_ptr, None, row_idx);
        Cholesky::of(SparseColMatRef::new(symbolic, values))
    }

    fn of(a: SparseColMatRef<'_, usize, f64>) -> Option<Cholesky> {
        let params = CholeskySymbolicParams {
            supernodal_flop_ratio_threshold: SupernodalThreshold::AUTO,
            ..Default::default()
        };
        let symbolic =
            factorize_symbolic_cholesky(a.symbolic(), Side::Lower, SymmetricOrdering::Amd, params)
                .ok()?;
        let mut values = vec![0.0; symbolic.len_val()];
        let scratch = symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default());
        let mut mem = MemBuffer::try_new(scratch).ok()?;
        symbolic
            .factorize_numeric_llt(
                &mut values,
                a,
                Side::Lower,
                Default::default(),
                Par::Seq,
                MemStack::new(&mut mem),
                Default::default(),
            )
            .ok()?;
        Some(Cholesky { symbolic, values })
    }

    /// Solves A x = rhs in place (any number of columns), on one thread.
    pub(crate) fn solve_in_place(&self, rhs: MatMut<'_, f64>) {
        let scratch = self
            .symbolic
            .solve_in_place_scratch::<f64>(rhs.ncols(), Par::Seq);
        let mut mem = MemBuffer::new(scratch);
        LltRef::new(&self.symbolic, &self.values).solve_in_place_with_conj(
            Conj::No,
            rhs,
            Par::Seq,
            MemStack::new(&mut mem),
        );
    }
}

/// Solves `a · X = b` for a small dense symmetric positive definite `a` (faer's Cholesky, on
/// one thread), `b` replaced by X. `None` when `a` is not positive definite or a pivot L_ii²
/// falls to `min_pivot` times a's largest diagonal entry or below (a fit too poorly
/// conditioned to trust), or X is not finite.
pub(crate) fn dense_spd_solve(
    mut a: faer::Mat<f64>,
    b: &mut faer::Mat<f64>,
    min_pivot: f64,
) -> Option<()> {
    use faer::linalg::cholesky::llt;
    use faer::reborrow::{Reborrow, ReborrowMut};
    let n = a.nrows();
    let scale = (0..n).map(|i| a[(i, i)]).fold(0.0f64, f64::max);
    let par = Par::Seq;
    let mut mem = MemBuffer::new(
        llt::factor::cholesky_in_place_scratch::<f64>(n, par, Default::default())
            .or(llt::solve::solve_in_place_scratch::<f64>(n, b.ncols(), par)),
    );
    llt::factor::cholesky_in_place(
        a.as_mut(),
        Default::default(),
        par,
        MemStack::new(&mut mem),
        Default::default(),
    )
    .ok()?;
    if (0..n).any(|i| a[(i, i)] * a[(i, i)] <= min_pivot * scale) {
        return None;
    }
    llt::solve::solve_in_place(
        a.as_ref().rb(),
        b.as_mut().rb_mut(),
        par,
        MemStack::new(&mut mem),
    );
    let finite = (0..b.nrows()).all(|i| (0..b.ncols()).all(|j| b[(i, j)].is_finite()));
    finite.then_some(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_small_system_is_solved_and_an_indefinite_one_refused() {
        // The 1D Laplacian plus the identity, n = 50: solve for a known x.
        let n = 50;
        let mut t = Vec::new();
        for i in 0..n {
            t.push(Triplet::new(i, i, 3.0));
            if i + 1 < n {
                t.push(Triplet::new(i + 1, i, -1.0));
            }
        }
        let c = Cholesky::new(n, &t).unwrap();
        // The same matrix in compressed columns.
        let col_ptr: Vec<usize> = (0..=n).map(|j| (2 * j).min(2 * n - 1)).collect();
        let row_idx: Vec<usize> = (0..n).flat_map(|j| [j, j + 1]).take(2 * n - 1).collect();
        let values: Vec<f64> = (0..2 * n - 1)
            .map(|k| if k % 2 == 0 { 3.0 } else { -1.0 })
            .collect();
        let d = Cholesky::from_lower(n, &col_ptr, &row_idx, &values).unwrap();
        assert_eq!(c.values, d.values);
        let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
        let mut b = faer::Mat::<f64>::zeros(n, 1);
        for i in 0..n {
            let left = if i > 0 { x[i - 1] } else { 0.0 };
            let right = if i + 1 < n { x[i + 1] } else { 0.0 };
            b[(i, 0)] = 3.0 * x[i] - left - right;
        }
        c.solve_in_place(b.as_mut());
        for i in 0..n {
            assert!((b[(i, 0)] - x[i]).abs() < 1e-12);
        }
        let bad = [
            Triplet::new(0, 0, 1.0),
            Triplet::new(1, 0, 2.0),
            Triplet::new(1, 1, 1.0),
        ];
        assert!(Cholesky::new(2, &bad).is_none());
    }
}
