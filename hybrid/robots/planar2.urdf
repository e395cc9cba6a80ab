<?xml version="1.0"?>
<!-- A planar two-link arm in the vertical x-z plane (joints about y, gravity along -z), for the
     fast tests of hybrid.arm. Uniform slender links: link1 0.5 m / 2.0 kg, link2 0.4 m / 1.0 kg;
     the end effector "ee" is the tip of link2. Inertias about the centres of mass:
     I_yy = I_zz = m l^2 / 12 + I_xx with a small I_xx, so that the inertias are physical
     (triangle inequality). -->
<robot name="planar2">
  <link name="base"/>
  <link name="link1">
    <inertial>
      <origin xyz="0.25 0 0" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.0426666666666667" iyz="0" izz="0.0426666666666667"/>
    </inertial>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0.2 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.0138333333333333" iyz="0" izz="0.0138333333333333"/>
    </inertial>
  </link>
  <link name="ee"/>
  <joint name="joint1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="1000" velocity="10"/>
  </joint>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="1000" velocity="10"/>
  </joint>
  <joint name="ee_joint" type="fixed">
    <parent link="link2"/>
    <child link="ee"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
  </joint>
</robot>
