<?xml version='1.0' encoding='utf-8'?>
<robot name="decart_leg">
  <!-- decart-design
schema = 1
name = "decart_leg"

[geometry]
hip_link_length = 0.06  # [m]
thigh_length = 0.29  # [m]
knee_link_length = 0.08  # [m]
ankle_height = 0.05  # [m]
foot_length = 0.22  # [m]
foot_width = 0.09  # [m]
foot_forward_offset = 0.03  # [m]
link_radius = 0.025  # [m]
parallel_bar_offset = 0.04  # [m]

[masses]
hip_yaw_link_mass = 1.0  # [kg]
hip_roll_link_mass = 1.4  # [kg]
hip_link_mass = 2.4  # [kg]
thigh_mass = 0.5  # [kg]
knee_link_mass = 0.35  # [kg]
parallel_bar_mass = 0.08  # [kg]
shin_mass = 0.45  # [kg]
ankle_link_mass = 0.05  # [kg]
foot_mass = 0.55  # [kg]

[joints.hip_yaw]
lower = -0.7  # [rad]
upper = 0.7  # [rad]

[joints.hip_roll]
lower = -0.5  # [rad]
upper = 0.5  # [rad]

[joints.leg_pitch]
lower = -1.6  # [rad]
upper = 1.6  # [rad]

[joints.leg_length]
lower = -1.45  # [rad]
upper = 0.0  # [rad]

[joints.ankle_roll]
lower = -0.6  # [rad]
upper = 0.6  # [rad]

[joints.ankle_pitch]
lower = -1.6  # [rad]
upper = 0.6  # [rad]

[motors.hip_yaw_motor]
effort = 88.0  # [N·m]
velocity = 32.0  # [rad/s]
source = "Unitree G1 hip yaw: 88 N·m, 32 rad/s (g1_29dof_rev_1_0.urdf)"

[motors.hip_roll_motor]
effort = 139.0  # [N·m]
velocity = 20.0  # [rad/s]
source = "Unitree G1 hip roll: 139 N·m, 20 rad/s (g1_29dof_rev_1_0.urdf)"

[motors.leg_pitch_motor]
effort = 88.0  # [N·m]
velocity = 32.0  # [rad/s]
source = "Unitree G1 hip pitch: 88 N·m, 32 rad/s (g1_29dof_rev_1_0.urdf)"

[motors.leg_length_motor]
effort = 139.0  # [N·m]
velocity = 20.0  # [rad/s]
source = "Unitree G1 knee: 139 N·m, 20 rad/s (g1_29dof_rev_1_0.urdf)"

[motors.ankle_motor_a]
effort = 35.0  # [N·m]
velocity = 30.0  # [rad/s]
source = "Unitree G1 ankle: 35 N·m, 30 rad/s (g1_29dof_rev_1_0.urdf)"

[motors.ankle_motor_b]
effort = 35.0  # [N·m]
velocity = 30.0  # [rad/s]
source = "Unitree G1 ankle: 35 N·m, 30 rad/s (g1_29dof_rev_1_0.urdf)"

[rods]
motor_x = -0.02  # [m]
motor_height = 0.04  # [m]
lateral_offset = 0.03  # [m]
thigh_crank_radius = 0.03  # [m]
thigh_front_phase = -0.6632  # [rad]
thigh_rear_phase = -2.234  # [rad]
knee_crank_radius = 0.025  # [m]
knee_front_phase = -0.1041  # [rad]
knee_rear_phase = -1.6749  # [rad]
lever_radius = 0.06  # [m]
foot_x = 0.035103  # [m]
foot_z = -0.019177  # [m]
foot_lateral_offset = 0.03  # [m]
pushrod_length_over_shin = 0.000688  # [m]
ankle_pitch_lower = -1.6  # [rad]
ankle_pitch_upper = 0.6  # [rad]
ankle_roll_limit = 0.6  # [rad]
-->
  <!-- ankle-limits
