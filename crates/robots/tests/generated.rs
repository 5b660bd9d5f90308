//! The compiled generated code of every enabled robot against the engine's
//! interpreter, and its jets against finite differences along smooth trajectories.

use std::path::{Path, PathBuf};

use fjr_codegen::derive::derive;
use fjr_codegen::emit_robot::module_name;
use fjr_codegen::numeric::NumericDynamics;
use fjr_description::RobotModel;
use fjr_robots::{visit_every_robot, Jet, JointData, JointVector, RobotVisitor, ScaledRegressor};
use nalgebra::{SMatrix, SVector};

/// The description whose generated module is `module`.
fn description(module: &str) -> RobotModel {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots");
    let paths: Vec<PathBuf> = fjr_codegen::project::descriptions(&dir).expect("robots/ lists");
    paths
        .iter()
        .map(|p| fjr_description::load(p).unwrap_or_else(|e| panic!("{e}")))
        .find(|m| module_name(&m.name) == module)
        .unwrap_or_else(|| panic!("no description generates {module}"))
}

/// A smooth deterministic joint signal and its derivatives up to the third.
fn signal<const N: usize>(t: f64, seed: f64) -> [JointVector<N>; 4] {
    let joint = |i: usize| {
        let (a, w, phase) = (0.4 + 0.1 * i as f64, 0.7 + 0.3 * i as f64 + seed, 0.5 * i as f64 + seed);
        let x = w * t + phase;
        [a * x.sin() + 0.2 * seed, a * w * x.cos(), -a * w * w * x.sin(), -a * w * w * w * x.cos()]
    };
    std::array::from_fn(|order| JointVector::from_fn(|i, _| joint(i)[order]))
}

fn joint_jet<const N: usize>(t: f64) -> Jet<JointVector<N>, 4> {
    let [q, qd, qdd, qddd] = signal::<N>(t, 0.0);
    Jet([q, qd, qdd, qddd])
}

fn signal_jet<const N: usize>(t: f64, seed: f64) -> Jet<JointVector<N>, 3> {
    let [value, d1, d2, _] = signal::<N>(t, seed);
    Jet([value, d1, d2])
}

fn assert_close<const R: usize, const C: usize>(what: &str, a: &SMatrix<f64, R, C>, b: &[Vec<f64>], tol: f64) {
    let scale = b.iter().flatten().fold(1.0f64, |m, x| m.max(x.abs()));
    for i in 0..R {
        for j in 0..C {
            let (x, y) = (a[(i, j)], b[i][j]);
            assert!((x - y).abs() <= tol * scale, "{what}[{i},{j}]: compiled {x} vs expected {y}");
        }
    }
}

fn rows<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> Vec<Vec<f64>> {
    (0..R).map(|i| (0..C).map(|j| m[(i, j)]).collect()).collect()
}

fn column<const R: usize>(v: &JointVector<R>) -> Vec<Vec<f64>> {
    v.iter().map(|&x| vec![x]).collect()
}

/// Compiled M, C, g, friction, Y, Φ equal the interpreter at several states.
fn compiled_matches_interpreter<R, const N: usize, const P: usize, const S: usize>(module: &str)
where
    R: ScaledRegressor<N, P, S>,
{
    let model = description(module);
    let dynamics = derive(&model).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(dynamics.scaled_layout.as_slice(), R::THETA_LAYOUT.as_slice(), "{module}: layout");
    let numeric = NumericDynamics::new(&dynamics);
    let beta = R::nominal_base_parameters();
    assert_eq!(beta.as_slice(), dynamics.nominal.as_slice(), "{module}: nominal β");
    assert_eq!(R::JOINT_NAMES.as_slice(), model.joint_names().as_slice(), "{module}: coordinates");
    assert_eq!(R::DEFAULT_CONFIGURATION, model.default_configuration.as_deref(), "{module}: default configuration");
    for (data, joint) in R::JOINTS.iter().zip(model.coordinate_joints()) {
        assert_eq!(*data, JointData { limits: joint.limits, flexible: joint.flexible }, "{module}: joint {}'s data", joint.name);
    }
    for k in 0..5 {
        let t = 0.37 * k as f64;
        let [q, qd, _, _] = signal::<N>(t, 0.0);
        let [v, _, _, _] = signal::<N>(t, 0.3);
        let [a, _, _, _] = signal::<N>(t, 0.7);
        let e = numeric.evaluate(beta.as_slice(), q.as_slice(), qd.as_slice(), v.as_slice(), a.as_slice());
        let tol = 1e-12;
        assert_close("M", &R::mass_matrix(&beta, &q), &e.mass, tol);
        assert_close("C", &R::coriolis_matrix(&beta, &q, &qd), &e.coriolis, tol);
        assert_close("g", &R::gravity(&beta, &q), &column(&JointVector::<N>::from_column_slice(&e.gravity)), tol);
        assert_close("friction", &R::friction(&beta, &qd), &column(&JointVector::<N>::from_column_slice(&e.friction)), tol);
        assert_close("Y", &R::regressor(&q, &qd, &v, &a), &e.regressor, tol);
        // τ and C q̇ (their own Newton–Euler expressions) against the assembled matrices.
        let [_, _, qdd, _] = signal::<N>(t, 0.7);
        let assembled = R::mass_matrix(&beta, &q) * qdd + R::coriolis_matrix(&beta, &q, &qd) * qd + R::gravity(&beta, &q);
        assert_close("τ", &R::inverse_dynamics(&beta, &q, &qd, &qdd), &rows(&assembled), 1e-11);
        let c_qd = R::coriolis_matrix(&beta, &q, &qd) * qd;
        assert_close("C q̇", &R::coriolis_torque(&beta, &q, &qd), &rows(&c_qd), 1e-11);
        // The forward-dynamics pass: M and C q̇ + g + Fvl q̇ in one function.
        let (mass, bias) = R::mass_matrix_and_bias(&beta, &q, &qd);
        assert_close("M (with bias)", &mass, &e.mass, tol);
        let separate = c_qd + R::gravity(&beta, &q) + R::friction(&beta, &qd);
        assert_close("bias", &bias, &rows(&separate), 1e-11);
        let e_phi = numeric.evaluate(beta.as_slice(), q.as_slice(), qd.as_slice(), qd.as_slice(), a.as_slice());
        assert_close("Φ", &R::scaled_regressor(&q, &qd, &a), &e_phi.scaled, tol);
    }
}

