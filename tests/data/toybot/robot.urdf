<?xml version="1.0"?>
<!-- A test robot from another project: CamelCase joint names, a root link that is not "waist",
     arms, a continuous head joint, and a package:// mesh. -->
<robot name="toybot">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="1e-05" iyz="0" izz="1e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.08 0.12 0.04"/></geometry>
      <material name="grey"><color rgba="0.6 0.6 0.6 1"/></material>
    </visual>
  </link>
  <link name="LeftHipYawLink">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="1e-05" iyz="0" izz="1e-05"/>
    </inertial>
  </link>
  <link name="LeftHipRollLink">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="1e-05" iyz="0" izz="1e-05"/>
    </inertial>
  </link>
  <link name="LeftThigh">
    <inertial>
      <origin xyz="0 0 -0.055" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="1e-05" iyz="0" izz="1e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.055" rpy="0 0 0"/>
      <geometry><cylinder radius="0.015" length="0.11"/></geometry>
      <material name="c0.2_0.4_0.9_1"><color rgba="0.2 0.4 0.9 1"/></material>
    </visual>
  </link>
  <link name="LeftShank">
    <inertial>
      <origin xyz="0 0 -0.055" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="1e-05" iyz="0" izz="1e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.055" rpy="0 0 0"/>
      <geometry><cylinder radius="0.015" length="0.11"/></geometry>
      <material name="c0.2_0.4_0.9_1"><color rgba="0.2 0.4 0.9 1"/></material>
    </visual>
  </link>
  <link name="LeftAnkleLink">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="1e-05" iyz="0" izz="1e-05"/>
    </inertial>
  </link>
  <link name="LeftFoot">
    <inertial>
      <origin xyz="0 0 -0.035" rpy="0 0 0"/>
      <mass value="0.08"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="1e-05" iyz="0" izz="1e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.035" rpy="0 0 0"/>
      <geometry><box size="0.1 0.06 0.01"/></geometry>
      <material name="footLeft"><color rgba="0.2 0.4 0.9 1"/></material>
    </visual>
  </link>
  <link name="LeftSoleLink"/>
  <link name="LeftArm">
    <inertial>
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <mass value="0.06"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="1e-05" iyz="0" izz="1e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.01" length="0.1"/></geometry>
      <material name="c0.8_0.8_0.8_1"><color rgba="0.8 0.8 0.8 1"/></material>
    </visual>
  </link>
  <joint name="LeftHipYaw" type="revolute">
    <parent link="base_link"/>
    <child link="LeftHipYawLink"/>
    <origin xyz="0 0.045 -0.05" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.7" upper="0.7" effort="2.0" velocity="6.0"/>
  </joint>
  <joint name="LeftHipRoll" type="revolute">
    <parent link="LeftHipYawLink"/>
    <child link="LeftHipRollLink"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="2.0" velocity="6.0"/>
  </joint>
  <joint name="LeftHipPitch" type="revolute">
    <parent link="LeftHipRollLink"/>
    <child link="LeftThigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.0" effort="2.0" velocity="6.0"/>
  </joint>
  <joint name="LeftKnee" type="revolute">
    <parent link="LeftThigh"/>
    <child link="LeftShank"/>
    <origin xyz="0 0 -0.11" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.02" upper="2.2" effort="2.0" velocity="6.0"/>
  </joint>
  <joint name="LeftAnklePitch" type="revolute">
    <parent link="LeftShank"/>
    <child link="LeftAnkleLink"/>
    <origin xyz="0 0 -0.11" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.0" upper="1.0" effort="2.0" velocity="6.0"/>
  </joint>
  <joint name="LeftAnkleRoll" type="revolute">
    <parent link="LeftAnkleLink"/>
    <child link="LeftFoot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.4" upper="0.4" effort="2.0" velocity="6.0"/>
  </joint>
  <joint name="LeftFootSole" type="fixed">
    <parent link="LeftFoot"/>
    <child link="LeftSoleLink"/>
    <origin xyz="0 0 -0.04" rpy="0 0 0"/>
  </joint>
  <joint name="LeftShoulder" type="revolute">
    <parent link="base_link"/>
    <child link="LeftArm"/>
    <origin xyz="0 0.072 0.01" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" effort="2.0" velocity="6.0"/>
  </joint>
  <link name="RightHipYawLink">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="1e-05" iyz="0" izz="1e-05"/>
    </inertial>
  </link>
  <link name="RightHipRollLink">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="1e-05" iyz="0" izz="1e-05"/>
    </inertial>
  </link>
  <link name="RightThigh">
    <inertial>
      <origin xyz="0 0 -0.055" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="1e-05" iyz="0" izz="1e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.055" rpy="0 0 0"/>
      <geometry><cylinder radius="0.015" length="0.11"/></geometry>
      <material name="c0.9_0.5_0.1_1"><color rgba="0.9 0.5 0.1 1"/></material>
    </visual>
  </link>
  <link name="RightShank">
    <inertial>
      <origin xyz="0 0 -0.055" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="1e-05" iyz="0" izz="1e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.055" rpy="0 0 0"/>
      <geometry><cylinder radius="0.015" length="0.11"/></geometry>
      <material name="c0.9_0.5_0.1_1"><color rgba="0.9 0.5 0.1 1"/></material>
    </visual>
  </link>
  <link name="RightAnkleLink">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="1e-05" iyz="0" izz="1e-05"/>
    </inertial>
  </link>
  <link name="RightFoot">
    <inertial>
      <origin xyz="0 0 -0.035" rpy="0 0 0"/>
      <mass value="0.08"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="1e-05" iyz="0" izz="1e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.035" rpy="0 0 0"/>
      <geometry><box size="0.1 0.06 0.01"/></geometry>
      <material name="footRight"><color rgba="0.9 0.5 0.1 1"/></material>
    </visual>
  </link>
  <link name="RightSoleLink"/>
  <link name="RightArm">
    <inertial>
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <mass value="0.06"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="1e-05" iyz="0" izz="1e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.01" length="0.1"/></geometry>
      <material name="c0.8_0.8_0.8_1"><color rgba="0.8 0.8 0.8 1"/></material>
    </visual>
  </link>
  <joint name="RightHipYaw" type="revolute">
    <parent link="base_link"/>
    <child link="RightHipYawLink"/>
    <origin xyz="0 -0.045 -0.05" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.7" upper="0.7" effort="2.0" velocity="6.0"/>
  </joint>
  <joint name="RightHipRoll" type="revolute">
    <parent link="RightHipYawLink"/>
    <child link="RightHipRollLink"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="2.0" velocity="6.0"/>
  </joint>
  <joint name="RightHipPitch" type="revolute">
    <parent link="RightHipRollLink"/>
    <child link="RightThigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.0" effort="2.0" velocity="6.0"/>
  </joint>
  <joint name="RightKnee" type="revolute">
    <parent link="RightThigh"/>
    <child link="RightShank"/>
    <origin xyz="0 0 -0.11" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.02" upper="2.2" effort="2.0" velocity="6.0"/>
  </joint>
  <joint name="RightAnklePitch" type="revolute">
    <parent link="RightShank"/>
    <child link="RightAnkleLink"/>
    <origin xyz="0 0 -0.11" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.0" upper="1.0" effort="2.0" velocity="6.0"/>
  </joint>
  <joint name="RightAnkleRoll" type="revolute">
    <parent link="RightAnkleLink"/>
    <child link="RightFoot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.4" upper="0.4" effort="2.0" velocity="6.0"/>
  </joint>
  <joint name="RightFootSole" type="fixed">
    <parent link="RightFoot"/>
    <child link="RightSoleLink"/>
    <origin xyz="0 0 -0.04" rpy="0 0 0"/>
  </joint>
  <joint name="RightShoulder" type="revolute">
    <parent link="base_link"/>
    <child link="RightArm"/>
    <origin xyz="0 -0.072 0.01" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" effort="2.0" velocity="6.0"/>
  </joint>
  <link name="Head">
    <inertial>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="1e-05" iyz="0" izz="1e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://toybot/meshes/head.obj"/></geometry>
    </visual>
  </link>
  <joint name="HeadSpin" type="continuous">
    <parent link="base_link"/>
    <child link="Head"/>
    <origin xyz="0 0 0.02" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="1.0" velocity="6.0"/>
  </joint>
</robot>
