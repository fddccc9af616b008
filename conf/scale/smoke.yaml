# Tiny numbers for tests and a first look: seconds per stage.
name: smoke
n_surface_samples: 200
n_rotations: 4
n_yaw: 2
grid: [2, 2]
handover_lattice: [1, 1, 1]
icosphere_level: 0
n_rolls: 2
n_queries: 3  # tasks per condition (4 conditions)
