//! MB (20), (31), (35), (36) in closed loop with the exact model.

use fjr_controller::{
    paper_rig, Controller, DerivativeFilter, DerivativeSource, Discretization, FilterSettings, FlexibleParameters, Mb,
    MbGains, Setup,
};
use fjr_robots::generated::{Quanser2dof, ScaraRrpr};
use fjr_robots::RigidDynamics;
use nalgebra::SVector;

use crate::sim::{qmd_derivative_mismatch, run, Plant, State};

fn rig_plant(ql0: SVector<f64, 2>) -> Plant<Quanser2dof, 2, 5> {
    Plant::new(Quanser2dof::nominal_base_parameters(), FlexibleParameters::described::<Quanser2dof, 5>().unwrap(), State::at_rest(ql0))
}

fn rig_mb(source: DerivativeSource, period: f64) -> Mb<Quanser2dof, 2, 5> {
    let mut setup = Setup::nominal::<Quanser2dof>(FlexibleParameters::described::<Quanser2dof, 5>().unwrap()).with_derivatives(source);
    setup.period = period;
    Mb::new(MbGains::paper_rig(), setup).unwrap()
}

/// The decay rates β2 J⁻¹ Kp0 of (21)–(22).
fn rates() -> SVector<f64, 2> {
    let (g, fl) = (MbGains::paper_rig(), FlexibleParameters::described::<Quanser2dof, 5>().unwrap());
    SVector::from_fn(|i, _| g.beta2[(i, i)] * g.kp0[(i, i)] / fl.j[i])
}

/// (20) makes (21) hold exactly at each sample instant (where the held torque equals
/// the law's): ẏ = α1 q̃̇l + α2 q̃̇m + β1 q̃̈l + β2 q̃̈m, with q̈l, q̈m the plant's under
/// the commanded τ, equals −β2 J⁻¹ Kp0 y.
#[test]
fn output_derivative_is_eq21_at_every_sample() {
    let g = MbGains::paper_rig();
    let mut c = rig_mb(DerivativeSource::Analytic, 1e-3);
    let mut p = rig_plant(SVector::from([0.1, -0.1]));
    let plant = p;
    let mut worst: f64 = 0.0;
    run(&mut c, &mut p, &paper_rig(), 5.0, 1e-3, 1, 0.0, |_, m, r, tau, c| {
        let s = c.signals();
        let x = m.state;
        let d = plant.deriv(&x, tau);
        let yd = g.alpha1 * (r[1] - m.state.qld) + g.alpha2 * (s.qmd_d - m.state.qmd)
            + g.beta1 * (r[2] - d.qld) + g.beta2 * (s.qmd_dd - d.qmd);
        let pred = -rates().component_mul(&s.y);
        worst = worst.max((yd - pred).amax() / (1.0 + pred.amax()));
    });
    assert!(worst < 1e-9, "ẏ deviates from (21) by {worst}");
}

/// Between samples the torque is held (ZOH), so y(t) follows y(T)e^{−β2J⁻¹Kp0 (t−T)}
/// up to an O(T) error: halving T halves the deviation. (From t = T: the reference's
/// q⃛ld jumps at t = 0, which makes q̇md and so y jump in the first sample.)
#[test]
fn output_follows_eq21_solution_to_first_order_in_t() {
    let deviation = |period: f64| {
        let mut c = rig_mb(DerivativeSource::Analytic, period);
        let mut p = rig_plant(SVector::from([0.1, -0.1]));
        let mut y0 = None;
        let mut worst: f64 = 0.0;
        let mut scale: f64 = 0.0;
        run(&mut c, &mut p, &paper_rig(), 5.0, period, 1, 0.0, |k, _, _, _, c| {
            if k == 0 {
                return; // q⃛ld jumps at t = 0 (trajectory.rs), so y does: start at t = T.
            }
            let y = c.signals().y;
            let y0 = *y0.get_or_insert(y);
            scale = y0.amax();
            let t = (k - 1) as f64 * period;
            let pred = SVector::<f64, 2>::from_fn(|i, _| y0[i] * (-rates()[i] * t).exp());
            worst = worst.max((y - pred).amax());
        });
        worst / scale
    };
    let (d1, d2) = (deviation(1e-3), deviation(0.5e-3));
    println!("MB: max |y − y(0)e^(At)| / |y(0)| = {d1:.4} at T = 1 ms, {d2:.4} at T = 0.5 ms");
    assert!(d1 < 0.01, "{d1}");
    assert!((1.7..2.3).contains(&(d1 / d2)), "not first order in T: {d1} / {d2}");
}

/// With the exact model the tracking error vanishes (Sec. 3): RMS of q̃l over 20–50 s.
#[test]
fn tracks_the_paper_trajectory_with_the_exact_model() {
    for (source, bound) in [(DerivativeSource::Analytic, 2e-4), (DerivativeSource::Filtered, 0.05)] {
        let mut c = rig_mb(source, 1e-3);
        let mut p = rig_plant(SVector::from([0.1, -0.1]));
        let res = run(&mut c, &mut p, &paper_rig(), 50.0, 1e-3, 1, 20.0, |_, _, _, _, _| {});
        println!("MB {source:?}: RMS q̃l (20–50 s) = {:?}, max {}", res.rms.as_slice(), res.max_err);
        assert!(res.diverged_at.is_none() && res.rms.amax() < bound, "{source:?}: {res:?}");
    }
}

