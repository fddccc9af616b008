"""What online planning reads: the search graphs, the small upstream tables, the grip index.

Everything here reads through :mod:`pipeline.catalog` and returns arrays, models and plain
dataclasses; nothing writes. (Stages never import each other: what two of them read alike
lives here.)
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import polars as pl

from pipeline import catalog
from pipeline.columns import q_matrix
from pipeline.config import Config, TableConfig
from pipeline.errors import ConfigError, TableError
from pipeline.feasibility.grips import KeyPoseParams
from pipeline.inputs.feasibility import key_pose_params
from pipeline.inputs.mesh import load_mesh_outputs
from pipeline.inputs.robot import online_threads, robot_with_object
from pipeline.inputs.scene import Scene, load_scene, robot_in_scene
from pipeline.memory import MEMORY_FIX, check_memory
from pipeline.motion.replanning import ArmGrips, GripIndex
from pipeline.online.cell import Cell
from pipeline.regrasp.kinds import EdgeKind, Grips, HandoverPairs, NodeKind, time_costs
from pipeline.regrasp.search import build_search_graphs
from pipeline.regrasp.search_graph import SearchGraph
from pipeline.regrasp.task_graphs import ObjectGrasps, TaskPose, partial_graph
from pipeline.robot.gripper import Gripper
from pipeline.robot.robot import Robot
from pipeline.vocab import OK

# peak memory of loading the search graphs per hand-over edge of the graph, with the chunked
# build and the two-column read (measured at scale=paper, in a bare process: 14.2 GB for nextage
# x drill's 98.1 M, 145 B each; 3.0 GB for nextage x ttube's 15.2 M, 197 B each)
ONLINE_BYTES_PER_HANDOVER_EDGE = 200
HAND_COLS = ("src", "dst")  # what the rebuild reads of the edges table


@dataclass
class OnlineInputs(Cell):
    """Everything online planning of one robot x object needs, loaded once: the cell
    (:class:`~pipeline.online.cell.Cell`: robot in the scene, object, its parts, IK schedule),
    the search graphs, the table, the graph's poses and the scene."""

    graphs: dict[str, SearchGraph]
    table: TableConfig  # the scene's table (the robot's unless the scene changes it)
    pose_T: np.ndarray  # (n, 4, 4) the graph's table poses (poses.world_T_obj)
    handover_T: np.ndarray  # (h, 4, 4) hand-over poses
    scene: Scene | None = None  # the cell (cfg.scene); its obstacles are in robot.scene


def load_online(cfg: Config) -> OnlineInputs:
    """Read the graph and the small upstream tables; build the robot with the object."""
    graphs = load_search_graphs(cfg)
    poses = catalog.read(cfg, "poses")
    hposes = catalog.read(cfg, "handover_poses")
    task = load_task_inputs(cfg)
    return replace(
        task,
        graphs=graphs,
        pose_T=poses["world_T_obj"].to_numpy().reshape(-1, 4, 4),
        handover_T=hposes["world_T_obj"].to_numpy().reshape(-1, 4, 4),
    )


def load_object_grasps(cfg: Config) -> ObjectGrasps:
    """The object's placements and grasps as online IK needs them (``placements``, ``grasps``
    and the ``poses`` stage's table clearance, ``placement_grasps``)."""
    assert cfg.object is not None and cfg.gripper is not None and cfg.robot is not None
    gripper = Gripper.from_config(cfg.gripper)
    pg = catalog.read(cfg, "placement_grasps")
    placements = catalog.read(cfg, "placements")
    grasps = catalog.read(cfg, "grasps")
    accessible = np.zeros((placements.height, grasps.height), dtype=bool)
    ok = pg.filter(pl.col("status") == "ok")
    accessible[ok["placement_id"].to_numpy(), ok["grasp_id"].to_numpy()] = True
    jaw = grasps["jaw_width_m"].to_numpy()
    return ObjectGrasps(
        name=cfg.object.name,
        table_T_obj=placements["table_T_obj"].to_numpy().reshape(-1, 4, 4),
        obj_T_grasp=grasps["obj_T_grasp"].to_numpy().reshape(-1, 4, 4),
        jaw_m=jaw,
        open_jaw_m=gripper.open_jaw(jaw),
        accessible=accessible,
        table_height_m=cfg.robot.table.height_m,
    )


