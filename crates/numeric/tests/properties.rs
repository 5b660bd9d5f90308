//! Property tests on random trees (`fjr_numeric::testing`): the algorithms agree with
//! each other, with finite differences, and with the structural properties of the
//! Euler–Lagrange equations (docs/equations.md §1, Property 3).

mod common;

use common::{close, mass_matrix_directional_fd, norm, unit};
use fjr_description::RobotModel;
use fjr_numeric::testing::{model_and_state, robot_model, State};
use fjr_numeric::*;
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;

fn config() -> ProptestConfig {
    ProptestConfig::with_cases(64)
}

/// The magnitude that round-off in `RNEA(q, q̇, 0) − g` is relative to: the gravity
/// term taken away, or the size of the inertial terms `‖M‖ ‖q̇‖²`.
fn round_off_scale(
    model: &fjr_description::RobotModel,
    q: &[f64],
    qd: &[f64],
    g: &DVector<f64>,
) -> f64 {
    g.norm()
        .max(mass_matrix(model, q).norm() * norm(qd).powi(2))
}

/// RNEA (Table 5.1) equals M q̈ + C q̇ + g assembled from CRBA, the Christoffel
/// Coriolis matrix and RNEA at rest.
fn rnea_is_m_qdd_plus_c_qd_plus_g(model: &RobotModel, s: &State) -> Result<(), TestCaseError> {
    let tau = inverse_dynamics(model, &s.q, &s.qd, &s.qdd);
    let assembled = mass_matrix(model, &s.q) * DVector::from_column_slice(&s.qdd)
        + coriolis_matrix(model, &s.q, &s.qd) * DVector::from_column_slice(&s.qd)
        + gravity_torque(model, &s.q);
    close("RNEA vs M q̈ + C q̇ + g", tau.as_slice(), assembled.as_slice(), 1e-10, 1.0)?;
    Ok(())
}

/// The standard regressor reproduces RNEA: Y(q, q̇, q̈) π = τ.
fn regressor_times_parameters_is_rnea(model: &RobotModel, s: &State) -> Result<(), TestCaseError> {
    let y = standard_regressor(model, &s.q, &s.qd, &s.qdd);
    prop_assert_eq!(y.shape(), (model.dof(), 10 * model.joints.len()));
    let tau = y * DVector::from_vec(model.standard_parameters());
    let rnea = inverse_dynamics(model, &s.q, &s.qd, &s.qdd);
    close("Y π vs RNEA", tau.as_slice(), rnea.as_slice(), 1e-10, 1.0)?;
    Ok(())
}

/// M is symmetric and positive definite for links with mass.
fn mass_matrix_is_symmetric_positive_definite(model: &RobotModel, s: &State) -> Result<(), TestCaseError> {
    let m = mass_matrix(model, &s.q);
    close("M vs Mᵀ", m.as_slice(), m.transpose().as_slice(), 1e-14, 0.0)?;
    let eigenvalues = m.clone().symmetric_eigenvalues();
    prop_assert!(eigenvalues.min() > 0.0, "eigenvalues of M: {}", eigenvalues);
    prop_assert!(m.cholesky().is_some());
    Ok(())
}

/// The analytic ∂M/∂q_k match central finite differences of the CRBA mass matrix.
fn mass_matrix_partials_match_finite_differences(model: &RobotModel, s: &State) -> Result<(), TestCaseError> {
    let n = model.dof();
    let partials = mass_matrix_partials(model, &s.q);
    prop_assert_eq!(partials.len(), n);
    let scale = mass_matrix(model, &s.q).norm();
    for (k, analytic) in partials.iter().enumerate() {
        let fd = mass_matrix_directional_fd(model, &s.q, &unit(n, k));
        close(&format!("∂M/∂q_{k}"), analytic.as_slice(), fd.as_slice(), 1e-6, scale)?;
    }
    Ok(())
}

