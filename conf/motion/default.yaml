# Motion planning of plans (pipeline/motion/planner.py MotionParams): used by the queries,
# plan and render stages. motion=<name> selects another file of this group.
planner: rrtconnect  # rrtconnect (OMPL) | ddrrt (ours, as the paper)
resolution_rad: 0.02  # max joint step between checked states while searching
verify_resolution_rad: 0.005  # ... of the final paths (and of the validator)
verify_step_m: 0.001  # ... and no moving point travels farther between two checked states
# a sphere model of the moving links answers first: states it proves free, or proven free by
# their clearance along a final path, skip coal; the statuses are coal's either way
proxy: true
verify_retries: 2
jaw_step_m: 0.002
# RRTConnect stops after this many motion checks per joint-space segment (deterministic;
# a search that succeeds needs at most a few hundred), or at time_limit_s, a safety net
max_motion_checks: 1000
# per joint-space segment; far above the budget's need, or results depend on the machine's
# load: 1000 checks of a long hrp2kai transit took 10-12 s at load 3, and 10 s here changed the
# replans or outcome of 8 of 360 rows of three pairs between two runs at different loads
time_limit_s: 300.0
range_rad: 0.0  # RRTConnect range; 0: OMPL's default
shortcut: true
shortcut_iters: 60
ddrrt_step_deg: 5.0
ddrrt_step_dual_deg: 20.0
ddrrt_max_iter: 5000
cartesian_step_m: 0.005
max_joint_step_rad: 0.15
return_home: true
dual_arm_handover: true
max_replans: 20
# time parameterisation of validated plans (pipeline/motion/timing.py: TOPP-RA per straight
# line, rest to rest) and the validator's timing check against the URDF's limits
velocity_rad_s: 1.0  # where the URDF's <limit velocity> is missing or 0
acceleration_rad_s2: 2.0  # URDFs give none; about half of what arms of this size allow
gripper_speed_m_s: 0.05  # a Robotiq 2F-85 closes at 20-150 mm/s
timing_dt_s: 0.01
