# The compact super regrasp graph (grip/hgrip nodes, rest and hold hubs, hand-over edges) from
# poses + ikcd + handover -> nodes.parquet, edges.parquet. Parameters: the `graph:` section.
name: graph
