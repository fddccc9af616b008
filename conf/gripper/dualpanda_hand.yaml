# dualpanda's own hand as a box gripper, derived by stage=robot_setup from the finger joints' limits and geometry (pipeline/robot/hand.py); do not edit, rerun it
name: dualpanda_hand
stroke_min_m: 0.0
stroke_max_m: 0.07995999999999996
pad_width_m: 0.01750000000000005
pad_length_m: 0.018500000000000016
pad_thickness_m: 0.0024199999999999985
finger_length_m: 0.04693784930706027
finger_thickness_m: 0.023600000000000017
finger_width_m: 0.022000000000000058
palm_size_m: [0.06327183544635773, 0.20797944068908691, 0.09188695251941681]
flange_T_tcp_xyz: [-3.469446951953614e-18, 6.938893903907228e-18, 0.10365000000000002]
flange_T_tcp_rpy: [0.0, 0.0, 0.0]
clearance_m: 0.004
mass_kg: 0.76
