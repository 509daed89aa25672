<?xml version="1.0"?>
<!-- 6-DoF serial arm for codesign-tui: base yaw, shoulder and elbow pitch, roll-pitch-yaw wrist.
     Zero configuration: arm horizontal along +x (the worst case for gravity). Structure only:
     about 0.96 kg in total, tool point 0.68 m out; actuator masses are added by the co-design.
     Each actuated joint J has a massless link J_actuator fixed to the parent link of J at the
     joint origin (where the stator sits); "payload" marks the tool point.
     Inertials are uniform solids (cylinders), principal axes along the link frame. -->
<robot name="arm6">
  <!-- pedestal: solid cylinder r 0.05 m, h 0.10 m -->
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="2.9167e-04" ixy="0" ixz="0" iyy="2.9167e-04" iyz="0" izz="2.5000e-04"/>
    </inertial>
  </link>
  <link name="base_yaw_actuator">
    <inertial>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <joint name="base_yaw_actuator_joint" type="fixed">
    <parent link="base_link"/>
    <child link="base_yaw_actuator"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
  </joint>
  <joint name="base_yaw" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96" upper="2.96" velocity="3" effort="20"/>
  </joint>
  <!-- shoulder housing: cylinder r 0.04 m, h 0.05 m -->
  <link name="shoulder_link">
    <inertial>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="6.0833e-05" ixy="0" ixz="0" iyy="6.0833e-05" iyz="0" izz="8.0000e-05"/>
    </inertial>
  </link>
  <link name="shoulder_pitch_actuator">
    <inertial>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <joint name="shoulder_pitch_actuator_joint" type="fixed">
    <parent link="shoulder_link"/>
    <child link="shoulder_pitch_actuator"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
  </joint>
  <joint name="shoulder_pitch" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" velocity="3" effort="20"/>
  </joint>
  <!-- upper arm: rod along x, L 0.30 m, r 0.02 m -->
  <link name="upper_arm_link">
    <inertial>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="6.0000e-05" ixy="0" ixz="0" iyy="2.2800e-03" iyz="0" izz="2.2800e-03"/>
    </inertial>
  </link>
  <link name="elbow_pitch_actuator">
    <inertial>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <joint name="elbow_pitch_actuator_joint" type="fixed">
    <parent link="upper_arm_link"/>
    <child link="elbow_pitch_actuator"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="elbow_pitch" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="2.6" velocity="3.5" effort="12"/>
  </joint>
  <!-- forearm: rod along x, L 0.25 m, r 0.018 m -->
  <link name="forearm_link">
    <inertial>
      <origin xyz="0.125 0 0" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="3.2400e-05" ixy="0" ixz="0" iyy="1.0579e-03" iyz="0" izz="1.0579e-03"/>
    </inertial>
  </link>
  <link name="wrist_roll_actuator">
    <inertial>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <joint name="wrist_roll_actuator_joint" type="fixed">
    <parent link="forearm_link"/>
    <child link="wrist_roll_actuator"/>
    <origin xyz="0.25 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="wrist_roll" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_roll_link"/>
    <origin xyz="0.25 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.05" upper="3.05" velocity="5" effort="4"/>
  </joint>
  <!-- wrist body: cylinder along x, L 0.05 m, r 0.02 m -->
  <link name="wrist_roll_link">
    <inertial>
      <origin xyz="0.025 0 0" rpy="0 0 0"/>
      <mass value="0.06"/>
      <inertia ixx="1.2000e-05" ixy="0" ixz="0" iyy="1.8500e-05" iyz="0" izz="1.8500e-05"/>
    </inertial>
  </link>
  <link name="wrist_pitch_actuator">
    <inertial>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <joint name="wrist_pitch_actuator_joint" type="fixed">
    <parent link="wrist_roll_link"/>
    <child link="wrist_pitch_actuator"/>
    <origin xyz="0.05 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="wrist_pitch" type="revolute">
    <parent link="wrist_roll_link"/>
    <child link="wrist_pitch_link"/>
    <origin xyz="0.05 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" velocity="5" effort="4"/>
  </joint>
  <!-- wrist body: cylinder along x, L 0.05 m, r 0.02 m -->
  <link name="wrist_pitch_link">
    <inertial>
      <origin xyz="0.025 0 0" rpy="0 0 0"/>
      <mass value="0.06"/>
      <inertia ixx="1.2000e-05" ixy="0" ixz="0" iyy="1.8500e-05" iyz="0" izz="1.8500e-05"/>
    </inertial>
  </link>
  <link name="wrist_yaw_actuator">
    <inertial>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <joint name="wrist_yaw_actuator_joint" type="fixed">
    <parent link="wrist_pitch_link"/>
    <child link="wrist_yaw_actuator"/>
    <origin xyz="0.05 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="wrist_yaw" type="revolute">
    <parent link="wrist_pitch_link"/>
    <child link="wrist_yaw_link"/>
    <origin xyz="0.05 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.05" upper="3.05" velocity="6" effort="2"/>
  </joint>
  <!-- tool flange: disc along x, L 0.02 m, r 0.025 m -->
  <link name="wrist_yaw_link">
    <inertial>
      <origin xyz="0.01 0 0" rpy="0 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="1.2500e-05" ixy="0" ixz="0" iyy="7.5833e-06" iyz="0" izz="7.5833e-06"/>
    </inertial>
  </link>
  <link name="payload">
    <inertial>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <joint name="payload_joint" type="fixed">
    <parent link="wrist_yaw_link"/>
    <child link="payload"/>
    <origin xyz="0.03 0 0" rpy="0 0 0"/>
  </joint>
</robot>
