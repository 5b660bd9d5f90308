//! Tests of the optional effects: each is off by default and, when on, changes the
//! output as it should.

use fjr_controller::filters::RigVelocityFilter;
use fjr_plant::{
    CoulombConfig, Encoder, EncoderConfig, JointLimitsConfig, NoiseConfig, PerJoint, PlantEffects, PlantError,
    JointState, Sensing, Simulator, SimulatorConfig,
};
use nalgebra::{SVector, Vector2};

use crate::support::{rig, scara, simulator, Rig};

fn with(effects: PlantEffects) -> SimulatorConfig {
    SimulatorConfig { effects, ..Default::default() }
}

/// A moving start: links and rotors at `q`, all velocities `v`.
fn moving(q: [f64; 2], v: [f64; 2]) -> JointState<2> {
    let (q, v) = (Vector2::from(q), Vector2::from(v));
    JointState { ql: q, qld: v, qm: q, qmd: v }
}

/// The readings and states of `seconds` under the torque `tau(t)`.
fn run(
    config: &SimulatorConfig,
    x0: JointState<2>,
    seconds: f64,
    tau: impl Fn(f64) -> Vector2<f64>,
) -> (Vec<fjr_plant::SensorReading<2>>, Vec<JointState<2>>) {
    let mut sim: Simulator<_, 2, 5> = simulator(rig(), x0, config);
    let (mut readings, mut states) = (vec![*sim.reading()], vec![*sim.state()]);
    for _ in 0..(seconds / sim.period()).round() as usize {
        sim.step(&tau(sim.time())).unwrap();
        readings.push(*sim.reading());
        states.push(*sim.state());
    }
    (readings, states)
}

fn wave(t: f64) -> Vector2<f64> {
    Vector2::new(0.5 * (3.0 * t).sin(), 0.2 * (5.0 * t).cos())
}

#[test]
fn effects_are_off_by_default() {
    let config = SimulatorConfig::default();
    assert_eq!(config.effects, PlantEffects::default());
    assert_eq!(config.effects.sensing, Sensing::Ideal);
    let (readings, states) = run(&config, moving([0.1, 0.2], [0.3, -0.4]), 0.5, wave);
    for (r, x) in readings.iter().zip(&states) {
        let m = r.measurement;
        assert_eq!((m.state.ql, m.state.qld, m.state.qm, m.state.qmd), (x.ql, x.qld, x.qm, x.qmd));
        assert_eq!(r.limit_switches, [false; 2]);
    }
}

#[test]
fn effects_deserialize_from_toml() {
    let text = r#"
        period = 0.001
        integrator = { rk4 = { substeps = 20 } }
        [effects]
        sensing = "rig"
        saturation = [5.0, 3.0]
        [effects.coulomb]
        link = 0.01
        rotor = [0.02, 0.03]
        [effects.quantization]
        [effects.noise]
        seed = 7
        position = 1e-5
        [effects.joint_limits]
        stiffness = 2e4
    "#;
    let config: SimulatorConfig = toml::from_str(text).unwrap();
    let fx = &config.effects;
    assert_eq!(config.integrator, fjr_plant::Integrator::Rk4 { substeps: 20 });
    assert_eq!(fx.sensing, Sensing::Rig);
    assert_eq!(fx.saturation, Some(PerJoint::Each(vec![5.0, 3.0])));
    assert_eq!(fx.coulomb.as_ref().unwrap().rotor, PerJoint::Each(vec![0.02, 0.03]));
    assert_eq!(fx.coulomb.as_ref().unwrap().velocity_scale, 1e-3);
    assert_eq!(fx.quantization, Some(EncoderConfig::default()));
    assert_eq!(fx.noise, Some(NoiseConfig { seed: 7, position: 1e-5, velocity: 0.0 }));
    let limits = fx.joint_limits.as_ref().unwrap();
    assert_eq!((limits.stiffness, &limits.upper), (2e4, &PerJoint::All(std::f64::consts::FRAC_PI_2)));
    Simulator::new(rig(), JointState::at_rest(SVector::zeros()), &config).unwrap();
    let dp: SimulatorConfig = toml::from_str("integrator = { dopri5 = { rtol = 1e-9, atol = 1e-12 } }").unwrap();
    assert_eq!(dp.integrator, fjr_plant::Integrator::Dopri5 { rtol: 1e-9, atol: 1e-12 });

    assert!(toml::from_str::<SimulatorConfig>("[effects]\nfriction = 1.0").is_err(), "unknown keys are errors");
    assert!(toml::from_str::<SimulatorConfig>("[effects]\nsensing = \"magic\"").is_err());
}

