"""Hand-over feasibility (pure): which arm holds which grasp at a hand-over pose, and which
(left, right) grasp pairs both arms can hold at once.

Whether two grippers collide is a property of the grasp pair in the object frame, computed once
per pair (:func:`pair_clearance_rows`: an AABB broad phase on the gripper boxes, then coal for
the pairs that are near). At each hand-over pose (:func:`solve_poses`), each arm's grasps are
checked (approach cone, IK at grasp and pre-grasp, self collision and the held object); the
pairs of feasible grasps whose grippers clear each other are then checked for arm-arm collision
at the two configurations (self collision there was checked per arm), and last for the
approach (:func:`pair_approach_status`): each arm at its pre-grasp against the other arm at its
grasp, holding the object.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.feasibility.grips import (
    KeyPoseParams,
    approach_in_cone,
    handover_feasibility,
)
from pipeline.robot.broadphase import AABB_MARGIN_M, boxes_may_touch
from pipeline.robot.collision import OK, STATUS_DTYPE
from pipeline.robot.gripper import Gripper, GripperObjectChecker, shape_sizes, tcp_T_shapes
from pipeline.robot.ik import IKParams
from pipeline.robot.robot import Robot
from pipeline.vocab import (
    APPROACH_COLLISION,
    APPROACH_CONE,
    ARM_COLLISION,
    ARM_NAMES,
    GRIPPER_COLLISION,
    NOT_CHECKED,
    RELEASE_COLLISION,
)

# the codes of ``pair_status`` in :func:`solve_poses` (an index into this tuple)
PAIR_STATUSES = (
    OK,
    GRIPPER_COLLISION,
    NOT_CHECKED,
    ARM_COLLISION,
    APPROACH_COLLISION,
    RELEASE_COLLISION,
)
_CODE = {name: np.uint8(i) for i, name in enumerate(PAIR_STATUSES)}


@dataclass
class HandoverSpec:
    """The arrays of one object's hand-over check (plain data, sent to workers)."""

    world_T_obj: np.ndarray  # (h, 4, 4) hand-over poses, metres
    obj_T_grasp: np.ndarray  # (k, 4, 4)
    jaw_m: np.ndarray  # (k,)
    open_jaw_m: np.ndarray  # (k,)
    pair_ok: np.ndarray  # (k, k) bool: [left grasp, right grasp] grippers clear each other
    params: KeyPoseParams
    cone_deg: float | None
    max_pairs_per_pose: int | None  # None: arm-check every gripper-clear pair
    approach_object_check: bool = False  # the held object vs the receiver at its pre-grasp
    release_check: bool = True  # an arm open at its grasp vs the other holding it there
    # (k, k) bool: the two grippers' boxes are more than 2 * apart_margin_m apart (None: unknown)
    pair_apart: np.ndarray | None = None
    apart_margin_m: float = 0.0


def gripper_parts(
    g: Gripper, obj_T_tcp: np.ndarray, jaw_m: float
) -> list[tuple[np.ndarray, np.ndarray]]:
    """The gripper's five boxes at ``obj_T_tcp`` as convex parts (vertices, faces), object frame."""
    signs = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1], indexing="ij")).reshape(3, 8).T
    hull_faces = np.array(
        [
            [0, 1, 3],
            [0, 3, 2],
            [4, 6, 7],
            [4, 7, 5],
            [0, 4, 5],
            [0, 5, 1],
            [2, 3, 7],
            [2, 7, 6],
            [0, 2, 6],
            [0, 6, 4],
            [1, 5, 7],
            [1, 7, 3],
        ]
    )
    parts = []
    for size, tcp_T_shape in zip(shape_sizes(g), tcp_T_shapes(g, jaw_m), strict=True):
        obj_T_shape = obj_T_tcp @ tcp_T_shape
        corners = size / 2.0 * signs
        parts.append((corners @ obj_T_shape[:3, :3].T + obj_T_shape[:3, 3], hull_faces))
    return parts


