# HRP-5P hand as used by the paper's authors (facts §4.3), modelled as a parallel gripper:
# jaw 0-82 mm, TCP 172.7 mm from the hand frame along the approach, palm 100 x 106 x 115 mm
# (z -12.4..102.7 in the hand frame), finger links 26 mm wide, tip contact prism 40 x 60 x 40 mm
# -> pad 26 x 40 x 5 mm. finger_length = 0.1727 + pad_length / 2 - 0.1027 = 0.090 puts the palm
# where the hand model has it. The hand frame is the flange frame.
# TCP frame: z = approach, y = closing, x = y × z (pipeline/robot/gripper.py).
name: hrp5p_hand
stroke_min_m: 0.0
stroke_max_m: 0.082
pad_width_m: 0.026
pad_length_m: 0.040
pad_thickness_m: 0.005
finger_length_m: 0.090
finger_thickness_m: 0.015
finger_width_m: 0.026
palm_size_m: [0.100, 0.106, 0.115]
flange_T_tcp_xyz: [0.0, 0.0, 0.1727]
flange_T_tcp_rpy: [0.0, 0.0, 0.0]
clearance_m: 0.004
mass_kg: 1.0
