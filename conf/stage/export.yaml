# One validated plan of `queries`, timed and checked, as a JointTrajectory-shaped JSON and a CSV
# under data/processed/export/<robot>/<object>/ (python -m pipeline stage=export ...).
name: export
task_id: null  # null: the example the render stage draws (the first plan with a hand-over)
planner: auto  # single | dual | auto
condition: null  # null: the task's condition
