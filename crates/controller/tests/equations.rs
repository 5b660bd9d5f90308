//! DC-BD (78)–(79), AJTF (80)–(83), ANN (84)–(88) and the NAC's analytic q̇md, q̈md
//! (after (44)) sample by sample against recomputations written out here from the
//! readings of `docs/equations.md` and the paper's Sec. 5.1 (the rig's M, C, Fvl, J,
//! Fvm, K in closed form from Table 1, their time derivatives by hand for q⃛l and the
//! ANN's f_y, the printed regressors Φτs and Φτ in the paper's column layout, the
//! analytic derivative signals by forward-mode time jets) — not through the
//! controllers' own helpers or the generated model (only the SCARA gravity check takes g from the generated model, the
//! filtered AJTF's and ANN's replica filters are the crate's tested `DerivativeFilter`,
//! and the ANN's P is the controller's, its Lyapunov residual checked here).

use fjr_controller::JointState;
use fjr_controller::{
    Ajtf, AjtfGains, Ann, AnnGains, Controller, Dcbd, DcbdGains, DerivativeFilter, DerivativeSource,
    Discretization, FilterSettings, FlexibleParameters, Jet, Measurement, Nac, NacGains, RobotParameters, Setup,
};
use fjr_robots::generated::{Quanser2dof, ScaraRrpr};
use fjr_robots::RigidDynamics;
use nalgebra::{Matrix2, Matrix4, SMatrix, SVector, Vector2, Vector4};
use proptest::prelude::*;

type V2 = Vector2<f64>;

/// Table 1, θ1 … θ11 (`TH[0]` is θ1).
const TH: [f64; 11] =
    [0.207184, 0.017580, 0.013163, 0.216776, 0.216776, 0.006842, 0.037675, 0.002959, 0.135564, 9.358730, 4.212811];

fn diag(a: f64, b: f64) -> Matrix2<f64> {
    Matrix2::new(a, 0.0, 0.0, b)
}

fn v2(a: f64, b: f64) -> V2 {
    V2::new(a, b)
}

/// The rig as Sec. 5.1 prints it: β = (θ1, θ2, θ3, θ6, θ7), K = (θ10, θ11),
/// J = (θ4, θ5), Fvm = (θ8, θ9), at sample period `period`.
fn rig_setup(period: f64, derivatives: DerivativeSource) -> Setup<2, 5> {
    Setup {
        parameters: RobotParameters {
            beta: SVector::from([TH[0], TH[1], TH[2], TH[5], TH[6]]),
            flexible: FlexibleParameters { k: v2(TH[9], TH[10]), j: v2(TH[3], TH[4]), fvm: v2(TH[7], TH[8]) },
        },
        period,
        derivatives,
        filter: FilterSettings::default(),
    }
}

/// M(q) of Sec. 5.1.
fn rig_mass(q: &V2) -> Matrix2<f64> {
    let c2 = q[1].cos();
    Matrix2::new(TH[0] + 2.0 * TH[1] * c2, TH[2] + TH[1] * c2, TH[2] + TH[1] * c2, TH[2])
}

/// C(q, q̇) of Sec. 5.1.
fn rig_coriolis(q: &V2, qd: &V2) -> Matrix2<f64> {
    let s2 = q[1].sin();
    Matrix2::new(-TH[1] * s2 * qd[1], -TH[1] * s2 * (qd[0] + qd[1]), TH[1] * s2 * qd[0], 0.0)
}

/// Largest entry of |a − b| relative to max(1, |b|).
fn rel_err<const R: usize, const C: usize>(a: &SMatrix<f64, R, C>, b: &SMatrix<f64, R, C>) -> f64 {
    (a - b).amax() / b.amax().max(1.0)
}

// ---------------------------------------------------------------------------------
// DC-BD

/// (78)–(79) as `docs/equations.md` reads them, with general matrix inverses (no use
/// of the gains being diagonal), for the rig: ζ = qm − ql, ζ̇ given.
fn dcbd_law(g: &DcbdGains<2>, m: &Measurement<2>, r: &Jet<SVector<f64, 2>, 5>, zeta_d: &V2) -> V2 {
    dcbd_law_with_errors(g, m, r, zeta_d, (r[0] - m.state.ql, r[1] - m.state.qld))
}

/// (78)–(79) with `(e, ed)` in the places of q̃l, q̃̇l: the read law with the tracking
/// errors, the printed one (tildes lost, MISPRINTS "(79)") with (q̇l, q̇l).
fn dcbd_law_with_errors(g: &DcbdGains<2>, m: &Measurement<2>, r: &Jet<SVector<f64, 2>, 5>, zeta_d: &V2, (e, ed): (V2, V2)) -> V2 {
    let k = diag(TH[9], TH[10]);
    let j = diag(TH[3], TH[4]);
    let fvm = diag(TH[7], TH[8]);
    let fvl = diag(TH[5], TH[6]);
    let k_kp = k + g.kp_zeta;
    let tau_d = rig_mass(&r[0]) * (r[2] + g.lambda * ed)
        + rig_coriolis(&r[0], &r[1]) * (r[1] + g.lambda * e)
        + fvl * r[1]
        + k * k_kp.try_inverse().unwrap() * (j * (r[2] + g.lambda * ed) + fvm * m.state.qmd)
        + g.ks * (ed + g.lambda * e);
    let zeta = m.state.qm - m.state.ql;
    k.try_inverse().unwrap() * k_kp * tau_d - g.kp_zeta * zeta - g.kd_zeta * zeta_d
}

/// Hand-picked DC-BD gains, different on each joint (and not the paper's).
fn dcbd_gains() -> DcbdGains<2> {
    DcbdGains { lambda: diag(0.7, 3.1), kp_zeta: diag(5.5, 2.25), kd_zeta: diag(1.3, 0.45), ks: diag(9.0, 1.7) }
}

fn meas(t: f64, ql: V2, qld: V2, qm: V2, qmd: V2) -> Measurement<2> {
    Measurement { t, state: JointState { ql, qld, qm, qmd } }
}

fn jet(q: V2, qd: V2, qdd: V2) -> Jet<SVector<f64, 2>, 5> {
    Jet([q, qd, qdd, v2(0.4, -0.9), v2(-2.0, 1.5)])
}

/// `step` is (78)–(79) exactly: ζ̇ = 0 on the first sample, the backward difference
/// (ζ(k) − ζ(k−1))/T of the setup's T afterwards, and again 0 after `reset`.
#[test]
fn dcbd_step_is_eqs_78_79() {
    let period = 2.5e-3;
    let g = dcbd_gains();
    let mut c = Dcbd::<Quanser2dof, 2, 5>::new(g, rig_setup(period, DerivativeSource::Analytic)).unwrap();
    let r1 = jet(v2(0.31, -0.42), v2(0.8, -1.1), v2(-0.6, 2.3));
    let m1 = meas(0.0, v2(0.25, -0.37), v2(0.65, -0.9), v2(0.28, -0.33), v2(0.7, -1.2));
    let tau1 = c.step(&m1, &r1);
    let want1 = dcbd_law(&g, &m1, &r1, &V2::zeros());
    assert!(rel_err(&tau1, &want1) < 1e-12, "first sample: {tau1} vs {want1}");

    let r2 = jet(v2(0.33, -0.45), v2(0.78, -1.05), v2(-0.55, 2.2));
    let m2 = meas(period, v2(0.252, -0.372), v2(0.66, -0.93), v2(0.2835, -0.3345), v2(0.72, -1.18));
    let tau2 = c.step(&m2, &r2);
    let zeta_d = ((m2.state.qm - m2.state.ql) - (m1.state.qm - m1.state.ql)) / period;
    let want2 = dcbd_law(&g, &m2, &r2, &zeta_d);
    assert!(rel_err(&tau2, &want2) < 1e-12, "second sample: {tau2} vs {want2}");
    // The ζ̇ term is really exercised: dropping it moves τm by more than the tolerance.
    assert!((want2 - dcbd_law(&g, &m2, &r2, &V2::zeros())).amax() > 1e-3);

    // After reset the first sample again has ζ̇ = 0 (not (ζ1 − ζ2)/T from the old ζ).
    c.reset();
    let tau3 = c.step(&m1, &r1);
    assert!(rel_err(&tau3, &want1) < 1e-12, "after reset: {tau3} vs {want1}");
}

