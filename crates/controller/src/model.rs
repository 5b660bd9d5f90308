//! The controller's model of the robot: the generated rigid link dynamics with base
//! parameters β, plus the flexible-joint parameters K, J, Fvm (eqs (1)–(2)), and the
//! model-based derivative signals several controllers need.
//!
//! Everything link-side goes through the Slotine–Li regressor (docs/equations.md §2):
//! `h(q, q̇) := C(q, q̇) q̇ + Fvl q̇ + g(q) = Y(q, q̇, q̇, 0) β`, whose total time
//! derivatives ḣ, ḧ are `Ẏβ`, `Ÿβ` from the generated jet with v = q̇ (v̇ = q̈,
//! v̈ = q⃛) and a ≡ 0 — so gravity needs no jet of its own. Where ḣ or ḧ is needed
//! together with Ṁ q̈ or M̈ q̈ + 2Ṁ q⃛ (the forward-dynamics derivatives), the same
//! jet with the a-jet (q̈, q⃛, 0) in place of a ≡ 0 yields the sum in one evaluation,
//! since Y(q, q̇, q̇, a) β = M(q) a + h.

use core::marker::PhantomData;

use fjr_robots::{JointVector, RigidDynamics};
use nalgebra::{SMatrix, SVector};

use crate::controller::Measurement;
use crate::jet::Jet;
use crate::filters::{DerivativeFilter, FilterSettings, RIG_PERIOD};
use crate::params::{positive_scalar, FlexibleParameters, GainError, RobotParameters};
use crate::spd::Ldlt;

/// Where a controller takes the time derivatives of its internal signals from
/// (q̇md, q̈md for MB and NAC; q̈l, q⃛l for ANN; τ̇sd, v̇τ, q̈l for AJTF).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(rename_all = "snake_case"))]
pub enum DerivativeSource {
    /// From the generated jets (Ṁ, M̈, Ċ, C̈, Ẏ, Ÿ, Φ̇, Φ̈) and the model: q̈l and q⃛l
    /// are the model's forward dynamics evaluated at the measurement
    /// ([`RobotModel::link_jet`]); everything else follows by the chain rule
    /// (docs/equations.md §2 "Analytic time derivatives", the expressions after (36) and (44)).
    #[default]
    Analytic,
    /// As on the rig: the low-pass derivative filters (74)–(75), λ = 10 rad/s,
    /// zero-order-hold discretized at the controller's period T, applied to the
    /// signal to be differentiated (q_md for MB and NAC).
    Filtered,
}

/// What a controller knows besides its gains: the robot's (nominal) parameters β and
/// K, J, Fvm, the sample period T, and the derivative source.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Setup<const N: usize, const P: usize> {
    /// β and K, J, Fvm the controller uses.
    pub parameters: RobotParameters<N, P>,
    /// Sample period T \[s\]; the controller's state is integrated at T.
    pub period: f64,
    /// Analytic or filtered derivative signals.
    pub derivatives: DerivativeSource,
    /// λ and discretization of the derivative filters (74)–(75) when `derivatives`
    /// is [`DerivativeSource::Filtered`]; the rig's by default.
    #[cfg_attr(feature = "serde", serde(default))]
    pub filter: FilterSettings,
}

impl<const N: usize, const P: usize> Setup<N, P> {
    /// β from `R::nominal_base_parameters()`, T = 1 ms, analytic derivatives.
    pub fn nominal<R: RigidDynamics<N, P>>(flexible: FlexibleParameters<N>) -> Self {
        Self {
            parameters: RobotParameters { beta: R::nominal_base_parameters(), flexible },
            period: RIG_PERIOD,
            derivatives: DerivativeSource::Analytic,
            filter: FilterSettings::default(),
        }
    }

    /// The same setup with another derivative source.
    pub fn with_derivatives(mut self, derivatives: DerivativeSource) -> Self {
        self.derivatives = derivatives;
        self
    }

    /// β finite, K, J positive, Fvm non-negative, T and the filters' λ positive.
    pub fn validate(&self) -> Result<(), GainError> {
        self.parameters.validate()?;
        positive_scalar("T", self.period)?;
        positive_scalar("lambda", self.filter.lambda)
    }

