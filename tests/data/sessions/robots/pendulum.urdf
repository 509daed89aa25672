<?xml version="1.0"?>
<!-- A one-joint pendulum: only here so session files can name a URDF by relative path. -->
<robot name="pendulum">
  <link name="base_link"/>
  <link name="rod">
    <inertial>
      <origin xyz="0 0 -0.25"/>
      <mass value="0.5"/>
      <inertia ixx="0.0104" ixy="0" ixz="0" iyy="0.0104" iyz="0" izz="0.0001"/>
    </inertial>
  </link>
  <joint name="swing" type="revolute">
    <parent link="base_link"/>
    <child link="rod"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.0" upper="3.0" effort="10" velocity="10"/>
  </joint>
  <link name="payload"/>
  <joint name="payload_joint" type="fixed">
    <parent link="rod"/>
    <child link="payload"/>
    <origin xyz="0 0 -0.5"/>
  </joint>
</robot>
