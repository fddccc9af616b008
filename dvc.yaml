# `dvc repro` rebuilds every stage on the default dataset. Each cmd is the command a user types.
# deps list the stage's own code, the core packages it uses and the conf/ files it composes
# (DVC cannot see Hydra composition). The object/robot lists come from conf/config.yaml.
vars:
  - conf/config.yaml:dataset
  # which gripper each robot's arms carry (conf/robot/<name>.yaml; a test keeps them equal)
  - robots:
      - name: nextage
        gripper: robotiq85
      - name: hrp2kai
        gripper: hrp5p_hand
      - name: hrp5p
        gripper: hrp5p_hand

stages:
  mesh:
    matrix:
      object: ${dataset.objects}
    cmd: python -m pipeline stage=mesh object=${item.object}
    deps:
      - data/raw/objects/${item.object}.stl
      - pipeline/stages/mesh.py
      - pipeline/stages/common.py
      - pipeline/geometry/mesh.py
      - pipeline/io.py
      - pipeline/schemas.py
      - pipeline/config.py
      - conf/config.yaml
      - conf/stage/mesh.yaml
      - conf/object/${item.object}.yaml
    outs:
      - data/processed/mesh/${item.object}

  placements:
    matrix:
      object: ${dataset.objects}
    cmd: python -m pipeline stage=placements object=${item.object}
    deps:
      - data/processed/mesh/${item.object}
      - pipeline/stages/placements.py
      - pipeline/stages/common.py
      - pipeline/geometry/placements.py
      - pipeline/io.py
      - pipeline/schemas.py
      - pipeline/config.py
      - conf/config.yaml
      - conf/stage/placements.yaml
    outs:
      - data/processed/placements/${item.object}

  grasps:
    matrix:
      gripper: ${dataset.grippers}
      object: ${dataset.objects}
    cmd: python -m pipeline stage=grasps gripper=${item.gripper} object=${item.object}
    deps:
      - data/processed/mesh/${item.object}
      - pipeline/stages/grasps.py
      - pipeline/stages/common.py
      - pipeline/geometry/grasps.py
      - pipeline/robot/gripper.py
      - pipeline/io.py
      - pipeline/schemas.py
      - pipeline/config.py
      - conf/config.yaml
      - conf/stage/grasps.yaml
      - conf/scale/default.yaml
      - conf/gripper/${item.gripper}.yaml
      - conf/object/${item.object}.yaml
    outs:
      - data/processed/grasps/${item.gripper}/${item.object}

  poses:
    matrix:
      robot: ${robots}
      object: ${dataset.objects}
    cmd: python -m pipeline stage=poses robot=${item.robot.name} object=${item.object}
    deps:
      - data/processed/placements/${item.object}
      - data/processed/grasps/${item.robot.gripper}/${item.object}
      - pipeline/stages/poses.py
      - pipeline/stages/common.py
      - pipeline/geometry/poses.py
      - pipeline/robot/gripper.py
      - pipeline/io.py
      - pipeline/schemas.py
      - pipeline/config.py
      - conf/config.yaml
      - conf/stage/poses.yaml
      - conf/scale/default.yaml
      - conf/robot/${item.robot.name}.yaml
      - conf/gripper/${item.robot.gripper}.yaml
    outs:
      - data/processed/poses/${item.robot.name}/${item.object}

  ikcd:
    matrix:
      robot: ${robots}
      object: ${dataset.objects}
    cmd: python -m pipeline stage=ikcd robot=${item.robot.name} object=${item.object}
    deps:
      - data/processed/poses/${item.robot.name}/${item.object}
      - data/processed/grasps/${item.robot.gripper}/${item.object}
      - data/processed/mesh/${item.object}
      - data/raw/robots/${item.robot.name}
      - pipeline/stages/ikcd.py
      - pipeline/stages/common.py
      - pipeline/feasibility/grips.py
      - pipeline/robot
      - pipeline/robots.py
      - pipeline/parallel.py
      - pipeline/io.py
      - pipeline/schemas.py
      - pipeline/config.py
      - conf/config.yaml
      - conf/stage/ikcd.yaml
      - conf/robot/${item.robot.name}.yaml
      - conf/gripper/${item.robot.gripper}.yaml
    outs:
      - data/processed/ikcd/${item.robot.name}/${item.object}

  handover:
    matrix:
      robot: ${robots}
      object: ${dataset.objects}
    cmd: python -m pipeline stage=handover robot=${item.robot.name} object=${item.object}
    deps:
      - data/processed/grasps/${item.robot.gripper}/${item.object}
      - data/processed/mesh/${item.object}
      - data/raw/robots/${item.robot.name}
      - pipeline/stages/handover.py
      - pipeline/stages/ikcd.py
      - pipeline/stages/common.py
      - pipeline/feasibility/grips.py
      - pipeline/geometry/poses.py
      - pipeline/robot
      - pipeline/robots.py
      - pipeline/parallel.py
      - pipeline/io.py
      - pipeline/schemas.py
      - pipeline/config.py
      - conf/config.yaml
      - conf/stage/handover.yaml
      - conf/scale/default.yaml
      - conf/robot/${item.robot.name}.yaml
      - conf/gripper/${item.robot.gripper}.yaml
    outs:
      - data/processed/handover/${item.robot.name}/${item.object}

  graph:
    matrix:
      robot: ${robots}
      object: ${dataset.objects}
    cmd: python -m pipeline stage=graph robot=${item.robot.name} object=${item.object}
    deps:
      - data/processed/ikcd/${item.robot.name}/${item.object}
      - data/processed/handover/${item.robot.name}/${item.object}
      - data/processed/grasps/${item.robot.gripper}/${item.object}
      - pipeline/stages/graph.py
      - pipeline/stages/common.py
      - pipeline/regrasp/super_graph.py
      - pipeline/regrasp/kinds.py
      - pipeline/regrasp/contract.py
      - pipeline/regrasp/search.py
      - pipeline/io.py
      - pipeline/schemas.py
      - pipeline/config.py
      - conf/config.yaml
      - conf/stage/graph.yaml
      - conf/robot/${item.robot.name}.yaml
    outs:
      - data/processed/graph/${item.robot.name}/${item.object}

  queries:
    matrix:
      robot: ${robots}
      object: ${dataset.objects}
    cmd: python -m pipeline stage=queries robot=${item.robot.name} object=${item.object}
    deps:
      - data/processed/graph/${item.robot.name}/${item.object}
      - data/processed/poses/${item.robot.name}/${item.object}
      - data/processed/placements/${item.object}
      - data/processed/grasps/${item.robot.gripper}/${item.object}
      - data/processed/handover/${item.robot.name}/${item.object}
      - data/processed/ikcd/${item.robot.name}/${item.object}
      - data/processed/mesh/${item.object}
      - data/raw/robots/${item.robot.name}
      - pipeline/stages/queries.py
      - pipeline/stages/plan.py
      - pipeline/stages/graph.py
      - pipeline/stages/common.py
      - pipeline/regrasp
      - pipeline/motion
      - pipeline/feasibility
      - pipeline/robot
      - pipeline/robots.py
      - pipeline/io.py
      - pipeline/schemas.py
      - pipeline/config.py
      - conf/config.yaml
      - conf/stage/queries.yaml
      - conf/scale/default.yaml
      - conf/robot/${item.robot.name}.yaml
      - conf/gripper/${item.robot.gripper}.yaml
    outs:
      - data/processed/queries/${item.robot.name}/${item.object}

  render:
    matrix:
      robot: ${robots}
    cmd: python -m pipeline stage=render robot=${item.robot.name} object=ttube
    deps:
      - data/processed/queries/${item.robot.name}/ttube
      - pipeline/stages/render.py
      - pipeline/report/scene.py
      - conf/robot/${item.robot.name}.yaml
      - conf/stage/render.yaml
    outs:
      - reports/figures/plans/${item.robot.name}_ttube_example.png:
          cache: false
      - reports/figures/plans/${item.robot.name}_ttube_example.gif:
          cache: false

  report:
    cmd: python -m pipeline stage=report
    deps:
      - data/processed/queries
      - reports/figures/plans
      - reports/timings
      - pipeline/stages/report.py
      - pipeline/report
      - pipeline/io.py
      - pipeline/schemas.py
      - pipeline/config.py
      - conf/config.yaml
      - conf/stage/report.yaml
      - conf/robot
    outs:
      - reports/time_cost.md:
          cache: false
      - reports/time_cost.csv:
          cache: false
      - reports/success.md:
          cache: false
      - reports/figures/success.png:
          cache: false
      - reports/figures/online_time.png:
          cache: false
      - reports/figures/offline_time.png:
          cache: false
      - reports/figures/counts.png:
          cache: false
    metrics:
      - reports/metrics.json:
          cache: false
