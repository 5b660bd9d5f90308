//! The compiled modules reproduce the first generator's values. `fixtures/
//! generator_v1_values.json` was recorded, before that generator was replaced by the
//! recursions, from its interpreter (equal to its compiled code to 1e-12) at seeded
//! random states of every shipped robot with its nominal β: M, C, g, τ (with q̈ = a),
//! C q̇ and Y(q, q̇, v, a) β (basis-independent, so it holds whichever base the
//! identification picks). It derived C from Christoffel symbols of an expanded M and
//! Y by ∂/∂π of the expanded Slotine–Li expression: an independent route to the same
//! dynamics.

use std::collections::BTreeMap;

use fjr_robots::{visit_every_robot, JointVector, RigidDynamics, RobotVisitor, ScaledRegressor};
use nalgebra::SMatrix;

#[derive(serde::Deserialize)]
struct State {
    q: Vec<f64>,
    qd: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    mass: Vec<f64>,
    coriolis: Vec<f64>,
    gravity: Vec<f64>,
    inverse_dynamics: Vec<f64>,
    coriolis_torque: Vec<f64>,
    regressor_times_beta: Vec<f64>,
}

fn fixture() -> BTreeMap<String, Vec<State>> {
    let text = include_str!("fixtures/generator_v1_values.json");
    serde_json::from_str(text).expect("the fixture parses")
}

/// Relative agreement of two flat lists of numbers (relative to the largest of `expected`).
fn assert_same<const R: usize, const C: usize>(what: &str, got: &SMatrix<f64, R, C>, expected: &[f64]) {
    assert_eq!(got.len(), expected.len(), "{what}: size");
    let scale = expected.iter().fold(1e-300f64, |m, x| m.max(x.abs()));
    for i in 0..R {
        for j in 0..C {
            // Row-major in the fixture; R × 1 vectors are their own rows.
            let e = expected[i * C + j];
            let x = got[(i, j)];
            assert!((x - e).abs() <= 1e-12 * scale, "{what}[{i},{j}]: {x} vs the first generator's {e}");
        }
    }
}

fn check<R: RigidDynamics<N, P>, const N: usize, const P: usize>(states: &[State]) {
    let beta = R::nominal_base_parameters();
    assert!(!states.is_empty(), "{}: no recorded states", R::NAME);
    for s in states {
        let [q, qd, v, a] = [&s.q, &s.qd, &s.v, &s.a].map(|x| JointVector::<N>::from_column_slice(x));
        let name = R::NAME;
        assert_same(&format!("{name} M"), &R::mass_matrix(&beta, &q), &s.mass);
        assert_same(&format!("{name} C"), &R::coriolis_matrix(&beta, &q, &qd), &s.coriolis);
        assert_same(&format!("{name} g"), &R::gravity(&beta, &q), &s.gravity);
        assert_same(&format!("{name} τ"), &R::inverse_dynamics(&beta, &q, &qd, &a), &s.inverse_dynamics);
        assert_same(&format!("{name} C q̇"), &R::coriolis_torque(&beta, &q, &qd), &s.coriolis_torque);
        assert_same(&format!("{name} Y β"), &(R::regressor(&q, &qd, &v, &a) * beta), &s.regressor_times_beta);
    }
}

/// Robots the first generator could not describe (it refused mimic joints): the
/// reference and interpreter tests cover them, the fixture cannot.
const NEWER_THAN_THE_FIRST_GENERATOR: [&str; 1] = ["gripper_arm"];

/// Checks the robot it visits against its recorded states, taking them out of the map.
struct AgainstFixture(BTreeMap<String, Vec<State>>);

impl RobotVisitor for AgainstFixture {
    type Output = ();

    fn visit<R, const N: usize, const P: usize, const S: usize, const X: usize>(&mut self)
    where
        R: ScaledRegressor<N, P, S>,
    {
        let name = R::NAME;
        match (self.0.remove(name), NEWER_THAN_THE_FIRST_GENERATOR.contains(&name)) {
            (Some(recorded), false) => check::<R, N, P>(&recorded),
            (None, true) => {}
            (Some(_), true) => panic!("{name}: in the fixture but listed as newer than the first generator"),
            (None, false) => panic!("{name}: not in the fixture"),
        }
    }
}

#[test]
fn every_robot_reproduces_the_first_generators_values() {
    let mut against = AgainstFixture(fixture());
    visit_every_robot(&mut against).for_each(drop);
    let states = against.0;
    assert!(states.is_empty(), "recorded robots no longer compiled: {:?}", states.keys().collect::<Vec<_>>());
}
