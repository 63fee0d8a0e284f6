<?xml version="1.0"?>
<!-- A user robot folder for the export tests: box visuals, a servo map of every servo type. -->
<robot name="export_biped">
  <material name="body"><color rgba="0.35 0.45 0.65 1"/></material>
  <material name="leg"><color rgba="0.75 0.75 0.78 1"/></material>
  <material name="foot"><color rgba="0.25 0.25 0.28 1"/></material>
  <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
  <link name="waist">
    <inertial><origin xyz="0 0 0.03" rpy="0 0 0"/><mass value="0.5"/><inertia ixx="5.00e-05" ixy="0" ixz="0" iyy="5.00e-05" iyz="0" izz="3.00e-05"/></inertial>
    <visual><origin xyz="0 0 0.03" rpy="0 0 0"/><geometry><box size="0.05 0.1 0.08"/></geometry><material name="body"/></visual>
  </link>
  <joint name="head_yaw" type="revolute"><parent link="waist"/><child link="head"/><origin xyz="0 0 0.08" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1.5" upper="1.5" effort="1.5" velocity="8"/></joint>
  <link name="head">
    <inertial><origin xyz="0 0 0.02" rpy="0 0 0"/><mass value="0.1"/><inertia ixx="1.00e-05" ixy="0" ixz="0" iyy="1.00e-05" iyz="0" izz="6.00e-06"/></inertial>
    <visual><origin xyz="0 0 0.02" rpy="0 0 0"/><geometry><box size="0.04 0.04 0.04"/></geometry><material name="body"/></visual>
  </link>
  <joint name="l_hip_yaw" type="revolute"><parent link="waist"/><child link="l_hip_yaw_link"/><origin xyz="0 0.03 -0.02" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1.0" upper="1.0" effort="1.5" velocity="8"/></joint>
  <link name="l_hip_yaw_link">
    <inertial><origin xyz="0 0 -0.01" rpy="0 0 0"/><mass value="0.03"/><inertia ixx="3.00e-06" ixy="0" ixz="0" iyy="3.00e-06" iyz="0" izz="1.80e-06"/></inertial>
  </link>
  <joint name="l_hip_roll" type="revolute"><parent link="l_hip_yaw_link"/><child link="l_hip_roll_link"/><origin xyz="0 0 -0.02" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-0.8" upper="0.8" effort="1.5" velocity="8"/></joint>
  <link name="l_hip_roll_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.04"/><inertia ixx="4.00e-06" ixy="0" ixz="0" iyy="4.00e-06" iyz="0" izz="2.40e-06"/></inertial>
  </link>
  <joint name="l_hip_pitch" type="revolute"><parent link="l_hip_roll_link"/><child link="l_thigh"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.6" upper="1.6" effort="1.5" velocity="8"/></joint>
  <link name="l_thigh">
    <inertial><origin xyz="0 0 -0.045" rpy="0 0 0"/><mass value="0.12"/><inertia ixx="1.20e-05" ixy="0" ixz="0" iyy="1.20e-05" iyz="0" izz="7.20e-06"/></inertial>
    <visual><origin xyz="0 0 -0.045" rpy="0 0 0"/><geometry><box size="0.03 0.03 0.09"/></geometry><material name="leg"/></visual>
  </link>
  <joint name="l_knee" type="revolute"><parent link="l_thigh"/><child link="l_shank"/><origin xyz="0 0 -0.09" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-0.05" upper="2.3" effort="1.5" velocity="8"/></joint>
  <link name="l_shank">
    <inertial><origin xyz="0 0 -0.045" rpy="0 0 0"/><mass value="0.1"/><inertia ixx="1.00e-05" ixy="0" ixz="0" iyy="1.00e-05" iyz="0" izz="6.00e-06"/></inertial>
    <visual><origin xyz="0 0 -0.045" rpy="0 0 0"/><geometry><box size="0.028 0.028 0.09"/></geometry><material name="leg"/></visual>
  </link>
  <joint name="l_ankle_pitch" type="revolute"><parent link="l_shank"/><child link="l_ankle_link"/><origin xyz="0 0 -0.09" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.2" upper="1.2" effort="1.5" velocity="8"/></joint>
  <link name="l_ankle_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.03"/><inertia ixx="3.00e-06" ixy="0" ixz="0" iyy="3.00e-06" iyz="0" izz="1.80e-06"/></inertial>
  </link>
  <joint name="l_ankle_roll" type="revolute"><parent link="l_ankle_link"/><child link="l_foot"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-0.7" upper="0.7" effort="1.5" velocity="8"/></joint>
  <link name="l_foot">
    <inertial><origin xyz="0.005 0 -0.02" rpy="0 0 0"/><mass value="0.08"/><inertia ixx="8.00e-06" ixy="0" ixz="0" iyy="8.00e-06" iyz="0" izz="4.80e-06"/></inertial>
    <visual><origin xyz="0.005 0 -0.025" rpy="0 0 0"/><geometry><box size="0.07 0.045 0.01"/></geometry><material name="foot"/></visual>
  </link>
  <joint name="l_sole_joint" type="fixed"><parent link="l_foot"/><child link="l_sole"/><origin xyz="0.005 0 -0.03" rpy="0 0 0"/></joint>
  <link name="l_sole">
  </link>
  <joint name="r_hip_yaw" type="revolute"><parent link="waist"/><child link="r_hip_yaw_link"/><origin xyz="0 -0.03 -0.02" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1.0" upper="1.0" effort="1.5" velocity="8"/></joint>
  <link name="r_hip_yaw_link">
    <inertial><origin xyz="0 0 -0.01" rpy="0 0 0"/><mass value="0.03"/><inertia ixx="3.00e-06" ixy="0" ixz="0" iyy="3.00e-06" iyz="0" izz="1.80e-06"/></inertial>
  </link>
  <joint name="r_hip_roll" type="revolute"><parent link="r_hip_yaw_link"/><child link="r_hip_roll_link"/><origin xyz="0 0 -0.02" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-0.8" upper="0.8" effort="1.5" velocity="8"/></joint>
  <link name="r_hip_roll_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.04"/><inertia ixx="4.00e-06" ixy="0" ixz="0" iyy="4.00e-06" iyz="0" izz="2.40e-06"/></inertial>
  </link>
  <joint name="r_hip_pitch" type="revolute"><parent link="r_hip_roll_link"/><child link="r_thigh"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.6" upper="1.6" effort="1.5" velocity="8"/></joint>
  <link name="r_thigh">
    <inertial><origin xyz="0 0 -0.045" rpy="0 0 0"/><mass value="0.12"/><inertia ixx="1.20e-05" ixy="0" ixz="0" iyy="1.20e-05" iyz="0" izz="7.20e-06"/></inertial>
    <visual><origin xyz="0 0 -0.045" rpy="0 0 0"/><geometry><box size="0.03 0.03 0.09"/></geometry><material name="leg"/></visual>
  </link>
  <joint name="r_knee" type="revolute"><parent link="r_thigh"/><child link="r_shank"/><origin xyz="0 0 -0.09" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-0.05" upper="2.3" effort="1.5" velocity="8"/></joint>
  <link name="r_shank">
    <inertial><origin xyz="0 0 -0.045" rpy="0 0 0"/><mass value="0.1"/><inertia ixx="1.00e-05" ixy="0" ixz="0" iyy="1.00e-05" iyz="0" izz="6.00e-06"/></inertial>
    <visual><origin xyz="0 0 -0.045" rpy="0 0 0"/><geometry><box size="0.028 0.028 0.09"/></geometry><material name="leg"/></visual>
  </link>
  <joint name="r_ankle_pitch" type="revolute"><parent link="r_shank"/><child link="r_ankle_link"/><origin xyz="0 0 -0.09" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.2" upper="1.2" effort="1.5" velocity="8"/></joint>
  <link name="r_ankle_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.03"/><inertia ixx="3.00e-06" ixy="0" ixz="0" iyy="3.00e-06" iyz="0" izz="1.80e-06"/></inertial>
  </link>
  <joint name="r_ankle_roll" type="revolute"><parent link="r_ankle_link"/><child link="r_foot"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-0.7" upper="0.7" effort="1.5" velocity="8"/></joint>
  <link name="r_foot">
    <inertial><origin xyz="0.005 0 -0.02" rpy="0 0 0"/><mass value="0.08"/><inertia ixx="8.00e-06" ixy="0" ixz="0" iyy="8.00e-06" iyz="0" izz="4.80e-06"/></inertial>
    <visual><origin xyz="0.005 0 -0.025" rpy="0 0 0"/><geometry><box size="0.07 0.045 0.01"/></geometry><material name="foot"/></visual>
  </link>
  <joint name="r_sole_joint" type="fixed"><parent link="r_foot"/><child link="r_sole"/><origin xyz="0.005 0 -0.03" rpy="0 0 0"/></joint>
  <link name="r_sole">
  </link>
</robot>
