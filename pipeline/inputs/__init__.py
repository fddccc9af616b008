"""Loaders that stages and tools share (stages never import each other): each module reads
through :mod:`pipeline.catalog` and returns arrays, models and plain dataclasses; none writes.

- :mod:`~pipeline.inputs.mesh`: an object's cleaned mesh, convex parts and mass properties;
- :mod:`~pipeline.inputs.robot`: the robot with its gripper and the object, key-pose parameters;
- :mod:`~pipeline.inputs.online`: everything online planning reads (search graphs, grasps,
  placements, table and hand-over poses, the grip index of motion planning).

Kept as separate modules so that each stage depends (in ``dvc.yaml``) only on what it imports.
"""