    /// A derivative filter G1^S of [`Setup::filter`] at T, for a controller's
    /// filtered derivative signals.
    pub fn derivative_filter<const S: usize>(&self) -> Result<DerivativeFilter<N, S>, GainError> {
        Ok(self.filter.build(self.period)?)
    }
}

/// The controller's robot model: generated link dynamics `R` with its parameters β and
/// K, J, Fvm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotModel<R, const N: usize, const P: usize> {
    /// β and K, J, Fvm.
    pub parameters: RobotParameters<N, P>,
    robot: PhantomData<R>,
}

/// The fourth derivative of the link position in the form y⁽⁴⁾ = f_y + M_y τm
/// (the ANN controller's outputs, eqs (84)–(86)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FourthOrder<const N: usize> {
    /// f_y: everything in q_l⁽⁴⁾ but the input term.
    pub f: SVector<f64, N>,
    /// M_y = M⁻¹ K J⁻¹.
    pub m: SMatrix<f64, N, N>,
}

impl<R: RigidDynamics<N, P>, const N: usize, const P: usize> RobotModel<R, N, P> {
    /// The model with `parameters`, checked.
    pub fn new(parameters: RobotParameters<N, P>) -> Result<Self, GainError> {
        parameters.validate()?;
        Ok(Self { parameters, robot: PhantomData })
    }

    /// The link-side forward dynamics (1) at the measurement, differentiated once:
    /// the jet (q_l, q̇_l, q̈_l, q⃛_l) with
    ///
    /// * q̈_l = M⁻¹ (K(q_m − q_l) − h),
    /// * q⃛_l = M⁻¹ (K(q̇_m − q̇_l) − ḣ − Ṁ q̈_l),
    ///
    /// the second from d/dt of M q̈_l = K(q_m − q_l) − h. M and h are one generated
    /// evaluation ([`RigidDynamics::mass_matrix_and_bias`]), and so is Ṁ q̈_l + ḣ:
    /// the first total derivative of Y(q, q̇, q̇, a) β = M a + h with the
    /// a-jet (q̈_l, 0, 0) (a held at q̈_l, so ȧ = 0 drops M ȧ) and v = q̇; it depends
    /// on q̈_l, not on q⃛_l, so the jets are evaluated with q⃛ = 0. M is factored once
    /// (LDLᵀ) and used for both solves. These are *model-based* signals (the
    /// paper's remark after (36)). `None` if M is not positive definite at q_l.
    pub fn link_jet(&self, m: &Measurement<N>) -> Option<Jet<JointVector<N>, 4>> {
        let zero = SVector::zeros();
        let (mass, h) = R::mass_matrix_and_bias(&self.parameters.beta, &m.state.ql, &m.state.qld);
        let chol = Ldlt::new(&mass)?;
        let k = &self.parameters.flexible.k;
        let qdd = chol.solve(&(k.component_mul(&(m.state.qm - m.state.ql)) - h));
        let jq = Jet([m.state.ql, m.state.qld, qdd, zero]);
        let v = Jet([m.state.qld, qdd, zero]);
        let a = Jet([qdd, zero, zero]);
        let mqdd_hd = R::regressor_jet(&jq, &v, &a)[1] * self.parameters.beta;
        let qddd = chol.solve(&(k.component_mul(&(m.state.qmd - m.state.qld)) - mqdd_hd));
        Some(jq.with(3, qddd))
    }