/// d/dt of a jet's value and first derivative by central differences in t.
fn check_jet<const R: usize, const C: usize>(
    what: &str,
    f: impl Fn(f64) -> fjr_robots::Jet<SMatrix<f64, R, C>, 3>,
) {
    let h = 1e-4;
    for k in 0..6 {
        let t = 0.41 * k as f64 + 0.1;
        let (now, before, after) = (f(t), f(t - h), f(t + h));
        let d1 = (after[0] - before[0]) / (2.0 * h);
        let d2 = (after[1] - before[1]) / (2.0 * h);
        assert_close(&format!("{what}'"), &now[1], &rows(&d1), 1e-6);
        assert_close(&format!("{what}''"), &now[2], &rows(&d2), 1e-6);
    }
}

fn jets_match_finite_differences<R, const N: usize, const P: usize, const S: usize>(_module: &str)
where
    R: ScaledRegressor<N, P, S>,
{
    let beta = R::nominal_base_parameters();
    check_jet("M", |t| R::mass_matrix_jet(&beta, &joint_jet::<N>(t)));
    check_jet("Y", |t| R::regressor_jet(&joint_jet::<N>(t), &signal_jet::<N>(t, 0.3), &signal_jet::<N>(t, 0.7)));
    // Φ's jet is the row split of Y's at v = q̇: the products that walk the layout
    // equal those with the formed Φ.
    let jq = joint_jet::<N>(0.7);
    let y = R::regressor_jet(&jq, &signal_jet::<N>(0.7, 0.3), &signal_jet::<N>(0.7, 0.7))[1];
    let theta = SVector::<f64, S>::from_fn(|s, _| 1.0 + 0.37 * s as f64);
    let x = SVector::<f64, N>::from_fn(|i, _| 0.5 - 0.29 * i as f64);
    assert_close("Φ θ", &R::split_mul(&y, &theta), &rows(&(R::split_rows(&y) * theta)), 1e-14);
    assert_close("Φᵀ x", &R::split_tr_mul(&y, &x), &rows(&(R::split_rows(&y).transpose() * x)), 1e-14);
    // The jets' values are the plain functions.
    let jq = joint_jet::<N>(0.3);
    let m = R::mass_matrix_jet(&beta, &jq)[0];
    assert_close("M jet value", &m, &rows(&R::mass_matrix(&beta, &jq[0])), 1e-14);
    // C has no emitted jet: Ṁ = C + Cᵀ and M̈ = Ċ + Ċᵀ (Property 3, with Ċ by central
    // differences of the compiled C) tie M's jet to C.
    let h = 1e-4;
    let coriolis = |t: f64| {
        let jq = joint_jet::<N>(t);
        R::coriolis_matrix(&beta, &jq[0], &jq[1])
    };
    for k in 0..4 {
        let t = 0.53 * k as f64 + 0.2;
        let mj = R::mass_matrix_jet(&beta, &joint_jet::<N>(t));
        let c = coriolis(t);
        assert_close("Ṁ = C + Cᵀ", &mj[1], &rows(&(c + c.transpose())), 1e-12);
        let cd = (coriolis(t + h) - coriolis(t - h)) / (2.0 * h);
        assert_close("M̈ = Ċ + Ċᵀ", &mj[2], &rows(&(cd + cd.transpose())), 1e-6);
    }
}

/// Both checks on the robot it visits.
struct EveryCheck;

impl RobotVisitor for EveryCheck {
    type Output = ();

    fn visit<R, const N: usize, const P: usize, const S: usize, const X: usize>(&mut self)
    where
        R: ScaledRegressor<N, P, S>,
    {
        let module = module_name(R::NAME);
        compiled_matches_interpreter::<R, N, P, S>(&module);
        jets_match_finite_differences::<R, N, P, S>(&module);
    }
}

#[test]
fn every_generated_robot_matches_the_engine_and_its_jets_are_derivatives() {
    let checked: Vec<&str> = visit_every_robot(&mut EveryCheck).map(|(robot, ())| robot).collect();
    assert_eq!(checked, fjr_robots::generated::ROBOTS, "the tests build every robot");
}
