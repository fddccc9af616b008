# Hand-over poses (lattice in the robot's hand-over box x icosphere directions x rolls), per-arm
# IK + collision of every grasp there, and the collision-free (left, right) grasp pairs.
# Parameters: `handover:`, `scale.handover_lattice`, `scale.icosphere_level`, `scale.n_rolls`.
name: handover
approach_cone_deg: 60.0  # the paper's prefilter; null checks every grasp
# null (complete): every (left, right) pair of feasible grasps whose grippers clear each other is
# checked for arm collision. N: at most N per pose, spread over distinct grasp pairs; the others
# are stored as not_checked (a cap can drop solutions: tests/stages/test_handover.py measures it).
max_pairs_per_pose: null
poses_per_chunk: 8  # unit of parallel work and of resuming
allow_empty: false  # true: write the tables even when no row is feasible for either arm
# each pair's approach (an arm at its pre-grasp, the other at its grasp holding the object) is
# checked arm against arm; true also checks the held object there, which the per-arm pre-grasp
# check covers up to the IK tolerance (1 more pair of 339 k at default scale), at +70 % of the
# stage's CPU at paper scale (one lattice point 21.1 vs 12.5 s: reports/benchmarks/offline_profile.md)
approach_object_check: false
# true also checks each pair's hand events: an arm at its grasp with its fingers open against the
# other arm holding the object at its grasp, both ways round (the giver's release, the receiver's
# grasp; release_collision). Without it, at paper scale, nextage x workpiece's one failed task
# spent all 20 replans on releases hitting the receiver; it costs about +49 % handover CPU there
release_check: true