/// (79) read with tildes: on the reference (ql = qld, q̇l = q̇ld) the Λ and Ks terms
/// act on zero errors, so DC-BD's torque is the same for any Λ, Ks (the desired
/// compensation reduces to the inverse dynamics). The printed (79) (Λq̇l, Ks(q̇l +
/// Λq̇l)) keeps them: between the two gain sets it moves τm by more than 1e-2.
#[test]
fn dcbd_torque_on_the_reference_does_not_depend_on_lambda_or_ks() {
    let g1 = dcbd_gains();
    let g2 = DcbdGains { lambda: diag(4.0, 0.2), ks: diag(0.3, 12.0), ..g1 };
    let r = jet(v2(0.31, -0.42), v2(0.8, -1.1), v2(-0.6, 2.3));
    let m = meas(0.0, r[0], r[1], v2(0.34, -0.38), v2(0.7, -1.2));
    let step = |g| Dcbd::<Quanser2dof, 2, 5>::new(g, rig_setup(1e-3, DerivativeSource::Analytic)).unwrap().step(&m, &r);
    let (tau1, tau2) = (step(g1), step(g2));
    assert!(rel_err(&tau1, &tau2) < 1e-12, "Λ, Ks act on the reference: {tau1} vs {tau2}");
    let printed = |g: &DcbdGains<2>| dcbd_law_with_errors(g, &m, &r, &V2::zeros(), (m.state.qld, m.state.qld));
    assert!((printed(&g1) - printed(&g2)).amax() > 1e-2, "printed (79): {} vs {}", printed(&g1), printed(&g2));
    assert!((tau1 - printed(&g1)).amax() > 1e-2, "the printed (79) is not what is implemented");
}

/// With gravity (the SCARA's prismatic joint): at a static equilibrium on a reference
/// at rest — q = qld, q̇ = 0, K(qm − ql) = g(qld) — DC-BD commands exactly the torque
/// that holds it, τm = K ζ = g(qld) (rotor equation (2) at rest), so g(qld) is in (79).
#[test]
fn dcbd_holds_a_static_equilibrium_under_gravity() {
    let setup = Setup::nominal::<ScaraRrpr>(FlexibleParameters::<4>::uniform(150.0, 0.05, 0.2));
    let d = |a: [f64; 4]| SMatrix::<f64, 4, 4>::from_diagonal(&SVector::from(a));
    let g = DcbdGains { lambda: d([1.0, 2.0, 3.0, 4.0]), kp_zeta: d([5.0, 6.0, 7.0, 8.0]), kd_zeta: d([0.5, 0.6, 0.7, 0.8]), ks: d([2.0, 3.0, 4.0, 5.0]) };
    let mut c = Dcbd::<ScaraRrpr, 4, 12>::new(g, setup).unwrap();
    let q = SVector::from([0.3, -0.6, 0.05, 1.1]);
    let grav = ScaraRrpr::gravity(&setup.parameters.beta, &q);
    assert!(grav.amax() > 1.0, "the SCARA has gravity: {grav}");
    let qm = q + grav.component_div(&setup.parameters.flexible.k);
    let z = SVector::zeros();
    let m = Measurement { t: 0.0, state: JointState { ql: q, qld: z, qm, qmd: z } };
    for _ in 0..3 {
        let tau = c.step(&m, &Jet::at_rest(q));
        assert!(rel_err(&tau, &grav) < 1e-12, "{tau} vs g = {grav}");
    }
}

/// A state vector component in a range of the rig's operation.
fn comp(range: f64) -> impl Strategy<Value = f64> {
    -range..range
}

fn vec2(range: f64) -> impl Strategy<Value = V2> {
    (comp(range), comp(range)).prop_map(|(a, b)| v2(a, b))
}

fn pos_diag() -> impl Strategy<Value = Matrix2<f64>> {
    (0.05..20.0f64, 0.05..20.0f64).prop_map(|(a, b)| diag(a, b))
}

fn dcbd_gains_strategy() -> impl Strategy<Value = DcbdGains<2>> {
    (pos_diag(), pos_diag(), pos_diag(), pos_diag())
        .prop_map(|(lambda, kp_zeta, kd_zeta, ks)| DcbdGains { lambda, kp_zeta, kd_zeta, ks })
}

fn measurement_strategy() -> impl Strategy<Value = Measurement<2>> {
    (vec2(1.6), vec2(3.0), vec2(0.2), vec2(3.0))
        .prop_map(|(ql, qld, dz, qmd)| meas(0.0, ql, qld, ql + dz, qmd))
}

fn reference_strategy() -> impl Strategy<Value = Jet<SVector<f64, 2>, 5>> {
    (vec2(1.6), vec2(2.2), vec2(5.0)).prop_map(|(q, qd, qdd)| jet(q, qd, qdd))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// (78)–(79) on random states, references and gains, over two samples (ζ̇ = 0,
    /// then the backward difference).
    #[test]
    fn dcbd_matches_eqs_78_79_on_random_states(
        g in dcbd_gains_strategy(),
        m1 in measurement_strategy(),
        m2 in measurement_strategy(),
        r1 in reference_strategy(),
        r2 in reference_strategy(),
    ) {
        let period = 1e-3;
        let mut c = Dcbd::<Quanser2dof, 2, 5>::new(g, rig_setup(period, DerivativeSource::Analytic)).unwrap();
        let tau1 = c.step(&m1, &r1);
        let want1 = dcbd_law(&g, &m1, &r1, &V2::zeros());
        prop_assert!(rel_err(&tau1, &want1) < 1e-12, "{} vs {}", tau1, want1);
        let tau2 = c.step(&m2, &r2);
        let want2 = dcbd_law(&g, &m2, &r2, &(((m2.state.qm - m2.state.ql) - (m1.state.qm - m1.state.ql)) / period));
        prop_assert!(rel_err(&tau2, &want2) < 1e-12, "{} vs {}", tau2, want2);
    }
}

// ---------------------------------------------------------------------------------
// AJTF

/// Hand-picked AJTF gains, different on each joint (bounds set per test).
fn ajtf_gains(lower: SVector<f64, 5>, upper: SVector<f64, 5>, rho: f64, eps2: f64) -> AjtfGains<2, 5> {
    AjtfGains {
        k_ld: diag(1.7, 0.6),
        k_tau_d: diag(0.9, 0.15),
        lambda: diag(6.0, 11.0),
        lambda_tau: diag(7.5, 14.0),
        gamma2: SVector::from([0.8, 2.5, 3.0, 1.5, 4.0]),
        lower,
        upper,
        rho,
        eps2,
    }
}

/// vl, v̇l, rl of docs/equations.md §3 (AJTF), from el = ql − qld.
struct LinkErrors {
    vl: V2,
    vld: V2,
    rl: V2,
}

fn link_errors(g: &AjtfGains<2, 5>, m: &Measurement<2>, r: &Jet<SVector<f64, 2>, 5>) -> LinkErrors {
    let (el, eld) = (m.state.ql - r[0], m.state.qld - r[1]);
    let vl = r[1] - g.lambda * el;
    let vld = r[2] - g.lambda * eld;
    LinkErrors { vl, vld, rl: m.state.qld - vl }
}

/// A scalar signal with its first two time derivatives: evaluating an expression on
/// these applies the product and chain rules (forward-mode differentiation), an
/// independent recomputation of the analytic derivative signals (the controllers use
/// the generator's symbolic jets and hand-written chain rules).
#[derive(Clone, Copy, Debug, PartialEq)]
struct TimeJet {
    v: f64,
    d: f64,
    dd: f64,
}

impl core::ops::Add for TimeJet {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self { v: self.v + o.v, d: self.d + o.d, dd: self.dd + o.dd }
    }
}

impl core::ops::Sub for TimeJet {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Self { v: self.v - o.v, d: self.d - o.d, dd: self.dd - o.dd }
    }
}

impl core::ops::Mul for TimeJet {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        Self { v: self.v * o.v, d: self.d * o.v + self.v * o.d, dd: self.dd * o.v + 2.0 * self.d * o.d + self.v * o.dd }
    }
}

