"""Structured configs: one dataclass per config group, registered in Hydra's ConfigStore.

A typo or a wrong type in an override fails at once with Hydra's own message. The dataclasses are
mutable on purpose (frozen ones break overrides). Pure packages never see these objects: stages
turn them into plain arguments.

Groups (files under ``conf/<group>/<name>.yaml``): ``stage``, ``object``, ``robot``, ``gripper``,
``scale``, ``compute``. Stage parameters live in top-level sections named after the stage
(``mesh.coacd_threshold=0.05``) so that every stage's parameters are always composed and typed.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING

from pipeline.motion.params import MotionParams

CONF_DIR = Path(__file__).resolve().parent.parent / "conf"
GROUPS = ("stage", "object", "robot", "gripper", "scale", "compute", "motion")


@dataclass
class ObjectConfig:
    """An object mesh and its physical properties."""

    name: str = MISSING
    path: str = MISSING  # relative to the project root, or absolute
    units: str = "mm"  # mm | cm | m: the unit the mesh file is written in
    density_kg_m3: float = 1000.0
    mu: float = 0.5  # Coulomb friction coefficient gripper pad / object
    max_extent_m: float = 2.0  # a mesh larger than this in metres is an error (wrong units?)


@dataclass
class GripperConfig:
    """A parallel-jaw gripper described by data (see pipeline/robot/gripper.py).

    TCP frame convention: z = approach (from the palm towards the object), y = closing axis
    (the fingers move along ±y), x = y × z (right-handed). The TCP sits midway between the
    finger pads, at the middle of their length. ``clearance_m`` is added to the contact distance
    to get the stored jaw width, and once more when checking the open fingers for collision.
    """

    name: str = MISSING
    stroke_min_m: float = 0.0
    stroke_max_m: float = 0.085
    pad_width_m: float = 0.020  # along x of the TCP frame
    pad_length_m: float = 0.035  # along z (approach)
    pad_thickness_m: float = 0.005
    finger_length_m: float = 0.06
    finger_thickness_m: float = 0.012
    finger_width_m: float = 0.022
    palm_size_m: list[float] = field(default_factory=lambda: [0.075, 0.12, 0.094])
    # flange_T_tcp as xyz (m) + rpy (rad): the TCP frame in the arm's flange frame
    flange_T_tcp_xyz: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.15])
    flange_T_tcp_rpy: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    clearance_m: float = 0.004  # added to the contact distance to get the open jaw width
    mass_kg: float = 0.9


@dataclass
class MountConfig:
    """Where the gripper's mounting frame sits in the flange link's frame."""

    xyz: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])  # metres
    rpy: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])  # rad, fixed x, y, z


@dataclass
class HandConfig:
    """The robot's own hand as the gripper (pipeline/robot/hand.py): its prismatic finger
    joints; the jaw stroke, pads and TCP are derived from their limits and geometry."""

    finger_joints: list[str] = MISSING


@dataclass
class ArmConfig:
    """One arm of a robot (see pipeline/robots.py)."""

    joints: list[str] = MISSING  # URDF joint names, from the base to the flange
    flange: str = MISSING  # URDF link the gripper is mounted on (z = approach, y = closing)
    home: list[float] = MISSING  # rad, one per joint
    # the configured gripper's mounting frame in the flange frame (null: the flange frame
    # itself): for a flange whose z is not the approach, or an adapter plate
    mount: MountConfig | None = None
    # the robot's own hand on this flange as the gripper instead of the configured one
    hand: HandConfig | None = None


@dataclass
class TableConfig:
    """A table in the robot's world (URDF root) frame."""

    height_m: float = MISSING  # z of the table top
    center_xy_m: list[float] = MISSING
    size_xy_m: list[float] = MISSING
    thickness_m: float = 0.05


@dataclass
class BoxConfig:
    min_m: list[float] = MISSING
    max_m: list[float] = MISSING


@dataclass
class RobotCollisionConfig:
    """How the URDF's collision meshes become shapes (pipeline/robot/meshes.py); primitives
    are used as they are. Defaults here, not in every robot's YAML: a user's config need not
    mention meshes."""

    mesh_mode: str = "hull"  # hull (one convex hull per mesh) | coacd (convex parts) | bvh


