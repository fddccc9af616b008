# Kawada NEXTAGE OPEN (our URDF: data/raw/robots/nextage/, authored from facts §1.1-1.2).
# World frame = the URDF root WAIST (0.97 m above the floor), x forward, y left, z up.
# Grippers: Robotiq 2F-85 on a 53 mm adapter, as in the paper's Nextage runs (PH rtq85nm).
defaults:
  - override /gripper@_global_.gripper: robotiq85  # the gripper on both arms (cfg.gripper)
  - _self_
name: nextage
urdf: data/raw/robots/nextage/nextage.urdf
disabled_pairs: data/raw/robots/nextage/disabled_pairs.txt
arms:
  right:
    joints: [RARM_JOINT0, RARM_JOINT1, RARM_JOINT2, RARM_JOINT3, RARM_JOINT4, RARM_JOINT5]
    flange: RARM_flange
    home: [-0.261799, 0.0, -2.495821, 0.0, 0.0, 0.0]  # PH init pose, deg [-15, 0, -143, 0, 0, 0]
  left:
    joints: [LARM_JOINT0, LARM_JOINT1, LARM_JOINT2, LARM_JOINT3, LARM_JOINT4, LARM_JOINT5]
    flange: LARM_flange
    home: [0.261799, 0.0, -2.495821, 0.0, 0.0, 0.0]  # deg [15, 0, -143, 0, 0, 0]
locked:  # rad; held during planning
  CHEST_JOINT0: 0.0
  HEAD_JOINT0: 0.0
  HEAD_JOINT1: 0.0
# table: the authors' Nextage table top is 55 mm below WAIST; centre and size chosen where both arms reach top-down
# grasps (checked with IK + collision); the hand-over box likewise for side grasps.
table:
  height_m: -0.055
  center_xy_m: [0.35, 0.0]
  size_xy_m: [0.4, 0.9]
  thickness_m: 0.05
handover_box:  # world frame, metres
  min_m: [0.3, -0.1, 0.1]
  max_m: [0.5, 0.1, 0.4]
