<?xml version="1.0"?>
<!--
  Universal Robots UR5 (CB series), the classic ROS 1 description.

  Source of every number: ros-industrial/universal_robot, file
  ur_description/urdf/ur5.urdf.xacro at tag 1.1.8 (commit
  197ea3fb23024d59ef4d205e2704e1d245a3df1b, 2016-12-30), macro ur5_robot with
  joint_limited = false, expanded with xacro. The same file content (git blob 0de70242)
  is at tag 1.1.7 and again at commit 6f22033d on kinetic-devel (2017-09-12), the
  parent of the elbow fix below. Licence: BSD (ur_description's package.xml);
  attribution and licence text in NOTICE.

  Checked attribute by attribute against that expansion: joint origins (xyz, rpy),
  axes, position limits, effort and velocity limits, damping and friction (0), masses,
  COM origins and inertias are equal to it, except that the inertias are rounded to 12
  significant digits (relative difference at most 1.6e-12), as the Python 2 xacro of
  ROS 1 printed them.

  What the numbers are, as the xacro gives them: the DH constants it quotes from the
  controller's urcontrol.conf, d1 = 0.089159, a2 = -0.425, a3 = -0.39225 (link lengths
  -a2, -a3), d4 = 0.10915, d5 = 0.09465, d6 = 0.0823, and its offsets "measured from
  model", shoulder_offset = 0.13585 and elbow_offset = -0.1197 (wrist_2's origin is at
  d4 - elbow_offset - shoulder_offset = 0.093); masses 4.0 (base; "might be
  incorrect" upstream), 3.7, 8.393, 2.275, 1.219, 1.219, 0.1879; inertias from the
  xacro's solid-cylinder macro, ixx = iyy = 0.0833333 m (3 r^2 + h^2), izz = 0.5 m r^2,
  with (r, h) = (0.06, 0.05) base, (0.06, 0.15) shoulder, (0.06, 0.56) upper arm,
  (0.06, 0.5) forearm and (0.6, 0.12) for each of the three wrist links, about the
  cylinder centres the xacro places (z = 0.28 upper arm, z = 0.25 forearm, the link
  origin elsewhere). The xacro's shoulder_cog ... wrist_3_cog properties are defined
  there but not used, nor here.

  Where this revision differs from the current upstream (kept, so that the generated
  code and its fixtures stay as they are; see robots/README.md):
  - elbow_joint position limit: here +-2 pi; +-pi since "Fix elbow joint limits (#268)"
    (commit 8a8591e2 on kinetic-devel, 2017-09-12; released in 1.1.11 and 1.2.1). The
    current ROS 2 description, UniversalRobots/Universal_Robots_ROS2_Description
    config/ur5/joint_limits.yaml (tag 2.4.5, commit 2221ec0f, 2024-10-14), also has
    +-180 deg for the elbow and +-360 deg for the other five joints.
  - velocity limits: here 3.15 rad/s (first three joints) and 3.2 rad/s (wrists); that
    joint_limits.yaml has 180 deg/s (pi rad/s) for all six. Effort limits, 150 N m and
    28 N m, are the same there.
  - wrist inertias: the radius 0.6 m of the three wrist cylinders is a typo for 0.06 m
    in this revision (izz = 0.219 kg m^2 for a 1.2 kg wrist link, 100 times the 0.06 m
    value), kept here to match the file. Upstream corrected it, with the COM positions,
    in "corrected dimensions and positions of inertias" (commit 62011b0d, 2019-05-29;
    released in 1.2.6). The current ROS 2 config/ur5/physical_parameters.yaml (same tag)
    has UR's published COMs, a forearm mass of 2.33 kg and other cylinder tensors.
  The kinematic constants are the same in the current description (whose frames are
  laid out differently, so its joint origins do not compare one to one).

  Visual and collision geometry are omitted. ee_link and tool0 hang off wrist_3_link
  by fixed joints and are merged on loading.
-->
<robot name="ur5">
  <link name="base_link">
    <inertial>
      <mass value="4.0"/>
      <origin xyz="0.0 0.0 0.0" rpy="0 0 0"/>
      <inertia ixx="0.00443333156" ixy="0.0" ixz="0.0" iyy="0.00443333156" iyz="0.0" izz="0.0072"/>
    </inertial>
  </link>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0.0 0.0 0.089159" rpy="0.0 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150.0" velocity="3.15"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="shoulder_link">
    <inertial>
      <mass value="3.7"/>
      <origin xyz="0.0 0.0 0.0" rpy="0 0 0"/>
      <inertia ixx="0.010267495893" ixy="0.0" ixz="0.0" iyy="0.010267495893" iyz="0.0" izz="0.00666"/>
    </inertial>
  </link>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0.0 0.13585 0.0" rpy="0.0 1.5707963267948966 0.0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150.0" velocity="3.15"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="upper_arm_link">
    <inertial>
      <mass value="8.393"/>
      <origin xyz="0.0 0.0 0.28" rpy="0 0 0"/>
      <inertia ixx="0.22689067591" ixy="0.0" ixz="0.0" iyy="0.22689067591" iyz="0.0" izz="0.0151074"/>
    </inertial>
  </link>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="0.0 -0.1197 0.425" rpy="0.0 0.0 0.0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150.0" velocity="3.15"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="forearm_link">
    <inertial>
      <mass value="2.275"/>
      <origin xyz="0.0 0.0 0.25" rpy="0 0 0"/>
      <inertia ixx="0.049443313556" ixy="0.0" ixz="0.0" iyy="0.049443313556" iyz="0.0" izz="0.004095"/>
    </inertial>
  </link>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="0.0 0.0 0.39225" rpy="0.0 1.5707963267948966 0.0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28.0" velocity="3.2"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="wrist_1_link">
    <inertial>
      <mass value="1.219"/>
      <origin xyz="0.0 0.0 0.0" rpy="0 0 0"/>
      <inertia ixx="0.111172755531" ixy="0.0" ixz="0.0" iyy="0.111172755531" iyz="0.0" izz="0.21942"/>
    </inertial>
  </link>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0.0 0.093 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28.0" velocity="3.2"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="wrist_2_link">
    <inertial>
      <mass value="1.219"/>
      <origin xyz="0.0 0.0 0.0" rpy="0 0 0"/>
      <inertia ixx="0.111172755531" ixy="0.0" ixz="0.0" iyy="0.111172755531" iyz="0.0" izz="0.21942"/>
    </inertial>
  </link>
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0.0 0.0 0.09465" rpy="0.0 0.0 0.0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28.0" velocity="3.2"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="wrist_3_link">
    <inertial>
      <mass value="0.1879"/>
      <origin xyz="0.0 0.0 0.0" rpy="0 0 0"/>
      <inertia ixx="0.0171364731454" ixy="0.0" ixz="0.0" iyy="0.0171364731454" iyz="0.0" izz="0.033822"/>
    </inertial>
  </link>
  <joint name="ee_fixed_joint" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="ee_link"/>
    <origin xyz="0.0 0.0823 0.0" rpy="0.0 0.0 1.5707963267948966"/>
  </joint>
  <link name="ee_link"/>
  <joint name="wrist_3_link-tool0_fixed_joint" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="tool0"/>
    <origin xyz="0 0.0823 0" rpy="-1.5707963267948966 0 0"/>
  </joint>
  <link name="tool0"/>
  <joint name="base_link-base_fixed_joint" type="fixed">
    <parent link="base_link"/>
    <child link="base"/>
    <origin xyz="0 0 0" rpy="0 0 -3.141592653589793"/>
  </joint>
  <link name="base"/>
</robot>
