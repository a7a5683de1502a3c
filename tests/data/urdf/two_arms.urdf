<?xml version="1.0"?>
<!-- A small two-arm robot for tests/urdf.rs: arm 1 hangs from the base, arm 2 from a mount
     welded to the base; arm 1's tip "hand1" is welded to link l2. -->
<robot name="two_arms">
  <link name="base">
    <inertial>
      <origin xyz="0.1 0 0"/>
      <mass value="500"/>
      <inertia ixx="100" ixy="5" ixz="0" iyy="120" iyz="0" izz="140"/>
    </inertial>
    <visual><geometry><box size="1 1 1"/></geometry></visual>
  </link>
  <link name="mount">
    <inertial>
      <mass value="10"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="2" iyz="0" izz="3"/>
    </inertial>
  </link>
  <link name="l1">
    <inertial>
      <origin xyz="0 0.2 0" rpy="0 0 1.5707963267948966"/>
      <mass value="2"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="2" iyz="0" izz="2.5"/>
    </inertial>
  </link>
  <link name="l2"/>
  <link name="hand1"/>
  <link name="m1"/>
  <link name="hand2"/>
  <joint name="base_to_mount" type="fixed">
    <origin xyz="0 0 0.5" rpy="0 0 1.5707963267948966"/>
    <parent link="base"/>
    <child link="mount"/>
  </joint>
  <joint name="j1" type="revolute">
    <origin xyz="1 0 0" rpy="0.3 -0.2 0.5"/>
    <parent link="base"/>
    <child link="l1"/>
    <axis xyz="0 0 2"/>
    <limit lower="-1" upper="1.5" effort="10" velocity="1"/>
    <dynamics damping="0.1"/>
  </joint>
  <joint name="j2" type="continuous">
    <parent link="l1"/>
    <child link="l2"/>
    <axis xyz="0 3 4"/>
  </joint>
  <joint name="j2_tool" type="fixed">
    <origin xyz="0.3 0 0"/>
    <parent link="l2"/>
    <child link="hand1"/>
  </joint>
  <joint name="k1" type="revolute">
    <parent link="mount"/>
    <child link="m1"/>
    <limit lower="-2" upper="2" effort="10" velocity="1"/>
  </joint>
  <joint name="k2" type="revolute">
    <origin xyz="0.5 0 0"/>
    <parent link="m1"/>
    <child link="hand2"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="10" velocity="1"/>
  </joint>
</robot>
