//! Every [`GainError`] variant at every place it is raised: each controller's
//! `…Gains::validate` *and* its constructor (which must report the same error),
//! [`Setup::validate`] and [`FlexibleParameters::validate`]. Each bad input is made
//! from the paper's Sec. 5.1 values by spoiling one entry; the test asserts the exact
//! variant, the gain it names, and that the Display message says both.

use fjr_controller::{
    Ajtf, AjtfGains, Ann, AnnGains, Dcbd, DcbdGains, FilterSettings, FlexibleParameters, GainError,
    Mb, MbGains, Nac, NacGains, Setup,
};
use fjr_robots::generated::Quanser2dof;
use fjr_robots::RigidDynamics;
use nalgebra::SMatrix;

type Rig = Quanser2dof;
type RigNac = Nac<Rig, 2, 5, 7, 10, 13>;

fn setup() -> Setup<2, 5> {
    Setup::nominal::<Rig>(FlexibleParameters::described::<Rig, 5>().unwrap())
}

/// `result` is exactly `Err(want)`, and the message names the gain and the fault.
fn assert_rejected(result: Result<(), GainError>, want: GainError, context: &str) {
    assert_eq!(result, Err(want), "{context}");
    let (name, says) = match want {
        GainError::NonFinite(n) => (n, "not finite"),
        GainError::NonPositive(n) => (n, "positive"),
        GainError::Negative(n) => (n, "non-negative"),
        GainError::NotDiagonal(n) => (n, "diagonal"),
        GainError::NotHurwitz(n) => (n, "Hurwitz"),
        GainError::WrongSize(n) => (n, "wrong size"),
        GainError::EmptyInterval(n) => (n, "lower bound not below upper bound"),
        GainError::Filter(_) => ("filter", "filter"),
    };
    let msg = want.to_string();
    assert!(msg.contains(name) && msg.contains(says), "{context}: message {msg:?} must name {name:?} and say {says:?}");
}

/// `validate` and the constructor agree (the constructor reports what `validate` does).
fn agree(validate: Result<(), GainError>, constructor: Result<(), GainError>) -> Result<(), GainError> {
    assert_eq!(validate, constructor, "constructor vs validate");
    validate
}

