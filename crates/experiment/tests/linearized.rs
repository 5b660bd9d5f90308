//! The sampled loop linearized at rest (`fjr_experiment::linearized`) against what
//! the simulated robot does, and against the passive plant's own eigenvalues.

use fjr_controller::filters::RIG_PERIOD;
use fjr_controller::{Controller, DerivativeSource, FilterSettings, Jet, Measurement, ReferenceTrajectory, RobotParameters, Setup};
use fjr_experiment::controllers::{Kind, MbKind, NacKind};
use fjr_experiment::linearized::rest_mode;
use fjr_experiment::{robot, settings};
use fjr_plant::{run_closed_loop, FlexibleJointModel, JointState, PlantEffects, RunConfig, Sensing, Simulator, SimulatorConfig};
use fjr_robots::generated::{GripperArm, Quanser2dof, Ur5};
use fjr_robots::{RigidDynamics, ScaledRegressor};
use nalgebra::{DMatrix, Matrix2, SVector};

/// The reference resting at q0.
struct Hold<const N: usize>(SVector<f64, N>);

impl<const N: usize> ReferenceTrajectory<N> for Hold<N> {
    fn jet(&self, _t: f64) -> Jet<SVector<f64, N>, 5> {
        Jet::at_rest(self.0)
    }
}

/// `configs/arms/ROBOT.toml` with `sensing`, as a run's configuration.
fn arm_config<R: RigidDynamics<N, P>, const N: usize, const P: usize>(robot: &str, sensing: &str) -> settings::Config {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/arms").join(format!("{robot}.toml"));
    let text = format!("{}\n[effects]\nsensing = \"{sensing}\"\n", std::fs::read_to_string(path).unwrap());
    settings::for_robot::<R, N, P>(&text.parse().unwrap()).unwrap()
}

/// Kind `K`'s designed gains for `config` with its discontinuous terms off (as the
/// linearization sees them), built with analytic derivatives, and the nominal model.
fn designed<K, R, const N: usize, const P: usize, const S: usize>(config: &settings::Config) -> (K::Ctl, RobotParameters<N, P>)
where
    K: Kind<R, N, P, S>,
    R: ScaledRegressor<N, P, S>,
{
    let ctx = robot::context::<R, N, P, S>(config).unwrap();
    let gains = K::smooth(&K::designed(&ctx).unwrap());
    let setup = Setup { parameters: ctx.parameters, period: RIG_PERIOD, derivatives: DerivativeSource::Analytic, filter: FilterSettings::default() };
    (K::build(&gains, setup).unwrap(), ctx.parameters)
}

/// The growth rate (1/s) of the simulated loop at rest at `q0` after a 10⁻⁶ rad kick
/// on the first link: ln of the ratio of the largest second differences of the link
/// and rotor positions (a high-pass that keeps an oscillation and drops the slow sag
/// of a controller that does not hold gravity at this point, the NAC's) over two
/// windows `window` s long, `apart` s apart, the first from `start`.
fn simulated_growth<R: RigidDynamics<N, P>, C: Controller<N>, const N: usize, const P: usize>(
    parameters: &RobotParameters<N, P>,
    mut controller: C,
    q0: SVector<f64, N>,
    sensing: Sensing,
    (start, window, apart): (f64, f64, f64),
) -> f64 {
    let gravity = R::gravity(&parameters.beta, &q0);
    let qm0 = q0 + gravity.component_div(&parameters.flexible.k);
    let mut kicked = q0;
    kicked[0] += 1e-6;
    let initial = JointState { ql: kicked, qld: SVector::zeros(), qm: qm0, qmd: SVector::zeros() };
    let config = SimulatorConfig { effects: PlantEffects { sensing, ..PlantEffects::default() }, ..SimulatorConfig::default() };
    let mut plant = Simulator::new(FlexibleJointModel::<R, N, P>::new(*parameters), initial, &config).unwrap();
    let duration = start + apart + window;
    let log = run_closed_loop(&mut plant, &mut controller, &Hold(q0), duration, &RunConfig { rms_window: [0.0, duration], position_bound: 100.0 }).unwrap();
    assert!(log.divergence.is_none(), "{:?}", log.divergence);
    let largest = |from: f64| {
        let inside = |s: &&fjr_plant::Sample<N>| s.t >= from && s.t < from + window;
        log.samples.windows(3).filter(|w| inside(&&w[2])).map(|w| (w[2].ql - 2.0 * w[1].ql + w[0].ql).amax().max((w[2].qm - 2.0 * w[1].qm + w[0].qm).amax())).fold(0.0, f64::max)
    };
    (largest(start + apart) / largest(start)).ln() / apart
}

