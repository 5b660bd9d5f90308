//! NAC (38), (39), (43), (44) in closed loop.

use fjr_controller::{
    paper_rig, Controller, DerivativeSource, FlexibleParameters, Jet, Measurement, Nac, NacGains,
    PaperTrajectory, Setup, WeightDistribution,
};
use fjr_robots::generated::{Quanser2dof, ScaraRrpr};
use fjr_robots::{RigidDynamics, ScaledRegressor};
use nalgebra::{SMatrix, SVector};

use crate::sim::{qmd_derivative_mismatch, run, Plant, State};

type RigNac = Nac<Quanser2dof, 2, 5, 7, 10, 13>;

fn rig_plant() -> Plant<Quanser2dof, 2, 5> {
    Plant::new(Quanser2dof::nominal_base_parameters(), FlexibleParameters::described::<Quanser2dof, 5>().unwrap(), State::at_rest(SVector::zeros()))
}

fn rig_nac(gains: NacGains<2, 7, 10>, source: DerivativeSource) -> RigNac {
    let setup = Setup::nominal::<Quanser2dof>(FlexibleParameters::described::<Quanser2dof, 5>().unwrap()).with_derivatives(source);
    Nac::new(gains, setup).unwrap()
}

/// Bound on the RMS of q̃l over 20–50 s: 0.1 rad, the paper's worst hardware entry in
/// Table 2 (MB, joint 2: 0.1022), i.e. the NAC in simulation must do at least as
/// well as the worst controller did on the rig.
const RMS_BOUND: f64 = 0.1;

/// Sec. 5.1's gains with this crate's V (uniform on [−0.1, 0.1], seed 1) and
/// analytic q̇md, q̈md: no divergence over 50 s and RMS q̃l (20–50 s) below
/// [`RMS_BOUND`] — within the paper's worst hardware entry, not convergence to zero
/// (joint 2 stays at ≈ 0.066 rad RMS).
#[test]
fn paper_gains_and_small_input_weights_track_within_the_worst_table2_rms() {
    let mut c = rig_nac(NacGains::paper_rig(), DerivativeSource::Analytic);
    let res = run(&mut c, &mut rig_plant(), &paper_rig(), 50.0, 1e-3, 1, 20.0, |_, _, _, _, _| {});
    println!("NAC analytic, V ~ U[−0.1, 0.1]: RMS q̃l (20–50 s) = {:?}", res.rms.as_slice());
    assert!(res.diverged_at.is_none() && res.rms.amax() < RMS_BOUND, "{res:?}");
}

/// With filtered q̇md, q̈md (74)–(75) the loop needs V ~ U[−0.05, 0.05] to stay
/// bounded; joint 2 then tracks to ≈ 0.2 rad RMS only (Kp0₂ = 0.08 is weak).
#[test]
fn filtered_derivatives_bounded_with_smaller_input_weights() {
    let mut g = NacGains::paper_rig();
    g.weights.scale = 0.05;
    let mut c = rig_nac(g, DerivativeSource::Filtered);
    let res = run(&mut c, &mut rig_plant(), &paper_rig(), 50.0, 1e-3, 1, 20.0, |_, _, _, _, _| {});
    println!("NAC filtered, V ~ U[−0.05, 0.05]: RMS q̃l (20–50 s) = {:?}", res.rms.as_slice());
    assert!(res.diverged_at.is_none() && res.rms.amax() < 0.3, "{res:?}");
}

/// With V ~ U[−1, 1] (or N(0, 1)) the paper's gains diverge in simulation, and the
/// output loop (38)–(39) goes first: ‖y‖ passes 1 while ‖q̃l‖ is still below 0.1 rad,
/// with Ŵ growing alongside; the run is detected and stopped, not a NaN.
#[test]
fn unit_scale_input_weights_diverge_output_loop_first() {
    for (source, dist) in [
        (DerivativeSource::Filtered, WeightDistribution::Uniform),
        (DerivativeSource::Analytic, WeightDistribution::Uniform),
        (DerivativeSource::Analytic, WeightDistribution::Normal),
    ] {
        let mut g = NacGains::paper_rig();
        g.weights.scale = 1.0;
        g.weights.distribution = dist;
        let mut c = rig_nac(g, source);
        let mut first_y = None;
        let res = run(&mut c, &mut rig_plant(), &paper_rig(), 20.0, 1e-3, 1, 0.0, |k, m, r, _, c| {
            if first_y.is_none() && c.signals().y.norm() > 1.0 {
                first_y = Some((k as f64 * 1e-3, (r[0] - m.state.ql).norm(), c.weights().norm()));
            }
        });
        let (ty, el, w) = first_y.expect("y never grew");
        println!("NAC {source:?} {dist:?} scale 1: ‖y‖ > 1 at {ty:.3} s (‖q̃l‖ = {el:.4}, ‖Ŵ‖ = {w:.3}); diverged at {:?}", res.diverged_at);
        assert!(res.diverged_at.is_some_and(|t| t > ty), "{res:?}");
        assert!(el < 0.1, "{el}");
    }
}