/// The analytic q̇md, q̈md (after (36)) equal central differences of qmd, q̇md along
/// a closed-loop trajectory.
#[test]
fn analytic_qmd_derivatives_match_finite_differences() {
    let t = 1e-3;
    let mut c = rig_mb(DerivativeSource::Analytic, t);
    let mut p = rig_plant(SVector::from([0.1, -0.1]));
    let mut log = [(SVector::<f64, 2>::zeros(), SVector::zeros(), SVector::zeros()); 4000];
    run(&mut c, &mut p, &paper_rig(), 4.0, t, 1, 0.0, |k, _, _, _, c| {
        let s = c.signals();
        log[k] = (s.qmd, s.qmd_d, s.qmd_dd);
    });
    let (e1, e2) = qmd_derivative_mismatch(&log, t);
    println!("MB: relative FD mismatch q̇md {e1:.2e}, q̈md {e2:.2e}");
    assert!(e1 < 1e-4 && e2 < 1e-3, "{e1} {e2}");
}

/// MB on the 4-DOF SCARA (prismatic quill, gravity) with the made-up flexible
/// parameters of [`crate::sim::scara_flex`], exact model: the error vanishes.
#[test]
fn converges_on_the_scara() {
    let flex = crate::sim::scara_flex();
    let beta = ScaraRrpr::nominal_base_parameters();
    let eye = nalgebra::SMatrix::<f64, 4, 4>::identity();
    let gains = MbGains { kp0: eye * 2.0, kp: eye * 2.0, kd: eye * 0.5, alpha1: eye * 2.0, alpha2: eye * 20.0, beta1: eye * 4.0, beta2: eye * 2.0 };
    let mut c = Mb::<ScaraRrpr, 4, 12>::new(gains, Setup::nominal::<ScaraRrpr>(flex)).unwrap();
    let traj = fjr_controller::PaperTrajectory::new(SVector::from([0.5, 0.3, 0.05, 0.2]), SVector::from([0.2, 0.2, 0.02, 0.2]), SVector::from([1.5, 2.0, 1.0, 1.0]));
    let mut p = Plant::<ScaraRrpr, 4, 12>::new(beta, flex, State::at_rest(SVector::zeros()));
    let res = run(&mut c, &mut p, &traj, 8.0, 1e-3, 2, 6.0, |_, _, _, _, _| {});
    println!("MB SCARA: RMS q̃l (6–8 s) = {:?}", res.rms.as_slice());
    assert!(res.diverged_at.is_none() && res.rms.amax() < 1e-3, "{res:?}");
}

#[test]
fn name_and_fault_latch() {
    let mut c = rig_mb(DerivativeSource::Analytic, 1e-3);
    assert_eq!(c.name(), "MB");
    crate::faults::check_latch(&mut c);
}

/// In filtered mode q̇md and q̈md are G1(qmd) and G1²(qmd) with the setup's own filter
/// settings (here λ = 30 rad/s, Tustin; not the rig's λ = 10, ZOH).
#[test]
fn filtered_qmd_uses_the_configured_filter() {
    let filter = FilterSettings { lambda: 30.0, discretization: Discretization::Tustin };
    let setup = Setup { filter, ..Setup::nominal::<Quanser2dof>(FlexibleParameters::described::<Quanser2dof, 5>().unwrap()) }
        .with_derivatives(DerivativeSource::Filtered);
    let mut c = Mb::<Quanser2dof, 2, 5>::new(MbGains::paper_rig(), setup).unwrap();
    let mut first = DerivativeFilter::<2, 1>::new(30.0, 1e-3, Discretization::Tustin).unwrap();
    let mut second = DerivativeFilter::<2, 2>::new(30.0, 1e-3, Discretization::Tustin).unwrap();
    let mut rig = DerivativeFilter::<2, 1>::new(10.0, 1e-3, Discretization::Zoh).unwrap();
    let (mut p, mut worst, mut rig_gap) = (rig_plant(SVector::from([0.1, -0.1])), 0.0f64, 0.0f64);
    run(&mut c, &mut p, &paper_rig(), 0.5, 1e-3, 1, 0.0, |_, _, _, _, c| {
        let s = c.signals();
        let (d1, d2) = (first.update(s.qmd), second.update(s.qmd));
        worst = worst.max((d1 - s.qmd_d).amax()).max((d2 - s.qmd_dd).amax());
        rig_gap = rig_gap.max((rig.update(s.qmd) - s.qmd_d).amax());
    });
    assert!(worst < 1e-12, "q̇md, q̈md differ from the configured filter's by {worst}");
    assert!(rig_gap > 1e-3, "the rig's filter would give the same q̇md (gap {rig_gap})");
}
