# Plan one task: task.init / task.goal = [placement_id, x, y, yaw] (m, rad, anywhere on the
# table), task.planner = single | dual | auto, task.condition = ir-gr | il-gl | ir-gl | il-gr | null.
# Prints the plan and writes data/processed/plan/<robot>/<object>/<task>/plan.parquet (and
# plan.png, the keyframe strip of its validated motion); <task> names the task (planner,
# condition, poses, scene), so another task's plan never overwrites it.
name: plan
init: null
goal: null
planner: auto  # single | dual | auto
condition: null  # ir-gr | il-gl | ir-gl | il-gr | null (any arms)
motion: true  # plan and validate the plan's motion (Alg. 1) and draw it; false: the graph plan
