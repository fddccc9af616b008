"""Tables and figures of the reports (pure: frames in, strings and figures out).

=============================================  ===========================================
concept                                        module
=============================================  ===========================================
Table I (time cost), Table II (success of the  :mod:`~pipeline.report.tables`
planners), strata, failures, ``metrics.json``
the paper's own numbers of Tables I and II     :mod:`~pipeline.report.paper`
Table II of the empty table and of scenes      :mod:`~pipeline.report.cells`
side by side (the ``cells_report`` tool)
the report's figures (success, online and      :mod:`~pipeline.report.figures`
offline times, counts)
an object's grasps and stable placements       :mod:`~pipeline.report.objects`
(the ``show`` tool)
coal shapes as meshes; the one colour map      :mod:`~pipeline.report.geometry`
robot, table and object scenes; a trajectory   :mod:`~pipeline.report.scene`
resampled in time for animations
a plan's keyframe strip and animation frames   :mod:`~pipeline.report.strips`
=============================================  ===========================================
"""
