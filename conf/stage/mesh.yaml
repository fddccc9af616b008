# Clean each object mesh, compute mass properties and a convex decomposition (coacd).
# Parameters: the `mesh:` section (pipeline/config.py MeshStageConfig).
name: mesh
sliver_fraction: 0.01  # drop bodies below this fraction of the largest's volume/area
coacd_threshold: 0.08  # concavity threshold: lower = more, finer parts
coacd_resolution: 1000
coacd_max_convex_hull: 40
coacd_mcts_iterations: 60
coacd_mcts_nodes: 15
coacd_preprocess_resolution: 40
warn_extent_m: 1.0  # warn when the object is bigger than this (wrong units?)
