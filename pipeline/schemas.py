"""Every Parquet table of the pipeline: columns, dtypes, primary key, schema version.

:func:`pipeline.io.write_table` validates a frame against its schema, sorts it by the primary key
and writes it; :func:`pipeline.io.read_table` validates what it reads. The README's table catalogue
is kept in sync with :data:`TABLES` by a test (``tests/test_readme.py``).

Poses are ``Array(Float64, (4, 4))`` (``a_T_b``, metres); 3-vectors ``Array(Float64, 3)``.
IDs are dense ``Int32`` per table and are the only join keys.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import polars as pl

from pipeline.errors import TableError

POSE = pl.Array(pl.Float64, (4, 4))
VEC3 = pl.Array(pl.Float64, 3)
MAT3 = pl.Array(pl.Float64, (3, 3))
ID = pl.Int32
FLOAT_LIST = pl.List(pl.Float64)


@dataclass(frozen=True)
class TableSchema:
    """A declared table: ``columns`` in order, ``key`` (primary key, sorted), ``version``."""

    name: str
    columns: dict[str, pl.DataType]
    key: tuple[str, ...]
    version: int
    doc: str

    def subset(self, columns: Sequence[str]) -> TableSchema:
        """The schema of some of the columns, in the order given, with no key (a selection of
        columns is not the table: its key may be left out)."""
        unknown = [c for c in columns if c not in self.columns]
        if unknown:
            raise KeyError(f"table '{self.name}' has no column(s) {', '.join(unknown)}")
        return TableSchema(
            self.name, {c: self.columns[c] for c in columns}, (), self.version, self.doc
        )

    def validate(self, df: pl.DataFrame, source: str) -> pl.DataFrame:
        """Check columns and dtypes; return the frame with columns in declared order.

        Raises :class:`TableError` naming ``source`` and the offending column.
        """
        missing = [c for c in self.columns if c not in df.columns]
        if missing:
            raise TableError(
                f"{source}: table '{self.name}' lacks column(s) {', '.join(missing)} "
                f"(expected {', '.join(self.columns)})"
            )
        extra = [c for c in df.columns if c not in self.columns]
        if extra:
            raise TableError(f"{source}: table '{self.name}' has unexpected column(s) {extra}")
        for col, dtype in self.columns.items():
            if df.schema[col] != dtype:
                raise TableError(
                    f"{source}: column '{col}' of table '{self.name}' has dtype "
                    f"{df.schema[col]}, expected {dtype}"
                )
        if self.key and self._duplicate_key(df):
            raise TableError(f"{source}: duplicate primary key {self.key} in table '{self.name}'")
        return df.select(list(self.columns))

    def sorted_by_key(self, df: pl.DataFrame) -> bool:
        """Whether the rows are in (non-decreasing) key order; False for two or more rows when
        a key has nulls."""
        return self._adjacent(df)[0]

    def _duplicate_key(self, df: pl.DataFrame) -> bool:
        """Two rows with the same key: next to each other when the rows are sorted (one pass
        over adjacent rows: the tables are written sorted, and a hand-over pairs table has
        ~10^8 rows), else by hashing every key."""
        is_sorted, equal = self._adjacent(df)
        if is_sorted:
            return equal
        return df.select(self.key).unique().height != df.height

    def _adjacent(self, df: pl.DataFrame) -> tuple[bool, bool]:
        """(rows in key order, some two adjacent rows with equal keys); (False, False) when a
        key column has nulls (whose order and equality the hashing check decides)."""
        n = df.height
        if n < 2:
            return True, False
        if any(df[c].null_count() for c in self.key):
            return False, False
        less = np.zeros(n - 1, dtype=bool)
        equal = np.ones(n - 1, dtype=bool)
        for c in self.key:  # lexicographic: an earlier column decides unless it is equal
            a, b = df[c].slice(0, n - 1), df[c].slice(1)
            less |= equal & (a < b).to_numpy()
            equal &= (a == b).to_numpy()
        return bool((less | equal).all()), bool(equal.any())


TABLES: dict[str, TableSchema] = {}


def declare(
    name: str, columns: dict[str, pl.DataType], key: tuple[str, ...], version: int, doc: str
) -> TableSchema:
    schema = TableSchema(name, columns, key, version, doc)
    TABLES[name] = schema
    return schema


def get(name: str) -> TableSchema:
    try:
        return TABLES[name]
    except KeyError:
        raise TableError(f"unknown table '{name}'; tables are: {', '.join(TABLES)}") from None


# --- mesh -------------------------------------------------------------------------------------
OBJECTS = declare(
    "objects",
    {
        "name": pl.String,
        "source": pl.String,
        "scale": pl.Float64,
        "n_vertices": pl.Int64,
        "n_faces": pl.Int64,
        "watertight": pl.Boolean,
        "repaired": pl.Boolean,
        "volume_m3": pl.Float64,
        "com_m": VEC3,
        "extents_m": VEC3,
        "inertia": MAT3,
        "mass_kg": pl.Float64,
        "n_parts": pl.Int64,
    },
    key=("name",),
    version=1,
    doc="one row per object: the cleaned mesh, its mass properties (SI) and part count",
)

CONVEX_PARTS = declare(
    "convex_parts",
    {
        "part_id": ID,
        "vertices": pl.List(VEC3),
        "faces": pl.List(pl.Array(pl.Int32, 3)),
        "volume_m3": pl.Float64,
    },
    key=("part_id",),
    version=1,
    doc="convex decomposition (coacd) of the cleaned mesh, object frame, metres",
)

# --- grasps -----------------------------------------------------------------------------------
GRASPS = declare(
    "grasps",
    {
        "grasp_id": ID,
        "obj_T_grasp": POSE,
        "jaw_width_m": pl.Float64,
        "contact_a": VEC3,
        "contact_b": VEC3,
        "normal_a": VEC3,
        "normal_b": VEC3,
        "quality": pl.Float64,
    },
    key=("grasp_id",),
    version=1,
    doc="force-closure, collision-free grasps of one gripper on one object, best first; "
    "obj_T_grasp is the TCP frame (z approach, y closing) in the object frame; outward normals; "
    "metadata: gripper, mu",
)

# --- placements -------------------------------------------------------------------------------
PLACEMENTS = declare(
    "placements",
    {
        "placement_id": ID,
        "table_T_obj": POSE,
        "support_polygon": pl.List(pl.Array(pl.Float64, 2)),
        "stability": pl.Float64,
        "com_height_m": pl.Float64,
    },
    key=("placement_id",),
    version=1,
    doc="stable resting poses on a table (z = 0, COM above the origin), most stable first; "
    "support_polygon: CCW xy points of the contact facet in the table frame",
)

# --- poses ------------------------------------------------------------------------------------
POSES = declare(
    "poses",
    {
        "pose_id": ID,
        "placement_id": ID,
        "yaw_idx": ID,
        "cell_ix": ID,
        "cell_iy": ID,
        "world_T_obj": POSE,
    },
    key=("pose_id",),
    version=1,
    doc="discretised table poses: placement x yaw x table grid cell, world (robot root) frame",
)

PLACEMENT_GRASPS = declare(
    "placement_grasps",
    {"placement_id": ID, "grasp_id": ID, "status": pl.String},
    key=("placement_id", "grasp_id"),
    version=1,
    doc="whether each grasp's open gripper clears the table in each placement "
    "(`ok` / `table_collision`); independent of yaw and position",
)

# --- ikcd -------------------------------------------------------------------------------------
Q = pl.List(pl.Float64)  # a joint configuration of one arm, rad (null when infeasible)

IKCD = declare(
    "ikcd",
    {
        "arm": pl.String,
        "pose_id": ID,
        "grasp_id": ID,
        "status": pl.String,
        "q_grasp": Q,
        "q_pregrasp": Q,
        "q_lift": Q,
    },
    key=("arm", "pose_id", "grasp_id"),
    version=1,
    doc="per arm, table pose and table-accessible grasp: IK at grasp, pre-grasp and lift and "
    "their collision status (`ok`, `out_of_reach`, `ik_fail`, `self_collision`, ...)",
)

TABLE_REST = declare(
    "table_rest",
    {"pose_id": ID, "status": pl.String},
    key=("pose_id",),
    version=1,
    doc="per table pose: whether the object lying there clears the robot at rest (`ok` / "
    "`object_collision`); where it does not, an arm can regrasp it there only at its opening "
    "(the jaw changes at rest)",
)

# --- handover ---------------------------------------------------------------------------------
HANDOVER_POSES = declare(
    "handover_poses",
    {"handover_id": ID, "position_id": ID, "orientation_id": ID, "world_T_obj": POSE},
    key=("handover_id",),
    version=1,
    doc="hand-over poses: lattice position x icosphere direction x roll (COM on the lattice point)",
)

HANDOVER_GRASPS = declare(
    "handover_grasps",
    {
        "arm": pl.String,
        "handover_id": ID,
        "grasp_id": ID,
        "status": pl.String,
        "q_grasp": Q,
        "q_pregrasp": Q,
    },
    key=("arm", "handover_id", "grasp_id"),
    version=1,
    doc="per arm, hand-over pose and grasp: IK at grasp and pre-grasp, self and held-object "
    "collision status",
)

HANDOVER_PAIRS = declare(
    "handover_pairs",
    {"handover_id": ID, "grasp_left": ID, "grasp_right": ID, "status": pl.String},
    key=("handover_id", "grasp_left", "grasp_right"),
    version=3,
    doc="every (left grasp, right grasp) pair both arms reach at a hand-over pose: `ok` "
    "(grippers and arms clear), `gripper_collision` (the grippers collide, checked first), "
    "`arm_collision` (at the two grasps), `approach_collision` (an arm at its pre-grasp hits "
    "the other arm holding the object at its grasp, either way round), `release_collision` "
    "(handover.release_check, on by default: an arm open at its grasp hits the other holding "
    "it there), "
    "or `not_checked` "
    "(left out by handover.max_pairs_per_pose; none by default)",
)


# --- graph ------------------------------------------------------------------------------------
NODES = declare(
    "nodes",
    {
        "node_id": ID,
        "kind": pl.Int8,
        "arm": pl.Int8,
        "pose_id": ID,
        "handover_id": ID,
        "grasp_id": ID,
        "rest_group": ID,
        "q": Q,
    },
    key=("node_id",),
    version=2,
    doc="the compact super regrasp graph (auto planner): kind 0 grip(arm, pose, grasp), "
    "1 hgrip(arm, handover, grasp), 2 rest hub, 3 hold(arm, grasp) hub; arm 0 right, 1 left, "
    "-1 shared; ids -1 where not applicable; rest_group: grip and rest hub nodes, 0 unless the "
    "pose's hub is split by opening (the object there touches the robot at rest); q: the arm "
    "configuration of grip/hgrip nodes (rad)",
)

EDGES = declare(
    "edges",
    {
        "edge_id": ID,
        "src": ID,
        "dst": ID,
        "kind": pl.Int8,
        "base": pl.Float64,
        "tie": pl.Float64,
        "cost": pl.Float64,
    },
    key=("edge_id",),
    version=1,
    doc="undirected edges of the super graph: kind 0 table (grip-rest, 0.5), 1 transfer "
    "(grip/hgrip-hold, 0), 2 hand-over (hgrip left-hgrip right, 1); cost = base + joint-travel "
    "tie-break",
)

# --- plan / queries ---------------------------------------------------------------------------
_STEP_COLUMNS: dict[str, pl.DataType] = {
    "step": ID,
    "kind": pl.String,
    "arm": pl.String,
    "grasp_id": ID,
    "at": pl.String,
    "pose_id": ID,
    "handover_id": ID,
    "next_arm": pl.String,
    "next_grasp_id": ID,
    "world_T_obj": POSE,
}

PLAN = declare(
    "plan",
    dict(_STEP_COLUMNS),
    key=("step",),
    version=1,
    doc="one plan, step by step: kind pick | transfer | regrasp-on-table | hand-over | place; "
    "at initial | goal | table (pose_id) | handover (handover_id); next_arm/next_grasp_id the "
    "new grasp of a regrasp or hand-over; world_T_obj the object pose at the step",
)

TASKS = declare(
    "tasks",
    {
        "task_id": ID,
        "condition": pl.String,
        "stratum": pl.Int32,
        "n_obstacles": pl.Int32,
        "obstacles": pl.String,
        "init_placement": ID,
        "init_x": pl.Float64,
        "init_y": pl.Float64,
        "init_yaw": pl.Float64,
        "goal_placement": ID,
        "goal_x": pl.Float64,
        "goal_y": pl.Float64,
        "goal_yaw": pl.Float64,
        "init_world_T_obj": POSE,
        "goal_world_T_obj": POSE,
        "init_tries": pl.Int32,
        "goal_tries": pl.Int32,
        "init_grips_right": pl.Int32,
        "init_grips_left": pl.Int32,
        "goal_grips_right": pl.Int32,
        "goal_grips_left": pl.Int32,
    },
    key=("task_id",),
    version=3,
    doc="seeded random tasks of a condition (ir-gr, il-gl, ir-gl, il-gr: the arm that picks at "
    "the initial pose, the arm that places at the goal): a stable placement at (x, y) m and yaw "
    "rad on the table for the initial and the goal pose, resampled (tries) until the "
    "condition's start arm has a feasible grasp at the initial pose and its goal arm at the "
    "goal, and the object there clears the robot at rest; stratum: the fewest regrasps + "
    "hand-overs of the auto planner under the condition (null: not connected); n_obstacles, "
    "obstacles: the task's random boxes (queries.n_obstacles; JSON: name, size_m, xyz, yaw); "
    "*_grips_*: feasible grasps per arm (the partial graphs G_i, G_g, in the task's cell)",
)

RESULTS = declare(
    "results",
    {
        "task_id": ID,
        "planner": pl.String,
        "condition": pl.String,
        "success": pl.Boolean,
        "graph_success": pl.Boolean,
        "n_regrasp": pl.Int32,
        "n_handover": pl.Int32,
        "arms_used": pl.String,
        "path_cost": pl.Float64,
        "failure": pl.String,
        "motion_success": pl.Boolean,
        "n_replans": pl.Int32,
        "min_clearance_m": pl.Float64,
        "max_penetration_m": pl.Float64,
    },
    key=("task_id", "planner", "condition"),
    version=5,
    doc="per task and planner (single | dual | auto), under the task's condition: success = "
    "a validated trajectory of the plan (after Alg. 1's replans); graph_success = the graph "
    "search found a plan; the executed plan's counts, arms (right, left, right+left) and "
    "cost, or the failure (not_applicable, no_start_grasp, no_goal_grasp, disconnected, "
    "motion: ...); motion_success and n_replans where motion was planned; min_clearance_m and "
    "max_penetration_m from the independent validator (metres; NaN where nothing was "
    "validated). Times are in "
    "`online_timings`, so that rebuilds give byte-identical results",
)

PLANS = declare(
    "plans",
    {"task_id": ID, "planner": pl.String, "condition": pl.String, **_STEP_COLUMNS},
    key=("task_id", "planner", "condition", "step"),
    version=1,
    doc="the steps of every successful plan of `results` (columns of `plan`)",
)

ONLINE_TIMINGS = declare(
    "online_timings",
    {
        "task_id": ID,
        "ikcd_init_s": pl.Float64,
        "ikcd_goal_s": pl.Float64,
        "sg_s": pl.Float64,
        "search_s": pl.Float64,
        "online_s": pl.Float64,
        "n_init_grips": pl.Int32,
        "n_goal_grips": pl.Int32,
        "n_paths": pl.Int32,
        "motion_s": pl.Float64,
    },
    key=("task_id",),
    version=3,
    doc="reports/timings/queries: per task the online cost of Table I (wall s): IK,CD(G_i), "
    "IK,CD(G_g), SG (connecting them to the super graph), search (auto planner, any arms); "
    "n_paths: (initial grasp, goal grasp) pairs joined by a fewest-count path; motion_s: "
    "motion planning of all the task's rows",
)


# --- motion -----------------------------------------------------------------------------------
TRAJECTORIES = declare(
    "trajectories",
    {
        "task_id": ID,
        "planner": pl.String,
        "condition": pl.String,
        "segment": ID,
        "index": ID,
        "step": ID,
        "kind": pl.String,
        "arm": pl.String,
        "attached": pl.String,
        "q": FLOAT_LIST,
        "jaw_right_m": pl.Float64,
        "jaw_left_m": pl.Float64,
        "grasp_right": ID,
        "grasp_left": ID,
        "world_T_obj": POSE,
    },
    key=("task_id", "planner", "condition", "segment", "index"),
    version=1,
    doc="validated motion of every plan, one row per waypoint (straight joint-space lines "
    "between rows): segment kind transit | transfer | handover | approach | retreat | lift | "
    "descend | grasp | release | preshape, moving arm (right | left | both | none), attached "
    "(holder: right | left | both | none), q the full robot configuration (rad), jaw widths "
    "(m), held grasp ids (-1 none), world_T_obj the object pose",
)


# --- execution --------------------------------------------------------------------------------
EXECUTION = declare(
    "execution",
    {
        "task_id": ID,
        "planner": pl.String,
        "condition": pl.String,
        "duration_s": pl.Float64,
        "move_s": pl.Float64,
        "event_s": pl.Float64,
        "n_segments": ID,
        "n_lines": ID,
        "timing_ok": pl.Boolean,
        "reason": pl.String,
    },
    key=("task_id", "planner", "condition"),
    version=1,
    doc="per validated trajectory of `trajectories`: the time a robot takes to execute it "
    "(s; TOPP-RA within the URDF's velocity and the configured acceleration limits, rest to "
    "rest on every straight line), of it moving and in grasp/release/preshape events, its "
    "segments and straight lines, and the validator's verdict on the timed samples "
    "(timing_ok; reason: the first limit or path check it breaks, empty when it passes)",
)

TIMED_TRAJECTORIES = declare(
    "timed_trajectories",
    {
        "task_id": ID,
        "planner": pl.String,
        "condition": pl.String,
        "sample": ID,
        "segment": ID,
        "kind": pl.String,
        "t_s": pl.Float64,
        "q": FLOAT_LIST,
        "qd": FLOAT_LIST,
        "qdd": FLOAT_LIST,
        "jaw_right_m": pl.Float64,
        "jaw_left_m": pl.Float64,
    },
    key=("task_id", "planner", "condition", "sample"),
    version=1,
    doc="the timed trajectories of `execution`, sampled every `execution.table_dt_s` and at "
    "every straight line's and event's end (where the robot is at rest): t_s from the plan's "
    "start, q, qd, qdd the full configuration's positions (rad), velocities (rad/s) and "
    "accelerations (rad/s²) from the time law, jaw widths (m); segment and kind as in "
    "`trajectories` (kind grasp | release | preshape: joints still, jaws moving)",
)


def markdown_catalogue() -> str:
    """The README's table catalogue, generated from :data:`TABLES` (a test keeps them equal)."""
    lines = ["| table | key | columns | what |", "|---|---|---|---|"]
    for s in TABLES.values():
        cols = ", ".join(f"`{c}`" for c in s.columns)
        key = ", ".join(s.key)
        lines.append(f"| `{s.name}` (v{s.version}) | {key} | {cols} | {s.doc} |")
    return "\n".join(lines)


if __name__ == "__main__":
    print(markdown_catalogue())
