# `dvc repro` rebuilds every stage on the default dataset. Each cmd is the command a user types.
# deps: the upstream outputs, the robot/object/gripper files it composes, and the stage's code:
# the import closure of pipeline/stages/<stage>.py (tests/test_dvc.py derives it and fails when
# a dep is missing or stale). params: the conf/ files whose values the stage reads (conf/stage/
# <stage>.yaml and the sections it borrows), so `dvc params diff` shows a changed parameter.
# pipeline/config.py holds types only and the entry point is the same for every stage: neither
# is a dep; a package folder the stage imports wholly is one dep (one line of dvc.lock, which
# DVC rewrites after every stage). The object/robot lists come from conf/config.yaml.
#
# Cheap stages (mesh, placements, grasps, poses, graph, execution, render: ~0.1-10 s of work a
# run) are one DVC stage each, whose one process runs every name of the dataset: a DVC stage a run cost
# ~7.5 s of start-up and bookkeeping, 63 % of the offline build (docs/decisions.md#the-build).
# Their deps and outs are listed per name (tests/test_dvc.py keeps them equal to the dataset), so
# DVC owns exactly those folders, and the heavy stages (ikcd, handover, queries) stay one per
# robot x object pair: a change to one pair reruns that pair's heavy stages only.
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
    # 5 runs in one process: see "cheap stages" at the top
    cmd: python -m pipeline stage=mesh
    deps:
    - data/raw/objects/ttube.stl
    - data/raw/objects/drill.stl
    - data/raw/objects/workpiece.stl
    - data/raw/objects/connector.stl
    - data/raw/objects/planerear.stl
    - conf/object/ttube.yaml
    - conf/object/drill.yaml
    - conf/object/workpiece.yaml
    - conf/object/connector.yaml
    - conf/object/planerear.yaml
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
    - data/processed/mesh/ttube
    - data/processed/mesh/drill
    - data/processed/mesh/workpiece
    - data/processed/mesh/connector
    - data/processed/mesh/planerear
  placements:
    # 5 runs in one process: see "cheap stages" at the top
    cmd: python -m pipeline stage=placements
    deps:
    - data/processed/mesh/ttube
    - data/processed/mesh/drill
    - data/processed/mesh/workpiece
    - data/processed/mesh/connector
    - data/processed/mesh/planerear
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
    - data/processed/placements/ttube
    - data/processed/placements/drill
    - data/processed/placements/workpiece
    - data/processed/placements/connector
    - data/processed/placements/planerear
  grasps:
    # 10 runs in one process: see "cheap stages" at the top
    cmd: python -m pipeline stage=grasps
    deps:
    - data/processed/mesh/ttube
    - data/processed/mesh/drill
    - data/processed/mesh/workpiece
    - data/processed/mesh/connector
    - data/processed/mesh/planerear
    - conf/gripper/robotiq85.yaml
    - conf/gripper/hrp5p_hand.yaml
    - conf/object/ttube.yaml
    - conf/object/drill.yaml
    - conf/object/workpiece.yaml
    - conf/object/connector.yaml
    - conf/object/planerear.yaml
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
    - data/processed/grasps/robotiq85/ttube
    - data/processed/grasps/robotiq85/drill
    - data/processed/grasps/robotiq85/workpiece
    - data/processed/grasps/robotiq85/connector
    - data/processed/grasps/robotiq85/planerear
    - data/processed/grasps/hrp5p_hand/ttube
    - data/processed/grasps/hrp5p_hand/drill
    - data/processed/grasps/hrp5p_hand/workpiece
    - data/processed/grasps/hrp5p_hand/connector
    - data/processed/grasps/hrp5p_hand/planerear
  poses:
    # 15 runs in one process: see "cheap stages" at the top
    cmd: python -m pipeline stage=poses
    deps:
    - data/processed/placements/ttube
    - data/processed/placements/drill
    - data/processed/placements/workpiece
    - data/processed/placements/connector
    - data/processed/placements/planerear
    - data/processed/grasps/robotiq85/ttube
    - data/processed/grasps/robotiq85/drill
    - data/processed/grasps/robotiq85/workpiece
    - data/processed/grasps/robotiq85/connector
    - data/processed/grasps/robotiq85/planerear
    - data/processed/grasps/hrp5p_hand/ttube
    - data/processed/grasps/hrp5p_hand/drill
    - data/processed/grasps/hrp5p_hand/workpiece
    - data/processed/grasps/hrp5p_hand/connector
    - data/processed/grasps/hrp5p_hand/planerear
    - data/raw/robots/nextage
    - data/raw/robots/hrp2kai
    - data/raw/robots/hrp5p
    - conf/robot/nextage.yaml
    - conf/robot/hrp2kai.yaml
    - conf/robot/hrp5p.yaml
    - conf/gripper/robotiq85.yaml
    - conf/gripper/hrp5p_hand.yaml
    - pipeline/geometry/__init__.py
    - pipeline/geometry/poses.py
    - pipeline/inputs/__init__.py
    - pipeline/inputs/robot.py
    - pipeline/robot/__init__.py
    - pipeline/robot/broadphase.py
    - pipeline/robot/cell.py
    - pipeline/robot/chain.py
    - pipeline/robot/collision.py
    - pipeline/robot/collision_objects.py
    - pipeline/robot/collision_pairs.py
    - pipeline/robot/collision_scene.py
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
    - data/processed/poses/nextage/ttube
    - data/processed/poses/nextage/drill
    - data/processed/poses/nextage/workpiece
    - data/processed/poses/nextage/connector
    - data/processed/poses/nextage/planerear
    - data/processed/poses/hrp2kai/ttube
    - data/processed/poses/hrp2kai/drill
    - data/processed/poses/hrp2kai/workpiece
    - data/processed/poses/hrp2kai/connector
    - data/processed/poses/hrp2kai/planerear
    - data/processed/poses/hrp5p/ttube
    - data/processed/poses/hrp5p/drill
    - data/processed/poses/hrp5p/workpiece
    - data/processed/poses/hrp5p/connector
    - data/processed/poses/hrp5p/planerear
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
      - pipeline/inputs/__init__.py
      - pipeline/inputs/feasibility.py
      - pipeline/inputs/mesh.py
      - pipeline/inputs/robot.py
      - pipeline/stages/ikcd.py
      - pipeline/catalog.py
      - pipeline/columns.py
      - pipeline/errors.py
      - pipeline/feasibility
      - pipeline/io.py
      - pipeline/memory.py
      - pipeline/parallel.py
      - pipeline/paths.py
      - pipeline/progress.py
      - pipeline/resumable.py
      - pipeline/robot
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
      - pipeline/geometry/__init__.py
      - pipeline/geometry/poses.py
      - pipeline/inputs/__init__.py
      - pipeline/inputs/feasibility.py
      - pipeline/inputs/mesh.py
      - pipeline/inputs/robot.py
      - pipeline/stages/handover.py
      - pipeline/catalog.py
      - pipeline/columns.py
      - pipeline/errors.py
      - pipeline/feasibility
      - pipeline/io.py
      - pipeline/memory.py
      - pipeline/parallel.py
      - pipeline/paths.py
      - pipeline/progress.py
      - pipeline/resumable.py
      - pipeline/robot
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
    # 15 runs in one process: see "cheap stages" at the top
    cmd: python -m pipeline stage=graph
    deps:
    - data/processed/ikcd/nextage/ttube
    - data/processed/ikcd/nextage/drill
    - data/processed/ikcd/nextage/workpiece
    - data/processed/ikcd/nextage/connector
    - data/processed/ikcd/nextage/planerear
    - data/processed/ikcd/hrp2kai/ttube
    - data/processed/ikcd/hrp2kai/drill
    - data/processed/ikcd/hrp2kai/workpiece
    - data/processed/ikcd/hrp2kai/connector
    - data/processed/ikcd/hrp2kai/planerear
    - data/processed/ikcd/hrp5p/ttube
    - data/processed/ikcd/hrp5p/drill
    - data/processed/ikcd/hrp5p/workpiece
    - data/processed/ikcd/hrp5p/connector
    - data/processed/ikcd/hrp5p/planerear
    - data/processed/handover/nextage/ttube
    - data/processed/handover/nextage/drill
    - data/processed/handover/nextage/workpiece
    - data/processed/handover/nextage/connector
    - data/processed/handover/nextage/planerear
    - data/processed/handover/hrp2kai/ttube
    - data/processed/handover/hrp2kai/drill
    - data/processed/handover/hrp2kai/workpiece
    - data/processed/handover/hrp2kai/connector
    - data/processed/handover/hrp2kai/planerear
    - data/processed/handover/hrp5p/ttube
    - data/processed/handover/hrp5p/drill
    - data/processed/handover/hrp5p/workpiece
    - data/processed/handover/hrp5p/connector
    - data/processed/handover/hrp5p/planerear
    - data/processed/grasps/robotiq85/ttube
    - data/processed/grasps/robotiq85/drill
    - data/processed/grasps/robotiq85/workpiece
    - data/processed/grasps/robotiq85/connector
    - data/processed/grasps/robotiq85/planerear
    - data/processed/grasps/hrp5p_hand/ttube
    - data/processed/grasps/hrp5p_hand/drill
    - data/processed/grasps/hrp5p_hand/workpiece
    - data/processed/grasps/hrp5p_hand/connector
    - data/processed/grasps/hrp5p_hand/planerear
    - conf/robot/nextage.yaml
    - conf/robot/hrp2kai.yaml
    - conf/robot/hrp5p.yaml
    - conf/gripper/robotiq85.yaml
    - conf/gripper/hrp5p_hand.yaml
    - pipeline/geometry/__init__.py
    - pipeline/geometry/poses.py
    - pipeline/robot/__init__.py
    - pipeline/robot/broadphase.py
    - pipeline/robot/chain.py
    - pipeline/robot/collision.py
    - pipeline/robot/collision_objects.py
    - pipeline/robot/collision_pairs.py
    - pipeline/robot/collision_scene.py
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
    - pipeline/feasibility
    - pipeline/io.py
    - pipeline/memory.py
    - pipeline/paths.py
    - pipeline/regrasp
    - pipeline/schemas.py
    - pipeline/timing.py
    - pipeline/vocab.py
    params:
    - conf/stage/graph.yaml:
    - conf/config.yaml:
      - seed
    outs:
    - data/processed/graph/nextage/ttube
    - data/processed/graph/nextage/drill
    - data/processed/graph/nextage/workpiece
    - data/processed/graph/nextage/connector
    - data/processed/graph/nextage/planerear
    - data/processed/graph/hrp2kai/ttube
    - data/processed/graph/hrp2kai/drill
    - data/processed/graph/hrp2kai/workpiece
    - data/processed/graph/hrp2kai/connector
    - data/processed/graph/hrp2kai/planerear
    - data/processed/graph/hrp5p/ttube
    - data/processed/graph/hrp5p/drill
    - data/processed/graph/hrp5p/workpiece
    - data/processed/graph/hrp5p/connector
    - data/processed/graph/hrp5p/planerear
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
      - pipeline/motion/params.py
      - pipeline/motion/planner.py
      - pipeline/motion/proxy.py
      - pipeline/motion/replanning.py
      - pipeline/motion/segments.py
      - pipeline/motion/spheres.py
      - pipeline/motion/validator/__init__.py
      - pipeline/motion/validator/build.py
      - pipeline/motion/validator/model.py
      - pipeline/motion/validator/shapes.py
      - pipeline/motion/validator/trajectory.py
      - pipeline/motion/validator/urdf.py
      - pipeline/motion/validator/verdict.py
      - pipeline/motion/validator/walk.py
      - pipeline/robot/__init__.py
      - pipeline/robot/broadphase.py
      - pipeline/robot/cell.py
      - pipeline/robot/chain.py
      - pipeline/robot/collision.py
      - pipeline/robot/collision_objects.py
      - pipeline/robot/collision_pairs.py
      - pipeline/robot/collision_scene.py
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
      - pipeline/feasibility
      - pipeline/io.py
      - pipeline/memory.py
      - pipeline/online
      - pipeline/parallel.py
      - pipeline/paths.py
      - pipeline/progress.py
      - pipeline/query_tables.py
      - pipeline/regrasp
      - pipeline/schemas.py
      - pipeline/seeds.py
      - pipeline/timing.py
      - pipeline/vocab.py
      params:
      - conf/stage/queries.yaml:
      - conf/stage/search.yaml:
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
  execution:
    # 15 runs in one process: see "cheap stages" at the top
    cmd: python -m pipeline stage=execution
    deps:
    - data/processed/queries/nextage/ttube
    - data/processed/queries/nextage/drill
    - data/processed/queries/nextage/workpiece
    - data/processed/queries/nextage/connector
    - data/processed/queries/nextage/planerear
    - data/processed/queries/hrp2kai/ttube
    - data/processed/queries/hrp2kai/drill
    - data/processed/queries/hrp2kai/workpiece
    - data/processed/queries/hrp2kai/connector
    - data/processed/queries/hrp2kai/planerear
    - data/processed/queries/hrp5p/ttube
    - data/processed/queries/hrp5p/drill
    - data/processed/queries/hrp5p/workpiece
    - data/processed/queries/hrp5p/connector
    - data/processed/queries/hrp5p/planerear
    - data/raw/robots/nextage
    - data/raw/robots/hrp2kai
    - data/raw/robots/hrp5p
    - conf/robot/nextage.yaml
    - conf/robot/hrp2kai.yaml
    - conf/robot/hrp5p.yaml
    - conf/gripper/robotiq85.yaml
    - conf/gripper/hrp5p_hand.yaml
    - pipeline/inputs/__init__.py
    - pipeline/inputs/robot.py
    - pipeline/motion/__init__.py
    - pipeline/motion/timing.py
    - pipeline/motion/validator/__init__.py
    - pipeline/motion/validator/dynamics.py
    - pipeline/motion/validator/trajectory.py
    - pipeline/robot/__init__.py
    - pipeline/robot/broadphase.py
    - pipeline/robot/cell.py
    - pipeline/robot/chain.py
    - pipeline/robot/collision.py
    - pipeline/robot/collision_objects.py
    - pipeline/robot/collision_pairs.py
    - pipeline/robot/collision_scene.py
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
    - pipeline/stages/execution.py
    - pipeline/catalog.py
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
    - conf/stage/execution.yaml:
    - conf/motion/default.yaml:
      - velocity_rad_s
      - acceleration_rad_s2
      - gripper_speed_m_s
      - timing_dt_s
    - conf/config.yaml:
      - seed
    outs:
    - data/processed/execution/nextage/ttube
    - data/processed/execution/nextage/drill
    - data/processed/execution/nextage/workpiece
    - data/processed/execution/nextage/connector
    - data/processed/execution/nextage/planerear
    - data/processed/execution/hrp2kai/ttube
    - data/processed/execution/hrp2kai/drill
    - data/processed/execution/hrp2kai/workpiece
    - data/processed/execution/hrp2kai/connector
    - data/processed/execution/hrp2kai/planerear
    - data/processed/execution/hrp5p/ttube
    - data/processed/execution/hrp5p/drill
    - data/processed/execution/hrp5p/workpiece
    - data/processed/execution/hrp5p/connector
    - data/processed/execution/hrp5p/planerear
  render:
    # 3 runs in one process: see "cheap stages" at the top
    cmd: python -m pipeline stage=render object=ttube
    deps:
    - data/processed/queries/nextage/ttube
    - data/processed/queries/hrp2kai/ttube
    - data/processed/queries/hrp5p/ttube
    - data/processed/mesh/ttube
    - data/raw/robots/nextage
    - data/raw/robots/hrp2kai
    - data/raw/robots/hrp5p
    - conf/robot/nextage.yaml
    - conf/robot/hrp2kai.yaml
    - conf/robot/hrp5p.yaml
    - conf/gripper/robotiq85.yaml
    - conf/gripper/hrp5p_hand.yaml
    - pipeline/inputs/__init__.py
    - pipeline/inputs/mesh.py
    - pipeline/inputs/plan_view.py
    - pipeline/inputs/robot.py
    - pipeline/inputs/scene.py
    - pipeline/motion/__init__.py
    - pipeline/motion/timing.py
    - pipeline/motion/validator/__init__.py
    - pipeline/motion/validator/trajectory.py
    - pipeline/report/__init__.py
    - pipeline/report/geometry.py
    - pipeline/report/scene.py
    - pipeline/report/strips.py
    - pipeline/robot/__init__.py
    - pipeline/robot/broadphase.py
    - pipeline/robot/cell.py
    - pipeline/robot/chain.py
    - pipeline/robot/collision.py
    - pipeline/robot/collision_objects.py
    - pipeline/robot/collision_pairs.py
    - pipeline/robot/collision_scene.py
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
    - conf/motion/default.yaml:
      - velocity_rad_s
      - acceleration_rad_s2
      - gripper_speed_m_s
    - conf/scene/empty.yaml:
    - conf/config.yaml:
      - seed
    outs:
    - reports/figures/plans/nextage_ttube_example.png:
        cache: false
    - reports/figures/plans/nextage_ttube_example.gif:
        cache: false
    - reports/figures/plans/hrp2kai_ttube_example.png:
        cache: false
    - reports/figures/plans/hrp2kai_ttube_example.gif:
        cache: false
    - reports/figures/plans/hrp5p_ttube_example.png:
        cache: false
    - reports/figures/plans/hrp5p_ttube_example.gif:
        cache: false
  report:
    cmd: python -m pipeline stage=report
    deps:
    - data/processed/queries
    - data/processed/execution
    - reports/figures/plans
    - pipeline/report/__init__.py
    - pipeline/report/figures.py
    - pipeline/report/paper.py
    - pipeline/report/tables.py
    - pipeline/stages/report.py
    - pipeline/catalog.py
    - pipeline/errors.py
    - pipeline/io.py
    - pipeline/schemas.py
    - pipeline/vocab.py
    params:
    - conf/stage/report.yaml:
    - conf/stage/queries.yaml:
    - conf/scene/empty.yaml:
    outs:
    - reports/success.md:
        cache: false
    - reports/execution.md:
        cache: false
    - reports/figures/success.png:
        cache: false
    - reports/figures/counts.png:
        cache: false
    - reports/table2.json:
        cache: false
    metrics:
    - reports/metrics.json:
        cache: false
