//! Shared helpers of the integration tests: tolerance checks and finite differences.

#![allow(dead_code)] // each test binary uses its own subset

use fjr_description::RobotModel;
use fjr_numeric::mass_matrix;
use nalgebra::DMatrix;
use proptest::test_runner::TestCaseError;

/// Euclidean norm of a flattened vector or matrix.
pub fn norm(a: &[f64]) -> f64 {
    a.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// Fails unless `‖actual − expected‖ ≤ tol · max(‖actual‖, ‖expected‖, floor)`:
/// a relative tolerance, with `floor` the magnitude below which differences are
/// considered round-off (for quantities that may legitimately vanish).
pub fn close(
    what: &str,
    actual: &[f64],
    expected: &[f64],
    tol: f64,
    floor: f64,
) -> Result<(), TestCaseError> {
    assert_eq!(actual.len(), expected.len(), "{what}: sizes differ");
    let diff: Vec<f64> = actual.iter().zip(expected).map(|(a, e)| a - e).collect();
    let scale = norm(actual).max(norm(expected)).max(floor);
    if norm(&diff) <= tol * scale {
        Ok(())
    } else {
        Err(TestCaseError::fail(format!(
            "{what}: ‖difference‖ = {:e} > {tol:e} · {scale:e}\nactual   = {actual:?}\nexpected = {expected:?}",
            norm(&diff)
        )))
    }
}

/// `q + h·direction`.
pub fn shifted(q: &[f64], direction: &[f64], h: f64) -> Vec<f64> {
    q.iter().zip(direction).map(|(a, d)| a + h * d).collect()
}

/// Central finite difference of the mass matrix along `direction`, step 1e-6.
pub fn mass_matrix_directional_fd(
    model: &RobotModel,
    q: &[f64],
    direction: &[f64],
) -> DMatrix<f64> {
    let h = 1e-6;
    (mass_matrix(model, &shifted(q, direction, h)) - mass_matrix(model, &shifted(q, direction, -h)))
        / (2.0 * h)
}

/// The `k`-th unit vector of length `n`.
pub fn unit(n: usize, k: usize) -> Vec<f64> {
    (0..n).map(|i| if i == k { 1.0 } else { 0.0 }).collect()
}
