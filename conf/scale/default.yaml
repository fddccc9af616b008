# The default dataset: rebuilds on 2 cores in minutes.
name: default
n_surface_samples: 600
n_rotations: 8
n_yaw: 4
grid: [3, 3]
handover_lattice: [2, 2, 2]
icosphere_level: 0
n_rolls: 4
n_queries: 10  # tasks per condition (4 conditions)
