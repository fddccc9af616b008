"""Geometry of the objects (pure: arrays and meshes in, arrays out): the paper's Sec. III inputs.

=============================================  ===========================================
concept                                        module
=============================================  ===========================================
the paper's five test objects (CSG solids)     :mod:`~pipeline.geometry.objects`
mesh cleanup, mass properties, convex parts    :mod:`~pipeline.geometry.mesh`
(the ``mesh`` stage)
force-closure grasps of a parallel-jaw         :mod:`~pipeline.geometry.grasps`
gripper (``grasps``)
stable placements on a table (``placements``)  :mod:`~pipeline.geometry.placements`
object poses on the table (placement x yaw x   :mod:`~pipeline.geometry.poses`
grid cell), gripper-table clearance of grasps,
the hand-over lattice x icosphere x rolls
=============================================  ===========================================
"""
