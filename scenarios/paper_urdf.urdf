<?xml version="1.0"?>
<!-- The paper's planar dual-arm robot (scenarios/paper.toml, docs/model.md §8, Table I) as a URDF,
     written as docs/scenario.md "URDF scenarios" gives the equivalent of a planar robot:
     * every joint is continuous (the planar robot has no joint limits) and turns about +z;
     * each link frame's x axis runs along the link at θ = 0: link j's CoM is at (0.5, 0, 0), the
       next joint at (1, 0, 0), and the grasp point is arms.k.tip_offset = (1, 0, 0) in link 3;
     * the base's inertial origin is the root frame's origin (the planar base.position is the
       base CoM);
     * each arm's mount (0.5, ±0.5) m at mount angle 0 is its first joint's <origin>;
     * izz is the planar inertia about the CoM: 83.61 kg·m² for the base, 1.05 kg·m² per link.
     ixx = iyy = izz for every body: the principal moments of a mass distribution with a cube's
     symmetry about its CoM, which meet the triangle inequality with margin (ixx + iyy = 2 izz).
     They do not enter the motion: every axis is +z, so every angular velocity is along z and
     only izz appears in the kinetic energy and the angular momentum; with zero products of
     inertia and every CoM in the plane z = 0, the x and y rows of the angular momentum vanish.
     SI units and radians. -->
<robot name="paper">
  <!-- the base satellite: 500 kg, CoM at the root frame's origin -->
  <link name="base">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="500.0"/>
      <inertia ixx="83.61" ixy="0" ixz="0" iyy="83.61" iyz="0" izz="83.61"/>
    </inertial>
  </link>
  <!-- arm1 (arms.0 of scenarios/paper_urdf.toml): three 10 kg, 1 m links; joint 1 at its mount -->
  <joint name="arm1_joint1" type="continuous">
    <origin xyz="0.5 0.5 0" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="arm1_link1"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="arm1_link1">
    <inertial>
      <origin xyz="0.5 0 0"/>
      <mass value="10.0"/>
      <inertia ixx="1.05" ixy="0" ixz="0" iyy="1.05" iyz="0" izz="1.05"/>
    </inertial>
  </link>
  <joint name="arm1_joint2" type="continuous">
    <origin xyz="1.0 0 0" rpy="0 0 0"/>
    <parent link="arm1_link1"/>
    <child link="arm1_link2"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="arm1_link2">
    <inertial>
      <origin xyz="0.5 0 0"/>
      <mass value="10.0"/>
      <inertia ixx="1.05" ixy="0" ixz="0" iyy="1.05" iyz="0" izz="1.05"/>
    </inertial>
  </link>
  <joint name="arm1_joint3" type="continuous">
    <origin xyz="1.0 0 0" rpy="0 0 0"/>
    <parent link="arm1_link2"/>
    <child link="arm1_link3"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="arm1_link3">
    <inertial>
      <origin xyz="0.5 0 0"/>
      <mass value="10.0"/>
      <inertia ixx="1.05" ixy="0" ixz="0" iyy="1.05" iyz="0" izz="1.05"/>
    </inertial>
  </link>
  <!-- arm2 (arms.1 of scenarios/paper_urdf.toml): three 10 kg, 1 m links; joint 1 at its mount -->
  <joint name="arm2_joint1" type="continuous">
    <origin xyz="0.5 -0.5 0" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="arm2_link1"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="arm2_link1">
    <inertial>
      <origin xyz="0.5 0 0"/>
      <mass value="10.0"/>
      <inertia ixx="1.05" ixy="0" ixz="0" iyy="1.05" iyz="0" izz="1.05"/>
    </inertial>
  </link>
  <joint name="arm2_joint2" type="continuous">
    <origin xyz="1.0 0 0" rpy="0 0 0"/>
    <parent link="arm2_link1"/>
    <child link="arm2_link2"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="arm2_link2">
    <inertial>
      <origin xyz="0.5 0 0"/>
      <mass value="10.0"/>
      <inertia ixx="1.05" ixy="0" ixz="0" iyy="1.05" iyz="0" izz="1.05"/>
    </inertial>
  </link>
  <joint name="arm2_joint3" type="continuous">
    <origin xyz="1.0 0 0" rpy="0 0 0"/>
    <parent link="arm2_link2"/>
    <child link="arm2_link3"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="arm2_link3">
    <inertial>
      <origin xyz="0.5 0 0"/>
      <mass value="10.0"/>
      <inertia ixx="1.05" ixy="0" ixz="0" iyy="1.05" iyz="0" izz="1.05"/>
    </inertial>
  </link>
</robot>