def gripper_aabbs(g: Gripper, obj_T_grasp: np.ndarray, jaw_m: np.ndarray) -> np.ndarray:
    """Axis-aligned bounds of each grasp's five gripper boxes in the object frame: (k, 5, 2, 3)."""
    half = shape_sizes(g) / 2.0  # (5, 3)
    obj_T_shapes = obj_T_grasp[:, None] @ tcp_T_shapes(g, jaw_m)  # (k, 5, 4, 4)
    extent = np.einsum("ksij,sj->ksi", np.abs(obj_T_shapes[..., :3, :3]), half)
    centre = obj_T_shapes[..., :3, 3]
    return np.stack([centre - extent, centre + extent], axis=2)


def gripper_pair_clear(
    g: Gripper, obj_T_grasp: np.ndarray, jaw_m: np.ndarray, left: np.ndarray, right: np.ndarray
) -> np.ndarray:
    """Whether left grasp ``left[i]`` and right grasp ``right[i]`` can be held together: the two
    grippers (closed to their jaw widths) do not collide.

    A broad phase on the boxes' bounds clears most pairs at once; the separating-axis test of
    :func:`~pipeline.robot.broadphase.boxes_may_touch` clears most of the others (boxes grown by
    1 mm are apart) or finds them colliding (boxes shrunk by 1 mm still overlap); coal decides
    the rest, once per distinct pair.
    """
    box = gripper_aabbs(g, obj_T_grasp, jaw_m)  # (k, 5, 2, 3)
    out = np.ones(len(left), dtype=bool)
    near = np.zeros(len(left), dtype=bool)
    for lo in range(0, len(left), 65536):
        a, b = box[left[lo : lo + 65536]], box[right[lo : lo + 65536]]
        overlap = (a[:, :, None, 0] <= b[:, None, :, 1]) & (b[:, None, :, 0] <= a[:, :, None, 1])
        near[lo : lo + 65536] = overlap.all(axis=-1).any(axis=(1, 2))
    # the separating axes of the boxes clear most near pairs, and prove that most of the
    # others collide, without coal (both conservative: see boxes_may_touch); coal decides the
    # rest
    obj_T_boxes = obj_T_grasp[:, None] @ tcp_T_shapes(g, jaw_m)  # (k, 5, 4, 4)
    half = shape_sizes(g) / 2.0
    five = np.arange(len(half))
    pairs = np.stack(np.meshgrid(five, five, indexing="ij"), axis=-1).reshape(-1, 2)
    for margin in (AABB_MARGIN_M, -AABB_MARGIN_M):
        rows = np.flatnonzero(near)
        touch = boxes_may_touch(
            obj_T_boxes, half, obj_T_boxes, half, left[rows], right[rows], pairs, margin
        )
        if margin > 0:
            near[rows[~touch]] = False  # apart
        else:
            out[rows[touch]] = near[rows[touch]] = False  # surely overlapping
    for gl in np.unique(left[near]):
        rows = np.flatnonzero(near & (left == gl))
        checker = GripperObjectChecker(g, gripper_parts(g, obj_T_grasp[gl], float(jaw_m[gl])))
        gr = right[rows]
        out[rows] = ~checker.collides(obj_T_grasp[gr], jaw_m[gr])
    return out


def gripper_pair_apart(
    g: Gripper,
    obj_T_grasp: np.ndarray,
    jaw_m: np.ndarray,
    left: np.ndarray,
    right: np.ndarray,
    margin_m: float,
) -> np.ndarray:
    """(n,) bool: the grippers of left grasp ``left[i]`` and right grasp ``right[i]`` are more
    than ``2 * margin_m`` apart: their boxes, each grown by ``margin_m``, have a separating
    axis (:func:`~pipeline.robot.broadphase.boxes_may_touch`)."""
    obj_T_boxes = obj_T_grasp[:, None] @ tcp_T_shapes(g, jaw_m)  # (k, 5, 4, 4)
    half = shape_sizes(g) / 2.0
    five = np.arange(len(half))
    pairs = np.stack(np.meshgrid(five, five, indexing="ij"), axis=-1).reshape(-1, 2)
    return ~boxes_may_touch(obj_T_boxes, half, obj_T_boxes, half, left, right, pairs, margin_m)


