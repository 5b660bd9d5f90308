//! Simulation speed: one 50 s closed-loop run of the rig at 1 kHz (the paper's
//! experiment length), PD on the motors along the trajectory (76)–(77): the default
//! integrator (RK4 with the steps the plant's fastest rate needs), RK4 × 10, DP45.
//!
//! Throughput is declared as 50 "elements" per run, one per simulated second, so
//! criterion's `elem/s` reads as **simulated seconds per wall-clock second**.
//!
//! Run with `cargo bench -p fjr-plant --bench simulate`.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use fjr_controller::paper_rig;
use fjr_plant::{
    run_closed_loop, EncoderConfig, FlexibleJointModel, Integrator, JointLimitsConfig, PlantEffects,
    RobotParameters, JointState, RunConfig, Sensing, Simulator, SimulatorConfig,
};
use fjr_robots::generated::Quanser2dof;
use nalgebra::SVector;

#[path = "../tests/runner/pd.rs"]
mod pd;

const SECONDS: f64 = 50.0;

fn rig() -> FlexibleJointModel<Quanser2dof, 2, 5> {
    FlexibleJointModel::new(RobotParameters::described::<Quanser2dof>().expect("flexible rig"))
}

fn bench_config(c: &mut Criterion, name: &str, config: SimulatorConfig, samples: usize) {
    let mut group = c.benchmark_group("rig_50s");
    group.throughput(Throughput::Elements(SECONDS as u64));
    group.sample_size(samples);
    let model = rig();
    let trajectory = paper_rig();
    group.bench_function(name, |b| {
        b.iter(|| {
            let mut sim = Simulator::new(model, JointState::at_rest(SVector::zeros()), &config).expect("simulator");
            let mut pd = pd::PdMotor::<2>::new(30.0, 3.0);
            run_closed_loop(&mut sim, &mut pd, &trajectory, SECONDS, &RunConfig::default()).expect("run")
        })
    });
    group.finish();
}

fn simulate(c: &mut Criterion) {
    bench_config(c, "rk4_auto_ideal (default)", SimulatorConfig::default(), 20);
    let rk4x10 = SimulatorConfig { integrator: Integrator::Rk4 { substeps: 10 }, ..Default::default() };
    bench_config(c, "rk4x10_ideal", rk4x10, 20);
    let rig_effects = PlantEffects {
        sensing: Sensing::Rig,
        quantization: Some(EncoderConfig::default()),
        joint_limits: Some(JointLimitsConfig::default()),
        ..Default::default()
    };
    bench_config(c, "rk4_auto_rig_sensing", SimulatorConfig { effects: rig_effects, ..Default::default() }, 20);
    let dp = SimulatorConfig { integrator: Integrator::Dopri5 { rtol: 1e-8, atol: 1e-10 }, ..Default::default() };
    bench_config(c, "dopri5_1e-8", dp, 10);
}

criterion_group!(benches, simulate);
criterion_main!(benches);
