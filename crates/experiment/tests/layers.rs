//! A run's configuration is layered over its robot's default configuration: on the
//! rig the paper's experiment (`configs/paper_rig.toml`, which its description names).

use fjr_controller::{paper_rig, AjtfGains, AnnGains, DcbdGains, MbGains, NacGains};
use fjr_experiment::controllers::{AjtfKind, AnnKind, DcbdKind, Kind, MbKind, NacKind};
use fjr_experiment::{robot, settings};
use fjr_robots::generated::{Quanser2dof, ScaraRrpr};
use fjr_robots::RigidDynamics;
use nalgebra::SMatrix;
use toml::Table;

type Rig = Quanser2dof;

fn rig_gains<K: Kind<Rig, 2, 5, 7>>(own: &str) -> K::Gains {
    let config = settings::for_robot::<Rig, 2, 5>(&own.parse().unwrap()).unwrap();
    let context = robot::context::<Rig, 2, 5, 7>(&config).unwrap();
    K::gains(&config, &context).unwrap()
}

#[test]
fn the_rigs_defaults_are_the_papers_gains_and_reference() {
    assert_eq!(rig_gains::<MbKind>(""), MbGains::paper_rig());
    assert_eq!(rig_gains::<NacKind<13>>(""), NacGains::paper_rig());
    assert_eq!(rig_gains::<DcbdKind>(""), DcbdGains::paper_rig());
    assert_eq!(rig_gains::<AjtfKind>(""), AjtfGains::paper_rig(&Rig::nominal_base_parameters()));
    assert_eq!(rig_gains::<AnnKind>(""), AnnGains::paper_rig());
    let config = settings::for_robot::<Rig, 2, 5>(&Table::new()).unwrap();
    let reference = settings::configured_trajectory(&config, robot::trajectory::<Rig, 2, 5>()).unwrap();
    let paper = paper_rig();
    assert_eq!((reference.b, reference.c, reference.w), (paper.b, paper.c, paper.w));
}

#[test]
fn a_runs_own_key_replaces_the_default_and_leaves_the_others() {
    let mb = rig_gains::<MbKind>("[mb.output]\nkp0 = [2.0, 0.5]\n");
    let paper = MbGains::paper_rig();
    assert_eq!(mb.kp0, SMatrix::from_diagonal(&nalgebra::Vector2::new(2.0, 0.5)));
    assert_eq!(MbGains { kp0: paper.kp0, ..mb }, paper, "every other output gain stays the paper's");
    let config = settings::for_robot::<Rig, 2, 5>(&"[trajectory]\nw = 1.0\n".parse().unwrap()).unwrap();
    let t = config.trajectory.unwrap();
    assert_eq!(t.w, Some(fjr_plant::PerJoint::All(1.0)));
    assert_eq!(t.b, Some(fjr_plant::PerJoint::Each(vec![std::f64::consts::PI / 5.0; 2])), "b stays the paper's");
}

#[test]
fn a_robot_whose_description_names_no_configuration_has_no_defaults() {
    assert_eq!(settings::robot_defaults::<ScaraRrpr, 4, 12>().unwrap(), Table::new());
    assert!(settings::robot_defaults::<Rig, 2, 5>().unwrap().contains_key("ajtf"));
}

#[test]
fn overlay_merges_tables_and_replaces_values() {
    let mut base: Table = "a = 1\n[t]\nx = 1\ny = [1, 2]\n[t.u]\nz = 1\n".parse().unwrap();
    let top: Table = "b = 2\n[t]\ny = 3\n[t.u]\nw = 4\n".parse().unwrap();
    settings::overlay(&mut base, &top);
    let expected: Table = "a = 1\nb = 2\n[t]\nx = 1\ny = 3\n[t.u]\nz = 1\nw = 4\n".parse().unwrap();
    assert_eq!(base, expected);
}

/// The SCARA's flexible-joint data (its description has none).
const SCARA: &str = "[flexible]\nstiffness = 100.0\nrotor_inertia = 0.01\nrotor_friction = 0.1\n";