@dataclass
class CellPartConfig:
    """One URDF of a cell (several robots in one world frame, pipeline/robot/cell.py)."""

    urdf: str = MISSING  # a path or package:// path, as robot.urdf
    prefix: str = ""  # prepended to the part's link and joint names (needed when two parts clash)
    srdf: str | None = None  # the part's SRDF (its link names without the prefix)
    xyz: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])  # its root in the cell, m
    rpy: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])  # rad, fixed x, y, z


@dataclass
class RobotConfig:
    name: str = MISSING
    urdf: str | None = None  # relative to the project root, or absolute, or package://
    # several URDFs composed into one robot (instead of urdf): the world frame is the cell's
    cell: list[CellPartConfig] = field(default_factory=list)
    # links whose collision geometry is left out (fnmatch patterns), e.g. the robot's own hand
    # when another gripper is mounted: [gripper_left_*, gripper_right_*]
    drop_links: list[str] = field(default_factory=list)
    disabled_pairs: str | None = None  # a file of link pairs never checked for collision
    srdf: str | None = None  # robot_setup imports its disabled collision pairs
    # continuous joints (wrist and forearm rolls of many published arms) become revolute
    # joints within [-this, this] rad: the planner gives every arm joint one angle
    continuous_limit_rad: float = 3.141592653589793
    # folders that hold the packages of package:// mesh paths (relative to the project root,
    # or absolute); installed description packages (example-robot-data) are searched after
    package_dirs: list[str] = field(default_factory=list)
    collision: RobotCollisionConfig = field(default_factory=RobotCollisionConfig)
    arms: dict[str, ArmConfig] = field(default_factory=dict)  # "right", "left"
    locked: dict[str, float] = field(default_factory=dict)  # joint -> value, rad; others: 0
    table: TableConfig = field(default_factory=TableConfig)
    handover_box: BoxConfig = field(default_factory=BoxConfig)


@dataclass
class ObstacleConfig:
    """One obstacle of a scene (pipeline/robot/obstacles.py)."""

    name: str = MISSING
    shape: str = MISSING  # box | cylinder | mesh
    size_m: list[float] | None = None  # box: full extents along its x, y, z
    radius_m: float | None = None  # cylinder (its axis is its z)
    length_m: float | None = None
    path: str | None = None  # mesh: any file trimesh reads (relative to the project root)
    units: str = "m"  # mesh: m | mm
    frame: str = "table"  # table: xyz from the table top's centre (z up); world: the robot's
    xyz: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])  # its centre, metres
    rpy: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])  # rad, fixed x, y, z


@dataclass
class SceneTableConfig:
    """Changes to the robot's table; a field left null keeps the robot's value."""

    height_m: float | None = None
    center_xy_m: list[float] | None = None
    size_xy_m: list[float] | None = None


@dataclass
class SceneConfig:
    """The cell at query time (conf/scene/<name>.yaml): the table and obstacles. The offline
    stages never see it; plan, queries, render and view do."""

    name: str = MISSING
    table: SceneTableConfig = field(default_factory=SceneTableConfig)
    obstacles: list[ObstacleConfig] = field(default_factory=list)


@dataclass
class ScaleConfig:
    """How finely the pipeline discretises: smoke (tests), default, paper."""

    name: str = MISSING
    n_surface_samples: int = MISSING
    n_rotations: int = MISSING
    n_yaw: int = MISSING
    grid: list[int] = MISSING
    handover_lattice: list[int] = MISSING
    icosphere_level: int = MISSING
    n_rolls: int = MISSING
    n_queries: int = MISSING


@dataclass
class ComputeConfig:
    backend: str = MISSING  # loky | dask | ray
    n_jobs: int = MISSING  # -1: all cores
    chunk_size: int = MISSING
    address: str | None = MISSING  # scheduler address for dask / ray
    # processes for the queries stage's conditions; 1: one after another (timings undisturbed)
    query_jobs: int = 1
    # stop a stage early, with one line, when its results will not fit in memory (handover, graph)
    memory_check: bool = True


