# Plan one task: task.init / task.goal = [placement_id, x, y, yaw] (m, rad, anywhere on the
# table), task.planner = single | dual | auto, task.condition = ir-gr | il-gl | ir-gl | il-gr | null.
# Prints the plan and writes data/processed/plan/<robot>/<object>/plan.parquet.
name: plan
init: null
goal: null
planner: auto  # single | dual | auto
condition: null  # ir-gr | il-gl | ir-gl | il-gr | null (any arms)
