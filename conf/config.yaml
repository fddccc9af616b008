# Root config. Group options live in conf/<group>/<name>.yaml; schemas in pipeline/config.py.
# A group left null (object, robot, gripper) makes a stage run for every name in `dataset`.
defaults:
  - base_config
  - stage: mesh  # the stage to run (conf/stage/<name>.yaml): the command line must name it
  # (python -m pipeline refuses a run without stage=); mesh only fills compose() in tests
  # every stage's parameters, each in its own section (mesh.coacd_threshold=0.05, ...): the values
  # live only in conf/stage/<stage>.yaml, where dvc.yaml's params: sees them
  - stage@mesh: mesh
  - stage@make_objects: make_objects
  - stage@grasps: grasps
  - stage@placements: placements
  - stage@poses: poses
  - stage@ikcd: ikcd
  - stage@handover: handover
  - stage@graph: graph
  - stage@queries: queries
  - stage@search: search  # the graph search's cost (plan, queries)
  - stage@execution: execution
  - stage@export: export
  - stage@report: report
  - stage@render: render
  - stage@show: show
  - stage@experiment: experiment
  - stage@cells_report: cells_report
  - stage@task: plan  # the plan tool's task: task.init, task.goal, task.planner, task.condition
  - motion: default
  - object: null
  - gripper: null  # before robot: a robot's config chooses its gripper (cfg.gripper)
  - robot: null
  - scale: default
  - scene: empty  # the cell at query time (plan, queries, render, view): conf/scene/<name>.yaml
  - compute: loky
  - _self_
  - override hydra/job_logging: stdout
  - override hydra/hydra_logging: none

seed: 0

dataset:
  objects: [ttube, drill, workpiece, connector, planerear]
  robots: [nextage, hrp2kai, hrp5p]
  grippers: [robotiq85, hrp5p_hand]

# Hydra writes nothing into the repo: no outputs/, no .hydra/, no log file.
hydra:
  run:
    dir: .
  output_subdir: null
  job:
    chdir: false