def ik_gripper_margin_m(g: Gripper, ik: IKParams) -> float:
    """How far an IK solution can put a point of the gripper from where its grasp puts it, plus
    10 µm for the kinematics' and coal's rounding: a solution is within ``tol_m`` and
    ``tol_rad`` of its TCP target, so a box corner ``r`` from the TCP (the gripper fully open)
    moves by at most ``tol_m + tol_rad * r``. Two grippers more than twice this apart at their
    grasps (:func:`gripper_pair_apart`) cannot touch at the two arms' IK solutions."""
    signs = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1], indexing="ij")).reshape(3, 8).T
    corners = tcp_T_shapes(g, g.stroke_max_m)[:, None, :3, 3] + signs * shape_sizes(g)[:, None] / 2
    r = float(np.linalg.norm(corners, axis=-1).max())
    return ik.tol_m + ik.tol_rad * r + 1e-5


CLEAR, APART = 1, 2  # pair-clearance codes (0: the grippers collide)


def pair_clearance_rows(
    lo: int,
    hi: int,
    seed: int,
    g: Gripper,
    obj_T_grasp: np.ndarray,
    jaw_m: np.ndarray,
    margin_m: float,
) -> np.ndarray:
    """Rows ``lo:hi`` of the upper triangle of the pair-clearance matrix: (hi - lo, k) uint8.

    A chunk worker (``seed`` unused): for grasps i (one hand) and j >= i (the other), 0 where
    the grippers collide, :data:`CLEAR` where they do not, :data:`APART` where they are also
    more than ``2 * margin_m`` apart (:func:`gripper_pair_apart`).
    """
    k = len(jaw_m)
    left = np.repeat(np.arange(lo, hi), k)
    right = np.tile(np.arange(k), hi - lo)
    upper = right >= left
    out = np.full(len(left), APART, dtype=np.uint8)
    clear = gripper_pair_clear(g, obj_T_grasp, jaw_m, left[upper], right[upper])
    apart = gripper_pair_apart(g, obj_T_grasp, jaw_m, left[upper], right[upper], margin_m)
    out[upper] = np.where(apart, APART, np.where(clear, CLEAR, 0))
    return out.reshape(hi - lo, k)


def solve_poses(
    robot: Robot, obj: str, spec: HandoverSpec, lo: int, hi: int
) -> dict[str, np.ndarray]:
    """Hand-over poses ``lo:hi``: per-arm grasp feasibility and the pairs.

    Returns flat arrays: ``handover_id``, ``grasp_id`` and per arm ``<arm>_q_grasp``,
    ``<arm>_q_pregrasp`` and the status as codes, ``<arm>_status`` (uint8) into
    ``<arm>_status_names`` (one row per pose x grasp); ``pair_handover_id``, ``pair_left``,
    ``pair_right`` and ``pair_status``, uint8 codes into :data:`PAIR_STATUSES` (one row per
    candidate pair). Codes, not strings: a paper-scale object has ~35 M candidate pairs, 80
    bytes each as ``<U20``; :func:`merge_codes` joins the chunks' codes.
    """
    k = len(spec.obj_T_grasp)
    h_ids = np.repeat(np.arange(lo, hi), k)
    g_ids = np.tile(np.arange(k), hi - lo)
    out: dict[str, np.ndarray] = {
        "handover_id": h_ids.astype(np.int32),
        "grasp_id": g_ids.astype(np.int32),
    }
    for arm in ARM_NAMES:
        dof = robot.arm(arm).dof
        status = np.full(len(h_ids), OK, dtype="<U20")
        q = {c: np.full((len(h_ids), dof), np.nan) for c in ("q_grasp", "q_pregrasp")}
        world_T_obj, obj_T_grasp = spec.world_T_obj[h_ids], spec.obj_T_grasp[g_ids]
        rows = np.arange(len(h_ids))
        if spec.cone_deg is not None:
            inside = approach_in_cone(world_T_obj @ obj_T_grasp, arm, spec.cone_deg)
            status[~inside] = APPROACH_CONE
            rows = np.flatnonzero(inside)
        if len(rows):
            res = handover_feasibility(
                robot,
                arm,
                obj,
                world_T_obj[rows],
                obj_T_grasp[rows],
                spec.jaw_m[g_ids[rows]],
                spec.open_jaw_m[g_ids[rows]],
                spec.params,
            )
            status[rows], q["q_grasp"][rows], q["q_pregrasp"][rows] = (
                res.status,
                res.q_grasp,
                res.q_pregrasp,
            )
        out[f"{arm}_status"] = status
        for c, v in q.items():
            out[f"{arm}_{c}"] = v
    out.update(_pairs(robot, obj, spec, lo, hi, out))
    for arm in ARM_NAMES:
        names, codes = np.unique(out[f"{arm}_status"], return_inverse=True)
        out[f"{arm}_status"], out[f"{arm}_status_names"] = codes.astype(np.uint8), names
    return out


