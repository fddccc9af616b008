# The paper's experiment as one DVC pipeline: `python -m pipeline stage=experiment` writes
# experiments/<scale>/dvc.yaml (every stage of dvc.yaml at this scale, outputs under
# data/<scale>/ and reports/<scale>/, plus each scene's queries and report) and runs `dvc repro` on
# it; stopped, the same command resumes. Parameters: the `experiment:` section
# (pipeline/config.py ExperimentConfig).
name: experiment
scale: paper  # conf/scale/paper.yaml: the paper's discretisation, 100 tasks per condition
scene_tasks: 30  # tasks per condition in each scene below (the empty cell keeps the scale's)
# the cells besides the empty table, as the <object>@<key> of their tables: a scene of
# conf/scene/ (scene=<name>), boxes<K> (queries.scene=random queries.n_obstacles=K: K seeded
# boxes a task) or <scene>-boxes<K>; e.g. experiment.scenes=[boxes10,clutter-boxes5]
scenes: [boxes5, boxes10, shelf, wall]
run: true  # false: write experiments/<scale>/dvc.yaml only (then `dvc repro` it yourself)