/// The analytic q̇md, q̈md (after (44)) equal central differences of qmd, q̇md along
/// a closed-loop trajectory.
#[test]
fn analytic_qmd_derivatives_match_finite_differences() {
    let t = 1e-3;
    let mut c = rig_nac(NacGains::paper_rig(), DerivativeSource::Analytic);
    let mut log = [(SVector::<f64, 2>::zeros(), SVector::zeros(), SVector::zeros()); 4000];
    run(&mut c, &mut rig_plant(), &paper_rig(), 4.0, t, 1, 0.0, |k, _, _, _, c| {
        let s = c.signals();
        log[k] = (s.qmd, s.qmd_d, s.qmd_dd);
    });
    let (e1, e2) = qmd_derivative_mismatch(&log, t);
    println!("NAC: relative FD mismatch q̇md {e1:.2e}, q̈md {e2:.2e}");
    assert!(e1 < 1e-3 && e2 < 1e-2, "{e1} {e2}");
}

/// One step against an independent evaluation of (38), (39), (43), (44) (explicit
/// Euler at T), from a non-zero state reached by a few steps.
#[test]
fn one_step_matches_the_printed_laws() {
    let g = NacGains::paper_rig();
    let mut c = rig_nac(g, DerivativeSource::Analytic);
    let traj = paper_rig();
    let mut p = rig_plant();
    run(&mut c, &mut p, &traj, 1.0, 1e-3, 1, 0.0, |_, _, _, _, _| {});
    let (theta0, w0, v) = (c.theta(), c.weights(), c.input_weights());
    let m = p.measure();
    let r: Jet<SVector<f64, 2>, 5> = fjr_controller::ReferenceTrajectory::jet(&traj, 1.0);
    let tau = c.step(&m, &r);
    let s = c.signals();
    let o = g.output;
    let (e, ed) = (r[0] - m.state.ql, r[1] - m.state.qld);
    let phi = Quanser2dof::scaled_regressor(&m.state.ql, &m.state.qld, &r[2]);
    assert!((s.qmd - (phi * theta0 + m.state.ql + o.kp * e + o.kd * ed)).amax() < 1e-12, "(43)");
    let theta_d = SMatrix::<f64, 7, 7>::from_diagonal(&g.gamma_theta) * phi.transpose() * (g.k_theta * (e * g.gamma + ed));
    assert!((c.theta() - (theta0 + theta_d * 1e-3)).amax() < 1e-15, "(44)");
    let (em, emd) = (s.qmd - m.state.qm, s.qmd_d - m.state.qmd);
    let y = o.alpha1 * e + o.alpha2 * em + o.beta1 * ed + o.beta2 * emd;
    assert!((s.y - y).amax() < 1e-12, "y");
    let mut xf = SVector::<f64, 13>::zeros();
    for (block, sig) in [e, em, ed, emd, r[2], s.qmd_dd].iter().enumerate() {
        xf.fixed_rows_mut::<2>(2 * block).copy_from(sig);
    }
    xf[12] = 1.0;
    let sigma = (v.transpose() * xf).map(f64::tanh);
    let sign = y.map(|x| x.signum());
    let tau_ref = w0.transpose() * sigma + o.kp0 * y + g.delta * sign;
    assert!((tau - tau_ref).amax() < 1e-12, "(38)");
    // (38) as printed, Kp y for Kp0 y, would move τm by more than the tolerance here.
    assert!(((o.kp - o.kp0) * y).amax() > 1e-6, "Kp y and Kp0 y indistinguishable: y = {y}");
    let w_dot = SMatrix::<f64, 10, 10>::from_diagonal(&g.n) * (sigma * y.transpose() * g.alpha - w0 * (g.kappa * y.norm()));
    assert!((c.weights() - (w0 + w_dot * 1e-3)).amax() < 1e-14, "(39)");
    let _: Measurement<2> = m;
}

