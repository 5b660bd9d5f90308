//! Generated dynamics beside the reference implementation on the same states:
//! the rig's M + C + g; for the UR5 and the iiwa 14, τ = M q̈ + C q̇ + g, M, C, g, Y
//! and the M and Φ jets; for all, the forward-dynamics pass (M and C q̇ + g + Fvl q̇
//! together); and the batched `trig::sincos` the generated functions start with,
//! beside one `libm::sincos` per angle. Pinocchio's timings on the same URDFs are the anchor these are
//! reported against (`docs/benchmarks.md`).

use std::hint::black_box;
use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion};
use fjr_robots::generated::{visit_robot, Quanser2dof};
use fjr_robots::{Jet, JointVector, RigidDynamics, RobotVisitor, ScaledRegressor};
use nalgebra::SVector;

fn model(file: &str) -> fjr_description::RobotModel {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots").join(file);
    fjr_description::load(&path).expect("shipped robot loads")
}

fn state<const N: usize>(seed: f64) -> [JointVector<N>; 4] {
    std::array::from_fn(|k| JointVector::from_fn(|i, _| ((i + 1) as f64 * (seed + k as f64)).sin()))
}

fn rig(c: &mut Criterion) {
    let model = model("quanser_2dof.toml");
    let beta = Quanser2dof::nominal_base_parameters();
    let [q, qd, qdd, qddd] = state::<2>(0.3);
    let mut group = c.benchmark_group("quanser_2dof");
    group.bench_function("generated M+C+g", |b| {
        b.iter(|| {
            let (q, qd) = (black_box(&q), black_box(&qd));
            (Quanser2dof::mass_matrix(&beta, q), Quanser2dof::coriolis_matrix(&beta, q, qd), Quanser2dof::gravity(&beta, q))
        })
    });
    group.bench_function("generated M and bias (forward-dynamics pass)", |b| {
        b.iter(|| Quanser2dof::mass_matrix_and_bias(&beta, black_box(&q), black_box(&qd)))
    });
    let (qs, qds) = (q.as_slice().to_vec(), qd.as_slice().to_vec());
    group.bench_function("reference M+C+g", |b| {
        b.iter(|| {
            let (q, qd) = (black_box(&qs[..]), black_box(&qds[..]));
            (fjr_numeric::mass_matrix(&model, q), fjr_numeric::coriolis_matrix(&model, q, qd), fjr_numeric::gravity_torque(&model, q))
        })
    });
    let jq = Jet([q, qd, qdd, qddd]);
    let ja = Jet([qdd, qddd, qd]);
    group.bench_function(PHI_JET, |b| b.iter(|| phi_jet_products::<Quanser2dof, 2, 5, 7>(black_box(&jq), black_box(&ja))));
    group.finish();
}

/// The benchmark of Φ's jet as the NAC evaluates it every step.
const PHI_JET: &str = "generated Φ jet (Y jet at v = q̇, then Φθ, Φ̇θ, Φ̈θ, Φᵀx, Φ̇ᵀx by the layout)";

/// Φ's jet as the NAC takes it: the Y jet at v = q̇ and the products of its row split.
fn phi_jet_products<R, const N: usize, const P: usize, const S: usize>(
    jq: &Jet<JointVector<N>, 4>,
    ja: &Jet<JointVector<N>, 3>,
) -> [SVector<f64, N>; 3]
where
    R: ScaledRegressor<N, P, S>,
{
    let theta = SVector::<f64, S>::repeat(0.5);
    let x = SVector::<f64, N>::repeat(0.25);
    let y = R::regressor_jet(jq, &Jet([jq[1], jq[2], jq[3]]), ja);
    let rate = R::split_tr_mul(&y[0], &x) + R::split_tr_mul(&y[1], &x);
    [R::split_mul(&y[0], &theta), R::split_mul(&y[1], &rate), R::split_mul(&y[2], &theta)]
}