def merge_codes(codes: list[np.ndarray], names: list[np.ndarray]) -> tuple[np.ndarray, list[str]]:
    """Status codes of several chunks, each into its own names (``<arm>_status`` into
    ``<arm>_status_names``), as one index (n,) uint32 into one sorted vocabulary."""
    vocab = sorted({str(v) for n in names for v in n})
    if not codes:
        return np.zeros(0, dtype=np.uint32), vocab
    lut = [np.searchsorted(np.array(vocab), n).astype(np.uint32) for n in names]
    return np.concatenate([t[c] for t, c in zip(lut, codes, strict=True)]), vocab


def _pairs(
    robot: Robot, obj: str, spec: HandoverSpec, lo: int, hi: int, rows: dict[str, np.ndarray]
) -> dict[str, np.ndarray]:
    """Every pair of feasible grasps at each pose: grippers clear (the pair-clearance matrix)
    first, then arm-arm collision at the two configurations (``arm_collision``), then the
    approach in both directions (:func:`pair_approach_status`, ``approach_collision``), and with
    ``spec.release_check`` the hand events (:func:`pair_release_status`, ``release_collision``).
    Self collision is not checked again at the grasps: a self pair involves one arm only (with
    itself or the body, :meth:`CollisionScene._pairs`), and each grasp row here passed every
    category at the same configuration and jaw with the other arm at home.

    No pair is dropped unchecked unless ``spec.max_pairs_per_pose`` is set: then at most that
    many gripper-clear pairs per pose are arm-checked, chosen by :func:`coverage_rank` so that
    different poses check different (left, right) grasp pairs; the others get ``not_checked``.
    """
    k = len(spec.obj_T_grasp)
    ok_r = (rows["right_status"] == OK).reshape(hi - lo, k)
    ok_l = (rows["left_status"] == OK).reshape(hi - lo, k)
    pose, left, right = np.nonzero(ok_l[:, :, None] & ok_r[:, None, :])
    h = (pose + lo).astype(np.int64)
    left, right = left.astype(np.int64), right.astype(np.int64)
    clear = spec.pair_ok[left, right]
    status = np.where(clear, _CODE[OK], _CODE[GRIPPER_COLLISION])
    todo = np.flatnonzero(clear)
    cap = spec.max_pairs_per_pose
    if cap is not None and len(todo):
        keep = capped(h[todo], left[todo], right[todo], cap)
        status[todo[~keep]] = _CODE[NOT_CHECKED]
        todo = todo[keep]
    if len(todo):
        # each arm's distinct grasp rows at these poses, and each pair's index into them
        ul, il = np.unique((h[todo] - lo) * k + left[todo], return_inverse=True)
        ur, ir = np.unique((h[todo] - lo) * k + right[todo], return_inverse=True)
        uniq, index = {"left": ul, "right": ur}, {"left": il, "right": ir}
        grasp_of = {"left": ul % k, "right": ur % k}
        apart = None  # pairs whose grippers cannot touch at these IK solutions
        ik = spec.params.ik or robot.ik_params
        need = max(ik_gripper_margin_m(robot.grippers[a], ik) for a in ARM_NAMES)
        if spec.pair_apart is not None and spec.apart_margin_m >= need:
            apart = spec.pair_apart[left[todo], right[todo]]
        st = robot.scene.check_pairs(  # self collision at these grasps was checked per arm
            {a: rows[f"{a}_q_grasp"][uniq[a]] for a in ARM_NAMES},
            {a: spec.jaw_m[grasp_of[a]] for a in ARM_NAMES},
            index,
            categories=("arm_collision",),
            grippers_apart=apart,
        )
        status[todo] = np.where(st == OK, _CODE[OK], _CODE[ARM_COLLISION])
        todo, index = todo[st == OK], {a: v[st == OK] for a, v in index.items()}
    if len(todo):
        st = pair_approach_status(
            robot,
            obj,
            q_grasp={a: rows[f"{a}_q_grasp"][uniq[a]] for a in ARM_NAMES},
            q_pregrasp={a: rows[f"{a}_q_pregrasp"][uniq[a]] for a in ARM_NAMES},
            jaw_m={a: spec.jaw_m[grasp_of[a]] for a in ARM_NAMES},
            open_jaw_m={a: spec.open_jaw_m[grasp_of[a]] for a in ARM_NAMES},
            obj_T_grasp={a: spec.obj_T_grasp[grasp_of[a]] for a in ARM_NAMES},
            with_object=spec.approach_object_check,
            index=index,
        )
        status[todo] = np.where(st == OK, _CODE[OK], _CODE[APPROACH_COLLISION])
        todo, index = todo[st == OK], {a: v[st == OK] for a, v in index.items()}
    if spec.release_check and len(todo):
        st = pair_release_status(
            robot,
            q_grasp={a: rows[f"{a}_q_grasp"][uniq[a]] for a in ARM_NAMES},
            jaw_m={a: spec.jaw_m[grasp_of[a]] for a in ARM_NAMES},
            open_jaw_m={a: spec.open_jaw_m[grasp_of[a]] for a in ARM_NAMES},
            index=index,
            checked_closed=True,  # the arm check above, and each grasp row's own self check
        )
        status[todo] = np.where(st == OK, _CODE[OK], _CODE[RELEASE_COLLISION])
    i32 = {"pair_handover_id": h, "pair_left": left, "pair_right": right}  # the tables' ID type
    return {**{c: v.astype(np.int32) for c, v in i32.items()}, "pair_status": status}