fn scara<K: Kind<ScaraRrpr, 4, 12, 23>>(own: &str) -> Result<(K::Gains, fjr_experiment::controllers::RobotContext<4, 12>), String> {
    let config = settings::for_robot::<ScaraRrpr, 4, 12>(&format!("{SCARA}{own}").parse().unwrap()).map_err(|e| format!("{e:#}"))?;
    let context = robot::context::<ScaraRrpr, 4, 12, 23>(&config).map_err(|e| format!("{e:#}"))?;
    Ok((K::gains(&config, &context).map_err(|e| format!("{e:#}"))?, context))
}

#[test]
fn a_gain_the_configuration_leaves_out_is_the_designed_one() {
    let (dcbd, context) = scara::<DcbdKind>("[dcbd]\nkp_zeta = 3.0\n").unwrap();
    let designed = context.design().dcbd();
    assert_eq!(dcbd.kp_zeta, SMatrix::<f64, 4, 4>::identity() * 3.0);
    assert_ne!(designed.kp_zeta, dcbd.kp_zeta);
    assert_eq!(DcbdGains { kp_zeta: designed.kp_zeta, ..dcbd }, designed, "every other gain is the design's");
    // V's seed alone: its distribution and scale are the design's.
    let (nac, context) = scara::<NacKind<25>>("[nac.v]\nseed = 9\n").unwrap();
    let designed = context.design().nac::<23, 10>(&<ScaraRrpr as fjr_robots::ScaledRegressor<4, 12, 23>>::THETA_LAYOUT);
    assert_eq!(nac.weights, fjr_controller::RandomWeights { seed: 9, ..designed.weights });
    assert_eq!(NacGains { weights: designed.weights, ..nac }, designed);
}

/// Kθ defaults to the nominal stiffness, the configured one where the configuration
/// gives K (not the description's), without a design.
#[test]
fn the_nacs_k_theta_follows_the_nominal_stiffness() {
    let nac = rig_gains::<NacKind<13>>("[flexible]\nstiffness = [50.0, 20.0]\nrotor_inertia = 0.2\nrotor_friction = 0.01\n");
    assert_eq!(nac.k_theta, SMatrix::from_diagonal(&nalgebra::Vector2::new(50.0, 20.0)));
    assert_eq!(NacGains { k_theta: NacGains::paper_rig().k_theta, ..nac }, NacGains::paper_rig());
    let nac = rig_gains::<NacKind<13>>("[nac]\nk_theta = 3.0\n");
    assert_eq!(nac.k_theta, SMatrix::<f64, 2, 2>::identity() * 3.0);
}

/// Every controller's table is checked, whichever controller runs: a key that is no
/// gain, a list of the wrong length, a derivative source where none is used and gains
/// outside MB's `[mb.output]` are errors naming the key.
#[test]
fn a_malformed_controller_table_is_an_error_naming_the_key() {
    let cases = [
        ("[dcbd]\nkz = 1.0\n", ["dcbd", "unknown field `kz`"]),
        ("[ajtf]\nlower = [1.0, 2.0]\n", ["ajtf.lower", "invalid length 2, expected one number or a list of 12"]),
        ("[nac.v]\ndistribution = 'cauchy'\n", ["nac.v.distribution", "unknown variant `cauchy`"]),
        ("[nac.output]\nkp = [1.0, 2.0]\n", ["nac.output.kp", "invalid length 2, expected one number or a list of 4"]),
        ("[ann]\ngamma_psi = [1.0, 2.0, 3.0, 4.0]\n", ["ann.gamma_psi", "expected one number or a list of 16"]),
        ("[dcbd]\nderivatives = 'filtered'\n", ["dcbd.derivatives", "DC-BD differentiates no signal"]),
        ("[mb]\nkp0 = 1.0\n", ["mb.kp0", "the gains are in [mb.output]"]),
    ];
    for (own, says) in cases {
        // MB runs, but the table at fault belongs to any controller.
        let e = scara::<MbKind>(own).map(|_| ()).unwrap_err();
        assert!(says.iter().all(|s| e.contains(s)), "{own}: {e}");
    }
}