#[test]
fn the_nacs_growing_spring_mode_on_the_ur5_is_the_one_a_run_shows() {
    // With the rig's velocity filter the designed NAC pumps the UR5's coupled spring
    // mode (≈ 420 rad/s): the run diverged at 0.48 s (docs/gains.md).
    let config = arm_config::<Ur5, 6, 42>("ur5", "rig");
    let (nac, parameters) = designed::<NacKind<37>, Ur5, 6, 42, 145>(&config);
    let q0 = robot::trajectory::<Ur5, 6, 42>().jet(0.0)[0];
    let mode = rest_mode::<Ur5, _, 6, 42>(&parameters, &nac, &q0, Sensing::Rig, RIG_PERIOD).unwrap();
    assert!(!mode.is_stable() && (350.0..500.0).contains(&mode.frequency), "{mode:?}");
    let simulated = simulated_growth::<Ur5, _, 6, 42>(&parameters, nac, q0, Sensing::Rig, (0.1, 0.05, 0.2));
    assert!((simulated / mode.growth - 1.0).abs() < 0.2, "predicted {} /s, simulated {simulated} /s", mode.growth);
    // With exact velocities the same design holds the arm: no mode grows.
    let config = arm_config::<Ur5, 6, 42>("ur5", "ideal");
    let (nac, parameters) = designed::<NacKind<37>, Ur5, 6, 42, 145>(&config);
    assert!(rest_mode::<Ur5, _, 6, 42>(&parameters, &nac, &q0, Sensing::Ideal, RIG_PERIOD).unwrap().is_stable());
}

#[test]
fn mbs_growing_link_mode_on_the_gripper_arm_is_the_one_a_run_shows() {
    // MB with the rig's filter on the gripper arm: a slow (≈ 40 rad/s) growing mode;
    // the run diverged at 1.14 s.
    let config = arm_config::<GripperArm, 4, 33>("gripper_arm", "rig");
    let (mb, parameters) = designed::<MbKind, GripperArm, 4, 33, 94>(&config);
    let q0 = robot::trajectory::<GripperArm, 4, 33>().jet(0.0)[0];
    let mode = rest_mode::<GripperArm, _, 4, 33>(&parameters, &mb, &q0, Sensing::Rig, RIG_PERIOD).unwrap();
    assert!(!mode.is_stable() && (20.0..60.0).contains(&mode.frequency), "{mode:?}");
    let simulated = simulated_growth::<GripperArm, _, 4, 33>(&parameters, mb, q0, Sensing::Rig, (1.0, 0.3, 0.8));
    assert!((simulated / mode.growth - 1.0).abs() < 0.2, "predicted {} /s, simulated {simulated} /s", mode.growth);
}

/// A controller that commands a constant torque: the loop is the plant alone.
#[derive(Clone)]
struct Constant<const N: usize>(SVector<f64, N>);

impl<const N: usize> Controller<N> for Constant<N> {
    fn name(&self) -> &'static str {
        "constant"
    }
    fn step(&mut self, _m: &Measurement<N>, _r: &Jet<SVector<f64, N>, 5>) -> SVector<f64, N> {
        self.0
    }
    fn fault(&self) -> Option<fjr_controller::Fault> {
        None
    }
    fn reset(&mut self) {}
}

