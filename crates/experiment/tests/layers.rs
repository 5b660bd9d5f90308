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
