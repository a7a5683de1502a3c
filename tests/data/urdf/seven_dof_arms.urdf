<?xml version="1.0"?>
<!-- Two 7-DOF arms on a free-floating base, for tests/spatial_model.rs: axes along and across
     the links, rotated joint origins, rotated inertia tensors with products, a mount welded
     to the base, and a massive tool welded to each tip (each hand link keeps its own frame). -->
<robot name="two_seven_dof_arms">
  <link name="base">
    <inertial>
      <origin xyz="0.05 -0.02 0.1" rpy="0.1 0.2 0.3"/>
      <mass value="400"/>
      <inertia ixx="90" ixy="0" ixz="0" iyy="110" iyz="0" izz="130"/>
    </inertial>
  </link>
  <link name="mount">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="12"/>
      <inertia ixx="0.2" ixy="0" ixz="0" iyy="0.3" iyz="0" izz="0.4"/>
    </inertial>
  </link>
  <joint name="base_to_mount" type="fixed">
    <origin xyz="0 -0.6 0.5" rpy="0 0 -0.4"/>
    <parent link="base"/>
    <child link="mount"/>
  </joint>
  <link name="a1_l1">
    <inertial>
      <origin xyz="0.01 -0.02 0.150" rpy="0.0 0.3 -0.1"/>
      <mass value="3.5"/>
      <inertia ixx="0.0362" ixy="0" ixz="0" iyy="0.0412" iyz="0" izz="0.016"/>
    </inertial>
  </link>
  <joint name="a1_j1" type="revolute">
    <origin xyz="0.7 0.6 0.5" rpy="0 -0.3 0.2"/>
    <parent link="base"/>
    <child link="a1_l1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="100" velocity="1"/>
  </joint>
  <link name="a1_l2">
    <inertial>
      <origin xyz="0.01 -0.02 0.225" rpy="0.1 0.4 -0.2"/>
      <mass value="3.0"/>
      <inertia ixx="0.0606" ixy="0" ixz="0" iyy="0.0656" iyz="0" izz="0.014"/>
    </inertial>
  </link>
  <joint name="a1_j2" type="revolute">
    <origin xyz="0 0.01 0.3" rpy="0 0 0"/>
    <parent link="a1_l1"/>
    <child link="a1_l2"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.9" upper="2.9" effort="100" velocity="1"/>
  </joint>
  <link name="a1_l3">
    <inertial>
      <origin xyz="0.01 -0.02 0.200" rpy="0.2 0.5 -0.3"/>
      <mass value="2.6"/>
      <inertia ixx="0.0447" ixy="0" ixz="0" iyy="0.0497" iyz="0" izz="0.0124"/>
    </inertial>
  </link>
  <joint name="a1_j3" type="revolute">
    <origin xyz="0 0.01 0.45" rpy="0.05 0 0.1"/>
    <parent link="a1_l2"/>
    <child link="a1_l3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="100" velocity="1"/>
  </joint>
  <link name="a1_l4">
    <inertial>
      <origin xyz="0.01 -0.02 0.210" rpy="0.3 0.6 -0.4"/>
      <mass value="2.2"/>
      <inertia ixx="0.0423" ixy="0" ixz="0" iyy="0.0473" iyz="0" izz="0.0108"/>
    </inertial>
  </link>
  <joint name="a1_j4" type="revolute">
    <origin xyz="0 0.01 0.4" rpy="0 0 0"/>
    <parent link="a1_l3"/>
    <child link="a1_l4"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.9" upper="2.9" effort="100" velocity="1"/>
  </joint>
  <link name="a1_l5">
    <inertial>
      <origin xyz="0.01 -0.02 0.175" rpy="0.4 0.0 -0.0"/>
      <mass value="1.8"/>
      <inertia ixx="0.0284" ixy="0" ixz="0" iyy="0.0334" iyz="0" izz="0.0092"/>
    </inertial>
  </link>
  <joint name="a1_j5" type="revolute">
    <origin xyz="0 0.01 0.42" rpy="0.05 0 0.1"/>
    <parent link="a1_l4"/>
    <child link="a1_l5"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="100" velocity="1"/>
  </joint>
  <link name="a1_l6">
    <inertial>
      <origin xyz="0.01 -0.02 0.100" rpy="0.5 0.1 -0.1"/>
      <mass value="1.2"/>
      <inertia ixx="0.014" ixy="0" ixz="0" iyy="0.019" iyz="0" izz="0.0068"/>
    </inertial>
  </link>
  <joint name="a1_j6" type="revolute">
    <origin xyz="0 0.01 0.35" rpy="0 0 0"/>
    <parent link="a1_l5"/>
    <child link="a1_l6"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.9" upper="2.9" effort="100" velocity="1"/>
  </joint>
  <link name="a1_l7">
    <inertial>
      <origin xyz="0.01 -0.02 0.060" rpy="0.6 0.2 -0.2"/>
      <mass value="0.8"/>
      <inertia ixx="0.011" ixy="0" ixz="0" iyy="0.016" iyz="0" izz="0.0052"/>
    </inertial>
  </link>
  <joint name="a1_j7" type="continuous">
    <origin xyz="0 0.01 0.2" rpy="0.05 0 0.1"/>
    <parent link="a1_l6"/>
    <child link="a1_l7"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="a1_tool">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <joint name="a1_tool_joint" type="fixed">
    <origin xyz="0 0 0.12" rpy="0 0.3 0"/>
    <parent link="a1_l7"/>
    <child link="a1_tool"/>
  </joint>
  <link name="a1_hand"/>
  <joint name="a1_hand_joint" type="fixed">
    <origin xyz="0.02 0 0.1" rpy="0.4 -0.2 0.6"/>
    <parent link="a1_tool"/>
    <child link="a1_hand"/>
  </joint>
  <link name="a2_l1">
    <inertial>
      <origin xyz="0.01 -0.02 0.150" rpy="0.0 0.3 -0.1"/>
      <mass value="3.8500000000000005"/>
      <inertia ixx="0.0389" ixy="0" ixz="0" iyy="0.0439" iyz="0" izz="0.0174"/>
    </inertial>
  </link>
  <joint name="a2_j1" type="revolute">
    <origin xyz="0.1 0 0.1" rpy="0.2 0 0"/>
    <parent link="mount"/>
    <child link="a2_l1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="100" velocity="1"/>
  </joint>
  <link name="a2_l2">
    <inertial>
      <origin xyz="0.01 -0.02 0.225" rpy="0.1 0.4 -0.2"/>
      <mass value="3.3000000000000003"/>
      <inertia ixx="0.0657" ixy="0" ixz="0" iyy="0.0707" iyz="0" izz="0.0152"/>
    </inertial>
  </link>
  <joint name="a2_j2" type="revolute">
    <origin xyz="0 0.01 0.3" rpy="0 0 0"/>
    <parent link="a2_l1"/>
    <child link="a2_l2"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.9" upper="2.9" effort="100" velocity="1"/>
  </joint>
  <link name="a2_l3">
    <inertial>
      <origin xyz="0.01 -0.02 0.200" rpy="0.2 0.5 -0.3"/>
      <mass value="2.8600000000000003"/>
      <inertia ixx="0.0481" ixy="0" ixz="0" iyy="0.0531" iyz="0" izz="0.0134"/>
    </inertial>
  </link>
  <joint name="a2_j3" type="revolute">
    <origin xyz="0 0.01 0.45" rpy="0.05 0 0.1"/>
    <parent link="a2_l2"/>
    <child link="a2_l3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="100" velocity="1"/>
  </joint>
  <link name="a2_l4">
    <inertial>
      <origin xyz="0.01 -0.02 0.210" rpy="0.3 0.6 -0.4"/>
      <mass value="2.4200000000000004"/>
      <inertia ixx="0.0456" ixy="0" ixz="0" iyy="0.0506" iyz="0" izz="0.0117"/>
    </inertial>
  </link>
  <joint name="a2_j4" type="revolute">
    <origin xyz="0 0.01 0.4" rpy="0 0 0"/>
    <parent link="a2_l3"/>
    <child link="a2_l4"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.9" upper="2.9" effort="100" velocity="1"/>
  </joint>
  <link name="a2_l5">
    <inertial>
      <origin xyz="0.01 -0.02 0.175" rpy="0.4 0.0 -0.0"/>
      <mass value="1.9800000000000002"/>
      <inertia ixx="0.0302" ixy="0" ixz="0" iyy="0.0352" iyz="0" izz="0.0099"/>
    </inertial>
  </link>
  <joint name="a2_j5" type="revolute">
    <origin xyz="0 0.01 0.42" rpy="0.05 0 0.1"/>
    <parent link="a2_l4"/>
    <child link="a2_l5"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="100" velocity="1"/>
  </joint>
  <link name="a2_l6">
    <inertial>
      <origin xyz="0.01 -0.02 0.100" rpy="0.5 0.1 -0.1"/>
      <mass value="1.32"/>
      <inertia ixx="0.0144" ixy="0" ixz="0" iyy="0.0194" iyz="0" izz="0.0073"/>
    </inertial>
  </link>
  <joint name="a2_j6" type="revolute">
    <origin xyz="0 0.01 0.35" rpy="0 0 0"/>
    <parent link="a2_l5"/>
    <child link="a2_l6"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.9" upper="2.9" effort="100" velocity="1"/>
  </joint>
  <link name="a2_l7">
    <inertial>
      <origin xyz="0.01 -0.02 0.060" rpy="0.6 0.2 -0.2"/>
      <mass value="0.8800000000000001"/>
      <inertia ixx="0.0111" ixy="0" ixz="0" iyy="0.0161" iyz="0" izz="0.0055"/>
    </inertial>
  </link>
  <joint name="a2_j7" type="continuous">
    <origin xyz="0 0.01 0.2" rpy="0.05 0 0.1"/>
    <parent link="a2_l6"/>
    <child link="a2_l7"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="a2_tool">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <joint name="a2_tool_joint" type="fixed">
    <origin xyz="0 0 0.12" rpy="0 0.3 0"/>
    <parent link="a2_l7"/>
    <child link="a2_tool"/>
  </joint>
  <link name="a2_hand"/>
  <joint name="a2_hand_joint" type="fixed">
    <origin xyz="0.02 0 0.1" rpy="0.4 -0.2 0.6"/>
    <parent link="a2_tool"/>
    <child link="a2_hand"/>
  </joint>
</robot>