#[test]
fn bad_effects_are_clear_errors() {
    let x0 = JointState::at_rest(SVector::zeros());
    let err = |effects: PlantEffects| Simulator::new(rig(), x0, &with(effects)).unwrap_err();
    let e = err(PlantEffects { saturation: Some(PerJoint::Each(vec![1.0, 2.0, 3.0])), ..Default::default() });
    assert_eq!(e, PlantError::WrongLength { what: "saturation", got: 3, expected: 2 });
    println!("{e}");
    let e = err(PlantEffects { saturation: Some(PerJoint::All(0.0)), ..Default::default() });
    assert!(matches!(e, PlantError::Invalid { what: "saturation", .. }));
    let motor3 = EncoderConfig { motor_ratio: Some(PerJoint::Each(vec![1.0; 3])), ..Default::default() };
    let e = err(PlantEffects { quantization: Some(motor3), ..Default::default() });
    assert!(matches!(e, PlantError::WrongLength { what: "quantization.motor_ratio", .. }));
    let zero = EncoderConfig { counts_per_rev: Some(0), ..Default::default() };
    assert!(matches!(err(PlantEffects { quantization: Some(zero), ..Default::default() }), PlantError::Sensor(_)));
    let noisy = NoiseConfig { velocity: -1.0, ..Default::default() };
    assert!(matches!(err(PlantEffects { noise: Some(noisy), ..Default::default() }), PlantError::Invalid { .. }));
    let inverted = JointLimitsConfig { lower: PerJoint::All(1.0), upper: PerJoint::All(-1.0), ..Default::default() };
    assert!(matches!(err(PlantEffects { joint_limits: Some(inverted), ..Default::default() }), PlantError::Invalid { .. }));
    let coulomb = CoulombConfig { link: PerJoint::All(-0.1), ..Default::default() };
    assert!(matches!(err(PlantEffects { coulomb: Some(coulomb), ..Default::default() }), PlantError::Invalid { .. }));
}

#[test]
fn saturation_clips_the_applied_torque() {
    let limits = Vector2::new(0.4, 0.1);
    let config = with(PlantEffects { saturation: Some(PerJoint::Each(vec![0.4, 0.1])), ..Default::default() });
    let x0 = JointState::at_rest(SVector::zeros());
    let mut sim = simulator(rig(), x0, &config);
    assert_eq!(sim.step(&Vector2::new(5.0, -5.0)).unwrap(), Vector2::new(0.4, -0.1));
    assert_eq!(sim.step(&Vector2::new(0.2, 0.05)).unwrap(), Vector2::new(0.2, 0.05));
    // The saturated plant moves exactly like the free plant given the clipped torque.
    let big = |t: f64| 10.0 * wave(t);
    let (_, clipped) = run(&config, x0, 1.0, big);
    let (_, free) = run(&SimulatorConfig::default(), x0, 1.0, |t| big(t).zip_map(&limits, |u, l| u.clamp(-l, l)));
    assert_eq!(clipped, free);
}

#[test]
fn quantization_gives_the_encoder_resolution() {
    let config = with(PlantEffects { quantization: Some(EncoderConfig::default()), ..Default::default() });
    let (readings, states) = run(&config, moving([0.1, -0.3], [0.7, 0.9]), 0.5, wave);
    // The rig's encoders as its description gives them: 4096 lines ×4, links 6.4:1,
    // motors 100:1 and 50:1.
    let link = Encoder::new(4096, 4, 6.4).unwrap().resolution();
    let motor = [100.0, 50.0].map(|ratio| Encoder::new(4096, 4, ratio).unwrap().resolution());
    let mut worst = [0.0f64; 2];
    for (r, x) in readings.iter().zip(&states) {
        let m = r.measurement;
        for i in 0..2 {
            for (meas, truth, res) in [(m.state.ql[i], x.ql[i], link), (m.state.qm[i], x.qm[i], motor[i])] {
                let counts = meas / res;
                assert!((counts - counts.round()).abs() < 1e-6, "not on the count grid");
                assert!((meas - truth).abs() <= 0.5 * res * (1.0 + 1e-9));
                worst[i] = worst[i].max((meas - truth).abs() / res);
            }
        }
        assert_eq!((m.state.qld, m.state.qmd), (x.qld, x.qmd), "ideal velocities stay exact");
    }
    println!("quantization: resolution link {link:.3e}, motors {:.3e} {:.3e} rad; worst error/resolution {worst:.3?}", motor[0], motor[1]);
    assert!(worst.iter().all(|w| *w > 0.4), "errors should span the half count");
}

