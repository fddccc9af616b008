# PAL Robotics TALOS, its URDF as published in example-robot-data (pip install example-robot-data;
# no edit of the URDF). A Robotiq 2F-85 is mounted on each gripper base, whose z runs along the
# forearm (so the mount turns the gripper over), and TALOS's own grippers leave collision.
defaults:
  - override /gripper@_global_.gripper: robotiq85
  - _self_
name: talos
urdf: package://example-robot-data/robots/talos_data/robots/talos_reduced.urdf
srdf: package://example-robot-data/robots/talos_data/srdf/talos.srdf
disabled_pairs: data/raw/robots/talos/disabled_pairs.txt  # python -m pipeline stage=robot_setup robot=talos
drop_links: [gripper_left_*, gripper_right_*]
arms:
  right:
    joints: [arm_right_1_joint, arm_right_2_joint, arm_right_3_joint, arm_right_4_joint, arm_right_5_joint, arm_right_6_joint, arm_right_7_joint]
    flange: gripper_right_base_link
    mount: {rpy: [3.141592653589793, 0.0, 0.0]}
    home: [-0.25847, -0.173046, 0.0002, -0.525366, 0.0, 0.0, 0.1]
  left:
    joints: [arm_left_1_joint, arm_left_2_joint, arm_left_3_joint, arm_left_4_joint, arm_left_5_joint, arm_left_6_joint, arm_left_7_joint]
    flange: gripper_left_base_link
    mount: {rpy: [3.141592653589793, 0.0, 0.0]}
    home: [0.25847, 0.173046, -0.0002, -0.525366, 0.0, 0.0, 0.1]
table: {height_m: -0.05, center_xy_m: [0.55, 0.0], size_xy_m: [0.35, 0.7]}
handover_box: {min_m: [0.35, -0.1, 0.1], max_m: [0.5, 0.1, 0.3]}
