# Clean each object mesh, compute mass properties and a convex decomposition (coacd).
# Parameters: the `mesh:` section (pipeline/config.py MeshStageConfig).
name: mesh
sliver_fraction: 0.01  # drop bodies below this fraction of the largest's volume/area
# coacd settings: kept by measurement (benchmarks/coacd_settings.py, 29 settings x 5 objects,
# in git history at 669389d; the script left the tree in 766b6a9). No setting reaches <= 2 s CPU
# per object without losing quality: these cost 0.9-7.0 s CPU (ttube 7.0 s); the only ones within
# 2 s (threshold 0.10, mcts_iterations 10-20, mcts_nodes 5-10, mcts_max_depth 2) keep false
# negatives at <= 0.08 % of the volume but overfill the ttube's bore: false positives 105 % of
# its volume against 57 % here (workpiece 11 % vs 2.8 %, connector 22.5 % vs 16.5 %).
coacd_threshold: 0.08  # concavity threshold: lower = more, finer parts
coacd_resolution: 1000
coacd_max_convex_hull: 40
coacd_mcts_iterations: 60
coacd_mcts_nodes: 15
coacd_preprocess_resolution: 40
# the convex parts may overfill the object by at most this: the largest distance from a part's
# surface outside the object to the object's surface (pipeline/geometry/mesh.py hull_error). The
# five shipped objects overfill by 3.0-5.0 mm at the settings above (reports/benchmarks/mesh.json),
# so they keep their parts; a coarser decomposition (an authored drill-like tool: 4 parts, 9.6 mm)
# is refined by halving coacd_threshold down to coacd_min_threshold (5 parts, 5.7 mm), and a
# warning names the error when even that is not enough.
coacd_max_hull_error_m: 0.006
coacd_min_threshold: 0.01
warn_extent_m: 1.0  # warn when the object is bigger than this (wrong units?)
record_object: true  # an object given on the command line becomes conf/object/<name>.yaml
