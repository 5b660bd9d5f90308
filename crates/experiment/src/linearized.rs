//! The sampled closed loop linearized at rest: whether a controller's gains hold the
//! simulated robot still at a configuration as the 1 kHz loop runs it — the command
//! held over each period, the velocities exact or from the rig's average filter
//! (71)–(73) — before a run shows it (docs/gains.md, "Checked on the sampled loop").
//!
//! At a configuration q0 the robot rests with its springs carrying gravity
//! (q_l = q0, q_m = q0 + K⁻¹g(q0), τm = g(q0)) and the reference rests at q0. Around
//! that point:
//!
//! * the plant (1)–(2) is linearized by central differences of its accelerations and
//!   discretized exactly for a held torque (the matrix exponential of
//!   [[A, B], [0, 0]]·T);
//! * the controller is linearized as it runs: a copy settled at the rest point for
//!   [`MEMORY`] samples is stepped with one measurement perturbed and then
//!   [`MEMORY`] − 1 unperturbed ones, and the torques' central differences are the
//!   impulse response D₀ … D_{L−1} of τ(k) = Σⱼ Dⱼ x̂(k − j) in the measurements x̂,
//!   its last sample read as the lasting step of an integrator (an Euler-integrated
//!   adaptation law). That is exact for a controller whose torque depends on its last
//!   L measurements and on integrals of them (analytic derivatives; DC-BD's backward
//!   difference needs two samples), and approximate for a slowly decaying filter (the
//!   derivative filters (74)–(75));
//! * with the rig's sensing the measured velocities are the average filter's output
//!   over the last 2p + 2 position samples, computed by the filter itself.
//!
//! The loop's state is x(k), the last L − 2 measurements (fewer where the response
//! ends sooner), with the rig's sensing the last 2p + 1 positions, and the
//! integrator's sum; the loop is stable iff every eigenvalue of its matrix lies inside
//! the unit circle (up to [`MARGINAL_GROWTH`]). The largest, λ, gives the growth per
//! second ln|λ|/T and the frequency |arg λ|/T of the mode that grows first.

use anyhow::{anyhow, Result};
use fjr_controller::filters::{RigVelocityFilter, RIG_AVERAGE_ORDER};
use fjr_controller::{Controller, Jet, JointState, Measurement, PaperTrajectory, ReferenceTrajectory, RobotParameters};
use fjr_plant::{FlexibleJointModel, Sensing};
use fjr_robots::RigidDynamics;
use nalgebra::{DMatrix, DVector, SVector};

/// The relative step of every central difference.
const STEP: f64 = 1e-6;

/// Growth rates ln|λ|/T within this of zero \[1/s\] are neither growth nor decay: an
/// integrator the loop does not close (an adaptation law's estimate along a direction
/// rest does not excite) sits at |λ| = 1 up to round-off. 10⁻³/s is e-fold in 1000 s.
pub const MARGINAL_GROWTH: f64 = 1e-3;

/// Samples of the controller's impulse response kept, L.
pub const MEMORY: usize = 12;

/// Position samples the rig's velocity filter reads: the current one and 2p + 1
/// before it.
const FILTER_TAPS: usize = 2 * RIG_AVERAGE_ORDER + 2;

/// Configurations a loop is checked at: the reference's positions at 0, ⅓, ⅔ and all
/// of `duration`.
pub fn configurations<const N: usize>(reference: &PaperTrajectory<N>, duration: f64) -> Vec<SVector<f64, N>> {
    (0..=3).map(|k| reference.jet(duration * k as f64 / 3.0)[0]).collect()
}

/// The largest eigenvalue of the sampled closed loop linearized at one configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RestMode<const N: usize> {
    /// The configuration q0 \[rad or m\].
    pub configuration: SVector<f64, N>,
    /// |λ|: below 1 the loop holds the robot there, above it the mode grows.
    pub radius: f64,
    /// ln|λ| / T \[1/s\]: the mode's growth (negative: decay) rate.
    pub growth: f64,
    /// |arg λ| / T \[rad/s\]: the mode's frequency (up to π/T).
    pub frequency: f64,
}

impl<const N: usize> RestMode<N> {
    /// Whether the mode does not grow: ln|λ|/T ≤ [`MARGINAL_GROWTH`].
    pub fn is_stable(&self) -> bool {
        self.growth <= MARGINAL_GROWTH
    }
}