    /// The fourth derivative of q_l, y⁽⁴⁾ = f_y + M_y τm (eq (86), re-derived),
    /// along the link jet `jq` = (q_l, q̇_l, q̈_l, q⃛_l) with the rotor state of `m`.
    ///
    /// Differentiating M q̈_l = K(q_m − q_l) − h twice:
    /// M̈ q̈_l + 2Ṁ q⃛_l + M q_l⁽⁴⁾ = K(q̈_m − q̈_l) − ḧ, and the rotor equation (2)
    /// q̈_m = J⁻¹(τm − Fvm q̇_m − K(q_m − q_l)) give
    ///
    /// * M_y = M⁻¹ K J⁻¹,
    /// * f_y = M⁻¹ [−K J⁻¹ (Fvm q̇_m + K(q_m − q_l)) − K q̈_l − ḧ − M̈ q̈_l − 2 Ṁ q⃛_l],
    ///
    /// where ḧ (= C̈ q̇_l + 2Ċ q̈_l + C q⃛_l + Fvl q⃛_l + g̈) + M̈ q̈_l + 2 Ṁ q⃛_l is one
    /// generated evaluation, Ÿβ with v = q̇_l and the a-jet (q̈_l, q⃛_l, 0).
    /// `None` if M is not positive definite.
    pub fn fourth_order(&self, jq: &Jet<JointVector<N>, 4>, m: &Measurement<N>) -> Option<FourthOrder<N>> {
        let chol = Ldlt::new(&R::mass_matrix(&self.parameters.beta, &jq[0]))?;
        // M̈ q̈_l + 2Ṁ q⃛_l + ḧ in one generated evaluation: the second total derivative
        // of Y(q, q̇, q̇, a) β = M a + h with the a-jet (q̈_l, q⃛_l, 0), i.e. a = q̈_l
        // with ä = 0 dropping the M q_l⁽⁴⁾ term.
        let v = Jet([jq[1], jq[2], jq[3]]);
        let a = Jet([jq[2], jq[3], SVector::zeros()]);
        let mqdd_hdd = R::regressor_jet(jq, &v, &a)[2] * self.parameters.beta;
        let fl = &self.parameters.flexible;
        let kj = fl.k.component_div(&fl.j);
        let rotor = kj.component_mul(&(fl.fvm.component_mul(&m.state.qmd) + fl.k.component_mul(&(m.state.qm - jq[0]))));
        let rhs = -rotor - fl.k.component_mul(&jq[2]) - mqdd_hdd;
        let f = chol.solve(&rhs);
        let m_y = chol.solve(&SMatrix::from_diagonal(&kj));
        Some(FourthOrder { f, m: m_y })
    }
}

/// The filtered first and second derivatives (74)–(75) of one N-vector signal.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Differentiator<const N: usize> {
    first: crate::filters::FirstDerivativeFilter<N>,
    second: crate::filters::SecondDerivativeFilter<N>,
}

impl<const N: usize> Differentiator<N> {
    /// The filters of `setup` ([`Setup::derivative_filter`]).
    pub(crate) fn new<const P: usize>(setup: &Setup<N, P>) -> Result<Self, GainError> {
        Ok(Self { first: setup.derivative_filter()?, second: setup.derivative_filter()? })
    }

    /// (d/dt u, d²/dt² u) filtered, for the sample u(k).
    pub(crate) fn update(&mut self, u: SVector<f64, N>) -> (SVector<f64, N>, SVector<f64, N>) {
        (self.first.update(u), self.second.update(u))
    }
}

#[cfg(test)]
mod tests {
    //! The forward-dynamics derivatives are evaluated with one regressor jet each
    //! (Ṁ q̈ + ḣ, M̈ q̈ + 2Ṁ q⃛ + ḧ) and an LDLᵀ solve: checked here against the
    //! separate evaluations they replace (M, Ṁ, M̈ from the mass-matrix jet, ḣ, ḧ from
    //! the a ≡ 0 regressor jet, nalgebra's Cholesky), on two robots.
    use super::*;
    use crate::rng::SplitMix64;
    use crate::state::JointState;
    use fjr_robots::generated::{Quanser2dof, ScaraRrpr};

    fn uniform<const N: usize>(rng: &mut SplitMix64, scale: f64) -> SVector<f64, N> {
        SVector::from_fn(|_, _| scale * (2.0 * rng.next_f64() - 1.0))
    }

    fn close<const R: usize, const C: usize>(a: &SMatrix<f64, R, C>, b: &SMatrix<f64, R, C>, tol: f64) -> bool {
        (a - b).amax() <= tol * (1.0 + b.amax())
    }

    fn flexible<const N: usize>() -> FlexibleParameters<N> {
        FlexibleParameters {
            k: SVector::from_fn(|i, _| 50.0 + 10.0 * i as f64),
            j: SVector::from_fn(|i, _| 0.1 + 0.01 * i as f64),
            fvm: SVector::from_fn(|i, _| 0.05 + 0.01 * i as f64),
        }
    }

