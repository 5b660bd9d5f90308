<?xml version="1.0"?>
<!--
  KUKA LBR iiwa 14 R820. The numbers come from two upstream files:

  1. IFL-CAMP/iiwa_stack (Drake's notes call it SalvoVirga/iiwa_stack), file
     iiwa_description/urdf/iiwa14.xacro at tag 1.3.0 (commit
     bb7ab4203f3e46c7aa3a83e69b07bda07f9e1480, 2019-08-05; the file is unchanged on
     master up to 44f9d13c, 2023-05-22), macro iiwa14 with robot_name = iiwa, expanded
     with xacro (PI = 3.1415926535897931 from utilities.xacro). Licence: BSD 2-Clause.
     From it: joint origins (xyz, rpy), axes, position limits (deg: +-170, +-120,
     +-170, +-120, +-170, +-120, +-175), joint damping 0.5 (its joint_damping), and
     every link's mass, COM and diagonal inertia about the COM. These inertials are
     iiwa_stack's estimates (22.5 kg with the base), not KUKA data. All equal the
     expansion, but for the last bit of joint 7's limit (3.0543261909900767 here,
     ...763 there).
  2. RobotLocomotion/drake, file
     manipulation/models/iiwa_description/urdf/iiwa14_no_collision.urdf at tag v1.27.0
     (commit 38728a99103e0c057e512a701a4df43960d12e19, 2024-03-17; the file's numbers
     are the same at ebe1f87d, its last revision before it moved to the
     RobotLocomotion/models repository). Licence: BSD 3-Clause. From it: the effort
     limits (N m: 320, 320, 176, 176, 110, 40, 40) and velocity limits (deg/s: 85, 85,
     100, 75, 130, 135, 135), which Drake took from KUKA's LBR iiwa brochure in commit
     126791ff (2022-01-12). iiwa_stack has effort 300 and velocity 10 rad/s for every
     joint instead.

  So this file mixes the two: iiwa_stack's inertials with Drake's effort and velocity
  limits. Drake's file has the same joint origins, axes, damping, COMs and base link
  (position limits to 12 digits, rpy to 16), but its own inertials for links 1 to 7:
  masses 5.76, 6.35, 3.5, 3.5, 3.5, 1.8, 1.2 kg (30.6 kg with the base) against 4, 4, 3,
  2.7, 1.7, 1.8, 0.3 here, and other tensors (see robots/README.md). It also has
  acceleration limits and reflected rotor inertias, which are not used here.

  Visuals and collisions are omitted. The flange link iiwa_link_ee hangs off
  iiwa_link_7 by a fixed joint (iiwa_stack's, xyz 0 0 0.045, rpy 0) and is merged on
  loading.
-->
<robot name="iiwa14">
  <link name="iiwa_link_0">
    <inertial>
      <origin xyz="-0.1 0.0 0.07" rpy="0 0 0"/>
      <mass value="5.0"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.06" iyz="0" izz="0.03"/>
    </inertial>
  </link>
  <joint name="iiwa_joint_1" type="revolute">
    <parent link="iiwa_link_0"/>
    <child link="iiwa_link_1"/>
    <origin xyz="0.0 0.0 0.1575" rpy="0.0 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="320.0" velocity="1.4835298641951802"/>
    <dynamics damping="0.5"/>
  </joint>
  <link name="iiwa_link_1">
    <inertial>
      <origin xyz="0.0 -0.03 0.12" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.09" iyz="0" izz="0.02"/>
    </inertial>
  </link>
  <joint name="iiwa_joint_2" type="revolute">
    <parent link="iiwa_link_1"/>
    <child link="iiwa_link_2"/>
    <origin xyz="0.0 0.0 0.2025" rpy="1.5707963267948966 0.0 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="320.0" velocity="1.4835298641951802"/>
    <dynamics damping="0.5"/>
  </joint>
  <link name="iiwa_link_2">
    <inertial>
      <origin xyz="0.0003 0.059 0.042" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.018" iyz="0" izz="0.044"/>
    </inertial>
  </link>
  <joint name="iiwa_joint_3" type="revolute">
    <parent link="iiwa_link_2"/>
    <child link="iiwa_link_3"/>
    <origin xyz="0.0 0.2045 0.0" rpy="1.5707963267948966 0.0 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="176.0" velocity="1.7453292519943295"/>
    <dynamics damping="0.5"/>
  </joint>
  <link name="iiwa_link_3">
    <inertial>
      <origin xyz="0.0 0.03 0.13" rpy="0 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.08" ixy="0" ixz="0" iyy="0.075" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <joint name="iiwa_joint_4" type="revolute">
    <parent link="iiwa_link_3"/>
    <child link="iiwa_link_4"/>
    <origin xyz="0.0 0.0 0.2155" rpy="1.5707963267948966 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="176.0" velocity="1.3089969389957472"/>
    <dynamics damping="0.5"/>
  </joint>
  <link name="iiwa_link_4">
    <inertial>
      <origin xyz="0.0 0.067 0.034" rpy="0 0 0"/>
      <mass value="2.7"/>
      <inertia ixx="0.03" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.029"/>
    </inertial>
  </link>
  <joint name="iiwa_joint_5" type="revolute">
    <parent link="iiwa_link_4"/>
    <child link="iiwa_link_5"/>
    <origin xyz="0.0 0.1845 0.0" rpy="-1.5707963267948966 3.141592653589793 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="110.0" velocity="2.2689280275926285"/>
    <dynamics damping="0.5"/>
  </joint>
  <link name="iiwa_link_5">
    <inertial>
      <origin xyz="0.0001 0.021 0.076" rpy="0 0 0"/>
      <mass value="1.7"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.018" iyz="0" izz="0.005"/>
    </inertial>
  </link>
  <joint name="iiwa_joint_6" type="revolute">
    <parent link="iiwa_link_5"/>
    <child link="iiwa_link_6"/>
    <origin xyz="0.0 0.0 0.2155" rpy="1.5707963267948966 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="40.0" velocity="2.356194490192345"/>
    <dynamics damping="0.5"/>
  </joint>
  <link name="iiwa_link_6">
    <inertial>
      <origin xyz="0.0 0.0006 0.0004" rpy="0 0 0"/>
      <mass value="1.8"/>
      <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.0036" iyz="0" izz="0.0047"/>
    </inertial>
  </link>
  <joint name="iiwa_joint_7" type="revolute">
    <parent link="iiwa_link_6"/>
    <child link="iiwa_link_7"/>
    <origin xyz="0.0 0.081 0.0" rpy="-1.5707963267948966 3.141592653589793 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0543261909900767" upper="3.0543261909900767" effort="40.0" velocity="2.356194490192345"/>
    <dynamics damping="0.5"/>
  </joint>
  <link name="iiwa_link_7">
    <inertial>
      <origin xyz="0.0 0.0 0.02" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <joint name="iiwa_joint_ee" type="fixed">
    <parent link="iiwa_link_7"/>
    <child link="iiwa_link_ee"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/>
  </joint>
  <link name="iiwa_link_ee"/>
</robot>
