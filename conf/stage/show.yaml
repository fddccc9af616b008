# A PNG under reports/figures/ of an object's grasps (show.what=grasps, per gripper) or of a grid
# of its placements (show.what=placements). Parameters: the `show:` section (ShowStageConfig).
name: show
