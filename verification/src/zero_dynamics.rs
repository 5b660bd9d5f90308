//! The zero dynamics (56)–(58) of the NAC loop (y ≡ 0) with the adaptation (44),
//! V2 of (59), its re-derived derivative and the bound (64)–(65).
//!
//! State (η1, η2, η3, θ̃) = (q̃l, q̃̇l, q̃m, θ − θ̂). The rates come from the *true
//! model*: ql = qld − η1, q̇l = q̇ld − η2, qmd of (43), qm = qmd − η3, q̈l from the
//! plant (1), η̇2 = q̈ld − q̈l; y = 0 gives (58) η̇3 = −β2⁻¹(α1η1 + β1η2 + α2η3); and
//! θ̃̇ = −θ̂̇ = −ΓΦᵀK(γη1 + η2) ((44) with Φᵀ; the printed (48) writes θ̂̇ for θ̃̇).
//!
//! Re-derivation of (62)→(63). With M = M(ql), R := Mη̇2 = −KKpη1 − KKdη2 + Kη3 +
//! KΦθ̃ (57) and V2 = ½[η1ᵀ(KKp + γKKd)η1 + 2γη1ᵀMη2 + η2ᵀMη2 +
//! η3ᵀKβ1⁻¹β2η3] + ½θ̃ᵀΓ⁻¹θ̃:
//! V̇2 = η1ᵀ(KKp + γKKd)η2 + γη2ᵀMη2 + γη1ᵀṀη2 + γη1ᵀR + ½η2ᵀṀη2 + η2ᵀR +
//! η3ᵀKβ1⁻¹(−α1η1 − β1η2 − α2η3) + θ̃ᵀΓ⁻¹θ̃̇. The θ̃ terms cancel against
//! (γη1 + η2)ᵀKΦθ̃, the η1–η2 cross terms cancel (diagonal gains), η2ᵀKη3 cancels
//! −η3ᵀKη2 and, with α1 = γβ1, γη1ᵀKη3 cancels −η3ᵀKβ1⁻¹α1η1, leaving
//!
//! V̇2 = −γη1ᵀKKpη1 − η2ᵀ(KKd − γM − ½Ṁ)η2 + γη1ᵀṀη2 − η3ᵀKβ1⁻¹α2η3
//!      − η3ᵀKβ1⁻¹(α1 − γβ1)η1
//!
//! (printed (63): "+η3ᵀKβ2⁻¹α2η3", wrong sign and β2 for β1; the last term is zero
//! for α1 = γβ1). The bound (64): ½|η2ᵀṀη2| ≤ kC1‖q̇l‖‖η2‖², |η1ᵀṀη2| ≤
//! 2kC1‖q̇l‖‖η1‖‖η2‖ (Ṁ = C + Cᵀ, (9), (11)), ‖q̇l‖ ≤ ‖q̇ld‖ + ‖η2‖, so Q of (65)
//! holds with Q33 = λmin{K}λmin{α2}/λmax{β1} (printed λmax{β2}).

use fjr_controller::{NacGains, ReferenceTrajectory};
use fjr_plant::{FlexibleJointModel, RobotParameters, JointState};
use fjr_robots::{Jet, RigidDynamics, ScaledRegressor};
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

use crate::conditions::{radius, Config};
use crate::rig::{Rig, P, S};

/// (η1, η2, η3, θ̃) stacked: 2 + 2 + 2 + 7.
pub type State = SVector<f64, 13>;
type V2d = SVector<f64, 2>;
type M2 = SMatrix<f64, 2, 2>;

/// The parts of a [`State`].
pub fn split(x: &State) -> (V2d, V2d, V2d, SVector<f64, S>) {
    (x.fixed_rows::<2>(0).into(), x.fixed_rows::<2>(2).into(), x.fixed_rows::<2>(4).into(), x.fixed_rows::<S>(6).into())
}

/// A state from its parts.
pub fn join(e1: V2d, e2: V2d, e3: V2d, theta: SVector<f64, S>) -> State {
    let mut x = State::zeros();
    x.fixed_rows_mut::<2>(0).copy_from(&e1);
    x.fixed_rows_mut::<2>(2).copy_from(&e2);
    x.fixed_rows_mut::<2>(4).copy_from(&e3);
    x.fixed_rows_mut::<S>(6).copy_from(&theta);
    x
}

/// The rig's zero dynamics for the gains and constants of a [`Config`].
pub struct ZeroDynamics<T> {
    config: Config,
    beta: SVector<f64, P>,
    reference: T,
}

fn diag(v: &V2d) -> M2 {
    M2::from_diagonal(v)
}

impl<T: ReferenceTrajectory<2>> ZeroDynamics<T> {
    /// Table 1's plant, `config`'s gains, reference `reference`.
    pub fn new(config: Config, reference: T) -> Self {
        Self { config, beta: crate::rig::beta(), reference }
    }

    fn gains(&self) -> &NacGains<2, S, 10> {
        &self.config.gains
    }

    fn k(&self) -> M2 {
        diag(&self.config.flexible.k)
    }

