//! Solving M x = b for the symmetric positive definite inertia matrix M (Property 1)
//! by the square-root-free Cholesky factorization M = L D Lᵀ (L unit lower
//! triangular, D diagonal), in place, for fixed sizes.
//!
//! Why not nalgebra's `Cholesky` (M = L Lᵀ): its factor-and-solve is a chain of n
//! square roots and 3n divisions, each ≈ 15–20 cycles of latency that nothing
//! overlaps — for the rig (n = 2) ≈ 40 ns per call, the largest cost of a
//! right-hand side evaluation. LDLᵀ needs n divisions (the reciprocals of D, reused
//! by both triangular solves) and no square root, with the same numerical
//! behaviour for SPD matrices; M is positive definite exactly when every pivot
//! d_j > 0, which is the test it reports.

use nalgebra::{SMatrix, SVector};

/// Overwrites `b` with M⁻¹ b; `false` (and `b` unspecified) if M is not positive
/// definite (a pivot d_j ≤ 0 or NaN). Reads only the lower triangle of `m`.
pub(crate) fn solve_in_place<const N: usize>(m: &SMatrix<f64, N, N>, b: &mut SVector<f64, N>) -> bool {
    if N == 2 {
        return solve_2x2_in_place(m, b);
    }
    // L below the diagonal (unit diagonal implied), D and 1/D.
    let mut l = SMatrix::<f64, N, N>::zeros();
    let mut d = SVector::<f64, N>::zeros();
    let mut inv_d = SVector::<f64, N>::zeros();
    for j in 0..N {
        // d_j = m_jj − Σ_k l_jk² d_k; l_ij = (m_ij − Σ_k l_ik l_jk d_k) / d_j.
        let mut dj = m[(j, j)];
        for k in 0..j {
            dj -= l[(j, k)] * l[(j, k)] * d[k];
        }
        if dj.is_nan() || dj <= 0.0 {
            return false;
        }
        d[j] = dj;
        inv_d[j] = 1.0 / dj;
        for i in (j + 1)..N {
            let mut s = m[(i, j)];
            for k in 0..j {
                s -= l[(i, k)] * l[(j, k)] * d[k];
            }
            l[(i, j)] = s * inv_d[j];
        }
    }
    // L y = b, then x = D⁻¹ y, then Lᵀ x' = x.
    for i in 0..N {
        for k in 0..i {
            b[i] -= l[(i, k)] * b[k];
        }
    }
    b.component_mul_assign(&inv_d);
    for i in (0..N).rev() {
        for k in (i + 1)..N {
            b[i] -= l[(k, i)] * b[k];
        }
    }
    true
}

/// The n = 2 case (the rig) in closed form: the LDLᵀ pivots are d0 = m00 and
/// d1 = det/m00, so M is positive definite exactly when m00 > 0 and det > 0, and
/// x = adj(M) b / det takes one division where the general loop chains two.
fn solve_2x2_in_place<const N: usize>(m: &SMatrix<f64, N, N>, b: &mut SVector<f64, N>) -> bool {
    let (m00, m10, m11) = (m[(0, 0)], m[(1, 0)], m[(1, 1)]);
    let det = m00 * m11 - m10 * m10;
    // Written so that NaN fails the test.
    if !(m00 > 0.0 && det > 0.0) {
        return false;
    }
    let inv_det = 1.0 / det;
    let (b0, b1) = (b[0], b[1]);
    b[0] = (m11 * b0 - m10 * b1) * inv_det;
    b[1] = (m00 * b1 - m10 * b0) * inv_det;
    true
}

#[cfg(test)]
mod tests {
    use nalgebra::{Cholesky, SMatrix, SVector};

    /// A deterministic SPD matrix A Aᵀ + εI and right-hand side.
    fn case<const N: usize>(seed: u32) -> (SMatrix<f64, N, N>, SVector<f64, N>) {
        let mut s = f64::from(seed) + 0.5;
        let mut next = || {
            s = (s * 12.9898 + 78.233).sin() * 43758.5453;
            s - s.floor() - 0.5
        };
        let a = SMatrix::<f64, N, N>::from_fn(|_, _| next());
        (a * a.transpose() + SMatrix::identity() * 1e-3, SVector::from_fn(|_, _| next()))
    }

    fn agrees<const N: usize>() {
        for seed in 0..50 {
            let (m, b) = case::<N>(seed);
            let mut x = b;
            assert!(super::solve_in_place(&m, &mut x));
            let reference = Cholesky::new(m).expect("SPD").solve(&b);
            let scale = reference.amax().max(1.0);
            assert!((x - reference).amax() < 1e-9 * scale, "n = {N}, seed {seed}");
            assert!((m * x - b).amax() < 1e-10 * scale);
        }
    }

    #[test]
    fn ldlt_agrees_with_nalgebra_cholesky() {
        agrees::<1>();
        agrees::<2>();
        agrees::<3>();
        agrees::<4>();
        agrees::<7>();
    }

    #[test]
    fn indefinite_and_nan_matrices_are_refused() {
        let mut b = SVector::<f64, 2>::new(1.0, 2.0);
        let indefinite = SMatrix::<f64, 2, 2>::new(1.0, 2.0, 2.0, 1.0);
        assert!(!super::solve_in_place(&indefinite, &mut b));
        let singular = SMatrix::<f64, 2, 2>::new(1.0, 1.0, 1.0, 1.0);
        assert!(!super::solve_in_place(&singular, &mut b));
        let nan = SMatrix::<f64, 2, 2>::new(f64::NAN, 0.0, 0.0, 1.0);
        assert!(!super::solve_in_place(&nan, &mut b));
        // Negative definite: det > 0 but the first pivot is negative.
        let negative = SMatrix::<f64, 2, 2>::new(-1.0, 0.0, 0.0, -1.0);
        assert!(!super::solve_in_place(&negative, &mut b));
        // The general loop (n ≠ 2) refuses the same kinds of matrices.
        let mut b3 = SVector::<f64, 3>::new(1.0, 2.0, 3.0);
        let indefinite3 = SMatrix::<f64, 3, 3>::new(1.0, 0.0, 0.0, 0.0, 1.0, 2.0, 0.0, 2.0, 1.0);
        assert!(!super::solve_in_place(&indefinite3, &mut b3));
        let nan3 = SMatrix::<f64, 3, 3>::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, f64::NAN);
        assert!(!super::solve_in_place(&nan3, &mut b3));
        let negative3 = SMatrix::<f64, 3, 3>::from_diagonal_element(-1.0);
        assert!(!super::solve_in_place(&negative3, &mut b3));
    }
}
