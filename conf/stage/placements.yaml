# Stable placements of each object on a table: convex-hull facets, COM inside the support polygon
# (pipeline/geometry/placements.py). Parameters: the `placements:` section (PlacementsStageConfig).
name: placements
