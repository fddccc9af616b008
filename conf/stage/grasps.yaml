# Force-closure grasps of each gripper on each object (pipeline/geometry/grasps.py).
# Parameters: the `grasps:` section (pipeline/config.py GraspsStageConfig), scale.n_surface_samples,
# scale.n_rotations, the object's mu and the gripper config.
name: grasps
n_samples: null  # None: scale.n_surface_samples
n_rotations: null  # None: scale.n_rotations
pos_tol_m: 0.005  # near-duplicate suppression: TCP distance
rot_tol_deg: 15.0  # near-duplicate suppression: approach / closing axis angle
com_weight: 0.5  # quality = (1 - w) cone margin + w closeness to the COM
pad_tol_m: 0.001  # surface may rise this much above the contact under the pad
max_hits: 8  # ray hits followed through the object per sample
# the closing sweep: also check the fingers at every opening between the open width (jaw + the
# gripper's clearance) and the grasp's jaw width, this far apart (m), as a motion's grasp event
# closes them (0.0005 is the validator's jaw step: reports/benchmarks/closing_sweep.json). null
# checks the open width only.
closing_step_m: 0.0005