ankle_roll and ankle_pitch carry the ankle motors' own limits 1:1 (ankle_motor_a 35 N·m, 30 rad/s; ankle_motor_b 35 N·m, 30 rad/s).
The motors drive the ankle through the rods (docs/rods.md): tau_ankle = J^T tau_motor.
Joint-level equivalents at leg_length = 0, ankle_roll = 0, ankle_pitch = 0 rad: pure roll 36.0 N·m, pure pitch 43.9 N·m; pure roll speed 58.3 rad/s, pure pitch speed 47.8 rad/s.
Over the range the rods serve (ankle_roll [-0.6, 0.6], ankle_pitch [-1.6, 0.6] rad, any leg_length): pure roll 27.5 to 46.4 N·m, pure pitch 11.2 to 46.7 N·m.
-->
  <link name="hip_mount">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
    <visual name="pelvis_stub">
      <geometry>
        <box size="0.1 0.1 0.04"/>
      </geometry>
      <origin xyz="0.0 0.0 0.09" rpy="0.0 0.0 0.0"/>
      <material name="housing">
        <color rgba="0.22 0.24 0.28 1.0"/>
      </material>
    </visual>
  </link>
  <link name="hip_yaw_link">
    <inertial>
      <origin xyz="0.0 0.0 0.045" rpy="0.0 0.0 0.0"/>
      <mass value="1.0"/>
      <inertia ixx="0.000714583333" ixy="0.0" ixz="0.0" iyy="0.000714583333" iyz="0.0" izz="0.0010125"/>
    </inertial>
    <visual name="hip_yaw_motor">
      <geometry>
        <cylinder radius="0.045" length="0.05"/>
      </geometry>
      <origin xyz="0.0 0.0 0.045" rpy="0.0 0.0 0.0"/>
      <material name="motor">
        <color rgba="0.1 0.1 0.12 1.0"/>
      </material>
    </visual>
    <collision name="hip_yaw_motor">
      <geometry>
        <cylinder radius="0.045" length="0.05"/>
      </geometry>
      <origin xyz="0.0 0.0 0.045" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="hip_roll_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="1.4"/>
      <inertia ixx="0.001292083333" ixy="0.0" ixz="0.0" iyy="0.001439375" iyz="0.0" izz="0.001147708333"/>
    </inertial>
    <visual name="hip_roll_motor">
      <geometry>
        <cylinder radius="0.045" length="0.06"/>
      </geometry>
      <origin xyz="-0.03 0.0 0.0" rpy="0.0 1.5707963267948966 0.0"/>
      <material name="motor">
        <color rgba="0.1 0.1 0.12 1.0"/>
      </material>
    </visual>
    <visual name="leg_pitch_motor">
      <geometry>
        <cylinder radius="0.05" length="0.05"/>
      </geometry>
      <origin xyz="0.0 0.055 0.0" rpy="1.5707963267948966 0.0 0.0"/>
      <material name="motor">
        <color rgba="0.1 0.1 0.12 1.0"/>
      </material>
    </visual>
    <collision name="hip_roll_motors">
      <geometry>
        <sphere radius="0.06"/>
      </geometry>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="hip_link">
    <inertial>
      <origin xyz="-0.02 0.0 -0.03" rpy="0.0 0.0 0.0"/>
      <mass value="2.4"/>
      <inertia ixx="0.00386" ixy="0.0" ixz="0.0" iyy="0.00488" iyz="0.0" izz="0.00298"/>
    </inertial>
    <visual name="hip_link_housing">
      <geometry>
        <box size="0.1 0.07 0.12"/>
      </geometry>
      <origin xyz="-0.02 0.0 -0.03" rpy="0.0 0.0 0.0"/>
      <material name="housing">
        <color rgba="0.22 0.24 0.28 1.0"/>
      </material>
    </visual>
    <visual name="leg_length_motor">
      <geometry>
        <cylinder radius="0.045" length="0.04"/>
      </geometry>
      <origin xyz="0.0 -0.05 -0.06" rpy="1.5707963267948966 0.0 0.0"/>
      <material name="motor">
        <color rgba="0.1 0.1 0.12 1.0"/>
      </material>
    </visual>
    <collision name="hip_link_housing">
      <geometry>
        <box size="0.1 0.07 0.12"/>
      </geometry>
      <origin xyz="-0.02 0.0 -0.03" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="thigh">
    <inertial>
      <origin xyz="0.0 0.0 -0.145" rpy="0.0 0.0 0.0"/>
      <mass value="0.5"/>
      <inertia ixx="0.003582291667" ixy="0.0" ixz="0.0" iyy="0.003582291667" iyz="0.0" izz="0.00015625"/>
    </inertial>
    <visual name="thigh_body">
      <geometry>
        <cylinder radius="0.025" length="0.29"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.145" rpy="0.0 0.0 0.0"/>
      <material name="thigh">
        <color rgba="0.9 0.45 0.1 1.0"/>
      </material>
    </visual>
    <collision name="thigh_body">
      <geometry>
        <cylinder radius="0.025" length="0.29"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.145" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="knee_link">
    <inertial>
      <origin xyz="-0.02 0.0 -0.04" rpy="0.0 0.0 0.0"/>
      <mass value="0.35"/>
      <inertia ixx="0.000259583333" ixy="0.0" ixz="0.0" iyy="0.000422916667" iyz="0.0" izz="0.000309166667"/>
    </inertial>
    <visual name="knee_plate">
      <geometry>
        <box size="0.09 0.05 0.08"/>
      </geometry>
      <origin xyz="-0.02 0.0 -0.04" rpy="0.0 0.0 0.0"/>
      <material name="knee">
        <color rgba="0.65 0.68 0.72 1.0"/>
      </material>
    </visual>
    <visual name="knee_gear_upper">
      <geometry>
        <cylinder radius="0.04" length="0.015"/>
      </geometry>
      <origin xyz="0.0 0.035 0.0" rpy="1.5707963267948966 0.0 0.0"/>
      <material name="knee">
        <color rgba="0.65 0.68 0.72 1.0"/>
      </material>
    </visual>
    <visual name="knee_gear_lower">
      <geometry>
        <cylinder radius="0.04" length="0.015"/>
      </geometry>
      <origin xyz="0.0 0.035 -0.08" rpy="1.5707963267948966 0.0 0.0"/>
      <material name="knee">
        <color rgba="0.65 0.68 0.72 1.0"/>
      </material>
    </visual>
    <collision name="knee_plate">
      <geometry>
        <box size="0.09 0.05 0.08"/>
      </geometry>
      <origin xyz="-0.02 0.0 -0.04" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="parallel_bar">
    <inertial>
      <origin xyz="0.0 0.0 0.145" rpy="0.0 0.0 0.0"/>
      <mass value="0.08"/>
      <inertia ixx="0.000563791667" ixy="0.0" ixz="0.0" iyy="0.000563791667" iyz="0.0" izz="6.25e-06"/>
    </inertial>
    <visual name="parallel_bar_body">
      <geometry>
        <cylinder radius="0.0125" length="0.29"/>
      </geometry>
      <origin xyz="0.0 0.0 0.145" rpy="0.0 0.0 0.0"/>
      <material name="bar">
        <color rgba="0.85 0.75 0.2 1.0"/>
      </material>
    </visual>
    <collision name="parallel_bar_body">
      <geometry>
        <cylinder radius="0.0125" length="0.29"/>
      </geometry>
      <origin xyz="0.0 0.0 0.145" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="shin">
    <inertial>
      <origin xyz="0.0 0.0 -0.145" rpy="0.0 0.0 0.0"/>
      <mass value="0.45"/>
      <inertia ixx="0.0032240625" ixy="0.0" ixz="0.0" iyy="0.0032240625" iyz="0.0" izz="0.000140625"/>
    </inertial>
    <visual name="shin_body">
      <geometry>
        <cylinder radius="0.025" length="0.29"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.145" rpy="0.0 0.0 0.0"/>
      <material name="shin">
        <color rgba="0.2 0.5 0.85 1.0"/>
      </material>
    </visual>
    <collision name="shin_body">
      <geometry>
        <cylinder radius="0.025" length="0.29"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.145" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="ankle_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="0.05"/>
      <inertia ixx="8e-06" ixy="0.0" ixz="0.0" iyy="8e-06" iyz="0.0" izz="8e-06"/>
    </inertial>
    <visual name="ankle_cross">
      <geometry>
        <sphere radius="0.02"/>
      </geometry>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <material name="knee">
        <color rgba="0.65 0.68 0.72 1.0"/>
      </material>
    </visual>
  </link>
  <link name="foot">
    <inertial>
      <origin xyz="0.03 0.0 -0.025" rpy="0.0 0.0 0.0"/>
      <mass value="0.55"/>
      <inertia ixx="0.000485833333" ixy="0.0" ixz="0.0" iyy="0.002332916667" iyz="0.0" izz="0.002589583333"/>
    </inertial>
    <visual name="foot_body">
      <geometry>
        <box size="0.22 0.09 0.05"/>
      </geometry>
      <origin xyz="0.03 0.0 -0.025" rpy="0.0 0.0 0.0"/>
      <material name="foot">
        <color rgba="0.3 0.3 0.32 1.0"/>
      </material>
    </visual>
    <collision name="foot_body">
      <geometry>
        <box size="0.22 0.09 0.05"/>
      </geometry>
      <origin xyz="0.03 0.0 -0.025" rpy="0.0 0.0 0.0"/>
    </collision>
  </link>
  <link name="hip_pitch_axis">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="ankle">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <link name="sole">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="0.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
  <joint name="hip_yaw" type="revolute">
    <parent link="hip_mount"/>
    <child link="hip_yaw_link"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="88.0" velocity="32.0" lower="-0.7" upper="0.7"/>
  </joint>
  <joint name="hip_roll" type="revolute">
    <parent link="hip_yaw_link"/>
    <child link="hip_roll_link"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit effort="139.0" velocity="20.0" lower="-0.5" upper="0.5"/>
  </joint>
  <joint name="leg_pitch" type="revolute">
    <parent link="hip_roll_link"/>
    <child link="hip_link"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="88.0" velocity="32.0" lower="-1.6" upper="1.6"/>
  </joint>
  <joint name="leg_length" type="revolute">
    <parent link="hip_link"/>
    <child link="thigh"/>
    <origin xyz="0.0 0.0 -0.06" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="139.0" velocity="20.0" lower="-1.45" upper="0.0"/>
  </joint>
  <joint name="knee_upper" type="revolute">
    <parent link="thigh"/>
    <child link="knee_link"/>
    <origin xyz="0.0 0.0 -0.29" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="139.0" velocity="20.0" lower="0.0" upper="1.45"/>
    <mimic joint="leg_length" multiplier="-1.0" offset="0.0"/>
  </joint>
  <joint name="knee_lower" type="revolute">
    <parent link="knee_link"/>
    <child link="shin"/>
    <origin xyz="0.0 0.0 -0.08" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="139.0" velocity="20.0" lower="0.0" upper="1.45"/>
    <mimic joint="leg_length" multiplier="-1.0" offset="0.0"/>
  </joint>
  <joint name="four_bar" type="revolute">
    <parent link="knee_link"/>
    <child link="parallel_bar"/>
    <origin xyz="-0.04 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="139.0" velocity="20.0" lower="-1.45" upper="0.0"/>
    <mimic joint="leg_length" multiplier="1.0" offset="0.0"/>
  </joint>
  <joint name="ankle_roll" type="revolute">
    <parent link="shin"/>
    <child link="ankle_link"/>
    <origin xyz="0.0 0.0 -0.29" rpy="0.0 0.0 0.0"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit effort="35.0" velocity="30.0" lower="-0.6" upper="0.6"/>
  </joint>
  <joint name="ankle_pitch" type="revolute">
    <parent link="ankle_link"/>
    <child link="foot"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="35.0" velocity="30.0" lower="-1.6" upper="0.6"/>
  </joint>
  <joint name="hip_pitch_axis_joint" type="fixed">
    <parent link="hip_roll_link"/>
    <child link="hip_pitch_axis"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="ankle_joint" type="fixed">
    <parent link="foot"/>
    <child link="ankle"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="sole_joint" type="fixed">
    <parent link="foot"/>
    <child link="sole"/>
    <origin xyz="0.0 0.0 -0.05" rpy="0.0 0.0 0.0"/>
  </joint>
  <material name="housing">
    <color rgba="0.22 0.24 0.28 1.0"/>
  </material>
  <material name="motor">
    <color rgba="0.1 0.1 0.12 1.0"/>
  </material>
  <material name="thigh">
    <color rgba="0.9 0.45 0.1 1.0"/>
  </material>
  <material name="knee">
    <color rgba="0.65 0.68 0.72 1.0"/>
  </material>
  <material name="bar">
    <color rgba="0.85 0.75 0.2 1.0"/>
  </material>
  <material name="shin">
    <color rgba="0.2 0.5 0.85 1.0"/>
  </material>
  <material name="foot">
    <color rgba="0.3 0.3 0.32 1.0"/>
  </material>
</robot>
