# `dvc repro` rebuilds every stage on the default dataset. Each cmd is the command a user types.
# deps: the upstream outputs, the robot/object/gripper files it composes, and the stage's code:
# the import closure of pipeline/stages/<stage>.py (tests/test_dvc.py derives it and fails when
# a dep is missing or stale). params: the conf/ files whose values the stage reads (conf/stage/
# <stage>.yaml and the sections it borrows), so `dvc params diff` shows a changed parameter.
# pipeline/config.py holds types only and the entry point is the same for every stage: neither
# is a dep. The object/robot lists come from conf/config.yaml.
vars:
- conf/config.yaml:dataset
# which gripper each robot's config chooses (conf/robot/<name>.yaml defaults; a test keeps them equal)
- robots:
    nextage: &nextage {name: nextage, gripper: robotiq85}
    hrp2kai: &hrp2kai {name: hrp2kai, gripper: hrp5p_hand}
    hrp5p: &hrp5p {name: hrp5p, gripper: hrp5p_hand}
# the robot x object rows of the per-robot stages, dataset.robots x dataset.objects (a test keeps
# them equal). `foreach` over a mapping names each stage by its key (ikcd@nextage-ttube); a
# `matrix` over the robot mappings would name it by position (ikcd@robot0-ttube).
- pairs:
    nextage-ttube: {robot: *nextage, object: ttube}
    nextage-drill: {robot: *nextage, object: drill}
    nextage-workpiece: {robot: *nextage, object: workpiece}
    nextage-connector: {robot: *nextage, object: connector}
    nextage-planerear: {robot: *nextage, object: planerear}
    hrp2kai-ttube: {robot: *hrp2kai, object: ttube}
    hrp2kai-drill: {robot: *hrp2kai, object: drill}
    hrp2kai-workpiece: {robot: *hrp2kai, object: workpiece}
    hrp2kai-connector: {robot: *hrp2kai, object: connector}
    hrp2kai-planerear: {robot: *hrp2kai, object: planerear}
    hrp5p-ttube: {robot: *hrp5p, object: ttube}
    hrp5p-drill: {robot: *hrp5p, object: drill}
    hrp5p-workpiece: {robot: *hrp5p, object: workpiece}
    hrp5p-connector: {robot: *hrp5p, object: connector}
    hrp5p-planerear: {robot: *hrp5p, object: planerear}
