"""The paper's online phase (pure): a task in, its plans, motions and validation out.

=============================================  ===========================================
paper                                          module
=============================================  ===========================================
tasks of a condition (Table II), strata,       :mod:`~pipeline.online.tasks`
random poses, clutter boxes
a cell: robot, table, scene and task obstacles :mod:`~pipeline.online.cell`
the planners' search from G_i to G_g, reasons  :mod:`~pipeline.online.search`
for no plan, ``# paths``, Table I timings
solving a task: G_i / G_g, search, Alg. 1,     :mod:`~pipeline.online.solve`
validation, stratum
=============================================  ===========================================

The partial graphs G_i / G_g themselves are :mod:`pipeline.regrasp.task_graphs`, Alg. 1 and
the validator :mod:`pipeline.motion`. The ``queries`` stage and the ``plan`` tool read the
inputs, call :func:`~pipeline.online.solve.solve` and write (:mod:`pipeline.query_tables`) or
print what it returns.
"""

from pipeline.online.cell import Cell, in_cell
from pipeline.online.search import TaskPlan, count_paths, failure_reason, search_task
from pipeline.online.solve import MotionInputs, Row, Solved, solve
from pipeline.online.tasks import Task, sample_feasible, sample_task, task_boxes

__all__ = [
    "Cell",
    "MotionInputs",
    "Row",
    "Solved",
    "Task",
    "TaskPlan",
    "count_paths",
    "failure_reason",
    "in_cell",
    "sample_feasible",
    "sample_task",
    "search_task",
    "solve",
    "task_boxes",
]