impl core::ops::Mul<f64> for TimeJet {
    type Output = Self;
    fn mul(self, c: f64) -> Self {
        Self { v: self.v * c, d: self.d * c, dd: self.dd * c }
    }
}

/// What the rig's regressor is evaluated on: numbers, or [`TimeJet`]s.
trait Signal: Copy + core::ops::Add<Output = Self> + core::ops::Sub<Output = Self> + core::ops::Mul<Output = Self> + core::ops::Mul<f64, Output = Self> {
    fn constant(x: f64) -> Self;
    fn sin(self) -> Self;
    fn cos(self) -> Self;
}

impl Signal for f64 {
    fn constant(x: f64) -> Self {
        x
    }
    fn sin(self) -> Self {
        f64::sin(self)
    }
    fn cos(self) -> Self {
        f64::cos(self)
    }
}

impl Signal for TimeJet {
    fn constant(x: f64) -> Self {
        Self { v: x, d: 0.0, dd: 0.0 }
    }
    fn sin(self) -> Self {
        let (s, c) = (self.v.sin(), self.v.cos());
        Self { v: s, d: c * self.d, dd: -s * self.d * self.d + c * self.dd }
    }
    fn cos(self) -> Self {
        let (s, c) = (self.v.sin(), self.v.cos());
        Self { v: c, d: -s * self.d, dd: -c * self.d * self.d - s * self.dd }
    }
}

/// The jets (x, ẋ, ẍ) of the two components of a vector signal.
fn jets(x: V2, xd: V2, xdd: V2) -> [TimeJet; 2] {
    [0, 1].map(|i| TimeJet { v: x[i], d: xd[i], dd: xdd[i] })
}

/// The rig's Slotine–Li regressor Y(q, q̇, v, v̇) as printed in Sec. 5.1 (Φτs of
/// (80); columns θ1, θ2, θ3, θ6, θ7), by rows.
fn slotine_li<T: Signal>(q2: T, qd: [T; 2], v: [T; 2], vd: [T; 2]) -> [[T; 5]; 2] {
    let (s2, c2, z) = (q2.sin(), q2.cos(), T::constant(0.0));
    let y12 = c2 * vd[0] * 2.0 + c2 * vd[1] - s2 * v[1] * (qd[0] + qd[1]) - s2 * v[0] * qd[1];
    [[vd[0], y12, vd[1], v[0], z], [z, s2 * qd[0] * v[0] + c2 * vd[0], vd[0] + vd[1], z, v[1]]]
}

/// Φτs(ql, q̇l, vl, v̇l) as printed in Sec. 5.1 (columns θ1, θ2, θ3, θ6, θ7).
fn phi_tau_s(m: &Measurement<2>, le: &LinkErrors) -> SMatrix<f64, 2, 5> {
    let y = slotine_li(m.state.ql[1], [m.state.qld[0], m.state.qld[1]], [le.vl[0], le.vl[1]], [le.vld[0], le.vld[1]]);
    SMatrix::from_fn(|i, j| y[i][j])
}

/// The unprojected rate of (81): −Γ2 Φτsᵀ rl.
fn ajtf_rate(g: &AjtfGains<2, 5>, m: &Measurement<2>, r: &Jet<SVector<f64, 2>, 5>) -> SVector<f64, 5> {
    let le = link_errors(g, m, r);
    -SMatrix::<f64, 5, 5>::from_diagonal(&g.gamma2) * phi_tau_s(m, &le).transpose() * le.rl
}

/// The rig AJTF's derivative filters, rebuilt here from docs/equations.md §3–§5: λ = 10 rad/s,
/// zero-order hold at T; q̈l = G1²(ql) (75), τ̇sd = G1(τsd), v̇τ = G1(vτ) (74).
struct RigFilters {
    qdd: DerivativeFilter<2, 2>,
    tau_sd: DerivativeFilter<2, 1>,
    v_tau: DerivativeFilter<2, 1>,
}

fn rig_filter<const S: usize>(period: f64) -> DerivativeFilter<2, S> {
    DerivativeFilter::new(10.0, period, Discretization::Zoh).unwrap()
}

impl RigFilters {
    fn new(period: f64) -> Self {
        Self { qdd: rig_filter(period), tau_sd: rig_filter(period), v_tau: rig_filter(period) }
    }
}

/// The terms of (83) at one sample.
struct TorqueTerms {
    /// τm = Φτ(θτ + Δμ) − KτD rτ (the implemented reading, MISPRINTS "(83)").
    tau: V2,
    /// Φτ Δμ alone, Δμ = −ρ s/‖s‖ if ‖s‖ > ε2, −(ρ/ε2) s otherwise.
    robust: V2,
    /// ‖s‖ = ‖Φτᵀ rτ‖.
    s_norm: f64,
    /// rτ = τ̇s − vτ.
    r_tau: V2,
    /// The q̈l of Φτ's first columns.
    qdd: V2,
    /// The v̇τ of Φτ's last columns.
    v_tau_d: V2,
}

/// τm of (83) at a sample with Φτ's signals q̈l, vτ, v̇τ given, written out in the
/// paper's 10-column layout: θτ = [θ4 θ5 θ8 θ9 1 1 θ8/θ10 θ9/θ11 θ4/θ10 θ5/θ11] and
/// Φτ's rows [q̈l1 0 q̇l1 0 τs1 0 vτ1 0 v̇τ1 0], [0 q̈l2 0 q̇l2 0 τs2 0 vτ2 0 v̇τ2]
/// (docs/equations.md §3: q̈l in the first columns).
fn ajtf_torque(g: &AjtfGains<2, 5>, m: &Measurement<2>, (qdd, v_tau, v_tau_d): (V2, V2, V2)) -> TorqueTerms {
    let k = diag(TH[9], TH[10]);
    let tau_s = k * (m.state.qm - m.state.ql);
    let r_tau = k * (m.state.qmd - m.state.qld) - v_tau;
    let theta_tau = SVector::<f64, 10>::from([
        TH[3], TH[4], TH[7], TH[8], 1.0, 1.0, TH[7] / TH[9], TH[8] / TH[10], TH[3] / TH[9], TH[4] / TH[10],
    ]);
    let mut phi = SMatrix::<f64, 2, 10>::zeros();
    for i in 0..2 {
        for (block, sig) in [qdd, m.state.qld, tau_s, v_tau, v_tau_d].iter().enumerate() {
            phi[(i, 2 * block + i)] = sig[i];
        }
    }
    let s = phi.transpose() * r_tau;
    let delta_mu = if s.norm() > g.eps2 { -s * (g.rho / s.norm()) } else { -s * (g.rho / g.eps2) };
    let robust = phi * delta_mu;
    TorqueTerms { tau: phi * theta_tau + robust - g.k_tau_d * r_tau, robust, s_norm: s.norm(), r_tau, qdd, v_tau_d }
}

/// τm of (80), (83) for the filtered (rig) AJTF with estimate θ̂, advancing `f`.
fn ajtf_filtered_torque(g: &AjtfGains<2, 5>, theta: &SVector<f64, 5>, m: &Measurement<2>, r: &Jet<SVector<f64, 2>, 5>, f: &mut RigFilters) -> TorqueTerms {
    let le = link_errors(g, m, r);
    let tau_s = diag(TH[9], TH[10]) * (m.state.qm - m.state.ql);
    let tau_sd = phi_tau_s(m, &le) * theta - g.k_ld * le.rl;
    let qdd = f.qdd.update(m.state.ql);
    let v_tau = f.tau_sd.update(tau_sd) - g.lambda_tau * (tau_s - tau_sd);
    let v_tau_d = f.v_tau.update(v_tau);
    ajtf_torque(g, m, (qdd, v_tau, v_tau_d))
}