/// Ṁ = Σ ∂M/∂q_k q̇_k matches the central finite difference of M along q̇.
fn mass_matrix_derivative_matches_finite_differences(model: &RobotModel, s: &State) -> Result<(), TestCaseError> {
    let analytic = mass_matrix_derivative(model, &s.q, &s.qd);
    let fd = mass_matrix_directional_fd(model, &s.q, &s.qd);
    let scale = mass_matrix(model, &s.q).norm() * norm(&s.qd);
    close("Ṁ vs finite differences", analytic.as_slice(), fd.as_slice(), 1e-6, scale)?;
    Ok(())
}

/// Property 3: Ṁ − 2C is skew-symmetric and Ṁ = C + Cᵀ.
fn mdot_minus_two_c_is_skew_symmetric(model: &RobotModel, s: &State) -> Result<(), TestCaseError> {
    let mdot = mass_matrix_derivative(model, &s.q, &s.qd);
    let c = coriolis_matrix(model, &s.q, &s.qd);
    let n_mat = &mdot - &c * 2.0;
    let scale = mdot.norm().max(c.norm());
    close("Ṁ − 2C vs −(Ṁ − 2C)ᵀ", n_mat.as_slice(), (-n_mat.transpose()).as_slice(), 1e-12, scale)?;
    close("Ṁ vs C + Cᵀ", mdot.as_slice(), (&c + c.transpose()).as_slice(), 1e-12, scale)?;
    Ok(())
}

/// C(q, q̇) q̇ is the velocity part of RNEA: RNEA(q, q̇, 0) − g(q).
fn coriolis_times_velocity_is_rnea_velocity_part(model: &RobotModel, s: &State) -> Result<(), TestCaseError> {
    let zeros = vec![0.0; model.dof()];
    let g = gravity_torque(model, &s.q);
    let velocity_part = inverse_dynamics(model, &s.q, &s.qd, &zeros) - &g;
    let c_qd = coriolis_matrix(model, &s.q, &s.qd) * DVector::from_column_slice(&s.qd);
    let floor = round_off_scale(model, &s.q, &s.qd, &g);
    close("C q̇ vs RNEA(q, q̇, 0) − g", c_qd.as_slice(), velocity_part.as_slice(), 1e-10, floor)?;
    Ok(())
}

/// The Christoffel C agrees with the C obtained by polarizing the exact quadratic
/// form c(x) = RNEA(q, x, 0) − g = Σ Γ_ijk x_j x_k:
/// C e_j = ½[c(q̇ + e_j) − c(q̇) − c(e_j)], and Γ_ijk = Γ_ikj.
fn coriolis_matches_polarized_rnea(model: &RobotModel, s: &State) -> Result<(), TestCaseError> {
    let n = model.dof();
    let zeros = vec![0.0; n];
    let g = gravity_torque(model, &s.q);
    let c_of = |x: &[f64]| inverse_dynamics(model, &s.q, x, &zeros) - &g;
    let c_qd = c_of(&s.qd);
    let polarized = DMatrix::from_columns(
        &(0..n)
            .map(|j| {
                let e = unit(n, j);
                let sum: Vec<f64> = s.qd.iter().zip(&e).map(|(a, b)| a + b).collect();
                (c_of(&sum) - &c_qd - c_of(&e)) * 0.5
            })
            .collect::<Vec<_>>(),
    );
    let c = coriolis_matrix(model, &s.q, &s.qd);
    let floor = round_off_scale(model, &s.q, &s.qd, &g);
    close("Christoffel C vs polarized RNEA", c.as_slice(), polarized.as_slice(), 1e-10, floor)?;
    for (i, gamma) in christoffel_symbols(model, &s.q).iter().enumerate() {
        close(&format!("Γ_{i}jk symmetric in (j, k)"), gamma.as_slice(), gamma.transpose().as_slice(), 1e-14, 1e-12)?;
    }
    Ok(())
}

