# The paper's experiment as one DVC pipeline: `python -m pipeline stage=experiment` writes
# experiments/<scale>/dvc.yaml (every stage of dvc.yaml at this scale, outputs under
# data/<scale>/ and reports/<scale>/, plus each scene's queries and report) and runs `dvc repro` on
# it; stopped, the same command resumes. Parameters: the `experiment:` section
# (pipeline/config.py ExperimentConfig).
name: experiment
scale: paper  # conf/scale/paper.yaml: the paper's discretisation, 100 tasks per condition
scene_tasks: 30  # tasks per condition in each scene below (the empty cell keeps the scale's)
# scene key (the <object>@<key> of its tables; pipeline/catalog.py scene_key) -> its overrides
scenes:
  boxes5: [queries.scene=random, queries.n_obstacles=5]
  boxes10: [queries.scene=random, queries.n_obstacles=10]
  shelf: [scene=shelf]
  wall: [scene=wall]
run: true  # false: write experiments/<scale>/dvc.yaml only (then `dvc repro` it yourself)
