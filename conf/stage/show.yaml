# A PNG under reports/figures/ of an object's grasps (show.what=grasps, per gripper) or of a grid
# of its placements (show.what=placements). Parameters: the `show:` section (ShowStageConfig).
name: show
what: grasps  # grasps | placements
max_grasps: 120  # drawn evenly spaced over the quality ranking
dpi: 120
