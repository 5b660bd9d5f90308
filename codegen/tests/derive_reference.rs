//! The derived dynamics against the independent reference implementation
//! (`fjr-numeric`): every shipped robot and random trees.

use std::path::Path;

use fjr_codegen::derive::derive;
use fjr_codegen::expr::{Bindings, Expr, Family, Var};
use fjr_codegen::numeric::{Evaluated, NumericDynamics};
use fjr_description::RobotModel;
use fjr_numeric::testing::{model_and_state, State};
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;

/// Relative tolerance of engine vs reference.
const TOLERANCE: f64 = 1e-9;

fn close_matrix(what: &str, engine: &[Vec<f64>], reference: &DMatrix<f64>) -> Result<(), String> {
    let scale = reference.amax().max(1.0);
    for (i, row) in engine.iter().enumerate() {
        for (j, &x) in row.iter().enumerate() {
            let y = reference[(i, j)];
            if (x - y).abs() > TOLERANCE * scale {
                return Err(format!("{what}[{i},{j}]: engine {x} vs reference {y}"));
            }
        }
    }
    Ok(())
}

fn close_vector(what: &str, engine: &[f64], reference: &DVector<f64>) -> Result<(), String> {
    let column: Vec<Vec<f64>> = engine.iter().map(|&x| vec![x]).collect();
    close_matrix(what, &column, &DMatrix::from_column_slice(reference.len(), 1, reference.as_slice()))
}

/// Checks M, C, g, τ, friction and Yβ = τ + friction at one state.
fn check(
    model: &RobotModel,
    state: &State,
    numeric: &NumericDynamics,
    beta: &[f64],
    layout: &[(usize, usize)],
) -> Result<(), String> {
    let (q, qd, qdd) = (&state.q[..], &state.qd[..], &state.qdd[..]);
    let e: Evaluated = numeric.evaluate(beta, q, qd, qd, qdd);
    close_matrix("M", &e.mass, &fjr_numeric::mass_matrix(model, q))?;
    close_matrix("C", &e.coriolis, &fjr_numeric::coriolis_matrix(model, q, qd))?;
    close_vector("g", &e.gravity, &fjr_numeric::gravity_torque(model, q))?;
    close_vector("friction", &e.friction, &fjr_numeric::friction_torque(model, qd))?;
    let tau = fjr_numeric::inverse_dynamics(model, q, qd, qdd);
    let y_beta: Vec<f64> = e
        .regressor
        .iter()
        .zip(&e.friction)
        .map(|(row, f)| row.iter().zip(beta).map(|(y, b)| y * b).sum::<f64>() - f)
        .collect();
    close_vector("Yβ − friction", &y_beta, &tau)?;
    // Φθ = K⁻¹ Yβ with K = E: θ_s = β of column s (the state has v = q̇).
    for (i, row) in e.scaled.iter().enumerate() {
        let phi_theta: f64 = row.iter().zip(layout).map(|(x, &(b, _))| x * beta[b]).sum();
        let y_row: f64 = e.regressor[i].iter().zip(beta).map(|(y, b)| y * b).sum();
        if (phi_theta - y_row).abs() > TOLERANCE * y_row.abs().max(1.0) {
            return Err(format!("Φθ row {i}: {phi_theta} vs Yβ {y_row}"));
        }
    }
    Ok(())
}

fn check_model(model: &RobotModel, states: &[State]) -> Result<(), String> {
    let dynamics = derive(model).map_err(|e| e.to_string())?;
    let numeric = NumericDynamics::new(&dynamics);
    for state in states {
        check(model, state, &numeric, &dynamics.nominal, &dynamics.scaled_layout)?;
    }
    Ok(())
}

/// d/dt M and ∂M/∂q_k of the engine (time derivatives and partials through the
/// atoms, coupled ones included) against the reference's analytic ∂M/∂q.
fn check_mass_derivatives(model: &RobotModel, state: &State) -> Result<(), String> {
    let mut dynamics = derive(model).map_err(|e| e.to_string())?;
    let n = model.dof();
    let flat: Vec<Expr> = dynamics.mass.iter().flatten().copied().collect();
    let g = &mut dynamics.graph;
    let rate = g.dt_many(&flat);
    let partials: Vec<Vec<Expr>> = (0..n).map(|k| g.diff_many(&flat, Var::q(k as u16))).collect();
    let mut bindings = Bindings::new();
    bindings.set_signal(Family::Q, 0, &state.q).set_signal(Family::Q, 1, &state.qd).set_params(&dynamics.nominal);
    let rows = |values: Vec<f64>| values.chunks(n).map(<[f64]>::to_vec).collect::<Vec<_>>();
    let eval = |e: &[Expr]| g.eval(e, &bindings).map(rows).map_err(|e| e.to_string());
    close_matrix("Ṁ", &eval(&rate)?, &fjr_numeric::mass_matrix_derivative(model, &state.q, &state.qd))?;
    for (k, reference) in fjr_numeric::mass_matrix_partials(model, &state.q).iter().enumerate() {
        close_matrix(&format!("∂M/∂q{k}"), &eval(&partials[k])?, reference)?;
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    #[test]
    fn random_trees_match_the_reference((model, state) in model_and_state()) {
        check_model(&model, &[state]).map_err(TestCaseError::fail)?;
    }

    /// Random trees include joints that mimic others (one in five past the first).
    #[test]
    fn mass_matrix_rates_and_partials_match_the_reference((model, state) in model_and_state()) {
        check_mass_derivatives(&model, &state).map_err(TestCaseError::fail)?;
    }
}

fn shipped(name: &str) -> RobotModel {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots").join(name);
    fjr_description::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn some_states(n: usize) -> Vec<State> {
    (0..4)
        .map(|k| {
            let x = |i: usize, s: f64| ((i * 7 + k * 13) as f64 * s).sin() * 1.3;
            State {
                q: (0..n).map(|i| x(i, 0.37)).collect(),
                qd: (0..n).map(|i| x(i, 0.91)).collect(),
                qdd: (0..n).map(|i| x(i, 1.77)).collect(),
            }
        })
        .collect()
}

#[test]
fn shipped_robots_match_the_reference() {
    for name in ["quanser_2dof.toml", "puma560.toml", "ur5.toml", "iiwa14.toml", "scara_rrpr.toml"] {
        let model = shipped(name);
        let started = std::time::Instant::now();
        check_model(&model, &some_states(model.dof())).unwrap_or_else(|e| panic!("{name}: {e}"));
        eprintln!("{name}: {:.2} s", started.elapsed().as_secs_f64());
    }
}
