# A keyframe strip PNG and an animated GIF of one plan's trajectory under reports/figures/plans/
# (per keyframe the workspace over a close-up on the object and grippers; a legend: right arm
# blue, left purple, object gold, start pose red, goal green, obstacles dark grey).
# Reads data/processed/queries/<robot>/<object>/trajectories.parquet.
# Parameters: the `render:` section (render.task_id, render.planner, render.condition, ...).
name: render
task_id: null  # null: an example (the first plan with a hand-over)
planner: auto  # the graph planner of the trajectory (single | dual | auto)
condition: null  # null: the first condition with a trajectory
n_keyframes: 6
gif_frames: 48  # evenly spread in time: the GIF plays in the plan's real time
fps: 12  # view: states shown a second of the plan's real time (and a GIF without times)
dpi: 100
host: 127.0.0.1
port: 8080
serve_s: 0.0  # view: seconds to serve; 0 until interrupted
