<?xml version="1.0"?>
<robot name="kin_biped_splayed">
  <link name="waist">
    <inertial><origin xyz="0.004 0.001 0.05" rpy="0 0 0"/><mass value="0.9"/><inertia ixx="0.004" ixy="1e-05" ixz="-2e-05" iyy="0.003" iyz="1e-05" izz="0.002"/></inertial>
  </link>
  <joint name="l_shoulder_pitch" type="revolute"><parent link="waist"/><child link="l_upper_arm"/><origin xyz="0.0 0.07 0.06" rpy="0.1 0 0"/><axis xyz="0 1 0"/><limit lower="-2.6" upper="2.6" effort="2" velocity="6"/></joint>
  <link name="l_upper_arm">
    <inertial><origin xyz="0.0 0.0 -0.04" rpy="0 0 0"/><mass value="0.08"/><inertia ixx="4e-05" ixy="0" ixz="1e-06" iyy="4e-05" iyz="0" izz="1e-05"/></inertial>
  </link>
  <joint name="l_elbow" type="revolute"><parent link="l_upper_arm"/><child link="l_forearm"/><origin xyz="0.0 0.0 -0.07" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.6" upper="2.6" effort="2" velocity="6"/></joint>
  <link name="l_forearm">
    <inertial><origin xyz="0.005 0.0 -0.035" rpy="0 0 0"/><mass value="0.06"/><inertia ixx="3e-05" ixy="0.0" ixz="0.0" iyy="3e-05" iyz="0.0" izz="8e-06"/></inertial>
  </link>
  <joint name="r_shoulder_pitch" type="revolute"><parent link="waist"/><child link="r_upper_arm"/><origin xyz="0.0 -0.07 0.06" rpy="-0.1 0 0"/><axis xyz="0 1 0"/><limit lower="-2.6" upper="2.6" effort="2" velocity="6"/></joint>
  <link name="r_upper_arm">
    <inertial><origin xyz="0.0 0.0 -0.04" rpy="0 0 0"/><mass value="0.08"/><inertia ixx="4e-05" ixy="0" ixz="1e-06" iyy="4e-05" iyz="0" izz="1e-05"/></inertial>
  </link>
  <joint name="r_elbow" type="revolute"><parent link="r_upper_arm"/><child link="r_forearm"/><origin xyz="0.0 0.0 -0.07" rpy="0 0 0"/><axis xyz="0 -1 0"/><limit lower="-2.6" upper="2.6" effort="2" velocity="6"/></joint>
  <link name="r_forearm">
    <inertial><origin xyz="0.005 0.0 -0.035" rpy="0 0 0"/><mass value="0.06"/><inertia ixx="3e-05" ixy="0.0" ixz="0.0" iyy="3e-05" iyz="0.0" izz="8e-06"/></inertial>
  </link>
  <joint name="head_tilt" type="revolute"><parent link="waist"/><child link="head"/><origin xyz="0.01 0.0 0.11" rpy="0.0 0.05 0.0"/><axis xyz="0.6 0.0 0.8"/><limit lower="-2.6" upper="2.6" effort="2" velocity="6"/></joint>
  <link name="head">
    <inertial><origin xyz="0.01 0.0 0.02" rpy="0 0 0"/><mass value="0.1"/><inertia ixx="2e-05" ixy="1e-06" ixz="0" iyy="2e-05" iyz="0" izz="2e-05"/></inertial>
  </link>
  <joint name="l_hip_yaw" type="revolute"><parent link="waist"/><child link="l_hip_yaw_link"/><origin xyz="0.0 0.035 -0.03" rpy="0.08 0.05 0.2"/><axis xyz="0 0 1"/><limit lower="-2.6" upper="2.6" effort="2" velocity="6"/></joint>
  <link name="l_hip_yaw_link">
    <inertial><origin xyz="0.0 0.0 -0.008" rpy="0 0 0"/><mass value="0.04"/><inertia ixx="1.2e-05" ixy="1e-06" ixz="0" iyy="1.5e-05" iyz="0" izz="1.1e-05"/></inertial>
  </link>
  <joint name="l_hip_roll" type="revolute"><parent link="l_hip_yaw_link"/><child link="l_hip_roll_link"/><origin xyz="0.0 0.0 -0.02" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-2.6" upper="2.6" effort="2" velocity="6"/></joint>
  <link name="l_hip_roll_link">
    <inertial><origin xyz="0.003 0.002 0.0" rpy="0 0 0"/><mass value="0.06"/><inertia ixx="1.5e-05" ixy="0" ixz="1e-06" iyy="1.2e-05" iyz="0" izz="1.4e-05"/></inertial>
  </link>
  <joint name="l_hip_pitch" type="revolute"><parent link="l_hip_roll_link"/><child link="l_thigh"/><origin xyz="0.0 0.0 0.0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.8" upper="1.8" effort="2" velocity="6"/></joint>
  <link name="l_thigh">
    <inertial><origin xyz="0.004 -0.002 -0.045" rpy="0 0 0"/><mass value="0.15"/><inertia ixx="9e-05" ixy="1e-06" ixz="-2e-06" iyy="8.5e-05" iyz="1.5e-06" izz="2.5e-05"/></inertial>
  </link>
  <joint name="l_knee" type="revolute"><parent link="l_thigh"/><child link="l_shank"/><origin xyz="0.0 0.0 -0.09" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-0.05" upper="2.4" effort="2" velocity="6"/></joint>
  <link name="l_shank">
    <inertial><origin xyz="0.002 0.001 -0.04" rpy="0 0 0"/><mass value="0.12"/><inertia ixx="7e-05" ixy="-1e-06" ixz="1e-06" iyy="6.5e-05" iyz="0" izz="1.8e-05"/></inertial>
  </link>
  <joint name="l_ankle_pitch" type="revolute"><parent link="l_shank"/><child link="l_ankle_link"/><origin xyz="0.0 0.0 -0.09" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.2" upper="1.2" effort="2" velocity="6"/></joint>
  <link name="l_ankle_link">
    <inertial><origin xyz="0.0 0.0 0.002" rpy="0 0 0"/><mass value="0.04"/><inertia ixx="1e-05" ixy="0.0" ixz="0.0" iyy="1.1e-05" iyz="0.0" izz="9e-06"/></inertial>
  </link>
  <joint name="l_ankle_roll" type="revolute"><parent link="l_ankle_link"/><child link="l_foot"/><origin xyz="0.0 0.004 0.0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-0.8" upper="0.8" effort="2" velocity="6"/></joint>
  <link name="l_foot">
    <inertial><origin xyz="0.008 0.002 -0.018" rpy="0 0 0"/><mass value="0.09"/><inertia ixx="3e-05" ixy="0" ixz="2e-06" iyy="6e-05" iyz="0" izz="7e-05"/></inertial>
  </link>
  <joint name="l_sole_joint" type="fixed"><parent link="l_foot"/><child link="l_sole"/><origin xyz="0.006 0.0 -0.028" rpy="0 0 0"/></joint>
  <link name="l_sole">
  </link>
  <joint name="r_hip_yaw" type="revolute"><parent link="waist"/><child link="r_hip_yaw_link"/><origin xyz="0.0 -0.035 -0.03" rpy="-0.08 0.05 -0.2"/><axis xyz="0 0 1"/><limit lower="-2.6" upper="2.6" effort="2" velocity="6"/></joint>
  <link name="r_hip_yaw_link">
    <inertial><origin xyz="0.0 0.0 -0.008" rpy="0 0 0"/><mass value="0.04"/><inertia ixx="1.2e-05" ixy="1e-06" ixz="0" iyy="1.5e-05" iyz="0" izz="1.1e-05"/></inertial>
  </link>
  <joint name="r_hip_roll" type="revolute"><parent link="r_hip_yaw_link"/><child link="r_hip_roll_link"/><origin xyz="0.0 0.0 -0.02" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-2.6" upper="2.6" effort="2" velocity="6"/></joint>
  <link name="r_hip_roll_link">
    <inertial><origin xyz="0.003 -0.002 0.0" rpy="0 0 0"/><mass value="0.06"/><inertia ixx="1.5e-05" ixy="0" ixz="1e-06" iyy="1.2e-05" iyz="0" izz="1.4e-05"/></inertial>
  </link>
  <joint name="r_hip_pitch" type="revolute"><parent link="r_hip_roll_link"/><child link="r_thigh"/><origin xyz="0.0 0.0 0.0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.8" upper="1.8" effort="2" velocity="6"/></joint>
  <link name="r_thigh">
    <inertial><origin xyz="0.004 0.002 -0.045" rpy="0 0 0"/><mass value="0.15"/><inertia ixx="9e-05" ixy="1e-06" ixz="-2e-06" iyy="8.5e-05" iyz="-1.5e-06" izz="2.5e-05"/></inertial>
  </link>
  <joint name="r_knee" type="revolute"><parent link="r_thigh"/><child link="r_shank"/><origin xyz="0.0 0.0 -0.09" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-0.05" upper="2.4" effort="2" velocity="6"/></joint>
  <link name="r_shank">
    <inertial><origin xyz="0.002 -0.001 -0.04" rpy="0 0 0"/><mass value="0.12"/><inertia ixx="7e-05" ixy="-1e-06" ixz="1e-06" iyy="6.5e-05" iyz="0" izz="1.8e-05"/></inertial>
  </link>
  <joint name="r_ankle_pitch" type="revolute"><parent link="r_shank"/><child link="r_ankle_link"/><origin xyz="0.0 0.0 -0.09" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.2" upper="1.2" effort="2" velocity="6"/></joint>
  <link name="r_ankle_link">
    <inertial><origin xyz="0.0 0.0 0.002" rpy="0 0 0"/><mass value="0.04"/><inertia ixx="1e-05" ixy="0.0" ixz="0.0" iyy="1.1e-05" iyz="0.0" izz="9e-06"/></inertial>
  </link>
  <joint name="r_ankle_roll" type="revolute"><parent link="r_ankle_link"/><child link="r_foot"/><origin xyz="0.0 -0.004 0.0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-0.8" upper="0.8" effort="2" velocity="6"/></joint>
  <link name="r_foot">
    <inertial><origin xyz="0.008 -0.002 -0.018" rpy="0 0 0"/><mass value="0.09"/><inertia ixx="3e-05" ixy="0" ixz="2e-06" iyy="6e-05" iyz="0" izz="7e-05"/></inertial>
  </link>
  <joint name="r_sole_joint" type="fixed"><parent link="r_foot"/><child link="r_sole"/><origin xyz="0.006 0.0 -0.028" rpy="0 0 0"/></joint>
  <link name="r_sole">
  </link>
</robot>
