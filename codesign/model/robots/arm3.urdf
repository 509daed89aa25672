<?xml version="1.0"?>
<!--
  arm3: the 3-DoF study arm of Roozing et al. (base yaw, shoulder pitch, elbow pitch).
  Structure without actuators: 0.62 kg (turret 0.12 kg, upper arm 0.30 kg, forearm 0.20 kg).
  Upper arm 0.30 m, forearm 0.25 m; at q = 0 the arm points straight up.
  Link inertias are thin-walled tubes/boxes about their centres of mass.
  For each actuated joint J, a massless link `J_actuator` fixed to J's parent link at J's origin
  marks where the motor's stator (and so its mass) sits; `payload` marks the tool end.
-->
<robot name="arm3">
  <link name="base_link"/>

  <link name="turret">
    <inertial>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <mass value="0.12"/>
      <inertia ixx="1.0e-4" ixy="0" ixz="0" iyy="1.0e-4" iyz="0" izz="6.0e-5"/>
    </inertial>
  </link>
  <joint name="base_yaw" type="revolute">
    <parent link="base_link"/>
    <child link="turret"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5708" upper="1.5708" velocity="10.0" effort="60.0"/>
  </joint>

  <link name="upper_arm">
    <inertial>
      <origin xyz="0 0 0.15" rpy="0 0 0"/>
      <mass value="0.30"/>
      <inertia ixx="2.4e-3" ixy="0" ixz="0" iyy="2.4e-3" iyz="0" izz="1.5e-4"/>
    </inertial>
  </link>
  <joint name="shoulder_pitch" type="revolute">
    <parent link="turret"/>
    <child link="upper_arm"/>
    <origin xyz="0 0 0.08" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.2" upper="1.2" velocity="10.0" effort="60.0"/>
  </joint>

  <link name="forearm">
    <inertial>
      <origin xyz="0 0 0.125" rpy="0 0 0"/>
      <mass value="0.20"/>
      <inertia ixx="1.1e-3" ixy="0" ixz="0" iyy="1.1e-3" iyz="0" izz="6.0e-5"/>
    </inertial>
  </link>
  <joint name="elbow_pitch" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0 0 0.30" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" velocity="12.0" effort="40.0"/>
  </joint>

  <link name="base_yaw_actuator">
    <inertial><mass value="0"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>
  </link>
  <joint name="base_yaw_actuator_joint" type="fixed">
    <parent link="base_link"/>
    <child link="base_yaw_actuator"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
  </joint>
  <link name="shoulder_pitch_actuator">
    <inertial><mass value="0"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>
  </link>
  <joint name="shoulder_pitch_actuator_joint" type="fixed">
    <parent link="turret"/>
    <child link="shoulder_pitch_actuator"/>
    <origin xyz="0 0 0.08" rpy="0 0 0"/>
  </joint>
  <link name="elbow_pitch_actuator">
    <inertial><mass value="0"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>
  </link>
  <joint name="elbow_pitch_actuator_joint" type="fixed">
    <parent link="upper_arm"/>
    <child link="elbow_pitch_actuator"/>
    <origin xyz="0 0 0.30" rpy="0 0 0"/>
  </joint>
  <link name="payload">
    <inertial><mass value="0"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>
  </link>
  <joint name="payload_joint" type="fixed">
    <parent link="forearm"/>
    <child link="payload"/>
    <origin xyz="0 0 0.25" rpy="0 0 0"/>
  </joint>
</robot>
