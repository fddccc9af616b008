# A keyframe strip PNG and an animated GIF of one plan's trajectory under reports/figures/plans/
# (start pose red, goal green). Reads data/processed/queries/<robot>/<object>/trajectories.parquet.
# Parameters: the `render:` section (render.task_id, render.planner, render.condition, ...).
name: render
