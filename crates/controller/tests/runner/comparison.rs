//! DC-BD (78)–(79), AJTF (80)–(83), ANN (84)–(88): short closed-loop runs on the rig
//! with the paper's gains, fault latches, and the Lyapunov solve of the ANN.

use fjr_controller::{
    lyapunov_companion, paper_rig, Ajtf, AjtfGains, Ann, AnnGains, Controller, DerivativeSource,
    Dcbd, DcbdGains, FlexibleParameters, Setup,
};
use fjr_robots::generated::Quanser2dof;
use fjr_robots::RigidDynamics;
use nalgebra::{SMatrix, SVector};

use crate::sim::{run, Plant, State};

fn setup(source: DerivativeSource) -> Setup<2, 5> {
    Setup::nominal::<Quanser2dof>(FlexibleParameters::described::<Quanser2dof, 5>().unwrap()).with_derivatives(source)
}

fn plant() -> Plant<Quanser2dof, 2, 5> {
    Plant::new(Quanser2dof::nominal_base_parameters(), FlexibleParameters::described::<Quanser2dof, 5>().unwrap(), State::at_rest(SVector::zeros()))
}

/// Runs 10 s; `Some(bound)`: must stay bounded with RMS q̃l (5–10 s) below `bound`;
/// `None`: the finding is that it diverges, and the harness must detect it (a time,
/// not a NaN).
fn report<C: Controller<2>>(mut c: C, label: &str, bound: Option<f64>) {
    let res = run(&mut c, &mut plant(), &paper_rig(), 10.0, 1e-3, 1, 5.0, |_, _, _, _, _| {});
    println!("{} {label}: RMS q̃l (5–10 s) = {:?}, max {:.4}, diverged {:?}", c.name(), res.rms.as_slice(), res.max_err, res.diverged_at);
    match bound {
        Some(b) => assert!(res.diverged_at.is_none() && res.rms.amax() < b, "{} {label}: {res:?}", c.name()),
        None => assert!(res.diverged_at.is_some(), "{} {label} no longer diverges: {res:?}", c.name()),
    }
}

/// Finding: with Sec. 5.1's gains the simulated DC-BD diverges (≈ 7.9 s).
#[test]
fn dcbd_paper_gains_diverge_and_are_detected() {
    report(Dcbd::<Quanser2dof, 2, 5>::new(DcbdGains::paper_rig(), setup(DerivativeSource::Analytic)).unwrap(), "", None);
}

/// AJTF converges with analytic τ̇sd, v̇τ, q̈l; with the filtered ones (74)–(75)
/// the paper's gains diverge in simulation (≈ 1.6 s).
#[test]
fn ajtf_paper_gains() {
    let beta = Quanser2dof::nominal_base_parameters();
    let new = |s| Ajtf::<Quanser2dof, 2, 5>::new(AjtfGains::paper_rig(&beta), setup(s)).unwrap();
    report(new(DerivativeSource::Analytic), "Analytic", Some(1e-4));
    report(new(DerivativeSource::Filtered), "Filtered", None);
}

/// ANN converges with the model's q̈l, q⃛l (exact linearization, A_T's poles near
/// 10–30 rad/s); with q̈l, q⃛l filtered at λ = 10 rad/s the high gains (K1 ≈ 2e5)
/// meet the filter lag and diverge (≈ 0.5 s).
#[test]
fn ann_paper_gains() {
    let new = |s| Ann::<Quanser2dof, 2, 5, 10>::new(AnnGains::paper_rig(), setup(s)).unwrap();
    report(new(DerivativeSource::Analytic), "Analytic", Some(1e-4));
    report(new(DerivativeSource::Filtered), "Filtered", None);
}

/// P of A_Tᵀ P + P A_T = −Q, assembled to 8 × 8 for the rig's K1..K4, Q: residual
/// below 1e-9 relative, P symmetric positive definite.
#[test]
fn ann_lyapunov_solution_is_exact() {
    let g = AnnGains::paper_rig();
    let c = Ann::<Quanser2dof, 2, 5, 10>::new(g, setup(DerivativeSource::Analytic)).unwrap();
    let blocks = c.lyapunov_blocks();
    let (mut a, mut p, mut q) = (SMatrix::<f64, 8, 8>::zeros(), SMatrix::<f64, 8, 8>::zeros(), SMatrix::<f64, 8, 8>::zeros());
    for o in 0..3 {
        for i in 0..2 {
            a[(2 * o + i, 2 * (o + 1) + i)] = 1.0;
        }
    }
    for o in 0..4 {
        for i in 0..2 {
            a[(6 + i, 2 * o + i)] = -g.k[o][(i, i)];
            q[(2 * o + i, 2 * o + i)] = g.q[o][i];
            for o2 in 0..4 {
                p[(2 * o + i, 2 * o2 + i)] = blocks[i][(o, o2)];
            }
        }
    }
    let res = a.transpose() * p + p * a + q;
    let rel = res.amax() / q.amax();
    println!("ANN Lyapunov residual {rel:.2e}");
    assert!(rel < 1e-9, "{rel}");
    assert!((p - p.transpose()).amax() == 0.0);
    assert!(p.symmetric_eigenvalues().min() > 0.0);
    assert!(lyapunov_companion([-1.0, 0.0, 0.0, 0.0], [1.0; 4]).is_none_or(|p| p.symmetric_eigenvalues().min() <= 0.0));
}

#[test]
fn fault_latches() {
    let beta = Quanser2dof::nominal_base_parameters();
    let s = setup(DerivativeSource::Analytic);
    crate::faults::check_latch(&mut Dcbd::<Quanser2dof, 2, 5>::new(DcbdGains::paper_rig(), s).unwrap());
    crate::faults::check_latch(&mut Ajtf::<Quanser2dof, 2, 5>::new(AjtfGains::paper_rig(&beta), s).unwrap());
    crate::faults::check_latch(&mut Ann::<Quanser2dof, 2, 5, 10>::new(AnnGains::paper_rig(), s).unwrap());
}