#[test]
fn encoders_default_to_the_description_and_the_configuration_overrides_them() {
    // The SCARA's description has no encoder data: each missing quantity is named.
    let x0 = JointState::at_rest(SVector::zeros());
    let scara_with = |q: EncoderConfig| {
        let config = with(PlantEffects { quantization: Some(q), ..Default::default() });
        Simulator::new(scara(), x0, &config).err()
    };
    let missing = |what| Some(PlantError::NoEncoderData { robot: "scara_rrpr", joint: "shoulder", what });
    assert_eq!(scara_with(EncoderConfig::default()), missing("counts_per_rev"));
    let counts = EncoderConfig { counts_per_rev: Some(1000), ..Default::default() };
    assert_eq!(scara_with(counts.clone()), missing("link_ratio"));
    let linked = EncoderConfig { link_ratio: Some(PerJoint::All(1.0)), ..counts };
    assert_eq!(scara_with(linked.clone()), missing("motor_ratio"));
    let message = missing("motor_ratio").unwrap().to_string();
    assert!(message.contains("[effects.quantization] motor_ratio"), "{message}");
    assert_eq!(scara_with(EncoderConfig { motor_ratio: Some(PerJoint::All(20.0)), ..linked }), None);
    // On the rig a configured value replaces the description's: 1000 lines ×2 on the link.
    let config = with(PlantEffects {
        quantization: Some(EncoderConfig { counts_per_rev: Some(1000), quadrature: Some(2), ..Default::default() }),
        ..Default::default()
    });
    let (readings, _) = run(&config, moving([0.1, -0.3], [0.7, 0.9]), 0.05, wave);
    let coarse = Encoder::new(1000, 2, 6.4).unwrap().resolution();
    for r in &readings {
        for q in r.measurement.state.ql.iter() {
            assert!((q / coarse - (q / coarse).round()).abs() < 1e-6, "{q} is not on the 1000×2 grid");
        }
    }
}

#[test]
fn rig_sensing_uses_the_average_velocity_filter() {
    let fx = PlantEffects { sensing: Sensing::Rig, quantization: Some(EncoderConfig::default()), ..Default::default() };
    let (readings, states) = run(&with(fx), moving([0.0, 0.0], [0.5, -0.5]), 1.0, wave);
    assert!(readings.len() > 20);
    let mut fl = RigVelocityFilter::<2>::new(4, 1e-3).unwrap();
    let mut fm = RigVelocityFilter::<2>::new(4, 1e-3).unwrap();
    let mut worst = 0.0f64;
    for (k, r) in readings.iter().enumerate() {
        let m = r.measurement;
        assert_eq!(m.state.qld, fl.update(m.state.ql));
        assert_eq!(m.state.qmd, fm.update(m.state.qm));
        if k > 20 {
            // The filter delays by (p + ½)T = 4.5 ms: compare with the true velocity then.
            let delayed = states[k.saturating_sub(4)].qld.lerp(&states[k - 5].qld, 0.5);
            worst = worst.max((m.state.qld - delayed).amax());
        }
    }
    println!("rig sensing: |q̇l,measured − q̇l(t − 4.5 ms)|∞ ≤ {worst:.3e} rad/s");
    assert!(worst < 0.02);
    assert_eq!(readings[0].measurement.state.qld, Vector2::zeros(), "primed at rest: no startup spike");
}

