<?xml version="1.0"?>
<!-- An ILLUSTRATIVE three-joint arm with a two-jaw pincer whose right jaw mimics the
     left one (URDF <mimic>, multiplier -1: the jaws turn in opposite senses; offset
     0.05 rad: the right jaw's zero is 0.05 rad further open). Plausible values, not a
     real product. It is the shipped example of a coupled joint: 5 joints, 4
     coordinates. -->
<robot name="gripper_arm">
  <link name="base"/>
  <link name="turret">
    <inertial><origin xyz="0 0 0.05"/><mass value="2.0"/>
      <inertia ixx="0.006" ixy="0" ixz="0" iyy="0.006" iyz="0" izz="0.004"/></inertial>
  </link>
  <link name="upper_arm">
    <inertial><origin xyz="0.15 0 0"/><mass value="1.5"/>
      <inertia ixx="0.0012" ixy="0" ixz="0" iyy="0.0118" iyz="0" izz="0.0118"/></inertial>
  </link>
  <link name="forearm">
    <inertial><origin xyz="0.12 0 0.01"/><mass value="1.0"/>
      <inertia ixx="0.0008" ixy="0" ixz="0.0001" iyy="0.0056" iyz="0" izz="0.0056"/></inertial>
  </link>
  <link name="finger_left">
    <inertial><origin xyz="0.02 0 0"/><mass value="0.08"/>
      <inertia ixx="2e-6" ixy="0" ixz="0" iyy="1.2e-5" iyz="0" izz="1.2e-5"/></inertial>
  </link>
  <link name="finger_right">
    <inertial><origin xyz="0.02 0 0"/><mass value="0.08"/>
      <inertia ixx="2e-6" ixy="0" ixz="0" iyy="1.2e-5" iyz="0" izz="1.2e-5"/></inertial>
  </link>
  <joint name="yaw" type="revolute">
    <parent link="base"/><child link="turret"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.0" upper="3.0" effort="20" velocity="3"/>
    <dynamics damping="0.05"/>
  </joint>
  <joint name="shoulder" type="revolute">
    <parent link="turret"/><child link="upper_arm"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" effort="20" velocity="3"/>
    <dynamics damping="0.05"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/><child link="forearm"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="10" velocity="3"/>
    <dynamics damping="0.03"/>
  </joint>
  <joint name="finger_left_joint" type="revolute">
    <parent link="forearm"/><child link="finger_left"/>
    <origin xyz="0.25 0.015 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="0" upper="0.6" effort="2" velocity="2"/>
    <dynamics damping="0.002"/>
  </joint>
  <joint name="finger_right_joint" type="revolute">
    <parent link="forearm"/><child link="finger_right"/>
    <origin xyz="0.25 -0.015 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-0.55" upper="0.05" effort="2" velocity="2"/>
    <dynamics damping="0.002"/>
    <mimic joint="finger_left_joint" multiplier="-1" offset="0.05"/>
  </joint>
</robot>
