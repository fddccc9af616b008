# A cell of two Franka Emika Panda arms side by side behind a table, each with its own hand:
# the published URDF and SRDF of example-robot-data (pip install example-robot-data), unedited.
defaults:
  - override /gripper@_global_.gripper: dualpanda_hand  # written by stage=robot_setup from the hand
  - _self_
name: dualpanda
cell:
  - {urdf: package://example-robot-data/robots/panda_description/urdf/panda.urdf, prefix: r_, xyz: [0.0, -0.3, 0.0],
     srdf: package://example-robot-data/robots/panda_description/srdf/panda.srdf}
  - {urdf: package://example-robot-data/robots/panda_description/urdf/panda.urdf, prefix: l_, xyz: [0.0, 0.3, 0.0],
     srdf: package://example-robot-data/robots/panda_description/srdf/panda.srdf}
disabled_pairs: data/raw/robots/dualpanda/disabled_pairs.txt  # python -m pipeline stage=robot_setup robot=dualpanda
arms:
  right:
    joints: [r_panda_joint1, r_panda_joint2, r_panda_joint3, r_panda_joint4, r_panda_joint5, r_panda_joint6, r_panda_joint7]
    flange: r_panda_hand
    hand: {finger_joints: [r_panda_finger_joint1, r_panda_finger_joint2]}
    home: [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
  left:
    joints: [l_panda_joint1, l_panda_joint2, l_panda_joint3, l_panda_joint4, l_panda_joint5, l_panda_joint6, l_panda_joint7]
    flange: l_panda_hand
    hand: {finger_joints: [l_panda_finger_joint1, l_panda_finger_joint2]}
    home: [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
table: {height_m: 0.0, center_xy_m: [0.5, 0.0], size_xy_m: [0.4, 0.9]}
handover_box: {min_m: [0.35, -0.1, 0.15], max_m: [0.55, 0.1, 0.4]}
