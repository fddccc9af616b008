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

CONF_DIR = Path(__file__).resolve().parent.parent / "conf"
GROUPS = ("stage", "object", "robot", "gripper", "scale", "compute")


@dataclass
class StageConfig:
    name: str = MISSING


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
class ArmConfig:
    """One arm of a robot (see pipeline/robots.py)."""

    joints: list[str] = MISSING  # URDF joint names, from the base to the flange
    flange: str = MISSING  # URDF link the gripper is mounted on (z = approach, y = closing)
    gripper: str = MISSING  # a conf/gripper/<name>.yaml
    home: list[float] = MISSING  # rad, one per joint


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
class RobotConfig:
    name: str = MISSING
    urdf: str = MISSING  # relative to the project root, or absolute
    disabled_pairs: str | None = None  # a file of link pairs never checked for collision
    arms: dict[str, ArmConfig] = field(default_factory=dict)  # "right", "left"
    locked: dict[str, float] = field(default_factory=dict)  # joint -> value, rad; others: 0
    table: TableConfig = field(default_factory=TableConfig)
    handover_box: BoxConfig = field(default_factory=BoxConfig)


@dataclass
class ScaleConfig:
    """How finely the pipeline discretises: smoke (tests), default, paper."""

    name: str = "default"
    n_surface_samples: int = 600
    n_rotations: int = 8
    n_yaw: int = 4
    grid: list[int] = field(default_factory=lambda: [3, 3])
    handover_lattice: list[int] = field(default_factory=lambda: [2, 2, 2])
    icosphere_level: int = 0
    n_rolls: int = 4
    n_queries: int = 20


@dataclass
class ComputeConfig:
    backend: str = "loky"  # loky | dask | ray
    n_jobs: int = -1  # -1: all cores
    chunk_size: int = 2048
    address: str | None = None  # scheduler address for dask / ray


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

    sliver_fraction: float = 0.01  # drop bodies below this fraction of the largest's volume/area
    coacd_threshold: float = 0.08  # concavity threshold: lower = more, finer parts
    coacd_resolution: int = 1000
    coacd_max_convex_hull: int = 40
    coacd_mcts_iterations: int = 60
    coacd_mcts_nodes: int = 15
    coacd_preprocess_resolution: int = 40
    warn_extent_m: float = 1.0  # warn when the object is bigger than this (wrong units?)


@dataclass
class MakeObjectsStageConfig:
    overwrite: bool = True


@dataclass
class GraspsStageConfig:
    """Parameters of the ``grasps`` stage (pipeline/geometry/grasps.py).

    The number of surface samples and of rotations about the contact axis come from ``scale``
    (``scale.n_surface_samples``, ``scale.n_rotations``) unless set here.
    """

    n_samples: int | None = None  # None: scale.n_surface_samples
    n_rotations: int | None = None  # None: scale.n_rotations
    pos_tol_m: float = 0.005  # near-duplicate suppression: TCP distance
    rot_tol_deg: float = 15.0  # near-duplicate suppression: approach / closing axis angle
    com_weight: float = 0.5  # quality = (1 - w) cone margin + w closeness to the COM
    pad_tol_m: float = 0.001  # surface may rise this much above the contact under the pad
    max_hits: int = 8  # ray hits followed through the object per sample


@dataclass
class PlacementsStageConfig:
    """Parameters of the ``placements`` stage (pipeline/geometry/placements.py)."""

    stability_threshold: float = 0.1  # distance to polygon boundary / COM height
    merge_symmetric: bool = False  # the paper keeps symmetric placements


@dataclass
class ShowStageConfig:
    """The ``show`` stage: a PNG of an object's grasps or placements under reports/figures/."""

    what: str = "grasps"  # grasps | placements
    max_grasps: int = 120  # drawn evenly spaced over the quality ranking
    dpi: int = 120


@dataclass
class PosesStageConfig:
    """Parameters of the ``poses`` stage; grid size and yaw count come from ``scale``."""

    table_margin_m: float = 0.06  # keep object centres this far inside the table edges
    min_table_clearance_m: float = 0.002  # open gripper must stay this far above the table


@dataclass
class IkcdStageConfig:
    """Parameters of the ``ikcd`` stage (and the key poses of online queries)."""

    pregrasp_m: float = 0.05  # pre-grasp: back along the approach axis
    lift_m: float = 0.05  # lift: up in world z
    ik_attempts: int = 2  # IK solutions tried per target before a collision counts
    ik_table_seeds: int = 3  # restarts from the nearest FK-table samples after the first try
    ik_table_iters: int = 20  # iterations per restart (fewer, shorter than online IK's 8 x 40)
    grasps_per_chunk: int = 16  # unit of parallel work and of resuming


@dataclass
class HandoverStageConfig:
    """Parameters of the ``handover`` stage; lattice, directions and rolls come from ``scale``."""

    approach_cone_deg: float | None = 60.0  # the paper's prefilter; null checks every grasp
    max_pairs_per_pose: int = 200  # best (left, right) grasp pairs checked per hand-over pose
    poses_per_chunk: int = 8  # unit of parallel work and of resuming


