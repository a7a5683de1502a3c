<?xml version="1.0"?>
<!-- The paper robot of scenarios/paper.toml as URDF (docs/model.md §8): every joint turns
     about +z, each child frame's x axis runs along its link, the base's inertial origin is
     the root frame's origin, ixx = iyy = I/2 and izz = I (a flat plate: the triangle
     inequality holds with equality). Grasp points: tip_offset (1, 0, 0) on a1_l3 and a2_l3. -->
<robot name="paper">
  <link name="base">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="500.0"/>
      <inertia ixx="41.805" ixy="0" ixz="0" iyy="41.805" iyz="0" izz="83.61"/>
    </inertial>
  </link>
  <link name="a1_l1">
    <inertial>
      <origin xyz="0.5 0 0"/>
      <mass value="10.0"/>
      <inertia ixx="0.525" ixy="0" ixz="0" iyy="0.525" iyz="0" izz="1.05"/>
    </inertial>
  </link>
  <joint name="a1_j1" type="continuous">
    <origin xyz="0.5 0.5 0" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="a1_l1"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="a1_l2">
    <inertial>
      <origin xyz="0.5 0 0"/>
      <mass value="10.0"/>
      <inertia ixx="0.525" ixy="0" ixz="0" iyy="0.525" iyz="0" izz="1.05"/>
    </inertial>
  </link>
  <joint name="a1_j2" type="continuous">
    <origin xyz="1 0 0" rpy="0 0 0"/>
    <parent link="a1_l1"/>
    <child link="a1_l2"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="a1_l3">
    <inertial>
      <origin xyz="0.5 0 0"/>
      <mass value="10.0"/>
      <inertia ixx="0.525" ixy="0" ixz="0" iyy="0.525" iyz="0" izz="1.05"/>
    </inertial>
  </link>
  <joint name="a1_j3" type="continuous">
    <origin xyz="1 0 0" rpy="0 0 0"/>
    <parent link="a1_l2"/>
    <child link="a1_l3"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="a2_l1">
    <inertial>
      <origin xyz="0.5 0 0"/>
      <mass value="10.0"/>
      <inertia ixx="0.525" ixy="0" ixz="0" iyy="0.525" iyz="0" izz="1.05"/>
    </inertial>
  </link>
  <joint name="a2_j1" type="continuous">
    <origin xyz="0.5 -0.5 0" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="a2_l1"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="a2_l2">
    <inertial>
      <origin xyz="0.5 0 0"/>
      <mass value="10.0"/>
      <inertia ixx="0.525" ixy="0" ixz="0" iyy="0.525" iyz="0" izz="1.05"/>
    </inertial>
  </link>
  <joint name="a2_j2" type="continuous">
    <origin xyz="1 0 0" rpy="0 0 0"/>
    <parent link="a2_l1"/>
    <child link="a2_l2"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="a2_l3">
    <inertial>
      <origin xyz="0.5 0 0"/>
      <mass value="10.0"/>
      <inertia ixx="0.525" ixy="0" ixz="0" iyy="0.525" iyz="0" izz="1.05"/>
    </inertial>
  </link>
  <joint name="a2_j3" type="continuous">
    <origin xyz="1 0 0" rpy="0 0 0"/>
    <parent link="a2_l2"/>
    <child link="a2_l3"/>
    <axis xyz="0 0 1"/>
  </joint>
</robot>
