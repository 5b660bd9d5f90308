//! Tests of the reduced model (1)–(2): parameters, perturbation, accelerations, energy.

use fjr_plant::{
    CoulombFriction, FlexibleJointModel, Integrator, Perturbation, PlantError, RobotParameters, JointState,
    SimulatorConfig,
};
use fjr_controller::FlexibleParameters;
use fjr_robots::generated::{Quanser2dof, ScaraRrpr};
use fjr_robots::RigidDynamics;
use nalgebra::{SVector, Vector2};

use crate::support::{deflected, frictionless_rig, rig, rig_parameters, simulator};

#[test]
fn rig_parameters_are_table_1() {
    let p = rig_parameters();
    let beta = [0.207184, 0.017580, 0.013163, 0.006842, 0.037675]; // θ1, θ2, θ3, θ6, θ7
    assert_eq!(p.beta.as_slice(), &beta);
    assert_eq!(p.flexible.k, Vector2::new(9.358730, 4.212811)); // θ10, θ11
    assert_eq!(p.flexible.j, Vector2::new(0.216776, 0.216776)); // θ4, θ5
    assert_eq!(p.flexible.fvm, Vector2::new(0.002959, 0.135564)); // θ8, θ9
}

#[test]
fn a_description_without_flexible_data_is_a_clear_error() {
    assert_eq!(RobotParameters::described::<ScaraRrpr>(), Err("shoulder"));
    let err = PlantError::NotFlexible { robot: "scara_rrpr", joint: "shoulder" };
    assert!(err.to_string().contains("scara_rrpr") && err.to_string().contains("\"shoulder\""), "{err}");
}

#[test]
fn invalid_parameters_are_rejected() {
    let p = rig_parameters();
    let with = |edit: fn(&mut FlexibleParameters<2>)| {
        let mut f = p.flexible;
        edit(&mut f);
        PlantError::from(RobotParameters::new(p.beta, f).unwrap_err())
    };
    assert!(matches!(with(|f| f.k[0] = 0.0), PlantError::Invalid { what: "K", reason: "must be positive" }));
    assert!(matches!(with(|f| f.j[1] = f64::NAN), PlantError::Invalid { what: "J", reason: "must be finite" }));
    assert!(matches!(with(|f| f.fvm[0] = -1.0), PlantError::Invalid { what: "Fvm", reason: "must be non-negative" }));
    println!("{}", with(|f| f.k[0] = -2.0));
    let mut beta = p.beta;
    beta[0] = f64::INFINITY;
    assert!(matches!(RobotParameters::new(beta, p.flexible).map_err(PlantError::from), Err(PlantError::Invalid { what: "beta", .. })));
}

#[test]
fn parameter_error_scales_every_true_parameter() {
    let p = rig_parameters();
    let all = |q: &RobotParameters<2, 5>| -> Vec<f64> {
        let f = &q.flexible;
        q.beta.iter().chain(f.k.iter()).chain(f.j.iter()).chain(f.fvm.iter()).copied().collect()
    };
    // Exactly +10 %.
    let high = Perturbation::Scale { fraction: 0.10 }.apply(&p).unwrap();
    for (a, b) in all(&p).iter().zip(all(&high)) {
        assert!((b / a - 1.10).abs() < 1e-15);
    }
    // Seeded ±10 %: within the band, reproducible, seed-dependent, not all equal.
    let a = Perturbation::Uniform { fraction: 0.10, seed: 1 }.apply(&p).unwrap();
    assert_eq!(a, Perturbation::Uniform { fraction: 0.10, seed: 1 }.apply(&p).unwrap());
    assert_ne!(a, Perturbation::Uniform { fraction: 0.10, seed: 2 }.apply(&p).unwrap());
    let ratios: Vec<f64> = all(&p).iter().zip(all(&a)).map(|(x, y)| y / x - 1.0).collect();
    println!("seed 1, ±10 %: relative errors {ratios:.4?}");
    assert!(ratios.iter().all(|r| r.abs() <= 0.10 + 1e-15));
    assert!(ratios.iter().any(|r| (r - ratios[0]).abs() > 1e-3));
    assert_eq!(Perturbation::Uniform { fraction: 0.0, seed: 9 }.apply(&p).unwrap(), p);
    for bad in [Perturbation::Uniform { fraction: 1.0, seed: 0 }, Perturbation::Uniform { fraction: -0.1, seed: 0 }] {
        assert!(matches!(bad.apply(&p), Err(PlantError::Invalid { .. })));
    }
    assert!(Perturbation::Scale { fraction: -1.0 }.apply(&p).is_err());
    assert!(Perturbation::Scale { fraction: f64::NAN }.apply(&p).is_err());
}

