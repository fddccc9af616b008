<?xml version="1.0"?>
<!-- Kawada NEXTAGE OPEN, authored from the joint table (facts §1.1) with primitive collision geometry (§1.2); flange 53 mm beyond JOINT5 (PH adapter) -->
<robot name="nextage">
  <link name="WAIST">
    <inertial><mass value="10"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision name="box_0">
      <origin xyz="-0.183 0 -0.56" rpy="0 0 0"/>
      <geometry><box size="0.588 0.588 0.82"/></geometry>
    </collision>
    <collision name="box_1">
      <origin xyz="-0.0635 0 0.04" rpy="0 0 0"/>
      <geometry><box size="0.247 0.18 0.38"/></geometry>
    </collision>
  </link>
  <link name="CHEST_JOINT0_Link">
    <inertial><mass value="3"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision name="box_0">
      <origin xyz="-0.051 0 0.392" rpy="0 0 0"/>
      <geometry><box size="0.272 0.2 0.324"/></geometry>
    </collision>
  </link>
  <link name="HEAD_JOINT0_Link">
    <inertial><mass value="0.318"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision name="box_0">
      <origin xyz="-0.0125 0.007 -0.0025" rpy="0 0 0"/>
      <geometry><box size="0.083 0.072 0.051"/></geometry>
    </collision>
  </link>
  <link name="HEAD_JOINT1_Link">
    <inertial><mass value="0.081"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision name="box_0">
      <origin xyz="-0.0355 0 0.084" rpy="0 0 0"/>
      <geometry><box size="0.239 0.218 0.208"/></geometry>
    </collision>
  </link>
  <link name="LARM_JOINT0_Link">
    <inertial><mass value="1.326"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision name="capsule_0">
      <origin xyz="-0.0015 0.007 0.017" rpy="0 0 0"/>
      <geometry><cylinder radius="0.047" length="0.062"/></geometry>
    </collision>
  </link>
  <link name="LARM_JOINT1_Link">
    <inertial><mass value="1.149"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision name="capsule_0">
      <origin xyz="-0.0175 0.1105 -0.122" rpy="0 2.955225753 2.911688225"/>
      <geometry><cylinder radius="0.065" length="0.260511036"/></geometry>
    </collision>
  </link>
  <link name="LARM_JOINT2_Link">
    <inertial><mass value="0.578"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision name="capsule_0">
      <origin xyz="-0.017 0.02 -0.059" rpy="0 0 0"/>
      <geometry><cylinder radius="0.052" length="0.082"/></geometry>
    </collision>
  </link>
  <link name="LARM_JOINT3_Link">
    <inertial><mass value="0.457"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision name="capsule_0">
      <origin xyz="0 0.013 -0.199" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.038"/></geometry>
    </collision>
  </link>
  <link name="LARM_JOINT4_Link">
    <inertial><mass value="0.418"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision name="capsule_0">
      <origin xyz="-0.004 0.022 -0.047" rpy="0 0 0"/>
      <geometry><cylinder radius="0.038" length="0.066"/></geometry>
    </collision>
  </link>
  <link name="LARM_JOINT5_Link">
    <inertial><mass value="1.052"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision name="cylinder_0">
      <origin xyz="-0.0075 0 0" rpy="0 1.570796327 3.141592654"/>
      <geometry><cylinder radius="0.04" length="0.091"/></geometry>
    </collision>
  </link>
  <link name="LARM_flange">
    <inertial><mass value="0.01"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <link name="RARM_JOINT0_Link">
    <inertial><mass value="1.326"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision name="capsule_0">
      <origin xyz="-0.0015 -0.007 0.017" rpy="0 0 0"/>
      <geometry><cylinder radius="0.047" length="0.062"/></geometry>
    </collision>
  </link>
  <link name="RARM_JOINT1_Link">
    <inertial><mass value="1.149"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision name="capsule_0">
      <origin xyz="-0.0175 -0.1105 -0.122" rpy="0 2.955225753 -2.911688225"/>
      <geometry><cylinder radius="0.065" length="0.260511036"/></geometry>
    </collision>
  </link>
  <link name="RARM_JOINT2_Link">
    <inertial><mass value="0.578"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision name="capsule_0">
      <origin xyz="-0.017 -0.02 -0.059" rpy="0 0 0"/>
      <geometry><cylinder radius="0.052" length="0.082"/></geometry>
    </collision>
  </link>
  <link name="RARM_JOINT3_Link">
    <inertial><mass value="0.457"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision name="capsule_0">
      <origin xyz="0 -0.013 -0.199" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.038"/></geometry>
    </collision>
  </link>
  <link name="RARM_JOINT4_Link">
    <inertial><mass value="0.418"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision name="capsule_0">
      <origin xyz="-0.004 -0.022 -0.047" rpy="0 0 0"/>
      <geometry><cylinder radius="0.038" length="0.066"/></geometry>
    </collision>
  </link>
  <link name="RARM_JOINT5_Link">
    <inertial><mass value="1.052"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision name="cylinder_0">
      <origin xyz="-0.0075 0 0" rpy="0 1.570796327 -3.141592654"/>
      <geometry><cylinder radius="0.04" length="0.091"/></geometry>
    </collision>
  </link>
  <link name="RARM_flange">
    <inertial><mass value="0.01"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <joint name="CHEST_JOINT0" type="revolute">
    <parent link="WAIST"/><child link="CHEST_JOINT0_Link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.84489" upper="2.84489" effort="100" velocity="0.5"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="HEAD_JOINT0" type="revolute">
    <parent link="CHEST_JOINT0_Link"/><child link="HEAD_JOINT0_Link"/>
    <origin xyz="0 0 0.5695" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.22173" upper="1.22173" effort="100" velocity="0.5"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="HEAD_JOINT1" type="revolute">
    <parent link="HEAD_JOINT0_Link"/><child link="HEAD_JOINT1_Link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.349066" upper="1.22173" effort="100" velocity="0.5"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="LARM_JOINT0" type="revolute">
    <parent link="CHEST_JOINT0_Link"/><child link="LARM_JOINT0_Link"/>
    <origin xyz="0 0.145 0.370296" rpy="-0.261799 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.53589" upper="1.53589" effort="150" velocity="0.5"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="LARM_JOINT1" type="revolute">
    <parent link="LARM_JOINT0_Link"/><child link="LARM_JOINT1_Link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.44346" upper="1.0472" effort="200" velocity="0.5"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="LARM_JOINT2" type="revolute">
    <parent link="LARM_JOINT1_Link"/><child link="LARM_JOINT2_Link"/>
    <origin xyz="0 0.095 -0.25" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.75762" upper="0" effort="100" velocity="0.5"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="LARM_JOINT3" type="revolute">
    <parent link="LARM_JOINT2_Link"/><child link="LARM_JOINT3_Link"/>
    <origin xyz="-0.03 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.8326" upper="2.87979" effort="100" velocity="0.5"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="LARM_JOINT4" type="revolute">
    <parent link="LARM_JOINT3_Link"/><child link="LARM_JOINT4_Link"/>
    <origin xyz="0 0 -0.235" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.74533" upper="1.74533" effort="100" velocity="0.5"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="LARM_JOINT5" type="revolute">
    <parent link="LARM_JOINT4_Link"/><child link="LARM_JOINT5_Link"/>
    <origin xyz="-0.047 0 -0.09" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.84489" upper="2.84489" effort="100" velocity="0.5"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="LARM_flange_joint" type="fixed">
    <parent link="LARM_JOINT5_Link"/><child link="LARM_flange"/>
    <origin xyz="-0.053 0 0" rpy="0 -1.570796327 0"/>
  </joint>
  <joint name="RARM_JOINT0" type="revolute">
    <parent link="CHEST_JOINT0_Link"/><child link="RARM_JOINT0_Link"/>
    <origin xyz="0 -0.145 0.370296" rpy="0.261799 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.53589" upper="1.53589" effort="150" velocity="0.5"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="RARM_JOINT1" type="revolute">
    <parent link="RARM_JOINT0_Link"/><child link="RARM_JOINT1_Link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.44346" upper="1.0472" effort="200" velocity="0.5"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="RARM_JOINT2" type="revolute">
    <parent link="RARM_JOINT1_Link"/><child link="RARM_JOINT2_Link"/>
    <origin xyz="0 -0.095 -0.25" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.75762" upper="0" effort="100" velocity="0.5"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="RARM_JOINT3" type="revolute">
    <parent link="RARM_JOINT2_Link"/><child link="RARM_JOINT3_Link"/>
    <origin xyz="-0.03 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.87979" upper="1.8326" effort="100" velocity="0.5"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="RARM_JOINT4" type="revolute">
    <parent link="RARM_JOINT3_Link"/><child link="RARM_JOINT4_Link"/>
    <origin xyz="0 0 -0.235" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.74533" upper="1.74533" effort="100" velocity="0.5"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="RARM_JOINT5" type="revolute">
    <parent link="RARM_JOINT4_Link"/><child link="RARM_JOINT5_Link"/>
    <origin xyz="-0.047 0 -0.09" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.84489" upper="2.84489" effort="100" velocity="0.5"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="RARM_flange_joint" type="fixed">
    <parent link="RARM_JOINT5_Link"/><child link="RARM_flange"/>
    <origin xyz="-0.053 0 0" rpy="0 -1.570796327 0"/>
  </joint>
</robot>
