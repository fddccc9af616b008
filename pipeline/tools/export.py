"""``export`` tool: one validated plan of ``queries``, timed, as a JointTrajectory JSON and a CSV.

    python -m pipeline stage=export robot=nextage object=ttube export.task_id=3 \\
        [export.planner=auto] [export.condition=ir-gl]

Reads ``data/processed/queries/<robot>/<object>/trajectories.parquet``, selects the plan of
``export.task_id`` / ``export.planner`` / ``export.condition`` (null: the task's condition;
``export.task_id=null``: the example the ``render`` stage draws, the first plan with a
hand-over), times it as the ``execution`` stage does (:mod:`pipeline.motion.timing`, sampled
every ``motion.timing_dt_s``), has the validator check the timing and writes
``data/processed/export/<robot>/<object>/task<id>_<planner>_<condition>.json`` (shaped as a ROS
``trajectory_msgs/JointTrajectory``: ``joint_names`` and ``points`` with ``positions``,
``velocities``, ``accelerations``, ``time_from_start``; each point also has its jaw widths and
its segment's kind) and ``.csv`` (the same samples, one row each). A plan that is not there is
one ``error:`` line naming the plans that are, and exit 1.
"""

from __future__ import annotations

import logging

from pipeline import catalog
from pipeline.config import Config
from pipeline.inputs.plan_view import chosen_trajectory
from pipeline.inputs.robot import load_robot
from pipeline.motion.validator.trajectory import trajectory_from_frame
from pipeline.tools.plan import export_timed

log = logging.getLogger(__name__)


def run(cfg: Config) -> None:
    assert cfg.robot is not None and cfg.object is not None
    sel = cfg.export
    df = catalog.read(cfg, "trajectories")
    task_id, mine = chosen_trajectory(cfg, df, sel.task_id, sel.planner, sel.condition, "export")
    condition = str(mine["condition"][0])
    robot = load_robot(cfg.robot, cfg.gripper)
    traj = trajectory_from_frame(mine, robot.arm_names)
    out = catalog.stage_dir(cfg, "export", ("robot", "object"))
    stem = f"task{task_id}_{sel.planner}_{condition}"
    print(
        f"plan {cfg.robot.name}/{cfg.object.name} task {task_id} ({sel.planner}, {condition}): "
        f"{len(traj)} waypoints in {len(set(traj.segment.tolist()))} segments"
    )
    export_timed(cfg, robot, traj, out / f"{stem}.json", out / f"{stem}.csv")