/// Every property above, on every shipped robot description at a few states.
#[test]
fn shipped_robots_have_every_property() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots");
    let mut paths: Vec<_> = std::fs::read_dir(&dir).expect("robots/").map(|e| e.expect("entry").path()).collect();
    paths.retain(|p| p.extension().is_some_and(|e| e == "toml"));
    assert!(paths.len() >= 5, "expected the shipped robots in {}", dir.display());
    for path in paths {
        let model = fjr_description::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let n = model.dof();
        for k in 0..3 {
            let x = |i: usize, w: f64| ((i + 1) as f64 * w + k as f64).sin();
            let s = State {
                q: (0..n).map(|i| 1.3 * x(i, 0.7)).collect(),
                qd: (0..n).map(|i| x(i, 1.9)).collect(),
                qdd: (0..n).map(|i| 2.0 * x(i, 2.3)).collect(),
            };
            let checks: &[(&str, Check)] = &[
                ("rnea_is_m_qdd_plus_c_qd_plus_g", rnea_is_m_qdd_plus_c_qd_plus_g),
                ("regressor_times_parameters_is_rnea", regressor_times_parameters_is_rnea),
                ("mass_matrix_is_symmetric_positive_definite", mass_matrix_is_symmetric_positive_definite),
                ("mass_matrix_partials_match_finite_differences", mass_matrix_partials_match_finite_differences),
                ("mass_matrix_derivative_matches_finite_differences", mass_matrix_derivative_matches_finite_differences),
                ("mdot_minus_two_c_is_skew_symmetric", mdot_minus_two_c_is_skew_symmetric),
                ("coriolis_times_velocity_is_rnea_velocity_part", coriolis_times_velocity_is_rnea_velocity_part),
                ("coriolis_matches_polarized_rnea", coriolis_matches_polarized_rnea),
            ];
            for &(name, check) in checks {
                check(&model, &s).unwrap_or_else(|e| panic!("{}: {name}: {e}", path.display()));
            }
        }
    }
}

/// One property check on one robot at one state.
type Check = fn(&RobotModel, &State) -> Result<(), TestCaseError>;

proptest! {
    #![proptest_config(config())]

    #[test]
    fn rnea_is_m_qdd_plus_c_qd_plus_g_on_random_trees((model, s) in model_and_state()) {
        rnea_is_m_qdd_plus_c_qd_plus_g(&model, &s)?;
    }

    #[test]
    fn regressor_times_parameters_is_rnea_on_random_trees((model, s) in model_and_state()) {
        regressor_times_parameters_is_rnea(&model, &s)?;
    }

    #[test]
    fn mass_matrix_is_symmetric_positive_definite_on_random_trees((model, s) in model_and_state()) {
        mass_matrix_is_symmetric_positive_definite(&model, &s)?;
    }

    #[test]
    fn mass_matrix_partials_match_finite_differences_on_random_trees((model, s) in model_and_state()) {
        mass_matrix_partials_match_finite_differences(&model, &s)?;
    }

    #[test]
    fn mass_matrix_derivative_matches_finite_differences_on_random_trees((model, s) in model_and_state()) {
        mass_matrix_derivative_matches_finite_differences(&model, &s)?;
    }

    #[test]
    fn mdot_minus_two_c_is_skew_symmetric_on_random_trees((model, s) in model_and_state()) {
        mdot_minus_two_c_is_skew_symmetric(&model, &s)?;
    }

    #[test]
    fn coriolis_times_velocity_is_rnea_velocity_part_on_random_trees((model, s) in model_and_state()) {
        coriolis_times_velocity_is_rnea_velocity_part(&model, &s)?;
    }

    #[test]
    fn coriolis_matches_polarized_rnea_on_random_trees((model, s) in model_and_state()) {
        coriolis_matches_polarized_rnea(&model, &s)?;
    }

    /// Friction is the diagonal Fvl times q̇.
    #[test]
    fn friction_is_diagonal_viscous(model in robot_model(1..=7)) {
        let qd: Vec<f64> = (0..model.dof()).map(|i| i as f64 - 2.5).collect();
        let expected: Vec<f64> = model.viscous_friction().iter().zip(&qd).map(|(f, v)| f * v).collect();
        let friction = friction_torque(&model, &qd);
        prop_assert_eq!(friction.as_slice(), expected.as_slice());
    }
}