    /// The true θ = β_b/k_row of Φ.
    pub fn theta(&self) -> SVector<f64, S> {
        Rig::scaled_parameters(&self.beta, &self.config.flexible.k)
    }

    /// (ql, q̇l) at (t, x).
    fn link(&self, t: f64, x: &State) -> (V2d, V2d) {
        let r = self.reference.jet(t);
        let (e1, e2, _, _) = split(x);
        (r[0] - e1, r[1] - e2)
    }

    /// ẋ from the true model (see the module docs).
    pub fn rate(&self, t: f64, x: &State) -> State {
        let (g, o) = (self.gains(), &self.gains().output);
        let r = self.reference.jet(t);
        let (e1, e2, e3, tt) = split(x);
        let (ql, qld) = self.link(t, x);
        let phi = Rig::scaled_regressor(&ql, &qld, &r[2]);
        let qmd = phi * (self.theta() - tt) + ql + o.kp * e1 + o.kd * e2;
        let plant = FlexibleJointModel::<Rig, 2, P>::new(
            RobotParameters::new(self.beta, self.config.flexible).expect("Table 1 is valid"),
        );
        let state = JointState { ql, qld, qm: qmd - e3, qmd: V2d::zeros() };
        let acc = plant.accelerations(&state, &V2d::zeros(), &V2d::zeros()).expect("M is positive definite");
        let b2inv = o.beta2.try_inverse().expect("β2 diagonal positive");
        let e3d = -b2inv * (o.alpha1 * e1 + o.beta1 * e2 + o.alpha2 * e3);
        let td = -g.gamma_theta.component_mul(&(phi.transpose() * (g.k_theta * (e1 * g.gamma + e2))));
        join(e2, r[2] - acc.qldd, e3d, td)
    }

    /// V2 of (59), M = M(qld − η1).
    pub fn v2(&self, t: f64, x: &State) -> f64 {
        let (g, o) = (self.gains(), &self.gains().output);
        let (e1, e2, e3, tt) = split(x);
        let m = Rig::mass_matrix(&self.beta, &self.link(t, x).0);
        let k = self.k();
        let b1inv = o.beta1.try_inverse().expect("β1 diagonal positive");
        0.5 * (e1.dot(&((k * o.kp + k * o.kd * g.gamma) * e1))
            + 2.0 * g.gamma * e1.dot(&(m * e2))
            + e2.dot(&(m * e2))
            + e3.dot(&(k * b1inv * o.beta2 * e3)))
            + 0.5 * tt.dot(&tt.component_div(&g.gamma_theta))
    }

    /// (M, Ṁ) at (t, x): Ṁ along q̇l.
    fn mass_and_rate(&self, t: f64, x: &State) -> (M2, M2) {
        let (ql, qld) = self.link(t, x);
        let jet = Jet([ql, qld, V2d::zeros(), V2d::zeros()]);
        let mj = Rig::mass_matrix_jet(&self.beta, &jet);
        (mj[0], mj[1])
    }

    /// The re-derived V̇2 (module docs).
    pub fn v2_rate(&self, t: f64, x: &State) -> f64 {
        let (g, o) = (self.gains(), &self.gains().output);
        let (e1, e2, e3, _) = split(x);
        let (m, md) = self.mass_and_rate(t, x);
        let k = self.k();
        let b1inv = o.beta1.try_inverse().expect("β1 diagonal positive");
        -g.gamma * e1.dot(&(k * o.kp * e1)) - e2.dot(&((k * o.kd - m * g.gamma - md * 0.5) * e2))
            + g.gamma * e1.dot(&(md * e2))
            - e3.dot(&(k * b1inv * o.alpha2 * e3))
            - e3.dot(&(k * b1inv * (o.alpha1 - o.beta1 * g.gamma) * e1))
    }

    /// V̇2 as printed in (63).
    pub fn v2_rate_printed(&self, t: f64, x: &State) -> f64 {
        let (g, o) = (self.gains(), &self.gains().output);
        let (e1, e2, e3, _) = split(x);
        let (m, md) = self.mass_and_rate(t, x);
        let k = self.k();
        let b2inv = o.beta2.try_inverse().expect("β2 diagonal positive");
        -g.gamma * e1.dot(&(k * o.kp * e1)) - e2.dot(&((k * o.kd - m * g.gamma - md * 0.5) * e2))
            + e3.dot(&(k * b2inv * o.alpha2 * e3))
            + g.gamma * e1.dot(&(md * e2))
    }

    /// ‖η‖ = ‖(‖η1‖, ‖η2‖, ‖η3‖)‖ of (66).
    pub fn eta_norm(x: &State) -> f64 {
        Self::norms(x).norm()
    }

    fn norms(x: &State) -> Vector3<f64> {
        let (e1, e2, e3, _) = split(x);
        Vector3::new(e1.norm(), e2.norm(), e3.norm())
    }

