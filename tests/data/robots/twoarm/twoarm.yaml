# A user's own robot: the config names its arm joints, flange links and a gripper; that is all.
defaults:
  - override /gripper@_global_.gripper: robotiq85  # the gripper on both arms (cfg.gripper)
  - _self_
name: twoarm
urdf: tests/data/robots/twoarm/twoarm.urdf
arms:
  right:
    joints: [r_j1, r_j2, r_j3, r_j4, r_j5, r_j6]
    flange: r_tool
    home: [0.0, -0.5, 1.2, 0.0, 0.5, 0.0]
  left:
    joints: [l_j1, l_j2, l_j3, l_j4, l_j5, l_j6]
    flange: l_tool
    home: [0.0, -0.5, 1.2, 0.0, 0.5, 0.0]
locked:
  neck: 0.0
table:
  height_m: -0.2
  center_xy_m: [0.45, 0.0]
  size_xy_m: [0.4, 0.8]
handover_box:
  min_m: [0.3, -0.1, 0.2]
  max_m: [0.5, 0.1, 0.4]
