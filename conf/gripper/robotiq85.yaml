# Robotiq 2F-85 modelled as a parallel-jaw gripper (facts §4.1): stroke 0-85 mm, pad 20 x 35 x 5 mm,
# base 75 x 85 x 94 mm, TCP 0.15 m from the flange along the approach axis. The real fingers are
# a linkage; here they are boxes whose length puts the palm right at the flange
# (finger_length = 0.15 + pad_length / 2 - palm z = 0.0735).
# TCP frame: z = approach, y = closing, x = y × z (pipeline/robot/gripper.py).
name: robotiq85
stroke_min_m: 0.0
stroke_max_m: 0.085
pad_width_m: 0.020
pad_length_m: 0.035
pad_thickness_m: 0.005
finger_length_m: 0.0735
finger_thickness_m: 0.012
finger_width_m: 0.027
palm_size_m: [0.075, 0.085, 0.094]
flange_T_tcp_xyz: [0.0, 0.0, 0.15]
flange_T_tcp_rpy: [0.0, 0.0, 0.0]
clearance_m: 0.004
mass_kg: 0.9