    /// Q of (65) at ‖η‖ with the derived Q33 = λmin{K}λmin{α2}/λmax{β1}.
    pub fn q_matrix(&self, eta: f64) -> Matrix3<f64> {
        let (g, o, c) = (self.gains(), &self.gains().output, &self.config.constants);
        let k = self.config.flexible.k.min();
        let off = -g.gamma * c.kc1 * c.speed;
        let s3 = k * o.kd.diagonal().min() - g.gamma * c.mass_max - c.kc1 * c.speed - (c.kc1 + 2.0 * g.gamma * c.kc1) * eta;
        Matrix3::new(
            g.gamma * k * o.kp.diagonal().min(), off, 0.0,
            off, s3, 0.0,
            0.0, 0.0, k * o.alpha2.diagonal().min() / o.beta1.diagonal().max(),
        )
    }

    /// The upper bound (64): −‖η‖ᵀ Q ‖η‖.
    pub fn v2_rate_bound(&self, x: &State) -> f64 {
        let n = Self::norms(x);
        -n.dot(&(self.q_matrix(n.norm()) * n))
    }

    /// P of (60), with the derived P33 = λmin{K}λmin{β2}/λmax{β1} (printed λmin{β1}:
    /// λmin{Kβ1⁻¹β2} ≥ λmin{K}λmin{β2}/λmax{β1}).
    pub fn p_matrix(&self) -> Matrix3<f64> {
        let (g, o, c) = (self.gains(), &self.gains().output, &self.config.constants);
        let k = self.config.flexible.k.min();
        let off = -g.gamma * c.mass_max;
        Matrix3::new(
            k * o.kp.diagonal().min() + g.gamma * k * o.kd.diagonal().min(), off, 0.0,
            off, c.mass_min, 0.0,
            0.0, 0.0, k * o.beta2.diagonal().min() / o.beta1.diagonal().max(),
        )
    }

    /// The radius r of (67).
    pub fn radius(&self) -> f64 {
        radius(&self.config)
    }

    /// The largest level c with {V2 < c} ⊂ B_r guaranteed by (60): ½λmin{P}r².
    pub fn guaranteed_level(&self) -> f64 {
        let p = nalgebra::SymmetricEigen::new(self.p_matrix()).eigenvalues.min();
        0.5 * p * self.radius().powi(2)
    }

    /// dV2/dt along the flow at (t, x) by a central difference of step h.
    pub fn numeric_rate(&self, t: f64, x: &State, h: f64) -> f64 {
        let f = self.rate(t, x);
        (self.v2(t + h, &(x + f * h)) - self.v2(t - h, &(x - f * h))) / (2.0 * h)
    }

    /// The worst relative mismatch |V̇2 − dV2/dt| / max(|V̇2|, 1e-8) of the re-derived
    /// V̇2 against the central difference (h = 1e-5) over `cases` reproducible random
    /// states: t ∈ (0.05, 50), η entries in (−0.05, 0.05), θ̃ entries in (−0.01, 0.01).
    pub fn worst_rate_mismatch(&self, cases: usize, seed: u64) -> f64 {
        (0..cases as u64)
            .map(|c| {
                let (t, x) = random_state(seed, c, 0.05);
                let (closed, numeric) = (self.v2_rate(t, &x), self.numeric_rate(t, &x, 1e-5));
                (closed - numeric).abs() / closed.abs().max(1e-8)
            })
            .fold(0.0, f64::max)
    }

    /// Over `cases` reproducible random states with ‖η‖ uniform in [0, r) (θ̃ entries in
    /// (−0.01, 0.01)): (max of V̇2 − the bound (64), max of the bound (64)); both ≤ 0 is
    /// the claim "V̇2 ≤ −‖η‖ᵀQ‖η‖ ≤ 0 inside B_r".
    pub fn worst_in_ball(&self, cases: usize, seed: u64) -> (f64, f64) {
        let r = self.radius();
        (0..cases as u64).fold((f64::NEG_INFINITY, f64::NEG_INFINITY), |(above, bound_max), c| {
            let (t, x) = random_state(seed, c, 1.0);
            let radial = 0.5 * (crate::identities::uniform::<1>((seed << 32) + 4 * c + 3, 1.0)[0] + 1.0);
            let (e1, e2, e3, tt) = split(&x);
            let scale = radial * r / Self::eta_norm(&x).max(1e-12);
            let x = join(e1 * scale, e2 * scale, e3 * scale, tt);
            let bound = self.v2_rate_bound(&x);
            (above.max(self.v2_rate(t, &x) - bound), bound_max.max(bound))
        })
    }
}

/// A reproducible random (t, x): t ∈ (0.05, 50), η entries in (−`eta`, `eta`), θ̃
/// entries in (−0.01, 0.01).
pub fn random_state(seed: u64, case: u64, eta: f64) -> (f64, State) {
    use crate::identities::uniform;
    let s = (seed << 32) + 4 * case;
    let t = 0.05 + 49.95 * 0.5 * (uniform::<1>(s, 1.0)[0] + 1.0);
    let e = uniform::<6>(s + 1, eta);
    let theta = uniform::<S>(s + 2, 0.01);
    (t, join(e.fixed_rows::<2>(0).into(), e.fixed_rows::<2>(2).into(), e.fixed_rows::<2>(4).into(), theta))
}
