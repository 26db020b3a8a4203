<?xml version="1.0"?>
<!-- The planar RR arm of the textbook chapter (figures 3.2 and 3.6): l1 = l2 = 1 m, both joints
     about z, the TCP at the tip of link 2. xe = l1 cos t1 + l2 cos(t1 + t2), ye = l1 sin t1 + l2 sin(t1 + t2).
     Visuals: link 2 lies in the plane z = 0 (the TCP, marked by a dark pin, is at its tip), link 1
     runs just below it, the grounded pivot below that; the bars have rounded ends centred on the
     joint axes. -->
<robot name="rr_planar">
  <material name="base_grey"><color rgba="0.35 0.35 0.38 1"/></material>
  <material name="link_orange"><color rgba="0.95 0.45 0.05 1"/></material>
  <material name="joint_grey"><color rgba="0.2 0.2 0.22 1"/></material>

  <link name="base_link">
    <!-- grounded pivot: a foot plate and the bearing post of joint 1 -->
    <visual>
      <origin xyz="0 0 -0.14" rpy="0 0 0"/>
      <geometry><cylinder radius="0.15" length="0.04"/></geometry>
      <material name="base_grey"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.04"/></geometry>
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
    <!-- bar from joint 1 (x = 0) to joint 2 (x = l1 = 1), 0.08 wide, z from -0.07 to -0.03 -->
    <visual>
      <origin xyz="0.5 0 -0.05" rpy="0 0 0"/>
      <geometry><box size="1.0 0.08 0.04"/></geometry>
      <material name="link_orange"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.04"/></geometry>
      <material name="link_orange"/>
    </visual>
    <visual>
      <origin xyz="1 0 -0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.04"/></geometry>
      <material name="link_orange"/>
    </visual>
    <!-- joint 1 hub -->
    <visual>
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.06"/></geometry>
      <material name="joint_grey"/>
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
    <!-- bar from joint 2 (x = 0) to the TCP (x = l2 = 1), 0.07 wide, z from -0.02 to 0.02 -->
    <visual>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <geometry><box size="1.0 0.07 0.04"/></geometry>
      <material name="link_orange"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.04"/></geometry>
      <material name="link_orange"/>
    </visual>
    <visual>
      <origin xyz="1 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.04"/></geometry>
      <material name="link_orange"/>
    </visual>
    <!-- joint 2 hub, through the ends of both bars -->
    <visual>
      <origin xyz="0 0 -0.0225" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.105"/></geometry>
      <material name="joint_grey"/>
    </visual>
    <!-- TCP pin at the tip -->
    <visual>
      <origin xyz="1 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.018" length="0.06"/></geometry>
      <material name="joint_grey"/>
    </visual>
  </link>

  <joint name="tcp_joint" type="fixed">
    <parent link="link2"/>
    <child link="tcp"/>
    <origin xyz="1 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tcp"/>
</robot>