/// τm of (80), (83) for the analytic AJTF with estimate θ̂ (no component held by
/// (82)), by [`TimeJet`]s: q̈l, q⃛l of the rig by hand ([`rig_link_jet`]), the jets of
/// el = ql − qld, vl = q̇ld − Λel, v̇l, rl = q̇l − vl, Y = Φτs on them, θ̂̇ = −Γ2 Yᵀ rl
/// (whose derivative is θ̂̈), τsd = Y θ̂ − K_LD rl; then vτ = τ̇sd − Λτ(τs − τsd),
/// v̇τ = τ̈sd − Λτ(τ̇s − τ̇sd).
fn ajtf_analytic_torque(g: &AjtfGains<2, 5>, theta: &SVector<f64, 5>, m: &Measurement<2>, r: &Jet<SVector<f64, 2>, 5>) -> TorqueTerms {
    let k = diag(TH[9], TH[10]);
    let (qdd, qddd) = rig_link_jet(m);
    let q2 = TimeJet { v: m.state.ql[1], d: m.state.qld[1], dd: qdd[1] };
    let qd = jets(m.state.qld, qdd, qddd);
    let el = jets(m.state.ql - r[0], m.state.qld - r[1], qdd - r[2]);
    let eld = jets(m.state.qld - r[1], qdd - r[2], qddd - r[3]);
    let (ref_v, ref_vd) = (jets(r[1], r[2], r[3]), jets(r[2], r[3], r[4]));
    let vl = [0, 1].map(|i| ref_v[i] - el[i] * g.lambda[(i, i)]);
    let vld = [0, 1].map(|i| ref_vd[i] - eld[i] * g.lambda[(i, i)]);
    let rl = [0, 1].map(|i| qd[i] - vl[i]);
    let y = slotine_li(q2, qd, vl, vld);
    let theta_jet: [TimeJet; 5] = core::array::from_fn(|c| {
        let rate = (y[0][c] * rl[0] + y[1][c] * rl[1]) * -g.gamma2[c];
        TimeJet { v: theta[c], d: rate.v, dd: rate.d }
    });
    let tau_sd = [0, 1].map(|i| (0..5).fold(rl[i] * -g.k_ld[(i, i)], |acc, c| acc + y[i][c] * theta_jet[c]));
    let (tau_s, tau_s_d) = (k * (m.state.qm - m.state.ql), k * (m.state.qmd - m.state.qld));
    let v_tau = V2::from_fn(|i, _| tau_sd[i].d - g.lambda_tau[(i, i)] * (tau_s[i] - tau_sd[i].v));
    let v_tau_d = V2::from_fn(|i, _| tau_sd[i].dd - g.lambda_tau[(i, i)] * (tau_s_d[i] - tau_sd[i].d));
    ajtf_torque(g, m, (qdd, v_tau, v_tau_d))
}

/// A hand-picked sample off the reference (every error and rate non-zero).
fn ajtf_sample() -> (Measurement<2>, Jet<SVector<f64, 2>, 5>) {
    let m = meas(0.0, v2(0.35, -0.2), v2(0.5, 0.9), v2(0.36, -0.17), v2(0.62, 0.7));
    (m, jet(v2(0.3, -0.25), v2(0.55, 1.0), v2(-1.2, 0.8)))
}

/// The hand-picked sample moved along smooth paths for `k` samples of `period`, so
/// that filtered derivatives (AJTF's q̈l, τ̇sd, v̇τ; ANN's q̈l, q⃛l) become non-zero;
/// the samples of every multi-sample test here.
fn sample_path(k: usize, period: f64) -> (Measurement<2>, Jet<SVector<f64, 2>, 5>) {
    let (m0, r0) = ajtf_sample();
    let t = k as f64 * period;
    let wave = |a: V2, w: f64| a * (w * t).sin();
    let m = Measurement { t, state: JointState { ql: m0.state.ql + m0.state.qld * t + wave(v2(0.02, -0.03), 7.0), qld: m0.state.qld + wave(v2(0.4, 0.3), 5.0), qm: m0.state.qm + m0.state.qmd * t + wave(v2(0.025, -0.02), 9.0), qmd: m0.state.qmd + wave(v2(-0.3, 0.5), 6.0) } };
    (m, jet(r0[0] + r0[1] * t, r0[1] + r0[2] * t, r0[2] + wave(v2(1.0, -0.5), 3.0)))
}

/// (80), (83) and Δμ, sample by sample over 200 samples of the filtered (rig) AJTF,
/// against [`ajtf_filtered_torque`] with θ̂ ← clamp(θ̂ + T(−Γ2 Φτsᵀ rl), l, b), in
/// both branches of Δμ. The Δμ part and the filtered columns (q̈l, v̇τ) are large
/// enough that a missing term or the printed sign Φτ(θτ − Δμ) fails the check.
#[test]
fn ajtf_torque_is_eq_83_with_delta_mu() {
    let period = 1e-3;
    let setup = rig_setup(period, DerivativeSource::Filtered);
    let beta = setup.parameters.beta;
    let (lower, upper) = (beta * -10.0, beta * 10.0);
    // ε2 = 1e-3 ≪ ‖s‖: the unit-vector branch; ε2 = 1e6 ≫ ‖s‖: the boundary layer.
    for (rho, eps2, in_layer) in [(0.4, 1e-3, false), (4e4, 1e6, true)] {
        let g = ajtf_gains(lower, upper, rho, eps2);
        let mut c = Ajtf::<Quanser2dof, 2, 5>::new(g, setup).unwrap();
        let mut f = RigFilters::new(period);
        assert_eq!(c.theta(), beta, "θ̂(0) = β inside the bounds");
        let mut theta = beta;
        let (mut max_qdd, mut max_v_tau_d) = (0.0f64, 0.0f64);
        for k in 0..200 {
            let (m, r) = sample_path(k, period);
            let tau = c.step(&m, &r);
            let want = ajtf_filtered_torque(&g, &theta, &m, &r, &mut f);
            assert_eq!(want.s_norm <= eps2, in_layer, "branch of Δμ: ‖s‖ = {}", want.s_norm);
            assert!(rel_err(&tau, &want.tau) < 1e-10, "ρ = {rho}, ε2 = {eps2}, sample {k}: {tau} vs {}", want.tau);
            assert!(want.robust.amax() > 1e-4, "Δμ must matter here: Φτ Δμ = {}", want.robust);
            let printed_sign = want.tau - want.robust * 2.0;
            assert!((tau - printed_sign).amax() > 1e-4, "Φτ(θτ − Δμ) is not what is implemented");
            theta = (theta + ajtf_rate(&g, &m, &r) * period).zip_zip_map(&lower, &upper, |x, l, b| x.clamp(l, b));
            assert!((c.theta() - theta).amax() < 1e-13, "θ̂ at sample {k}: {} vs {theta}, bounds {lower} {upper}", c.theta());
            max_qdd = max_qdd.max(want.qdd.amax());
            max_v_tau_d = max_v_tau_d.max(want.v_tau_d.amax());
        }
        assert!(max_qdd > 1e-2 && max_v_tau_d > 1e-2, "the filtered columns are exercised");
    }
}

/// (83)'s robust term as read, Φτ(θτ + Δμ), removes power from the torque error:
/// the part of the filtered AJTF's τm that ρ scales (τm(2ρ) − τm(ρ), unit-vector
/// branch, the estimates and filters do not depend on ρ) has rτᵀ(τm(2ρ) − τm(ρ)) =
/// sᵀΔμ = −ρ‖s‖ (s = Φτᵀrτ, to 1e-9 relative) at every one of 200 samples; the printed
/// sign Φτ(θτ − Δμ) would inject +ρ‖s‖ > 0.
#[test]
fn ajtf_robust_term_removes_power_from_the_torque_error() {
    let period = 1e-3;
    let setup = rig_setup(period, DerivativeSource::Filtered);
    let (lower, upper) = (setup.parameters.beta * -10.0, setup.parameters.beta * 10.0);
    let rho = 0.4;
    let g = ajtf_gains(lower, upper, rho, 1e-6);
    let mut single = Ajtf::<Quanser2dof, 2, 5>::new(g, setup).unwrap();
    let mut double = Ajtf::<Quanser2dof, 2, 5>::new(AjtfGains { rho: 2.0 * rho, ..g }, setup).unwrap();
    let mut f = RigFilters::new(period);
    let mut theta = setup.parameters.beta;
    for k in 0..200 {
        let (m, r) = sample_path(k, period);
        let robust = double.step(&m, &r) - single.step(&m, &r);
        let want = ajtf_filtered_torque(&g, &theta, &m, &r, &mut f);
        theta = (theta + ajtf_rate(&g, &m, &r) * period).zip_zip_map(&lower, &upper, |x, l, b| x.clamp(l, b));
        assert!(want.s_norm > g.eps2, "unit-vector branch at sample {k}");
        let power = want.r_tau.dot(&robust);
        assert!((power + rho * want.s_norm).abs() < 1e-9 * rho * want.s_norm, "sample {k}: rτᵀΦτΔμ = {power} vs −ρ‖s‖ = {}", -rho * want.s_norm);
    }
}

