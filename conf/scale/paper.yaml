# The paper's discretisation: 8 yaw angles x a 5 x 6 table grid; hand-over lattice 3 x 3 x 3 x
# icosphere level 1 (42 directions) x 8 rolls; 100 random queries per robot x object.
name: paper
n_surface_samples: 1000
n_rotations: 8
n_yaw: 8
grid: [5, 6]
handover_lattice: [3, 3, 3]
icosphere_level: 1
n_rolls: 8
n_queries: 100  # tasks per condition (4 conditions)
