# Clean each object mesh, compute mass properties and a convex decomposition (coacd).
# Parameters: the `mesh:` section (pipeline/config.py MeshStageConfig).
name: mesh
sliver_fraction: 0.01  # drop bodies below this fraction of the largest's volume/area
# coacd settings: kept by measurement (benchmarks/coacd_settings.py ->
# reports/benchmarks/coacd_settings.json, 29 settings x 5 objects). No setting reaches <= 2 s CPU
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
warn_extent_m: 1.0  # warn when the object is bigger than this (wrong units?)
record_object: true  # an object given on the command line becomes conf/object/<name>.yaml
