//! A minimal closed-loop harness for the controller tests: the reduced flexible-joint
//! plant (1)–(2) with the generated M, C, g, Fvl and given K, J, Fvm, integrated by
//! classical RK4 with the torque held over each sample (ZOH), measured exactly.
//!
//! (The workspace's plant crate is written separately; these tests do not depend on
//! it. The plant here uses `mass_matrix`, `coriolis_matrix`, `gravity`, `friction`
//! — a different generated code path from the controllers' regressor.)

use fjr_controller::JointState;
use core::marker::PhantomData;

use fjr_controller::{Controller, FlexibleParameters, Jet, Measurement, ReferenceTrajectory};
use fjr_robots::RigidDynamics;
use nalgebra::SVector;

/// The plant state (ql, q̇l, qm, q̇m).
pub type State<const N: usize> = JointState<N>;

/// x + h·d.
fn axpy<const N: usize>(x: &State<N>, h: f64, d: &State<N>) -> State<N> {
    State::from_columns(&(x.columns() + d.columns() * h))
}

/// Eqs (1)–(2) for robot `R`.
#[derive(Clone, Copy, Debug)]
pub struct Plant<R, const N: usize, const P: usize> {
    pub beta: SVector<f64, P>,
    pub flex: FlexibleParameters<N>,
    pub x: State<N>,
    pub t: f64,
    robot: PhantomData<R>,
}

impl<R: RigidDynamics<N, P>, const N: usize, const P: usize> Plant<R, N, P> {
    pub fn new(beta: SVector<f64, P>, flex: FlexibleParameters<N>, x: State<N>) -> Self {
        Self { beta, flex, x, t: 0.0, robot: PhantomData }
    }

    /// ẋ at x under torque τ.
    pub fn deriv(&self, x: &State<N>, tau: &SVector<f64, N>) -> State<N> {
        let m = R::mass_matrix(&self.beta, &x.ql);
        let c = R::coriolis_matrix(&self.beta, &x.ql, &x.qld);
        let spring = self.flex.k.component_mul(&(x.qm - x.ql));
        let rhs = spring - c * x.qld - R::friction(&self.beta, &x.qld) - R::gravity(&self.beta, &x.ql);
        let qldd = m.cholesky().map_or(SVector::repeat(f64::NAN), |ch| ch.solve(&rhs));
        let qmdd = (tau - self.flex.fvm.component_mul(&x.qmd) - spring).component_div(&self.flex.j);
        State { ql: x.qld, qld: qldd, qm: x.qmd, qmd: qmdd }
    }

    /// Advance by `dt` with τ held, in `substeps` RK4 steps.
    pub fn advance(&mut self, tau: &SVector<f64, N>, dt: f64, substeps: usize) {
        let h = dt / substeps as f64;
        for _ in 0..substeps {
            let x = self.x;
            let k1 = self.deriv(&x, tau);
            let k2 = self.deriv(&axpy(&x, h / 2.0, &k1), tau);
            let k3 = self.deriv(&axpy(&x, h / 2.0, &k2), tau);
            let k4 = self.deriv(&axpy(&x, h, &k3), tau);
            let slope = k1.columns() + k2.columns() * 2.0 + k3.columns() * 2.0 + k4.columns();
            self.x = State::from_columns(&(x.columns() + slope * (h / 6.0)));
        }
        self.t += dt;
    }

    pub fn measure(&self) -> Measurement<N> {
        Measurement { t: self.t, state: self.x }
    }
}

/// The outcome of a closed-loop run.
#[derive(Clone, Copy, Debug)]
pub struct Run<const N: usize> {
    /// RMS of q̃l per joint over the window.
    pub rms: SVector<f64, N>,
    /// Largest |q̃l| entry over the whole run.
    pub max_err: f64,
    /// Time the run was declared diverged (non-finite, fault, or |ql| > 10 rad).
    pub diverged_at: Option<f64>,
}

/// Runs `ctrl` on `plant` for `duration` s at period T, RMS of q̃l over
/// [window_start, duration]. `observe(k, measurement, reference, τ, ctrl)` after
/// each controller step.
#[allow(clippy::too_many_arguments)]
pub fn run<C: Controller<N>, R: RigidDynamics<N, P>, const N: usize, const P: usize>(
    ctrl: &mut C,
    plant: &mut Plant<R, N, P>,
    traj: &impl ReferenceTrajectory<N>,
    duration: f64,
    period: f64,
    substeps: usize,
    window_start: f64,
    mut observe: impl FnMut(usize, &Measurement<N>, &Jet<SVector<f64, N>, 5>, &SVector<f64, N>, &C),
) -> Run<N> {
    let steps = (duration / period).round() as usize;
    let mut sum = SVector::<f64, N>::zeros();
    let mut count = 0usize;
    let mut max_err: f64 = 0.0;
    for k in 0..steps {
        let t = k as f64 * period;
        plant.t = t;
        let m = plant.measure();
        let r = traj.jet(t);
        let tau = ctrl.step(&m, &r);
        observe(k, &m, &r, &tau, ctrl);
        let e = r[0] - m.state.ql;
        let bad = ctrl.fault().is_some() || !m.is_finite() || m.state.ql.iter().any(|x| x.abs() > 10.0);
        if bad {
            return Run { rms: SVector::repeat(f64::INFINITY), max_err: f64::INFINITY, diverged_at: Some(t) };
        }
        max_err = max_err.max(e.amax());
        if t >= window_start {
            sum += e.component_mul(&e);
            count += 1;
        }
        plant.advance(&tau, period, substeps);
    }
    Run { rms: (sum / count.max(1) as f64).map(f64::sqrt), max_err, diverged_at: None }
}

/// Made-up flexible parameters for the SCARA: k = 100, J = 0.1, Fvm = 0.1 on the
/// shoulder, elbow and quill; the wrist's link inertia is tiny (tool izz = 3e-4), so
/// k = 100 there would put a 577 rad/s link mode next to the 1 kHz sampling
/// (ωT ≈ 0.6, which the sampled MB loop does not survive): the wrist gets k = 1
/// (≈ 58 rad/s), J = 0.01, Fvm = 0.01.
pub fn scara_flex() -> FlexibleParameters<4> {
    FlexibleParameters {
        k: SVector::from([100.0, 100.0, 100.0, 1.0]),
        j: SVector::from([0.1, 0.1, 0.1, 0.01]),
        fvm: SVector::from([0.1, 0.1, 0.1, 0.01]),
    }
}

/// The worst relative mismatch between the logged (q_md, q̇md, q̈md) and central
/// differences of q_md and q̇md, after a 0.5 s transient (T = `t`).
pub fn qmd_derivative_mismatch<const N: usize>(
    log: &[(SVector<f64, N>, SVector<f64, N>, SVector<f64, N>)],
    t: f64,
) -> (f64, f64) {
    let (mut e1, mut e2): (f64, f64) = (0.0, 0.0);
    for k in 500..log.len() - 1 {
        let fd1 = (log[k + 1].0 - log[k - 1].0) / (2.0 * t);
        let fd2 = (log[k + 1].1 - log[k - 1].1) / (2.0 * t);
        e1 = e1.max((fd1 - log[k].1).amax() / (1.0 + log[k].1.amax()));
        e2 = e2.max((fd2 - log[k].2).amax() / (1.0 + log[k].2.amax()));
    }
    (e1, e2)
}
