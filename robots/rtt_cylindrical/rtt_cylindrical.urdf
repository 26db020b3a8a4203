<?xml version="1.0"?>
<!-- The cylindrical RTT robot of the textbook chapter (section 3.1), joints (theta1, s2, s3):
       X = a2 cos(theta1) + s3 sin(theta1)
       Y = a2 sin(theta1) - s3 cos(theta1)
       Z = d1 + s2
     with a2 = 0.2 m (lateral offset of the arm from the column axis) and d1 = 0.4 m (height of the
     carriage at s2 = 0). Joint 1 turns the column about z, joint 2 lifts the carriage along z,
     joint 3 extends the arm along the column frame's -y axis. -->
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
    <visual>
      <origin xyz="0 0 0.55" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="1.0"/></geometry>
      <material name="column_white"/>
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
    <visual>
      <origin xyz="0.1 0 0" rpy="0 0 0"/>
      <geometry><box size="0.3 0.16 0.14"/></geometry>
      <material name="dark"/>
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
    <visual>
      <origin xyz="0 0.35 0" rpy="1.57079632679 0 0"/>
      <geometry><box size="0.08 0.08 0.7"/></geometry>
      <material name="arm_orange"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.06"/></geometry>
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