@dataclass
class DatasetConfig:
    objects: list[str] = field(
        default_factory=lambda: ["ttube", "drill", "workpiece", "connector", "planerear"]
    )
    robots: list[str] = field(default_factory=lambda: ["nextage", "hrp2kai", "hrp5p"])
    grippers: list[str] = field(default_factory=lambda: ["robotiq85", "hrp5p_hand"])


@dataclass
class PathsConfig:
    raw: str = "data/raw"
    processed: str = "data/processed"
    reports: str = "reports"


@dataclass
class MeshStageConfig:
    """Parameters of the ``mesh`` stage (cleanup and convex decomposition)."""

    name: str = MISSING  # the stage
    sliver_fraction: float = MISSING  # drop bodies below this fraction of the largest's volume/area
    coacd_threshold: float = MISSING  # concavity threshold: lower = more, finer parts
    coacd_resolution: int = MISSING
    coacd_max_convex_hull: int = MISSING
    coacd_mcts_iterations: int = MISSING
    coacd_mcts_nodes: int = MISSING
    coacd_preprocess_resolution: int = MISSING
    # the parts may overfill the object by at most this (m); coarser parts are refined by
    # halving coacd_threshold down to coacd_min_threshold (pipeline/geometry/mesh.py)
    coacd_max_hull_error_m: float = MISSING
    coacd_min_threshold: float = MISSING
    warn_extent_m: float = MISSING  # warn when the object is bigger than this (wrong units?)
    record_object: bool = MISSING  # write conf/object/<name>.yaml for a command-line object


@dataclass
class MakeObjectsStageConfig:
    name: str = MISSING  # the stage
    overwrite: bool = MISSING


@dataclass
class GraspsStageConfig:
    """Parameters of the ``grasps`` stage (pipeline/geometry/grasps.py).

    The number of surface samples and of rotations about the contact axis come from ``scale``
    (``scale.n_surface_samples``, ``scale.n_rotations``) unless set here.
    """

    name: str = MISSING  # the stage
    n_samples: int | None = MISSING  # None: scale.n_surface_samples
    n_rotations: int | None = MISSING  # None: scale.n_rotations
    pos_tol_m: float = MISSING  # near-duplicate suppression: TCP distance
    rot_tol_deg: float = MISSING  # near-duplicate suppression: approach / closing axis angle
    com_weight: float = MISSING  # quality = (1 - w) cone margin + w closeness to the COM
    pad_tol_m: float = MISSING  # surface may rise this much above the contact under the pad
    max_hits: int = MISSING  # ray hits followed through the object per sample
    closing_step_m: float | None = MISSING  # closing sweep jaw step (None: the open width only)


@dataclass
class PlacementsStageConfig:
    """Parameters of the ``placements`` stage (pipeline/geometry/placements.py)."""

    name: str = MISSING  # the stage
    stability_threshold: float = MISSING  # distance to polygon boundary / COM height
    merge_symmetric: bool = MISSING  # the paper keeps symmetric placements
    facet_angle_deg: float = MISSING  # hull triangles within this angle form one resting facet


@dataclass
class ShowStageConfig:
    """The ``show`` stage: a PNG of an object's grasps or placements under reports/figures/."""

    name: str = MISSING  # the stage
    what: str = MISSING  # grasps | placements
    max_grasps: int = MISSING  # drawn evenly spaced over the quality ranking
    dpi: int = MISSING


@dataclass
class PosesStageConfig:
    """Parameters of the ``poses`` stage; grid size and yaw count come from ``scale``."""

    name: str = MISSING  # the stage
    table_margin_m: float = MISSING  # keep object centres this far inside the table edges
    min_table_clearance_m: float = MISSING  # open gripper must stay this far above the table


@dataclass
class IkcdStageConfig:
    """Parameters of the ``ikcd`` stage (and the key poses of online queries)."""

    name: str = MISSING  # the stage
    pregrasp_m: float = MISSING  # pre-grasp: back along the approach axis
    lift_m: float = MISSING  # lift: up in world z
    ik_attempts: int = MISSING  # IK solutions tried per target before a collision counts
    ik_table_seeds: int = MISSING  # restarts from the nearest FK-table samples after the first try
    ik_table_iters: int = MISSING  # iterations per restart (offline and online)
    grasps_per_chunk: int = MISSING  # unit of parallel work and of resuming
    allow_empty: bool = MISSING  # write the table even when no row is feasible (else exit 2)


