"""Commands a user runs by hand, outside ``dvc repro``: plan one task, view or draw a plan, a
robot or an object's grasps, generate the parametric objects. Registry: :mod:`pipeline.registry`.
"""