def pair_approach_status(
    robot: Robot,
    obj: str,
    q_grasp: dict[str, np.ndarray],
    q_pregrasp: dict[str, np.ndarray],
    jaw_m: dict[str, np.ndarray],
    open_jaw_m: dict[str, np.ndarray],
    obj_T_grasp: dict[str, np.ndarray],
    with_object: bool = False,
    index: dict[str, np.ndarray] | None = None,
) -> np.ndarray:
    """The approach of a hand-over pair, in both directions: (n,) status, ``ok`` or the first
    collision found.

    Per arm (``left``, ``right``): q_grasp, q_pregrasp: (m, dof) rad; jaw_m, open_jaw_m: (m,)
    metres; obj_T_grasp: (m, 4, 4); index: (n,) int, pair r uses row ``index[arm][r]`` of each
    arm's arrays (default: m = n, pair r uses row r), so that the arm-arm check bounds each
    distinct configuration once (:meth:`CollisionScene.check_pairs`). For each direction
    (giver, receiver) the giver is at its grasp, closed and holding the object (attached to its
    TCP), the receiver at its pre-grasp with the gripper open: the configuration the receiver
    reaches before it approaches
    (``motion.segments``: ``handover`` then ``approach``). Checked: arm–arm (the two arms and
    grippers), and with ``with_object`` the held object against the robot (without the giver's
    gripper).

    The check is symmetric, not direction-aware, and a pair is ``ok`` only when both directions
    clear: the graph's hand-over edge is undirected, and one hand-over needs both anyway, since
    after the release the giver retreats to its pre-grasp while the receiver holds the object
    at its grasp (the other direction's configuration). Self collision is not repeated: each
    arm's self and arm–body pairs at these configurations were checked per arm. Nor, by
    default, the object: the per-arm pre-grasp check already had the object at the hand-over
    pose, and here it only moves to where the giver's TCP puts it (within the IK tolerance).
    Measured: at default scale (nextage × ttube) the object check rejects 1 more pair of 339 k;
    on one paper-scale lattice point (336 poses) it adds 6.6 s CPU to the stage's 14.4 s (it
    added 52 s before :meth:`CollisionScene.check_pairs` bounded it;
    ``reports/benchmarks/offline_profile.md``); ``handover.approach_object_check: true`` turns
    it on. The straight approach between pre-grasp and grasp is left to the motion planner.
    """
    if index is None:
        index = {a: np.arange(len(jaw_m[a])) for a in ARM_NAMES}
    status = np.full(len(index["left"]), OK, dtype=STATUS_DTYPE)
    for giver, receiver in (("left", "right"), ("right", "left")):  # two batches, not n
        rows = np.flatnonzero(status == OK)
        if len(rows) == 0:
            break
        held = (giver, obj, np.linalg.inv(obj_T_grasp[giver])) if with_object else None
        status[rows] = robot.scene.check_pairs(  # per distinct configuration, a broad phase
            {giver: q_grasp[giver], receiver: q_pregrasp[receiver]},
            {giver: jaw_m[giver], receiver: open_jaw_m[receiver]},
            {giver: index[giver][rows], receiver: index[receiver][rows]},
            categories=("arm_collision", "object_collision") if with_object else ("arm_collision",),
            held=held,
        )
    return status