#[test]
fn with_a_constant_torque_the_loop_is_the_passive_plant_sampled() {
    // The rig at rest with gravity held by the springs: the loop's largest eigenvalue is
    // e^{sT} of the passive linearization's slowest-decaying s, built here from its
    // blocks: M q̈l = −(K + ∂g/∂q) q̃l − Fvl q̇l + K q̃m, J q̈m = K (q̃l − q̃m) − Fvm q̇m.
    type Rig = Quanser2dof;
    let parameters = RobotParameters::described::<Rig>().unwrap();
    let q0 = SVector::from([0.3, -0.7]);
    let gravity = Rig::gravity(&parameters.beta, &q0);
    let mode = rest_mode::<Rig, _, 2, 5>(&parameters, &Constant(gravity), &q0, Sensing::Rig, RIG_PERIOD).unwrap();
    let f = parameters.flexible;
    let m = Rig::mass_matrix(&parameters.beta, &q0);
    let m_inv = m.try_inverse().unwrap();
    let h = 1e-6;
    let g_slope = Matrix2::from_fn(|i, j| {
        let mut e = SVector::<f64, 2>::zeros();
        e[j] = h;
        (Rig::gravity(&parameters.beta, &(q0 + e))[i] - Rig::gravity(&parameters.beta, &(q0 - e))[i]) / (2.0 * h)
    });
    let k = Matrix2::from_diagonal(&f.k);
    // Fvl is diagonal: the friction of a unit rate on each joint.
    let fvl = Matrix2::from_fn(|i, j| Rig::friction(&parameters.beta, &SVector::from_fn(|r, _| if r == j { 1.0 } else { 0.0 }))[i]);
    let mut a = DMatrix::<f64>::zeros(8, 8);
    let put = |a: &mut DMatrix<f64>, r: usize, c: usize, b: &Matrix2<f64>| a.view_mut((2 * r, 2 * c), (2, 2)).copy_from(b);
    put(&mut a, 0, 1, &Matrix2::identity());
    put(&mut a, 1, 0, &(-m_inv * (k + g_slope)));
    put(&mut a, 1, 1, &(-m_inv * fvl));
    put(&mut a, 1, 2, &(m_inv * k));
    put(&mut a, 2, 3, &Matrix2::identity());
    let j_inv = Matrix2::from_diagonal(&f.j.map(|j| 1.0 / j));
    put(&mut a, 3, 0, &(j_inv * k));
    put(&mut a, 3, 2, &(-j_inv * k));
    put(&mut a, 3, 3, &(-j_inv * Matrix2::from_diagonal(&f.fvm)));
    let slowest = a.complex_eigenvalues().iter().copied().max_by(|x, y| x.re.total_cmp(&y.re)).unwrap();
    assert!((mode.growth - slowest.re).abs() < 1e-3 * slowest.re.abs().max(1.0), "loop {mode:?}, passive s = {slowest}");
    assert!((mode.frequency - slowest.im.abs()).abs() < 1e-3 * slowest.im.abs().max(1.0), "loop {mode:?}, passive s = {slowest}");
}

/// A rotor PID about the rest point: τ = g(q0) + Kp e − Kd q̇m + Ki T Σ e, e = qm0 − qm
/// (Euler-integrated, as the adaptation laws are).
#[derive(Clone)]
struct RotorPid<const N: usize> {
    hold: SVector<f64, N>,
    target: SVector<f64, N>,
    gains: [f64; 3],
    integral: SVector<f64, N>,
}

impl<const N: usize> Controller<N> for RotorPid<N> {
    fn name(&self) -> &'static str {
        "PID"
    }
    fn step(&mut self, m: &Measurement<N>, _r: &Jet<SVector<f64, N>, 5>) -> SVector<f64, N> {
        let [kp, kd, ki] = self.gains;
        let e = self.target - m.state.qm;
        let tau = self.hold + e * kp - m.state.qmd * kd + self.integral * ki;
        self.integral += e * RIG_PERIOD;
        tau
    }
    fn fault(&self) -> Option<fjr_controller::Fault> {
        None
    }
    fn reset(&mut self) {
        self.integral = SVector::zeros();
    }
}

#[test]
fn an_integrator_in_the_controller_is_part_of_the_loop() {
    // The rig held by a rotor PID: with too much integral action the loop grows, at the
    // rate the simulated rig shows; the same PID without its integral decays. An
    // analysis that dropped the integrator (the impulse response's lasting step) would
    // call both stable.
    type Rig = Quanser2dof;
    let parameters = RobotParameters::described::<Rig>().unwrap();
    let q0 = SVector::from([0.3, -0.7]);
    let hold = Rig::gravity(&parameters.beta, &q0);
    let target = q0 + hold.component_div(&parameters.flexible.k);
    for ki in [0.0, 300.0] {
        let pid = RotorPid { hold, target, gains: [2.0, 0.05, ki], integral: SVector::zeros() };
        let mode = rest_mode::<Rig, _, 2, 5>(&parameters, &pid, &q0, Sensing::Ideal, RIG_PERIOD).unwrap();
        assert_eq!(mode.is_stable(), ki == 0.0, "Ki = {ki}: {mode:?}");
        // Measured: −0.061/s predicted, −0.076/s simulated; 5.00/s and 4.43/s.
        let simulated = simulated_growth::<Rig, _, 2, 5>(&parameters, pid, q0, Sensing::Ideal, (1.0, 0.5, 1.0));
        assert!((simulated / mode.growth - 1.0).abs() < 0.3, "Ki = {ki}: predicted {} /s, simulated {simulated} /s", mode.growth);
    }
}
