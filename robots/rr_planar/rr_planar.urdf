<?xml version="1.0"?>
<!-- The planar RR arm of the textbook chapter (figures 3.2 and 3.6): l1 = l2 = 1 m, both joints
     about z, the TCP at the tip of link 2. xe = l1 cos t1 + l2 cos(t1 + t2), ye = l1 sin t1 + l2 sin(t1 + t2). -->
<robot name="rr_planar">
  <material name="base_grey"><color rgba="0.35 0.35 0.38 1"/></material>
  <material name="link_orange"><color rgba="0.95 0.45 0.05 1"/></material>
  <material name="joint_grey"><color rgba="0.2 0.2 0.22 1"/></material>

  <link name="base_link">
    <visual>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <geometry><cylinder radius="0.12" length="0.08"/></geometry>
      <material name="base_grey"/>
    </visual>
  </link>

  <joint name="theta1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265359" upper="3.14159265359" velocity="3.0" effort="100"/>
  </joint>

  <link name="link1">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.08" length="0.06"/></geometry>
      <material name="joint_grey"/>
    </visual>
    <visual>
      <origin xyz="0.5 0 0" rpy="0 1.57079632679 0"/>
      <geometry><cylinder radius="0.04" length="1.0"/></geometry>
      <material name="link_orange"/>
    </visual>
  </link>

  <joint name="theta2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="1 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265359" upper="3.14159265359" velocity="3.0" effort="100"/>
  </joint>

  <link name="link2">
    <visual>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.05"/></geometry>
      <material name="joint_grey"/>
    </visual>
    <visual>
      <origin xyz="0.5 0 0.04" rpy="0 1.57079632679 0"/>
      <geometry><cylinder radius="0.035" length="1.0"/></geometry>
      <material name="link_orange"/>
    </visual>
  </link>

  <joint name="tcp_joint" type="fixed">
    <parent link="link2"/>
    <child link="tcp"/>
    <origin xyz="1 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tcp"/>
</robot>
