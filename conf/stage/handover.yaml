# Hand-over poses (lattice in the robot's hand-over box x icosphere directions x rolls), per-arm
# IK + collision of every grasp there, and the collision-free (left, right) grasp pairs.
# Parameters: `handover:`, `scale.handover_lattice`, `scale.icosphere_level`, `scale.n_rolls`.
name: handover
