# scale.n_queries seeded random tasks per robot x object, solved by every planner under every
# condition. Parameters: the `queries:` section (max_tries, planners, conditions).
name: queries
