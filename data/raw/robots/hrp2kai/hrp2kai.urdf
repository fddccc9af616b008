<?xml version="1.0"?>
<!-- HRP-2Kai upper body after the authors' simplified kinematics (facts §2.1); body boxes are estimates; flange 27.3 mm beyond the wrist centre -->
<robot name="hrp2kai">
  <link name="WAIST">
    <inertial><mass value="20"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision name="box_0">
      <origin xyz="0 0 -0.08" rpy="0 0 0"/>
      <geometry><box size="0.22 0.26 0.16"/></geometry>
    </collision>
    <collision name="box_1">
      <origin xyz="0 0 -0.48" rpy="0 0 0"/>
      <geometry><box size="0.22 0.26 0.64"/></geometry>
    </collision>
  </link>
  <link name="CHEST_JOINT0_Link">
    <inertial><mass value="15"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision name="box_0">
      <origin xyz="-0.005 0 0.15" rpy="0 0 0"/>
      <geometry><box size="0.23 0.3 0.3"/></geometry>
    </collision>
    <collision name="box_1">
      <origin xyz="-0.18 0 0.17" rpy="0 0 0"/>
      <geometry><box size="0.12 0.24 0.24"/></geometry>
    </collision>
  </link>
  <link name="HEAD_JOINT0_Link">
    <inertial><mass value="0.2"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <link name="HEAD_JOINT1_Link">
    <inertial><mass value="1.5"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision name="box_0">
      <origin xyz="-0.005 0 0.1" rpy="0 0 0"/>
      <geometry><box size="0.19 0.17 0.2"/></geometry>
    </collision>
  </link>
  <link name="LARM_JOINT0_Link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision name="cylinder_0">
      <origin xyz="0 0 0" rpy="0 1.570796327 1.570796327"/>
      <geometry><cylinder radius="0.06" length="0.06"/></geometry>
    </collision>
  </link>
  <link name="LARM_JOINT1_Link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <link name="LARM_JOINT2_Link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision name="capsule_0">
      <origin xyz="0 0 -0.16" rpy="0 3.141592654 0"/>
      <geometry><cylinder radius="0.055" length="0.18"/></geometry>
    </collision>
  </link>
  <link name="LARM_JOINT3_Link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision name="capsule_0">
      <origin xyz="0 0 -0.095" rpy="0 3.141592654 0"/>
      <geometry><cylinder radius="0.05" length="0.19"/></geometry>
    </collision>
  </link>
  <link name="LARM_JOINT4_Link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <link name="LARM_JOINT5_Link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision name="sphere_0">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.045"/></geometry>
    </collision>
  </link>
  <link name="LARM_JOINT6_Link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision name="cylinder_0">
      <origin xyz="-0.01365 0 0" rpy="0 1.570796327 3.141592654"/>
      <geometry><cylinder radius="0.04" length="0.0273"/></geometry>
    </collision>
  </link>
  <link name="LARM_flange">
    <inertial><mass value="0.01"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <link name="RARM_JOINT0_Link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision name="cylinder_0">
      <origin xyz="0 0 0" rpy="0 1.570796327 -1.570796327"/>
      <geometry><cylinder radius="0.06" length="0.06"/></geometry>
    </collision>
  </link>
  <link name="RARM_JOINT1_Link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <link name="RARM_JOINT2_Link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision name="capsule_0">
      <origin xyz="0 0 -0.16" rpy="0 3.141592654 0"/>
      <geometry><cylinder radius="0.055" length="0.18"/></geometry>
    </collision>
  </link>
  <link name="RARM_JOINT3_Link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision name="capsule_0">
      <origin xyz="0 0 -0.095" rpy="0 3.141592654 0"/>
      <geometry><cylinder radius="0.05" length="0.19"/></geometry>
    </collision>
  </link>
  <link name="RARM_JOINT4_Link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <link name="RARM_JOINT5_Link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision name="sphere_0">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.045"/></geometry>
    </collision>
  </link>
  <link name="RARM_JOINT6_Link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision name="cylinder_0">
      <origin xyz="-0.01365 0 0" rpy="0 1.570796327 -3.141592654"/>
      <geometry><cylinder radius="0.04" length="0.0273"/></geometry>
    </collision>
  </link>
  <link name="RARM_flange">
    <inertial><mass value="0.01"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <joint name="CHEST_JOINT0" type="revolute">
    <parent link="WAIST"/><child link="CHEST_JOINT0_Link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.785398163" upper="0.785398163" effort="100" velocity="1"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="HEAD_JOINT0" type="revolute">
    <parent link="CHEST_JOINT0_Link"/><child link="HEAD_JOINT0_Link"/>
    <origin xyz="0 0 0.33" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.785398163" upper="0.785398163" effort="100" velocity="1"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="HEAD_JOINT1" type="revolute">
    <parent link="HEAD_JOINT0_Link"/><child link="HEAD_JOINT1_Link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.523598776" upper="0.785398163" effort="100" velocity="1"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="LARM_JOINT0" type="revolute">
    <parent link="CHEST_JOINT0_Link"/><child link="LARM_JOINT0_Link"/>
    <origin xyz="0.008 0.25 0.181" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.141592654" upper="1.047197551" effort="100" velocity="2"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="LARM_JOINT1" type="revolute">
    <parent link="LARM_JOINT0_Link"/><child link="LARM_JOINT1_Link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.174532925" upper="1.570796327" effort="100" velocity="2"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="LARM_JOINT2" type="revolute">
    <parent link="LARM_JOINT1_Link"/><child link="LARM_JOINT2_Link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.605702912" upper="1.605702912" effort="100" velocity="2"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="LARM_JOINT3" type="revolute">
    <parent link="LARM_JOINT2_Link"/><child link="LARM_JOINT3_Link"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.391101075" upper="0.034906585" effort="100" velocity="2"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="LARM_JOINT4" type="revolute">
    <parent link="LARM_JOINT3_Link"/><child link="LARM_JOINT4_Link"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.850049007" upper="1.850049007" effort="100" velocity="2"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="LARM_JOINT5" type="revolute">
    <parent link="LARM_JOINT4_Link"/><child link="LARM_JOINT5_Link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.954768762" upper="1.954768762" effort="100" velocity="2"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="LARM_JOINT6" type="revolute">
    <parent link="LARM_JOINT5_Link"/><child link="LARM_JOINT6_Link"/>
    <origin xyz="0 0 0" rpy="0 -1.570796327 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.652900463" upper="2.652900463" effort="100" velocity="2"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="LARM_flange_joint" type="fixed">
    <parent link="LARM_JOINT6_Link"/><child link="LARM_flange"/>
    <origin xyz="-0.0273 0 0" rpy="0 -1.570796327 0"/>
  </joint>
  <joint name="RARM_JOINT0" type="revolute">
    <parent link="CHEST_JOINT0_Link"/><child link="RARM_JOINT0_Link"/>
    <origin xyz="0.008 -0.25 0.181" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.141592654" upper="1.047197551" effort="100" velocity="2"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="RARM_JOINT1" type="revolute">
    <parent link="RARM_JOINT0_Link"/><child link="RARM_JOINT1_Link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.570796327" upper="0.174532925" effort="100" velocity="2"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="RARM_JOINT2" type="revolute">
    <parent link="RARM_JOINT1_Link"/><child link="RARM_JOINT2_Link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.605702912" upper="1.605702912" effort="100" velocity="2"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="RARM_JOINT3" type="revolute">
    <parent link="RARM_JOINT2_Link"/><child link="RARM_JOINT3_Link"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.391101075" upper="0.034906585" effort="100" velocity="2"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="RARM_JOINT4" type="revolute">
    <parent link="RARM_JOINT3_Link"/><child link="RARM_JOINT4_Link"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.850049007" upper="1.850049007" effort="100" velocity="2"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="RARM_JOINT5" type="revolute">
    <parent link="RARM_JOINT4_Link"/><child link="RARM_JOINT5_Link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.954768762" upper="1.954768762" effort="100" velocity="2"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="RARM_JOINT6" type="revolute">
    <parent link="RARM_JOINT5_Link"/><child link="RARM_JOINT6_Link"/>
    <origin xyz="0 0 0" rpy="0 -1.570796327 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.652900463" upper="2.652900463" effort="100" velocity="2"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="RARM_flange_joint" type="fixed">
    <parent link="RARM_JOINT6_Link"/><child link="RARM_flange"/>
    <origin xyz="-0.0273 0 0" rpy="0 -1.570796327 0"/>
  </joint>
</robot>