@dataclass
class GraphStageConfig:
    """The ``graph`` stage and everything that searches its graph (``plan``, ``queries``)."""

    # off reproduces the paper: only the arm that put the object down picks it up again
    allow_cross_arm_table_regrasp: bool = False


@dataclass
class TaskConfig:
    """One task of the ``plan`` stage. A pose is ``[placement_id, x, y, yaw]``: a stable
    placement (``placements`` table) at (x, y) metres on the robot's table (world frame) with
    yaw radians about the table normal; anywhere on the table, not only on the grid."""

    init: list[float] | None = None
    goal: list[float] | None = None
    planner: str = "auto"  # single | dual | auto
    condition: str | None = None  # ir-gr | il-gl | ir-gl | il-gr | null (any arms)


@dataclass
class QueriesStageConfig:
    """The ``queries`` stage: ``scale.n_queries`` random tasks per robot x object."""

    max_tries: int = 50  # samples per pose until one arm has a feasible grasp there
    motion: bool = True  # plan and validate the motion of the auto planner's plan (Alg. 1)
    planners: list[str] = field(default_factory=lambda: ["single", "dual", "auto"])
    conditions: list[str] = field(default_factory=lambda: ["ir-gr", "il-gl", "ir-gl", "il-gr"])


@dataclass
class ReportStageConfig:
    """The ``report`` stage (reports/time_cost.md, success.md, figures, metrics.json)."""

    dpi: int = 120


@dataclass
class MotionConfig:
    """Motion planning of plans (pipeline/motion/planner.py ``MotionParams``, same fields)."""

    planner: str = "rrtconnect"  # rrtconnect (OMPL) | ddrrt (ours, as the paper)
    resolution_rad: float = 0.02  # max joint step between checked states while searching
    verify_resolution_rad: float = 0.005  # ... of the final paths (and of the validator)
    verify_retries: int = 2
    jaw_step_m: float = 0.002
    # RRTConnect stops after this many motion checks per joint-space segment (deterministic;
    # a search that succeeds needs at most a few hundred), or at time_limit_s, a safety net
    max_motion_checks: int = 1000
    time_limit_s: float = 10.0  # per joint-space segment
    range_rad: float = 0.0  # RRTConnect range; 0: OMPL's default
    shortcut: bool = True
    shortcut_iters: int = 60
    ddrrt_step_deg: float = 5.0
    ddrrt_step_dual_deg: float = 20.0
    ddrrt_max_iter: int = 5000
    cartesian_step_m: float = 0.005
    max_joint_step_rad: float = 0.15
    return_home: bool = True
    dual_arm_handover: bool = True
    max_replans: int = 20


@dataclass
class RenderStageConfig:
    """The ``render`` (keyframe strip PNG + GIF) and ``view`` (viser replay) stages."""

    task_id: int | None = None  # null: an example (the first plan with a hand-over)
    planner: str = "auto"  # the graph planner of the trajectory (single | dual | auto)
    condition: str | None = None  # null: the first condition with a trajectory
    n_keyframes: int = 6
    gif_frames: int = 48
    fps: int = 12
    dpi: int = 90
    host: str = "127.0.0.1"
    port: int = 8080
    serve_s: float = 0.0  # view: seconds to serve; 0 until interrupted


@dataclass
class Config:
    stage: StageConfig = field(default_factory=StageConfig)
    object: ObjectConfig | None = None
    robot: RobotConfig | None = None
    gripper: GripperConfig | None = None
    scale: ScaleConfig = field(default_factory=ScaleConfig)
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
    queries: QueriesStageConfig = field(default_factory=QueriesStageConfig)
    report: ReportStageConfig = field(default_factory=ReportStageConfig)
    motion: MotionConfig = field(default_factory=MotionConfig)
    render: RenderStageConfig = field(default_factory=RenderStageConfig)
    extra: dict[str, Any] = field(default_factory=dict)


def register_configs() -> None:
    """Register the schemas so that ``conf/config.yaml`` (defaults: base_config) is typed."""
    cs = ConfigStore.instance()
    cs.store(name="base_config", node=Config)


def group_options(group: str) -> list[str]:
    """Names available in a config group: the YAML files under ``conf/<group>/``."""
    return sorted(p.stem for p in (CONF_DIR / group).glob("*.yaml"))


def load_group(group: str, name: str, schema: type[Any]) -> Any:
    """Load ``conf/<group>/<name>.yaml`` onto its structured schema, as Hydra would.

    Used where a config names another (an arm names its gripper). Unknown names are a
    :class:`~pipeline.errors.ConfigError` listing the valid ones.
    """
    from omegaconf import OmegaConf

    from pipeline.errors import ConfigError

    path = CONF_DIR / group / f"{name}.yaml"
    if not path.exists():
        valid = ", ".join(group_options(group))
        raise ConfigError(f"unknown {group} '{name}'; valid {group} names are: {valid}")
    merged = OmegaConf.merge(OmegaConf.structured(schema), OmegaConf.load(path))
    return OmegaConf.to_object(merged)