def pair_release_status(
    robot: Robot,
    q_grasp: dict[str, np.ndarray],
    jaw_m: dict[str, np.ndarray],
    open_jaw_m: dict[str, np.ndarray],
    index: dict[str, np.ndarray] | None = None,
    checked_closed: bool = False,
) -> np.ndarray:
    """The hand events of a hand-over pair, in both directions: (n,) status, ``ok`` or the
    first collision found.

    Arrays as in :func:`pair_approach_status`. For each order (opener, holder) both arms are at
    their grasps, the holder's fingers closed (``jaw_m``), the opener's open (``open_jaw_m``):
    the giver's release, after the receiver has closed on the object, and the receiver's
    grasp, before it closes (``motion.segments``: ``grasp`` then ``release``). Checked: self
    (the open fingers against their own arm and the body) and arm–arm. Not checked: the held
    object, which the grasps stage cleared of the open fingers at every grasp; the widths
    between closed and open (the motion's events and the validator check those).

    ``checked_closed``: the caller's proof that every pair passed the arm-arm check at these
    two configurations with both jaws closed, and each arm its self check there (as in
    :func:`_pairs`). Then only the opener's fingers and pads can collide (nothing else moved),
    and only their pairs are checked (``only_fingers_of``): the same statuses at a fraction of
    the pairs (tests/stages/test_handover.py compares the two).
    """
    if index is None:
        index = {a: np.arange(len(jaw_m[a])) for a in ARM_NAMES}
    status = np.full(len(index["left"]), OK, dtype=STATUS_DTYPE)
    for opener, holder in (("left", "right"), ("right", "left")):
        rows = np.flatnonzero(status == OK)
        if len(rows) == 0:
            break
        status[rows] = robot.scene.check_pairs(
            {opener: q_grasp[opener], holder: q_grasp[holder]},
            {opener: open_jaw_m[opener], holder: jaw_m[holder]},
            {opener: index[opener][rows], holder: index[holder][rows]},
            categories=("self_collision", "arm_collision"),
            only_fingers_of=opener if checked_closed else None,
        )
    return status


def capped(h: np.ndarray, left: np.ndarray, right: np.ndarray, cap: int) -> np.ndarray:
    """(n,) bool: the at most ``cap`` pairs per pose ``h`` of lowest :func:`coverage_rank`."""
    rank = coverage_rank(h, left, right)
    order = np.lexsort((rank, h))  # by pose, then rank
    nth = np.arange(len(order)) - np.searchsorted(h[order], h[order])
    keep = np.zeros(len(h), dtype=bool)
    keep[order[nth < cap]] = True
    return keep


def coverage_rank(h: np.ndarray, left: np.ndarray, right: np.ndarray) -> np.ndarray:
    """A pseudo-random but deterministic rank of (pose, left grasp, right grasp), (n,) uint64.

    Capped poses keep their lowest-ranked pairs; since the rank of a grasp pair changes from
    pose to pose, the capped poses together check many distinct (left, right) pairs, instead
    of the same cheapest few everywhere (splitmix64 of the three ids; any chunking, any order).
    """
    x = (h.astype(np.uint64) << np.uint64(42)) ^ (left.astype(np.uint64) << np.uint64(21))
    x ^= right.astype(np.uint64)
    with np.errstate(over="ignore"):
        x = x + np.uint64(0x9E3779B97F4A7C15)
        x = (x ^ (x >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
        x = (x ^ (x >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return x ^ (x >> np.uint64(31))
