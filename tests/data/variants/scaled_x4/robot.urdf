<?xml version='1.0' encoding='utf-8'?>
<robot name="scaled_x4">
  <link name="waist">
    <inertial>
      <origin xyz="0.0 0.0 0.0221818182" rpy="0 0 0" />
      <mass value="30.976" />
      <inertia ixx="0.626028459008" ixy="0.0" ixz="0.0" iyy="0.288304724992" iyz="0.0" izz="0.632853332992" />
    </inertial>
    <visual name="pelvis_plate">
      <origin xyz="0.0 0.0 0.0" rpy="0 0 0" />
      <geometry><box size="0.24 0.44 0.016" /></geometry>
      <material name="body"><color rgba="0.62 0.63 0.66 1" /></material>
    </visual>
    <collision name="pelvis_plate">
      <origin xyz="0.0 0.0 0.0" rpy="0 0 0" />
      <geometry><box size="0.24 0.44 0.016" /></geometry>
    </collision>
    <visual name="servo_board_battery">
      <origin xyz="0.0 0.0 0.064" rpy="0 0 0" />
      <geometry><box size="0.26 0.38 0.112" /></geometry>
      <material name="electronics"><color rgba="0.15 0.48 0.3 1" /></material>
    </visual>
    <collision name="servo_board_battery">
      <origin xyz="0.0 0.0 0.064" rpy="0 0 0" />
      <geometry><box size="0.26 0.38 0.112" /></geometry>
    </collision>
    <visual name="servo_l_hip_yaw">
      <origin xyz="0.0 0.16 -0.084" rpy="0 0 0" />
      <geometry><box size="0.16 0.08 0.152" /></geometry>
      <material name="left_servo"><color rgba="0.08 0.2 0.5 1" /></material>
    </visual>
    <collision name="servo_l_hip_yaw">
      <origin xyz="0.0 0.16 -0.084" rpy="0 0 0" />
      <geometry><box size="0.16 0.08 0.152" /></geometry>
    </collision>
    <visual name="servo_r_hip_yaw">
      <origin xyz="0.0 -0.16 -0.084" rpy="0 0 0" />
      <geometry><box size="0.16 0.08 0.152" /></geometry>
      <material name="right_servo"><color rgba="0.62 0.3 0.05 1" /></material>
    </visual>
    <collision name="servo_r_hip_yaw">
      <origin xyz="0.0 -0.16 -0.084" rpy="0 0 0" />
      <geometry><box size="0.16 0.08 0.152" /></geometry>
    </collision>
  </link>
  <link name="l_hip_yaw_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0500625" rpy="0 0 0" />
      <mass value="4.096" />
      <inertia ixx="0.0112486240256" ixy="0.0" ixz="0.0" iyy="0.0105830240256" iyz="0.0" izz="0.0154344107008" />
    </inertial>
    <visual name="l_hip_yaw_bracket">
      <origin xyz="0.0 0.0 0.086" rpy="0 0 0" />
      <geometry><box size="0.128 0.128 0.012" /></geometry>
      <material name="left_leg"><color rgba="0.16 0.4 0.85 1" /></material>
    </visual>
    <collision name="l_hip_yaw_bracket">
      <origin xyz="0.0 0.0 0.086" rpy="0 0 0" />
      <geometry><box size="0.128 0.128 0.012" /></geometry>
    </collision>
    <visual name="servo_l_hip_roll">
      <origin xyz="0.0 0.0 0.04" rpy="0 0 0" />
      <geometry><box size="0.152 0.16 0.08" /></geometry>
      <material name="left_servo"><color rgba="0.08 0.2 0.5 1" /></material>
    </visual>
    <collision name="servo_l_hip_roll">
      <origin xyz="0.0 0.0 0.04" rpy="0 0 0" />
      <geometry><box size="0.152 0.16 0.08" /></geometry>
    </collision>
  </link>
  <link name="l_hip_roll_link">
    <inertial>
      <origin xyz="0.0 0.0 -0.0500625" rpy="0 0 0" />
      <mass value="4.096" />
      <inertia ixx="0.0105830240256" ixy="0.0" ixz="0.0" iyy="0.0112486240256" iyz="0.0" izz="0.0154344107008" />
    </inertial>
    <visual name="servo_l_hip_pitch">
      <origin xyz="0.0 0.0 -0.04" rpy="0 0 0" />
      <geometry><box size="0.16 0.152 0.08" /></geometry>
      <material name="left_servo"><color rgba="0.08 0.2 0.5 1" /></material>
    </visual>
    <collision name="servo_l_hip_pitch">
      <origin xyz="0.0 0.0 -0.04" rpy="0 0 0" />
      <geometry><box size="0.16 0.152 0.08" /></geometry>
    </collision>
    <visual name="l_hip_pitch_bracket">
      <origin xyz="0.0 0.0 -0.086" rpy="0 0 0" />
      <geometry><box size="0.128 0.128 0.012" /></geometry>
      <material name="left_leg"><color rgba="0.16 0.4 0.85 1" /></material>
    </visual>
    <collision name="l_hip_pitch_bracket">
      <origin xyz="0.0 0.0 -0.086" rpy="0 0 0" />
      <geometry><box size="0.128 0.128 0.012" /></geometry>
    </collision>
  </link>
  <link name="l_thigh">
    <inertial>
      <origin xyz="0.0 0.0 -0.26972549" rpy="0 0 0" />
      <mass value="6.528" />
      <inertia ixx="0.122309822464" ixy="0.0" ixz="0.0" iyy="0.1023151987712" iyz="0.0" izz="0.0416351572992" />
    </inertial>
    <visual name="l_thigh_plate_outer">
      <origin xyz="0.0 0.086 -0.181" rpy="0 0 0" />
      <geometry><box size="0.12 0.012 0.362" /></geometry>
      <material name="left_leg"><color rgba="0.16 0.4 0.85 1" /></material>
    </visual>
    <collision name="l_thigh_plate_outer">
      <origin xyz="0.0 0.086 -0.181" rpy="0 0 0" />
      <geometry><box size="0.12 0.012 0.362" /></geometry>
    </collision>
    <visual name="l_thigh_plate_inner">
      <origin xyz="0.0 -0.086 -0.181" rpy="0 0 0" />
      <geometry><box size="0.12 0.012 0.362" /></geometry>
      <material name="left_leg"><color rgba="0.16 0.4 0.85 1" /></material>
    </visual>
    <collision name="l_thigh_plate_inner">
      <origin xyz="0.0 -0.086 -0.181" rpy="0 0 0" />
      <geometry><box size="0.12 0.012 0.362" /></geometry>
    </collision>
    <visual name="servo_l_knee">
      <origin xyz="0.0 0.0 -0.362" rpy="0 0 0" />
      <geometry><box size="0.16 0.152 0.08" /></geometry>
      <material name="left_servo"><color rgba="0.08 0.2 0.5 1" /></material>
    </visual>
    <collision name="servo_l_knee">
      <origin xyz="0.0 0.0 -0.362" rpy="0 0 0" />
      <geometry><box size="0.16 0.152 0.08" /></geometry>
    </collision>
  </link>
  <link name="l_shank">
    <inertial>
      <origin xyz="0.0 0.0 -0.2501176472" rpy="0 0 0" />
      <mass value="6.528" />
      <inertia ixx="0.1012977442816" ixy="0.0" ixz="0.0" iyy="0.0813031202816" iyz="0.0" izz="0.0416351572992" />
    </inertial>
    <visual name="l_shank_plate_outer">
      <origin xyz="0.0 0.086 -0.181" rpy="0 0 0" />
      <geometry><box size="0.12 0.012 0.362" /></geometry>
      <material name="left_leg"><color rgba="0.16 0.4 0.85 1" /></material>
    </visual>
    <collision name="l_shank_plate_outer">
      <origin xyz="0.0 0.086 -0.181" rpy="0 0 0" />
      <geometry><box size="0.12 0.012 0.362" /></geometry>
    </collision>
    <visual name="l_shank_plate_inner">
      <origin xyz="0.0 -0.086 -0.181" rpy="0 0 0" />
      <geometry><box size="0.12 0.012 0.362" /></geometry>
      <material name="left_leg"><color rgba="0.16 0.4 0.85 1" /></material>
    </visual>
    <collision name="l_shank_plate_inner">
      <origin xyz="0.0 -0.086 -0.181" rpy="0 0 0" />
      <geometry><box size="0.12 0.012 0.362" /></geometry>
    </collision>
    <visual name="servo_l_ankle_pitch">
      <origin xyz="0.0 0.0 -0.322" rpy="0 0 0" />
      <geometry><box size="0.16 0.152 0.08" /></geometry>
      <material name="left_servo"><color rgba="0.08 0.2 0.5 1" /></material>
    </visual>
    <collision name="servo_l_ankle_pitch">
      <origin xyz="0.0 0.0 -0.322" rpy="0 0 0" />
      <geometry><box size="0.16 0.152 0.08" /></geometry>
    </collision>
  </link>
  <link name="l_ankle_pitch_link">
    <inertial>
      <origin xyz="0.0 0.0 -0.0500625" rpy="0 0 0" />
      <mass value="4.096" />
      <inertia ixx="0.0112486240256" ixy="0.0" ixz="0.0" iyy="0.0105830240256" iyz="0.0" izz="0.0154344107008" />
    </inertial>
    <visual name="servo_l_ankle_roll">
      <origin xyz="0.0 0.0 -0.04" rpy="0 0 0" />
      <geometry><box size="0.152 0.16 0.08" /></geometry>
      <material name="left_servo"><color rgba="0.08 0.2 0.5 1" /></material>
    </visual>
    <collision name="servo_l_ankle_roll">
      <origin xyz="0.0 0.0 -0.04" rpy="0 0 0" />
      <geometry><box size="0.152 0.16 0.08" /></geometry>
    </collision>
    <visual name="l_ankle_bracket">
      <origin xyz="0.0 0.0 -0.086" rpy="0 0 0" />
      <geometry><box size="0.128 0.128 0.012" /></geometry>
      <material name="left_leg"><color rgba="0.16 0.4 0.85 1" /></material>
    </visual>
    <collision name="l_ankle_bracket">
      <origin xyz="0.0 0.0 -0.086" rpy="0 0 0" />
      <geometry><box size="0.128 0.128 0.012" /></geometry>
    </collision>
  </link>
  <link name="l_foot">
    <inertial>
      <origin xyz="0.0 0.0 -0.108" rpy="0 0 0" />
      <mass value="3.968" />
      <inertia ixx="0.019236864" ixy="0.0" ixz="0.0" iyy="0.029950464" iyz="0.0" izz="0.0488064" />
    </inertial>
    <visual name="l_foot_plate">
      <origin xyz="0.0 0.0 -0.108" rpy="0 0 0" />
      <geometry><box size="0.3 0.24 0.024" /></geometry>
      <material name="left_leg"><color rgba="0.16 0.4 0.85 1" /></material>
    </visual>
    <collision name="l_foot_plate">
      <origin xyz="0.0 0.0 -0.108" rpy="0 0 0" />
      <geometry><box size="0.3 0.24 0.024" /></geometry>
    </collision>
  </link>
  <link name="r_hip_yaw_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0500625" rpy="0 0 0" />
      <mass value="4.096" />
      <inertia ixx="0.0112486240256" ixy="0.0" ixz="0.0" iyy="0.0105830240256" iyz="0.0" izz="0.0154344107008" />
    </inertial>
    <visual name="r_hip_yaw_bracket">
      <origin xyz="0.0 0.0 0.086" rpy="0 0 0" />
      <geometry><box size="0.128 0.128 0.012" /></geometry>
      <material name="right_leg"><color rgba="0.95 0.52 0.12 1" /></material>
    </visual>
    <collision name="r_hip_yaw_bracket">
      <origin xyz="0.0 0.0 0.086" rpy="0 0 0" />
      <geometry><box size="0.128 0.128 0.012" /></geometry>
    </collision>
    <visual name="servo_r_hip_roll">
      <origin xyz="0.0 0.0 0.04" rpy="0 0 0" />
      <geometry><box size="0.152 0.16 0.08" /></geometry>
      <material name="right_servo"><color rgba="0.62 0.3 0.05 1" /></material>
    </visual>
    <collision name="servo_r_hip_roll">
      <origin xyz="0.0 0.0 0.04" rpy="0 0 0" />
      <geometry><box size="0.152 0.16 0.08" /></geometry>
    </collision>
  </link>
  <link name="r_hip_roll_link">
    <inertial>
      <origin xyz="0.0 0.0 -0.0500625" rpy="0 0 0" />
      <mass value="4.096" />
      <inertia ixx="0.0105830240256" ixy="0.0" ixz="0.0" iyy="0.0112486240256" iyz="0.0" izz="0.0154344107008" />
    </inertial>
    <visual name="servo_r_hip_pitch">
      <origin xyz="0.0 0.0 -0.04" rpy="0 0 0" />
      <geometry><box size="0.16 0.152 0.08" /></geometry>
      <material name="right_servo"><color rgba="0.62 0.3 0.05 1" /></material>
    </visual>
    <collision name="servo_r_hip_pitch">
      <origin xyz="0.0 0.0 -0.04" rpy="0 0 0" />
      <geometry><box size="0.16 0.152 0.08" /></geometry>
    </collision>
    <visual name="r_hip_pitch_bracket">
      <origin xyz="0.0 0.0 -0.086" rpy="0 0 0" />
      <geometry><box size="0.128 0.128 0.012" /></geometry>
      <material name="right_leg"><color rgba="0.95 0.52 0.12 1" /></material>
    </visual>
    <collision name="r_hip_pitch_bracket">
      <origin xyz="0.0 0.0 -0.086" rpy="0 0 0" />
      <geometry><box size="0.128 0.128 0.012" /></geometry>
    </collision>
  </link>
  <link name="r_thigh">
    <inertial>
      <origin xyz="0.0 0.0 -0.26972549" rpy="0 0 0" />
      <mass value="6.528" />
      <inertia ixx="0.122309822464" ixy="0.0" ixz="0.0" iyy="0.1023151987712" iyz="0.0" izz="0.0416351572992" />
    </inertial>
    <visual name="r_thigh_plate_outer">
      <origin xyz="0.0 -0.086 -0.181" rpy="0 0 0" />
      <geometry><box size="0.12 0.012 0.362" /></geometry>
      <material name="right_leg"><color rgba="0.95 0.52 0.12 1" /></material>
    </visual>
    <collision name="r_thigh_plate_outer">
      <origin xyz="0.0 -0.086 -0.181" rpy="0 0 0" />
      <geometry><box size="0.12 0.012 0.362" /></geometry>
    </collision>
    <visual name="r_thigh_plate_inner">
      <origin xyz="0.0 0.086 -0.181" rpy="0 0 0" />
      <geometry><box size="0.12 0.012 0.362" /></geometry>
      <material name="right_leg"><color rgba="0.95 0.52 0.12 1" /></material>
    </visual>
    <collision name="r_thigh_plate_inner">
      <origin xyz="0.0 0.086 -0.181" rpy="0 0 0" />
      <geometry><box size="0.12 0.012 0.362" /></geometry>
    </collision>
    <visual name="servo_r_knee">
      <origin xyz="0.0 0.0 -0.362" rpy="0 0 0" />
      <geometry><box size="0.16 0.152 0.08" /></geometry>
      <material name="right_servo"><color rgba="0.62 0.3 0.05 1" /></material>
    </visual>
    <collision name="servo_r_knee">
      <origin xyz="0.0 0.0 -0.362" rpy="0 0 0" />
      <geometry><box size="0.16 0.152 0.08" /></geometry>
    </collision>
  </link>
  <link name="r_shank">
    <inertial>
      <origin xyz="0.0 0.0 -0.2501176472" rpy="0 0 0" />
      <mass value="6.528" />
      <inertia ixx="0.1012977442816" ixy="0.0" ixz="0.0" iyy="0.0813031202816" iyz="0.0" izz="0.0416351572992" />
    </inertial>
    <visual name="r_shank_plate_outer">
      <origin xyz="0.0 -0.086 -0.181" rpy="0 0 0" />
      <geometry><box size="0.12 0.012 0.362" /></geometry>
      <material name="right_leg"><color rgba="0.95 0.52 0.12 1" /></material>
    </visual>
    <collision name="r_shank_plate_outer">
      <origin xyz="0.0 -0.086 -0.181" rpy="0 0 0" />
      <geometry><box size="0.12 0.012 0.362" /></geometry>
    </collision>
    <visual name="r_shank_plate_inner">
      <origin xyz="0.0 0.086 -0.181" rpy="0 0 0" />
      <geometry><box size="0.12 0.012 0.362" /></geometry>
      <material name="right_leg"><color rgba="0.95 0.52 0.12 1" /></material>
    </visual>
    <collision name="r_shank_plate_inner">
      <origin xyz="0.0 0.086 -0.181" rpy="0 0 0" />
      <geometry><box size="0.12 0.012 0.362" /></geometry>
    </collision>
    <visual name="servo_r_ankle_pitch">
      <origin xyz="0.0 0.0 -0.322" rpy="0 0 0" />
      <geometry><box size="0.16 0.152 0.08" /></geometry>
      <material name="right_servo"><color rgba="0.62 0.3 0.05 1" /></material>
    </visual>
    <collision name="servo_r_ankle_pitch">
      <origin xyz="0.0 0.0 -0.322" rpy="0 0 0" />
      <geometry><box size="0.16 0.152 0.08" /></geometry>
    </collision>
  </link>
  <link name="r_ankle_pitch_link">
    <inertial>
      <origin xyz="0.0 0.0 -0.0500625" rpy="0 0 0" />
      <mass value="4.096" />
      <inertia ixx="0.0112486240256" ixy="0.0" ixz="0.0" iyy="0.0105830240256" iyz="0.0" izz="0.0154344107008" />
    </inertial>
    <visual name="servo_r_ankle_roll">
      <origin xyz="0.0 0.0 -0.04" rpy="0 0 0" />
      <geometry><box size="0.152 0.16 0.08" /></geometry>
      <material name="right_servo"><color rgba="0.62 0.3 0.05 1" /></material>
    </visual>
    <collision name="servo_r_ankle_roll">
      <origin xyz="0.0 0.0 -0.04" rpy="0 0 0" />
      <geometry><box size="0.152 0.16 0.08" /></geometry>
    </collision>
    <visual name="r_ankle_bracket">
      <origin xyz="0.0 0.0 -0.086" rpy="0 0 0" />
      <geometry><box size="0.128 0.128 0.012" /></geometry>
      <material name="right_leg"><color rgba="0.95 0.52 0.12 1" /></material>
    </visual>
    <collision name="r_ankle_bracket">
      <origin xyz="0.0 0.0 -0.086" rpy="0 0 0" />
      <geometry><box size="0.128 0.128 0.012" /></geometry>
    </collision>
  </link>
  <link name="r_foot">
    <inertial>
      <origin xyz="0.0 0.0 -0.108" rpy="0 0 0" />
      <mass value="3.968" />
      <inertia ixx="0.019236864" ixy="0.0" ixz="0.0" iyy="0.029950464" iyz="0.0" izz="0.0488064" />
    </inertial>
    <visual name="r_foot_plate">
      <origin xyz="0.0 0.0 -0.108" rpy="0 0 0" />
      <geometry><box size="0.3 0.24 0.024" /></geometry>
      <material name="right_leg"><color rgba="0.95 0.52 0.12 1" /></material>
    </visual>
    <collision name="r_foot_plate">
      <origin xyz="0.0 0.0 -0.108" rpy="0 0 0" />
      <geometry><box size="0.3 0.24 0.024" /></geometry>
    </collision>
  </link>
  <joint name="l_hip_yaw" type="revolute">
    <parent link="waist" />
    <child link="l_hip_yaw_link" />
    <origin xyz="0.0 0.16 -0.248" rpy="0 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-0.6108652381980153" upper="0.6108652381980153" effort="238.592" velocity="11.6" />
  </joint>
  <joint name="l_hip_roll" type="revolute">
    <parent link="l_hip_yaw_link" />
    <child link="l_hip_roll_link" />
    <origin xyz="0.0 0.0 0.0" rpy="0 0 0" />
    <axis xyz="1 0 0" />
    <limit lower="-0.3490658503988659" upper="0.6108652381980153" effort="238.592" velocity="11.6" />
  </joint>
  <joint name="l_hip_pitch" type="revolute">
    <parent link="l_hip_roll_link" />
    <child link="l_thigh" />
    <origin xyz="0.0 0.0 0.0" rpy="0 0 0" />
    <axis xyz="0 1 0" />
    <limit lower="-1.1344640137963142" upper="0.6981317007977318" effort="238.592" velocity="11.6" />
  </joint>
  <joint name="l_knee" type="revolute">
    <parent link="l_thigh" />
    <child link="l_shank" />
    <origin xyz="0.0 0.0 -0.362" rpy="0 0 0" />
    <axis xyz="0 1 0" />
    <limit lower="-0.017453292519943295" upper="2.181661564992912" effort="238.592" velocity="11.6" />
  </joint>
  <joint name="l_ankle_pitch" type="revolute">
    <parent link="l_shank" />
    <child link="l_ankle_pitch_link" />
    <origin xyz="0.0 0.0 -0.362" rpy="0 0 0" />
    <axis xyz="0 1 0" />
    <limit lower="-0.7853981633974483" upper="0.7853981633974483" effort="238.592" velocity="11.6" />
  </joint>
  <joint name="l_ankle_roll" type="revolute">
    <parent link="l_ankle_pitch_link" />
    <child link="l_foot" />
    <origin xyz="0.0 0.0 0.0" rpy="0 0 0" />
    <axis xyz="1 0 0" />
    <limit lower="-0.3490658503988659" upper="0.3490658503988659" effort="238.592" velocity="11.6" />
  </joint>
  <joint name="r_hip_yaw" type="revolute">
    <parent link="waist" />
    <child link="r_hip_yaw_link" />
    <origin xyz="0.0 -0.16 -0.248" rpy="0 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-0.6108652381980153" upper="0.6108652381980153" effort="238.592" velocity="11.6" />
  </joint>
  <joint name="r_hip_roll" type="revolute">
    <parent link="r_hip_yaw_link" />
    <child link="r_hip_roll_link" />
    <origin xyz="0.0 0.0 0.0" rpy="0 0 0" />
    <axis xyz="1 0 0" />
    <limit lower="-0.6108652381980153" upper="0.3490658503988659" effort="238.592" velocity="11.6" />
  </joint>
  <joint name="r_hip_pitch" type="revolute">
    <parent link="r_hip_roll_link" />
    <child link="r_thigh" />
    <origin xyz="0.0 0.0 0.0" rpy="0 0 0" />
    <axis xyz="0 1 0" />
    <limit lower="-1.1344640137963142" upper="0.6981317007977318" effort="238.592" velocity="11.6" />
  </joint>
  <joint name="r_knee" type="revolute">
    <parent link="r_thigh" />
    <child link="r_shank" />
    <origin xyz="0.0 0.0 -0.362" rpy="0 0 0" />
    <axis xyz="0 1 0" />
    <limit lower="-0.017453292519943295" upper="2.181661564992912" effort="238.592" velocity="11.6" />
  </joint>
  <joint name="r_ankle_pitch" type="revolute">
    <parent link="r_shank" />
    <child link="r_ankle_pitch_link" />
    <origin xyz="0.0 0.0 -0.362" rpy="0 0 0" />
    <axis xyz="0 1 0" />
    <limit lower="-0.7853981633974483" upper="0.7853981633974483" effort="238.592" velocity="11.6" />
  </joint>
  <joint name="r_ankle_roll" type="revolute">
    <parent link="r_ankle_pitch_link" />
    <child link="r_foot" />
    <origin xyz="0.0 0.0 0.0" rpy="0 0 0" />
    <axis xyz="1 0 0" />
    <limit lower="-0.3490658503988659" upper="0.3490658503988659" effort="238.592" velocity="11.6" />
  </joint>
  </robot>