<?xml version="1.0"?>
<!-- HRP-5P upper body after the authors' simplified kinematics (facts §2.2); body boxes are estimates; flange = hand frame (TCP 172.7 mm beyond it) -->
<robot name="hrp5p">
  <link name="WAIST">
    <inertial><mass value="30"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision name="box_0">
      <origin xyz="0 0 -0.075" rpy="0 0 0"/>
      <geometry><box size="0.26 0.32 0.25"/></geometry>
    </collision>
    <collision name="box_1">
      <origin xyz="0 0 -0.575" rpy="0 0 0"/>
      <geometry><box size="0.24 0.34 0.75"/></geometry>
    </collision>
  </link>
  <link name="WY_Link">
    <inertial><mass value="30"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision name="box_0">
      <origin xyz="0.02 0 0.3" rpy="0 0 0"/>
      <geometry><box size="0.28 0.28 0.4"/></geometry>
    </collision>
    <collision name="box_1">
      <origin xyz="0.02 0 0.55" rpy="0 0 0"/>
      <geometry><box size="0.24 0.16 0.1"/></geometry>
    </collision>
    <collision name="box_2">
      <origin xyz="-0.21 0 0.35" rpy="0 0 0"/>
      <geometry><box size="0.18 0.28 0.4"/></geometry>
    </collision>
  </link>
  <link name="HY_Link">
    <inertial><mass value="0.2"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <link name="HP_Link">
    <inertial><mass value="3"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision name="box_0">
      <origin xyz="0.005 0 0.12" rpy="0 0 0"/>
      <geometry><box size="0.21 0.2 0.24"/></geometry>
    </collision>
  </link>
  <link name="LSC_Link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision name="cylinder_0">
      <origin xyz="0 0.07 0" rpy="0 1.570796327 1.570796327"/>
      <geometry><cylinder radius="0.06" length="0.06"/></geometry>
    </collision>
  </link>
  <link name="LSP_Link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <link name="LSR_Link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision name="cylinder_0">
      <origin xyz="0 0.015 0" rpy="0 1.570796327 1.570796327"/>
      <geometry><cylinder radius="0.065" length="0.05"/></geometry>
    </collision>
  </link>
  <link name="LSY_Link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision name="capsule_0">
      <origin xyz="0.0275 0 -0.16" rpy="0 2.971043489 0"/>
      <geometry><cylinder radius="0.058" length="0.182649938"/></geometry>
    </collision>
  </link>
  <link name="LEP_Link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision name="capsule_0">
      <origin xyz="-0.0235 0 -0.135" rpy="0 2.973625097 3.141592654"/>
      <geometry><cylinder radius="0.052" length="0.23328309"/></geometry>
    </collision>
  </link>
  <link name="LWRY_Link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <link name="LWRR_Link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <link name="LWRP_Link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision name="cylinder_0">
      <origin xyz="0 0.003502 -0.0336245" rpy="0 3.037816556 1.570796327"/>
      <geometry><cylinder radius="0.04" length="0.06761275"/></geometry>
    </collision>
  </link>
  <link name="LHDY_Link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <link name="L_flange">
    <inertial><mass value="0.01"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <link name="RSC_Link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision name="cylinder_0">
      <origin xyz="0 -0.07 0" rpy="0 1.570796327 -1.570796327"/>
      <geometry><cylinder radius="0.06" length="0.06"/></geometry>
    </collision>
  </link>
  <link name="RSP_Link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <link name="RSR_Link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision name="cylinder_0">
      <origin xyz="0 -0.015 0" rpy="0 1.570796327 -1.570796327"/>
      <geometry><cylinder radius="0.065" length="0.05"/></geometry>
    </collision>
  </link>
  <link name="RSY_Link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision name="capsule_0">
      <origin xyz="0.0275 0 -0.16" rpy="0 2.971043489 0"/>
      <geometry><cylinder radius="0.058" length="0.182649938"/></geometry>
    </collision>
  </link>
  <link name="REP_Link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision name="capsule_0">
      <origin xyz="-0.0235 0 -0.135" rpy="0 2.973625097 -3.141592654"/>
      <geometry><cylinder radius="0.052" length="0.23328309"/></geometry>
    </collision>
  </link>
  <link name="RWRY_Link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <link name="RWRR_Link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <link name="RWRP_Link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision name="cylinder_0">
      <origin xyz="0 -0.003502 -0.0336245" rpy="0 3.037816556 -1.570796327"/>
      <geometry><cylinder radius="0.04" length="0.06761275"/></geometry>
    </collision>
  </link>
  <link name="RHDY_Link">
    <inertial><mass value="1"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <link name="R_flange">
    <inertial><mass value="0.01"/><origin xyz="0 0 0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <joint name="WY" type="revolute">
    <parent link="WAIST"/><child link="WY_Link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.047197551" upper="1.047197551" effort="100" velocity="1"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="HY" type="revolute">
    <parent link="WY_Link"/><child link="HY_Link"/>
    <origin xyz="0.03 0 0.63" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.047197551" upper="1.047197551" effort="100" velocity="1"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="HP" type="revolute">
    <parent link="HY_Link"/><child link="HP_Link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.523598776" upper="0.785398163" effort="100" velocity="1"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="LSC" type="revolute">
    <parent link="WY_Link"/><child link="LSC_Link"/>
    <origin xyz="0.032 0.08 0.542" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.047197551" upper="0.34906585" effort="100" velocity="2"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="LSP" type="revolute">
    <parent link="LSC_Link"/><child link="LSP_Link"/>
    <origin xyz="0 0.13 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.490658504" upper="1.221730476" effort="100" velocity="2"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="LSR" type="revolute">
    <parent link="LSP_Link"/><child link="LSR_Link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.436332313" upper="1.658062789" effort="100" velocity="2"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="LSY" type="revolute">
    <parent link="LSR_Link"/><child link="LSY_Link"/>
    <origin xyz="0 0.02 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.094395102" upper="1.605702912" effort="100" velocity="2"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="LEP" type="revolute">
    <parent link="LSY_Link"/><child link="LEP_Link"/>
    <origin xyz="0.05 0 -0.295804" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.141592654" upper="-0.300196631" effort="100" velocity="2"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="LWRY" type="revolute">
    <parent link="LEP_Link"/><child link="LWRY_Link"/>
    <origin xyz="-0.05 0 -0.295804" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.176499239" upper="2.129301687" effort="100" velocity="2"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="LWRR" type="revolute">
    <parent link="LWRY_Link"/><child link="LWRR_Link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.221730476" upper="0.820304748" effort="100" velocity="2"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="LWRP" type="revolute">
    <parent link="LWRR_Link"/><child link="LWRP_Link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.733038286" upper="0.733038286" effort="100" velocity="2"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="LHDY" type="revolute">
    <parent link="LWRP_Link"/><child link="LHDY_Link"/>
    <origin xyz="0 0.007004 -0.067249" rpy="-1.570796327 -0.785398163 1.570796327"/>
    <axis xyz="1 0 0"/>
    <limit lower="-5.235987756" upper="5.235987756" effort="100" velocity="2"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="L_flange_joint" type="fixed">
    <parent link="LHDY_Link"/><child link="L_flange"/>
    <origin xyz="0 0 0" rpy="0 -1.570796327 0"/>
  </joint>
  <joint name="RSC" type="revolute">
    <parent link="WY_Link"/><child link="RSC_Link"/>
    <origin xyz="0.032 -0.08 0.542" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.34906585" upper="1.047197551" effort="100" velocity="2"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="RSP" type="revolute">
    <parent link="RSC_Link"/><child link="RSP_Link"/>
    <origin xyz="0 -0.13 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.490658504" upper="1.221730476" effort="100" velocity="2"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="RSR" type="revolute">
    <parent link="RSP_Link"/><child link="RSR_Link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.658062789" upper="0.436332313" effort="100" velocity="2"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="RSY" type="revolute">
    <parent link="RSR_Link"/><child link="RSY_Link"/>
    <origin xyz="0 -0.02 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.605702912" upper="2.094395102" effort="100" velocity="2"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="REP" type="revolute">
    <parent link="RSY_Link"/><child link="REP_Link"/>
    <origin xyz="0.05 0 -0.295804" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.141592654" upper="-0.300196631" effort="100" velocity="2"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="RWRY" type="revolute">
    <parent link="REP_Link"/><child link="RWRY_Link"/>
    <origin xyz="-0.05 0 -0.295804" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.129301687" upper="3.176499239" effort="100" velocity="2"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="RWRR" type="revolute">
    <parent link="RWRY_Link"/><child link="RWRR_Link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.820304748" upper="1.221730476" effort="100" velocity="2"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="RWRP" type="revolute">
    <parent link="RWRR_Link"/><child link="RWRP_Link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.733038286" upper="0.733038286" effort="100" velocity="2"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="RHDY" type="revolute">
    <parent link="RWRP_Link"/><child link="RHDY_Link"/>
    <origin xyz="0 -0.007004 -0.067249" rpy="1.570796327 -0.785398163 -1.570796327"/>
    <axis xyz="1 0 0"/>
    <limit lower="-5.235987756" upper="5.235987756" effort="100" velocity="2"/>
    <dynamics damping="0.2"/>
  </joint>
  <joint name="R_flange_joint" type="fixed">
    <parent link="RHDY_Link"/><child link="R_flange"/>
    <origin xyz="0 0 0" rpy="0 -1.570796327 0"/>
  </joint>
</robot>
