# HRP-2Kai upper body (our URDF: data/raw/robots/hrp2kai/, after the authors' simplified
# kinematics in facts §2.1; the body boxes are estimates). World frame = the waist-yaw origin.
# 7 joints per arm; waist yaw and head locked. Hands: the HRP-5P hand model (facts §4.3).
defaults:
  - override /gripper@_global_.gripper: hrp5p_hand  # the gripper on both arms (cfg.gripper)
  - _self_
name: hrp2kai
urdf: data/raw/robots/hrp2kai/hrp2kai.urdf
disabled_pairs: data/raw/robots/hrp2kai/disabled_pairs.txt
arms:
  right:
    joints: [RARM_JOINT0, RARM_JOINT1, RARM_JOINT2, RARM_JOINT3, RARM_JOINT4, RARM_JOINT5, RARM_JOINT6]
    flange: RARM_flange
    home: [0.785398, -0.436332, -0.785398, -2.268928, 0.0, 0.785398, 0.0]  # PH initjnts, deg [45, -25, -45, -130, 0, 45, 0]
  left:
    joints: [LARM_JOINT0, LARM_JOINT1, LARM_JOINT2, LARM_JOINT3, LARM_JOINT4, LARM_JOINT5, LARM_JOINT6]
    flange: LARM_flange
    home: [0.785398, 0.436332, 0.785398, -2.268928, 0.0, -0.785398, 0.0]  # deg [45, 25, 45, -130, 0, -45, 0]
locked:
  CHEST_JOINT0: 0.0
  HEAD_JOINT0: 0.0
  HEAD_JOINT1: 0.0
# table: the authors' HRP2Kai table is 200 mm below the base frame; centre and size chosen where both arms reach top-down
# grasps (checked with IK + collision); the hand-over box likewise for side grasps.
table:
  height_m: -0.2
  center_xy_m: [0.35, 0.0]
  size_xy_m: [0.4, 0.9]
  thickness_m: 0.05
handover_box:  # world frame, metres
  min_m: [0.3, -0.1, 0.0]
  max_m: [0.5, 0.1, 0.4]
