//! Solves with the symmetric positive definite inertia matrix M (Property 1) by the
//! square-root-free Cholesky factorization M = L D Lᵀ (L unit lower triangular, D
//! diagonal), for fixed sizes: used by the controllers' model-based signals and by
//! the plant's right-hand side, both of which solve with M at every evaluation.
//!
//! Why not nalgebra's `Cholesky` (M = L Lᵀ): its factor-and-solve is a chain of n
//! square roots and 3n divisions, each ≈ 15–20 cycles of latency that nothing
//! overlaps. LDLᵀ keeps D⁻¹, so a solve has no division, and it needs no square
//! root; M is positive definite exactly when every pivot d_j > 0, which is the test
//! it reports.

use nalgebra::SMatrix;

/// M = L D Lᵀ of a symmetric N × N matrix, for solves with M: no inverse and no
/// square roots; D⁻¹ is kept, so a solve has no division. Reads the lower triangle
/// only.
#[derive(Debug, Clone, Copy)]
pub struct Ldlt<const N: usize> {
    /// L strictly below the diagonal, D⁻¹ on it.
    ld: SMatrix<f64, N, N>,
}

impl<const N: usize> Ldlt<N> {
    /// The factorization, or `None` unless every pivot is positive, i.e. unless the
    /// matrix is positive definite (a NaN pivot fails too).
    #[inline]
    pub fn new(m: &SMatrix<f64, N, N>) -> Option<Self> {
        if N == 2 {
            return Self::new_2x2(m);
        }
        let mut ld = SMatrix::<f64, N, N>::zeros();
        let mut d = SMatrix::<f64, N, 1>::zeros();
        for j in 0..N {
            let mut dj = m[(j, j)];
            for k in 0..j {
                dj -= ld[(j, k)] * ld[(j, k)] * d[k];
            }
            if !is_positive(dj) {
                return None;
            }
            d[j] = dj;
            let inv = 1.0 / dj;
            ld[(j, j)] = inv;
            for i in j + 1..N {
                let mut s = m[(i, j)];
                for k in 0..j {
                    s -= ld[(i, k)] * ld[(j, k)] * d[k];
                }
                ld[(i, j)] = s * inv;
            }
        }
        Some(Self { ld })
    }

    /// n = 2 (the rig): the pivots are d0 = m00 and d1 = det/m00, so 1/d0 and
    /// 1/det are two *independent* divisions (they overlap in the pipeline) where
    /// the general loop chains them, and 1/d1 = m00/det.
    #[inline]
    fn new_2x2(m: &SMatrix<f64, N, N>) -> Option<Self> {
        let (m00, m10, m11) = (m[(0, 0)], m[(1, 0)], m[(1, 1)]);
        let det = m00 * m11 - m10 * m10;
        if !(is_positive(m00) && is_positive(det)) {
            return None;
        }
        let (inv_d0, inv_det) = (1.0 / m00, 1.0 / det);
        let mut ld = SMatrix::<f64, N, N>::zeros();
        ld[(0, 0)] = inv_d0;
        ld[(1, 0)] = m10 * inv_d0;
        ld[(1, 1)] = m00 * inv_det;
        Some(Self { ld })
    }

    /// X with M X = B (each column: L z = b, y = D⁻¹ z, Lᵀ x = y).
    #[inline]
    pub fn solve<const C: usize>(&self, b: &SMatrix<f64, N, C>) -> SMatrix<f64, N, C> {
        let ld = &self.ld;
        let mut x = *b;
        for c in 0..C {
            for i in 0..N {
                for k in 0..i {
                    x[(i, c)] -= ld[(i, k)] * x[(k, c)];
                }
            }
            for i in 0..N {
                x[(i, c)] *= ld[(i, i)];
            }
            for i in (0..N).rev() {
                for k in i + 1..N {
                    x[(i, c)] -= ld[(k, i)] * x[(k, c)];
                }
            }
        }
        x
    }
}

/// x > 0, false for NaN.
#[inline]
fn is_positive(x: f64) -> bool {
    x.partial_cmp(&0.0) == Some(core::cmp::Ordering::Greater)
}

#[cfg(test)]
mod tests {
    use super::Ldlt;
    use crate::rng::SplitMix64;
    use nalgebra::SMatrix;

    fn close<const R: usize, const C: usize>(a: &SMatrix<f64, R, C>, b: &SMatrix<f64, R, C>, tol: f64) -> bool {
        (a - b).amax() <= tol * b.amax().max(1.0)
    }

    /// Random SPD A Aᵀ + 0.1 I against nalgebra's Cholesky, for the 2×2 path and the
    /// general loop.
    fn agrees<const N: usize>(seed: u64) {
        let mut rng = SplitMix64::new(seed);
        for _ in 0..100 {
            let b = SMatrix::<f64, N, N>::from_fn(|_, _| 2.0 * rng.next_f64() - 1.0);
            let a = b * b.transpose() + SMatrix::identity() * 0.1;
            let rhs = SMatrix::<f64, N, 3>::from_fn(|_, _| 2.0 * rng.next_f64() - 1.0);
            let x = Ldlt::new(&a).unwrap().solve(&rhs);
            assert!(close(&x, &a.cholesky().unwrap().solve(&rhs), 1e-9), "n = {N}");
            assert!(close(&(a * x), &rhs, 1e-12), "n = {N}");
        }
    }

    #[test]
    fn ldlt_solves_like_cholesky() {
        agrees::<1>(1);
        agrees::<2>(2);
        agrees::<3>(3);
        agrees::<5>(5);
        agrees::<7>(7);
    }

    #[test]
    fn indefinite_singular_and_nan_matrices_are_refused() {
        let refused2 = [
            SMatrix::<f64, 2, 2>::new(1.0, 2.0, 2.0, 1.0),
            SMatrix::<f64, 2, 2>::new(1.0, 1.0, 1.0, 1.0),
            SMatrix::<f64, 2, 2>::new(1.0, 0.0, 0.0, 0.0),
            SMatrix::<f64, 2, 2>::new(f64::NAN, 0.0, 0.0, 1.0),
            // Negative definite: det > 0 but the first pivot is negative.
            SMatrix::<f64, 2, 2>::new(-1.0, 0.0, 0.0, -1.0),
        ];
        for m in refused2 {
            assert!(Ldlt::new(&m).is_none(), "{m}");
        }
        let refused3 = [
            SMatrix::<f64, 3, 3>::new(1.0, 0.0, 0.0, 0.0, 1.0, 2.0, 0.0, 2.0, 1.0),
            SMatrix::<f64, 3, 3>::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, f64::NAN),
            SMatrix::<f64, 3, 3>::from_diagonal_element(-1.0),
        ];
        for m in refused3 {
            assert!(Ldlt::new(&m).is_none(), "{m}");
        }
    }
}
