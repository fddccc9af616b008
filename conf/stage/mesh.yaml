# Clean each object mesh, compute mass properties and a convex decomposition (coacd).
# Parameters: the `mesh:` section (pipeline/config.py MeshStageConfig).
name: mesh
