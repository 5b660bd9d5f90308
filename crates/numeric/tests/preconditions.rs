//! The one documented panic: state slices whose length is not the joint count.

use fjr_numeric::testing::robot_model;
use fjr_numeric::{coriolis_matrix, inverse_dynamics, mass_matrix};
use proptest::strategy::{Strategy, ValueTree};
use proptest::test_runner::TestRunner;

fn three_joints() -> fjr_description::RobotModel {
    robot_model(3..=3)
        .new_tree(&mut TestRunner::deterministic())
        .unwrap()
        .current()
}

#[test]
#[should_panic(expected = "`q` must have one entry per joint")]
fn short_q_is_rejected() {
    mass_matrix(&three_joints(), &[0.0; 2]);
}

#[test]
#[should_panic(expected = "`qd` must have one entry per joint")]
fn long_qd_is_rejected() {
    coriolis_matrix(&three_joints(), &[0.0; 3], &[0.0; 4]);
}

#[test]
#[should_panic(expected = "`qdd` must have one entry per joint")]
fn missing_qdd_is_rejected() {
    inverse_dynamics(&three_joints(), &[0.0; 3], &[0.0; 3], &[]);
}
