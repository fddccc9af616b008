# Stable placements of each object on a table: convex-hull facets, COM inside the support polygon
# (pipeline/geometry/placements.py). Parameters: the `placements:` section (PlacementsStageConfig).
name: placements
stability_threshold: 0.1  # distance to polygon boundary / COM height
merge_symmetric: false  # the paper keeps symmetric placements
facet_angle_deg: 0.5  # hull triangles whose normals agree within this angle form one facet