def load_task_inputs(cfg: Config) -> OnlineInputs:
    """What drawing and checking a task pose needs: the robot with the object in the scene,
    the object's grasps, the IK schedule and the table; no graphs (empty) or grid poses
    (none), so only the ``mesh``, ``placements``, ``grasps`` and ``poses`` (its
    ``placement_grasps``) stages must have run."""
    assert cfg.robot is not None and cfg.object is not None
    assert cfg.gripper is not None
    name = cfg.object.name
    obj = load_object_grasps(cfg)
    parts = load_mesh_outputs(cfg, name).parts
    base = robot_with_object(cfg.robot, cfg.gripper, name, parts, online_threads(cfg.compute))
    assert base.table is not None
    scene = load_scene(cfg, base.table)
    robot = robot_in_scene(base, scene)
    if robot is not base:
        robot.add_object(name, parts)
    t = scene.table
    table = TableConfig(t.height_m, list(t.center_xy_m), list(t.size_xy_m), t.thickness_m)
    params = key_pose_params(cfg)  # the offline stages' IK schedule: one schedule everywhere
    warm_up(robot, obj, params, table.center_xy_m)
    return OnlineInputs(
        robot=robot,
        graphs={},
        obj=obj,
        params=params,
        parts=parts,
        table=table if scene.table != base.table else cfg.robot.table,
        pose_T=np.zeros((0, 4, 4)),
        handover_T=np.zeros((0, 4, 4)),
        scene=scene,
    )


def warm_up(robot: Robot, obj: ObjectGrasps, params: KeyPoseParams, xy: list[float]) -> None:
    """One tiny IK + collision call per arm, so that the robot's lazily built collision pools
    and IK tables are not billed to the first task's online time."""
    for pid in np.flatnonzero(obj.accessible.any(axis=1))[:1]:
        g = np.flatnonzero(obj.accessible[pid])[:64]  # enough rows for the threaded kernels
        tiny = replace(obj, accessible=np.isin(np.arange(obj.accessible.shape[1]), g)[None])
        pose = TaskPose(0, float(xy[0]), float(xy[1]), 0.0)
        partial_graph(robot, replace(tiny, table_T_obj=obj.table_T_obj[[pid]]), pose, params)


def load_search_graphs(cfg: Config) -> dict[str, SearchGraph]:
    """Search graphs of every planner, rebuilt from the ``graph`` stage's nodes and edges.

    The grip/hgrip nodes are the cleaned inputs of the build and the hand-over edges its pairs,
    so the rebuild is the same vectorised build as the stage's (~0.6 s at the paper's scale)
    and needs none of the big upstream tables. A stale table is a :class:`TableError`.
    """
    d = catalog.output_dir(cfg, "graph")
    meta = catalog.read_metadata(cfg, "nodes")
    n_hand = int(meta.get("stats", {}).get("edges_handover", 0))
    if cfg.compute.memory_check:
        assert cfg.robot is not None and cfg.object is not None
        check_memory(
            f"loading the search graphs of {cfg.robot.name}/{cfg.object.name}",
            n_hand * ONLINE_BYTES_PER_HANDOVER_EDGE,
            f"{n_hand / 1e6:.1f} M hand-over edges at ~{ONLINE_BYTES_PER_HANDOVER_EDGE} B each",
            MEMORY_FIX,
        )
    nodes = catalog.read(cfg, "nodes")
    # the build needs only the hand-over edges' ends (the other edges follow from the nodes)
    hand = catalog.read(cfg, "edges", where=("kind", int(EdgeKind.HANDOVER)), columns=HAND_COLS)
    n_edges = catalog.count_rows(cfg, "edges")
    cross = bool(meta.get("allow_cross_arm_table_regrasp", False))
    if cross != cfg.graph.allow_cross_arm_table_regrasp:
        raise ConfigError(
            f"{d}: the graph was built with graph.allow_cross_arm_table_regrasp={cross}; "
            "rerun stage=graph with the new value"
        )
    kind_cost = search_kind_cost(cfg)
    graphs = search_graphs_from_tables(nodes, hand, int(meta["n_grasps"]), cross, kind_cost)
    auto = graphs["auto"].graph
    if (auto.n_nodes, auto.n_edges) != (nodes.height, n_edges):
        raise TableError(f"{d}: nodes/edges do not rebuild to the same graph; rerun stage=graph")
    return graphs


