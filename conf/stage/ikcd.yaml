# IK at grasp, pre-grasp and lift for every arm x table pose x table-accessible grasp, with
# self / table / object / other-arm collision checks. Parameters: `ikcd:`; parallelism: `compute`.
name: ikcd
pregrasp_m: 0.05  # pre-grasp: back along the approach axis
lift_m: 0.05  # lift: up in world z
ik_attempts: 2  # IK solutions tried per target before a collision counts
ik_table_seeds: 3  # restarts from the nearest FK-table samples after the first try
ik_table_iters: 20  # iterations per restart (online IK uses the same schedule)
# unit of parallel work and of resuming. A chunk's IK and collision batches hold its grasps at one
# table cell, so bigger chunks batch more rows per C++ call (the tables are the same bytes for any
# value: tests/stages/test_ikcd.py). Paper scale x ttube, 2 workers, wall 16 -> 64: nextage 25 -> 19 s,
# hrp2kai 18 -> 15 s, hrp5p 27 -> 24 s; 128 leaves a worker idle (nextage 21 s)
grasps_per_chunk: 64
allow_empty: false  # true: write the tables even when no row is feasible for either arm