/// An arm's generated functions beside the reference implementation.
fn arm<R, const N: usize, const P: usize, const S: usize>(c: &mut Criterion, file: &str)
where
    R: ScaledRegressor<N, P, S>,
{
    let model = model(file);
    let beta = R::nominal_base_parameters();
    let [q, qd, qdd, qddd] = state::<N>(0.7);
    let (qs, qds, qdds) = (q.as_slice().to_vec(), qd.as_slice().to_vec(), qdd.as_slice().to_vec());
    let mut group = c.benchmark_group(R::NAME);
    group.bench_function("generated tau assembled (M qdd + C qd + g)", |b| {
        b.iter(|| {
            let (q, qd, qdd) = (black_box(&q), black_box(&qd), black_box(&qdd));
            R::mass_matrix(&beta, q) * qdd + R::coriolis_matrix(&beta, q, qd) * qd + R::gravity(&beta, q)
        })
    });
    group.bench_function("generated tau (Newton-Euler in β)", |b| {
        b.iter(|| R::inverse_dynamics(&beta, black_box(&q), black_box(&qd), black_box(&qdd)))
    });
    group.bench_function("reference tau (RNEA)", |b| {
        b.iter(|| fjr_numeric::inverse_dynamics(&model, black_box(&qs), black_box(&qds), black_box(&qdds)))
    });
    group.bench_function("generated M", |b| b.iter(|| R::mass_matrix(&beta, black_box(&q))));
    group.bench_function("reference M (CRBA)", |b| b.iter(|| fjr_numeric::mass_matrix(&model, black_box(&qs))));
    group.bench_function("generated M and bias (forward-dynamics pass)", |b| {
        b.iter(|| R::mass_matrix_and_bias(&beta, black_box(&q), black_box(&qd)))
    });
    group.bench_function("generated C", |b| b.iter(|| R::coriolis_matrix(&beta, black_box(&q), black_box(&qd))));
    group.bench_function("generated C qd", |b| b.iter(|| R::coriolis_torque(&beta, black_box(&q), black_box(&qd))));
    group.bench_function("reference C (Christoffel)", |b| {
        b.iter(|| fjr_numeric::coriolis_matrix(&model, black_box(&qs), black_box(&qds)))
    });
    group.bench_function("generated g", |b| b.iter(|| R::gravity(&beta, black_box(&q))));
    group.bench_function("reference g", |b| b.iter(|| fjr_numeric::gravity_torque(&model, black_box(&qs))));
    group.bench_function("generated Y", |b| b.iter(|| R::regressor(black_box(&q), black_box(&qd), black_box(&qd), black_box(&qdd))));
    group.bench_function("reference Y (standard, 10n columns)", |b| {
        b.iter(|| fjr_numeric::standard_regressor(&model, black_box(&qs), black_box(&qds), black_box(&qdds)))
    });
    let jq = Jet([q, qd, qdd, qddd]);
    let ja = Jet([qdd, qddd, qd]);
    group.bench_function("generated M jet", |b| b.iter(|| R::mass_matrix_jet(&beta, black_box(&jq))));
    let jv = Jet([qd, qdd, qddd]);
    group.bench_function("generated Y jet", |b| b.iter(|| R::regressor_jet(black_box(&jq), black_box(&jv), black_box(&ja))));
    group.bench_function(PHI_JET, |b| b.iter(|| phi_jet_products::<R, N, P, S>(black_box(&jq), black_box(&ja))));
    group.finish();
}

/// Runs [`arm`] for a robot picked by name, with the sizes its module has.
struct Arm<'c>(&'c mut Criterion);

impl RobotVisitor for Arm<'_> {
    type Output = ();
    fn visit<R, const N: usize, const P: usize, const S: usize, const X: usize>(&mut self)
    where
        R: ScaledRegressor<N, P, S>,
    {
        arm::<R, N, P, S>(self.0, &format!("{}.toml", R::NAME));
    }
}

fn arms(c: &mut Criterion) {
    for robot in ["ur5", "iiwa14"] {
        visit_robot(robot, &mut Arm(c)).expect("the benchmarked arms are built");
    }
}

/// sin and cos of seven joint angles: one batched `trig::sincos` against seven
/// `libm::sincos` calls.
fn sincos(c: &mut Criterion) {
    let angles: [f64; 7] = std::array::from_fn(|i| 0.9 * i as f64 - 2.5);
    let mut group = c.benchmark_group("sincos");
    group.bench_function("trig::sincos, 7 angles", |b| b.iter(|| fjr_robots::trig::sincos(black_box(angles))));
    group.bench_function("libm::sincos, 7 calls", |b| b.iter(|| black_box(angles).map(libm::sincos)));
    group.finish();
}

criterion_group!(benches, rig, arms, sincos);
criterion_main!(benches);
