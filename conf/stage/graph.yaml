# The compact super regrasp graph (grip/hgrip nodes, rest and hold hubs, hand-over edges) from
# poses + ikcd + handover -> nodes.parquet, edges.parquet. Parameters: the `graph:` section.
name: graph
# off reproduces the paper: only the arm that put the object down picks it up again
allow_cross_arm_table_regrasp: false