/// One line on `modes` (one per configuration): the largest |λ| and what its mode does.
pub fn summary<const N: usize>(modes: &[RestMode<N>]) -> String {
    let Some(worst) = modes.iter().max_by(|a, b| a.radius.total_cmp(&b.radius)) else { return "sampled loop linearized at rest: no configuration".into() };
    let verdict = if !worst.is_stable() {
        format!("a mode at {:.0} rad/s grows {:.2}/s", worst.frequency, worst.growth)
    } else if worst.growth >= -MARGINAL_GROWTH {
        "no mode grows (the slowest is an integrator the loop leaves open, |λ| = 1 to round-off)".to_string()
    } else {
        format!("every mode decays (the slowest at {:.0} rad/s, {:.2}/s)", worst.frequency, -worst.growth)
    };
    format!("sampled loop linearized at rest ({} configurations along the reference): largest |λ| = {:.5}, {verdict}", modes.len(), worst.radius)
}

/// The loop's largest eigenvalue at rest at `q0`: `controller` (a copy of it, from
/// its current state) on the robot of `parameters`, sampled every `period` with
/// `sensing`.
pub fn rest_mode<R, C, const N: usize, const P: usize>(
    parameters: &RobotParameters<N, P>,
    controller: &C,
    q0: &SVector<f64, N>,
    sensing: Sensing,
    period: f64,
) -> Result<RestMode<N>>
where
    R: RigidDynamics<N, P>,
    C: Controller<N> + Clone,
{
    let at = |what: &str| anyhow!("the loop cannot be linearized at rest at q = {:?}: {what}", q0.as_slice());
    if !(period.is_finite() && period > 0.0) {
        return Err(at("the period must be finite and positive"));
    }
    let gravity = R::gravity(&parameters.beta, q0);
    let rest = JointState { ql: *q0, qld: SVector::zeros(), qm: q0 + gravity.component_div(&parameters.flexible.k), qmd: SVector::zeros() };
    let (phi, gamma) = held_plant::<R, N, P>(parameters, &rest, &gravity, period).ok_or_else(|| at("the mass matrix is not positive definite"))?;
    let response = impulse_response(controller, &rest, period).ok_or_else(|| at("the controller faults or gives a non-finite torque"))?;
    let a = closed_loop(&phi, &gamma, &response, sensing, period);
    if !a.iter().all(|x| x.is_finite()) {
        return Err(at("the linearized loop is not finite"));
    }
    let eigenvalues = faer::Mat::<f64>::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)]).eigenvalues().map_err(|_| at("the eigenvalue iteration did not converge"))?;
    let largest = eigenvalues.iter().max_by(|x, y| x.re.hypot(x.im).total_cmp(&y.re.hypot(y.im))).ok_or_else(|| at("no eigenvalue"))?;
    let radius = largest.re.hypot(largest.im);
    Ok(RestMode { configuration: *q0, radius, growth: radius.ln() / period, frequency: largest.im.atan2(largest.re).abs() / period })
}

/// The state x = (q_l, q̇_l, q_m, q̇_m) as one column of 4N numbers.
fn flatten<const N: usize>(x: &JointState<N>) -> DVector<f64> {
    DVector::from_iterator(4 * N, [x.ql, x.qld, x.qm, x.qmd].iter().flat_map(|v| v.iter().copied()))
}

/// The joint state of a column of 4N numbers ([`flatten`]'s inverse).
fn unflatten<const N: usize>(v: &DVector<f64>) -> JointState<N> {
    let part = |k: usize| SVector::<f64, N>::from_fn(|i, _| v[k * N + i]);
    JointState { ql: part(0), qld: part(1), qm: part(2), qmd: part(3) }
}

/// The step of the central difference in a coordinate of value `x`.
fn step_at(x: f64) -> f64 {
    STEP * x.abs().max(1.0)
}

