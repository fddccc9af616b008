# Hand-over poses (lattice in the robot's hand-over box x icosphere directions x rolls), per-arm
# IK + collision of every grasp there, and the collision-free (left, right) grasp pairs.
# Parameters: `handover:`, `scale.handover_lattice`, `scale.icosphere_level`, `scale.n_rolls`.
name: handover
approach_cone_deg: 60.0  # the paper's prefilter; null checks every grasp
max_pairs_per_pose: 200  # best (left, right) grasp pairs checked per hand-over pose
poses_per_chunk: 8  # unit of parallel work and of resuming
