# scale.n_queries seeded random tasks per robot x object, solved by every planner under every
# condition. Parameters: the `queries:` section (max_tries, planners, conditions).
name: queries
max_tries: 50  # samples per pose until one arm has a feasible grasp there
motion: true  # plan and validate the motion of the auto planner's plan (Alg. 1)
planners: [single, dual, auto]
conditions: [ir-gr, il-gl, ir-gl, il-gr]
