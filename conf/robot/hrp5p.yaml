# HRP-5P upper body (our URDF: data/raw/robots/hrp5p/, after the authors' simplified
# kinematics in facts §2.2; the body boxes are estimates). World frame = the waist-yaw origin
# (0.95 m above the floor). 9 joints per arm; waist yaw and head locked. HRP-5P hands (§4.3).
defaults:
  - override /gripper@_global_.gripper: hrp5p_hand  # the gripper on both arms (cfg.gripper)
  - _self_
name: hrp5p
urdf: data/raw/robots/hrp5p/hrp5p.urdf
disabled_pairs: data/raw/robots/hrp5p/disabled_pairs.txt
arms:
  right:
    joints: [RSC, RSP, RSR, RSY, REP, RWRY, RWRR, RWRP, RHDY]
    flange: R_flange
    home: [0.0, 0.785398, -0.872665, -0.785398, -2.617994, 0.785398, 0.0, 0.0, 0.0]  # PH initjnts, deg [0, 45, -50, -45, -150, 45, 0, 0, 0]
  left:
    joints: [LSC, LSP, LSR, LSY, LEP, LWRY, LWRR, LWRP, LHDY]
    flange: L_flange
    home: [0.0, 0.785398, 0.872665, 0.785398, -2.617994, -0.785398, 0.0, 0.0, 0.0]  # deg [0, 45, 50, 45, -150, -45, 0, 0, 0]
locked:
  WY: 0.0
  HY: 0.0
  HP: 0.0
# table: the authors' HRP5P table is 100 mm above the base frame; centre and size chosen where both arms reach top-down
# grasps (checked with IK + collision); the hand-over box likewise for side grasps.
table:
  height_m: 0.1
  center_xy_m: [0.45, 0.0]
  size_xy_m: [0.5, 0.9]
  thickness_m: 0.05
handover_box:  # world frame, metres
  min_m: [0.35, -0.1, 0.3]
  max_m: [0.55, 0.1, 0.6]