/// The NAC on the 4-DOF SCARA with the made-up flexible parameters of
/// [`crate::sim::scara_flex`]: short run, bounded, small error. Kp0 = 200 J keeps
/// the sampled output loop's rate β2 J⁻¹ Kp0 at 200/s (0.2 per sample; with the
/// wrist's J = 0.01 a uniform Kp0 = 20 gives 2 per sample, an unstable discrete loop).
#[test]
fn runs_on_the_scara() {
    let flex = crate::sim::scara_flex();
    let beta = ScaraRrpr::nominal_base_parameters();
    let eye = SMatrix::<f64, 4, 4>::identity();
    let output = fjr_controller::OutputGains { kp0: SMatrix::from_diagonal(&(flex.j * 200.0)), kp: eye * 2.0, kd: eye * 0.5, alpha1: eye * 0.48, alpha2: eye * 20.0, beta1: eye * 2.0, beta2: eye * 1.0 };
    let gains = NacGains::<4, 23, 10> {
        output,
        alpha: eye * 10.0,
        delta: eye * 0.01,
        kappa: 15.0,
        n: SVector::repeat(0.2),
        gamma_theta: SVector::repeat(0.01),
        gamma: 0.24,
        k_theta: SMatrix::from_diagonal(&flex.k),
        weights: fjr_controller::RandomWeights { seed: 7, distribution: WeightDistribution::Uniform, scale: 0.1 },
    };
    let mut c = Nac::<ScaraRrpr, 4, 12, 23, 10, 25>::new(gains, Setup::nominal::<ScaraRrpr>(flex)).unwrap();
    let traj = PaperTrajectory::new(SVector::from([0.5, 0.3, 0.05, 0.2]), SVector::from([0.2, 0.2, 0.02, 0.2]), SVector::from([1.5, 2.0, 1.0, 1.0]));
    let mut p = Plant::<ScaraRrpr, 4, 12>::new(beta, flex, State::at_rest(SVector::zeros()));
    let res = run(&mut c, &mut p, &traj, 10.0, 1e-3, 2, 6.0, |_, _, _, _, _| {});
    println!("NAC SCARA: RMS q̃l (6–10 s) = {:?}, max {}", res.rms.as_slice(), res.max_err);
    assert!(res.diverged_at.is_none() && res.rms.amax() < 0.01, "{res:?}");
}

#[test]
fn wrong_input_dimension_is_rejected() {
    let setup = Setup::nominal::<Quanser2dof>(FlexibleParameters::described::<Quanser2dof, 5>().unwrap());
    let r = Nac::<Quanser2dof, 2, 5, 7, 10, 12>::new(NacGains::paper_rig(), setup);
    assert!(matches!(r, Err(fjr_controller::GainError::WrongSize(_))));
}

#[test]
fn name_and_fault_latch() {
    let mut c = rig_nac(NacGains::paper_rig(), DerivativeSource::Analytic);
    assert_eq!(c.name(), "NAC");
    crate::faults::check_latch(&mut c);
}

/// `with_initial_estimate` sets θ̂(0), and `reset` returns to it (not to 0); qmd of
/// (43) at the first sample uses it.
#[test]
fn initial_estimate_is_the_reset_state() {
    let theta = SVector::<f64, 7>::from_fn(|i, _| 0.01 * (i + 1) as f64);
    let mut c = rig_nac(NacGains::paper_rig(), DerivativeSource::Analytic).with_initial_estimate(theta);
    assert_eq!(c.theta(), theta);
    let traj = paper_rig();
    let m = rig_plant().measure();
    let r: Jet<SVector<f64, 2>, 5> = fjr_controller::ReferenceTrajectory::jet(&traj, 0.5);
    c.step(&m, &r);
    let o = NacGains::paper_rig().output;
    let phi = Quanser2dof::scaled_regressor(&m.state.ql, &m.state.qld, &r[2]);
    let want = phi * theta + m.state.ql + o.kp * (r[0] - m.state.ql) + o.kd * (r[1] - m.state.qld);
    assert!((c.signals().qmd - want).amax() < 1e-12, "(43) with θ̂(0)");
    assert!(c.theta() != theta, "θ̂ adapts");
    c.reset();
    assert_eq!(c.theta(), theta);
}
