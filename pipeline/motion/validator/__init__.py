"""The independent validator every counted trajectory passes (pure; never imports the planner).

Its own collision model, built from the URDF by a separate code path (never
:mod:`pipeline.robot.collision`, its pair filter or pinocchio's URDF loader), denser
interpolation than the planner and a safety margin (the paper's validation of a plan):

=====================================================  ======================================
what                                                   module
=====================================================  ======================================
a plan's waypoints and its rows of ``trajectories``    :mod:`~pipeline.motion.validator.trajectory`
the URDF's tree and collision shapes, SRDF pairs       :mod:`~pipeline.motion.validator.urdf`
coal shapes, bounding spheres, gripper boxes           :mod:`~pipeline.motion.validator.shapes`
rigid bodies, shapes and checked pairs of a robot      :mod:`~pipeline.motion.validator.build`
the model: kinematics, bounds, exact distances         :mod:`~pipeline.motion.validator.model`
the walk: interpolated states and their collisions     :mod:`~pipeline.motion.validator.walk`
the verdict: limits, holding, support, events          :mod:`~pipeline.motion.validator.verdict`
=====================================================  ======================================

The validator is :func:`pipeline.motion.validator.verdict.validate`.
"""