@dataclass
class HandoverStageConfig:
    """Parameters of the ``handover`` stage; lattice, directions and rolls come from ``scale``."""

    name: str = MISSING  # the stage
    approach_cone_deg: float | None = MISSING  # the paper's prefilter; null checks every grasp
    # null: arm-check every gripper-clear (left, right) pair; N: at most N per hand-over pose,
    # spread over distinct grasp pairs (the rest are stored as not_checked)
    max_pairs_per_pose: int | None = MISSING
    poses_per_chunk: int = MISSING  # unit of parallel work and of resuming
    allow_empty: bool = MISSING  # write the tables even when no grasp is feasible (else exit 2)
    approach_object_check: bool = MISSING  # also the held object vs the receiver's pre-grasp
    release_check: bool = MISSING  # also each arm open at its grasp vs the other holding there


@dataclass
class GraphStageConfig:
    """The ``graph`` stage and everything that searches its graph (``plan``, ``queries``)."""

    # off reproduces the paper: only the arm that put the object down picks it up again
    name: str = MISSING  # the stage
    allow_cross_arm_table_regrasp: bool = MISSING


@dataclass
class TaskConfig:
    """One task of the ``plan`` stage. A pose is ``[placement_id, x, y, yaw]``: a stable
    placement (``placements`` table) at (x, y) metres on the robot's table (world frame) with
    yaw radians about the table normal; anywhere on the table, not only on the grid."""

    name: str = MISSING  # the stage
    init: list[float] | None = MISSING
    goal: list[float] | None = MISSING
    planner: str = MISSING  # single | dual | auto
    condition: str | None = MISSING  # ir-gr | il-gl | ir-gl | il-gr | null (any arms)
    motion: bool = MISSING  # plan and validate the plan's motion (Alg. 1) and draw it


@dataclass
class QueriesStageConfig:
    """The ``queries`` stage: ``scale.n_queries`` seeded tasks per condition and robot x object."""

    name: str = MISSING  # the stage
    max_tries: int = MISSING  # samples per pose until one arm has a feasible grasp there
    motion: bool = MISSING  # plan and validate the motion of the auto planner's plan (Alg. 1)
    planners: list[str] = MISSING
    conditions: list[str] = MISSING
    scene: str = MISSING  # fixed: every task in the cell of scene=...; random: each task also
    # gets n_obstacles seeded boxes, clear of its footprints (clutter runs)
    n_obstacles: int = MISSING  # K boxes per task with scene=random


@dataclass
class SearchConfig:
    """The graph search's cost (``plan``, ``queries``): ``regrasps`` (the paper's: fewest
    regrasps + hand-overs) or ``time`` (each kind of step by its estimated execution time)."""

    name: str = MISSING  # the section
    cost: str = MISSING  # regrasps | time
    regrasp_s: float = MISSING  # a table regrasp's execution time (s), cost=time
    handover_s: float = MISSING  # a hand-over's execution time (s), cost=time


@dataclass
class ExecutionStageConfig:
    """The ``execution`` stage: the validated trajectories timed (``motion.*`` limits)."""

    name: str = MISSING  # the stage
    table_dt_s: float = MISSING  # the stored samples' step (the validator checks every
    # motion.timing_dt_s)


@dataclass
class ExportStageConfig:
    """The ``export`` tool: which validated plan of ``queries`` to time and write."""

    name: str = MISSING  # the tool
    task_id: int | None = MISSING  # null: the render stage's example
    planner: str = MISSING  # single | dual | auto
    condition: str | None = MISSING  # null: the task's condition


@dataclass
class ReportStageConfig:
    """The ``report`` stage (reports/time_cost.md, success.md, figures, metrics.json)."""

    name: str = MISSING  # the stage
    dpi: int = MISSING


