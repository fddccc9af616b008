# Discretised table poses (placement x yaw x grid cell) and the grasps whose open gripper clears
# the table per placement. Parameters: `poses:` and `scale.n_yaw`, `scale.grid`.
name: poses