#[test]
fn accelerations_satisfy_eqs_1_and_2() {
    let model = rig().with_coulomb(CoulombFriction::new(Vector2::new(0.02, 0.01), Vector2::new(0.03, 0.04), 1e-2).unwrap());
    let p = *model.parameters();
    let x = JointState {
        ql: Vector2::new(0.3, -0.7),
        qld: Vector2::new(0.5, -1.2),
        qm: Vector2::new(0.35, -0.6),
        qmd: Vector2::new(0.4, 0.9),
    };
    let (tau, ext) = (Vector2::new(0.8, -0.3), Vector2::new(0.1, 0.2));
    let a = model.accelerations(&x, &tau, &ext).unwrap();
    let sgn = |f: Vector2<f64>, v: Vector2<f64>| f.zip_map(&v, |f, v| f * (v / 1e-2).tanh());
    let (k, j, fvm) = (p.flexible.k, p.flexible.j, p.flexible.fvm);
    let spring = k.component_mul(&(x.ql - x.qm));
    let r1 = Quanser2dof::mass_matrix(&p.beta, &x.ql) * a.qldd
        + Quanser2dof::coriolis_matrix(&p.beta, &x.ql, &x.qld) * x.qld
        + Quanser2dof::gravity(&p.beta, &x.ql)
        + Quanser2dof::friction(&p.beta, &x.qld)
        + sgn(Vector2::new(0.02, 0.01), x.qld)
        + spring
        - ext;
    let r2 = j.component_mul(&a.qmdd) + fvm.component_mul(&x.qmd) + sgn(Vector2::new(0.03, 0.04), x.qmd) - spring - tau;
    println!("residuals of (1): {:.2e}, (2): {:.2e}", r1.amax(), r2.amax());
    assert!(r1.amax() < 1e-14 && r2.amax() < 1e-15);
}

#[test]
fn coulomb_friction_opposes_motion() {
    let coulomb = CoulombFriction::new(Vector2::new(0.05, 0.05), Vector2::new(0.05, 0.05), 1e-3).unwrap();
    let (plain, rough) = (rig(), rig().with_coulomb(coulomb));
    let z = SVector::zeros();
    for v in [Vector2::new(0.3, -0.2), Vector2::new(-1.0, 2.0)] {
        let x = JointState { ql: Vector2::new(0.1, 0.4), qld: v, qm: Vector2::new(0.1, 0.4), qmd: v };
        let (a0, a1) = (plain.accelerations(&x, &z, &z).unwrap(), rough.accelerations(&x, &z, &z).unwrap());
        // Rotor: J diagonal, so the extra deceleration is −Fcm sgn(q̇m)/J componentwise.
        let d_rotor = a1.qmdd - a0.qmdd;
        assert!((0..2).all(|i| d_rotor[i] * v[i] < 0.0), "{d_rotor:?}");
        // Link: the extra torque −Fcl sgn(q̇l) does negative power through M⁻¹: q̇lᵀ M Δq̈l < 0.
        let m = Quanser2dof::mass_matrix(&plain.parameters().beta, &x.ql);
        assert!(v.dot(&(m * (a1.qldd - a0.qldd))) < 0.0);
    }
    assert!(CoulombFriction::new(Vector2::new(-1.0, 0.0), z, 1e-3).is_err());
    assert!(CoulombFriction::new(z, z, 0.0).is_err());
}

#[test]
fn indefinite_inertia_is_reported() {
    let mut p = rig_parameters();
    p.beta[2] = -0.01; // θ3 = M22 < 0
    let model = FlexibleJointModel::<Quanser2dof, 2, 5>::new(p);
    let x = JointState::at_rest(Vector2::new(0.2, 0.1));
    let err = model.accelerations(&x, &SVector::zeros(), &SVector::zeros()).unwrap_err();
    assert_eq!(err.ql, x.ql);
}

/// Energy over `seconds` of a free (τm = 0) run from a deflected rest state, RK4 × 10.
fn energies(model: crate::support::Rig, seconds: f64) -> Vec<f64> {
    let config = SimulatorConfig { integrator: Integrator::Rk4 { substeps: 10 }, ..Default::default() };
    let mut sim = simulator(model, deflected([0.4, -0.5]), &config);
    let mut e = vec![sim.model().energy(sim.state())];
    for _ in 0..(seconds / sim.period()).round() as usize {
        sim.step(&SVector::zeros()).unwrap();
        e.push(sim.model().energy(sim.state()));
    }
    e
}

#[test]
fn energy_is_conserved_without_friction_and_torque() {
    let e = energies(frictionless_rig(), 10.0);
    let e0 = e[0];
    let drift = e.iter().map(|x| (x - e0).abs()).fold(0.0, f64::max) / e0;
    println!("frictionless rig, τm = 0, 10 s, RK4 × 10: E0 = {e0:.6} J, max |E − E0|/E0 = {drift:.3e}");
    // RK4's energy error on an oscillator is ≈ (ωh)⁶/72 relative per step (|R(iz)|² =
    // 1 − z⁶/72 + …); the rig's fastest mode is ω ≲ 30 rad/s, so 1e5 steps of
    // h = 0.1 ms drift ≲ 1e5 · (3e-3)⁶/72 ≈ 1e-12; allow round-off of 1e5 steps.
    assert!(drift < 1e-9);
}

#[test]
fn energy_decreases_monotonically_with_friction() {
    let coulomb = CoulombFriction::new(Vector2::new(0.01, 0.01), Vector2::new(0.01, 0.01), 1e-3).unwrap();
    for (name, model) in [("viscous (Table 1)", rig()), ("viscous + Coulomb", rig().with_coulomb(coulomb))] {
        let e = energies(model, 5.0);
        let worst_rise = e.windows(2).map(|w| w[1] - w[0]).fold(f64::NEG_INFINITY, f64::max);
        println!("{name}: E {:.5} → {:.5} J over 5 s, largest one-period change {worst_rise:.3e} J", e[0], e[e.len() - 1]);
        // Monotone up to round-off (≈ 1e-16 E per period).
        assert!(worst_rise <= 1e-14 * e[0], "{name}: energy rose by {worst_rise}");
        assert!(e[e.len() - 1] < 0.5 * e[0]);
    }
}
