//! Closed-loop simulations of the rig with Table 1's parameters (no sensor effects):
//!
//! * [`nac_run`]: Theorem 1 — the NAC (38), (39), (43), (44) as implemented in
//!   `fjr-controller` (analytic q̇md, q̈md, 1 kHz, torque held), the plant (1)–(2) by
//!   RK4 between samples; logged are the tracking errors x of (16);
//! * [`mb_normal_form`]: the MB loop (35)–(36) in *continuous time* (the controller
//!   evaluated inside every RK4 stage: analytic MB is stateless), whose normal-form
//!   state ζ = (η1, η2, η3, y) of (23) is compared with the solution of (32)–(33).

use fjr_controller::{Controller, Measurement, Mb, Nac, NacGains, OutputGains, ReferenceTrajectory, Setup};
use fjr_plant::{rk4_step, FlexibleJointModel, RobotParameters, JointState};
use fjr_robots::RigidDynamics;
use nalgebra::{SMatrix, SVector};

use crate::rig::{beta, flexible, Rig, P};

type V2d = SVector<f64, 2>;
type X = SMatrix<f64, 2, 4>;

/// ẋ of the plant (1)–(2) at torque τ; `None` where M is not positive definite.
fn plant_rate(model: &FlexibleJointModel<Rig, 2, P>, x: &X, tau: &V2d) -> X {
    let s = JointState::from_columns(x);
    match model.accelerations(&s, tau, &V2d::zeros()) {
        Ok(a) => X::from_columns(&[s.qld, a.qldd, s.qmd, a.qmdd]),
        Err(_) => X::from_element(f64::NAN),
    }
}

/// The NAC of Sec. 5.1 for the rig.
pub type RigNac = Nac<Rig, 2, P, 7, 10, 13>;

/// A NAC closed-loop run: the tracking errors x = (q̃l, q̃̇l, q̃m, q̃̇m) of (16) at every
/// sample, and the time the loop stopped being finite, if it did.
#[derive(Debug, Clone)]
pub struct Run {
    /// Sample times.
    pub times: Vec<f64>,
    /// x of (16) at each sample.
    pub errors: Vec<SVector<f64, 8>>,
    /// The first sample at which a state or torque was non-finite or ‖x‖ > 10.
    pub diverged_at: Option<f64>,
}

impl Run {
    /// max ‖x‖ over the samples with t ≥ `from`.
    pub fn worst_after(&self, from: f64) -> f64 {
        self.times.iter().zip(&self.errors).filter(|(t, _)| **t >= from).map(|(_, e)| e.norm()).fold(0.0, f64::max)
    }
}

/// One sample of a NAC run, handed to the observer of [`nac_simulate`].
pub(crate) struct Sample<'a> {
    /// Sample time.
    pub t: f64,
    /// The plant state at t.
    pub state: &'a JointState<2>,
    /// The reference jet at t.
    pub reference: &'a fjr_controller::Jet<SVector<f64, 2>, 5>,
    /// The controller after its step at t (signals of t, state of t + T).
    pub nac: &'a RigNac,
    /// Ŵ(t), the weights the torque of t used (before the step's Euler update).
    pub weights: SMatrix<f64, 10, 2>,
    /// τm(t), held until t + T.
    pub torque: V2d,
    /// x of (16) at t.
    pub errors: SVector<f64, 8>,
}

/// The rig's exact model (1)–(2) with Table 1's parameters.
pub(crate) fn plant() -> FlexibleJointModel<Rig, 2, P> {
    FlexibleJointModel::new(RobotParameters::new(beta(), flexible()).expect("Table 1 is valid"))
}

