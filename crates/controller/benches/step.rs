//! `step` latency of each controller on the rig, with analytic and filtered
//! derivatives (paper gains; NAC with V ~ U[−0.1, 0.1]).

use fjr_controller::JointState;
use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use fjr_controller::{
    paper_rig, Ajtf, AjtfGains, Ann, AnnGains, Controller, Dcbd, DcbdGains, DerivativeSource, FlexibleParameters,
    Measurement, Mb, MbGains, Nac, NacGains, ReferenceTrajectory, Setup,
};
use fjr_robots::generated::Quanser2dof;
use fjr_robots::RigidDynamics;
use nalgebra::SVector;

/// A measurement near the reference at time t (the controller sees a small error).
fn measurement(t: f64) -> Measurement<2> {
    let jet = paper_rig().jet(t);
    let offset = SVector::<f64, 2>::new(0.01, -0.02);
    Measurement { t, state: JointState { ql: jet[0] + offset, qld: jet[1], qm: jet[0] + offset * 0.5, qmd: jet[1] } }
}

fn bench_step(c: &mut Criterion, name: &str, controller: &mut impl Controller<2>) {
    let reference = paper_rig().jet(5.0);
    let m = measurement(5.0);
    c.bench_function(name, |b| b.iter(|| controller.step(black_box(&m), black_box(&reference))));
}

fn controllers(c: &mut Criterion) {
    let beta = Quanser2dof::nominal_base_parameters();
    for (label, source) in [("analytic", DerivativeSource::Analytic), ("filtered", DerivativeSource::Filtered)] {
        let setup = Setup::nominal::<Quanser2dof>(FlexibleParameters::described::<Quanser2dof, 5>().unwrap()).with_derivatives(source);
        let mut mb = Mb::<Quanser2dof, 2, 5>::new(MbGains::paper_rig(), setup).expect("paper gains");
        bench_step(c, &format!("MB step ({label})"), &mut mb);
        let mut nac = Nac::<Quanser2dof, 2, 5, 7, 10, 13>::new(NacGains::paper_rig(), setup).expect("paper gains");
        bench_step(c, &format!("NAC step ({label})"), &mut nac);
        let mut ajtf = Ajtf::<Quanser2dof, 2, 5>::new(AjtfGains::paper_rig(&beta), setup).expect("paper gains");
        bench_step(c, &format!("AJTF step ({label})"), &mut ajtf);
        let mut ann = Ann::<Quanser2dof, 2, 5, 10>::new(AnnGains::paper_rig(), setup).expect("paper gains");
        bench_step(c, &format!("ANN step ({label})"), &mut ann);
    }
    let setup = Setup::nominal::<Quanser2dof>(FlexibleParameters::described::<Quanser2dof, 5>().unwrap());
    let mut dcbd = Dcbd::<Quanser2dof, 2, 5>::new(DcbdGains::paper_rig(), setup).expect("paper gains");
    bench_step(c, "DC-BD step (backward difference)", &mut dcbd);
}

criterion_group!(benches, controllers);
criterion_main!(benches);
