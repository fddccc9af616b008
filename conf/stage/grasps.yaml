# Force-closure grasps of each gripper on each object (pipeline/geometry/grasps.py).
# Parameters: the `grasps:` section (pipeline/config.py GraspsStageConfig), scale.n_surface_samples,
# scale.n_rotations, the object's mu and the gripper config.
name: grasps
