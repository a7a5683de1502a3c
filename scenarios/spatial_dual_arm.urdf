<?xml version="1.0"?>
<!-- A free-floating service satellite with two 7-DOF arms: the 14-DOF spatial dual-arm robot the
     paper names as its future work, for scenarios/spatial_dual_arm.toml.

     Frames follow the URDF standard: each joint's <origin> places its frame in the parent link's
     frame (xyz in m, rpy in rad with R = Rz(yaw)·Ry(pitch)·Rx(roll)); the child link's frame is
     the joint frame turned by θ about <axis>. SI units and radians throughout.

     The base: a 492 kg bus (about 1.2 m × 1.0 m × 1.2 m) whose CoM sits a few cm off the root
     frame's origin and whose equipment makes its inertia tensor non-diagonal, and an 8 kg
     interface plate welded to its front face (x = +0.6 m) by a fixed joint: one 500 kg body.

     The arms: one on each side of the plate, 0.35 m either side of the bus's xz plane, each
     pointing out of the front face (+x) when straight. Each is an S-R-S arm, like the common
     7-DOF arms: a spherical shoulder (joints 1-3: roll about the arm, pitch, roll), an elbow
     (joint 4, pitch) and a spherical wrist (joints 5-7: roll, pitch, roll). Straight, the arm runs
     along its links' z axes; the joint-to-joint lengths are 0.20, 0.35, 0.45, 0.35, 0.35 and
     0.10 m. The end effector is a 4 kg capture tool, a gripper on a short boom, welded 0.10 m
     beyond joint 7; its grasp point (arms.k.tip_offset = (0, 0, 0.35) m in the tool's link) is
     0.45 m past joint 7: a reach of 2.25 m from joint 1. The grasp point lies on joint 7's axis
     and, with the wrist straight, on joint 5's; the 0.45 m lever is what lets the wrist pitch
     and roll move it. With a grasp point close to the wrist centre only joints 1-4 of each arm
     place it, 8 joints for the 9 rows of C = [J_v; Ĩ_bm] (docs/scenario.md "URDF scenarios"),
     and paths run into configurations where C loses rank.
     Each arm has 40 kg: links of 6, 5, 9, 6, 5, 3 and 2 kg, and the 4 kg tool. Link tensors are
     about each link's CoM on its axis, with the moments of a hollow tube along it.
     Joint limits (used when optimal.use_urdf_limits = true): ±170° for the rolls, ±120° for
     the shoulder and wrist pitch, ±135° for the elbow, ±175° for joint 7. -->
<robot name="spatial_dual_arm">
  <!-- the satellite bus: CoM (0.03, -0.02, 0.05) m, tensor about the CoM with products of inertia -->
  <link name="base">
    <inertial>
      <origin xyz="0.03 -0.02 0.05"/>
      <mass value="492.0"/>
      <inertia ixx="105.0" ixy="-6.2" ixz="4.1" iyy="122.0" iyz="-2.8" izz="98.0"/>
    </inertial>
  </link>
  <!-- the arms' interface plate on the front face (0.04 m × 1.0 m × 0.6 m), welded to the bus -->
  <joint name="base_to_plate" type="fixed">
    <origin xyz="0.6 0 0.1" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="front_plate"/>
  </joint>
  <link name="front_plate">
    <inertial>
      <origin xyz="0.02 0 0"/>
      <mass value="8.0"/>
      <inertia ixx="0.907" ixy="0" ixz="0" iyy="0.241" iyz="0" izz="0.668"/>
    </inertial>
  </link>

  <!-- arm1: the left (+y) arm, mounted on the plate; joint 1's frame is turned by pitch 90° so that
       its z axis, the arm's axis, points out of the front face -->
  <!-- joint 1: shoulder roll about the arm's own axis (+x of the bus when straight) -->
  <joint name="arm1_shoulder_roll" type="revolute">
    <origin xyz="0.02 0.35 0.1" rpy="0 1.5707963267948966 0"/>
    <parent link="front_plate"/>
    <child link="arm1_link1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.967060" upper="2.967060" effort="200" velocity="1.0"/>
  </joint>
  <link name="arm1_link1">
    <inertial>
      <origin xyz="0 0 0.1"/>
      <mass value="6.0"/>
      <inertia ixx="0.04" ixy="0" ixz="0" iyy="0.04" iyz="0" izz="0.02"/>
    </inertial>
  </link>
  <!-- joint 2: shoulder pitch -->
  <joint name="arm1_shoulder_pitch" type="revolute">
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <parent link="arm1_link1"/>
    <child link="arm1_link2"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.094395" upper="2.094395" effort="200" velocity="1.0"/>
  </joint>
  <link name="arm1_link2">
    <inertial>
      <origin xyz="0 0 0.17"/>
      <mass value="5.0"/>
      <inertia ixx="0.055" ixy="0" ixz="0" iyy="0.055" iyz="0" izz="0.012"/>
    </inertial>
  </link>
  <!-- joint 3: upper-arm roll; its axis passes through joint 2's origin, the shoulder centre -->
  <joint name="arm1_upper_arm_roll" type="revolute">
    <origin xyz="0 0 0.35" rpy="0 0 0"/>
    <parent link="arm1_link2"/>
    <child link="arm1_link3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.967060" upper="2.967060" effort="200" velocity="1.0"/>
  </joint>
  <link name="arm1_link3">
    <inertial>
      <origin xyz="0 0 0.22"/>
      <mass value="9.0"/>
      <inertia ixx="0.16" ixy="0" ixz="0" iyy="0.16" iyz="0" izz="0.025"/>
    </inertial>
  </link>
  <!-- joint 4: the elbow, 0.80 m from the shoulder centre -->
  <joint name="arm1_elbow" type="revolute">
    <origin xyz="0 0 0.45" rpy="0 0 0"/>
    <parent link="arm1_link3"/>
    <child link="arm1_link4"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.356194" upper="2.356194" effort="200" velocity="1.0"/>
  </joint>
  <link name="arm1_link4">
    <inertial>
      <origin xyz="0 0 0.17"/>
      <mass value="6.0"/>
      <inertia ixx="0.07" ixy="0" ixz="0" iyy="0.07" iyz="0" izz="0.014"/>
    </inertial>
  </link>
  <!-- joint 5: forearm roll -->
  <joint name="arm1_forearm_roll" type="revolute">
    <origin xyz="0 0 0.35" rpy="0 0 0"/>
    <parent link="arm1_link4"/>
    <child link="arm1_link5"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.967060" upper="2.967060" effort="60" velocity="1.5"/>
  </joint>
  <link name="arm1_link5">
    <inertial>
      <origin xyz="0 0 0.18"/>
      <mass value="5.0"/>
      <inertia ixx="0.06" ixy="0" ixz="0" iyy="0.06" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <!-- joint 6: wrist pitch, 0.70 m from the elbow: the wrist centre -->
  <joint name="arm1_wrist_pitch" type="revolute">
    <origin xyz="0 0 0.35" rpy="0 0 0"/>
    <parent link="arm1_link5"/>
    <child link="arm1_link6"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.094395" upper="2.094395" effort="60" velocity="1.5"/>
  </joint>
  <link name="arm1_link6">
    <inertial>
      <origin xyz="0 0 0.05"/>
      <mass value="3.0"/>
      <inertia ixx="0.008" ixy="0" ixz="0" iyy="0.008" iyz="0" izz="0.005"/>
    </inertial>
  </link>
  <!-- joint 7: flange roll -->
  <joint name="arm1_wrist_roll" type="revolute">
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <parent link="arm1_link6"/>
    <child link="arm1_link7"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.054326" upper="3.054326" effort="60" velocity="1.5"/>
  </joint>
  <link name="arm1_link7">
    <inertial>
      <origin xyz="0 0 0.04"/>
      <mass value="2.0"/>
      <inertia ixx="0.003" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.003"/>
    </inertial>
  </link>
  <!-- the capture tool, welded 0.10 m beyond joint 7, CoM 0.15 m along it; the arm's tip link -->
  <joint name="arm1_gripper_mount" type="fixed">
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <parent link="arm1_link7"/>
    <child link="arm1_gripper"/>
  </joint>
  <link name="arm1_gripper">
    <inertial>
      <origin xyz="0 0 0.15"/>
      <mass value="4.0"/>
      <inertia ixx="0.045" ixy="0" ixz="0" iyy="0.045" iyz="0" izz="0.006"/>
    </inertial>
  </link>

  <!-- arm2: the right (-y) arm, mounted on the plate; joint 1's frame is turned by pitch 90° so that
       its z axis, the arm's axis, points out of the front face -->
  <!-- joint 1: shoulder roll about the arm's own axis (+x of the bus when straight) -->
  <joint name="arm2_shoulder_roll" type="revolute">
    <origin xyz="0.02 -0.35 0.1" rpy="0 1.5707963267948966 0"/>
    <parent link="front_plate"/>
    <child link="arm2_link1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.967060" upper="2.967060" effort="200" velocity="1.0"/>
  </joint>
  <link name="arm2_link1">
    <inertial>
      <origin xyz="0 0 0.1"/>
      <mass value="6.0"/>
      <inertia ixx="0.04" ixy="0" ixz="0" iyy="0.04" iyz="0" izz="0.02"/>
    </inertial>
  </link>
  <!-- joint 2: shoulder pitch -->
  <joint name="arm2_shoulder_pitch" type="revolute">
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <parent link="arm2_link1"/>
    <child link="arm2_link2"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.094395" upper="2.094395" effort="200" velocity="1.0"/>
  </joint>
  <link name="arm2_link2">
    <inertial>
      <origin xyz="0 0 0.17"/>
      <mass value="5.0"/>
      <inertia ixx="0.055" ixy="0" ixz="0" iyy="0.055" iyz="0" izz="0.012"/>
    </inertial>
  </link>
  <!-- joint 3: upper-arm roll; its axis passes through joint 2's origin, the shoulder centre -->
  <joint name="arm2_upper_arm_roll" type="revolute">
    <origin xyz="0 0 0.35" rpy="0 0 0"/>
    <parent link="arm2_link2"/>
    <child link="arm2_link3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.967060" upper="2.967060" effort="200" velocity="1.0"/>
  </joint>
  <link name="arm2_link3">
    <inertial>
      <origin xyz="0 0 0.22"/>
      <mass value="9.0"/>
      <inertia ixx="0.16" ixy="0" ixz="0" iyy="0.16" iyz="0" izz="0.025"/>
    </inertial>
  </link>
  <!-- joint 4: the elbow, 0.80 m from the shoulder centre -->
  <joint name="arm2_elbow" type="revolute">
    <origin xyz="0 0 0.45" rpy="0 0 0"/>
    <parent link="arm2_link3"/>
    <child link="arm2_link4"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.356194" upper="2.356194" effort="200" velocity="1.0"/>
  </joint>
  <link name="arm2_link4">
    <inertial>
      <origin xyz="0 0 0.17"/>
      <mass value="6.0"/>
      <inertia ixx="0.07" ixy="0" ixz="0" iyy="0.07" iyz="0" izz="0.014"/>
    </inertial>
  </link>
  <!-- joint 5: forearm roll -->
  <joint name="arm2_forearm_roll" type="revolute">
    <origin xyz="0 0 0.35" rpy="0 0 0"/>
    <parent link="arm2_link4"/>
    <child link="arm2_link5"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.967060" upper="2.967060" effort="60" velocity="1.5"/>
  </joint>
  <link name="arm2_link5">
    <inertial>
      <origin xyz="0 0 0.18"/>
      <mass value="5.0"/>
      <inertia ixx="0.06" ixy="0" ixz="0" iyy="0.06" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <!-- joint 6: wrist pitch, 0.70 m from the elbow: the wrist centre -->
  <joint name="arm2_wrist_pitch" type="revolute">
    <origin xyz="0 0 0.35" rpy="0 0 0"/>
    <parent link="arm2_link5"/>
    <child link="arm2_link6"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.094395" upper="2.094395" effort="60" velocity="1.5"/>
  </joint>
  <link name="arm2_link6">
    <inertial>
      <origin xyz="0 0 0.05"/>
      <mass value="3.0"/>
      <inertia ixx="0.008" ixy="0" ixz="0" iyy="0.008" iyz="0" izz="0.005"/>
    </inertial>
  </link>
  <!-- joint 7: flange roll -->
  <joint name="arm2_wrist_roll" type="revolute">
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <parent link="arm2_link6"/>
    <child link="arm2_link7"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.054326" upper="3.054326" effort="60" velocity="1.5"/>
  </joint>
  <link name="arm2_link7">
    <inertial>
      <origin xyz="0 0 0.04"/>
      <mass value="2.0"/>
      <inertia ixx="0.003" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.003"/>
    </inertial>
  </link>
  <!-- the capture tool, welded 0.10 m beyond joint 7, CoM 0.15 m along it; the arm's tip link -->
  <joint name="arm2_gripper_mount" type="fixed">
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <parent link="arm2_link7"/>
    <child link="arm2_gripper"/>
  </joint>
  <link name="arm2_gripper">
    <inertial>
      <origin xyz="0 0 0.15"/>
      <mass value="4.0"/>
      <inertia ixx="0.045" ixy="0" ixz="0" iyy="0.045" iyz="0" izz="0.006"/>
    </inertial>
  </link>
</robot>
