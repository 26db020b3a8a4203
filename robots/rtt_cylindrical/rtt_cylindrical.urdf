<?xml version="1.0"?>
<!-- The cylindrical RTT robot of the textbook chapter (section 3.1), joints (theta1, s2, s3):
       X = a2 cos(theta1) + s3 sin(theta1)
       Y = a2 sin(theta1) - s3 cos(theta1)
       Z = d1 + s2
     with a2 = 0.2 m (lateral offset of the arm from the column axis) and d1 = 0.4 m (height of the
     carriage at s2 = 0). Joint 1 turns the column about z, joint 2 lifts the carriage along z,
     joint 3 extends the arm along the column frame's -y axis.
     Visuals: the column turns on the base; the carriage is a sleeve round the column with the
     arm's guide housing at x = a2; the arm slides through that guide (0.91 m long, so it stays
     in the guide over the whole s3 range) and ends in a small flange and tool stub whose tip is
     the TCP. -->
<robot name="rtt_cylindrical">
  <material name="base_grey"><color rgba="0.35 0.35 0.38 1"/></material>
  <material name="column_white"><color rgba="0.85 0.85 0.82 1"/></material>
  <material name="arm_orange"><color rgba="0.95 0.45 0.05 1"/></material>
  <material name="dark"><color rgba="0.2 0.2 0.22 1"/></material>

  <link name="base_link">
    <visual>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><cylinder radius="0.22" length="0.05"/></geometry>
      <material name="base_grey"/>
    </visual>
  </link>

  <joint name="theta1" type="revolute">
    <parent link="base_link"/>
    <child link="column"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705972839" upper="2.96705972839" velocity="1.57079632679" effort="100"/>
  </joint>

  <link name="column">
    <!-- turntable on the base -->
    <visual>
      <origin xyz="0 0 0.065" rpy="0 0 0"/>
      <geometry><cylinder radius="0.13" length="0.03"/></geometry>
      <material name="dark"/>
    </visual>
    <!-- the column, up to above the carriage's highest position (z = 1.0 + 0.08) -->
    <visual>
      <origin xyz="0 0 0.615" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="1.07"/></geometry>
      <material name="column_white"/>
    </visual>
    <visual>
      <origin xyz="0 0 1.165" rpy="0 0 0"/>
      <geometry><cylinder radius="0.085" length="0.03"/></geometry>
      <material name="dark"/>
    </visual>
    <!-- lift guide rail on the arm side of the column -->
    <visual>
      <origin xyz="0.075 0 0.62" rpy="0 0 0"/>
      <geometry><box size="0.02 0.04 1.0"/></geometry>
      <material name="dark"/>
    </visual>
  </link>

  <joint name="s2" type="prismatic">
    <parent link="column"/>
    <child link="carriage"/>
    <origin xyz="0 0 0.4" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.0" upper="0.6" velocity="0.5" effort="500"/>
  </joint>

  <link name="carriage">
    <!-- sleeve round the column -->
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.105" length="0.16"/></geometry>
      <material name="base_grey"/>
    </visual>
    <!-- guide housing of the arm, centred on the s3 axis at x = a2 = 0.2 -->
    <visual>
      <origin xyz="0.16 0 0" rpy="0 0 0"/>
      <geometry><box size="0.2 0.15 0.14"/></geometry>
      <material name="base_grey"/>
    </visual>
  </link>

  <joint name="s3" type="prismatic">
    <parent link="carriage"/>
    <child link="arm"/>
    <origin xyz="0.2 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0.2" upper="0.8" velocity="0.5" effort="300"/>
  </joint>

  <link name="arm">
    <!-- the link frame is at the arm tip (the TCP); the arm runs back along +y from y = 0.04
         to y = 0.95, so at s3 = 0.8 its tail is still in the guide (carriage y = -0.075..0.075) -->
    <visual>
      <origin xyz="0 0.495 0" rpy="0 0 0"/>
      <geometry><box size="0.07 0.91 0.07"/></geometry>
      <material name="arm_orange"/>
    </visual>
    <!-- end stop at the tail -->
    <visual>
      <origin xyz="0 0.96 0" rpy="0 0 0"/>
      <geometry><box size="0.09 0.02 0.09"/></geometry>
      <material name="dark"/>
    </visual>
    <!-- flange and tool stub along -y, its tip at the TCP -->
    <visual>
      <origin xyz="0 0.033 0" rpy="1.57079632679 0 0"/>
      <geometry><cylinder radius="0.04" length="0.014"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0 0.013 0" rpy="1.57079632679 0 0"/>
      <geometry><cylinder radius="0.015" length="0.026"/></geometry>
      <material name="dark"/>
    </visual>
  </link>

  <joint name="tcp_joint" type="fixed">
    <parent link="arm"/>
    <child link="tcp"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tcp"/>
</robot>