/// The analytic AJTF (model-based q̈l, q⃛l; τ̇sd, τ̈sd, v̇τ by the chain rule) sample
/// by sample over 200 samples, bounds wide enough that no component is held, both
/// branches of Δμ: τm against [`ajtf_analytic_torque`] (time jets, not the generated
/// regressor jet) to 1e-10, θ̂ against the Euler step of (81).
#[test]
fn ajtf_analytic_torque_is_eq_83_with_chain_rule_derivatives() {
    let period = 1e-3;
    let setup = rig_setup(period, DerivativeSource::Analytic);
    let (lower, upper) = (setup.parameters.beta * -100.0, setup.parameters.beta * 100.0);
    for (rho, eps2) in [(0.4, 1e-3), (4e4, 1e6)] {
        let g = ajtf_gains(lower, upper, rho, eps2);
        let mut c = Ajtf::<Quanser2dof, 2, 5>::new(g, setup).unwrap();
        let mut theta = setup.parameters.beta;
        let mut max_v_tau_d = 0.0f64;
        for k in 0..200 {
            let (m, r) = sample_path(k, period);
            let tau = c.step(&m, &r);
            let want = ajtf_analytic_torque(&g, &theta, &m, &r);
            assert!(rel_err(&tau, &want.tau) < 1e-10, "ρ = {rho}, sample {k}: {tau} vs {}", want.tau);
            theta += ajtf_rate(&g, &m, &r) * period;
            assert!((c.theta() - theta).amax() < 1e-13, "θ̂ at sample {k}: {} vs {theta}, bounds {lower} {upper}", c.theta());
            max_v_tau_d = max_v_tau_d.max(want.v_tau_d.amax());
        }
        assert!(max_v_tau_d > 1e-2, "v̇τ is exercised: {max_v_tau_d}");
    }
}

/// The NAC's analytic q̇md, q̈md (after (44)) sample by sample over 200 samples
/// against (43) differentiated by [`TimeJet`]s — qmd = Φ(ql, q̇l, q̈ld) θ̂ + ql +
/// Kp q̃l + Kd q̃̇l with the printed Φ (from Φτs), θ̂'s jet from θ̂̇ = ΓΦᵀ(γKq̃l +
/// Kq̃̇l), and the rig's q̈l, q⃛l by hand — to 1e-10 relative (the finite-difference
/// check in `runner/nac.rs` reaches 1e-2 for q̈md).
#[test]
fn nac_analytic_qmd_derivatives_are_the_chain_rule_of_eq_43() {
    let period = 1e-3;
    let g = NacGains::paper_rig();
    let mut c = Nac::<Quanser2dof, 2, 5, 7, 10, 13>::new(g, rig_setup(period, DerivativeSource::Analytic)).unwrap();
    let o = g.output;
    for k in 0..200 {
        let (m, r) = sample_path(k, period);
        let theta = c.theta();
        c.step(&m, &r);
        let sig = c.signals();
        let (qdd, qddd) = rig_link_jet(&m);
        let q2 = TimeJet { v: m.state.ql[1], d: m.state.qld[1], dd: qdd[1] };
        let (ql, qd) = (jets(m.state.ql, m.state.qld, qdd), jets(m.state.qld, qdd, qddd));
        let e = jets(r[0] - m.state.ql, r[1] - m.state.qld, r[2] - qdd);
        let ed = jets(r[1] - m.state.qld, r[2] - qdd, r[3] - qddd);
        let y = slotine_li(q2, qd, qd, jets(r[2], r[3], r[4]));
        let z = TimeJet::constant(0.0);
        let phi = [[y[0][0], y[0][1], y[0][2], y[0][3], z, z, z], [z, z, z, z, y[1][2], y[1][1], y[1][4]]];
        let drive = [0, 1].map(|i| (e[i] * g.gamma + ed[i]) * g.k_theta[(i, i)]);
        let theta_jet: [TimeJet; 7] = core::array::from_fn(|j| {
            let rate = (phi[0][j] * drive[0] + phi[1][j] * drive[1]) * g.gamma_theta[j];
            TimeJet { v: theta[j], d: rate.v, dd: rate.d }
        });
        let qmd = [0, 1].map(|i| (0..7).fold(ql[i] + e[i] * o.kp[(i, i)] + ed[i] * o.kd[(i, i)], |acc, j| acc + phi[i][j] * theta_jet[j]));
        for (got, want, what) in [(sig.qmd, qmd.map(|x| x.v), "qmd"), (sig.qmd_d, qmd.map(|x| x.d), "q̇md"), (sig.qmd_dd, qmd.map(|x| x.dd), "q̈md")] {
            let want = V2::from(want);
            assert!(rel_err(&got, &want) < 1e-10, "sample {k}: {what} {got} vs {want}");
        }
    }
}

/// (81)–(82): one Euler step θ̂ + T(−Γ2 Φτsᵀ rl), each component reset into [l, b].
/// Per component of θ̂: (0) at the bound the rate points out of, with β given *over*
/// it (θ̂(0) clamped onto it), stays exactly there; (1) the same with β exactly on
/// the bound; (2) at the bound the rate points away from, and (3) strictly inside,
/// moves by the unprojected step; (4) inside but half a step from the bound it moves
/// towards, stops exactly on it. Both derivative sources (bounds ±20 % around Table 1
/// keep the analytic mode's M positive definite).
#[test]
fn ajtf_projection_82_keeps_estimates_in_bounds() {
    let period = 1e-3;
    for source in [DerivativeSource::Filtered, DerivativeSource::Analytic] {
        let mut setup = rig_setup(period, source);
        let (m, r) = ajtf_sample();
        let nominal = setup.parameters.beta;
        let (mut lower, mut upper) = (nominal * 0.8, nominal * 1.2);
        let rate = ajtf_rate(&ajtf_gains(lower, upper, 0.01, 1e-3), &m, &r);
        assert!(rate.iter().all(|x| x.abs() > 1e-3), "every component moves: {rate}");
        let step = rate * period;
        let up = rate.map(|x| x > 0.0);
        let mut beta = nominal;
        beta[0] = if up[0] { upper[0] * 1.1 } else { lower[0] * 0.9 };
        beta[1] = if up[1] { upper[1] } else { lower[1] };
        beta[2] = if up[2] { lower[2] } else { upper[2] };
        if up[4] {
            upper[4] = beta[4] + 0.5 * step[4];
        } else {
            lower[4] = beta[4] + 0.5 * step[4];
        }
        setup.parameters.beta = beta;
        let g = ajtf_gains(lower, upper, 0.01, 1e-3);
        let mut c = Ajtf::<Quanser2dof, 2, 5>::new(g, setup).unwrap();
        let outward = |x: usize| if up[x] { upper[x] } else { lower[x] };
        let theta0 = c.theta();
        assert_eq!(theta0[0], outward(0), "{source:?}: θ̂(0) clamped onto the bound");
        c.step(&m, &r);
        assert!(c.fault().is_none(), "{source:?}");
        let theta1 = c.theta();
        assert_eq!(theta1[0], outward(0), "{source:?}: held at the bound (β given over it)");
        assert_eq!(theta1[1], outward(1), "{source:?}: held at the bound");
        for x in [2, 3] {
            let want = theta0[x] + step[x];
            assert!((theta1[x] - want).abs() < 1e-14, "{source:?} {x}: unprojected step, {} vs {want}", theta1[x]);
        }
        assert_eq!(theta1[4], outward(4), "{source:?}: a step across the bound stops on it");
        assert!((0..5).all(|x| lower[x] <= theta1[x] && theta1[x] <= upper[x]));
    }
}