@dataclass
class RenderStageConfig:
    """The ``render`` (keyframe strip PNG + GIF) and ``view`` (viser replay) stages."""

    name: str = MISSING  # the stage
    task_id: int | None = MISSING  # null: an example (the first plan with a hand-over)
    planner: str = MISSING  # the graph planner of the trajectory (single | dual | auto)
    condition: str | None = MISSING  # null: the first condition with a trajectory
    n_keyframes: int = MISSING
    gif_frames: int = MISSING
    fps: int = MISSING
    dpi: int = MISSING
    host: str = MISSING
    port: int = MISSING
    serve_s: float = MISSING  # view: seconds to serve; 0 until interrupted


@dataclass
class ExperimentConfig:
    """The ``experiment`` tool (pipeline/tools/experiment.py): the default pipeline at a scale,
    in the empty cell and in scenes, as ``experiments/<scale>/dvc.yaml``."""

    name: str = MISSING  # the stage
    scale: str = MISSING  # conf/scale/<scale>.yaml; outputs under data/<scale>/, reports/<scale>/
    scene_tasks: int = MISSING  # tasks per condition in each scene besides the empty cell
    # the cells besides the empty table, by key (pipeline.catalog.scene_key): a scene name,
    # boxes<K> (K random boxes a task) or <scene>-boxes<K>
    scenes: list[str] = field(default_factory=list)
    run: bool = MISSING  # false: write the pipeline only


@dataclass
class CellsReportConfig:
    """The ``cells_report`` tool (pipeline/tools/cells_report.py)."""

    name: str = MISSING  # the stage
    cells: list[str] = field(default_factory=list)  # empty: the empty table and every scene found


@dataclass
class Config:
    # the chosen stage: conf/stage/<name>.yaml ({name: ..., its parameters}); the parameters
    # of every stage are also composed into their own sections below (mesh, ikcd, ...)
    stage: Any = MISSING
    object: ObjectConfig | None = None
    robot: RobotConfig | None = None
    gripper: GripperConfig | None = None
    scale: ScaleConfig = field(default_factory=ScaleConfig)
    scene: SceneConfig = field(default_factory=SceneConfig)
    compute: ComputeConfig = field(default_factory=ComputeConfig)
    dataset: DatasetConfig = field(default_factory=DatasetConfig)
    paths: PathsConfig = field(default_factory=PathsConfig)
    seed: int = 0
    progress: bool = True  # progress bars (only shown on a terminal)
    mesh: MeshStageConfig = field(default_factory=MeshStageConfig)
    make_objects: MakeObjectsStageConfig = field(default_factory=MakeObjectsStageConfig)
    grasps: GraspsStageConfig = field(default_factory=GraspsStageConfig)
    placements: PlacementsStageConfig = field(default_factory=PlacementsStageConfig)
    show: ShowStageConfig = field(default_factory=ShowStageConfig)
    poses: PosesStageConfig = field(default_factory=PosesStageConfig)
    ikcd: IkcdStageConfig = field(default_factory=IkcdStageConfig)
    handover: HandoverStageConfig = field(default_factory=HandoverStageConfig)
    graph: GraphStageConfig = field(default_factory=GraphStageConfig)
    task: TaskConfig = field(default_factory=TaskConfig)
    search: SearchConfig = field(default_factory=SearchConfig)
    queries: QueriesStageConfig = field(default_factory=QueriesStageConfig)
    execution: ExecutionStageConfig = field(default_factory=ExecutionStageConfig)
    export: ExportStageConfig = field(default_factory=ExportStageConfig)
    report: ReportStageConfig = field(default_factory=ReportStageConfig)
    motion: MotionParams = MISSING
    render: RenderStageConfig = field(default_factory=RenderStageConfig)
    experiment: ExperimentConfig = field(default_factory=ExperimentConfig)
    cells_report: CellsReportConfig = field(default_factory=CellsReportConfig)
    extra: dict[str, Any] = field(default_factory=dict)


def register_configs() -> None:
    """Register the schemas so that ``conf/config.yaml`` (defaults: base_config) is typed."""
    cs = ConfigStore.instance()
    cs.store(name="base_config", node=Config)


def group_options(group: str) -> list[str]:
    """Names available in a config group: the YAML files under ``conf/<group>/``."""
    return sorted(p.stem for p in (CONF_DIR / group).glob("*.yaml"))
