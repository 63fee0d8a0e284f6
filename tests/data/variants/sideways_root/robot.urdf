<?xml version='1.0' encoding='utf-8'?>
<robot name="sideways_root">
  <link name="base_link" /><joint name="base_to_waist" type="fixed"><parent link="base_link" /><child link="waist" /><origin xyz="0 0 0" rpy="0 0 -1.5707963267948966" /></joint><link name="waist">
    <inertial>
      <origin xyz="0 0 0.00554545455" rpy="0 0 0" />
      <mass value="0.484" />
      <inertia ixx="0.000611355917" ixy="0" ixz="0" iyy="0.000281547583" iyz="0" izz="0.000618020833" />
    </inertial>
    <visual name="pelvis_plate">
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry><box size="0.06 0.11 0.004" /></geometry>
      <material name="body"><color rgba="0.62 0.63 0.66 1" /></material>
    </visual>
    <collision name="pelvis_plate">
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry><box size="0.06 0.11 0.004" /></geometry>
    </collision>
    <visual name="servo_board_battery">
      <origin xyz="0 0 0.016" rpy="0 0 0" />
      <geometry><box size="0.065 0.095 0.028" /></geometry>
      <material name="electronics"><color rgba="0.15 0.48 0.3 1" /></material>
    </visual>
    <collision name="servo_board_battery">
      <origin xyz="0 0 0.016" rpy="0 0 0" />
      <geometry><box size="0.065 0.095 0.028" /></geometry>
    </collision>
    <visual name="servo_l_hip_yaw">
      <origin xyz="0 0.04 -0.021" rpy="0 0 0" />
      <geometry><box size="0.04 0.02 0.038" /></geometry>
      <material name="left_servo"><color rgba="0.08 0.2 0.5 1" /></material>
    </visual>
    <collision name="servo_l_hip_yaw">
      <origin xyz="0 0.04 -0.021" rpy="0 0 0" />
      <geometry><box size="0.04 0.02 0.038" /></geometry>
    </collision>
    <visual name="servo_r_hip_yaw">
      <origin xyz="0 -0.04 -0.021" rpy="0 0 0" />
      <geometry><box size="0.04 0.02 0.038" /></geometry>
      <material name="right_servo"><color rgba="0.62 0.3 0.05 1" /></material>
    </visual>
    <collision name="servo_r_hip_yaw">
      <origin xyz="0 -0.04 -0.021" rpy="0 0 0" />
      <geometry><box size="0.04 0.02 0.038" /></geometry>
    </collision>
  </link>
  <link name="l_hip_yaw_link">
    <inertial>
      <origin xyz="0 0 0.012515625" rpy="0 0 0" />
      <mass value="0.064" />
      <inertia ixx="1.09849844e-05" ixy="0" ixz="0" iyy="1.03349844e-05" iyz="0" izz="1.50726667e-05" />
    </inertial>
    <visual name="l_hip_yaw_bracket">
      <origin xyz="0 0 0.0215" rpy="0 0 0" />
      <geometry><box size="0.032 0.032 0.003" /></geometry>
      <material name="left_leg"><color rgba="0.16 0.4 0.85 1" /></material>
    </visual>
    <collision name="l_hip_yaw_bracket">
      <origin xyz="0 0 0.0215" rpy="0 0 0" />
      <geometry><box size="0.032 0.032 0.003" /></geometry>
    </collision>
    <visual name="servo_l_hip_roll">
      <origin xyz="0 0 0.01" rpy="0 0 0" />
      <geometry><box size="0.038 0.04 0.02" /></geometry>
      <material name="left_servo"><color rgba="0.08 0.2 0.5 1" /></material>
    </visual>
    <collision name="servo_l_hip_roll">
      <origin xyz="0 0 0.01" rpy="0 0 0" />
      <geometry><box size="0.038 0.04 0.02" /></geometry>
    </collision>
  </link>
  <link name="l_hip_roll_link">
    <inertial>
      <origin xyz="0 0 -0.012515625" rpy="0 0 0" />
      <mass value="0.064" />
      <inertia ixx="1.03349844e-05" ixy="0" ixz="0" iyy="1.09849844e-05" iyz="0" izz="1.50726667e-05" />
    </inertial>
    <visual name="servo_l_hip_pitch">
      <origin xyz="0 0 -0.01" rpy="0 0 0" />
      <geometry><box size="0.04 0.038 0.02" /></geometry>
      <material name="left_servo"><color rgba="0.08 0.2 0.5 1" /></material>
    </visual>
    <collision name="servo_l_hip_pitch">
      <origin xyz="0 0 -0.01" rpy="0 0 0" />
      <geometry><box size="0.04 0.038 0.02" /></geometry>
    </collision>
    <visual name="l_hip_pitch_bracket">
      <origin xyz="0 0 -0.0215" rpy="0 0 0" />
      <geometry><box size="0.032 0.032 0.003" /></geometry>
      <material name="left_leg"><color rgba="0.16 0.4 0.85 1" /></material>
    </visual>
    <collision name="l_hip_pitch_bracket">
      <origin xyz="0 0 -0.0215" rpy="0 0 0" />
      <geometry><box size="0.032 0.032 0.003" /></geometry>
    </collision>
  </link>
  <link name="l_thigh">
    <inertial>
      <origin xyz="0 0 -0.0674313725" rpy="0 0 0" />
      <mass value="0.102" />
      <inertia ixx="0.000119443186" ixy="0" ixz="0" iyy="9.99171863e-05" iyz="0" izz="4.06593333e-05" />
    </inertial>
    <visual name="l_thigh_plate_outer">
      <origin xyz="0 0.0215 -0.04525" rpy="0 0 0" />
      <geometry><box size="0.03 0.003 0.0905" /></geometry>
      <material name="left_leg"><color rgba="0.16 0.4 0.85 1" /></material>
    </visual>
    <collision name="l_thigh_plate_outer">
      <origin xyz="0 0.0215 -0.04525" rpy="0 0 0" />
      <geometry><box size="0.03 0.003 0.0905" /></geometry>
    </collision>
    <visual name="l_thigh_plate_inner">
      <origin xyz="0 -0.0215 -0.04525" rpy="0 0 0" />
      <geometry><box size="0.03 0.003 0.0905" /></geometry>
      <material name="left_leg"><color rgba="0.16 0.4 0.85 1" /></material>
    </visual>
    <collision name="l_thigh_plate_inner">
      <origin xyz="0 -0.0215 -0.04525" rpy="0 0 0" />
      <geometry><box size="0.03 0.003 0.0905" /></geometry>
    </collision>
    <visual name="servo_l_knee">
      <origin xyz="0 0 -0.0905" rpy="0 0 0" />
      <geometry><box size="0.04 0.038 0.02" /></geometry>
      <material name="left_servo"><color rgba="0.08 0.2 0.5 1" /></material>
    </visual>
    <collision name="servo_l_knee">
      <origin xyz="0 0 -0.0905" rpy="0 0 0" />
      <geometry><box size="0.04 0.038 0.02" /></geometry>
    </collision>
  </link>
  <link name="l_shank">
    <inertial>
      <origin xyz="0 0 -0.0625294118" rpy="0 0 0" />
      <mass value="0.102" />
      <inertia ixx="9.89235784e-05" ixy="0" ixz="0" iyy="7.93975784e-05" iyz="0" izz="4.06593333e-05" />
    </inertial>
    <visual name="l_shank_plate_outer">
      <origin xyz="0 0.0215 -0.04525" rpy="0 0 0" />
      <geometry><box size="0.03 0.003 0.0905" /></geometry>
      <material name="left_leg"><color rgba="0.16 0.4 0.85 1" /></material>
    </visual>
    <collision name="l_shank_plate_outer">
      <origin xyz="0 0.0215 -0.04525" rpy="0 0 0" />
      <geometry><box size="0.03 0.003 0.0905" /></geometry>
    </collision>
    <visual name="l_shank_plate_inner">
      <origin xyz="0 -0.0215 -0.04525" rpy="0 0 0" />
      <geometry><box size="0.03 0.003 0.0905" /></geometry>
      <material name="left_leg"><color rgba="0.16 0.4 0.85 1" /></material>
    </visual>
    <collision name="l_shank_plate_inner">
      <origin xyz="0 -0.0215 -0.04525" rpy="0 0 0" />
      <geometry><box size="0.03 0.003 0.0905" /></geometry>
    </collision>
    <visual name="servo_l_ankle_pitch">
      <origin xyz="0 0 -0.0805" rpy="0 0 0" />
      <geometry><box size="0.04 0.038 0.02" /></geometry>
      <material name="left_servo"><color rgba="0.08 0.2 0.5 1" /></material>
    </visual>
    <collision name="servo_l_ankle_pitch">
      <origin xyz="0 0 -0.0805" rpy="0 0 0" />
      <geometry><box size="0.04 0.038 0.02" /></geometry>
    </collision>
  </link>
  <link name="l_ankle_pitch_link">
    <inertial>
      <origin xyz="0 0 -0.012515625" rpy="0 0 0" />
      <mass value="0.064" />
      <inertia ixx="1.09849844e-05" ixy="0" ixz="0" iyy="1.03349844e-05" iyz="0" izz="1.50726667e-05" />
    </inertial>
    <visual name="servo_l_ankle_roll">
      <origin xyz="0 0 -0.01" rpy="0 0 0" />
      <geometry><box size="0.038 0.04 0.02" /></geometry>
      <material name="left_servo"><color rgba="0.08 0.2 0.5 1" /></material>
    </visual>
    <collision name="servo_l_ankle_roll">
      <origin xyz="0 0 -0.01" rpy="0 0 0" />
      <geometry><box size="0.038 0.04 0.02" /></geometry>
    </collision>
    <visual name="l_ankle_bracket">
      <origin xyz="0 0 -0.0215" rpy="0 0 0" />
      <geometry><box size="0.032 0.032 0.003" /></geometry>
      <material name="left_leg"><color rgba="0.16 0.4 0.85 1" /></material>
    </visual>
    <collision name="l_ankle_bracket">
      <origin xyz="0 0 -0.0215" rpy="0 0 0" />
      <geometry><box size="0.032 0.032 0.003" /></geometry>
    </collision>
  </link>
  <link name="l_foot">
    <inertial>
      <origin xyz="0 0 -0.027" rpy="0 0 0" />
      <mass value="0.062" />
      <inertia ixx="1.8786e-05" ixy="0" ixz="0" iyy="2.92485e-05" iyz="0" izz="4.76625e-05" />
    </inertial>
    <visual name="l_foot_plate">
      <origin xyz="0 0 -0.027" rpy="0 0 0" />
      <geometry><box size="0.075 0.06 0.006" /></geometry>
      <material name="left_leg"><color rgba="0.16 0.4 0.85 1" /></material>
    </visual>
    <collision name="l_foot_plate">
      <origin xyz="0 0 -0.027" rpy="0 0 0" />
      <geometry><box size="0.075 0.06 0.006" /></geometry>
    </collision>
  </link>
  <link name="r_hip_yaw_link">
    <inertial>
      <origin xyz="0 0 0.012515625" rpy="0 0 0" />
      <mass value="0.064" />
      <inertia ixx="1.09849844e-05" ixy="0" ixz="0" iyy="1.03349844e-05" iyz="0" izz="1.50726667e-05" />
    </inertial>
    <visual name="r_hip_yaw_bracket">
      <origin xyz="0 0 0.0215" rpy="0 0 0" />
      <geometry><box size="0.032 0.032 0.003" /></geometry>
      <material name="right_leg"><color rgba="0.95 0.52 0.12 1" /></material>
    </visual>
    <collision name="r_hip_yaw_bracket">
      <origin xyz="0 0 0.0215" rpy="0 0 0" />
      <geometry><box size="0.032 0.032 0.003" /></geometry>
    </collision>
    <visual name="servo_r_hip_roll">
      <origin xyz="0 0 0.01" rpy="0 0 0" />
      <geometry><box size="0.038 0.04 0.02" /></geometry>
      <material name="right_servo"><color rgba="0.62 0.3 0.05 1" /></material>
    </visual>
    <collision name="servo_r_hip_roll">
      <origin xyz="0 0 0.01" rpy="0 0 0" />
      <geometry><box size="0.038 0.04 0.02" /></geometry>
    </collision>
  </link>
  <link name="r_hip_roll_link">
    <inertial>
      <origin xyz="0 0 -0.012515625" rpy="0 0 0" />
      <mass value="0.064" />
      <inertia ixx="1.03349844e-05" ixy="0" ixz="0" iyy="1.09849844e-05" iyz="0" izz="1.50726667e-05" />
    </inertial>
    <visual name="servo_r_hip_pitch">
      <origin xyz="0 0 -0.01" rpy="0 0 0" />
      <geometry><box size="0.04 0.038 0.02" /></geometry>
      <material name="right_servo"><color rgba="0.62 0.3 0.05 1" /></material>
    </visual>
    <collision name="servo_r_hip_pitch">
      <origin xyz="0 0 -0.01" rpy="0 0 0" />
      <geometry><box size="0.04 0.038 0.02" /></geometry>
    </collision>
    <visual name="r_hip_pitch_bracket">
      <origin xyz="0 0 -0.0215" rpy="0 0 0" />
      <geometry><box size="0.032 0.032 0.003" /></geometry>
      <material name="right_leg"><color rgba="0.95 0.52 0.12 1" /></material>
    </visual>
    <collision name="r_hip_pitch_bracket">
      <origin xyz="0 0 -0.0215" rpy="0 0 0" />
      <geometry><box size="0.032 0.032 0.003" /></geometry>
    </collision>
  </link>
  <link name="r_thigh">
    <inertial>
      <origin xyz="0 0 -0.0674313725" rpy="0 0 0" />
      <mass value="0.102" />
      <inertia ixx="0.000119443186" ixy="0" ixz="0" iyy="9.99171863e-05" iyz="0" izz="4.06593333e-05" />
    </inertial>
    <visual name="r_thigh_plate_outer">
      <origin xyz="0 -0.0215 -0.04525" rpy="0 0 0" />
      <geometry><box size="0.03 0.003 0.0905" /></geometry>
      <material name="right_leg"><color rgba="0.95 0.52 0.12 1" /></material>
    </visual>
    <collision name="r_thigh_plate_outer">
      <origin xyz="0 -0.0215 -0.04525" rpy="0 0 0" />
      <geometry><box size="0.03 0.003 0.0905" /></geometry>
    </collision>
    <visual name="r_thigh_plate_inner">
      <origin xyz="0 0.0215 -0.04525" rpy="0 0 0" />
      <geometry><box size="0.03 0.003 0.0905" /></geometry>
      <material name="right_leg"><color rgba="0.95 0.52 0.12 1" /></material>
    </visual>
    <collision name="r_thigh_plate_inner">
      <origin xyz="0 0.0215 -0.04525" rpy="0 0 0" />
      <geometry><box size="0.03 0.003 0.0905" /></geometry>
    </collision>
    <visual name="servo_r_knee">
      <origin xyz="0 0 -0.0905" rpy="0 0 0" />
      <geometry><box size="0.04 0.038 0.02" /></geometry>
      <material name="right_servo"><color rgba="0.62 0.3 0.05 1" /></material>
    </visual>
    <collision name="servo_r_knee">
      <origin xyz="0 0 -0.0905" rpy="0 0 0" />
      <geometry><box size="0.04 0.038 0.02" /></geometry>
    </collision>
  </link>
  <link name="r_shank">
    <inertial>
      <origin xyz="0 0 -0.0625294118" rpy="0 0 0" />
      <mass value="0.102" />
      <inertia ixx="9.89235784e-05" ixy="0" ixz="0" iyy="7.93975784e-05" iyz="0" izz="4.06593333e-05" />
    </inertial>
    <visual name="r_shank_plate_outer">
      <origin xyz="0 -0.0215 -0.04525" rpy="0 0 0" />
      <geometry><box size="0.03 0.003 0.0905" /></geometry>
      <material name="right_leg"><color rgba="0.95 0.52 0.12 1" /></material>
    </visual>
    <collision name="r_shank_plate_outer">
      <origin xyz="0 -0.0215 -0.04525" rpy="0 0 0" />
      <geometry><box size="0.03 0.003 0.0905" /></geometry>
    </collision>
    <visual name="r_shank_plate_inner">
      <origin xyz="0 0.0215 -0.04525" rpy="0 0 0" />
      <geometry><box size="0.03 0.003 0.0905" /></geometry>
      <material name="right_leg"><color rgba="0.95 0.52 0.12 1" /></material>
    </visual>
    <collision name="r_shank_plate_inner">
      <origin xyz="0 0.0215 -0.04525" rpy="0 0 0" />
      <geometry><box size="0.03 0.003 0.0905" /></geometry>
    </collision>
    <visual name="servo_r_ankle_pitch">
      <origin xyz="0 0 -0.0805" rpy="0 0 0" />
      <geometry><box size="0.04 0.038 0.02" /></geometry>
      <material name="right_servo"><color rgba="0.62 0.3 0.05 1" /></material>
    </visual>
    <collision name="servo_r_ankle_pitch">
      <origin xyz="0 0 -0.0805" rpy="0 0 0" />
      <geometry><box size="0.04 0.038 0.02" /></geometry>
    </collision>
  </link>
  <link name="r_ankle_pitch_link">
    <inertial>
      <origin xyz="0 0 -0.012515625" rpy="0 0 0" />
      <mass value="0.064" />
      <inertia ixx="1.09849844e-05" ixy="0" ixz="0" iyy="1.03349844e-05" iyz="0" izz="1.50726667e-05" />
    </inertial>
    <visual name="servo_r_ankle_roll">
      <origin xyz="0 0 -0.01" rpy="0 0 0" />
      <geometry><box size="0.038 0.04 0.02" /></geometry>
      <material name="right_servo"><color rgba="0.62 0.3 0.05 1" /></material>
    </visual>
    <collision name="servo_r_ankle_roll">
      <origin xyz="0 0 -0.01" rpy="0 0 0" />
      <geometry><box size="0.038 0.04 0.02" /></geometry>
    </collision>
    <visual name="r_ankle_bracket">
      <origin xyz="0 0 -0.0215" rpy="0 0 0" />
      <geometry><box size="0.032 0.032 0.003" /></geometry>
      <material name="right_leg"><color rgba="0.95 0.52 0.12 1" /></material>
    </visual>
    <collision name="r_ankle_bracket">
      <origin xyz="0 0 -0.0215" rpy="0 0 0" />
      <geometry><box size="0.032 0.032 0.003" /></geometry>
    </collision>
  </link>
  <link name="r_foot">
    <inertial>
      <origin xyz="0 0 -0.027" rpy="0 0 0" />
      <mass value="0.062" />
      <inertia ixx="1.8786e-05" ixy="0" ixz="0" iyy="2.92485e-05" iyz="0" izz="4.76625e-05" />
    </inertial>
    <visual name="r_foot_plate">
      <origin xyz="0 0 -0.027" rpy="0 0 0" />
      <geometry><box size="0.075 0.06 0.006" /></geometry>
      <material name="right_leg"><color rgba="0.95 0.52 0.12 1" /></material>
    </visual>
    <collision name="r_foot_plate">
      <origin xyz="0 0 -0.027" rpy="0 0 0" />
      <geometry><box size="0.075 0.06 0.006" /></geometry>
    </collision>
  </link>
  <joint name="l_hip_yaw" type="revolute">
    <parent link="waist" />
    <child link="l_hip_yaw_link" />
    <origin xyz="0 0.04 -0.062" rpy="0 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-0.6108652381980153" upper="0.6108652381980153" effort="0.932" velocity="11.6" />
  </joint>
  <joint name="l_hip_roll" type="revolute">
    <parent link="l_hip_yaw_link" />
    <child link="l_hip_roll_link" />
    <origin xyz="0 0 0" rpy="0 0 0" />
    <axis xyz="1 0 0" />
    <limit lower="-0.3490658503988659" upper="0.6108652381980153" effort="0.932" velocity="11.6" />
  </joint>
  <joint name="l_hip_pitch" type="revolute">
    <parent link="l_hip_roll_link" />
    <child link="l_thigh" />
    <origin xyz="0 0 0" rpy="0 0 0" />
    <axis xyz="0 1 0" />
    <limit lower="-1.1344640137963142" upper="0.6981317007977318" effort="0.932" velocity="11.6" />
  </joint>
  <joint name="l_knee" type="revolute">
    <parent link="l_thigh" />
    <child link="l_shank" />
    <origin xyz="0 0 -0.0905" rpy="0 0 0" />
    <axis xyz="0 1 0" />
    <limit lower="-0.017453292519943295" upper="2.181661564992912" effort="0.932" velocity="11.6" />
  </joint>
  <joint name="l_ankle_pitch" type="revolute">
    <parent link="l_shank" />
    <child link="l_ankle_pitch_link" />
    <origin xyz="0 0 -0.0905" rpy="0 0 0" />
    <axis xyz="0 1 0" />
    <limit lower="-0.7853981633974483" upper="0.7853981633974483" effort="0.932" velocity="11.6" />
  </joint>
  <joint name="l_ankle_roll" type="revolute">
    <parent link="l_ankle_pitch_link" />
    <child link="l_foot" />
    <origin xyz="0 0 0" rpy="0 0 0" />
    <axis xyz="1 0 0" />
    <limit lower="-0.3490658503988659" upper="0.3490658503988659" effort="0.932" velocity="11.6" />
  </joint>
  <joint name="r_hip_yaw" type="revolute">
    <parent link="waist" />
    <child link="r_hip_yaw_link" />
    <origin xyz="0 -0.04 -0.062" rpy="0 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-0.6108652381980153" upper="0.6108652381980153" effort="0.932" velocity="11.6" />
  </joint>
  <joint name="r_hip_roll" type="revolute">
    <parent link="r_hip_yaw_link" />
    <child link="r_hip_roll_link" />
    <origin xyz="0 0 0" rpy="0 0 0" />
    <axis xyz="1 0 0" />
    <limit lower="-0.6108652381980153" upper="0.3490658503988659" effort="0.932" velocity="11.6" />
  </joint>
  <joint name="r_hip_pitch" type="revolute">
    <parent link="r_hip_roll_link" />
    <child link="r_thigh" />
    <origin xyz="0 0 0" rpy="0 0 0" />
    <axis xyz="0 1 0" />
    <limit lower="-1.1344640137963142" upper="0.6981317007977318" effort="0.932" velocity="11.6" />
  </joint>
  <joint name="r_knee" type="revolute">
    <parent link="r_thigh" />
    <child link="r_shank" />
    <origin xyz="0 0 -0.0905" rpy="0 0 0" />
    <axis xyz="0 1 0" />
    <limit lower="-0.017453292519943295" upper="2.181661564992912" effort="0.932" velocity="11.6" />
  </joint>
  <joint name="r_ankle_pitch" type="revolute">
    <parent link="r_shank" />
    <child link="r_ankle_pitch_link" />
    <origin xyz="0 0 -0.0905" rpy="0 0 0" />
    <axis xyz="0 1 0" />
    <limit lower="-0.7853981633974483" upper="0.7853981633974483" effort="0.932" velocity="11.6" />
  </joint>
  <joint name="r_ankle_roll" type="revolute">
    <parent link="r_ankle_pitch_link" />
    <child link="r_foot" />
    <origin xyz="0 0 0" rpy="0 0 0" />
    <axis xyz="1 0 0" />
    <limit lower="-0.3490658503988659" upper="0.3490658503988659" effort="0.932" velocity="11.6" />
  </joint>
  </robot>