fn vec5(lo: f64, hi: f64) -> impl Strategy<Value = SVector<f64, 5>> {
    proptest::array::uniform5(lo..hi).prop_map(SVector::from)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    /// Random bounds, initial β (possibly outside them), states and references over a
    /// few samples, both derivative sources: θ̂ stays in [l, b], and each step is
    /// θ̂ ← clamp(θ̂ + T(−Γ2 Φτsᵀ rl), l, b) (the unprojected Euler step inside the
    /// bounds; held at a bound it pushes out of).
    #[test]
    fn ajtf_estimate_stays_within_bounds(
        centre in vec5(0.8, 1.2),
        half in vec5(1e-3, 0.1),
        offset in vec5(-1.5, 1.5),
        gamma in vec5(1e-4, 0.1),
        steps in proptest::collection::vec((measurement_strategy(), reference_strategy()), 4),
        filtered in any::<bool>(),
    ) {
        let period = 1e-3;
        let source = if filtered { DerivativeSource::Filtered } else { DerivativeSource::Analytic };
        let mut setup = rig_setup(period, source);
        // Bounds and β as fractions of Table 1's β (within ±35 %: M stays positive
        // definite for the analytic mode's model).
        let nominal = setup.parameters.beta;
        let (lower, upper) = ((centre - half).component_mul(&nominal), (centre + half).component_mul(&nominal));
        setup.parameters.beta = (centre + half.component_mul(&offset)).component_mul(&nominal);
        let g = AjtfGains { gamma2: gamma, ..ajtf_gains(lower, upper, 0.01, 1e-3) };
        let mut c = Ajtf::<Quanser2dof, 2, 5>::new(g, setup).unwrap();
        let clamp = |t: SVector<f64, 5>| t.zip_zip_map(&lower, &upper, |x, l, b| x.clamp(l, b));
        prop_assert_eq!(c.theta(), clamp(setup.parameters.beta));
        for (k, (m, r)) in steps.iter().enumerate() {
            let m = Measurement { t: k as f64 * period, ..*m };
            let before = c.theta();
            c.step(&m, r);
            if c.fault().is_some() {
                break; // a diverging torque on a wild random state latches; θ̂ is then frozen
            }
            let after = c.theta();
            let want = clamp(before + ajtf_rate(&g, &m, r) * period);
            prop_assert!((after - want).amax() < 1e-13, "{} vs {}", after, want);
            prop_assert!((0..5).all(|i| lower[i] <= after[i] && after[i] <= upper[i]));
        }
    }
}

/// Analytic AJTF: where rl = 0 exactly (e.g. at rest on a reference at rest) θ̂̇ = 0,
/// but θ̂̈ = −Γ2(Ẏᵀ rl + Yᵀ ṙl) = −Γ2 Yᵀ ṙl need not be, and no component is held at
/// a bound — so τm (through τ̈sd ∋ Φτs θ̂̈ and v̇τ) must be continuous there: moving q̇l
/// by δ moves τm by O(δ).
#[test]
fn ajtf_analytic_torque_is_continuous_where_rl_vanishes() {
    let setup = rig_setup(1e-3, DerivativeSource::Analytic);
    let g = ajtf_gains(setup.parameters.beta * -10.0, setup.parameters.beta * 10.0, 0.01, 1e-3);
    let r = jet(v2(0.3, -0.25), v2(0.55, 1.0), v2(-1.2, 0.8));
    let ql = v2(0.35, -0.2);
    // rl = q̇l − (q̇ld − Λ(ql − qld)) = 0.
    let qld = r[1] - g.lambda * (ql - r[0]);
    let at = |d: f64| {
        let m = meas(0.0, ql, qld + v2(d, -d), v2(0.5, -0.1), v2(0.62, 0.7));
        assert!(d != 0.0 || link_errors(&g, &m, &r).rl == V2::zeros());
        Ajtf::<Quanser2dof, 2, 5>::new(g, setup).unwrap().step(&m, &r)
    };
    let delta = 1e-8;
    let (t0, t1, t2) = (at(0.0), at(delta), at(2.0 * delta));
    assert!((t2 - t1).amax() < 1e-4, "τm is smooth off rl = 0: {}", (t2 - t1).amax());
    assert!((t1 - t0).amax() < 1e-4, "τm jumps by {} where rl = 0: {t0} vs {t1}", (t1 - t0).amax());
}

/// Analytic AJTF, a component held by (82) (at a bound, rate outward): it drops out of
/// τ̇sd = Ẏθ̂ + Yθ̂̇ − K_LD ṙl and τ̈sd ∋ 2Ẏθ̂̇ + Yθ̂̈, so τm is that of the same
/// controller with the component free but its Γ2 entry ≈ 0 (θ̂̇, θ̂̈ ≈ 0), and not that
/// of the free component with its Γ2.
#[test]
fn ajtf_analytic_held_component_drops_out_of_the_torque_derivatives() {
    let setup = rig_setup(1e-3, DerivativeSource::Analytic);
    let beta = setup.parameters.beta;
    let (m, r) = ajtf_sample();
    let (wide_l, wide_u) = (beta * 0.5, beta * 1.5);
    let free = ajtf_gains(wide_l, wide_u, 0.01, 1e-3);
    let step = |g: AjtfGains<2, 5>| Ajtf::<Quanser2dof, 2, 5>::new(g, setup).unwrap().step(&m, &r);
    for i in 0..5 {
        let rate = ajtf_rate(&free, &m, &r);
        let mut held = free;
        if rate[i] > 0.0 { held.upper[i] = beta[i] } else { held.lower[i] = beta[i] }
        let mut frozen = free;
        frozen.gamma2[i] *= 1e-12;
        let (t_held, t_frozen, t_free) = (step(held), step(frozen), step(free));
        assert!(rel_err(&t_held, &t_frozen) < 1e-9, "component {i}: {t_held} vs {t_frozen}");
        assert!((t_held - t_free).amax() > 1e-4, "component {i}: the projection must matter here");
    }
}

// ---------------------------------------------------------------------------------
// ANN

/// The bilinear form of the rig's Coriolis torque: C(q, q̇)q̇ = θ2 sin q2 · b(q̇, q̇)
/// with b(v, a) = (−(v1 a2 + a1 v2 + v2 a2), v1 a1) (symmetric, so d/dt b(q̇, q̇) =
/// 2 b(q̇, q̈)).
fn coriolis_form(v: &V2, a: &V2) -> V2 {
    v2(-(v[0] * a[1] + a[0] * v[1] + v[1] * a[1]), v[0] * a[0])
}

/// D with M(q) = M(0)|θ2=0 + θ2 cos q2 · D for the rig.
fn mass_shape() -> Matrix2<f64> {
    Matrix2::new(2.0, 1.0, 1.0, 0.0)
}

/// q̈l and q⃛l of the rig from (1), (2) by hand: M q̈ = K(qm − q) − h with h = C q̇ +
/// Fvl q̇, and its time derivative M q⃛ = K(q̇m − q̇) − ḣ − Ṁ q̈ with Ṁ = −θ2 s2 q̇2 D,
/// ḣ = θ2 (c2 q̇2 b(q̇, q̇) + 2 s2 b(q̇, q̈)) + Fvl q̈.
fn rig_link_jet(m: &Measurement<2>) -> (V2, V2) {
    let (k, fvl) = (diag(TH[9], TH[10]), diag(TH[5], TH[6]));
    let (q, qd) = (m.state.ql, m.state.qld);
    let (s2, c2) = (q[1].sin(), q[1].cos());
    let minv = rig_mass(&q).try_inverse().unwrap();
    let qdd = minv * (k * (m.state.qm - q) - rig_coriolis(&q, &qd) * qd - fvl * qd);
    let m_dot = mass_shape() * (-TH[1] * s2 * qd[1]);
    let h_dot = (coriolis_form(&qd, &qd) * (c2 * qd[1]) + coriolis_form(&qd, &qdd) * (2.0 * s2)) * TH[1] + fvl * qdd;
    (qdd, minv * (k * (m.state.qmd - qd) - h_dot - m_dot * qdd))
}

