# scale.n_queries seeded tasks per condition and robot x object (a task of ir-gl: the right arm
# can grasp the initial pose, the left arm the goal pose), each solved by every planner under its
# condition; every plan's motion is planned (Alg. 1) and validated. Parameters: `queries:`.
name: queries
max_tries: 50  # samples per pose until the condition's arm has a feasible grasp there
motion: true  # plan and validate the motion of every plan (Alg. 1); false: graph plans only
planners: [single, dual, auto]
conditions: [ir-gr, il-gl, ir-gl, il-gr]
scene: fixed  # every task in the cell of scene=<name> (default: the empty table); random: each
# task also gets queries.n_obstacles seeded boxes on the table, clear of its initial and goal
# footprints (the same tasks as without them), and is planned in that cell; the tasks table
# records them
n_obstacles: 0  # K >= 1 with scene=random