def search_kind_cost(cfg: Config) -> tuple[float, float, float, float] | None:
    """The edge kinds' costs of ``search.cost`` (None: ``regrasps``, the paper's)."""
    s = cfg.search
    if s.cost == "regrasps":
        return None
    if s.cost != "time":
        raise ConfigError(f"search.cost={s.cost!r}: the costs are regrasps (the paper's) or time")
    try:
        return time_costs(s.regrasp_s, s.handover_s)
    except ValueError as exc:
        fix = "(search.regrasp_s, search.handover_s)"
        raise ConfigError(f"search.cost=time: {exc} {fix}") from None


def search_graphs_from_tables(
    nodes: pl.DataFrame,
    edges: pl.DataFrame,
    n_grasps: int,
    cross_arm: bool,
    kind_cost: tuple[float, float, float, float] | None = None,
) -> dict[str, SearchGraph]:
    """Rebuild every planner's search graph from a ``nodes`` and an ``edges`` table (its
    hand-over rows suffice: ``src`` and ``dst`` of kind HANDOVER); ``kind_cost``: the edge
    kinds' costs (:func:`search_kind_cost`; None: the paper's)."""
    kind = nodes["kind"].to_numpy()
    arm = nodes["arm"].to_numpy().astype(np.int64)
    pose, hid = nodes["pose_id"].to_numpy(), nodes["handover_id"].to_numpy()
    grasp, group = nodes["grasp_id"].to_numpy(), nodes["rest_group"].to_numpy()

    def grips(k: int, where: np.ndarray) -> Grips:
        rows = np.flatnonzero(kind == k)
        q_col = nodes["q"].gather(rows)
        q = q_matrix(q_col) if len(rows) and q_col.null_count() == 0 else None
        table = k == int(NodeKind.GRIP)
        return Grips(arm[rows], where[rows], grasp[rows], q, group[rows] if table else None)

    if "kind" in edges.columns:
        edges = edges.filter(pl.col("kind") == int(EdgeKind.HANDOVER))
    left, right = edges["src"].to_numpy(), edges["dst"].to_numpy()
    pairs = HandoverPairs(hid[left], grasp[left], grasp[right])
    return build_search_graphs(
        grips(int(NodeKind.GRIP), pose),
        grips(int(NodeKind.HGRIP), hid),
        pairs,
        allow_cross_arm_table_regrasp=cross_arm,
        n_grasps=n_grasps,
        kind_cost=kind_cost,
    )


def grip_index(cfg: Config, inputs: OnlineInputs) -> GripIndex:
    """Configurations of the offline grips (``ikcd``, ``handover_grasps``) for motion planning."""
    # only the feasible rows and the columns used (most rows of both tables are infeasible)
    q_cols = ["q_grasp", "q_pregrasp"]
    ok = ("status", OK)
    ikcd = catalog.read(cfg, "ikcd", ok, ["arm", "pose_id", "grasp_id", *q_cols, "q_lift"])
    hg = catalog.read(cfg, "handover_grasps", ok, ["arm", "handover_id", "grasp_id", *q_cols])
    k = len(inputs.obj.jaw_m)
    out: dict[str, dict[str, ArmGrips]] = {"table": {}, "handover": {}}
    for arm in inputs.robot.arm_names:
        dof = inputs.robot.arm(arm).dof
        for kind, df, place in (("table", ikcd, "pose_id"), ("handover", hg, "handover_id")):
            rows = df.filter(pl.col("arm") == arm)

            def q(col: str, rows: pl.DataFrame = rows, dof: int = dof) -> np.ndarray:
                return rows[col].list.to_array(dof).to_numpy().reshape(-1, dof)

            lift = q("q_lift") if kind == "table" else None
            out[kind][arm] = ArmGrips.build(
                rows[place].to_numpy(),
                rows["grasp_id"].to_numpy(),
                k,
                q("q_grasp"),
                q("q_pregrasp"),
                lift,
            )
    return GripIndex(out["table"], out["handover"], inputs.pose_T, inputs.handover_T)