/// Φ, Γ of x(k+1) = Φ x(k) + Γ τ(k): the plant linearized at `rest` (torque `tau`)
/// with the torque held over `period`. `None` where the mass matrix is indefinite.
fn held_plant<R: RigidDynamics<N, P>, const N: usize, const P: usize>(
    parameters: &RobotParameters<N, P>,
    rest: &JointState<N>,
    tau: &SVector<f64, N>,
    period: f64,
) -> Option<(DMatrix<f64>, DMatrix<f64>)> {
    let model = FlexibleJointModel::<R, N, P>::new(*parameters);
    let n = 4 * N;
    // (x, τm) as one column of 5N numbers, and its rate ẋ.
    let z0 = DVector::from_iterator(5 * N, flatten(rest).iter().chain(tau.iter()).copied());
    let rate = |z: &DVector<f64>| -> Option<DVector<f64>> {
        let s = unflatten::<N>(&z.rows(0, n).into_owned());
        let u = SVector::<f64, N>::from_fn(|i, _| z[n + i]);
        let acc = model.accelerations(&s, &u, &SVector::zeros()).ok()?;
        Some(flatten(&JointState { ql: s.qld, qld: acc.qldd, qm: s.qmd, qmd: acc.qmdd }))
    };
    let mut augmented = DMatrix::<f64>::zeros(5 * N, 5 * N);
    for col in 0..5 * N {
        let h = step_at(z0[col]);
        let (mut plus, mut minus) = (z0.clone(), z0.clone());
        plus[col] += h;
        minus[col] -= h;
        let slope = (rate(&plus)? - rate(&minus)?) * (period / (2.0 * h));
        augmented.view_mut((0, col), (n, 1)).copy_from(&slope);
    }
    let e = augmented.exp();
    Some((e.view((0, 0), (n, n)).into_owned(), e.view((0, n), (n, N)).into_owned()))
}

/// D₀ … D_{L−1} (each N × 4N) of a copy of `controller` settled at the measurement
/// `rest` with the reference at rest there. `None` if a step faults.
fn impulse_response<C: Controller<N> + Clone, const N: usize>(controller: &C, rest: &JointState<N>, period: f64) -> Option<Vec<DMatrix<f64>>> {
    let reference = Jet::at_rest(rest.ql);
    let mut settled = controller.clone();
    let step = |c: &mut C, k: usize, state: JointState<N>| {
        let tau = c.step(&Measurement { t: k as f64 * period, state }, &reference);
        (c.fault().is_none() && tau.iter().all(|t| t.is_finite())).then_some(tau)
    };
    for k in 0..MEMORY {
        step(&mut settled, k, *rest)?;
    }
    let x0 = flatten(rest);
    let mut response = vec![DMatrix::<f64>::zeros(N, 4 * N); MEMORY];
    for col in 0..4 * N {
        let h = step_at(x0[col]);
        let torques = |sign: f64| -> Option<Vec<SVector<f64, N>>> {
            let mut c = settled.clone();
            let mut kicked = x0.clone();
            kicked[col] += sign * h;
            (0..MEMORY).map(|j| step(&mut c, MEMORY + j, if j == 0 { unflatten(&kicked) } else { *rest })).collect()
        };
        let (plus, minus) = (torques(1.0)?, torques(-1.0)?);
        for (d, (p, m)) in response.iter_mut().zip(plus.iter().zip(&minus)) {
            d.view_mut((0, col), (N, 1)).copy_from(&((p - m) / (2.0 * h)));
        }
    }
    Some(response)
}