/// f_y and M_y of y⁽⁴⁾ = f_y + M_y τm for the rig by hand, along the link jet
/// (q, q̇, q̈, q⃛) = (ql, q̇l, `qdd`, `qddd`) with the rotor state of `m`: twice
/// differentiating M q̈ + h = K(qm − q) and q̈m from (2),
/// M q⁽⁴⁾ = K J⁻¹(τm − Fvm q̇m − K(qm − q)) − K q̈ − ḧ − M̈ q̈ − 2Ṁ q⃛, with
/// M̈ = −θ2 (c2 q̇2² + s2 q̈2) D and ḧ = θ2 ((c2 q̈2 − s2 q̇2²) b(q̇, q̇) + 4 c2 q̇2 b(q̇, q̈)
/// + 2 s2 (b(q̈, q̈) + b(q̇, q⃛))) + Fvl q⃛.
fn rig_fourth_order(m: &Measurement<2>, qdd: &V2, qddd: &V2) -> (V2, Matrix2<f64>) {
    let (k, j, fvm, fvl) = (diag(TH[9], TH[10]), diag(TH[3], TH[4]), diag(TH[7], TH[8]), diag(TH[5], TH[6]));
    let (q, qd) = (m.state.ql, m.state.qld);
    let (s2, c2) = (q[1].sin(), q[1].cos());
    let minv = rig_mass(&q).try_inverse().unwrap();
    let m_dot = mass_shape() * (-TH[1] * s2 * qd[1]);
    let m_ddot = mass_shape() * (-TH[1] * (c2 * qd[1] * qd[1] + s2 * qdd[1]));
    let h_ddot = (coriolis_form(&qd, &qd) * (c2 * qdd[1] - s2 * qd[1] * qd[1])
        + coriolis_form(&qd, qdd) * (4.0 * c2 * qd[1])
        + (coriolis_form(qdd, qdd) + coriolis_form(&qd, qddd)) * (2.0 * s2))
        * TH[1]
        + fvl * qddd;
    let kj = k * j.try_inverse().unwrap();
    let rhs = -kj * (fvm * m.state.qmd + k * (m.state.qm - q)) - k * qdd - h_ddot - m_ddot * qdd - m_dot * qddd * 2.0;
    (minv * rhs, minv * kj)
}

/// The ANN estimates as (84)–(88) define them: `phi[i]` = φ̂_i, `psi[i][k]` = ψ̂_ik.
#[derive(Clone, Copy)]
struct AnnEstimates<const LY: usize> {
    phi: [SVector<f64, LY>; 2],
    psi: [[SVector<f64, LY>; 2]; 2],
}

/// Which of the printed laws to leave out or flip in [`AnnLaw`], to show that each
/// one changes the torque by more than the comparison's tolerance.
#[derive(Clone, Copy, PartialEq)]
enum AnnVariant {
    /// (84)–(88) as read.
    AsRead,
    /// (87) with the printed sign φ̂̇_i = +γ_i0 η s_i.
    PhiSignFlipped,
    /// (88) with the printed sign ψ̂̇_ik = +γ_ik ξ u_nn,k s_i.
    PsiSignFlipped,
    /// u_rb with the printed sign −δ s/‖s‖.
    RobustSignFlipped,
}

/// One sample of the ANN as written out here from (84)–(88) with the readings of
/// `MISPRINTS.md` ((85) labels swapped, (87)–(88) and u_rb signs for x̃ = y_d − y):
/// e = qld − ql, x̃ = (e, ė, ë, e⃛) with q̈l, q⃛l = `qdd`, `qddd`;
/// u_nn = M̂y⁻¹(qld⁽⁴⁾ + Σ K_o e⁽ᵒ⁾ − F̂y), F̂y_i = f_y,i + φ̂_iᵀη(x),
/// M̂y_ik = M_y,ik + ψ̂_ikᵀξ(ql), a_j(z) = exp(−‖z − μ_j 1‖²/σ²);
/// s_i = Σ_o P_i[3, o] x̃_o,i; τm = u_nn + δ s/‖s‖; then the Euler steps
/// φ̂_i −= T γ_i0 η s_i and ψ̂_ik −= T γ_ik ξ u_nn,k s_i. `p` = the controller's
/// per-joint Lyapunov blocks (their residual is checked by [`checked_lyapunov_blocks`]).
struct AnnLaw<'a, const LY: usize> {
    g: &'a AnnGains<2, LY>,
    p: [Matrix4<f64>; 2],
    period: f64,
}

impl<const LY: usize> AnnLaw<'_, LY> {
    /// τm for the sample (`m`, `r`) with q̈l, q⃛l = `qdd`, `qddd`, advancing `est`.
    fn step(&self, est: &mut AnnEstimates<LY>, m: &Measurement<2>, r: &Jet<SVector<f64, 2>, 5>, (qdd, qddd): (V2, V2), variant: AnnVariant) -> V2 {
        let (g, p, period) = (self.g, &self.p, self.period);
        let x = [r[0] - m.state.ql, r[1] - m.state.qld, r[2] - qdd, r[3] - qddd];
        let (f_y, m_y) = rig_fourth_order(m, &qdd, &qddd);
        let state = [m.state.ql, m.state.qld, m.state.qm, m.state.qmd];
        let basis = |z: &[V2]| {
            SVector::<f64, LY>::from_fn(|jn, _| {
                let c = g.centres[jn];
                (-z.iter().map(|v| (v[0] - c).powi(2) + (v[1] - c).powi(2)).sum::<f64>() / g.width2).exp()
            })
        };
        let (eta, xi) = (basis(&state), basis(&state[..1]));
        let f_hat = f_y + v2(est.phi[0].dot(&eta), est.phi[1].dot(&eta));
        let m_hat = m_y + Matrix2::from_fn(|i, k| est.psi[i][k].dot(&xi));
        let v = r[4] + g.k[0] * x[0] + g.k[1] * x[1] + g.k[2] * x[2] + g.k[3] * x[3] - f_hat;
        let u_nn = m_hat.try_inverse().unwrap() * v;
        let s = V2::from_fn(|i, _| (0..4).map(|o| p[i][(3, o)] * x[o][i]).sum());
        let sign = |flipped: AnnVariant| if variant == flipped { -1.0 } else { 1.0 };
        let u_rb = s * (sign(AnnVariant::RobustSignFlipped) * g.delta / s.norm());
        for i in 0..2 {
            est.phi[i] -= eta * (sign(AnnVariant::PhiSignFlipped) * period * g.gamma_phi[i] * s[i]);
            for k in 0..2 {
                est.psi[i][k] -= xi * (sign(AnnVariant::PsiSignFlipped) * period * g.gamma_psi[(i, k)] * u_nn[k] * s[i]);
            }
        }
        u_nn + u_rb
    }
}

/// Hand-picked ANN gains, three neurons with distinct centres, every gain different
/// per joint and γ_ik not symmetric (so a swapped index shows): A_T's poles at
/// −2, −3, −4, −5 (joint 1) and −6 (fourfold, joint 2).
fn ann_gains() -> AnnGains<2, 3> {
    AnnGains {
        k: [diag(120.0, 1296.0), diag(154.0, 864.0), diag(71.0, 216.0), diag(14.0, 24.0)],
        q: [v2(10.0, 20.0), v2(1.0, 2.0), v2(0.5, 0.3), v2(0.1, 0.2)],
        gamma_phi: v2(3.0, 7.0),
        gamma_psi: Matrix2::new(0.02, 0.3, 0.07, 0.01),
        centres: SVector::from([-0.5, 0.1, 0.8]),
        width2: 2.0,
        delta: 0.05,
    }
}

/// The controller's P blocks after checking A_Tᵀ P_i + P_i A_T = −Q_i to 1e-9
/// (relative to Q).
fn checked_lyapunov_blocks<const LY: usize>(g: &AnnGains<2, LY>, c: &Ann<Quanser2dof, 2, 5, LY>) -> [Matrix4<f64>; 2] {
    let p = c.lyapunov_blocks();
    for (i, pi) in p.iter().enumerate() {
        let a = Matrix4::from_fn(|row, col| if row == 3 { -g.k[col][(i, i)] } else if col == row + 1 { 1.0 } else { 0.0 });
        let q = Matrix4::from_diagonal(&Vector4::from_fn(|o, _| g.q[o][i]));
        let residual = (a.transpose() * pi + pi * a + q).amax() / q.amax();
        assert!(residual < 1e-9, "joint {i}: Lyapunov residual {residual:e}");
    }
    p
}