stages:
  mesh:
    matrix:
      object: ${dataset.objects}
    cmd: python -m pipeline stage=mesh object=${item.object}
    deps:
    - data/raw/objects/${item.object}.stl
    - conf/object/${item.object}.yaml
    - pipeline/geometry/__init__.py
    - pipeline/geometry/mesh.py
    - pipeline/stages/mesh.py
    - pipeline/catalog.py
    - pipeline/errors.py
    - pipeline/io.py
    - pipeline/memory.py
    - pipeline/paths.py
    - pipeline/schemas.py
    - pipeline/timing.py
    params:
    - conf/stage/mesh.yaml:
    - conf/config.yaml:
      - seed
    outs:
    - data/processed/mesh/${item.object}
  placements:
    matrix:
      object: ${dataset.objects}
    cmd: python -m pipeline stage=placements object=${item.object}
    deps:
    - data/processed/mesh/${item.object}
    - pipeline/geometry/__init__.py
    - pipeline/geometry/placements.py
    - pipeline/inputs/__init__.py
    - pipeline/inputs/mesh.py
    - pipeline/stages/placements.py
    - pipeline/catalog.py
    - pipeline/errors.py
    - pipeline/io.py
    - pipeline/memory.py
    - pipeline/paths.py
    - pipeline/schemas.py
    - pipeline/timing.py
    params:
    - conf/stage/placements.yaml:
    - conf/config.yaml:
      - seed
    outs:
    - data/processed/placements/${item.object}
  grasps:
    matrix:
      gripper: ${dataset.grippers}
      object: ${dataset.objects}
    cmd: python -m pipeline stage=grasps gripper=${item.gripper} object=${item.object}
    deps:
    - data/processed/mesh/${item.object}
    - conf/gripper/${item.gripper}.yaml
    - conf/object/${item.object}.yaml
    - pipeline/geometry/__init__.py
    - pipeline/geometry/grasps.py
    - pipeline/inputs/__init__.py
    - pipeline/inputs/mesh.py
    - pipeline/robot/__init__.py
    - pipeline/robot/gjk.py
    - pipeline/robot/gripper.py
    - pipeline/robot/rotation.py
    - pipeline/stages/grasps.py
    - pipeline/catalog.py
    - pipeline/errors.py
    - pipeline/io.py
    - pipeline/memory.py
    - pipeline/paths.py
    - pipeline/schemas.py
    - pipeline/seeds.py
    - pipeline/timing.py
    params:
    - conf/stage/grasps.yaml:
    - conf/scale/default.yaml:
    - conf/config.yaml:
      - seed
    outs:
    - data/processed/grasps/${item.gripper}/${item.object}
  poses:
    foreach: ${pairs}
    do:
      cmd: python -m pipeline stage=poses robot=${item.robot.name} object=${item.object}
      deps:
      - data/processed/placements/${item.object}
      - data/processed/grasps/${item.robot.gripper}/${item.object}
      - data/raw/robots/${item.robot.name}
      - conf/robot/${item.robot.name}.yaml
      - conf/gripper/${item.robot.gripper}.yaml
      - pipeline/geometry/__init__.py
      - pipeline/geometry/poses.py
      - pipeline/inputs/__init__.py
      - pipeline/inputs/robot.py
      - pipeline/robot/__init__.py
      - pipeline/robot/broadphase.py
      - pipeline/robot/cell.py
      - pipeline/robot/chain.py
      - pipeline/robot/collision.py
      - pipeline/robot/gjk.py
      - pipeline/robot/gripper.py
      - pipeline/robot/hand.py
      - pipeline/robot/ik.py
      - pipeline/robot/meshes.py
      - pipeline/robot/model.py
      - pipeline/robot/obstacles.py
      - pipeline/robot/pairs.py
      - pipeline/robot/robot.py
      - pipeline/robot/rotation.py
      - pipeline/robot/threads.py
      - pipeline/stages/poses.py
      - pipeline/catalog.py
      - pipeline/errors.py
      - pipeline/io.py
      - pipeline/memory.py
      - pipeline/paths.py
      - pipeline/schemas.py
      - pipeline/timing.py
      - pipeline/vocab.py
      params:
      - conf/stage/poses.yaml:
      - conf/scale/default.yaml:
      - conf/config.yaml:
        - seed
      outs:
      - data/processed/poses/${item.robot.name}/${item.object}
  ikcd:
    foreach: ${pairs}
    do:
      cmd: python -m pipeline stage=ikcd robot=${item.robot.name} object=${item.object}
      deps:
      - data/processed/poses/${item.robot.name}/${item.object}
      - data/processed/grasps/${item.robot.gripper}/${item.object}
      - data/processed/mesh/${item.object}
      - data/raw/robots/${item.robot.name}
      - conf/robot/${item.robot.name}.yaml
      - conf/gripper/${item.robot.gripper}.yaml
      - pipeline/feasibility/__init__.py
      - pipeline/feasibility/grips.py
      - pipeline/feasibility/handover.py
      - pipeline/feasibility/waves.py
      - pipeline/inputs/__init__.py
      - pipeline/inputs/feasibility.py
      - pipeline/inputs/mesh.py
      - pipeline/inputs/robot.py
      - pipeline/robot/__init__.py
      - pipeline/robot/broadphase.py
      - pipeline/robot/cell.py
      - pipeline/robot/chain.py
      - pipeline/robot/collision.py
      - pipeline/robot/diagnose.py
      - pipeline/robot/gjk.py
      - pipeline/robot/gripper.py
      - pipeline/robot/hand.py
      - pipeline/robot/ik.py
      - pipeline/robot/meshes.py
      - pipeline/robot/model.py
      - pipeline/robot/obstacles.py
      - pipeline/robot/pairs.py
      - pipeline/robot/robot.py
      - pipeline/robot/rotation.py
      - pipeline/robot/threads.py
      - pipeline/stages/ikcd.py
      - pipeline/catalog.py
      - pipeline/columns.py
      - pipeline/errors.py
      - pipeline/io.py
      - pipeline/memory.py
      - pipeline/parallel.py
      - pipeline/paths.py
      - pipeline/progress.py
      - pipeline/schemas.py
      - pipeline/timing.py
      - pipeline/vocab.py
      params:
      - conf/stage/ikcd.yaml:
      - conf/scale/default.yaml:
      - conf/config.yaml:
        - seed
      outs:
      - data/processed/ikcd/${item.robot.name}/${item.object}
  handover:
    foreach: ${pairs}
    do:
      cmd: python -m pipeline stage=handover robot=${item.robot.name} object=${item.object}
      deps:
      - data/processed/grasps/${item.robot.gripper}/${item.object}
      - data/processed/mesh/${item.object}
      - data/raw/robots/${item.robot.name}
      - conf/robot/${item.robot.name}.yaml
      - conf/gripper/${item.robot.gripper}.yaml
      - pipeline/feasibility/__init__.py
      - pipeline/feasibility/grips.py
      - pipeline/feasibility/handover.py
      - pipeline/feasibility/waves.py
      - pipeline/geometry/__init__.py
      - pipeline/geometry/poses.py
      - pipeline/inputs/__init__.py
      - pipeline/inputs/feasibility.py
      - pipeline/inputs/mesh.py
      - pipeline/inputs/robot.py
      - pipeline/robot/__init__.py
      - pipeline/robot/broadphase.py
      - pipeline/robot/cell.py
      - pipeline/robot/chain.py
      - pipeline/robot/collision.py
      - pipeline/robot/diagnose.py
      - pipeline/robot/gjk.py
      - pipeline/robot/gripper.py
      - pipeline/robot/hand.py
      - pipeline/robot/ik.py
      - pipeline/robot/meshes.py
      - pipeline/robot/model.py
      - pipeline/robot/obstacles.py
      - pipeline/robot/pairs.py
      - pipeline/robot/robot.py
      - pipeline/robot/rotation.py
      - pipeline/robot/threads.py
      - pipeline/stages/handover.py
      - pipeline/catalog.py
      - pipeline/columns.py
      - pipeline/errors.py
      - pipeline/io.py
      - pipeline/memory.py
      - pipeline/parallel.py
      - pipeline/paths.py
      - pipeline/progress.py
      - pipeline/schemas.py
      - pipeline/timing.py
      - pipeline/vocab.py
      params:
      - conf/stage/handover.yaml:
      - conf/stage/ikcd.yaml:
      - conf/scale/default.yaml:
      - conf/config.yaml:
        - seed
      outs:
      - data/processed/handover/${item.robot.name}/${item.object}
  graph:
    foreach: ${pairs}
    do:
      cmd: python -m pipeline stage=graph robot=${item.robot.name} object=${item.object}
      deps:
      - data/processed/ikcd/${item.robot.name}/${item.object}
      - data/processed/handover/${item.robot.name}/${item.object}
      - data/processed/grasps/${item.robot.gripper}/${item.object}
      - conf/robot/${item.robot.name}.yaml
      - conf/gripper/${item.robot.gripper}.yaml
      - pipeline/feasibility/__init__.py
      - pipeline/feasibility/grips.py
      - pipeline/feasibility/handover.py
      - pipeline/feasibility/waves.py
      - pipeline/geometry/__init__.py
      - pipeline/geometry/poses.py
      - pipeline/regrasp/__init__.py
      - pipeline/regrasp/blacklist.py
      - pipeline/regrasp/kinds.py
      - pipeline/regrasp/partial.py
      - pipeline/regrasp/search.py
      - pipeline/regrasp/search_graph.py
      - pipeline/regrasp/steps.py
      - pipeline/regrasp/super_graph.py
      - pipeline/robot/__init__.py
      - pipeline/robot/broadphase.py
      - pipeline/robot/chain.py
      - pipeline/robot/collision.py
      - pipeline/robot/gjk.py
      - pipeline/robot/gripper.py
      - pipeline/robot/ik.py
      - pipeline/robot/meshes.py
      - pipeline/robot/model.py
      - pipeline/robot/obstacles.py
      - pipeline/robot/robot.py
      - pipeline/robot/rotation.py
      - pipeline/robot/threads.py
      - pipeline/stages/graph.py
      - pipeline/catalog.py
      - pipeline/columns.py
      - pipeline/errors.py
      - pipeline/io.py
      - pipeline/memory.py
      - pipeline/paths.py
      - pipeline/schemas.py
      - pipeline/timing.py
      - pipeline/vocab.py
      params:
      - conf/stage/graph.yaml:
      - conf/config.yaml:
        - seed
      outs:
      - data/processed/graph/${item.robot.name}/${item.object}
  queries:
    foreach: ${pairs}
    do:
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
      - conf/robot/${item.robot.name}.yaml
      - conf/gripper/${item.robot.gripper}.yaml
      - pipeline/feasibility/__init__.py
      - pipeline/feasibility/grips.py
      - pipeline/feasibility/handover.py
      - pipeline/feasibility/waves.py
      - pipeline/geometry/__init__.py
      - pipeline/geometry/poses.py
      - pipeline/inputs/__init__.py
      - pipeline/inputs/feasibility.py
      - pipeline/inputs/mesh.py
      - pipeline/inputs/online.py
      - pipeline/inputs/robot.py
      - pipeline/inputs/scene.py
      - pipeline/motion/__init__.py
      - pipeline/motion/ddrrt.py
      - pipeline/motion/independent.py
      - pipeline/motion/params.py
      - pipeline/motion/planner.py
      - pipeline/motion/replanning.py
      - pipeline/motion/segments.py
      - pipeline/motion/validate.py
      - pipeline/regrasp/__init__.py
      - pipeline/regrasp/blacklist.py
      - pipeline/regrasp/kinds.py
      - pipeline/regrasp/partial.py
      - pipeline/regrasp/search.py
      - pipeline/regrasp/search_graph.py
      - pipeline/regrasp/steps.py
      - pipeline/regrasp/super_graph.py
      - pipeline/robot/__init__.py
      - pipeline/robot/broadphase.py
      - pipeline/robot/cell.py
      - pipeline/robot/chain.py
      - pipeline/robot/collision.py
      - pipeline/robot/gjk.py
      - pipeline/robot/gripper.py
      - pipeline/robot/hand.py
      - pipeline/robot/ik.py
      - pipeline/robot/meshes.py
      - pipeline/robot/model.py
      - pipeline/robot/obstacles.py
      - pipeline/robot/pairs.py
      - pipeline/robot/robot.py
      - pipeline/robot/rotation.py
      - pipeline/robot/threads.py
      - pipeline/stages/queries.py
      - pipeline/catalog.py
      - pipeline/columns.py
      - pipeline/errors.py
      - pipeline/io.py
      - pipeline/memory.py
      - pipeline/parallel.py
      - pipeline/paths.py
      - pipeline/progress.py
      - pipeline/schemas.py
      - pipeline/seeds.py
      - pipeline/timing.py
      - pipeline/vocab.py
      params:
      - conf/stage/queries.yaml:
      - conf/stage/graph.yaml:
      - conf/stage/ikcd.yaml:
      - conf/motion/default.yaml:
      - conf/stage/poses.yaml:
      - conf/scale/default.yaml:
      - conf/scene/empty.yaml:
      - conf/config.yaml:
        - seed
      outs:
      - data/processed/queries/${item.robot.name}/${item.object}
  render:
    foreach: ${robots}
    do:
      cmd: python -m pipeline stage=render robot=${item.name} object=ttube
      deps:
      - data/processed/queries/${item.name}/ttube
      - data/processed/mesh/ttube
      - data/raw/robots/${item.name}
      - conf/robot/${item.name}.yaml
      - conf/gripper/${item.gripper}.yaml
      - pipeline/inputs/__init__.py
      - pipeline/inputs/mesh.py
      - pipeline/inputs/plan_view.py
      - pipeline/inputs/robot.py
      - pipeline/inputs/scene.py
      - pipeline/motion/__init__.py
      - pipeline/motion/independent.py
      - pipeline/motion/params.py
      - pipeline/motion/validate.py
      - pipeline/report/__init__.py
      - pipeline/report/geometry.py
      - pipeline/report/scene.py
      - pipeline/report/strips.py
      - pipeline/robot/__init__.py
      - pipeline/robot/broadphase.py
      - pipeline/robot/cell.py
      - pipeline/robot/chain.py
      - pipeline/robot/collision.py
      - pipeline/robot/gjk.py
      - pipeline/robot/gripper.py
      - pipeline/robot/hand.py
      - pipeline/robot/ik.py
      - pipeline/robot/meshes.py
      - pipeline/robot/model.py
      - pipeline/robot/obstacles.py
      - pipeline/robot/pairs.py
      - pipeline/robot/robot.py
      - pipeline/robot/rotation.py
      - pipeline/robot/threads.py
      - pipeline/stages/render.py
      - pipeline/catalog.py
      - pipeline/errors.py
      - pipeline/io.py
      - pipeline/memory.py
      - pipeline/paths.py
      - pipeline/schemas.py
      - pipeline/timing.py
      - pipeline/vocab.py
      params:
      - conf/stage/render.yaml:
      - conf/scene/empty.yaml:
      - conf/config.yaml:
        - seed
      outs:
      - reports/figures/plans/${item.name}_ttube_example.png:
          cache: false
      - reports/figures/plans/${item.name}_ttube_example.gif:
          cache: false
  report:
    cmd: python -m pipeline stage=report
    deps:
    - data/processed/queries
    - reports/figures/plans
    - pipeline/report/__init__.py
    - pipeline/report/figures.py
    - pipeline/report/paper.py
    - pipeline/report/tables.py
    - pipeline/stages/report.py
    - pipeline/errors.py
    - pipeline/io.py
    - pipeline/schemas.py
    - pipeline/vocab.py
    params:
    - conf/stage/report.yaml:
    outs:
    - reports/success.md:
        cache: false
    - reports/figures/success.png:
        cache: false
    - reports/figures/counts.png:
        cache: false
    metrics:
    - reports/metrics.json:
        cache: false
