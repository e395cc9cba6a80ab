<?xml version="1.0"?>
<!-- The robot of examples/template_own_robot.toml: a planar three-link arm in the vertical x-z
     plane (joints about y, gravity along -z) with a one-finger gripper that the scenario locks.
     Uniform slender links: link1 0.40 m / 2.0 kg, link2 0.35 m / 1.5 kg, link3 0.15 m / 0.5 kg;
     inertias about the centres of mass I_yy = I_zz = m l^2 / 12 + I_xx with a small I_xx. The
     end effector "tool" is the tip of link3. Replace this file by your robot's URDF: only the
     kinematics and the <inertial> data are used (no meshes needed). -->
<robot name="my_arm">
  <link name="base"/>
  <link name="link1">
    <inertial>
      <origin xyz="0.2 0 0" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.0276666666666667" iyz="0" izz="0.0276666666666667"/>
    </inertial>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0.175 0 0" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0008" ixy="0" ixz="0" iyy="0.0161125" iyz="0" izz="0.0161125"/>
    </inertial>
  </link>
  <link name="link3">
    <inertial>
      <origin xyz="0.075 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0011375" iyz="0" izz="0.0011375"/>
    </inertial>
  </link>
  <link name="finger">
    <inertial>
      <origin xyz="0.01 0 0" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/>
    </inertial>
  </link>
  <link name="tool"/>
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
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="1000" velocity="10"/>
  </joint>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.35 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="1000" velocity="10"/>
  </joint>
  <joint name="finger_joint" type="prismatic">
    <parent link="link3"/>
    <child link="finger"/>
    <origin xyz="0.12 0 0.01" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.04" effort="20" velocity="0.1"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <parent link="link3"/>
    <child link="tool"/>
    <origin xyz="0.15 0 0" rpy="0 0 0"/>
  </joint>
</robot>
