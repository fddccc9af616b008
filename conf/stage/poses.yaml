# Discretised table poses (placement x yaw x grid cell) and the grasps whose open gripper clears
# the table per placement. Parameters: `poses:` and `scale.n_yaw`, `scale.grid`.
name: poses
table_margin_m: 0.06  # keep object centres this far inside the table edges
min_table_clearance_m: 0.002  # open gripper must stay this far above the table
