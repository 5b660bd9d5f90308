//! The rig of the paper (Sec. 5.1, Table 1): the reference and the generated dynamics
//! give the printed M and C, and the generated Φ and θ are the printed ones term by term.

use std::path::Path;

use fjr_robots::generated::Quanser2dof;
use fjr_robots::{JointVector, RigidDynamics, ScaledRegressor};

const THETA: [f64; 11] = [
    0.207184, 0.017580, 0.013163, 0.216776, 0.216776, 0.006842, 0.037675, 0.002959, 0.135564, 9.358730,
    4.212811,
];

/// Table 1's θ_i (1-based as in the paper).
fn theta(i: usize) -> f64 {
    THETA[i - 1]
}

fn states() -> impl Iterator<Item = ([f64; 2], [f64; 2], [f64; 2])> {
    (0..20).map(|k| {
        let x = |s: f64| (k as f64 * s).sin() * 1.5;
        ([x(0.7), x(1.3)], [x(2.1), x(0.4)], [x(1.7), x(2.9)])
    })
}

/// The paper's M(q) and C(q, q̇) of Sec. 5.1.
fn paper_m_c(q: [f64; 2], qd: [f64; 2]) -> ([[f64; 2]; 2], [[f64; 2]; 2]) {
    let (c2, s2) = (q[1].cos(), q[1].sin());
    let m = [
        [theta(1) + 2.0 * theta(2) * c2, theta(3) + theta(2) * c2],
        [theta(3) + theta(2) * c2, theta(3)],
    ];
    let c = [
        [-theta(2) * s2 * qd[1], -theta(2) * s2 * (qd[0] + qd[1])],
        [theta(2) * s2 * qd[0], 0.0],
    ];
    (m, c)
}

fn rig_model() -> fjr_description::RobotModel {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/quanser_2dof.toml");
    fjr_description::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn reference_and_generated_m_and_c_are_the_papers_closed_form() {
    let model = rig_model();
    let beta = Quanser2dof::nominal_base_parameters();
    for (q, qd, _) in states() {
        let (m, c) = paper_m_c(q, qd);
        let reference_m = fjr_numeric::mass_matrix(&model, &q);
        let reference_c = fjr_numeric::coriolis_matrix(&model, &q, &qd);
        let (qv, qdv) = (JointVector::<2>::from(q), JointVector::<2>::from(qd));
        let generated_m = Quanser2dof::mass_matrix(&beta, &qv);
        let generated_c = Quanser2dof::coriolis_matrix(&beta, &qv, &qdv);
        for i in 0..2 {
            for j in 0..2 {
                assert!((reference_m[(i, j)] - m[i][j]).abs() < 1e-12, "reference M[{i},{j}]");
                assert!((reference_c[(i, j)] - c[i][j]).abs() < 1e-12, "reference C[{i},{j}]");
                assert!((generated_m[(i, j)] - m[i][j]).abs() < 1e-15, "generated M[{i},{j}]");
                assert!((generated_c[(i, j)] - c[i][j]).abs() < 1e-15, "generated C[{i},{j}]");
            }
        }
        assert_eq!(Quanser2dof::gravity(&beta, &qv), JointVector::<2>::zeros(), "horizontal plane");
    }
}

#[test]
fn phi_and_theta_are_the_papers_term_by_term() {
    // θ = [θ1/θ10, θ2/θ10, θ3/θ10, θ6/θ10, θ3/θ11, θ2/θ11, θ7/θ11].
    let k = JointVector::<2>::new(theta(10), theta(11));
    let expected_theta = [
        theta(1) / theta(10),
        theta(2) / theta(10),
        theta(3) / theta(10),
        theta(6) / theta(10),
        theta(3) / theta(11),
        theta(2) / theta(11),
        theta(7) / theta(11),
    ];
    let generated_theta = Quanser2dof::scaled_parameters(&Quanser2dof::nominal_base_parameters(), &k);
    for s in 0..7 {
        assert_eq!(generated_theta[s], expected_theta[s], "θ[{s}]");
    }
    for (q, qd, a) in states() {
        let (c2, s2) = (q[1].cos(), q[1].sin());
        let phi12 = 2.0 * c2 * a[0] + c2 * a[1] - s2 * qd[1] * (qd[0] + qd[1]) - s2 * qd[0] * qd[1];
        let expected = [
            [a[0], phi12, a[1], qd[0], 0.0, 0.0, 0.0],
            [0.0, 0.0, 0.0, 0.0, a[0] + a[1], c2 * a[0] + s2 * qd[0] * qd[0], qd[1]],
        ];
        let phi = Quanser2dof::scaled_regressor(&JointVector::from(q), &JointVector::from(qd), &JointVector::from(a));
        for i in 0..2 {
            for s in 0..7 {
                assert!((phi[(i, s)] - expected[i][s]).abs() < 1e-12, "Φ[{i},{s}] = {} vs {}", phi[(i, s)], expected[i][s]);
            }
        }
    }
}
