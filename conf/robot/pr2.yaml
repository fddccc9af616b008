# Willow Garage PR2, its URDF and SRDF as published in example-robot-data (pip install
# example-robot-data; no edit of the URDF). Two 7-DoF arms whose forearm and wrist rolls are
# `continuous` joints (planned within ±continuous_limit_rad). A Robotiq 2F-85 is mounted on each
# wrist roll link, whose x runs along the forearm (so the mount turns the gripper's z onto it),
# and PR2's own grippers leave collision. The torso stays down (torso_lift_joint at 0).
defaults:
  - override /gripper@_global_.gripper: robotiq85
  - _self_
name: pr2
urdf: package://example-robot-data/robots/pr2_description/urdf/pr2.urdf
srdf: package://example-robot-data/robots/pr2_description/srdf/pr2.srdf
disabled_pairs: data/raw/robots/pr2/disabled_pairs.txt  # python -m pipeline stage=robot_setup robot=pr2
drop_links: [r_gripper_*, l_gripper_*]
arms:
  right:
    joints: [r_shoulder_pan_joint, r_shoulder_lift_joint, r_upper_arm_roll_joint, r_elbow_flex_joint, r_forearm_roll_joint, r_wrist_flex_joint, r_wrist_roll_joint]
    flange: r_wrist_roll_link
    mount: {xyz: [0.08, 0.0, 0.0], rpy: [0.0, 1.5707963267948966, 0.0]}
    home: [-0.5, 0.3, -0.5, -1.6, 0.0, -0.8, 0.0]
  left:
    joints: [l_shoulder_pan_joint, l_shoulder_lift_joint, l_upper_arm_roll_joint, l_elbow_flex_joint, l_forearm_roll_joint, l_wrist_flex_joint, l_wrist_roll_joint]
    flange: l_wrist_roll_link
    mount: {xyz: [0.08, 0.0, 0.0], rpy: [0.0, 1.5707963267948966, 0.0]}
    home: [0.5, 0.3, 0.5, -1.6, 0.0, -0.8, 0.0]
table: {height_m: 0.6, center_xy_m: [0.6, 0.0], size_xy_m: [0.35, 0.7]}
handover_box: {min_m: [0.4, -0.1, 0.85], max_m: [0.55, 0.1, 1.05]}
