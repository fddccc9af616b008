# Root config. Group options live in conf/<group>/<name>.yaml; schemas in pipeline/config.py.
# A group left null (object, robot, gripper) makes a stage run for every name in `dataset`.
defaults:
  - base_config
  - stage: mesh
  - object: null
  - robot: null
  - gripper: null
  - scale: default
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
