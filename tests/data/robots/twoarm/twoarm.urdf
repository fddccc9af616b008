<?xml version="1.0"?>
<!-- A small two-arm test robot (project-authored): 2 x 6 revolute joints. -->
<robot name="twoarm">
  <link name="base"><collision><origin xyz="0 0 0.2"/><geometry><box size="0.2 0.2 0.6"/></geometry></collision></link>
  <link name="head"><collision><origin xyz="0 0 0.1"/><geometry><sphere radius="0.08"/></geometry></collision></link>
  <joint name="neck" type="revolute"><parent link="base"/><child link="head"/><origin xyz="0 0 0.55"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  <link name="r_link1"></link>
  <joint name="r_j1" type="revolute"><parent link="base"/><child link="r_link1"/><origin xyz="0 -0.2 0.5"/><axis xyz="0 0 1"/><limit lower="-2.5" upper="2.5" effort="10" velocity="1"/></joint>
  <link name="r_link2"><collision name="capsule_upper"><origin xyz="0 0 -0.15"/><geometry><cylinder radius="0.04" length="0.2"/></geometry></collision></link>
  <joint name="r_j2" type="revolute"><parent link="r_link1"/><child link="r_link2"/><origin xyz="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.0" upper="2.0" effort="10" velocity="1"/></joint>
  <link name="r_link3"><collision name="capsule_fore"><origin xyz="0 0 -0.12"/><geometry><cylinder radius="0.035" length="0.15"/></geometry></collision></link>
  <joint name="r_j3" type="revolute"><parent link="r_link2"/><child link="r_link3"/><origin xyz="0 0 -0.3"/><axis xyz="0 1 0"/><limit lower="-2.5" upper="2.5" effort="10" velocity="1"/></joint>
  <link name="r_link4"></link>
  <joint name="r_j4" type="revolute"><parent link="r_link3"/><child link="r_link4"/><origin xyz="0 0 -0.25"/><axis xyz="0 0 1"/><limit lower="-2.5" upper="2.5" effort="10" velocity="1"/></joint>
  <link name="r_link5"></link>
  <joint name="r_j5" type="revolute"><parent link="r_link4"/><child link="r_link5"/><origin xyz="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.0" upper="2.0" effort="10" velocity="1"/></joint>
  <link name="r_link6"><collision><origin xyz="0 0 -0.025"/><geometry><cylinder radius="0.03" length="0.05"/></geometry></collision></link>
  <joint name="r_j6" type="revolute"><parent link="r_link5"/><child link="r_link6"/><origin xyz="0 0 0"/><axis xyz="0 0 1"/><limit lower="-3.0" upper="3.0" effort="10" velocity="1"/></joint>
  <link name="r_tool"/>
  <joint name="r_tool_joint" type="fixed"><parent link="r_link6"/><child link="r_tool"/><origin xyz="0 0 -0.05" rpy="3.14159265358979 0 0"/></joint>
  <link name="l_link1"></link>
  <joint name="l_j1" type="revolute"><parent link="base"/><child link="l_link1"/><origin xyz="0 0.2 0.5"/><axis xyz="0 0 1"/><limit lower="-2.5" upper="2.5" effort="10" velocity="1"/></joint>
  <link name="l_link2"><collision name="capsule_upper"><origin xyz="0 0 -0.15"/><geometry><cylinder radius="0.04" length="0.2"/></geometry></collision></link>
  <joint name="l_j2" type="revolute"><parent link="l_link1"/><child link="l_link2"/><origin xyz="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.0" upper="2.0" effort="10" velocity="1"/></joint>
  <link name="l_link3"><collision name="capsule_fore"><origin xyz="0 0 -0.12"/><geometry><cylinder radius="0.035" length="0.15"/></geometry></collision></link>
  <joint name="l_j3" type="revolute"><parent link="l_link2"/><child link="l_link3"/><origin xyz="0 0 -0.3"/><axis xyz="0 1 0"/><limit lower="-2.5" upper="2.5" effort="10" velocity="1"/></joint>
  <link name="l_link4"></link>
  <joint name="l_j4" type="revolute"><parent link="l_link3"/><child link="l_link4"/><origin xyz="0 0 -0.25"/><axis xyz="0 0 1"/><limit lower="-2.5" upper="2.5" effort="10" velocity="1"/></joint>
  <link name="l_link5"></link>
  <joint name="l_j5" type="revolute"><parent link="l_link4"/><child link="l_link5"/><origin xyz="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.0" upper="2.0" effort="10" velocity="1"/></joint>
  <link name="l_link6"><collision><origin xyz="0 0 -0.025"/><geometry><cylinder radius="0.03" length="0.05"/></geometry></collision></link>
  <joint name="l_j6" type="revolute"><parent link="l_link5"/><child link="l_link6"/><origin xyz="0 0 0"/><axis xyz="0 0 1"/><limit lower="-3.0" upper="3.0" effort="10" velocity="1"/></joint>
  <link name="l_tool"/>
  <joint name="l_tool_joint" type="fixed"><parent link="l_link6"/><child link="l_tool"/><origin xyz="0 0 -0.05" rpy="3.14159265358979 0 0"/></joint>
</robot>