/// The closed loop's matrix. The impulse response's last sample D_{L−1} is read as
/// the step an integrator leaves (the adaptation laws, Euler-integrated: a kick moves
/// the estimate once and the torque keeps the change): τ(k) = Σⱼ (Dⱼ − D_{L−1})
/// x̂(k − j) + D_{L−1} Σ_{i≤k} x̂(i), the sum kept in the r directions D_{L−1} = U Σ Vᵀ
/// reaches (w(k) = w(k − 1) + Σ_r V_rᵀ x̂(k), its torque U_r w). The state: x(k)
/// (4N), the measurements of the L − 2 samples before k (4N each, most recent first),
/// with the rig's sensing the link and rotor positions of the 2p + 1 samples before k
/// (2N each), and w (r).
fn closed_loop(phi: &DMatrix<f64>, gamma: &DMatrix<f64>, response: &[DMatrix<f64>], sensing: Sensing, period: f64) -> DMatrix<f64> {
    let n = gamma.ncols();
    let tail = &response[response.len() - 1];
    let mut response: Vec<DMatrix<f64>> = response[..response.len() - 1].iter().map(|d| d - tail).collect();
    // Samples past the last one with a part of its own are not state (most controllers
    // read only the current measurement): dropping them keeps the matrix small.
    let scale = response.iter().map(|d| d.amax()).fold(0.0, f64::max);
    while response.len() > 1 && response[response.len() - 1].amax() <= 1e-9 * scale {
        response.pop();
    }
    let (into_sum, out_of_sum) = integrator(tail);
    let (x_len, m_len) = (4 * n, 4 * n * (response.len() - 1));
    let past = match sensing {
        Sensing::Ideal => 0,
        Sensing::Rig => FILTER_TAPS - 1,
    };
    let sum_at = x_len + m_len + past * 2 * n;
    let dim = sum_at + into_sum.nrows();
    let mut a = DMatrix::<f64>::zeros(dim, dim);
    for col in 0..dim {
        let z = DVector::from_fn(dim, |i, _| if i == col { 1.0 } else { 0.0 });
        let x = z.rows(0, x_len).into_owned();
        let measurements = z.rows(x_len, m_len);
        let positions = z.rows(x_len + m_len, past * 2 * n);
        // What the controller reads now: positions as they are, velocities exact or filtered.
        let mut measured = x.clone();
        if past > 0 {
            let sample = |k: usize| -> (DVector<f64>, DVector<f64>) {
                if k == 0 {
                    (x.rows(0, n).into_owned(), x.rows(2 * n, n).into_owned())
                } else {
                    let s = positions.rows((k - 1) * 2 * n, 2 * n);
                    (s.rows(0, n).into_owned(), s.rows(n, n).into_owned())
                }
            };
            let oldest_first: Vec<_> = (0..FILTER_TAPS).rev().map(sample).collect();
            measured.rows_mut(n, n).copy_from(&filtered_velocities(&oldest_first, |s| &s.0, period));
            measured.rows_mut(3 * n, n).copy_from(&filtered_velocities(&oldest_first, |s| &s.1, period));
        }
        let sum = z.rows(sum_at, into_sum.nrows()) + &into_sum * &measured;
        let mut tau = &response[0] * &measured + &out_of_sum * &sum;
        for (j, d) in response.iter().enumerate().skip(1) {
            tau += d * measurements.rows((j - 1) * x_len, x_len);
        }
        let mut next = DVector::<f64>::zeros(dim);
        next.rows_mut(0, x_len).copy_from(&(phi * &x + gamma * tau));
        next.rows_mut(sum_at, into_sum.nrows()).copy_from(&sum);
        // Every history moves back one sample; its newest entry is this sample's.
        if m_len > 0 {
            next.rows_mut(x_len, x_len).copy_from(&measured);
            next.rows_mut(2 * x_len, m_len - x_len).copy_from(&measurements.rows(0, m_len - x_len));
        }
        if past > 0 {
            let start = x_len + m_len;
            next.rows_mut(start, n).copy_from(&x.rows(0, n));
            next.rows_mut(start + n, n).copy_from(&x.rows(2 * n, n));
            next.rows_mut(start + 2 * n, (past - 1) * 2 * n).copy_from(&positions.rows(0, (past - 1) * 2 * n));
        }
        a.set_column(col, &next);
    }
    a
}

/// (Σ_r V_rᵀ, U_r) of `tail` = U Σ Vᵀ over its r singular values above round-off:
/// what the integrator sums, and the torque of the sum.
fn integrator(tail: &DMatrix<f64>) -> (DMatrix<f64>, DMatrix<f64>) {
    let svd = tail.clone().svd(true, true);
    let (Some(u), Some(v_t)) = (svd.u, svd.v_t) else { return (DMatrix::zeros(0, tail.ncols()), DMatrix::zeros(tail.nrows(), 0)) };
    let largest = svd.singular_values.max();
    let kept: Vec<usize> = (0..svd.singular_values.len()).filter(|&i| svd.singular_values[i] > 1e-9 * largest.max(1.0)).collect();
    let into = DMatrix::from_fn(kept.len(), tail.ncols(), |r, c| svd.singular_values[kept[r]] * v_t[(kept[r], c)]);
    let out = DMatrix::from_fn(tail.nrows(), kept.len(), |r, c| u[(r, kept[c])]);
    (into, out)
}

/// The rig's velocity filter's output at the last of `samples` (oldest first) for the
/// positions `pick` takes from each, computed by the filter itself from rest at the
/// first. NaN if the period is unusable (the caller checked it).
fn filtered_velocities<S>(samples: &[S], pick: fn(&S) -> &DVector<f64>, period: f64) -> DVector<f64> {
    let n = pick(&samples[0]).len();
    DVector::from_fn(n, |i, _| {
        let Ok(mut filter) = RigVelocityFilter::<1>::new(RIG_AVERAGE_ORDER, period) else { return f64::NAN };
        filter.reset(SVector::from([pick(&samples[0])[i]]));
        samples[1..].iter().fold(0.0, |_, s| filter.update(SVector::from([pick(s)[i]]))[0])
    })
}