    /// The old link jet: q̈ from M, C q̇, Fvl q̇, g separately, q⃛ with Ṁ from the
    /// mass-matrix jet and ḣ from the a ≡ 0 regressor jet, Cholesky solves.
    fn link_jet_separately<R: RigidDynamics<N, P>, const N: usize, const P: usize>(
        model: &RobotModel<R, N, P>,
        m: &Measurement<N>,
    ) -> Jet<JointVector<N>, 4> {
        let (b, k, z) = (&model.parameters.beta, &model.parameters.flexible.k, SVector::zeros());
        let chol = R::mass_matrix(b, &m.state.ql).cholesky().unwrap();
        let h = R::coriolis_torque(b, &m.state.ql, &m.state.qld) + R::friction(b, &m.state.qld) + R::gravity(b, &m.state.ql);
        let qdd = chol.solve(&(k.component_mul(&(m.state.qm - m.state.ql)) - h));
        let jq = Jet([m.state.ql, m.state.qld, qdd, z]);
        let mj = R::mass_matrix_jet(b, &jq);
        let v = Jet([m.state.qld, qdd, z]);
        let hd = R::regressor_jet(&jq, &v, &Jet([z, z, z]))[1] * b;
        let qddd = chol.solve(&(k.component_mul(&(m.state.qmd - m.state.qld)) - hd - mj[1] * qdd));
        jq.with(3, qddd)
    }

    /// The old f_y: M̈, Ṁ from the mass-matrix jet, ḧ from the a ≡ 0 regressor jet.
    fn fourth_order_separately<R: RigidDynamics<N, P>, const N: usize, const P: usize>(
        model: &RobotModel<R, N, P>,
        jq: &Jet<JointVector<N>, 4>,
        m: &Measurement<N>,
    ) -> FourthOrder<N> {
        let (b, fl, z) = (&model.parameters.beta, &model.parameters.flexible, SVector::zeros());
        let mj = R::mass_matrix_jet(b, jq);
        let chol = mj[0].cholesky().unwrap();
        let v = Jet([jq[1], jq[2], jq[3]]);
        let hdd = R::regressor_jet(jq, &v, &Jet([z, z, z]))[2] * b;
        let kj = fl.k.component_div(&fl.j);
        let rotor = kj.component_mul(&(fl.fvm.component_mul(&m.state.qmd) + fl.k.component_mul(&(m.state.qm - jq[0]))));
        let rhs = -rotor - fl.k.component_mul(&jq[2]) - hdd - mj[2] * jq[2] - mj[1] * jq[3] * 2.0;
        FourthOrder { f: chol.solve(&rhs), m: chol.solve(&SMatrix::from_diagonal(&kj)) }
    }

    fn check_robot<R: RigidDynamics<N, P>, const N: usize, const P: usize>(seed: u64) {
        let model = RobotModel::<R, N, P>::new(RobotParameters { beta: R::nominal_base_parameters(), flexible: flexible() }).unwrap();
        let mut rng = SplitMix64::new(seed);
        for _ in 0..50 {
            let ql = uniform::<N>(&mut rng, 2.0);
            let m = Measurement { t: 0.0, state: JointState { ql, qld: uniform(&mut rng, 2.0), qm: ql + uniform(&mut rng, 0.05), qmd: uniform(&mut rng, 2.0) } };
            let (new, old) = (model.link_jet(&m).unwrap(), link_jet_separately(&model, &m));
            assert!(close(&new[2], &old[2], 1e-12), "q̈l {new:?} {old:?}");
            assert!(close(&new[3], &old[3], 1e-12), "q⃛l {new:?} {old:?}");
            let jq = new.with(3, uniform(&mut rng, 20.0));
            let (fo, fo_old) = (model.fourth_order(&jq, &m).unwrap(), fourth_order_separately(&model, &jq, &m));
            assert!(close(&fo.f, &fo_old.f, 1e-12), "f_y {fo:?} {fo_old:?}");
            assert!(close(&fo.m, &fo_old.m, 1e-12), "M_y {fo:?} {fo_old:?}");
        }
    }

    #[test]
    fn link_jet_and_fourth_order_match_separate_evaluations() {
        check_robot::<Quanser2dof, 2, 5>(3);
        check_robot::<ScaraRrpr, 4, 12>(4);
    }
}