/// The ANN's link jet for the sample: analytic from the model by hand (`filters` =
/// `None`), or the rig's G1²(ql), G1³(ql) (λ = 10 rad/s, ZOH at T) advanced here.
struct AnnDerivatives {
    filters: Option<(DerivativeFilter<2, 2>, DerivativeFilter<2, 3>)>,
}

impl AnnDerivatives {
    fn new(source: DerivativeSource, period: f64) -> Self {
        let filtered = source == DerivativeSource::Filtered;
        Self { filters: filtered.then(|| (rig_filter(period), rig_filter(period))) }
    }

    fn update(&mut self, m: &Measurement<2>) -> (V2, V2) {
        match &mut self.filters {
            None => rig_link_jet(m),
            Some((qdd, qddd)) => (qdd.update(m.state.ql), qddd.update(m.state.ql)),
        }
    }
}

/// Runs `Ann::step` over `samples` samples of the smooth path against [`AnnLaw`]
/// (as read) to `tol` relative, for gains `g` and derivative source `source`; returns
/// per variant the largest deviation of that variant's torque from the controller's.
fn ann_against_the_law<const LY: usize>(g: AnnGains<2, LY>, source: DerivativeSource, samples: usize, tol: f64) -> [f64; 4] {
    let period = 1e-3;
    let mut c = Ann::<Quanser2dof, 2, 5, LY>::new(g, rig_setup(period, source)).unwrap();
    let law = AnnLaw { g: &g, p: checked_lyapunov_blocks(&g, &c), period };
    let variants = [AnnVariant::AsRead, AnnVariant::PhiSignFlipped, AnnVariant::PsiSignFlipped, AnnVariant::RobustSignFlipped];
    let zero = AnnEstimates { phi: [SVector::zeros(); 2], psi: [[SVector::zeros(); 2]; 2] };
    let mut est = [zero; 4];
    let mut derivatives = AnnDerivatives::new(source, period);
    let mut deviation = [0.0f64; 4];
    let mut first = None;
    for k in 0..samples {
        let (m, r) = sample_path(k, period);
        let tau = c.step(&m, &r);
        assert!(c.fault().is_none(), "{source:?} sample {k}");
        let jet = derivatives.update(&m);
        for (v, variant) in variants.into_iter().enumerate() {
            let want = law.step(&mut est[v], &m, &r, jet, variant);
            if variant == AnnVariant::AsRead {
                assert!(rel_err(&tau, &want) < tol, "{source:?} sample {k}: {tau} vs {want}");
            }
            deviation[v] = deviation[v].max(rel_err(&tau, &want));
        }
        first.get_or_insert((m, r, tau));
    }
    // After reset the estimates are zero again (and the filters at rest).
    let (m, r, tau) = first.expect("samples > 0");
    c.reset();
    assert!(rel_err(&c.step(&m, &r), &tau) < 1e-15, "{source:?}: reset restores the initial state");
    deviation
}

/// `Ann::step` is (84)–(88) as read, sample by sample over 100 samples, for
/// hand-picked gains (three distinct neurons, asymmetric γ_ik) and the paper's (ten
/// identical neurons), with the model's q̈l, q⃛l and with the filtered ones — against
/// [`AnnLaw`], whose f_y, M_y, q̈l, q⃛l are the rig's closed forms written out here.
/// The printed sign of (87), of (88) or of u_rb, each alone, moves τm by more than
/// 100× the tolerance (so the comparison sees each law).
#[test]
fn ann_step_is_eqs_84_88() {
    for source in [DerivativeSource::Analytic, DerivativeSource::Filtered] {
        let tol = 1e-10;
        let [_, phi, psi, robust] = ann_against_the_law(ann_gains(), source, 100, tol);
        println!("{source:?}: printed-sign deviations (87) {phi:.2e}, (88) {psi:.2e}, u_rb {robust:.2e}");
        assert!(phi > 100.0 * tol && psi > 100.0 * tol && robust > 100.0 * tol, "{source:?}: (87) {phi:e}, (88) {psi:e}, u_rb {robust:e}");
        let [_, phi, psi, robust] = ann_against_the_law(AnnGains::paper_rig(), source, 100, tol);
        assert!(phi > 100.0 * tol && psi > 100.0 * tol && robust > 100.0 * tol, "paper gains {source:?}: (87) {phi:e}, (88) {psi:e}, u_rb {robust:e}");
    }
}

/// Sec. 5.1's μ = 0: all L_y = 10 RBF neurons of each network are the same function,
/// and with φ̂(0) = ψ̂(0) = 0 they receive the same updates, so the paper's ANN is
/// exactly (to 1e-12, 500 samples, both derivative sources) the ANN with one neuron
/// per network and ten times the adaptation gains γ_i0, γ_ik — one effective neuron.
/// With the gains not scaled the one-neuron ANN differs (the comparison sees the
/// networks).
#[test]
fn ann_paper_neurons_act_as_one() {
    let period = 1e-3;
    let paper = AnnGains::paper_rig();
    let one = |scale: f64| AnnGains::<2, 1> {
        k: paper.k,
        q: paper.q,
        gamma_phi: paper.gamma_phi * scale,
        gamma_psi: paper.gamma_psi * scale,
        centres: SVector::zeros(),
        width2: paper.width2,
        delta: paper.delta,
    };
    for source in [DerivativeSource::Analytic, DerivativeSource::Filtered] {
        let setup = rig_setup(period, source);
        let mut ten = Ann::<Quanser2dof, 2, 5, 10>::new(paper, setup).unwrap();
        let mut single = Ann::<Quanser2dof, 2, 5, 1>::new(one(10.0), setup).unwrap();
        let mut unscaled = Ann::<Quanser2dof, 2, 5, 1>::new(one(1.0), setup).unwrap();
        let mut apart = 0.0f64;
        for k in 0..500 {
            let (m, r) = sample_path(k, period);
            let (tau, tau1) = (ten.step(&m, &r), single.step(&m, &r));
            assert!(rel_err(&tau, &tau1) < 1e-12, "{source:?} sample {k}: {tau} vs {tau1}");
            apart = apart.max(rel_err(&tau, &unscaled.step(&m, &r)));
        }
        assert!(apart > 1e-6, "{source:?}: the networks' adaptation must matter here ({apart:e})");
    }
}

/// The fault discipline covers both ANN estimates: at a sample whose ψ̂ update (88)
/// overflows (u_nn,k s_i T ≈ 1e315) while τm and the φ̂ update stay finite, the step
/// latches `NonFiniteState` and commands zero torque, now and after; the name is
/// "ANN".
#[test]
fn ann_faults_when_only_the_matrix_estimate_overflows() {
    let mut c = Ann::<Quanser2dof, 2, 5, 3>::new(ann_gains(), rig_setup(1e-3, DerivativeSource::Analytic)).unwrap();
    assert_eq!(c.name(), "ANN");
    let m = meas(0.0, v2(0.1, -0.1), V2::zeros(), v2(0.1, -0.1), V2::zeros());
    let r = Jet([m.state.ql, V2::zeros(), V2::zeros(), v2(1e160, 1e160), V2::zeros()]);
    assert_eq!(c.step(&m, &r), V2::zeros());
    assert_eq!(c.fault(), Some(fjr_controller::Fault::NonFiniteState));
    let (quiet, rest) = sample_path(0, 1e-3);
    assert_eq!(c.step(&quiet, &rest), V2::zeros(), "latched");
    // The same sample without the overflow (e⃛ of 1e100) is finite and no fault.
    c.reset();
    let tau = c.step(&m, &r.with(3, v2(1e100, 1e100)));
    assert!(c.fault().is_none() && tau.iter().all(|x| x.is_finite() && x.abs() > 1e90), "{tau}");
}
