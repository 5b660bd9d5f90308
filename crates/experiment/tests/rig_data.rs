//! The rig's data agree wherever two layers need them: the shipped rig file of the DAQ
//! layer (`hw/rigs/quanser_2dof.toml`) has the encoders and gears of the rig's
//! description, from which the plant's sensing and the controllers' model are built.

use fjr_hw::RigCalibration;
use fjr_plant::sensing::DEFAULT_QUADRATURE;
use fjr_robots::generated::Quanser2dof;
use fjr_robots::RigidDynamics;

#[test]
fn the_rig_file_has_the_encoders_and_gears_of_the_rigs_description() {
    let rig = *RigCalibration::<2>::quanser_2dof().unwrap().params();
    assert_eq!(rig.quadrature, DEFAULT_QUADRATURE);
    for (i, joint) in Quanser2dof::JOINTS.iter().enumerate() {
        let described = joint.flexible.unwrap();
        assert_eq!(rig.counts_per_rev, described.encoder_counts_per_rev, "joint {i}: encoder lines");
        assert_eq!(rig.link_encoder_ratio[i], described.link_encoder_ratio, "joint {i}: link encoder");
        assert_eq!(rig.motor_gear_ratio[i], described.gear_ratio, "joint {i}: motor gear");
    }
}