/// Runs the NAC with `gains` from the parameter estimate θ̂(0) = `theta0` and the
/// initial tracking errors `x0` = (q̃l, q̃̇l, q̃m, q̃̇m)(0) (Ŵ(0) = 0) for `t_end`
/// seconds, 1 ms samples, `substeps` RK4 steps per sample, calling `observe` at every
/// finite sample; returns the time the loop stopped being finite (state, torque or
/// controller fault) or ‖x‖ exceeded 10.
pub(crate) fn nac_simulate(
    gains: NacGains<2, 7, 10>,
    theta0: &SVector<f64, 7>,
    reference: &impl ReferenceTrajectory<2>,
    x0: &SVector<f64, 8>,
    t_end: f64,
    substeps: usize,
    mut observe: impl FnMut(&Sample<'_>),
) -> Option<f64> {
    let setup = Setup::nominal::<Rig>(flexible());
    let period = setup.period;
    let r0 = reference.jet(0.0);
    let e = |i: usize| -> V2d { x0.fixed_rows::<2>(2 * i).into() };
    let (ql, qld) = (r0[0] - e(0), r0[1] - e(1));
    // qmd(0) does not depend on qm; q̇md(0) depends on qm (through q̈l) but not on q̇m:
    // probe for qmd, set qm(0), probe again for q̇md.
    let new = || RigNac::new(gains, setup).expect("paper gains are valid").with_initial_estimate(*theta0);
    let probe = |qm: V2d| {
        let mut nac = new();
        nac.step(&Measurement { t: 0.0, state: JointState { ql, qld, qm, qmd: V2d::zeros() } }, &r0);
        nac.signals()
    };
    let qm = probe(ql).qmd - e(2);
    let mut s = JointState { ql, qld, qm, qmd: probe(qm).qmd_d - e(3) };
    let mut nac = new();
    let model = plant();
    let steps = (t_end / period).round() as usize;
    for k in 0..steps {
        let t = k as f64 * period;
        let r = reference.jet(t);
        let weights = nac.weights();
        let tau = nac.step(&Measurement { t, state: s }, &r);
        let sig = nac.signals();
        let mut x = SVector::<f64, 8>::zeros();
        for (i, v) in [r[0] - s.ql, r[1] - s.qld, sig.qmd - s.qm, sig.qmd_d - s.qmd].iter().enumerate() {
            x.fixed_rows_mut::<2>(2 * i).copy_from(v);
        }
        if nac.fault().is_some() || !x.iter().all(|v| v.is_finite()) || x.norm() > 10.0 {
            return Some(t);
        }
        observe(&Sample { t, state: &s, reference: &r, nac: &nac, weights, torque: tau, errors: x });
        let h = period / substeps as f64;
        let mut m = s.columns();
        for i in 0..substeps {
            m = rk4_step(&mut |_, x: &X| plant_rate(&model, x, &tau), t + i as f64 * h, &m, h);
        }
        s = JointState::from_columns(&m);
    }
    None
}

/// Runs the NAC with `gains` from the initial tracking errors `x0` = (q̃l, q̃̇l, q̃m,
/// q̃̇m)(0) (θ̂(0) = 0, Ŵ(0) = 0, Sec. 5.1) for `t_end` seconds, 1 ms samples,
/// `substeps` RK4 steps per sample.
pub fn nac_run(gains: NacGains<2, 7, 10>, reference: &impl ReferenceTrajectory<2>, x0: &SVector<f64, 8>, t_end: f64, substeps: usize) -> Run {
    nac_run_from_estimate(gains, &SVector::zeros(), reference, x0, t_end, substeps)
}

/// [`nac_run`] from the parameter estimate θ̂(0) = `theta0`.
pub fn nac_run_from_estimate(gains: NacGains<2, 7, 10>, theta0: &SVector<f64, 7>, reference: &impl ReferenceTrajectory<2>, x0: &SVector<f64, 8>, t_end: f64, substeps: usize) -> Run {
    let steps = (t_end * 1000.0).round() as usize;
    let (mut times, mut errors) = (Vec::with_capacity(steps), Vec::with_capacity(steps));
    let diverged_at = nac_simulate(gains, theta0, reference, x0, t_end, substeps, |s| {
        times.push(s.t);
        errors.push(s.errors);
    });
    Run { times, errors, diverged_at }
}

/// The normal-form state ζ = (η1, η2, η3, y) of (23) for the MB controller.
pub type Normal = SVector<f64, 8>;

fn normal_form(mb: &mut Mb<Rig, 2, P>, t: f64, s: &JointState<2>, reference: &impl ReferenceTrajectory<2>) -> (Normal, V2d) {
    let r = reference.jet(t);
    let tau = mb.step(&Measurement { t, state: *s }, &r);
    let sig = mb.signals();
    let mut z = Normal::zeros();
    for (i, v) in [r[0] - s.ql, r[1] - s.qld, sig.qmd - s.qm, sig.y].iter().enumerate() {
        z.fixed_rows_mut::<2>(2 * i).copy_from(v);
    }
    (z, tau)
}

/// The right side of (32)–(33) with the output gain `kp0` in (33), M = M(qld − η1).
pub fn linear_rate(gains: &OutputGains<2>, kp0: &SMatrix<f64, 2, 2>, t: f64, z: &Normal, reference: &impl ReferenceTrajectory<2>) -> Normal {
    let f = flexible();
    let part = |i: usize| -> V2d { z.fixed_rows::<2>(2 * i).into() };
    let (e1, e2, e3, y) = (part(0), part(1), part(2), part(3));
    let m = Rig::mass_matrix(&beta(), &(reference.jet(t)[0] - e1));
    let k = SMatrix::from_diagonal(&f.k);
    let b2inv = gains.beta2.try_inverse().expect("β2 diagonal positive");
    let e2d = m.try_inverse().expect("M invertible") * k * (-gains.kp * e1 - gains.kd * e2 + e3);
    let e3d = -b2inv * (gains.alpha1 * e1 + gains.beta1 * e2 + gains.alpha2 * e3 - y);
    let yd = -gains.beta2 * SMatrix::from_diagonal(&f.j).try_inverse().expect("J positive") * kp0 * y;
    let mut out = Normal::zeros();
    for (i, v) in [e2, e2d, e3d, yd].iter().enumerate() {
        out.fixed_rows_mut::<2>(2 * i).copy_from(v);
    }
    out
}

/// Simulates the continuous-time MB loop from the plant state `s0` at `t0` > 0 (the
/// reference's q⃛ld jumps at t = 0, and with it q̇md and y) to `t_end` with RK4 steps `h`; returns (t, ζ from the simulation, ζ from (32)–(33)
/// with Kp0, ζ from (32)–(33) with the printed Kp in (33)) every `every` steps.
pub fn mb_normal_form(s0: JointState<2>, reference: &impl ReferenceTrajectory<2>, (t0, t_end): (f64, f64), h: f64, every: usize) -> Vec<(f64, Normal, Normal, Normal)> {
    let gains = OutputGains::paper_rig();
    let mut mb = Mb::<Rig, 2, P>::new(gains, Setup::nominal::<Rig>(flexible())).expect("paper gains are valid");
    let model = plant();
    let mut x = s0.columns();
    let z0 = normal_form(&mut mb, t0, &s0, reference).0;
    let (mut zl, mut zp) = (z0, z0);
    let steps = ((t_end - t0) / h).round() as usize;
    let mut out = Vec::new();
    for k in 0..=steps {
        let t = t0 + k as f64 * h;
        if k % every == 0 {
            out.push((t, normal_form(&mut mb, t, &JointState::from_columns(&x), reference).0, zl, zp));
        }
        x = rk4_step(&mut |t, x: &X| plant_rate(&model, x, &normal_form(&mut mb, t, &JointState::from_columns(x), reference).1), t, &x, h);
        zl = rk4_step(&mut |t, z: &Normal| linear_rate(&gains, &gains.kp0, t, z, reference), t, &zl, h);
        zp = rk4_step(&mut |t, z: &Normal| linear_rate(&gains, &gains.kp, t, z, reference), t, &zp, h);
    }
    out
}