/// A gain of `G` with its paper name, as a mutable reference into `G`.
type Pick<G, T> = (&'static str, fn(&mut G) -> &mut T);

/// For every gain in `picks` and every edit (entry, value): `base` with that one entry
/// spoiled is rejected by `check` with `variant(name)`.
fn reject_edits<G: Copy, const R: usize, const C: usize>(
    base: G,
    picks: &[Pick<G, SMatrix<f64, R, C>>],
    edits: &[((usize, usize), f64)],
    variant: fn(&'static str) -> GainError,
    check: impl Fn(G) -> Result<(), GainError>,
) {
    for &(name, pick) in picks {
        for &(at, value) in edits {
            let mut g = base;
            pick(&mut g)[at] = value;
            assert_rejected(check(g), variant(name), &format!("{name}{at:?} = {value}"));
        }
    }
}

/// For every scalar gain in `picks` and every value: rejected with `variant(name)`.
fn reject_scalars<G: Copy>(
    base: G,
    picks: &[Pick<G, f64>],
    values: &[f64],
    variant: fn(&'static str) -> GainError,
    check: impl Fn(G) -> Result<(), GainError>,
) {
    for &(name, pick) in picks {
        for &value in values {
            let mut g = base;
            *pick(&mut g) = value;
            assert_rejected(check(g), variant(name), &format!("{name} = {value}"));
        }
    }
}

/// Entries that make a square gain non-finite: on and off the diagonal.
const NON_FINITE_MATRIX: [((usize, usize), f64); 4] =
    [((0, 0), f64::NAN), ((1, 1), f64::INFINITY), ((1, 1), f64::NEG_INFINITY), ((0, 1), f64::NAN)];
/// Diagonal entries that make a diagonal gain not positive definite.
const NON_POSITIVE_MATRIX: [((usize, usize), f64); 3] = [((0, 0), 0.0), ((1, 1), -1.0), ((1, 1), -0.0)];
/// Off-diagonal entries that make a gain non-diagonal (however small).
const OFF_DIAGONAL: [((usize, usize), f64); 2] = [((0, 1), 0.1), ((1, 0), -1e-12)];
/// Entries that make a vector non-finite.
const NON_FINITE_VECTOR: [((usize, usize), f64); 3] = [((0, 0), f64::NAN), ((1, 0), f64::INFINITY), ((1, 0), f64::NEG_INFINITY)];
/// Entries that make a positive vector not positive.
const NON_POSITIVE_VECTOR: [((usize, usize), f64); 2] = [((0, 0), 0.0), ((1, 0), -1e-3)];
const NON_FINITE_SCALAR: [f64; 3] = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
const NON_POSITIVE_SCALAR: [f64; 2] = [0.0, -1.0];

// ---------------------------------------------------------------------------------
// DC-BD (78)–(79)

const DCBD_MATRICES: [Pick<DcbdGains<2>, SMatrix<f64, 2, 2>>; 4] = [
    ("Lambda", |g| &mut g.lambda),
    ("Kp_zeta", |g| &mut g.kp_zeta),
    ("Kd_zeta", |g| &mut g.kd_zeta),
    ("Ks", |g| &mut g.ks),
];

fn dcbd_check(g: DcbdGains<2>) -> Result<(), GainError> {
    agree(g.validate(), Dcbd::<Rig, 2, 5>::new(g, setup()).map(|_| ()))
}

#[test]
fn dcbd_non_finite() {
    reject_edits(DcbdGains::paper_rig(), &DCBD_MATRICES, &NON_FINITE_MATRIX, GainError::NonFinite, dcbd_check);
}

#[test]
fn dcbd_non_positive() {
    reject_edits(DcbdGains::paper_rig(), &DCBD_MATRICES, &NON_POSITIVE_MATRIX, GainError::NonPositive, dcbd_check);
}

#[test]
fn dcbd_not_diagonal() {
    reject_edits(DcbdGains::paper_rig(), &DCBD_MATRICES, &OFF_DIAGONAL, GainError::NotDiagonal, dcbd_check);
}

// ---------------------------------------------------------------------------------
// AJTF (80)–(83)

const AJTF_MATRICES: [Pick<AjtfGains<2, 5>, SMatrix<f64, 2, 2>>; 4] = [
    ("K_LD", |g| &mut g.k_ld),
    ("K_tauD", |g| &mut g.k_tau_d),
    ("Lambda", |g| &mut g.lambda),
    ("Lambda_tau", |g| &mut g.lambda_tau),
];
const AJTF_GAMMA2: [Pick<AjtfGains<2, 5>, SMatrix<f64, 5, 1>>; 1] = [("Gamma2", |g| &mut g.gamma2)];
const AJTF_BOUNDS: [Pick<AjtfGains<2, 5>, SMatrix<f64, 5, 1>>; 2] = [("l", |g| &mut g.lower), ("b", |g| &mut g.upper)];
const AJTF_SCALARS: [Pick<AjtfGains<2, 5>, f64>; 2] = [("rho", |g| &mut g.rho), ("eps2", |g| &mut g.eps2)];

fn ajtf() -> AjtfGains<2, 5> {
    AjtfGains::paper_rig(&Rig::nominal_base_parameters())
}

fn ajtf_check(g: AjtfGains<2, 5>) -> Result<(), GainError> {
    agree(g.validate(), Ajtf::<Rig, 2, 5>::new(g, setup()).map(|_| ()))
}

#[test]
fn ajtf_non_finite() {
    reject_edits(ajtf(), &AJTF_MATRICES, &NON_FINITE_MATRIX, GainError::NonFinite, ajtf_check);
    reject_edits(ajtf(), &AJTF_GAMMA2, &NON_FINITE_VECTOR, GainError::NonFinite, ajtf_check);
    reject_edits(ajtf(), &AJTF_BOUNDS, &NON_FINITE_VECTOR, GainError::NonFinite, ajtf_check);
    reject_scalars(ajtf(), &AJTF_SCALARS, &NON_FINITE_SCALAR, GainError::NonFinite, ajtf_check);
}

#[test]
fn ajtf_non_positive() {
    reject_edits(ajtf(), &AJTF_MATRICES, &NON_POSITIVE_MATRIX, GainError::NonPositive, ajtf_check);
    reject_edits(ajtf(), &AJTF_GAMMA2, &NON_POSITIVE_VECTOR, GainError::NonPositive, ajtf_check);
    reject_scalars(ajtf(), &AJTF_SCALARS, &NON_POSITIVE_SCALAR, GainError::NonPositive, ajtf_check);
}

#[test]
fn ajtf_not_diagonal() {
    reject_edits(ajtf(), &AJTF_MATRICES, &OFF_DIAGONAL, GainError::NotDiagonal, ajtf_check);
}

/// (82) needs l_i < b_i for every i: equal or crossed bounds are an empty interval.
#[test]
fn ajtf_empty_interval() {
    for i in 0..5 {
        for gap in [0.0, -1e-9, -1.0] {
            let mut g = ajtf();
            g.lower[i] = g.upper[i] - gap;
            assert_rejected(ajtf_check(g), GainError::EmptyInterval("l, b (82)"), &format!("l{i} = b{i} − {gap}"));
        }
    }
}

// ---------------------------------------------------------------------------------
// MB (20), (31), (35)–(36): the output gains, also the NAC's

const OUTPUT_MATRICES: [Pick<MbGains<2>, SMatrix<f64, 2, 2>>; 7] = [
    ("Kp0", |g| &mut g.kp0),
    ("Kp", |g| &mut g.kp),
    ("Kd", |g| &mut g.kd),
    ("alpha1", |g| &mut g.alpha1),
    ("alpha2", |g| &mut g.alpha2),
    ("beta1", |g| &mut g.beta1),
    ("beta2", |g| &mut g.beta2),
];

fn mb_check(g: MbGains<2>) -> Result<(), GainError> {
    agree(g.validate(), Mb::<Rig, 2, 5>::new(g, setup()).map(|_| ()))
}

#[test]
fn mb_non_finite() {
    reject_edits(MbGains::paper_rig(), &OUTPUT_MATRICES, &NON_FINITE_MATRIX, GainError::NonFinite, mb_check);
}

#[test]
fn mb_non_positive() {
    reject_edits(MbGains::paper_rig(), &OUTPUT_MATRICES, &NON_POSITIVE_MATRIX, GainError::NonPositive, mb_check);
}

#[test]
fn mb_not_diagonal() {
    reject_edits(MbGains::paper_rig(), &OUTPUT_MATRICES, &OFF_DIAGONAL, GainError::NotDiagonal, mb_check);
}

// ---------------------------------------------------------------------------------
// NAC (38), (39), (43), (44)

const NAC_MATRICES: [Pick<NacGains<2, 7, 10>, SMatrix<f64, 2, 2>>; 10] = [
    ("Kp0", |g| &mut g.output.kp0),
    ("Kp", |g| &mut g.output.kp),
    ("Kd", |g| &mut g.output.kd),
    ("alpha1", |g| &mut g.output.alpha1),
    ("alpha2", |g| &mut g.output.alpha2),
    ("beta1", |g| &mut g.output.beta1),
    ("beta2", |g| &mut g.output.beta2),
    ("alpha", |g| &mut g.alpha),
    ("Delta", |g| &mut g.delta),
    ("K (44)", |g| &mut g.k_theta),
];
const NAC_N: [Pick<NacGains<2, 7, 10>, SMatrix<f64, 10, 1>>; 1] = [("N", |g| &mut g.n)];
const NAC_GAMMA: [Pick<NacGains<2, 7, 10>, SMatrix<f64, 7, 1>>; 1] = [("Gamma", |g| &mut g.gamma_theta)];
const NAC_SCALARS: [Pick<NacGains<2, 7, 10>, f64>; 2] = [("kappa", |g| &mut g.kappa), ("gamma", |g| &mut g.gamma)];
const NAC_V_SCALE: [Pick<NacGains<2, 7, 10>, f64>; 1] = [("V scale", |g| &mut g.weights.scale)];

fn nac_check(g: NacGains<2, 7, 10>) -> Result<(), GainError> {
    agree(g.validate(), RigNac::new(g, setup()).map(|_| ()))
}

#[test]
fn nac_non_finite() {
    let g = NacGains::paper_rig();
    reject_edits(g, &NAC_MATRICES, &NON_FINITE_MATRIX, GainError::NonFinite, nac_check);
    reject_edits(g, &NAC_N, &NON_FINITE_VECTOR, GainError::NonFinite, nac_check);
    reject_edits(g, &NAC_GAMMA, &NON_FINITE_VECTOR, GainError::NonFinite, nac_check);
    reject_scalars(g, &NAC_SCALARS, &NON_FINITE_SCALAR, GainError::NonFinite, nac_check);
    reject_scalars(g, &NAC_V_SCALE, &NON_FINITE_SCALAR, GainError::NonFinite, nac_check);
}

/// Everything positive; the scale of V only non-negative (V = 0 is a legal, if
/// degenerate, network: σ ≡ 0).
#[test]
fn nac_non_positive() {
    let g = NacGains::paper_rig();
    reject_edits(g, &NAC_MATRICES, &NON_POSITIVE_MATRIX, GainError::NonPositive, nac_check);
    reject_edits(g, &NAC_N, &NON_POSITIVE_VECTOR, GainError::NonPositive, nac_check);
    reject_edits(g, &NAC_GAMMA, &NON_POSITIVE_VECTOR, GainError::NonPositive, nac_check);
    reject_scalars(g, &NAC_SCALARS, &NON_POSITIVE_SCALAR, GainError::NonPositive, nac_check);
    reject_scalars(g, &NAC_V_SCALE, &[-0.1, -1e-300], GainError::NonPositive, nac_check);
    let mut zero = g;
    zero.weights.scale = 0.0;
    assert_eq!(nac_check(zero), Ok(()));
}

#[test]
fn nac_not_diagonal() {
    reject_edits(NacGains::paper_rig(), &NAC_MATRICES, &OFF_DIAGONAL, GainError::NotDiagonal, nac_check);
}

/// X, the network's input dimension, must be 6n + 1 = 13 on the rig; checked before
/// the gains (so even valid gains cannot make a wrong X pass).
#[test]
fn nac_wrong_size() {
    let want = GainError::WrongSize("V (rows must be 6n + 1)");
    let g = NacGains::paper_rig();
    assert_rejected(Nac::<Rig, 2, 5, 7, 10, 12>::new(g, setup()).map(|_| ()), want, "X = 12");
    assert_rejected(Nac::<Rig, 2, 5, 7, 10, 14>::new(g, setup()).map(|_| ()), want, "X = 14");
    assert_rejected(Nac::<Rig, 2, 5, 7, 10, 1>::new(g, setup()).map(|_| ()), want, "X = 1");
    assert!(RigNac::new(g, setup()).is_ok());
}

// ---------------------------------------------------------------------------------
// ANN (84)–(88)

const ANN_K: [Pick<AnnGains<2, 10>, SMatrix<f64, 2, 2>>; 4] = [
    ("K1", |g| &mut g.k[0]),
    ("K2", |g| &mut g.k[1]),
    ("K3", |g| &mut g.k[2]),
    ("K4", |g| &mut g.k[3]),
];
const ANN_VECTORS: [Pick<AnnGains<2, 10>, SMatrix<f64, 2, 1>>; 5] = [
    ("Q", |g| &mut g.q[0]),
    ("Q", |g| &mut g.q[1]),
    ("Q", |g| &mut g.q[2]),
    ("Q", |g| &mut g.q[3]),
    ("gamma_i0", |g| &mut g.gamma_phi),
];
const ANN_GAMMA_PSI: [Pick<AnnGains<2, 10>, SMatrix<f64, 2, 2>>; 1] = [("gamma_ik", |g| &mut g.gamma_psi)];
const ANN_CENTRES: [Pick<AnnGains<2, 10>, SMatrix<f64, 10, 1>>; 1] = [("mu", |g| &mut g.centres)];
const ANN_SCALARS: [Pick<AnnGains<2, 10>, f64>; 2] = [("sigma^2", |g| &mut g.width2), ("delta", |g| &mut g.delta)];

fn ann_check(g: AnnGains<2, 10>) -> Result<(), GainError> {
    agree(g.validate(), Ann::<Rig, 2, 5, 10>::new(g, setup()).map(|_| ()))
}

#[test]
fn ann_non_finite() {
    let g = AnnGains::paper_rig();
    reject_edits(g, &ANN_K, &NON_FINITE_MATRIX, GainError::NonFinite, ann_check);
    reject_edits(g, &ANN_VECTORS, &NON_FINITE_VECTOR, GainError::NonFinite, ann_check);
    reject_edits(g, &ANN_GAMMA_PSI, &NON_FINITE_MATRIX, GainError::NonFinite, ann_check);
    reject_edits(g, &ANN_CENTRES, &NON_FINITE_VECTOR, GainError::NonFinite, ann_check);
    reject_scalars(g, &ANN_SCALARS, &NON_FINITE_SCALAR, GainError::NonFinite, ann_check);
}

/// Every entry of γ_ik (a full n × n matrix, not a diagonal gain) must be positive.
#[test]
fn ann_non_positive() {
    let g = AnnGains::paper_rig();
    reject_edits(g, &ANN_K, &NON_POSITIVE_MATRIX, GainError::NonPositive, ann_check);
    reject_edits(g, &ANN_VECTORS, &NON_POSITIVE_VECTOR, GainError::NonPositive, ann_check);
    let psi = [((0, 1), 0.0), ((1, 0), -0.05), ((1, 1), 0.0)];
    reject_edits(g, &ANN_GAMMA_PSI, &psi, GainError::NonPositive, ann_check);
    reject_scalars(g, &ANN_SCALARS, &NON_POSITIVE_SCALAR, GainError::NonPositive, ann_check);
}

/// Positive K1..K4 whose companion s⁴ + k4 s³ + k3 s² + k2 s + k1 is not Hurwitz are
/// refused (no positive definite P of (85) exists): all ones (roots with positive real
/// part) and k = 1, 1, 2, 1 (roots ±i, on the imaginary axis).
#[test]
fn ann_not_hurwitz() {
    for (joint, k) in [(0, [1.0, 1.0, 1.0, 1.0]), (1, [1.0, 1.0, 2.0, 1.0])] {
        let mut g = AnnGains::paper_rig();
        for (order, &value) in k.iter().enumerate() {
            g.k[order][(joint, joint)] = value;
        }
        assert_rejected(ann_check(g), GainError::NotHurwitz("K1..K4"), &format!("joint {joint}, k = {k:?}"));
    }
    assert!(fjr_controller::ann::companion_is_hurwitz([58320.0, 15336.0, 1908.0, 78.0]));
    assert!(fjr_controller::ann::lyapunov_companion([1.0, 1.0, 1.0, 1.0], [1.0; 4]).is_none());
}

/// `companion_is_hurwitz` agrees with the companion matrix's eigenvalues (all real
/// parts negative, by nalgebra's Schur decomposition) on a grid of positive k (each of
/// k1 … k4 in {0.3, 1.7, 5, 40}: 256 quartics, both outcomes, the third Routh–Hurwitz
/// condition deciding some) and refuses a zero coefficient (a root at 0) even where
/// the other conditions hold.
#[test]
fn ann_hurwitz_test_matches_the_eigenvalues() {
    let values = [0.3, 1.7, 5.0, 40.0];
    let (mut hurwitz, mut only_third) = (0, 0);
    for index in 0..256usize {
        let k = [0, 1, 2, 3].map(|d| values[(index >> (2 * d)) & 3]);
        let a = SMatrix::<f64, 4, 4>::from_fn(|row, col| if row == 3 { -k[col] } else if col == row + 1 { 1.0 } else { 0.0 });
        let stable = a.complex_eigenvalues().iter().all(|z| z.re < 0.0);
        assert_eq!(fjr_controller::ann::companion_is_hurwitz(k), stable, "k = {k:?}: eigenvalues {}", a.complex_eigenvalues());
        hurwitz += usize::from(stable);
        only_third += usize::from(!stable && k[3] * k[2] > k[1]);
    }
    assert!(hurwitz > 20 && only_third > 20, "{hurwitz} Hurwitz, {only_third} decided by the third condition");
    assert!(!fjr_controller::ann::companion_is_hurwitz([0.0, 1.0, 3.0, 1.0]), "k1 = 0: a root at 0");
}

#[test]
fn ann_not_diagonal() {
    reject_edits(AnnGains::paper_rig(), &ANN_K, &OFF_DIAGONAL, GainError::NotDiagonal, ann_check);
}

// ---------------------------------------------------------------------------------
// Setup and FlexibleParameters: through `validate` and every constructor

/// `Setup::validate` and all five constructors (with valid gains) report `want`.
fn reject_setup(s: Setup<2, 5>, want: GainError, context: &str) {
    let beta = Rig::nominal_base_parameters();
    assert_rejected(s.validate(), want, context);
    assert_rejected(Dcbd::<Rig, 2, 5>::new(DcbdGains::paper_rig(), s).map(|_| ()), want, &format!("DC-BD, {context}"));
    assert_rejected(Ajtf::<Rig, 2, 5>::new(AjtfGains::paper_rig(&beta), s).map(|_| ()), want, &format!("AJTF, {context}"));
    assert_rejected(Mb::<Rig, 2, 5>::new(MbGains::paper_rig(), s).map(|_| ()), want, &format!("MB, {context}"));
    assert_rejected(RigNac::new(NacGains::paper_rig(), s).map(|_| ()), want, &format!("NAC, {context}"));
    assert_rejected(Ann::<Rig, 2, 5, 10>::new(AnnGains::paper_rig(), s).map(|_| ()), want, &format!("ANN, {context}"));
}

/// The derivative filters' λ must be finite and positive (checked by every
/// constructor, whether or not it filters).
#[test]
fn setup_filter_bandwidth() {
    for (lambda, want) in [
        (0.0, GainError::NonPositive("lambda")),
        (-10.0, GainError::NonPositive("lambda")),
        (f64::NAN, GainError::NonFinite("lambda")),
        (f64::INFINITY, GainError::NonFinite("lambda")),
    ] {
        let s = Setup { filter: FilterSettings { lambda, ..FilterSettings::default() }, ..setup() };
        reject_setup(s, want, &format!("lambda = {lambda}"));
    }
}

#[test]
fn setup_non_finite() {
    for value in NON_FINITE_SCALAR {
        let mut s = setup();
        s.parameters.beta[2] = value;
        reject_setup(s, GainError::NonFinite("beta"), &format!("beta[2] = {value}"));
        let mut s = setup();
        s.period = value;
        reject_setup(s, GainError::NonFinite("T"), &format!("T = {value}"));
    }
}

#[test]
fn setup_non_positive() {
    for value in [0.0, -1e-3] {
        let mut s = setup();
        s.period = value;
        reject_setup(s, GainError::NonPositive("T"), &format!("T = {value}"));
    }
}

const FLEXIBLE: [Pick<FlexibleParameters<2>, SMatrix<f64, 2, 1>>; 3] =
    [("K", |f| &mut f.k), ("J", |f| &mut f.j), ("Fvm", |f| &mut f.fvm)];

/// The rig's setup with K, J, Fvm `f`.
fn with_flexible(f: FlexibleParameters<2>) -> Setup<2, 5> {
    let mut s = setup();
    s.parameters.flexible = f;
    s
}

/// `FlexibleParameters::validate`, and the same through a setup and the constructors.
fn flexible_check(f: FlexibleParameters<2>, want: GainError, context: &str) {
    assert_rejected(f.validate(), want, context);
    reject_setup(with_flexible(f), want, context);
}

#[test]
fn flexible_non_finite() {
    for &(name, pick) in &FLEXIBLE {
        for &(at, value) in &NON_FINITE_VECTOR {
            let mut f = FlexibleParameters::described::<Quanser2dof, 5>().unwrap();
            pick(&mut f)[at] = value;
            flexible_check(f, GainError::NonFinite(name), &format!("{name}{at:?} = {value}"));
        }
    }
}

/// K and J must be positive; Fvm only non-negative (a frictionless rotor is valid).
#[test]
fn flexible_non_positive() {
    for &(name, pick) in &FLEXIBLE[..2] {
        for &(at, value) in &NON_POSITIVE_VECTOR {
            let mut f = FlexibleParameters::described::<Quanser2dof, 5>().unwrap();
            pick(&mut f)[at] = value;
            flexible_check(f, GainError::NonPositive(name), &format!("{name}{at:?} = {value}"));
        }
    }
    let mut f = FlexibleParameters::described::<Quanser2dof, 5>().unwrap();
    f.fvm[1] = -1e-6;
    flexible_check(f, GainError::Negative("Fvm"), "Fvm = −1e-6");
    f.fvm[1] = 0.0;
    assert_eq!(f.validate(), Ok(()));
    assert_eq!(with_flexible(f).validate(), Ok(()));
}

// ---------------------------------------------------------------------------------
// TOML: the `serde` feature (on for the tests, see Cargo.toml)

/// The paper's Sec. 5.1 gains and Table 1 as TOML: parsed from text written out from
/// the paper, and round-tripped. Matrix gains are written as their diagonals (γ_ik row
/// by row), each a list or one number for all (`fjr_core::gain_format`).
#[cfg(feature = "serde")]
mod toml_text {
    use super::*;
    use serde::{de::DeserializeOwned, Serialize};

    /// `text` parses to `want` (numbers to 1e-12 relative: the defaults compute some
    /// entries, e.g. α1 = γβ1 and l = β0 − h), and `want` survives a round trip exactly.
    fn check<T: Serialize + DeserializeOwned + PartialEq + core::fmt::Debug>(text: &str, want: &T) {
        let parsed: T = toml::from_str(text).unwrap_or_else(|e| panic!("{e}"));
        let (a, b) = (toml::Value::try_from(&parsed).unwrap(), toml::Value::try_from(want).unwrap());
        assert_close(&a, &b, "");
        let written = toml::to_string(want).unwrap();
        assert_eq!(&toml::from_str::<T>(&written).unwrap(), want, "round trip of\n{written}");
    }

    fn assert_close(a: &toml::Value, b: &toml::Value, path: &str) {
        use toml::Value::{Array, Float, Table};
        match (a, b) {
            (Float(x), Float(y)) => assert!((x - y).abs() <= 1e-12 * y.abs().max(1.0), "{path}: {x} vs {y}"),
            (Array(x), Array(y)) => {
                assert_eq!(x.len(), y.len(), "{path}");
                for (i, (x, y)) in x.iter().zip(y).enumerate() {
                    assert_close(x, y, &format!("{path}[{i}]"));
                }
            }
            (Table(x), Table(y)) => {
                assert_eq!(x.keys().collect::<Vec<_>>(), y.keys().collect::<Vec<_>>(), "{path}");
                for (k, x) in x {
                    assert_close(x, &y[k], &format!("{path}.{k}"));
                }
            }
            _ => assert_eq!(a, b, "{path}"),
        }
    }

    #[test]
    fn dcbd_paper_gains_from_toml() {
        let text = r#"
            lambda = [0.5, 4.333]
            kp_zeta = [7.125, 1.825]
            kd_zeta = [7.8, 0.55]
            ks = [12.0, 0.7]
        "#;
        check(text, &DcbdGains::paper_rig());
    }

    /// Bounds β0 ± h, h = [0.05, 0.005, 0.005, 0.02, 0.001] (MISPRINTS "(82)").
    #[test]
    fn ajtf_paper_gains_from_toml() {
        let text = r#"
            k_ld = [1.4, 0.5]
            k_tau_d = [0.7, 0.08]
            lambda = [8.0, 10.0]
            lambda_tau = [9.0, 13.0]
            gamma2 = [0.03, 0.03, 0.01, 0.02, 0.03]
            lower = [0.157184, 0.01258, 0.008163, -0.013158, 0.036675]
            upper = [0.257184, 0.02258, 0.018163, 0.026842, 0.038675]
            rho = 0.01
            eps2 = 0.001
        "#;
        check(text, &ajtf());
    }

    const OUTPUT: &str = r#"
        kp0 = [1.1, 0.08]
        kp = [2.0, 1.5]
        kd = [0.1, 0.05]
        alpha1 = [0.576, 0.12]
        alpha2 = [80.0, 10.0]
        beta1 = [2.4, 0.5]
        beta2 = [3.0, 0.8]
    "#;

    /// α1 = γβ1 with γ = 0.24.
    #[test]
    fn mb_paper_gains_from_toml() {
        check(OUTPUT, &MbGains::paper_rig());
    }

    /// V's distribution and scale are this crate's choice (the paper prints none).
    #[test]
    fn nac_paper_gains_from_toml() {
        let text = format!(
            r#"
            alpha = [45.0, 40.0]
            delta = [0.01, 0.01]
            kappa = 15.0
            n = 0.22
            gamma_theta = [0.005, 0.0004, 0.004, 0.005, 0.0009, 0.0008, 0.0008]
            gamma = 0.24
            k_theta = [9.358730, 4.212811]
            v = {{ seed = 1, distribution = "uniform", scale = 0.1 }}
            [output]
            {OUTPUT}
        "#
        );
        check(&text, &NacGains::paper_rig());
    }

    #[test]
    fn ann_paper_gains_from_toml() {
        let text = r#"
            k = [[58320.0, 233280.0], [15336.0, 30672.0], 1908.0, 78.0]
            q = [[1000.0, 1000.0], 10.0, 10.0, 10.0]
            gamma_phi = [5.0, 10.0]
            gamma_psi = [0.01, 0.05, 0.05, 0.01]
            centres = 0
            width2 = 10.0
            delta = 0.01
        "#;
        check(text, &AnnGains::paper_rig());
    }

    /// The written form: a diagonal gain as its diagonal, γ_ik row by row (γ12 is row 1,
    /// column 2), one number for every entry.
    #[test]
    fn gains_are_written_by_diagonal_and_row() {
        let mut g = AnnGains::paper_rig();
        g.gamma_psi = SMatrix::from([[1.0, 3.0], [2.0, 4.0]]); // columns: γ11 = 1, γ12 = 2
        let written = toml::Value::try_from(g).unwrap();
        assert_eq!(written["gamma_psi"], toml::Value::try_from([1.0, 2.0, 3.0, 4.0]).unwrap());
        assert_eq!(written["k"][0], toml::Value::try_from([58320.0, 233280.0]).unwrap());
        let read: AnnGains<2, 10> = toml::from_str(&toml::to_string(&g).unwrap().replace("gamma_psi = [1.0, 2.0, 3.0, 4.0]", "gamma_psi = 7")).unwrap();
        assert_eq!(read.gamma_psi, SMatrix::<f64, 2, 2>::repeat(7.0));
        assert_eq!(read.k, g.k);
    }

    /// One number for every entry may come as a float or as a signed or unsigned integer
    /// (TOML gives i64, other formats u64).
    #[test]
    fn one_number_of_any_numeric_type_fills_every_entry() {
        use serde::de::{value::Error, IntoDeserializer};
        let from_u64: nalgebra::SVector<f64, 3> = fjr_core::gain_format::entries::deserialize(IntoDeserializer::<Error>::into_deserializer(5u64)).unwrap();
        let from_i64: nalgebra::SVector<f64, 3> = fjr_core::gain_format::entries::deserialize(IntoDeserializer::<Error>::into_deserializer(-5i64)).unwrap();
        let from_f64: SMatrix<f64, 2, 2> = fjr_core::gain_format::diagonal::deserialize(IntoDeserializer::<Error>::into_deserializer(0.5f64)).unwrap();
        assert_eq!((from_u64, from_i64), (nalgebra::SVector::repeat(5.0), nalgebra::SVector::repeat(-5.0)));
        assert_eq!(from_f64, SMatrix::<f64, 2, 2>::identity() * 0.5);
    }

    /// A list of the wrong length, a key that is no gain and a missing gain are errors
    /// that say so.
    #[test]
    fn malformed_gains_are_refused_with_the_reason() {
        let dcbd = |text: &str| toml::from_str::<DcbdGains<2>>(text).unwrap_err().to_string();
        let e = dcbd("lambda = [1.0, 2.0, 3.0]\nkp_zeta = 1\nkd_zeta = 1\nks = 1\n");
        assert!(e.contains("invalid length 3, expected one number or a list of 2"), "{e}");
        let e = dcbd("lambda = [1.0]\nkp_zeta = 1\nkd_zeta = 1\nks = 1\n");
        assert!(e.contains("invalid length 1, expected one number or a list of 2"), "{e}");
        let e = dcbd("lambda = 1\nkp_zeta = 1\nkd_zeta = 1\nks = 1\nkz = 2\n");
        assert!(e.contains("unknown field `kz`"), "{e}");
        let e = dcbd("lambda = 1\nkp_zeta = 1\nkd_zeta = 1\n");
        assert!(e.contains("missing field `ks`"), "{e}");
        let e = dcbd("lambda = 'fast'\nkp_zeta = 1\nkd_zeta = 1\nks = 1\n");
        assert!(e.contains("expected one number or a list of 2"), "{e}");
        let e = toml::from_str::<AnnGains<2, 10>>(&toml::to_string(&AnnGains::paper_rig()).unwrap().replace("q = [", "q = [1.0, ")).unwrap_err();
        assert!(e.to_string().contains("invalid length 5, expected a list of 4 items"), "{e}");
    }

    /// Table 1: K = (θ10, θ11), J = (θ4, θ5), Fvm = (θ8, θ9).
    #[test]
    fn table1_flexible_parameters_from_toml() {
        let text = r#"
            k = [9.358730, 4.212811]
            j = [0.216776, 0.216776]
            fvm = [0.002959, 0.135564]
        "#;
        check(text, &FlexibleParameters::described::<Quanser2dof, 5>().unwrap());
    }
}

#[test]
fn the_nacs_paper_k_theta_is_the_rigs_described_stiffness() {
    // Sec. 5.1 sets the gain Kθ of (44) to Table 1's K, which the rig's description carries.
    let k = FlexibleParameters::described::<Rig, 5>().unwrap().k;
    assert_eq!(NacGains::paper_rig().k_theta, SMatrix::from_diagonal(&k));
}

#[test]
fn described_flexible_parameters_name_the_joint_without_data() {
    assert_eq!(FlexibleParameters::described::<fjr_robots::generated::ScaraRrpr, 12>(), Err("shoulder"));
    let f = FlexibleParameters::described::<Rig, 5>().unwrap();
    assert_eq!((f.k[0], f.j[1], f.fvm[1]), (9.358730, 0.216776, 0.135564), "Table 1: θ10, θ5, θ9");
}
