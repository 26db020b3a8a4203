<?xml version="1.0"?>
<!-- A six-axis industrial arm with a spherical wrist, with the published dimensions and axis
     limits of the ABB IRB 120 (product specification: 0.58 m reach, 3 kg payload).
     Kinematics: base to axis 2 = 0.290 m, axis 2 to axis 3 = 0.270 m, axis 3 to the wrist
     axis = 0.070 m, axis 3 to the wrist centre = 0.302 m, wrist centre to flange = 0.072 m.
     The visual geometry is a stylised low-poly shell made of convex hulls of cylinders
     (meshes/*.stl, written by make_meshes.py with trimesh): it is not ABB's CAD. -->
<robot name="irb120">
  <material name="abb_white"><color rgba="0.93 0.93 0.91 1"/></material>
  <material name="abb_dark_grey"><color rgba="0.23 0.24 0.26 1"/></material>
  <material name="flange_steel"><color rgba="0.62 0.63 0.66 1"/></material>
  <material name="tool_orange"><color rgba="0.95 0.45 0.05 1"/></material>
  <link name="base_link">
    <visual>
      <geometry><mesh filename="meshes/base_link_dark.stl"/></geometry>
      <material name="abb_dark_grey"/>
    </visual>
    <visual>
      <geometry><mesh filename="meshes/base_link_body.stl"/></geometry>
      <material name="abb_white"/>
    </visual>
  </link>
  <joint name="joint_1" type="revolute">
    <parent link="base_link"/><child link="link_1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.87979326579" upper="2.87979326579" velocity="4.36332312999" effort="100"/>
  </joint>
  <link name="link_1">
    <visual>
      <geometry><mesh filename="meshes/link_1_dark.stl"/></geometry>
      <material name="abb_dark_grey"/>
    </visual>
    <visual>
      <geometry><mesh filename="meshes/link_1_body.stl"/></geometry>
      <material name="abb_white"/>
    </visual>
  </link>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/><child link="link_2"/>
    <origin xyz="0 0 0.29" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1.91986217719" upper="1.91986217719" velocity="4.36332312999" effort="100"/>
  </joint>
  <link name="link_2">
    <visual>
      <geometry><mesh filename="meshes/link_2_body.stl"/></geometry>
      <material name="abb_white"/>
    </visual>
    <visual>
      <geometry><mesh filename="meshes/link_2_dark.stl"/></geometry>
      <material name="abb_dark_grey"/>
    </visual>
  </link>
  <joint name="joint_3" type="revolute">
    <parent link="link_2"/><child link="link_3"/>
    <origin xyz="0 0 0.27" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1.91986217719" upper="1.22173047640" velocity="4.36332312999" effort="100"/>
  </joint>
  <link name="link_3">
    <visual>
      <geometry><mesh filename="meshes/link_3_body.stl"/></geometry>
      <material name="abb_white"/>
    </visual>
    <visual>
      <geometry><mesh filename="meshes/link_3_dark.stl"/></geometry>
      <material name="abb_dark_grey"/>
    </visual>
  </link>
  <joint name="joint_4" type="revolute">
    <parent link="link_3"/><child link="link_4"/>
    <origin xyz="0 0 0.07" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-2.79252680319" upper="2.79252680319" velocity="5.58505360638" effort="100"/>
  </joint>
  <link name="link_4">
    <visual>
      <geometry><mesh filename="meshes/link_4_body.stl"/></geometry>
      <material name="abb_white"/>
    </visual>
    <visual>
      <geometry><mesh filename="meshes/link_4_dark.stl"/></geometry>
      <material name="abb_dark_grey"/>
    </visual>
  </link>
  <joint name="joint_5" type="revolute">
    <parent link="link_4"/><child link="link_5"/>
    <origin xyz="0.302 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.09439510239" upper="2.09439510239" velocity="5.58505360638" effort="100"/>
  </joint>
  <link name="link_5">
    <visual>
      <geometry><mesh filename="meshes/link_5_body.stl"/></geometry>
      <material name="abb_white"/>
    </visual>
    <visual>
      <geometry><mesh filename="meshes/link_5_dark.stl"/></geometry>
      <material name="abb_dark_grey"/>
    </visual>
  </link>
  <joint name="joint_6" type="revolute">
    <parent link="link_5"/><child link="link_6"/>
    <origin xyz="0.072 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-6.98131700798" upper="6.98131700798" velocity="7.33038285838" effort="100"/>
  </joint>
  <link name="link_6">
    <visual>
      <geometry><mesh filename="meshes/link_6_flange.stl"/></geometry>
      <material name="flange_steel"/>
    </visual>
    <visual>
      <geometry><mesh filename="meshes/link_6_tool.stl"/></geometry>
      <material name="tool_orange"/>
    </visual>
  </link>
  <joint name="joint_6-tool0" type="fixed">
    <parent link="link_6"/><child link="tool0"/>
    <origin xyz="0 0 0" rpy="0 1.57079632679 0"/>
  </joint>
  <link name="tool0"/>
</robot>