#[test]
fn noise_is_deterministic_per_seed() {
    let fx = |seed| PlantEffects { noise: Some(NoiseConfig { seed, position: 1e-4, velocity: 1e-3 }), ..Default::default() };
    let x0 = moving([0.2, 0.1], [0.0, 0.0]);
    let (a, states) = run(&with(fx(5)), x0, 0.5, wave);
    let (b, _) = run(&with(fx(5)), x0, 0.5, wave);
    let (c, _) = run(&with(fx(6)), x0, 0.5, wave);
    assert_eq!(a, b);
    assert_ne!(a, c);
    let errs: Vec<f64> = a.iter().zip(&states).map(|(r, x)| r.measurement.state.ql[0] - x.ql[0]).collect();
    let sd = (errs.iter().map(|e| e * e).sum::<f64>() / errs.len() as f64).sqrt();
    println!("noise σ = 1e-4 rad: sample σ of q_l1 error {sd:.3e} over {} samples", errs.len());
    assert!((sd / 1e-4 - 1.0).abs() < 0.15);
    // The plant itself is not affected by measurement noise.
    let (_, clean) = run(&SimulatorConfig::default(), x0, 0.5, wave);
    assert_eq!(states, clean);
}

#[test]
fn coulomb_effect_slows_a_coasting_rig() {
    let coulomb = CoulombConfig { link: PerJoint::All(0.01), rotor: PerJoint::Each(vec![0.05, 0.05]), ..Default::default() };
    let config = with(PlantEffects { coulomb: Some(coulomb), ..Default::default() });
    let x0 = moving([0.0, 0.0], [1.0, -1.0]);
    let (_, rough) = run(&config, x0, 1.0, |_| SVector::zeros());
    let (_, smooth) = run(&SimulatorConfig::default(), x0, 1.0, |_| SVector::zeros());
    let model: Rig = rig();
    let (er, es) = (model.energy(rough.last().unwrap()), model.energy(smooth.last().unwrap()));
    println!("coasting 1 s from q̇ = (1, −1): energy left {es:.4} J viscous only, {er:.4} J with Coulomb");
    assert!(er < 0.8 * es);
    // Rotor 1 (Fvm1 = 0.003, nearly undamped) coasts much less far with Coulomb friction.
    let travel = |xs: &[JointState<2>]| xs.last().unwrap().qm[0] - xs[0].qm[0];
    assert!(travel(&rough) < travel(&smooth) && travel(&rough) > 0.0);
}

#[test]
fn hard_stops_hold_the_links_and_trip_the_switches() {
    let config = with(PlantEffects { joint_limits: Some(JointLimitsConfig::default()), ..Default::default() });
    let limit = std::f64::consts::FRAC_PI_2;
    // Push both links hard towards +90° and −90°.
    let push = |_t: f64| Vector2::new(1.5, -0.8);
    let (readings, states) = run(&config, JointState::at_rest(SVector::zeros()), 3.0, push);
    let peak = states.iter().map(|x| x.ql.abs().max()).fold(0.0, f64::max);
    let first = readings.iter().position(|r| r.limit_switches.iter().any(|s| *s));
    println!(
        "hard stops: peak |q_l| = {:.3}° (limit 90°), first switch at t = {:?} s, switches at the end {:?}",
        peak.to_degrees(),
        first.map(|k| k as f64 * 1e-3),
        readings.last().unwrap().limit_switches
    );
    assert!(peak < limit + 1f64.to_radians(), "peak {peak}");
    assert!(!readings[0].limit_switches[0]);
    assert_eq!(readings.last().unwrap().limit_switches, [true, true]);
    let last = states.last().unwrap();
    assert!(last.ql[0] > limit && last.ql[1] < -limit, "resting on the stops");
    // Static balance at rest on the stop: penetration = spring torque / k_s.
    let p = *rig().parameters();
    let spring = p.flexible.k.component_mul(&(last.qm - last.ql)).abs();
    let pen = (last.ql.abs() - SVector::repeat(limit)).abs();
    assert!((pen - spring / 1e4).amax() < 1e-5, "{pen:?} vs {:?}", spring / 1e4);
    // Without the effect the links sail past 90°.
    let (_, free) = run(&SimulatorConfig::default(), JointState::at_rest(SVector::zeros()), 3.0, push);
    assert!(free.iter().any(|x| x.ql.abs().max() > limit + 0.5));
}
